//! Turn-aware all-pairs shortest paths over the roadmap (docs/method.md, Step 8: turn-aware
//! travel times).
//!
//! The search runs on (node, incoming edge) states, so a turn is only taken when the node's
//! clearance is at least the road width `et2(α)` the turn needs; it minimises time (default),
//! distance or energy, parallel over the sources with rayon, and keeps a compact predecessor tree
//! per source (one byte per state) for path recovery.
//!
//! The cost model: an edge costs its cruise time at the maximum ground speed, and every slow-down
//! to `vmin` (a turn not flown straight through, the start and the end of a leg) adds the time lost
//! braking and re-accelerating; exact when the vehicle reaches `vmax` between slow-downs, an upper
//! bound of the true [`crate::timing::SpeedProfile`] time otherwise.

mod bucket_queue;
mod dijkstra;
mod graph;
pub mod report;
pub mod response;
mod summary;
pub mod synthetic;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::roadmap::{EdgeId, NodeId, Roadmap};
use crate::timing::{VehicleProfile, Wind};

use dijkstra::{Scratch, best_arrival, search, search_from_state};
use graph::{NO_SLOT, StateGraph};

pub use graph::{GraphError, LOOP_MAX_ALPHA, required_clearance};
pub use summary::MatrixSummary;

/// What the search minimises. Time and energy are always accumulated along the chosen path.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Flight time (the default).
    #[default]
    Time,
    /// Geometric length.
    Distance,
    /// Energy of the time-optimal profile.
    Energy,
}

/// A name that is not an [`Objective`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown objective `{0}` (expected time, distance or energy)")]
pub struct UnknownObjective(pub String);

impl std::str::FromStr for Objective {
    type Err = UnknownObjective;
    fn from_str(s: &str) -> Result<Self, UnknownObjective> {
        match s {
            "time" => Ok(Objective::Time),
            "distance" => Ok(Objective::Distance),
            "energy" => Ok(Objective::Energy),
            other => Err(UnknownObjective(other.to_string())),
        }
    }
}

/// Why the all-pairs search could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathsError {
    /// A target is not a roadmap node.
    #[error("target {index} is node {node}, but the roadmap has {n_nodes} nodes")]
    BadTarget {
        /// Index in the target list.
        index: usize,
        /// The node id given.
        node: NodeId,
        /// Number of roadmap nodes.
        n_nodes: usize,
    },
    /// More targets than [`MAX_TARGETS`]: refused before the matrices are allocated.
    #[error(
        "{targets} stops, more than the limit of {max} for the all-pairs travel times (their \
         matrices would take {bytes:.1e} bytes); give fewer targets (--targets) or a smaller map"
    )]
    TooManyTargets {
        /// Targets given (the base included).
        targets: usize,
        /// The limit.
        max: usize,
        /// What the matrices would take.
        bytes: f64,
    },
    /// The roadmap cannot be searched (e.g. a node with too many incident edges).
    #[error("roadmap cannot be searched")]
    Graph(#[from] GraphError),
}

/// The most stops (base and targets) of one all-pairs search: the travel-time matrices take
/// about [`BYTES_PER_PAIR`] bytes per ordered pair, 1.6 GB at 10,000 stops.
pub const MAX_TARGETS: usize = 10_000;
/// Bytes the all-pairs results hold per ordered pair of stops (times, energies, the path
/// recovery's predecessors), an estimate for the refusal message.
pub const BYTES_PER_PAIR: f64 = 16.0;

/// A recovered path: its nodes and the edges between them (`edges.len() + 1 == nodes.len()`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Path {
    /// Nodes from the start target to the end target.
    pub nodes: Vec<NodeId>,
    /// Edges flown, in order.
    pub edges: Vec<EdgeId>,
}

/// The travel-time matrix between targets, for one vehicle profile and wind.
///
/// Entry `i * n + j` (n = number of targets) is leg `targets[i] → targets[j]`, which starts and
/// ends at `vmin` (the speed a target is passed at). Unreachable legs are `f32::INFINITY` and are
/// counted in `unreachable`.
#[derive(Debug, Clone)]
pub struct TravelTimes {
    /// The roadmap nodes that are targets, in matrix order.
    pub targets: Vec<NodeId>,
    /// Travel time, s, row-major n×n.
    pub time: Vec<f32>,
    /// Energy of the leg's time-optimal profile, J, row-major n×n.
    pub energy: Vec<f32>,
    /// What the paths minimise.
    pub objective: Objective,
    /// The wind the matrix was computed for.
    pub wind: Wind,
    /// Number of ordered pairs `i ≠ j` with no feasible path.
    pub unreachable: usize,
    /// Turns refused because the node's clearance is below `et2(α)`.
    pub refused_turns: usize,
    /// Directed edges the wind makes unflyable.
    pub unflyable_edges: usize,
    graph: StateGraph,
    /// Slot of the best arriving edge at `targets[j]` for each pair (`NO_SLOT` on the diagonal).
    arrival_slot: Vec<u8>,
    /// Per source, the predecessor slot of every state.
    trees: Vec<u8>,
    /// For tours ([`all_pairs_continuing`]): the states a leg may arrive at a target in (the
    /// largest strongly connected part of the state graph), and the node exempt from it.
    continuing: Option<(Vec<bool>, NodeId)>,
}

