//! Timed schedules: a vehicle's tour expanded into its roadmap path, with arrival time, speed,
//! altitude and corridor half-width at every waypoint.
//!
//! The path is the concatenation of the recovered shortest paths between consecutive tour stops
//! (base → targets → base). Its geometry is the roadmap's edge polylines; interior polyline
//! vertices of an edge (discretised Voronoi arcs) are thinned by a Douglas–Peucker pass whose
//! tolerance never exceeds half the edge's clearance, so the flown line stays inside the free
//! space the buffer guarantees (the corridor half-width is reduced by the tolerance used).
//! Node vertices (turns, targets) are always kept. The speed profile of the timing stage then
//! gives the time and speed at each remaining vertex; between two waypoints the onboard reference
//! moves linearly in time, and so does the [`Track`] used for deconfliction, so both see the same
//! trajectory.

use serde::Serialize;

use crate::deconflict::{Track, TrackPoint};
use crate::roadmap::{EdgeId, NodeId, Roadmap};

/// A roadmap path: `nodes.len() == edges.len() + 1`, `edges[k]` joins `nodes[k]` and
/// `nodes[k + 1]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RoadPath {
    /// Nodes in flight order.
    pub nodes: Vec<NodeId>,
    /// Edges between consecutive nodes.
    pub edges: Vec<EdgeId>,
}

impl RoadPath {
    /// Appends `next` (which must start where this path ends).
    pub fn extend(&mut self, next: &RoadPath) -> Result<(), String> {
        match (self.nodes.last(), next.nodes.first()) {
            (None, _) => {
                *self = next.clone();
                Ok(())
            }
            (Some(a), Some(b)) if a == b => {
                self.nodes.extend_from_slice(&next.nodes[1..]);
                self.edges.extend_from_slice(&next.edges);
                Ok(())
            }
            (Some(a), Some(b)) => Err(format!("path ends at node {a} but the next starts at {b}")),
            (Some(_), None) => Ok(()),
        }
    }

    /// The same path flown backwards.
    pub fn reversed(&self) -> RoadPath {
        RoadPath {
            nodes: self.nodes.iter().rev().copied().collect(),
            edges: self.edges.iter().rev().copied().collect(),
        }
    }
}

/// The polyline of a path with what the speed profile and the corridor need.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PathGeometry {
    /// Vertices, local ENU metres.
    pub points: Vec<[f64; 2]>,
    /// Speed cap at each vertex, m/s (`INFINITY` = none).
    pub caps: Vec<f64>,
    /// Roadmap node at each vertex (`None` for interior polyline vertices).
    pub node: Vec<Option<NodeId>>,
    /// Clearance of the edge each segment belongs to (one per segment), metres.
    pub leg_clearance: Vec<f64>,
    /// How far each segment may deviate from the roadmap's polyline (simplification), metres.
    pub leg_deviation: Vec<f64>,
}

/// Builds the geometry of a path. `turn_cap(alpha)` is the speed cap at an interior node with
/// turn angle `alpha` (`INFINITY` when flown straight through), as the timing stage defines it.
pub fn path_geometry<F>(roadmap: &Roadmap, path: &RoadPath, mut turn_cap: F) -> PathGeometry
where
    F: FnMut(f64) -> f64,
{
    let mut g = PathGeometry::default();
    let Some(&first) = path.nodes.first() else {
        return g;
    };
    g.points.push(roadmap.nodes[first as usize].pos);
    g.caps.push(f64::INFINITY);
    g.node.push(Some(first));
    for (k, &eid) in path.edges.iter().enumerate() {
        let e = &roadmap.edges[eid as usize];
        let forward = e.a == path.nodes[k];
        let n = e.polyline.len();
        for j in 1..n {
            let p = if forward {
                e.polyline[j]
            } else {
                e.polyline[n - 1 - j]
            };
            g.points.push(p);
            g.caps.push(f64::INFINITY);
            g.node.push(None);
            g.leg_clearance.push(e.clearance);
            g.leg_deviation.push(0.0);
        }
        if let Some(last) = g.node.last_mut() {
            *last = Some(path.nodes[k + 1]);
        }
        if k + 1 < path.edges.len() {
            let alpha = roadmap.turn_angle(eid, path.nodes[k + 1], path.edges[k + 1]);
            if let Some(c) = g.caps.last_mut() {
                *c = turn_cap(alpha);
            }
        }
    }
    g
}

