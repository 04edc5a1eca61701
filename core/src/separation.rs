//! Predicted separation from neighbours over a short horizon.
//!
//! Each neighbour is extrapolated at constant velocity from its latest report (brought forward
//! from the report's time to now); a neighbour with no report fresher than the lost-link timeout
//! is predicted from its compact schedule in the blob instead. The own vehicle is extrapolated at
//! constant velocity too. The closest approach over `[0, horizon]` has a closed form.

use crate::autopilot::NeighbourReport;
use crate::mission::{Mission, SchedulePoint};
use crate::vec3;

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
}

/// Minimum over `τ ∈ [0, h]` of `|r + w·τ|`, and the `τ` where it occurs.
pub fn closest_approach(r: &[f32; 3], w: &[f32; 3], h: f32) -> (f32, f32) {
    let ww = vec3::dot(w, w);
    let tau = if ww > 1e-9 {
        vec3::clampf(-vec3::dot(r, w) / ww, 0.0, h.max(0.0))
    } else {
        0.0
    };
    (vec3::norm(&vec3::add(r, &vec3::scale(w, tau))), tau)
}

/// Position and velocity on a compact schedule at time `t` (held at its ends).
pub fn on_schedule(points: &[SchedulePoint], t: f32) -> Option<([f32; 3], [f32; 3])> {
    let first = points.first()?;
    let last = points.last()?;
    if t <= first.t {
        return Some((first.pos, [0.0; 3]));
    }
    if t >= last.t {
        return Some((last.pos, [0.0; 3]));
    }
    // Binary search for the segment (schedules are short; this is O(log n)).
    let i = points.partition_point(|p| p.t <= t).saturating_sub(1);
    let a = points.get(i)?;
    let b = points.get(i + 1)?;
    let dt = b.t - a.t;
    let vel = vec3::scale(&vec3::sub(&b.pos, &a.pos), 1.0 / dt);
    Some((vec3::add(&a.pos, &vec3::scale(&vel, t - a.t)), vel))
}

/// The closest predicted approach to any neighbour not in `lost` (bitmask of vehicle ids),
/// with the own vehicle at `pos` moving at `vel`, at mission time `t`.
pub fn predict(
    m: &Mission,
    reports: &[NeighbourReport],
    lost: u16,
    pos: &[f32; 3],
    vel: &[f32; 3],
    t: f32,
) -> Option<Approach> {
    let horizon = m.failsafe.horizon;
    let stale = m.failsafe.lost_link_timeout;
    let mut best: Option<Approach> = None;
    let mut consider = |vehicle: u8, npos: [f32; 3], nvel: [f32; 3]| {
        let r = vec3::sub(&npos, pos);
        let w = vec3::sub(&nvel, vel);
        let (distance, after) = closest_approach(&r, &w, horizon);
        if best.is_none_or(|b| distance < b.distance) {
            best = Some(Approach {
                vehicle,
                distance,
                after,
            });
        }
    };
    let mut reported: u16 = 0;
    for rep in reports {
        let bit = 1u16.checked_shl(u32::from(rep.vehicle)).unwrap_or(0);
        let age = t - rep.t;
        if rep.vehicle == m.vehicle_id || lost & bit != 0 || !(0.0..=stale).contains(&age) {
            continue;
        }
        if !rep.pos.iter().chain(rep.vel.iter()).all(|x| x.is_finite()) {
            continue;
        }
        reported |= bit;
        consider(
            rep.vehicle,
            vec3::add(&rep.pos, &vec3::scale(&rep.vel, age)),
            rep.vel,
        );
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
        let (d, tau) = closest_approach(&[100.0, 1.0, 0.0], &[-20.0, 0.0, 0.0], 10.0);
        assert!((d - 1.0).abs() < 1e-4 && (tau - 5.0).abs() < 1e-4);
        // Beyond the horizon: the closest point within it.
        let (d, tau) = closest_approach(&[100.0, 0.0, 0.0], &[-20.0, 0.0, 0.0], 2.0);
        assert!((d - 60.0).abs() < 1e-3 && tau == 2.0);
        // Separating: now is the closest.
        let (d, tau) = closest_approach(&[10.0, 0.0, 0.0], &[5.0, 0.0, 0.0], 5.0);
        assert!((d - 10.0).abs() < 1e-6 && tau == 0.0);
    }
}
