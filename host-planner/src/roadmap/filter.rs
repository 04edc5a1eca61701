//! Filtering of the classified Voronoi edges into the roadmap graph (docs/method.md, Step 6:
//! filter).
//!
//! 1. keep edges in free space that do not touch the buffered obstacles (or the area boundary)
//!    and whose clearance exceeds `min_clearance`;
//! 2. drop edges that separate a polygon from itself: a connected set of edges whose two sites
//!    both belong to the same obstacle chain is dropped unless it joins the rest of the graph at
//!    two or more vertices (then it is a corridor between different obstacles' regions);
//! 3. merge chains of degree-2 vertices into polyline edges (where the bend is flyable) and drop
//!    dead-end edges shorter than `spur_max_length` (spurs toward concave corners and their
//!    stumps), repeatedly; optionally every dead end;
//! 4. split into connected components, keep the largest (or all);
//! 5. cut edges longer than `max_edge_length` into even pieces (see [`super::split`]).

use super::graph::{Edge, Node, Roadmap};
use super::split::{Chain, Cut, split, split_loop};
use super::voronoi::{EdgeClass, Site, Sites, VoronoiOut};
use std::collections::BTreeMap;

/// Counts of what each filter kept or dropped.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FilterStats {
    /// Voronoi vertices.
    pub voronoi_vertices: usize,
    /// Primary finite Voronoi edges (undirected).
    pub voronoi_edges: usize,
    /// Edges inside buffered obstacles or outside the area.
    pub dropped_inside: usize,
    /// Edges reaching the boundary (zero clearance at an end) or under `min_clearance`.
    pub dropped_touching: usize,
    /// Edges in free space with positive clearance (candidates).
    pub candidates: usize,
    /// Candidates dropped because they separate an obstacle from itself.
    pub dropped_self_separating: usize,
    /// Degree-2 vertices merged into polylines (their bend fits the turn profile).
    pub merged_vertices: usize,
    /// Of the merged vertices, those that closed a loop into one edge from a node to itself
    /// (only with a length limit, for loops longer than twice it; the loop is then cut evenly
    /// rather than left as one short and one long edge between two nodes).
    pub loops_closed: usize,
    /// Dead-end edges dropped (spurs shorter than `spur_max_length_m`, or all with
    /// `prune_dead_ends`).
    pub dropped_dead_ends: usize,
    /// Connected components after the filters above.
    pub components: usize,
    /// Edges per component, largest first (before long edges are cut: each cut adds one).
    pub component_edges: Vec<usize>,
    /// Edges in components that were not kept.
    pub dropped_small_components: usize,
    /// Nodes added by cutting edges longer than `max_edge_length_m` (both kinds below).
    pub split_nodes: usize,
    /// Of those, at merged Voronoi vertices.
    pub split_at_voronoi_vertices: usize,
    /// Of those, at interpolated points of the polyline.
    pub split_at_interpolated_points: usize,
    /// Edges still longer than `max_edge_length_m` (no point of them admits a straight-through
    /// node for the turn profile).
    pub long_edges_unsplit: usize,
    /// Nodes in the final roadmap.
    pub nodes: usize,
    /// Edges in the final roadmap.
    pub edges: usize,
}

struct Dsu(Vec<u32>);

impl Dsu {
    fn new(n: usize) -> Self {
        Dsu((0..n as u32).collect())
    }
    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let p = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = p;
            x = p;
        }
        x
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi as usize] = lo;
        }
    }
}

/// Options of [`filter`].
#[derive(Debug, Clone, Copy)]
pub struct FilterOptions {
    /// Minimum clearance, metres.
    pub min_clearance: f64,
    /// Prune every dead end (leaves a graph where each node has degree >= 2).
    pub prune_dead_ends: bool,
    /// Dead-end edges shorter than this are spurs and are dropped, metres.
    pub spur_max_length: f64,
    /// Turn profile `(vmin, vmax, amax)`: a degree-2 vertex is merged into a polyline only when
    /// its bend satisfies `clearance >= et2(α)` for it, so polyline interior bends are flyable.
    pub turn_profile: (f64, f64, f64),
    /// Keep every component.
    pub keep_all_components: bool,
    /// Longest edge; longer ones are cut (0 = no limit), metres.
    pub max_edge_length: f64,
}