/// Thins interior polyline vertices (no node, no cap) with a per-edge tolerance of
/// `min(max_tolerance, clearance / 2)`; drops zero-length segments.
pub fn simplify(g: &PathGeometry, max_tolerance: f64) -> PathGeometry {
    let mut out = PathGeometry::default();
    let n = g.points.len();
    if n == 0 {
        return out;
    }
    // Split at kept vertices (nodes and capped vertices) and simplify each run.
    let keep_always =
        |i: usize| i == 0 || i == n - 1 || g.node[i].is_some() || g.caps[i].is_finite();
    out.points.push(g.points[0]);
    out.caps.push(g.caps[0]);
    out.node.push(g.node[0]);
    let mut start = 0;
    for i in 1..n {
        if !keep_always(i) {
            continue;
        }
        // Segments start..i all belong to one edge (no node in between).
        let clearance = g.leg_clearance[start..i]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let tol = max_tolerance.min(0.5 * clearance).max(0.0);
        let mut keep = vec![false; i - start + 1];
        keep[0] = true;
        keep[i - start] = true;
        douglas_peucker(&g.points[start..=i], tol, &mut keep);
        let deviation = if keep.iter().all(|k| *k) { 0.0 } else { tol };
        for (j, &kept) in keep.iter().enumerate().skip(1) {
            if !kept {
                continue;
            }
            let idx = start + j;
            let p = g.points[idx];
            let last = out.points[out.points.len() - 1];
            if (p[0] - last[0]).hypot(p[1] - last[1]) < 1e-3 {
                // Zero-length segment: merge, keeping the stricter cap and the node marker.
                let k = out.points.len() - 1;
                out.caps[k] = out.caps[k].min(g.caps[idx]);
                if g.node[idx].is_some() {
                    out.node[k] = g.node[idx];
                }
                continue;
            }
            out.points.push(p);
            out.caps.push(g.caps[idx]);
            out.node.push(g.node[idx]);
            out.leg_clearance.push(clearance);
            out.leg_deviation.push(deviation);
        }
        start = i;
    }
    out
}

/// Marks the vertices to keep so every dropped vertex is within `tol` of the kept polyline.
fn douglas_peucker(pts: &[[f64; 2]], tol: f64, keep: &mut [bool]) {
    let n = pts.len();
    if n < 3 {
        return;
    }
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (mut worst, mut at) = (0.0, a);
        for (i, p) in pts.iter().enumerate().take(b).skip(a + 1) {
            let d = point_segment_distance(*p, pts[a], pts[b]);
            if d > worst {
                worst = d;
                at = i;
            }
        }
        if worst > tol {
            keep[at] = true;
            stack.push((a, at));
            stack.push((at, b));
        }
    }
}

/// Distance from `p` to the segment `a`–`b`.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let s = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - s * dx).hypot(p[1] - a[1] - s * dy)
}

/// Time, speed and cumulative energy at one vertex, from the speed profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexTiming {
    /// Time since launch, s.
    pub t: f64,
    /// Ground speed, m/s.
    pub v: f64,
    /// Energy since launch, J.
    pub e: f64,
}

/// One timed waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimedWaypoint {
    /// Position, local ENU metres (`z` = altitude layer).
    pub pos: [f64; 3],
    /// Arrival time, mission seconds.
    pub t: f64,
    /// Planned ground speed here, m/s.
    pub speed: f64,
    /// Corridor half-width of the leg that starts here, metres.
    pub half_width: f64,
    /// Roadmap node at this waypoint, if any.
    pub node: Option<NodeId>,
}

/// One vehicle's timed schedule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Schedule {
    /// Vehicle index (0-based).
    pub vehicle: usize,
    /// Flown against the tour solver's direction.
    pub reversed: bool,
    /// Altitude layer index and its altitude, metres.
    pub layer: usize,
    /// Altitude of the layer, metres above the origin's ground.
    pub altitude_m: f64,
    /// Launch time, mission seconds.
    pub launch_t: f64,
    /// Targets in visit order (roadmap node ids, without the base).
    pub visits: Vec<NodeId>,
    /// Waypoints.
    pub waypoints: Vec<TimedWaypoint>,
    /// Tour time (launch to landing), s.
    pub tour_time_s: f64,
    /// Length, metres.
    pub length_m: f64,
    /// Energy, joules.
    pub energy_j: f64,
}

impl Schedule {
    /// The trajectory as a piecewise-linear track.
    pub fn track(&self) -> Track {
        Track {
            points: self
                .waypoints
                .iter()
                .map(|w| TrackPoint { t: w.t, pos: w.pos })
                .collect(),
        }
    }
}

/// Parameters to time a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingSpec {
    /// Vehicle index.
    pub vehicle: usize,
    /// Reversed direction flag (for the record).
    pub reversed: bool,
    /// Layer index.
    pub layer: usize,
    /// Layer altitude, metres.
    pub altitude_m: f64,
    /// Launch time, s.
    pub launch_t: f64,
    /// Added to each leg's clearance to give the corridor half-width (see `mission.rs`).
    pub half_width_extra_m: f64,
}

