//! Single-source Dijkstra over the turn-aware state graph.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::graph::{NO_SLOT, StateGraph};
use crate::roadmap::NodeId;

/// Reusable per-thread buffers of one search.
#[derive(Debug)]
pub(crate) struct Scratch {
    pub cost: Vec<f32>,
    pub time: Vec<f32>,
    pub energy: Vec<f32>,
    heap: BinaryHeap<Reverse<u64>>,
}

impl Scratch {
    pub(crate) fn new(n_states: usize) -> Self {
        Scratch {
            cost: vec![f32::INFINITY; n_states],
            time: vec![0.0; n_states],
            energy: vec![0.0; n_states],
            heap: BinaryHeap::new(),
        }
    }
}

/// Heap key: non-negative `f32` bits order like the floats, state in the low half.
fn key(cost: f32, state: u32) -> u64 {
    ((cost.to_bits() as u64) << 32) | state as u64
}

/// Runs the search from `source`. Afterwards `scratch.cost[d]` is the least cost of arriving
/// along directed edge `d` (infinite if unreachable) and `pred[d]` the slot, at `d`'s tail, of
/// the state it came from (`NO_SLOT` if it leaves the source).
pub(crate) fn search(g: &StateGraph, source: NodeId, scratch: &mut Scratch, pred: &mut [u8]) {
    let Scratch {
        cost,
        time,
        energy,
        heap,
    } = scratch;
    cost.fill(f32::INFINITY);
    heap.clear();
    let s = source as usize;
    for t in &g.first[g.first_start[s] as usize..g.first_start[s + 1] as usize] {
        let d = t.to as usize;
        if t.cost < cost[d] {
            cost[d] = t.cost;
            time[d] = t.time;
            energy[d] = t.energy;
            pred[d] = NO_SLOT;
            heap.push(Reverse(key(t.cost, t.to)));
        }
    }
    while let Some(Reverse(k)) = heap.pop() {
        let d = (k & 0xffff_ffff) as usize;
        let c = f32::from_bits((k >> 32) as u32);
        if c > cost[d] {
            continue;
        }
        let (tm, en, slot) = (time[d], energy[d], g.slot_at_head[d]);
        for t in &g.trans[g.trans_start[d] as usize..g.trans_start[d + 1] as usize] {
            let to = t.to as usize;
            let nc = c + t.cost;
            if nc < cost[to] {
                cost[to] = nc;
                time[to] = tm + t.time;
                energy[to] = en + t.energy;
                pred[to] = slot;
                heap.push(Reverse(key(nc, t.to)));
            }
        }
    }
}

/// The best state arriving at `v` after a search: `(slot, directed edge)` or `None`.
pub(crate) fn best_arrival(g: &StateGraph, v: NodeId, cost: &[f32]) -> Option<(u8, u32)> {
    let mut best: Option<(u8, u32)> = None;
    let mut best_c = f32::INFINITY;
    for (k, &d) in g.arriving_at(v).iter().enumerate() {
        if cost[d as usize] < best_c {
            best_c = cost[d as usize];
            best = Some((k as u8, d));
        }
    }
    best
}
