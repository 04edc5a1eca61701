//! The planned route as the harness measures it: the waypoint polyline in `f64`, a distance grid
//! for the cross-track error (distance of the true position to the *whole* planned polyline,
//! horizontally), and waypoint passage detection for arrival-time errors.

use crate::grid::{Segment, SegmentGrid};
use crate::math::{V3, dot, from_f32, sub};

/// Cell size of the route distance grid, metres.
const ROUTE_CELL: f64 = 4.0;

/// Precomputed geometry of one planned route (shared by every run of the same mission).
#[derive(Debug, Clone)]
pub struct RouteGeometry {
    points: Vec<V3>,
    times: Vec<f64>,
    /// Per waypoint `k ≥ 1`: lateral capture distance of leg `k−1 → k` for look-ahead passages.
    gates: Vec<f64>,
    /// Per waypoint `k ≥ 1`: 1 / length of leg `k−1 → k` (horizontal if it has a horizontal
    /// part, else 3D); 0 for waypoint 0 and zero-length legs.
    inv_lens: Vec<f64>,
    grid: SegmentGrid,
}

/// Smallest lateral capture distance for a look-ahead passage, m.
const MIN_GATE: f64 = 5.0;

/// How many waypoints past the next one a passage may be detected (corner cutting).
const LOOK_AHEAD: usize = 4;

impl RouteGeometry {
    /// Builds the geometry from waypoint positions, planned arrival times and corridor
    /// half-widths (of the leg starting at each waypoint); cross-track errors beyond `cap` metres
    /// are reported as `cap`.
    pub fn new(points: Vec<V3>, times: Vec<f64>, half_widths: &[f64], cap: f64) -> Self {
        let gates = (0..points.len())
            .map(|k| {
                k.checked_sub(1)
                    .and_then(|i| half_widths.get(i))
                    .map_or(MIN_GATE, |h| h.max(MIN_GATE))
            })
            .collect();
        let inv_lens = (0..points.len())
            .map(|k| {
                let (Some(a), Some(b)) =
                    (k.checked_sub(1).and_then(|i| points.get(i)), points.get(k))
                else {
                    return 0.0;
                };
                let d = sub(*b, *a);
                let h = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let l = if h * h > 1e-6 { h } else { dot(d, d).sqrt() };
                if l * l > 1e-6 { 1.0 / l } else { 0.0 }
            })
            .collect();
        let mut segs: Vec<Segment> = points
            .windows(2)
            .map(|w| Segment {
                a: [w[0][0], w[0][1]],
                b: [w[1][0], w[1][1]],
                owner: 0,
            })
            .collect();
        if segs.is_empty()
            && let Some(p) = points.first()
        {
            segs.push(Segment {
                a: [p[0], p[1]],
                b: [p[0], p[1]],
                owner: 0,
            });
        }
        let grid = SegmentGrid::new(&segs, false, ROUTE_CELL, cap);
        Self {
            points,
            times,
            gates,
            inv_lens,
            grid,
        }
    }

    /// From the core's waypoints.
    pub fn from_waypoints(route: &[sortie_core::mission::Waypoint], cap: f64) -> Self {
        let points = route.iter().map(|w| from_f32(w.pos)).collect();
        let times = route.iter().map(|w| f64::from(w.t)).collect();
        let widths: Vec<f64> = route.iter().map(|w| f64::from(w.half_width)).collect();
        Self::new(points, times, &widths, cap)
    }

    /// Waypoint positions.
    pub fn points(&self) -> &[V3] {
        &self.points
    }

    /// Planned arrival times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Horizontal distance of `p` to the planned polyline (clamped to the cap).
    #[inline]
    pub fn cross_track(&self, p: V3) -> f64 {
        self.grid.signed_distance([p[0], p[1]])
    }

    /// The cross-track clamp.
    pub fn cap(&self) -> f64 {
        self.grid.cap()
    }
}

/// Detects when the vehicle passes each waypoint in turn.
///
/// Waypoint 0 is reached at launch. Waypoint `j ≥ 1` is passed when the position's projection on
/// the leg `j−1 → j` reaches the leg's end (the vehicle crosses the plane through the waypoint
/// normal to the incoming leg; legs with a horizontal part use the horizontal projection). A
/// zero-length leg (a hold at one place) is passed together with the previous waypoint. A vehicle
/// that cuts a corner never crosses the corner's plane: so a later waypoint `k` (up to
/// [`LOOK_AHEAD`] ahead) also counts as passed when its plane is crossed within the leg's lateral
/// gate (its corridor half-width, at least 5 m), and the waypoints skipped over stay unreached.
#[derive(Debug, Clone, Default)]
pub struct Passage {
    next: usize,
}

impl Passage {
    /// Index of the next waypoint to pass.
    pub fn next(&self) -> usize {
        self.next
    }