/// Computes the turn-aware travel times between all pairs of `targets` (pass
/// [`crate::timing::targets::all_nodes`] for the paper's default of every roadmap node).
pub fn all_pairs(
    roadmap: &Roadmap,
    targets: &[NodeId],
    profile: &VehicleProfile,
    wind: &Wind,
    objective: Objective,
) -> Result<TravelTimes, PathsError> {
    all_pairs_impl(roadmap, targets, profile, wind, objective, false)
}

/// [`all_pairs`] for tours that start and end at `targets[0]` (the base) and chain legs: every
/// leg into another target arrives in a state from which the vehicle can go on with a turn its
/// clearance allows (the largest strongly connected part of the state graph), so a tour never
/// strands a vehicle that cannot stop at a dead end or make it reverse on the spot. Targets that
/// cannot be arrived at that way come out unreachable. Legs into the base (landing) may arrive
/// along any edge. Use [`TravelTimes::path_after`] to chain the legs.
pub fn all_pairs_continuing(
    roadmap: &Roadmap,
    targets: &[NodeId],
    profile: &VehicleProfile,
    wind: &Wind,
    objective: Objective,
) -> Result<TravelTimes, PathsError> {
    all_pairs_impl(roadmap, targets, profile, wind, objective, true)
}

fn all_pairs_impl(
    roadmap: &Roadmap,
    targets: &[NodeId],
    profile: &VehicleProfile,
    wind: &Wind,
    objective: Objective,
    continuing: bool,
) -> Result<TravelTimes, PathsError> {
    let n_nodes = roadmap.nodes.len();
    if targets.len() > MAX_TARGETS {
        let n = targets.len() as f64;
        return Err(PathsError::TooManyTargets {
            targets: targets.len(),
            max: MAX_TARGETS,
            bytes: n * n * BYTES_PER_PAIR,
        });
    }
    if let Some((index, &node)) = targets
        .iter()
        .enumerate()
        .find(|(_, t)| **t as usize >= n_nodes)
    {
        return Err(PathsError::BadTarget {
            index,
            node,
            n_nodes,
        });
    }
    let graph = StateGraph::build(roadmap, profile, wind, objective)?;
    let continuing = match (continuing, targets.first()) {
        (true, Some(&base)) => Some((graph.largest_scc(), base)),
        _ => None,
    };
    let live_for = |v: NodeId| match &continuing {
        Some((live, base)) if v != *base => Some(live.as_slice()),
        _ => None,
    };
    let n = targets.len();
    let ns = graph.n_states();
    let mut time = vec![f32::INFINITY; n * n];
    let mut energy = vec![f32::INFINITY; n * n];
    let mut arrival_slot = vec![NO_SLOT; n * n];
    let stride = ns.max(1);
    let mut trees = vec![NO_SLOT; n * stride];
    if n > 0 {
        time.par_chunks_mut(n)
            .zip(energy.par_chunks_mut(n))
            .zip(arrival_slot.par_chunks_mut(n))
            .zip(trees.par_chunks_mut(stride))
            .enumerate()
            .for_each_init(
                || Scratch::new(&graph),
                |scratch, (i, (((t_row, e_row), s_row), tree))| {
                    let tree = &mut tree[..ns];
                    search(&graph, targets[i], scratch, tree);
                    for (j, &v) in targets.iter().enumerate() {
                        if v == targets[i] {
                            t_row[j] = 0.0;
                            e_row[j] = 0.0;
                        } else if let Some((slot, d)) =
                            best_arrival(&graph, v, &scratch.cost, live_for(v))
                        {
                            let [t, e] = scratch.acc[d as usize];
                            t_row[j] = t + graph.leg_time;
                            e_row[j] = e + graph.leg_energy;
                            s_row[j] = slot;
                        }
                    }
                },
            );
    }
    let unreachable = time.iter().filter(|t| t.is_infinite()).count();
    Ok(TravelTimes {
        targets: targets.to_vec(),
        time,
        energy,
        objective,
        wind: *wind,
        unreachable,
        refused_turns: graph.refused_turns,
        unflyable_edges: graph.unflyable_edges,
        graph,
        arrival_slot,
        trees,
        continuing,
    })
}

