//! The planned route as the harness measures it: the waypoint polyline in `f64`, a distance grid
//! for the cross-track error (distance of the true position to the *whole* planned polyline,
//! horizontally), and waypoint passage detection for arrival-time errors.

use crate::grid::{Segment, SegmentGrid};
use crate::math::{V3, dot, from_f32, norm, norm_xy, sub};

/// Cell size of the route distance grid, metres.
const ROUTE_CELL: f64 = 4.0;

/// Precomputed geometry of one planned route (shared by every run of the same mission).
#[derive(Debug, Clone)]
pub struct RouteGeometry {
    points: Vec<V3>,
    times: Vec<f64>,
    grid: SegmentGrid,
}

impl RouteGeometry {
    /// Builds the geometry from waypoint positions and planned arrival times; cross-track errors
    /// beyond `cap` metres are reported as `cap`.
    pub fn new(points: Vec<V3>, times: Vec<f64>, cap: f64) -> Self {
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
            grid,
        }
    }

    /// From the core's waypoints.
    pub fn from_waypoints(route: &[sortie_core::mission::Waypoint], cap: f64) -> Self {
        let points = route.iter().map(|w| from_f32(w.pos)).collect();
        let times = route.iter().map(|w| f64::from(w.t)).collect();
        Self::new(points, times, cap)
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
/// zero-length leg (a hold at one place) is passed together with the previous waypoint.
#[derive(Debug, Clone, Default)]
pub struct Passage {
    next: usize,
}

impl Passage {
    /// Index of the next waypoint to pass.
    pub fn next(&self) -> usize {
        self.next
    }

    /// Records every waypoint passed at time `t` at position `p` into `errors` (actual − planned
    /// time). `errors` has one slot per waypoint.
    #[inline]
    pub fn update(&mut self, route: &RouteGeometry, p: V3, t: f64, errors: &mut [f64]) {
        let pts = &route.points;
        while self.next < pts.len() {
            let j = self.next;
            let passed = if j == 0 {
                true
            } else {
                let a = pts[j - 1];
                let d = sub(pts[j], a);
                let rel = sub(p, a);
                let h = norm_xy(d);
                if h > 1e-3 {
                    (rel[0] * d[0] + rel[1] * d[1]) >= h * h
                } else {
                    let l = norm(d);
                    l <= 1e-3 || dot(rel, d) >= l * l
                }
            };
            if !passed {
                break;
            }
            if let (Some(e), Some(tp)) = (errors.get_mut(j), route.times.get(j)) {
                *e = t - tp;
            }
            self.next += 1;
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
        RouteGeometry::new(pts, vec![0.0, 5.0, 10.0, 12.0, 17.0], 30.0)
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
}
