//! Predicted separation from neighbours over a short horizon.
//!
//! Each neighbour is extrapolated at constant velocity from its latest report (brought forward
//! from the report's time to now); a neighbour with no report fresher than the lost-link timeout
//! is predicted from its compact schedule in the blob instead. The own vehicle is extrapolated at
//! constant velocity too. The closest approach over `[0, horizon]` has a closed form.

use crate::autopilot::{GATE_FLOOR_M, NeighbourReport, VELOCITY_PLAUSIBLE_FACTOR};
use crate::geometry::{Vec3, ZERO3, clampf, is_finite3};
use crate::mission::{Mission, SchedulePoint};

/// The closest predicted approach to any neighbour.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Approach {
    /// Neighbour vehicle id.
    pub vehicle: u8,
    /// Predicted minimum distance, m.
    pub distance: f32,
    /// Time from now of that minimum, s.
    pub after: f32,
    /// Whether the neighbour is changing altitude (vertical speed at least
    /// [`CHANGING_LAYER_MPS`]): it is already getting out of the way.
    pub changing_layer: bool,
}

/// Vertical speed from which a neighbour counts as changing layer, m/s (half the core's layer
/// rate of 2 m/s).
pub const CHANGING_LAYER_MPS: f32 = 1.0;

/// Minimum over `τ ∈ [0, h]` of `|r + w·τ|`, and the `τ` where it occurs.
pub fn closest_approach(r: &Vec3, w: &Vec3, h: f32) -> (f32, f32) {
    let ww = w.dot(w);
    let tau = if ww > 1e-9 {
        clampf(-r.dot(w) / ww, 0.0, h.max(0.0))
    } else {
        0.0
    };
    ((r + w * tau).norm(), tau)
}

/// Position and velocity on a compact schedule at time `t` (held at its ends).
pub fn on_schedule(points: &[SchedulePoint], t: f32) -> Option<(Vec3, Vec3)> {
    let first = points.first()?;
    let last = points.last()?;
    if t <= first.t {
        return Some((first.pos, ZERO3));
    }
    if t >= last.t {
        return Some((last.pos, ZERO3));
    }
    // Binary search for the segment (schedules are short; this is O(log n)).
    let i = points.partition_point(|p| p.t <= t).saturating_sub(1);
    let a = points.get(i)?;
    let b = points.get(i + 1)?;
    let dt = b.t - a.t;
    let vel = (b.pos - a.pos) * (1.0 / dt);
    Some((a.pos + vel * (t - a.t), vel))
}

/// Whether a neighbour report may be used at mission time `t`: its id is another vehicle of
/// this fleet, its values are finite, its speed is one a vehicle of the fleet can fly
/// (see [`crate::autopilot::VELOCITY_PLAUSIBLE_FACTOR`]), and it is at most the lost-link timeout
/// old and not from the future.
pub fn report_valid(m: &Mission, rep: &NeighbourReport, t: f32) -> bool {
    let age = t - rep.t;
    let v_max = VELOCITY_PLAUSIBLE_FACTOR * m.profile.vmax + GATE_FLOOR_M;
    rep.vehicle < m.fleet_size
        && rep.vehicle != m.vehicle_id
        && is_finite3(&rep.pos)
        && is_finite3(&rep.vel)
        && rep.vel.norm() <= v_max
        && (0.0..=m.failsafe.lost_link_timeout).contains(&age)
}

/// The closest predicted approach to any neighbour not in `lost` (bitmask of vehicle ids),
/// with the own vehicle at `pos` moving at `vel`, at mission time `t`.
pub fn predict(
    m: &Mission,
    reports: &[NeighbourReport],
    lost: u16,
    pos: &Vec3,
    vel: &Vec3,
    t: f32,
) -> Option<Approach> {
    let horizon = m.failsafe.horizon;
    let mut best: Option<Approach> = None;
    let mut consider = |vehicle: u8, npos: Vec3, nvel: Vec3| {
        let r = npos - pos;
        let w = nvel - vel;
        let (distance, after) = closest_approach(&r, &w, horizon);
        if best.is_none_or(|b| distance < b.distance) {
            best = Some(Approach {
                vehicle,
                distance,
                after,
                changing_layer: nvel.z.abs() >= CHANGING_LAYER_MPS,
            });
        }
    };
    let mut reported: u16 = 0;
    for rep in reports {
        let bit = 1u16.checked_shl(u32::from(rep.vehicle)).unwrap_or(0);
        if !report_valid(m, rep, t) || lost & bit != 0 {
            continue;
        }
        let age = t - rep.t;
        reported |= bit;
        consider(rep.vehicle, rep.pos + rep.vel * age, rep.vel);
    }
    for s in &m.neighbours {
        let bit = 1u16.checked_shl(u32::from(s.vehicle)).unwrap_or(0);
        if (reported | lost) & bit != 0 {
            continue;
        }
        let start = usize::from(s.start);
        let Some(points) = m.neighbour_points.get(start..start + usize::from(s.len)) else {
            continue;
        };
        if let Some((p, v)) = on_schedule(points, t) {
            consider(s.vehicle, p, v);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_closest_approach() {
        // 100 m apart, closing at 20 m/s, 1 m lateral offset: meet after 5 s at 1 m.
        let (d, tau) = closest_approach(
            &Vec3::new(100.0, 1.0, 0.0),
            &Vec3::new(-20.0, 0.0, 0.0),
            10.0,
        );
        assert!((d - 1.0).abs() < 1e-4 && (tau - 5.0).abs() < 1e-4);
        // Beyond the horizon: the closest point within it.
        let (d, tau) = closest_approach(
            &Vec3::new(100.0, 0.0, 0.0),
            &Vec3::new(-20.0, 0.0, 0.0),
            2.0,
        );
        assert!((d - 60.0).abs() < 1e-3 && tau == 2.0);
        // Separating: now is the closest.
        let (d, tau) = closest_approach(&Vec3::new(10.0, 0.0, 0.0), &Vec3::new(5.0, 0.0, 0.0), 5.0);
        assert!((d - 10.0).abs() < 1e-6 && tau == 0.0);
    }
}
