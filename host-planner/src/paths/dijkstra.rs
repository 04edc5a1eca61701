//! Single-source Dijkstra over the turn-aware state graph.

use super::bucket_queue::BucketQueue;
use super::graph::{NO_SLOT, StateGraph};
use crate::roadmap::NodeId;

/// Reusable per-thread buffers of one search.
#[derive(Debug)]
pub(crate) struct Scratch {
    /// Per state: the least objective cost found.
    pub cost: Vec<f32>,
    /// Per state: time and energy accumulated along that path.
    pub acc: Vec<[f32; 2]>,
    heap: BucketQueue,
}

impl Scratch {
    pub(crate) fn new(g: &StateGraph) -> Self {
        Scratch {
            cost: vec![f32::INFINITY; g.n_states()],
            acc: vec![[0.0; 2]; g.n_states()],
            heap: BucketQueue::new(g.bucket_width, g.max_step),
        }
    }
}

/// Runs the search from `source`. Afterwards `scratch.cost[d]` is the least cost of arriving
/// in state `d` (infinite if unreachable) and `pred[d]` the slot, at `d`'s tail, of the state it
/// came from (`NO_SLOT` if it leaves the source).
pub(crate) fn search(g: &StateGraph, source: NodeId, scratch: &mut Scratch, pred: &mut [u8]) {
    let Scratch { cost, acc, heap } = scratch;
    cost.fill(f32::INFINITY);
    heap.clear();
    let s = source as usize;
    for t in &g.first[g.first_start[s] as usize..g.first_start[s + 1] as usize] {
        let d = t.to as usize;
        if t.cost < cost[d] {
            cost[d] = t.cost;
            acc[d] = [t.time, t.energy];
            pred[d] = NO_SLOT;
            heap.push(t.cost, t.to);
        }
    }
    while let Some((c, d)) = heap.pop() {
        let d = d as usize;
        if c > cost[d] {
            continue;
        }
        let here = acc[d];
        let slot = g.slot_at_head[d];
        let range = g.trans_start[d] as usize..g.trans_start[d + 1] as usize;
        let moves = g.trans_to[range.clone()]
            .iter()
            .zip(&g.trans_cost[range.clone()])
            .zip(&g.trans_acc[range]);
        for ((&to, &step_cost), step) in moves {
            let to = to as usize;
            let nc = c + step_cost;
            if nc < cost[to] {
                cost[to] = nc;
                acc[to] = [here[0] + step[0], here[1] + step[1]];
                pred[to] = slot;
                heap.push(nc, to as u32);
            }
        }
    }
}

/// The best state arriving at `v` after a search: `(slot, state)` or `None`.
/// Only the states `live` marks are considered (all states when `None`).
pub(crate) fn best_arrival(
    g: &StateGraph,
    v: NodeId,
    cost: &[f32],
    live: Option<&[bool]>,
) -> Option<(u8, u32)> {
    let mut best: Option<(u8, u32)> = None;
    let mut best_c = f32::INFINITY;
    for (k, d) in g.arriving_at(v).enumerate() {
        if live.is_some_and(|l| !l[d as usize]) {
            continue;
        }
        if cost[d as usize] < best_c {
            best_c = cost[d as usize];
            best = Some((k as u8, d));
        }
    }
    best
}

/// Runs the search from one state: the vehicle has just arrived along state `d0`, so its first
/// move must be one of `d0`'s transitions (a turn the node's clearance allows). Afterwards
/// `scratch.cost[d]` is the least cost of arriving in state `d` and `pred[d]` the state it came
/// from (`u32::MAX` for `d0`'s own transitions, which leave the start).
pub(crate) fn search_from_state(g: &StateGraph, d0: u32, scratch: &mut Scratch, pred: &mut [u32]) {
    let Scratch { cost, acc, heap } = scratch;
    cost.fill(f32::INFINITY);
    heap.clear();
    let seed = g.trans_start[d0 as usize] as usize..g.trans_start[d0 as usize + 1] as usize;
    for k in seed {
        let to = g.trans_to[k] as usize;
        let c = g.trans_cost[k];
        if c < cost[to] {
            cost[to] = c;
            acc[to] = g.trans_acc[k];
            pred[to] = u32::MAX;
            heap.push(c, to as u32);
        }
    }
    while let Some((c, d)) = heap.pop() {
        let d = d as usize;
        if c > cost[d] {
            continue;
        }
        let here = acc[d];
        for k in g.trans_start[d] as usize..g.trans_start[d + 1] as usize {
            let to = g.trans_to[k] as usize;
            let nc = c + g.trans_cost[k];
            if nc < cost[to] {
                cost[to] = nc;
                let step = g.trans_acc[k];
                acc[to] = [here[0] + step[0], here[1] + step[1]];
                pred[to] = d as u32;
                heap.push(nc, to as u32);
            }
        }
    }
}
