//! The room a turn really takes: the onboard tracker and the simulator's vehicle flown through
//! the turn in the planned wind (docs/method.md, Road width et2, "Response check").
//!
//! The geometric road width `et2(α)` assumes the vehicle brakes to `vmin` and then flies the
//! tightest circle. A fixed-wing in wind does neither exactly: over the ground it turns at up to
//! `vmin + |w|`, the drift stretches its turn downwind, and the tracker follows a reference that
//! corners sharply. So every turn a fixed-wing may take is also *flown*: the reference brakes along
//! the arriving leg from cruise to the node's speed (the ground speed at airspeed `vmin` along
//! either leg, as the schedules do), turns at the node and accelerates out, and the core's
//! [`Tracker`] (with the wind fed forward, as onboard once the estimate has settled) steers the
//! simulator's [`VehicleState`] after it. The turn needs the largest distance between the vehicle
//! and the two legs, and is refused where the node's clearance is smaller.
//!
//! Results are cached by the arriving heading relative to the wind and the signed heading change,
//! both rounded to [`HEADING_STEP_DEG`], so a roadmap costs at most a few thousand short flights.

use std::collections::HashMap;

use sortie_core::Vec3;
use sortie_core::tracker::Tracker;
use sortie_sim::vehicle::{VehicleLimits, VehicleState};

use crate::timing::Wind;
use crate::timing::profile::VehicleProfile;

/// Resolution of the cache: headings and heading changes are rounded to this, degrees.
pub const HEADING_STEP_DEG: f64 = 5.0;
/// Length of each leg of the flown turn, m (long enough to brake from `vmax` and to settle).
pub const LEG_M: f64 = 60.0;
/// The reference brakes and accelerates at this fraction of `amax` (the schedules' default
/// timing margin).
pub const REFERENCE_ACCEL_FRACTION: f64 = 0.8;
/// Time flown after the reference reaches the end of the second leg, s.
pub const SETTLE_S: f64 = 3.0;

/// The flown room of turns for one vehicle profile in one wind, with a cache.
#[derive(Debug)]
pub struct TurnResponse {
    profile: VehicleProfile,
    wind: Wind,
    cache: HashMap<(i32, i32), f64>,
}

impl TurnResponse {
    /// A response check for `profile` in `wind` (nothing is flown yet).
    pub fn new(profile: &VehicleProfile, wind: &Wind) -> Self {
        Self {
            profile: profile.clone(),
            wind: *wind,
            cache: HashMap::new(),
        }
    }

    /// The room the turn needs, m: the largest distance between the flown track and the path when
    /// arriving along the unit direction `d_in` and leaving along `d_out`. Zero for a vehicle
    /// that can hover (it stops and turns on the spot).
    pub fn need(&mut self, d_in: [f64; 2], d_out: [f64; 2]) -> f64 {
        if self.profile.hover_capable() {
            return 0.0;
        }
        let heading_in = d_in[1].atan2(d_in[0]).to_degrees();
        let change = (d_in[0] * d_out[1] - d_in[1] * d_out[0])
            .atan2(d_in[0] * d_out[0] + d_in[1] * d_out[1])
            .to_degrees();
        let w = self.wind.velocity();
        let relative = if self.wind.is_calm() {
            0.0
        } else {
            heading_in - w[1].atan2(w[0]).to_degrees()
        };
        let key = (
            quantise(relative.rem_euclid(360.0)) % (360.0 / HEADING_STEP_DEG) as i32,
            quantise(change),
        );
        if let Some(&v) = self.cache.get(&key) {
            return v;
        }
        // Fly the quantised turn, rotated so the wind keeps its direction.
        let wind_dir = w[1].atan2(w[0]);
        let h_in = wind_dir + (f64::from(key.0) * HEADING_STEP_DEG).to_radians();
        let h_out = h_in + (f64::from(key.1) * HEADING_STEP_DEG).to_radians();
        let need = fly_turn(
            &self.profile,
            &self.wind,
            [h_in.cos(), h_in.sin()],
            [h_out.cos(), h_out.sin()],
        );
        self.cache.insert(key, need);
        need
    }
}

fn quantise(deg: f64) -> i32 {
    (deg / HEADING_STEP_DEG).round() as i32
}

