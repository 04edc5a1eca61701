//! The reference generator: where the reference point is, and how fast it moves, at time `t`
//! along the timed route.
//!
//! Within a leg from waypoint `i` to `i+1` (length `L`, duration `Δt`) the distance travelled is
//! `d(u) = L·(c·u + (1 − c)·u²)`, `u = (t − tᵢ)/Δt`, with `c = vᵢ·Δt/L` clamped to `[0, 2]`:
//! the reference leaves waypoint `i` at its planned speed `vᵢ`, accelerates or decelerates
//! uniformly, and arrives exactly on time (at speed `(2 − c)·L/Δt`, which is `vᵢ₊₁` when the
//! planner's speeds are consistent). `d` is monotone for every `c` in `[0, 2]`.
//! Before the first waypoint the reference waits there; after the last it stays there.

use crate::geometry::{Vec3, ZERO3};
use crate::mission::Waypoint;

/// Where the reference is relative to the route.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Phase {
    /// Before the first waypoint's time.
    Before,
    /// On the leg starting at the given waypoint index.
    OnLeg(u16),
    /// At or after the last waypoint's time.
    After,
}

/// The reference point at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RefPoint {
    /// Position, local ENU metres.
    pub pos: Vec3,
    /// Velocity, m/s.
    pub vel: Vec3,
    /// Phase along the route.
    pub phase: Phase,
}

/// Reference generator with a leg cursor, so that a step costs O(1) when time moves forward
/// (and O(n) at worst when it jumps).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reference {
    cursor: usize,
}

impl Reference {
    /// A generator positioned at the first leg.
    pub const fn new() -> Self {
        Self { cursor: 0 }
    }

    /// The reference at time `t` along `route`. An empty route gives the origin at rest.
    pub fn at(&mut self, route: &[Waypoint], t: f32) -> RefPoint {
        let (Some(first), Some(last)) = (route.first(), route.last()) else {
            return RefPoint {
                pos: ZERO3,
                vel: ZERO3,
                phase: Phase::Before,
            };
        };
        // NaN time is treated as "before the route": the reference waits.
        if t.is_nan() || t < first.t || route.len() == 1 {
            return RefPoint {
                pos: first.pos,
                vel: ZERO3,
                phase: if route.len() == 1 && t >= first.t {
                    Phase::After
                } else {
                    Phase::Before
                },
            };
        }
        if t >= last.t {
            self.cursor = route.len() - 2;
            return RefPoint {
                pos: last.pos,
                vel: ZERO3,
                phase: Phase::After,
            };
        }
        // Move the cursor to the leg with t_i <= t < t_{i+1}.
        let mut i = self.cursor.min(route.len() - 2);
        while i > 0 && route.get(i).is_some_and(|w| t < w.t) {
            i -= 1;
        }
        while route.get(i + 1).is_some_and(|w| t >= w.t) {
            i += 1;
        }
        self.cursor = i;
        let (Some(a), Some(b)) = (route.get(i), route.get(i + 1)) else {
            return RefPoint {
                pos: last.pos,
                vel: ZERO3,
                phase: Phase::After,
            };
        };
        let (pos, vel) = leg_point(a, b, t);
        RefPoint {
            pos,
            vel,
            phase: Phase::OnLeg(u16::try_from(i).unwrap_or(u16::MAX)),
        }
    }
}

/// Position and velocity at time `t` on the leg `a → b` (`a.t ≤ t ≤ b.t`, `a.t < b.t`).
pub fn leg_point(a: &Waypoint, b: &Waypoint, t: f32) -> (Vec3, Vec3) {
    let dt = b.t - a.t;
    let delta = b.pos - a.pos;
    let len = delta.norm();
    if dt <= 0.0 || len <= 1e-6 {
        return (b.pos, ZERO3);
    }
    let u = ((t - a.t) / dt).clamp(0.0, 1.0);
    let c = (a.speed * dt / len).clamp(0.0, 2.0);
    let frac = c * u + (1.0 - c) * u * u;
    let rate = (c + 2.0 * (1.0 - c) * u) / dt; // d(frac)/dt
    (a.pos + delta * frac, delta * rate)
}
