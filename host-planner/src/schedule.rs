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
use crate::roadmap::geom::point_segment;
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

/// Two paths that do not join: the second does not start where the first ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("path ends at node {end} but the next starts at {start}")]
pub struct PathJoinError {
    /// Where the first path ends.
    pub end: NodeId,
    /// Where the next one starts.
    pub start: NodeId,
}

impl RoadPath {
    /// Appends `next` (which must start where this path ends).
    pub fn extend(&mut self, next: &RoadPath) -> Result<(), PathJoinError> {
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
            (Some(&end), Some(&start)) => Err(PathJoinError { end, start }),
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

/// Caps the speed at every interior vertex by the curvature there: a heading change `θ`
/// between segments of lengths `l1`, `l2` is flown on an arc of radius
/// `R = ½·min(l1, l2) / tan(θ/2)`, at most `√(a_lat · R)`. Keeps the lateral acceleration of
/// curved edges (discretised Voronoi arcs) within what the vehicle can follow.
pub fn curvature_caps(g: &mut PathGeometry, a_lat: f64) {
    let n = g.points.len();
    for i in 1..n.saturating_sub(1) {
        let (p, q, r) = (g.points[i - 1], g.points[i], g.points[i + 1]);
        let (ux, uy) = (q[0] - p[0], q[1] - p[1]);
        let (vx, vy) = (r[0] - q[0], r[1] - q[1]);
        let (l1, l2) = (ux.hypot(uy), vx.hypot(vy));
        if l1 <= 0.0 || l2 <= 0.0 {
            continue;
        }
        let cos = ((ux * vx + uy * vy) / (l1 * l2)).clamp(-1.0, 1.0);
        let theta = cos.acos();
        if theta < 1e-3 {
            continue;
        }
        let radius = 0.5 * l1.min(l2) / (0.5 * theta).tan().max(1e-9);
        g.caps[i] = g.caps[i].min((a_lat * radius).sqrt());
    }
}

/// How U-turns are flown by a vehicle that cannot stop (fixed-wing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UTurnLoops {
    /// A node is a U-turn when the path turns by more than `180° − this` (radians).
    pub max_alpha: f64,
    /// Size `a` of the loop (it reaches `2a` from the node), at most this, metres.
    pub size_max_m: f64,
    /// Smallest usable loop size, metres; a tighter node keeps its bare U-turn (counted).
    pub size_min_m: f64,
    /// Room kept between the loop and the node's clearance circle, metres.
    pub margin_m: f64,
    /// Clearance a node needs for a U-turn at all (`et2(0) = b1 + 2·rmin`, docs/method.md, Road
    /// width et2), metres.
    pub need_clearance_m: f64,
}

/// Replaces each U-turn at a node by a small loop inside the node's clearance disk (every point
/// of that disk is free space): from the node `N` heading `d` with left normal `n`, the loop flies
/// `N + a(d + n)`, `N + 2a·n`, back to `N`, then out along the reversed edge — four turns of at
/// most 90° instead of one of 180°, which a vehicle with a minimum speed cannot fly on the spot.
/// Returns the number of U-turns whose loop does not fit the node's clearance with the margin.
pub fn insert_uturn_loops(
    g: &mut PathGeometry,
    roadmap: &Roadmap,
    loops: UTurnLoops,
    vmin: f64,
) -> usize {
    let mut tight = 0;
    let mut out = PathGeometry::default();
    let n = g.points.len();
    for i in 0..n {
        out.points.push(g.points[i]);
        out.caps.push(g.caps[i]);
        out.node.push(g.node[i]);
        let next_seg = |o: &mut PathGeometry, clearance: f64, deviation: f64| {
            o.leg_clearance.push(clearance);
            o.leg_deviation.push(deviation);
        };
        if i == 0 || i + 1 >= n {
            if i + 1 < n {
                next_seg(&mut out, g.leg_clearance[i], g.leg_deviation[i]);
            }
            continue;
        }
        let (p, q, r) = (g.points[i - 1], g.points[i], g.points[i + 1]);
        let (ux, uy) = (q[0] - p[0], q[1] - p[1]);
        let (vx, vy) = (r[0] - q[0], r[1] - q[1]);
        let (lu, lv) = (ux.hypot(uy), vx.hypot(vy));
        let is_uturn = lu > 0.0 && lv > 0.0 && {
            let cos = ((ux * vx + uy * vy) / (lu * lv)).clamp(-1.0, 1.0);
            // Heading change > 180° − max_alpha.
            cos.acos() > std::f64::consts::PI - loops.max_alpha
        };
        let node = g.node[i];
        if !is_uturn || node.is_none() {
            next_seg(&mut out, g.leg_clearance[i], g.leg_deviation[i]);
            continue;
        }
        let c = node.map_or(0.0, |nd| roadmap.nodes[nd as usize].clearance);
        // Always fly a loop (a bare reversal cannot be flown by a vehicle that cannot stop);
        // where the node is too tight for the turn circle the loop is the smallest one and is
        // counted, since it eats into the buffer's margin.
        let a = loops
            .size_max_m
            .min(0.5 * (c - loops.margin_m))
            .max(loops.size_min_m);
        if c < loops.need_clearance_m || 2.0 * a + loops.margin_m > c {
            tight += 1;
        }
        let (dx, dy) = (ux / lu, uy / lu);
        let (nx, ny) = (-dy, dx);
        let p1 = [q[0] + a * (dx + nx), q[1] + a * (dy + ny)];
        let p2 = [q[0] + 2.0 * a * nx, q[1] + 2.0 * a * ny];
        let loop_clearance = (c - 2.0 * a).max(0.0);
        for pt in [p1, p2, q] {
            next_seg(&mut out, loop_clearance, 0.0);
            out.points.push(pt);
            out.caps.push(vmin);
            out.node.push(None);
        }
        // The copy of N is where the original outgoing segment starts.
        next_seg(&mut out, g.leg_clearance[i], g.leg_deviation[i]);
    }
    *g = out;
    tight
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
            let d = point_segment(*p, pts[a], pts[b]);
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

/// One sample of the speed profile: between two samples the acceleration is constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSample {
    /// Distance along the path, m.
    pub s: f64,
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

/// Seconds a vehicle is taken to need between the ground and its layer at the base.
pub const GROUND_TRANSITION_S: f64 = 3.0;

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
    /// U-turns left without a turning loop (node clearance below `et2(0)`).
    pub tight_uturns: usize,
}

impl Schedule {
    /// The trajectory as a piecewise-linear track, with the climb out of and the descent into
    /// the base modelled as [`GROUND_TRANSITION_S`] seconds from / to the ground at the first /
    /// last waypoint, so that launches and landings at the shared base are separated in time
    /// whatever the layers.
    pub fn track(&self) -> Track {
        let mut points = Vec::with_capacity(self.waypoints.len() + 2);
        if let Some(f) = self.waypoints.first() {
            points.push(TrackPoint {
                t: f.t - GROUND_TRANSITION_S,
                pos: [f.pos[0], f.pos[1], 0.0],
            });
        }
        points.extend(
            self.waypoints
                .iter()
                .map(|w| TrackPoint { t: w.t, pos: w.pos }),
        );
        if let Some(l) = self.waypoints.last() {
            points.push(TrackPoint {
                t: l.t + GROUND_TRANSITION_S,
                pos: [l.pos[0], l.pos[1], 0.0],
            });
        }
        Track { points }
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

/// Why [`build`] could not time a path (the vehicle is 1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum BuildError {
    /// The geometry and its speed profile do not fit together.
    #[error("vehicle {vehicle}: path of {vertices} vertices with {vertex_samples} vertex samples")]
    BadGeometry {
        /// Vehicle.
        vehicle: usize,
        /// Path vertices.
        vertices: usize,
        /// Samples given for them.
        vertex_samples: usize,
    },
    /// The route's waypoints all fall at one moment.
    #[error("vehicle {vehicle}: the route has no duration")]
    NoDuration {
        /// Vehicle.
        vehicle: usize,
    },
}

/// Builds the schedule from a (simplified) geometry and its speed profile. Every profile sample
/// becomes a waypoint (path vertices and the points where the acceleration changes), so each leg
/// has a constant acceleration and the onboard reference (start speed + constant acceleration
/// per leg) reproduces the profile. `vertex_samples[i]` is the sample at path vertex `i`.
pub fn build(
    g: &PathGeometry,
    samples: &[ProfileSample],
    vertex_samples: &[usize],
    visits: Vec<NodeId>,
    spec: TimingSpec,
) -> Result<Schedule, BuildError> {
    let nv = g.points.len();
    if nv < 2 || vertex_samples.len() != nv || samples.is_empty() {
        return Err(BuildError::BadGeometry {
            vehicle: spec.vehicle + 1,
            vertices: nv,
            vertex_samples: vertex_samples.len(),
        });
    }
    let mut cum = vec![0.0; nv];
    for i in 1..nv {
        let (p, q) = (g.points[i - 1], g.points[i]);
        cum[i] = cum[i - 1] + (q[0] - p[0]).hypot(q[1] - p[1]);
    }
    let half = |seg: usize| {
        let seg = seg.min(nv - 2);
        (g.leg_clearance[seg] - g.leg_deviation[seg]).max(0.0) + spec.half_width_extra_m
    };
    let mut waypoints: Vec<TimedWaypoint> = Vec::with_capacity(samples.len());
    let mut seg = 0usize;
    for (k, smp) in samples.iter().enumerate() {
        // The segment this sample lies on: the last vertex whose sample index is ≤ k.
        while seg + 1 < nv && vertex_samples[seg + 1] <= k {
            seg += 1;
        }
        let at_vertex = vertex_samples[seg] == k;
        let pos = if at_vertex || seg + 1 >= nv {
            g.points[seg]
        } else {
            let (p, q) = (g.points[seg], g.points[seg + 1]);
            let l = cum[seg + 1] - cum[seg];
            let f = if l > 0.0 {
                ((smp.s - cum[seg]) / l).clamp(0.0, 1.0)
            } else {
                0.0
            };
            [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]
        };
        let t = spec.launch_t + smp.t;
        let wp = TimedWaypoint {
            pos: [pos[0], pos[1], spec.altitude_m],
            t,
            speed: smp.v,
            half_width: half(seg),
            node: if at_vertex { g.node[seg] } else { None },
        };
        let last_sample = k + 1 == samples.len();
        match waypoints.last_mut() {
            // Samples closer than 20 ms (e.g. a phase ending just at a vertex) become one
            // waypoint: one of the two is dropped whole (time and position together, so no leg
            // gets faster than the profile), keeping the node vertex, or the path's end. Such
            // short legs would not survive the core's f32 speed check.
            Some(prev) if t - prev.t < 0.02 => {
                if (wp.node.is_some() && prev.node.is_none()) || last_sample {
                    let keep_node = wp.node.or(prev.node);
                    *prev = TimedWaypoint {
                        node: keep_node,
                        ..wp
                    };
                }
            }
            _ => waypoints.push(wp),
        }
    }
    if waypoints.len() < 2 {
        return Err(BuildError::NoDuration {
            vehicle: spec.vehicle + 1,
        });
    }
    if let Some(last) = waypoints.last_mut() {
        last.node = g.node[nv - 1];
    }
    let last = samples[samples.len() - 1];
    Ok(Schedule {
        vehicle: spec.vehicle,
        reversed: spec.reversed,
        layer: spec.layer,
        altitude_m: spec.altitude_m,
        launch_t: spec.launch_t,
        visits,
        waypoints,
        tour_time_s: last.t - samples[0].t,
        length_m: cum[nv - 1],
        energy_j: last.e,
        tight_uturns: 0,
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
                .map(|w| point_segment(*q, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 2.0 + 1e-9, "{d}");
        }
        assert!(s.node.contains(&Some(1)) && s.node.contains(&Some(2)));
        assert_eq!(s.leg_clearance.len() + 1, s.points.len());
    }

    #[test]
    fn schedule_times_are_offset_by_launch_and_phase_points_become_waypoints() {
        let r = map();
        let p = RoadPath {
            nodes: vec![2, 1],
            edges: vec![1],
        };
        let g = path_geometry(&r, &p, |_| 5.0);
        // 50 m: accelerate 0→10 over 5 m (1 s), cruise 40 m (4 s), brake over 5 m (1 s).
        let smp = |s, t, v| ProfileSample {
            s,
            t,
            v,
            e: t * 10.0,
        };
        let samples = [
            smp(0.0, 0.0, 0.0),
            smp(5.0, 1.0, 10.0),
            smp(45.0, 5.0, 10.0),
            smp(50.0, 6.0, 0.0),
        ];
        let spec = TimingSpec {
            vehicle: 0,
            reversed: false,
            layer: 0,
            altitude_m: 30.0,
            launch_t: 4.0,
            half_width_extra_m: 7.75,
        };
        let s = build(&g, &samples, &[0, 3], vec![1], spec).unwrap();
        assert_eq!(s.waypoints.len(), 4);
        assert_eq!(s.waypoints[1].pos, [100.0, 45.0, 30.0]);
        assert_eq!(s.waypoints[1].node, None);
        assert_eq!(s.waypoints[3].t, 10.0);
        assert_eq!(s.waypoints[3].node, Some(1));
        assert_eq!(s.waypoints[0].half_width, 13.75);
        assert_eq!(s.length_m, 50.0);
        assert_eq!(s.track().points[4].pos, [100.0, 0.0, 30.0]);
        assert_eq!(s.track().points[5].pos, [100.0, 0.0, 0.0]);
        assert!(build(&g, &samples, &[0], vec![], spec).is_err());
    }
}