impl TravelTimes {
    /// Number of targets.
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// Whether there are no targets.
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// Travel time from target `i` to target `j`, s; `None` if unreachable.
    pub fn time(&self, i: usize, j: usize) -> Option<f32> {
        let t = self.time[i * self.len() + j];
        t.is_finite().then_some(t)
    }

    /// Energy from target `i` to target `j`, J; `None` if unreachable.
    pub fn energy(&self, i: usize, j: usize) -> Option<f32> {
        let e = self.energy[i * self.len() + j];
        e.is_finite().then_some(e)
    }

    /// The ordered pairs `(i, j)`, `i ≠ j`, with no feasible path, in row order.
    pub fn unreachable_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.len();
        self.time
            .iter()
            .enumerate()
            .filter(|(_, t)| t.is_infinite())
            .map(move |(k, _)| (k / n, k % n))
    }

    /// The path from target `i` to target `j` (`None` if unreachable; a single node if `i == j`
    /// or both targets are the same node).
    pub fn path(&self, i: usize, j: usize) -> Option<Path> {
        let n = self.len();
        let (src, dst) = (self.targets[i], self.targets[j]);
        if src == dst {
            return Some(Path {
                nodes: vec![src],
                edges: Vec::new(),
            });
        }
        if self.time[i * n + j].is_infinite() {
            return None;
        }
        let ns = self.graph.n_states();
        let stride = ns.max(1);
        let tree = &self.trees[i * stride..i * stride + ns];
        let slot = self.arrival_slot[i * n + j];
        let at = |v: NodeId, slot: u8| {
            let r = self.graph.arriving_at(v);
            (slot as u32) < r.end - r.start
        };
        if !at(dst, slot) {
            return None;
        }
        let mut d = self.graph.arriving_at(dst).start + slot as u32;
        let mut edges = Vec::new();
        let mut nodes = vec![dst];
        for _ in 0..=ns {
            edges.push(self.graph.edge_of[d as usize]);
            let tail = self.graph.tail[d as usize];
            nodes.push(tail);
            let p = tree[d as usize];
            if p == NO_SLOT {
                edges.reverse();
                nodes.reverse();
                return (tail == src).then_some(Path { nodes, edges });
            }
            if !at(tail, p) {
                return None;
            }
            d = self.graph.arriving_at(tail).start + p as u32;
        }
        None
    }

    /// The path from target `i` to target `j` for a vehicle that reached target `i` along the
    /// roadmap edge `arrived_by`: its first move must be a turn the node's clearance allows after
    /// that edge (a vehicle that cannot stop cannot reverse on the spot at a narrow node). The
    /// matrix's own path is used when its first turn is allowed; otherwise a search runs from the
    /// arrival state. `None` when no allowed continuation reaches `j`.
    pub fn path_after(&self, arrived_by: EdgeId, i: usize, j: usize) -> Option<Path> {
        let (src, dst) = (self.targets[i], self.targets[j]);
        if src == dst {
            return self.path(i, j);
        }
        let g = &self.graph;
        let d0 = g
            .arriving_at(src)
            .find(|&d| g.edge_of[d as usize] == arrived_by)?;
        let moves = g.trans_start[d0 as usize] as usize..g.trans_start[d0 as usize + 1] as usize;
        if let Some(p) = self.path(i, j) {
            let first = p.edges.first().copied();
            let allowed = g.trans_to[moves.clone()]
                .iter()
                .any(|&d| Some(g.edge_of[d as usize]) == first && g.tail[d as usize] == src);
            if allowed {
                return Some(p);
            }
        }
        let mut scratch = Scratch::new(g);
        let mut pred = vec![u32::MAX; g.n_states()];
        search_from_state(g, d0, &mut scratch, &mut pred);
        let live = match &self.continuing {
            Some((live, base)) if dst != *base => Some(live.as_slice()),
            _ => None,
        };
        let (_, mut d) = best_arrival(g, dst, &scratch.cost, live)?;
        if !scratch.cost[d as usize].is_finite() {
            return None;
        }
        let mut edges = Vec::new();
        let mut nodes = vec![dst];
        for _ in 0..=g.n_states() {
            edges.push(g.edge_of[d as usize]);
            nodes.push(g.tail[d as usize]);
            let p = pred[d as usize];
            if p == u32::MAX {
                edges.reverse();
                nodes.reverse();
                return (nodes[0] == src).then_some(Path { nodes, edges });
            }
            d = p;
        }
        None
    }

    /// Bytes held by the matrix, the arrival slots and the predecessor trees.
    pub fn memory_bytes(&self) -> usize {
        self.time.len() * 4 + self.energy.len() * 4 + self.arrival_slot.len() + self.trees.len()
    }

    /// Number of roadmap nodes the search ran on.
    pub fn n_nodes(&self) -> usize {
        self.graph.n_nodes
    }
}

#[cfg(test)]
mod tests;