    /// Where `p` is relative to the end of leg `k−1 → k`: how far past the waypoint's plane
    /// (negative: before it) and how far from the leg's line, metres. `None` for waypoint 0 and
    /// zero-length legs.
    #[inline]
    fn progress(route: &RouteGeometry, k: usize, p: V3) -> Option<(f64, f64)> {
        let pts = &route.points;
        let a = *pts.get(k.checked_sub(1)?)?;
        let (b, inv) = (*pts.get(k)?, *route.inv_lens.get(k)?);
        if inv == 0.0 {
            return None;
        }
        let d = sub(b, a);
        let rel = sub(p, a);
        if d[0] * d[0] + d[1] * d[1] > 1e-6 {
            let along = (rel[0] * d[0] + rel[1] * d[1]) * inv;
            let cross = (rel[0] * d[1] - rel[1] * d[0]) * inv;
            Some((along - 1.0 / inv, cross.abs()))
        } else {
            let along = dot(rel, d) * inv;
            Some((
                along - 1.0 / inv,
                (dot(rel, rel) - along * along).max(0.0).sqrt(),
            ))
        }
    }

    /// Records every waypoint passed at time `t` at position `p` into `errors` (actual − planned
    /// time). `errors` has one slot per waypoint.
    #[inline]
    pub fn update(&mut self, route: &RouteGeometry, p: V3, t: f64, errors: &mut [f64]) {
        let n = route.points.len();
        while self.next < n {
            let j = self.next;
            let hit = match Self::progress(route, j, p) {
                // Waypoint 0 (launch) and holds pass at once.
                None => Some(j),
                Some((ahead, _)) if ahead >= 0.0 => Some(j),
                // Look ahead only once within a gate's length of the corner: a vehicle that cut
                // it is flying the next legs from there.
                Some((ahead, _)) if ahead >= -route.gates.get(j).copied().unwrap_or(MIN_GATE) => {
                    (j + 1..n.min(j + 1 + LOOK_AHEAD)).find(|&k| {
                        Self::progress(route, k, p).is_some_and(|(ahead, lateral)| {
                            ahead >= 0.0
                                && lateral <= route.gates.get(k).copied().unwrap_or(MIN_GATE)
                        })
                    })
                }
                Some(_) => None,
            };
            let Some(k) = hit else {
                break;
            };
            if let (Some(e), Some(tp)) = (errors.get_mut(k), route.times.get(k)) {
                *e = t - tp;
            }
            self.next = k + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> RouteGeometry {
        let pts = vec![
            [0.0, 0.0, 30.0],
            [50.0, 0.0, 30.0],
            [50.0, 50.0, 30.0],
            [50.0, 50.0, 30.0],
            [0.0, 50.0, 30.0],
        ];
        RouteGeometry::new(pts, vec![0.0, 5.0, 10.0, 12.0, 17.0], &[10.0; 5], 30.0)
    }

    #[test]
    fn cross_track_to_the_whole_polyline() {
        let r = square();
        assert!((r.cross_track([25.0, 2.0, 0.0]) - 2.0).abs() < 1e-12);
        assert!((r.cross_track([25.0, 47.0, 0.0]) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn passage_in_order_with_holds() {
        let r = square();
        let mut p = Passage::default();
        let mut e = vec![f64::NAN; 5];
        p.update(&r, [0.0, 0.0, 30.0], 0.0, &mut e);
        assert_eq!(p.next(), 1);
        p.update(&r, [49.0, 0.5, 30.0], 4.9, &mut e);
        assert_eq!(p.next(), 1);
        p.update(&r, [50.2, 0.5, 30.0], 5.1, &mut e);
        assert_eq!(p.next(), 2);
        assert!((e[1] - 0.1).abs() < 1e-12);
        p.update(&r, [49.0, 50.5, 30.0], 10.2, &mut e);
        assert_eq!(p.next(), 4, "the hold waypoint passes with its predecessor");
        assert!((e[3] + 1.8).abs() < 1e-12);
    }

    #[test]
    fn a_cut_corner_is_skipped_not_blocking() {
        let r = square();
        let mut p = Passage::default();
        let mut e = vec![f64::NAN; 5];
        p.update(&r, [0.0, 0.0, 30.0], 0.0, &mut e);
        p.update(&r, [50.5, 0.0, 30.0], 5.0, &mut e);
        assert_eq!(p.next(), 2);
        // Turns left 2 m before the corner (50, 50): never reaches y = 50, but flies the top leg.
        p.update(&r, [49.0, 48.0, 30.0], 9.8, &mut e);
        assert_eq!(p.next(), 2);
        p.update(&r, [45.0, 49.0, 30.0], 10.4, &mut e);
        assert_eq!(p.next(), 2, "(45, 49) is not past the top leg's end yet");
        p.update(&r, [-0.5, 49.5, 30.0], 17.0, &mut e);
        assert_eq!(p.next(), 5);
        assert!(
            e[2].is_nan() && e[3].is_nan(),
            "the cut corner stays unreached"
        );
        assert!((e[4] - 0.0).abs() < 1e-12);
    }
}
