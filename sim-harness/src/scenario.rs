//! Hand-built missions for tests, benchmarks and demos: a polyline turned into a timed route with
//! the paper's 1D time-optimal profile (slow to `vmin` at every real turn, bang-bang `±amax`
//! between `vmin` and `vmax`), wrapped in a valid [`Mission`].
//!
//! The planner builds real missions; this exists so the harness can be exercised (and the tracker
//! checked) on routes whose geometry is known exactly.

use sortie_core::mission::{self, ErrorBudget, Mission, ValidationError, VehicleProfile, Waypoint};

/// Corridor half-width of hand-built routes in open country, m: wide enough that the core's
/// margin monitor (cross-track + `e_pos` against the half-width) stays quiet on the paper's
/// corner overshoot, as in a plan whose legs run far from any obstacle.
pub const OPEN_FIELD_HALF_WIDTH: f32 = 20.0;

/// Turns sharper than this (radians) slow the vehicle to `vmin`; gentler ones are flown through.
pub const STRAIGHT_THROUGH: f32 = 0.1745; // 10°

/// Why a scenario could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// More waypoints than the core holds.
    #[error("the route needs more than the core's waypoint capacity")]
    TooManyWaypoints,
    /// The resulting mission is not valid.
    #[error("invalid mission: {0}")]
    Invalid(ValidationError),
}

/// The paper's error budget (docs/method.md, Error budget): 6 + 4 + 3.75 = 13.75 m.
pub fn paper_budget() -> ErrorBudget {
    ErrorBudget {
        e_map: 6.0,
        e_pos: 4.0,
        e_wind: 3.75,
        et1: 13.75,
    }
}

fn turn_angle(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> f32 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - b[0], c[1] - b[1], c[2] - b[2]];
    let nu = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if nu < 1e-6 || nv < 1e-6 {
        return std::f32::consts::PI;
    }
    let cos = ((u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (nu * nv)).clamp(-1.0, 1.0);
    cos.acos()
}

/// Timed waypoints along `corners` starting at time `t0`: the vehicle is at `vmin` at the start,
/// the end and every turn sharper than [`STRAIGHT_THROUGH`], and accelerates / decelerates at
/// `amax` up to `vmax` in between (extra waypoints mark where the acceleration changes).
pub fn timed_route(
    corners: &[[f32; 3]],
    profile: &VehicleProfile,
    half_width: f32,
    t0: f32,
) -> Vec<Waypoint> {
    let (vmin, vmax, amax) = (profile.vmin, profile.vmax, profile.amax);
    let n = corners.len();
    let corner_speed = |i: usize| -> f32 {
        if i == 0
            || i + 1 >= n
            || turn_angle(corners[i - 1], corners[i], corners[i + 1]) > STRAIGHT_THROUGH
        {
            vmin
        } else {
            vmax
        }
    };
    let mut out: Vec<Waypoint> = Vec::new();
    let mut t = t0;
    let push = |out: &mut Vec<Waypoint>, pos: [f32; 3], t: f32, speed: f32| {
        out.push(Waypoint {
            pos: pos.into(),
            t,
            speed,
            half_width,
        });
    };
    if let Some(&first) = corners.first() {
        push(&mut out, first, t, corner_speed(0));
    }
    for i in 0..n.saturating_sub(1) {
        let (a, b) = (corners[i], corners[i + 1]);
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len < 1e-3 {
            continue;
        }
        let at = |s: f32| {
            [
                a[0] + d[0] * s / len,
                a[1] + d[1] * s / len,
                a[2] + d[2] * s / len,
            ]
        };
        let (va, vb) = (corner_speed(i), corner_speed(i + 1));
        let d1 = (vmax * vmax - va * va) / (2.0 * amax);
        let d2 = (vmax * vmax - vb * vb) / (2.0 * amax);
        if d1 + d2 <= len {
            if d1 > 1e-3 {
                t += 2.0 * d1 / (va + vmax);
                push(&mut out, at(d1), t, vmax);
            }
            let cruise = len - d1 - d2;
            if cruise > 1e-3 {
                t += cruise / vmax;
                push(&mut out, at(len - d2), t, vmax);
            }
            if d2 > 1e-3 {
                t += 2.0 * d2 / (vmax + vb);
            }
        } else {
            let vp = ((2.0 * amax * len + va * va + vb * vb) / 2.0).sqrt();
            let s1 = (vp * vp - va * va) / (2.0 * amax);
            if s1 > 1e-3 {
                t += 2.0 * s1 / (va + vp);
                push(&mut out, at(s1), t, vp);
            }
            t += 2.0 * (len - s1) / (vp + vb);
        }
        if out
            .last()
            .is_some_and(|w| w.pos == sortie_core::Vec3::from(b))
        {
            continue; // d2 was zero: the cruise waypoint is the corner itself
        }
        push(&mut out, b, t, vb);
    }
    out
}

/// A valid mission for vehicle `vehicle_id` of `fleet_size` flying `route` with `profile`, the
/// paper's budget, one altitude layer at the profile's nominal altitude, default failsafes.
pub fn mission(
    vehicle_id: u8,
    fleet_size: u8,
    profile: VehicleProfile,
    route: &[Waypoint],
) -> Result<Mission, ScenarioError> {
    let mut m = Mission {
        vehicle_id,
        fleet_size,
        profile,
        budget: paper_budget(),
        ..Mission::default()
    };
    for w in route {
        m.route
            .push(*w)
            .map_err(|_| ScenarioError::TooManyWaypoints)?;
    }
    m.layers
        .layers
        .push(profile.alt_nominal)
        .map_err(|_| ScenarioError::TooManyWaypoints)?;
    mission::validate::mission(&m).map_err(ScenarioError::Invalid)?;
    Ok(m)
}

/// The closed square of issue 2: four `leg`-metre legs at the nominal altitude, starting at the
/// origin heading east, counter-clockwise, timed for `profile`.
pub fn square(leg: f32, profile: &VehicleProfile, half_width: f32) -> Vec<Waypoint> {
    let z = profile.alt_nominal;
    let c = [
        [0.0, 0.0, z],
        [leg, 0.0, z],
        [leg, leg, z],
        [0.0, leg, z],
        [0.0, 0.0, z],
    ];
    timed_route(&c, profile, half_width, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_route_is_timed_like_the_paper() {
        let p = VehicleProfile::paper_fixed_wing();
        let r = square(50.0, &p, 10.0);
        // Per leg: 3.75 m accelerating 5→10 (0.5 s), 42.5 m at 10 (4.25 s), 3.75 m braking (0.5 s).
        assert_eq!(r.len(), 1 + 4 * 3);
        let last = r.last().unwrap();
        assert!((last.t - 4.0 * 5.25).abs() < 1e-4, "{}", last.t);
        assert_eq!(last.pos, r[0].pos);
        assert!(mission(0, 1, p, &r).is_ok());
    }

    #[test]
    fn short_legs_get_a_triangular_profile() {
        let p = VehicleProfile::paper_fixed_wing();
        let r = timed_route(&[[0.0, 0.0, 30.0], [5.0, 0.0, 30.0]], &p, 10.0, 2.0);
        assert_eq!(r.len(), 3);
        assert!(r[1].speed < p.vmax && r[1].speed > p.vmin);
        assert!(mission(0, 1, p, &r).is_ok());
    }
}
