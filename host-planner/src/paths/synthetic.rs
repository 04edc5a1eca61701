//! Synthetic roadmaps for tests and benchmarks, shaped like a Voronoi roadmap of a city block
//! map: a jittered grid with some edges removed, bent polylines and varied clearances.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::roadmap::{Edge, Node, Roadmap};

/// A `rows × cols` jittered grid with `spacing` metres between nodes. About `drop` of the grid
/// edges are removed (keeping the graph mostly connected), every edge gets one interior bend, and
/// node clearances are drawn from `[clearance_min, clearance_max]`. Deterministic in `seed`.
pub fn grid(
    rows: usize,
    cols: usize,
    spacing: f64,
    drop: f64,
    clearance: (f64, f64),
    seed: u64,
) -> Roadmap {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut nodes = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            let jx = rng.random_range(-0.2..0.2) * spacing;
            let jy = rng.random_range(-0.2..0.2) * spacing;
            nodes.push(Node {
                pos: [c as f64 * spacing + jx, r as f64 * spacing + jy],
                clearance: rng.random_range(clearance.0..=clearance.1),
            });
        }
    }
    let mut edges = Vec::new();
    let mut add = |a: usize, b: usize, rng: &mut ChaCha8Rng| {
        let (pa, pb) = (nodes[a].pos, nodes[b].pos);
        let t = rng.random_range(0.3..0.7);
        let off = rng.random_range(-0.1..0.1) * spacing;
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let l = dx.hypot(dy);
        let mid = [pa[0] + t * dx - off * dy / l, pa[1] + t * dy + off * dx / l];
        let polyline = vec![pa, mid, pb];
        let length = polyline
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        let clearance = nodes[a].clearance.min(nodes[b].clearance);
        edges.push(Edge {
            a: a as u32,
            b: b as u32,
            polyline,
            length,
            clearance,
        });
    };
    for r in 0..rows {
        for c in 0..cols {
            let v = r * cols + c;
            if c + 1 < cols && !rng.random_bool(drop) {
                add(v, v + 1, &mut rng);
            }
            if r + 1 < rows && !rng.random_bool(drop) {
                add(v, v + cols, &mut rng);
            }
        }
    }
    Roadmap::new(nodes, edges)
}
