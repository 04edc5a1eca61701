//! Turn admissibility: a turn by `α` at a node needs `clearance(node) ≥ et2(α)` (docs/method.md,
//! Road width et2), for a vehicle profile (`vmin`, `vmax`, `amax`).

use super::graph::{EdgeId, NodeId, Roadmap};
use crate::budget::et2;

/// Whether arriving at `node` along `e_in` and leaving along `e_out` fits the road width:
/// `clearance(node) ≥ et2(α)`. `e_in == e_out` is a U-turn (`α = 0`).
pub fn turn_ok(
    roadmap: &Roadmap,
    e_in: EdgeId,
    node: NodeId,
    e_out: EdgeId,
    vmin: f64,
    vmax: f64,
    amax: f64,
) -> bool {
    let alpha = if e_in == e_out {
        0.0
    } else {
        roadmap.turn_angle(e_in, node, e_out)
    };
    roadmap.nodes[node as usize].clearance >= et2(alpha, vmin, vmax, amax)
}

/// Counts of admissible turns over the whole roadmap.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TurnStats {
    /// Ordered pairs (in, out) of distinct edges at a node.
    pub turns: usize,
    /// Of those, how many satisfy the road width.
    pub admissible: usize,
    /// Nodes where no turn at all is admissible (and that have at least two edges).
    pub blocked_nodes: usize,
}

/// For every node, the admissible ordered turns `(e_in, e_out)` (distinct edges), plus totals.
pub fn admissible_turns(
    roadmap: &Roadmap,
    vmin: f64,
    vmax: f64,
    amax: f64,
) -> (Vec<Vec<(EdgeId, EdgeId)>>, TurnStats) {
    let mut stats = TurnStats::default();
    let mut out = Vec::with_capacity(roadmap.nodes.len());
    for (v, adj) in roadmap.adjacency.iter().enumerate() {
        let mut ok = Vec::new();
        for &(ei, _) in adj {
            for &(eo, _) in adj {
                if ei == eo {
                    continue;
                }
                stats.turns += 1;
                if turn_ok(roadmap, ei, v as NodeId, eo, vmin, vmax, amax) {
                    ok.push((ei, eo));
                }
            }
        }
        stats.admissible += ok.len();
        if adj.len() >= 2 && ok.is_empty() {
            stats.blocked_nodes += 1;
        }
        out.push(ok);
    }
    (out, stats)
}
