//! Independent checks of a built roadmap (shared by the roadmap_* tests). Nothing here calls the
//! planner's geometry code: distances are recomputed from scratch with exact point–segment and
//! segment–segment formulas over a uniform-grid index of the obstacle segments.
//!
//! Tolerances: distances to the ORIGINAL obstacles must be >= et1 - 1e-6 m (the buffer is
//! conservative, so no snapping allowance is needed); reported clearances (to the buffered
//! obstacles and the area boundary) must match recomputed ones within one grid unit + 1e-6 m,
//! because the planner measures against the buffer snapped to its grid.

#![allow(dead_code)]

use sortie_planner::map::MapData;
use sortie_planner::roadmap::{self, admissible_turns};
use sortie_planner::roadmap::{RoadmapBuild, RoadmapParams};
use std::collections::HashMap;

type P = [f64; 2];

fn d(p: P, q: P) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Distance from point `p` to segment `a`–`b`, metres.
pub fn point_segment_distance(p: P, a: P, b: P) -> f64 {
    pt_seg(p, a, b)
}

fn pt_seg(p: P, a: P, b: P) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    if l2 == 0.0 {
        return d(p, a);
    }
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0);
    d(p, [a[0] + t * dx, a[1] + t * dy])
}

fn orient(a: P, b: P, c: P) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn seg_seg(a: P, b: P, c: P, e: P) -> f64 {
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, e),
        orient(c, e, a),
        orient(c, e, b),
    );
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return 0.0;
    }
    pt_seg(a, c, e)
        .min(pt_seg(b, c, e))
        .min(pt_seg(c, a, b))
        .min(pt_seg(e, a, b))
}

/// Uniform grid of segments.
pub struct SegIndex {
    cell: f64,
    segs: Vec<[P; 2]>,
    grid: HashMap<(i64, i64), Vec<u32>>,
}

impl SegIndex {
    pub fn new(segs: Vec<[P; 2]>, cell: f64) -> Self {
        let mut grid: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        for (i, s) in segs.iter().enumerate() {
            let (x0, x1) = (s[0][0].min(s[1][0]), s[0][0].max(s[1][0]));
            let (y0, y1) = (s[0][1].min(s[1][1]), s[0][1].max(s[1][1]));
            for cx in (x0 / cell).floor() as i64..=(x1 / cell).floor() as i64 {
                for cy in (y0 / cell).floor() as i64..=(y1 / cell).floor() as i64 {
                    grid.entry((cx, cy)).or_default().push(i as u32);
                }
            }
        }
        SegIndex { cell, segs, grid }
    }

    /// Minimum distance from segment `a–b` to the indexed segments within `radius` (or
    /// `f64::INFINITY` if none is that close).
    pub fn min_dist(&self, a: P, b: P, radius: f64) -> f64 {
        let c = self.cell;
        let (x0, x1) = (a[0].min(b[0]) - radius, a[0].max(b[0]) + radius);
        let (y0, y1) = (a[1].min(b[1]) - radius, a[1].max(b[1]) + radius);
        let mut best = f64::INFINITY;
        for cx in (x0 / c).floor() as i64..=(x1 / c).floor() as i64 {
            for cy in (y0 / c).floor() as i64..=(y1 / c).floor() as i64 {
                if let Some(list) = self.grid.get(&(cx, cy)) {
                    for &i in list {
                        let s = self.segs[i as usize];
                        best = best.min(seg_seg(a, b, s[0], s[1]));
                    }
                }
            }
        }
        best
    }
}

fn rings_of(p: &geo::Polygon<f64>) -> Vec<Vec<P>> {
    std::iter::once(p.exterior())
        .chain(p.interiors())
        .map(|r| r.coords().map(|c| [c.x, c.y]).collect())
        .collect()
}

fn ring_segments(rings: &[Vec<P>]) -> Vec<[P; 2]> {
    rings
        .iter()
        .flat_map(|r| r.windows(2).map(|w| [w[0], w[1]]))
        .collect()
}