/// Filters the diagram into a roadmap.
pub fn filter(vd: VoronoiOut, sites: &Sites, opt: FilterOptions) -> (Roadmap, FilterStats) {
    let nv = vd.vertices.len();
    let mut stats = FilterStats {
        voronoi_vertices: nv,
        voronoi_edges: vd.edges.len(),
        ..FilterStats::default()
    };
    // 1. free, not touching.
    let mut alive: Vec<bool> = vd
        .edges
        .iter()
        .map(|e| match e.class {
            EdgeClass::Inside => {
                stats.dropped_inside += 1;
                false
            }
            EdgeClass::Touching => {
                stats.dropped_touching += 1;
                false
            }
            EdgeClass::Free if e.clearance <= opt.min_clearance => {
                stats.dropped_touching += 1;
                false
            }
            EdgeClass::Free => true,
        })
        .collect();
    stats.candidates = alive.iter().filter(|&&a| a).count();

    // 2. self-separating chains.
    let same: Vec<bool> = vd
        .edges
        .iter()
        .map(|e| e.sites[0].group(sites) == e.sites[1].group(sites))
        .collect();
    let mut attached = vec![false; nv];
    let mut dsu = Dsu::new(nv);
    for (i, e) in vd.edges.iter().enumerate() {
        if !alive[i] {
            continue;
        }
        if same[i] {
            dsu.union(e.v[0], e.v[1]);
        } else {
            attached[e.v[0] as usize] = true;
            attached[e.v[1] as usize] = true;
        }
    }
    // Attachment vertices per same-group component (count up to 2).
    let mut attach_count: BTreeMap<u32, u8> = BTreeMap::new();
    let mut seen = vec![false; nv];
    for (i, e) in vd.edges.iter().enumerate() {
        if !(alive[i] && same[i]) {
            continue;
        }
        for &v in &e.v {
            if attached[v as usize] && !seen[v as usize] {
                seen[v as usize] = true;
                let root = dsu.find(v);
                let c = attach_count.entry(root).or_insert(0);
                *c = (*c + 1).min(2);
            }
        }
    }
    for (i, e) in vd.edges.iter().enumerate() {
        if alive[i] && same[i] {
            let root = dsu.find(e.v[0]);
            if attach_count.get(&root).copied().unwrap_or(0) < 2 {
                alive[i] = false;
                stats.dropped_self_separating += 1;
            }
        }
    }

    // 3. merge degree-2 chains and prune spurs / dead ends (see `simplify`).
    let mut work: Vec<Option<WorkEdge>> = vd
        .edges
        .into_iter()
        .zip(&alive)
        .map(|(e, &a)| {
            a.then(|| WorkEdge {
                v: e.v,
                seg_sites: vec![e.sites; e.polyline.len() - 1],
                joints: Vec::new(),
                length: e
                    .polyline
                    .windows(2)
                    .map(|w| super::geom::dist(w[0], w[1]))
                    .sum(),
                polyline: e.polyline,
                clearance: e.clearance,
            })
        })
        .collect();
    simplify(
        &mut work,
        &vd.vertices,
        &vd.vertex_clearance,
        &opt,
        &mut stats,
    );

    // 4. components.
    let mut dsu = Dsu::new(nv);
    for e in work.iter().flatten() {
        dsu.union(e.v[0], e.v[1]);
    }
    let mut comp_edges: BTreeMap<u32, usize> = BTreeMap::new();
    for e in work.iter().flatten() {
        *comp_edges.entry(dsu.find(e.v[0])).or_insert(0) += 1;
    }
    stats.components = comp_edges.len();
    let mut sizes: Vec<(usize, u32)> = comp_edges.iter().map(|(&r, &n)| (n, r)).collect();
    // Largest first; ties broken by the smaller root id (deterministic).
    sizes.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    stats.component_edges = sizes.iter().map(|s| s.0).collect();
    let keep_root = sizes.first().map(|s| s.1);

    // Compact graph; node ids in order of first use by the (deterministic) edge order.
    let mut node_id = vec![u32::MAX; nv];
    let mut nodes = Vec::new();
    let mut edges = Vec::new();
    for e in work.into_iter().flatten() {
        if !opt.keep_all_components && Some(dsu.find(e.v[0])) != keep_root {
            stats.dropped_small_components += 1;
            continue;
        }
        let mut ends = [0u32; 2];
        for (k, &v) in e.v.iter().enumerate() {
            if node_id[v as usize] == u32::MAX {
                node_id[v as usize] = nodes.len() as u32;
                nodes.push(Node {
                    pos: vd.vertices[v as usize],
                    clearance: vd.vertex_clearance[v as usize],
                });
            }
            ends[k] = node_id[v as usize];
        }
        if opt.max_edge_length <= 0.0 || e.length <= opt.max_edge_length {
            edges.push(Edge {
                a: ends[0],
                b: ends[1],
                polyline: e.polyline,
                length: e.length,
                clearance: e.clearance,
            });
            continue;
        }
        let joints: Vec<(usize, u32, f64)> = e
            .joints
            .iter()
            .map(|&(k, v)| (k, v, vd.vertex_clearance[v as usize]))
            .collect();
        let split_fn = if e.v[0] == e.v[1] { split_loop } else { split };
        let cut = split_fn(
            &Chain {
                polyline: &e.polyline,
                seg_sites: &e.seg_sites,
                joints: &joints,
            },
            sites,
            opt.max_edge_length,
            opt.turn_profile,
        );
        stats.long_edges_unsplit += cut.unsplit as usize;
        // Node ids of the cuts, in order along the edge.
        let mut chain_nodes = vec![ends[0]];
        for c in &cut.cuts {
            let id = nodes.len() as u32;
            if let Cut::Vertex { id: v, .. } = *c {
                node_id[v as usize] = id;
                stats.split_at_voronoi_vertices += 1;
            } else {
                stats.split_at_interpolated_points += 1;
            }
            nodes.push(Node {
                pos: c.pos(),
                clearance: c.clearance(),
            });
            chain_nodes.push(id);
        }
        chain_nodes.push(ends[1]);
        for (k, piece) in cut.pieces.into_iter().enumerate() {
            edges.push(Edge {
                a: chain_nodes[k],
                b: chain_nodes[k + 1],
                polyline: piece.polyline,
                length: piece.length,
                clearance: piece.clearance,
            });
        }
    }
    stats.split_nodes = stats.split_at_voronoi_vertices + stats.split_at_interpolated_points;
    stats.nodes = nodes.len();
    stats.edges = edges.len();
    (Roadmap::new(nodes, edges), stats)
}