/// Builds the schedule from a (simplified) geometry and the speed profile at its vertices.
pub fn build(
    g: &PathGeometry,
    timing: &[VertexTiming],
    visits: Vec<NodeId>,
    spec: TimingSpec,
) -> Result<Schedule, String> {
    if g.points.len() < 2 || timing.len() != g.points.len() {
        return Err(format!(
            "vehicle {}: path of {} vertices with {} timings",
            spec.vehicle + 1,
            g.points.len(),
            timing.len()
        ));
    }
    let mut waypoints: Vec<TimedWaypoint> = Vec::with_capacity(g.points.len());
    let mut length = 0.0;
    for (i, p) in g.points.iter().enumerate() {
        let half_width = if i + 1 < g.points.len() {
            (g.leg_clearance[i] - g.leg_deviation[i]).max(0.0) + spec.half_width_extra_m
        } else {
            g.leg_clearance[i - 1] + spec.half_width_extra_m
        };
        if i > 0 {
            let q = g.points[i - 1];
            length += (p[0] - q[0]).hypot(p[1] - q[1]);
        }
        let t = spec.launch_t + timing[i].t;
        if let Some(prev) = waypoints.last()
            && t <= prev.t
        {
            return Err(format!(
                "vehicle {}: waypoint {i} time {t} s does not increase",
                spec.vehicle + 1
            ));
        }
        waypoints.push(TimedWaypoint {
            pos: [p[0], p[1], spec.altitude_m],
            t,
            speed: timing[i].v,
            half_width,
            node: g.node[i],
        });
    }
    let last = timing[timing.len() - 1];
    Ok(Schedule {
        vehicle: spec.vehicle,
        reversed: spec.reversed,
        layer: spec.layer,
        altitude_m: spec.altitude_m,
        launch_t: spec.launch_t,
        visits,
        waypoints,
        tour_time_s: last.t - timing[0].t,
        length_m: length,
        energy_j: last.e,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roadmap::{Edge, Node};

    fn map() -> Roadmap {
        let n = |x, y| Node {
            pos: [x, y],
            clearance: 10.0,
        };
        // 0 -(arc)- 1 - 2, the arc bulging slightly north.
        let arc: Vec<[f64; 2]> = (0..=10)
            .map(|i| {
                let x = i as f64 * 10.0;
                [x, 0.05 * (x * (100.0 - x)) / 100.0]
            })
            .collect();
        Roadmap::new(
            vec![n(0.0, 0.0), n(100.0, 0.0), n(100.0, 50.0)],
            vec![
                Edge {
                    a: 0,
                    b: 1,
                    polyline: arc,
                    length: 100.0,
                    clearance: 4.0,
                },
                Edge {
                    a: 2,
                    b: 1,
                    polyline: vec![[100.0, 50.0], [100.0, 0.0]],
                    length: 50.0,
                    clearance: 6.0,
                },
            ],
        )
    }

    #[test]
    fn geometry_follows_edges_in_either_direction_and_caps_turns() {
        let r = map();
        let p = RoadPath {
            nodes: vec![0, 1, 2],
            edges: vec![0, 1],
        };
        let g = path_geometry(&r, &p, |_| 5.0);
        assert_eq!(g.points.len(), 12);
        assert_eq!(g.points[11], [100.0, 50.0]);
        assert_eq!(g.node[10], Some(1));
        assert_eq!(g.caps[10], 5.0);
        assert_eq!(g.leg_clearance[10], 6.0);
        let back = path_geometry(&r, &p.reversed(), |_| 5.0);
        assert_eq!(back.points[0], [100.0, 50.0]);
        assert_eq!(back.points[11], [0.0, 0.0]);
    }

    #[test]
    fn simplification_stays_within_half_the_clearance() {
        let r = map();
        let p = RoadPath {
            nodes: vec![0, 1, 2],
            edges: vec![0, 1],
        };
        let g = path_geometry(&r, &p, |_| 5.0);
        let s = simplify(&g, 10.0);
        assert!(s.points.len() < g.points.len());
        // Every original vertex lies within the tolerance (clearance 4 / 2) of the simplified line.
        for q in &g.points {
            let d = s
                .points
                .windows(2)
                .map(|w| point_segment_distance(*q, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 2.0 + 1e-9, "{d}");
        }
        assert!(s.node.contains(&Some(1)) && s.node.contains(&Some(2)));
        assert_eq!(s.leg_clearance.len() + 1, s.points.len());
    }

    #[test]
    fn schedule_times_are_offset_by_launch_and_must_increase() {
        let r = map();
        let p = RoadPath {
            nodes: vec![2, 1],
            edges: vec![1],
        };
        let g = path_geometry(&r, &p, |_| 5.0);
        let timing = [
            VertexTiming {
                t: 0.0,
                v: 0.0,
                e: 0.0,
            },
            VertexTiming {
                t: 6.0,
                v: 0.0,
                e: 100.0,
            },
        ];
        let spec = TimingSpec {
            vehicle: 0,
            reversed: false,
            layer: 0,
            altitude_m: 30.0,
            launch_t: 4.0,
            half_width_extra_m: 7.75,
        };
        let s = build(&g, &timing, vec![1], spec).unwrap();
        assert_eq!(s.waypoints[1].t, 10.0);
        assert_eq!(s.waypoints[0].half_width, 13.75);
        assert_eq!(s.length_m, 50.0);
        assert_eq!(s.track().points[1].pos, [100.0, 0.0, 30.0]);
        let bad = [timing[0], timing[0]];
        assert!(build(&g, &bad, vec![], spec).is_err());
    }
}