fn inside_rings(rings: &[Vec<P>], p: P) -> bool {
    let mut inside = false;
    for r in rings {
        for w in r.windows(2) {
            let (a, b) = (w[0], w[1]);
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if x > p[0] {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

/// What the checks measured.
#[derive(Debug, Default)]
pub struct Report {
    /// Smallest distance from any edge to any original obstacle, metres.
    pub min_obstacle_distance: f64,
    /// Largest |reported − recomputed| edge clearance, metres.
    pub max_edge_clearance_error: f64,
    /// Largest |reported − recomputed| node clearance, metres.
    pub max_node_clearance_error: f64,
}

/// Checks every invariant (and, with a length limit, [`check_split`]); panics with a message naming the edge or node that breaks one.
pub fn check(map: &MapData, b: &RoadmapBuild, et1: f64, params: &RoadmapParams) -> Report {
    let tol_obstacle = 1e-6;
    let tol_clear = params.grid_m + 1e-6;
    let r = &b.roadmap;
    // Graph integrity.
    for (i, e) in r.edges.iter().enumerate() {
        assert!(e.polyline.len() >= 2, "edge {i} has < 2 points");
        assert!(
            d(e.polyline[0], r.nodes[e.a as usize].pos) < 1e-9,
            "edge {i} start"
        );
        assert!(
            d(*e.polyline.last().unwrap(), r.nodes[e.b as usize].pos) < 1e-9,
            "edge {i} end"
        );
        let len: f64 = e.polyline.windows(2).map(|w| d(w[0], w[1])).sum();
        assert!(
            (len - e.length).abs() < 1e-6 * (1.0 + len),
            "edge {i} length"
        );
        assert!(
            e.clearance > 0.0,
            "edge {i} touches (clearance {})",
            e.clearance
        );
    }
    // 1. Every edge at least et1 from every original obstacle.
    let obstacle_rings: Vec<Vec<Vec<P>>> =
        map.obstacles.iter().map(|o| rings_of(&o.polygon)).collect();
    let obs_segs: Vec<[P; 2]> = obstacle_rings
        .iter()
        .flat_map(|r| ring_segments(r))
        .collect();
    let obs_index = SegIndex::new(obs_segs, 10.0);
    let bboxes: Vec<[f64; 4]> = obstacle_rings
        .iter()
        .map(|r| {
            r[0].iter().fold(
                [
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                ],
                |b, p| {
                    [
                        b[0].min(p[0]),
                        b[1].min(p[1]),
                        b[2].max(p[0]),
                        b[3].max(p[1]),
                    ]
                },
            )
        })
        .collect();
    let mut rep = Report {
        min_obstacle_distance: f64::INFINITY,
        ..Report::default()
    };
    for (i, e) in r.edges.iter().enumerate() {
        for w in e.polyline.windows(2) {
            let m = obs_index.min_dist(w[0], w[1], et1);
            assert!(
                m >= et1 - tol_obstacle,
                "edge {i} passes {m} m from an original obstacle (< et1 = {et1})"
            );
            rep.min_obstacle_distance = rep.min_obstacle_distance.min(m);
        }
        let p = e.polyline[0];
        for (k, bb) in bboxes.iter().enumerate() {
            if p[0] >= bb[0] && p[0] <= bb[2] && p[1] >= bb[1] && p[1] <= bb[3] {
                assert!(
                    !inside_rings(&obstacle_rings[k], p),
                    "edge {i} lies inside obstacle {}",
                    map.obstacles[k].id
                );
            }
        }
    }
    // 2. No edge crosses or enters a buffered obstacle; clearances match.
    let [w, s, e_, n] = map.area;
    let mut buf_segs: Vec<[P; 2]> = b
        .buffered
        .iter()
        .flat_map(|p| ring_segments(&rings_of(p)))
        .collect();
    let buffered_rings: Vec<Vec<Vec<P>>> = b.buffered.iter().map(rings_of).collect();
    buf_segs.extend([
        [[w, s], [e_, s]],
        [[e_, s], [e_, n]],
        [[e_, n], [w, n]],
        [[w, n], [w, s]],
    ]);
    let buf_index = SegIndex::new(buf_segs, 10.0);
    for (i, e) in r.edges.iter().enumerate() {
        let mut recomputed = f64::INFINITY;
        for wd in e.polyline.windows(2) {
            let m = buf_index.min_dist(wd[0], wd[1], e.clearance + tol_clear);
            recomputed = recomputed.min(m);
            assert!(
                m >= e.clearance - tol_clear,
                "edge {i}: a buffered obstacle is {m} m away, reported clearance {}",
                e.clearance
            );
        }
        assert!(
            recomputed <= e.clearance + tol_clear,
            "edge {i}: nearest buffered obstacle {recomputed} m, reported clearance {}",
            e.clearance
        );
        rep.max_edge_clearance_error = rep
            .max_edge_clearance_error
            .max((recomputed - e.clearance).abs());
        let p = e.polyline[e.polyline.len() / 2];
        assert!(
            p[0] > w && p[0] < e_ && p[1] > s && p[1] < n,
            "edge {i} leaves the area"
        );
        for (k, rings) in buffered_rings.iter().enumerate() {
            assert!(
                !inside_rings(rings, p),
                "edge {i} lies inside buffered polygon {k}"
            );
        }
    }
    for (i, nd) in r.nodes.iter().enumerate() {
        let m = buf_index.min_dist(nd.pos, nd.pos, nd.clearance + tol_clear);
        assert!(
            (m - nd.clearance).abs() <= tol_clear,
            "node {i}: nearest buffered obstacle {m} m, reported clearance {}",
            nd.clearance
        );
        rep.max_node_clearance_error = rep.max_node_clearance_error.max((m - nd.clearance).abs());
    }
    if params.max_edge_length_m > 0.0 {
        check_split("roadmap", map, et1, params, b);
    }
    rep
}

/// The cuts of long edges, against the same roadmap built without a length limit: every edge
/// within the limit (unless reported unsplit), one node and one edge per cut, same total length,
/// same turns plus two admissible straight-through turns per cut.
pub fn check_split(name: &str, m: &MapData, et1: f64, params: &RoadmapParams, b: &RoadmapBuild) {
    let r = &b.roadmap;
    let s = &b.stats;
    // Edges over the limit: only those reported as unsplit (no admissible cut point).
    let long = r
        .edges
        .iter()
        .filter(|e| e.length > params.max_edge_length_m + 1e-9)
        .count();
    assert!(
        long <= s.long_edges_unsplit,
        "{name}: {long} edges longer than {} m",
        params.max_edge_length_m
    );
    let unlimited = RoadmapParams {
        max_edge_length_m: 0.0,
        ..params.clone()
    };
    let u = roadmap::build(m, et1, &unlimited).unwrap().roadmap;
    // A closed loop loses its second node (the merged vertex) before being cut.
    let lc = s.loops_closed;
    assert_eq!(r.nodes.len() + lc, u.nodes.len() + s.split_nodes, "{name}");
    assert_eq!(r.edges.len() + lc, u.edges.len() + s.split_nodes, "{name}");
    assert!(
        r.edges.iter().all(|e| e.a != e.b),
        "{name}: a self-loop edge"
    );
    let total = |r: &roadmap::Roadmap| r.edges.iter().map(|e| e.length).sum::<f64>();
    assert!(
        (total(r) - total(&u)).abs() <= 1e-6 * total(&u).max(1.0),
        "{name}: total length {} vs {}",
        total(r),
        total(&u)
    );
    // Every cut is an admissible straight-through node for the turn profile.
    let prof = (
        params.turn_vmin_mps,
        params.turn_vmax_mps,
        params.turn_amax_mps2,
    );
    let (_, ts) = admissible_turns(r, prof.0, prof.1, prof.2);
    let (_, tu) = admissible_turns(&u, prof.0, prof.1, prof.2);
    // (the vertex removed by closing a loop had two admissible turns: the merge checked them)
    assert_eq!(ts.turns + 2 * lc, tu.turns + 2 * s.split_nodes, "{name}");
    assert_eq!(
        ts.admissible + 2 * lc,
        tu.admissible + 2 * s.split_nodes,
        "{name}"
    );
    assert_eq!(ts.blocked_nodes, tu.blocked_nodes, "{name}");
}