/// An edge during simplification.
struct WorkEdge {
    v: [u32; 2],
    /// The two Voronoi sites of each polyline segment.
    seg_sites: Vec<[Site; 2]>,
    /// Merged Voronoi vertices inside the polyline: `(polyline index, vertex id)`, increasing.
    joints: Vec<(usize, u32)>,
    polyline: Vec<[f64; 2]>,
    length: f64,
    clearance: f64,
}

fn departure(e: &WorkEdge, v: u32) -> [f64; 2] {
    let p = &e.polyline;
    let (from, to) = if e.v[0] == v {
        (p[0], p[1])
    } else {
        (p[p.len() - 1], p[p.len() - 2])
    };
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let n = dx.hypot(dy).max(1e-300);
    [dx / n, dy / n]
}

/// Reverses a chain's polyline with its per-segment sites and joint indices.
fn reverse_chain(poly: &mut [[f64; 2]], seg_sites: &mut [[Site; 2]], joints: &mut [(usize, u32)]) {
    let last = poly.len() - 1;
    poly.reverse();
    seg_sites.reverse();
    joints.reverse();
    for j in joints.iter_mut() {
        j.0 = last - j.0;
    }
}

/// Merges degree-2 chains and prunes spurs until nothing changes.
fn simplify(
    work: &mut [Option<WorkEdge>],
    vertices: &[[f64; 2]],
    vertex_clearance: &[f64],
    opt: &FilterOptions,
    stats: &mut FilterStats,
) {
    let nv = vertices.len();
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for (i, e) in work.iter().enumerate() {
        if let Some(e) = e {
            incident[e.v[0] as usize].push(i as u32);
            incident[e.v[1] as usize].push(i as u32);
        }
    }
    let (vmin, vmax, amax) = opt.turn_profile;
    loop {
        let mut changed = false;
        // Merge pass.
        for v in 0..nv as u32 {
            let inc = &incident[v as usize];
            if inc.len() != 2 || inc[0] == inc[1] {
                continue;
            }
            let (i1, i2) = (inc[0] as usize, inc[1] as usize);
            let (Some(e1), Some(e2)) = (work[i1].as_ref(), work[i2].as_ref()) else {
                continue;
            };
            let u = if e1.v[0] == v { e1.v[1] } else { e1.v[0] };
            let w = if e2.v[0] == v { e2.v[1] } else { e2.v[0] };
            if u == v || w == v {
                continue; // already a self-loop
            }
            // Closing a loop into one edge is only useful when it is then cut into >= 3 pieces.
            let closes = u == w;
            if closes
                && !(opt.max_edge_length > 0.0 && e1.length + e2.length > 2.0 * opt.max_edge_length)
            {
                continue;
            }
            let (d1, d2) = (departure(e1, v), departure(e2, v));
            let alpha = (d1[0] * d2[0] + d1[1] * d2[1]).clamp(-1.0, 1.0).acos();
            if vertex_clearance[v as usize] < crate::budget::et2(alpha, vmin, vmax, amax) {
                continue;
            }
            let e1 = work[i1].take().expect("checked");
            let e2 = work[i2].take().expect("checked");
            let (mut poly, mut sites1, mut joints) = (e1.polyline, e1.seg_sites, e1.joints);
            if e1.v[1] != v {
                reverse_chain(&mut poly, &mut sites1, &mut joints);
            }
            let (mut tail, mut sites2, mut joints2) = (e2.polyline, e2.seg_sites, e2.joints);
            if e2.v[0] != v {
                reverse_chain(&mut tail, &mut sites2, &mut joints2);
            }
            let base = poly.len() - 1;
            joints.push((base, v));
            joints.extend(joints2.into_iter().map(|(k, x)| (k + base, x)));
            poly.extend_from_slice(&tail[1..]);
            sites1.extend(sites2);
            work[i1] = Some(WorkEdge {
                v: [u, w],
                seg_sites: sites1,
                joints,
                polyline: poly,
                length: e1.length + e2.length,
                clearance: e1.clearance.min(e2.clearance),
            });
            incident[v as usize].clear();
            for x in incident[w as usize].iter_mut() {
                if *x == i2 as u32 {
                    *x = i1 as u32;
                }
            }
            stats.merged_vertices += 1;
            stats.loops_closed += closes as usize;
            changed = true;
        }
        // Prune pass: leaves.
        for v in 0..nv {
            if incident[v].len() != 1 {
                continue;
            }
            let i = incident[v][0] as usize;
            let Some(e) = work[i].as_ref() else { continue };
            if !(opt.prune_dead_ends || e.length < opt.spur_max_length) {
                continue;
            }
            let ends = e.v;
            work[i] = None;
            for &x in &ends {
                incident[x as usize].retain(|&k| k as usize != i);
            }
            stats.dropped_dead_ends += 1;
            changed = true;
        }
        if !changed {
            break;
        }
    }
}