/// Flies one turn at the origin (arriving along `d_in`, leaving along `d_out`) in the steady
/// `wind` and returns the largest distance from the two legs, m. A turn onto or from a leg the
/// vehicle cannot make headway along even at `vmax` needs infinite room.
pub fn fly_turn(p: &VehicleProfile, w: &Wind, d_in: [f64; 2], d_out: [f64; 2]) -> f64 {
    let wind = w.velocity();
    // The schedules' node speed: vmin, raised to the ground speed at airspeed vmin along either
    // leg where that exists (a tailwind turn is flown faster over the ground).
    let node_speed = [d_in, d_out]
        .iter()
        .filter_map(|&d| w.ground_speed(p.vmin, d))
        .fold(p.vmin, f64::max)
        .min(p.vmax);
    let (Some(cruise_in), Some(cruise_out)) =
        (w.ground_speed(p.vmax, d_in), w.ground_speed(p.vmax, d_out))
    else {
        return f64::INFINITY;
    };
    let (cruise_in, cruise_out) = (cruise_in.min(p.vmax), cruise_out.min(p.vmax));
    let accel = REFERENCE_ACCEL_FRACTION * p.amax;
    // Reference speed at arc length s (the node at s = LEG_M): braking into the node, then
    // accelerating out, never above each leg's cruise ground speed.
    let speed_at = |s: f64| -> f64 {
        let to_node = (LEG_M - s).abs();
        let cruise = if s < LEG_M { cruise_in } else { cruise_out };
        (node_speed * node_speed + 2.0 * accel * to_node)
            .sqrt()
            .min(cruise.max(node_speed))
    };
    // The arriving leg ends at the node; the leaving one goes on past LEG_M while the vehicle
    // settles.
    let point_at = |s: f64| -> [f64; 2] {
        if s < LEG_M {
            [-(LEG_M - s) * d_in[0], -(LEG_M - s) * d_in[1]]
        } else {
            [(s - LEG_M) * d_out[0], (s - LEG_M) * d_out[1]]
        }
    };
    let core = crate::mission::core_profile(p);
    let tracker = Tracker::new(&core, true);
    let limits = VehicleLimits {
        vmin: p.vmin,
        vmax: p.vmax,
        amax: p.amax,
        tau_v: p.tau_v,
        hover: false,
    };
    let dt = p.period;
    let v0 = speed_at(0.0);
    let air0 = [v0 * d_in[0] - wind[0], v0 * d_in[1] - wind[1], 0.0];
    let start = point_at(0.0);
    let mut vehicle = VehicleState::new(
        [start[0], start[1], 0.0],
        air0,
        [d_in[0], d_in[1], 0.0],
        &limits,
    );
    let wind3 = [wind[0], wind[1], 0.0];
    let wind_f = to_f32([wind[0], wind[1]], 0.0);
    let end = 2.0 * LEG_M + SETTLE_S * cruise_out;
    let mut s = 0.0;
    let mut worst: f64 = 0.0;
    let max_steps = ((4.0 * end / p.vmin.max(0.1) + 10.0 * SETTLE_S) / dt) as usize;
    for _ in 0..max_steps {
        let v = speed_at(s);
        let dir = if s < LEG_M { d_in } else { d_out };
        let r = point_at(s);
        let x_ref = to_f32(r, 0.0);
        let v_ref = to_f32([v * dir[0], v * dir[1]], 0.0);
        let x = vehicle.position;
        let g = vehicle.ground_velocity(wind3);
        let x_hat = Vec3::new(x[0] as f32, x[1] as f32, 0.0);
        let v_hat = Vec3::new(g[0] as f32, g[1] as f32, 0.0);
        let u = core_profile_command(&tracker, &x_ref, &v_ref, &x_hat, &v_hat, &wind_f);
        vehicle.step([u[0], u[1], 0.0], wind3, dt, &limits);
        let p2 = [vehicle.position[0], vehicle.position[1]];
        worst = worst.max(distance_to_legs(p2, d_in, d_out));
        if s >= end {
            break;
        }
        s += v * dt;
    }
    worst
}

fn core_profile_command(
    tracker: &Tracker,
    x_ref: &Vec3,
    v_ref: &Vec3,
    x_hat: &Vec3,
    v_hat: &Vec3,
    wind: &Vec3,
) -> [f64; 2] {
    let u = tracker.command_in_wind(x_ref, v_ref, x_hat, v_hat, wind);
    [f64::from(u.x), f64::from(u.y)]
}

fn to_f32(p: [f64; 2], z: f64) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, z as f32)
}

/// Distance from `p` to the path `−2·LEG_M·d_in → 0 → 2·LEG_M·d_out` (longer than flown, so
/// the ends never count).
fn distance_to_legs(p: [f64; 2], d_in: [f64; 2], d_out: [f64; 2]) -> f64 {
    let a = [-2.0 * LEG_M * d_in[0], -2.0 * LEG_M * d_in[1]];
    let b = [2.0 * LEG_M * d_out[0], 2.0 * LEG_M * d_out[1]];
    let o = [0.0, 0.0];
    crate::roadmap::geom::point_segment(p, a, o).min(crate::roadmap::geom::point_segment(p, o, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(d: f64) -> [f64; 2] {
        let r = d.to_radians();
        [r.cos(), r.sin()]
    }

    #[test]
    fn a_straight_line_needs_almost_no_room_and_sharper_turns_need_more() {
        let p = VehicleProfile::fixed_wing();
        let straight = fly_turn(&p, &Wind::CALM, deg(0.0), deg(0.0));
        assert!(straight < 0.2, "{straight}");
        let mut last = straight;
        for change in [30.0, 60.0, 90.0, 120.0] {
            let need = fly_turn(&p, &Wind::CALM, deg(0.0), deg(change));
            assert!(need > last, "{change}°: {need} after {last}");
            last = need;
        }
    }

    #[test]
    fn a_turn_into_a_tailwind_needs_more_room_than_in_calm_air() {
        let p = VehicleProfile::fixed_wing();
        let calm = fly_turn(&p, &Wind::CALM, deg(90.0), deg(0.0));
        // Arriving northbound, turning east with a 4 m/s wind blowing east: the vehicle leaves at
        // vmin + 4 over the ground and the drift carries the turn outwards.
        let west = Wind {
            speed: 4.0,
            from_deg: 270.0,
        };
        let windy = fly_turn(&p, &west, deg(90.0), deg(0.0));
        assert!(windy > calm + 0.5, "calm {calm}, downwind {windy}");
    }

    #[test]
    fn a_hover_capable_vehicle_needs_no_room_and_results_are_cached() {
        let mut r = TurnResponse::new(&VehicleProfile::multirotor(), &Wind::CALM);
        assert_eq!(r.need(deg(0.0), deg(90.0)), 0.0);
        let mut f = TurnResponse::new(&VehicleProfile::fixed_wing(), &Wind::CALM);
        let a = f.need(deg(0.0), deg(90.0));
        let b = f.need(deg(45.0), deg(135.0));
        assert_eq!(a, b, "in calm air only the heading change matters");
        assert_eq!(f.cache.len(), 1);
    }
}
