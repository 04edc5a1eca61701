//! Onboard re-routing: a fixed-memory, turn-aware Dijkstra over the blob's roadmap.
//!
//! The search runs over *directed edges* (state `2·e + d`: edge `e` traversed `a → b` for
//! `d = 0`, `b → a` for `d = 1`), so that the turn at every node can be checked against the road
//! width (docs/method.md, Road width et2): turning by `α` at node `n` (the angle between the
//! arriving and leaving edges, `π` straight through, `→ 0` a U-turn) needs `clearance(n) ≥ et2(α)`
//! ([`et2`]).
//!
//! Memory is fixed ([`RoutePlanner`], sized by [`crate::config`]): the adjacency (CSR), one `f32`
//! distance and one `u16` predecessor per directed edge, a settled bitset and a `heapless`
//! binary heap. The heap uses lazy deletion; if it ever fills, the search continues in scan mode
//! (linear search for the closest unsettled state), which is slower but still exact, so the
//! answer never depends on the heap's capacity.

use heapless::Vec;
use heapless::binary_heap::{BinaryHeap, Min};

use crate::config::{MAX_EDGES, MAX_NODES};
use crate::geometry::{Vec2, ZERO2};
use crate::mission::{Roadmap, VehicleProfile};

/// Directed-edge states.
pub const MAX_STATES: usize = 2 * MAX_EDGES;
/// Capacity of the search heap (entries of 8 B). Overflow switches to scan mode.
pub const HEAP_CAPACITY: usize = 2048;
/// Sentinel for "no predecessor" / "not reached".
const NONE: u16 = u16::MAX;

/// Road width `et2(α)` needed to turn by `α` (radians, in the convention of docs/method.md, Road
/// width et2) for a profile: `b1 + rmin·(csc(α/2) − 1)`, with `b1 = (vmax² − vmin²)/(2·amax)` and
/// `rmin = vmin²/amax`, capped at the U-turn value `b1 + 2·rmin` (a turn circle fits there); 0 for
/// a hover-capable vehicle.
pub fn et2(alpha: f32, p: &VehicleProfile) -> f32 {
    if p.hover || p.vmin <= 0.0 || p.amax <= 0.0 {
        return 0.0;
    }
    let b1 = (p.vmax * p.vmax - p.vmin * p.vmin) / (2.0 * p.amax);
    let rmin = p.vmin * p.vmin / p.amax;
    let s = libm::sinf(0.5 * alpha.clamp(0.0, core::f32::consts::PI));
    let extra = if s > 1.0 / 3.0 { 1.0 / s - 1.0 } else { 2.0 };
    b1 + rmin * extra
}

/// Why no route was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum RouteError {
    /// The roadmap has no nodes.
    EmptyRoadmap,
    /// A node index outside the roadmap.
    BadNode(u16),
    /// The goal cannot be reached from the start under the turn constraint.
    Unreachable,
    /// The path has more nodes than the output can hold.
    PathTooLong,
}

impl core::fmt::Display for RouteError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::EmptyRoadmap => f.write_str("the roadmap is empty"),
            Self::BadNode(n) => write!(f, "node {n} is not in the roadmap"),
            Self::Unreachable => f.write_str("goal unreachable under the turn constraint"),
            Self::PathTooLong => f.write_str("path longer than the route capacity"),
        }
    }
}

impl core::error::Error for RouteError {}

/// Search statistics of the last query.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SearchStats {
    /// States settled.
    pub settled: u32,
    /// Heap pushes.
    pub pushes: u32,
    /// Whether the heap overflowed and the search finished in scan mode.
    pub scan_mode: bool,
}

/// Fixed-memory turn-aware shortest-path search over a [`Roadmap`].
#[derive(Clone, Debug)]
pub struct RoutePlanner {
    /// CSR offsets: the directed states leaving node `n` are `adj[adj_start[n]..adj_start[n+1]]`.
    adj_start: Vec<u16, { MAX_NODES + 1 }>,
    adj: Vec<u16, MAX_STATES>,
    dist: Vec<f32, MAX_STATES>,
    prev: Vec<u16, MAX_STATES>,
    settled: [u32; MAX_STATES / 32],
    heap: BinaryHeap<u64, Min, HEAP_CAPACITY>,
    /// Heap entry limit below the capacity (tests); `None` = the full capacity.
    heap_limit: Option<usize>,
    stats: SearchStats,
}

impl Default for RoutePlanner {
    fn default() -> Self {
        Self::new()
    }
}

fn tail_head(map: &Roadmap, s: u16) -> Option<(u16, u16)> {
    let e = map.edges.get(usize::from(s / 2))?;
    Some(if s.is_multiple_of(2) {
        (e.a, e.b)
    } else {
        (e.b, e.a)
    })
}

fn node_pos(map: &Roadmap, n: u16) -> Vec2 {
    map.nodes.get(usize::from(n)).map_or(ZERO2, |n| n.pos)
}

fn length(map: &Roadmap, s: u16) -> f32 {
    tail_head(map, s).map_or(f32::INFINITY, |(a, b)| {
        let d = node_pos(map, b) - node_pos(map, a);
        libm::hypotf(d.x, d.y)
    })
}

/// Angle at a node between the direction back along the arrival (`back`) and the departure
/// direction (`out`): `π` straight through, `0` a U-turn. Zero-length vectors count as straight.
fn turn_angle(back: Vec2, out: Vec2) -> f32 {
    // `hypotf` rather than `norm`: overflow-safe, and the search's results stay bit-stable.
    let nb = libm::hypotf(back.x, back.y);
    let no = libm::hypotf(out.x, out.y);
    if nb <= 1e-6 || no <= 1e-6 {
        return core::f32::consts::PI;
    }
    let c = (back.dot(&out) / (nb * no)).clamp(-1.0, 1.0);
    libm::acosf(c)
}

/// Packs a non-negative distance and a state into a heap key ordered by distance.
fn key(d: f32, s: u16) -> u64 {
    (u64::from(d.to_bits()) << 16) | u64::from(s)
}

impl RoutePlanner {
    /// An empty planner (call [`Self::build`] before searching).
    pub const fn new() -> Self {
        Self {
            adj_start: Vec::new(),
            adj: Vec::new(),
            dist: Vec::new(),
            prev: Vec::new(),
            settled: [0; MAX_STATES / 32],
            heap: BinaryHeap::new(),
            heap_limit: None,
            stats: SearchStats {
                settled: 0,
                pushes: 0,
                scan_mode: false,
            },
        }
    }

    /// Limits the heap to `n` entries (at most [`HEAP_CAPACITY`]); a search that needs more
    /// finishes in scan mode. For testing and measuring the overflow path.
    pub fn set_heap_limit(&mut self, n: usize) {
        self.heap_limit = Some(n.min(HEAP_CAPACITY));
    }

    /// Builds the adjacency of `map` (O(nodes + edges), once per mission).
    pub fn build(&mut self, map: &Roadmap) {
        self.adj_start.clear();
        self.adj.clear();
        let n = map.nodes.len();
        // Count out-degrees into adj_start[1..], then prefix sums.
        for _ in 0..=n {
            let _ = self.adj_start.push(0);
        }
        for e in &map.edges {
            for v in [e.a, e.b] {
                if let Some(c) = self.adj_start.get_mut(usize::from(v) + 1) {
                    *c = c.saturating_add(1);
                }
            }
        }
        for i in 1..=n {
            let before = self.adj_start.get(i - 1).copied().unwrap_or(0);
            if let Some(c) = self.adj_start.get_mut(i) {
                *c = c.saturating_add(before);
            }
        }
        let total = usize::from(self.adj_start.get(n).copied().unwrap_or(0));
        for _ in 0..total {
            let _ = self.adj.push(NONE);
        }
        // Fill: a cursor per node, reusing `dist` as scratch is not worth it; walk edges in order
        // and place each directed state in the first free slot of its tail's range.
        for (i, e) in map.edges.iter().enumerate() {
            let i = u16::try_from(i).unwrap_or(NONE);
            for (tail, s) in [
                (e.a, i.wrapping_mul(2)),
                (e.b, i.wrapping_mul(2).wrapping_add(1)),
            ] {
                let lo = usize::from(self.adj_start.get(usize::from(tail)).copied().unwrap_or(0));
                let hi = usize::from(
                    self.adj_start
                        .get(usize::from(tail) + 1)
                        .copied()
                        .unwrap_or(0),
                );
                if let Some(slot) = self
                    .adj
                    .get_mut(lo..hi)
                    .and_then(|r| r.iter_mut().find(|x| **x == NONE))
                {
                    *slot = s;
                }
            }
        }
    }

    /// Statistics of the last search.
    pub fn stats(&self) -> SearchStats {
        self.stats
    }

    fn out_states(&self, n: u16) -> &[u16] {
        let lo = usize::from(self.adj_start.get(usize::from(n)).copied().unwrap_or(0));
        let hi = usize::from(self.adj_start.get(usize::from(n) + 1).copied().unwrap_or(0));
        self.adj.get(lo..hi).unwrap_or(&[])
    }

    fn is_settled(&self, s: u16) -> bool {
        self.settled
            .get(usize::from(s / 32))
            .is_some_and(|w| w & (1 << (s % 32)) != 0)
    }

    fn settle(&mut self, s: u16) {
        if let Some(w) = self.settled.get_mut(usize::from(s / 32)) {
            *w |= 1 << (s % 32);
        }
    }

    fn relax(&mut self, s: u16, d: f32, from: u16) {
        let Some(cur) = self.dist.get_mut(usize::from(s)) else {
            return;
        };
        if d < *cur {
            *cur = d;
            if let Some(p) = self.prev.get_mut(usize::from(s)) {
                *p = from;
            }
            self.stats.pushes += 1;
            if !self.stats.scan_mode
                && (self.heap.len() >= self.heap_limit.unwrap_or(HEAP_CAPACITY)
                    || self.heap.push(key(d, s)).is_err())
            {
                self.stats.scan_mode = true;
                self.heap.clear();
            }
        }
    }

    fn pop(&mut self) -> Option<u16> {
        if self.stats.scan_mode {
            let mut best: Option<(f32, u16)> = None;
            for (i, &d) in self.dist.iter().enumerate() {
                let s = u16::try_from(i).unwrap_or(NONE);
                if d.is_finite() && !self.is_settled(s) && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, s));
                }
            }
            return best.map(|(_, s)| s);
        }
        while let Some(k) = self.heap.pop() {
            let s = (k & 0xFFFF) as u16;
            let d = f32::from_bits((k >> 16) as u32);
            if !self.is_settled(s) && self.dist.get(usize::from(s)).is_some_and(|&x| x == d) {
                return Some(s);
            }
        }
        None
    }

    /// Shortest path from `start` to `goal` along the roadmap, arriving at `start` moving in
    /// direction `heading` (EN, any length; zero = no constraint on the first turn). Every turn,
    /// including the first, satisfies `clearance ≥ et2(α)`. Writes the node sequence (start
    /// first, goal last) to `path` and returns its length in metres.
    pub fn shortest_path<const N: usize>(
        &mut self,
        map: &Roadmap,
        profile: &VehicleProfile,
        start: u16,
        heading: Vec2,
        goal: u16,
        path: &mut Vec<u16, N>,
    ) -> Result<f32, RouteError> {
        path.clear();
        self.stats = SearchStats::default();
        if map.nodes.is_empty() {
            return Err(RouteError::EmptyRoadmap);
        }
        for n in [start, goal] {
            if usize::from(n) >= map.nodes.len() {
                return Err(RouteError::BadNode(n));
            }
        }
        if start == goal {
            path.push(start).map_err(|_| RouteError::PathTooLong)?;
            return Ok(0.0);
        }
        let states = map.edges.len() * 2;
        self.dist.clear();
        self.prev.clear();
        for _ in 0..states {
            let _ = self.dist.push(f32::INFINITY);
            let _ = self.prev.push(NONE);
        }
        self.settled = [0; MAX_STATES / 32];
        self.heap.clear();

        let back = -heading;
        let start_clear = map
            .nodes
            .get(usize::from(start))
            .map_or(0.0, |n| n.clearance);
        for i in 0..self.out_states(start).len() {
            let Some(&s) = self.out_states(start).get(i) else {
                break;
            };
            let Some((_, h)) = tail_head(map, s) else {
                continue;
            };
            let alpha = turn_angle(back, node_pos(map, h) - node_pos(map, start));
            if start_clear >= et2(alpha, profile) {
                self.relax(s, length(map, s), NONE);
            }
        }

        let mut found: Option<u16> = None;
        while let Some(s) = self.pop() {
            self.settle(s);
            self.stats.settled += 1;
            let Some((tail, head)) = tail_head(map, s) else {
                continue;
            };
            if head == goal {
                found = Some(s);
                break;
            }
            let d = self
                .dist
                .get(usize::from(s))
                .copied()
                .unwrap_or(f32::INFINITY);
            let (pt, ph) = (node_pos(map, tail), node_pos(map, head));
            let back = pt - ph;
            let clear = map
                .nodes
                .get(usize::from(head))
                .map_or(0.0, |n| n.clearance);
            for i in 0..self.out_states(head).len() {
                let Some(&o) = self.out_states(head).get(i) else {
                    break;
                };
                if self.is_settled(o) {
                    continue;
                }
                let Some((_, w)) = tail_head(map, o) else {
                    continue;
                };
                let alpha = turn_angle(back, node_pos(map, w) - ph);
                if clear >= et2(alpha, profile) {
                    self.relax(o, d + length(map, o), s);
                }
            }
        }
        let end = found.ok_or(RouteError::Unreachable)?;
        let total = self.dist.get(usize::from(end)).copied().unwrap_or(0.0);

        // Walk predecessors back to the start, then reverse.
        let mut s = end;
        let mut guard = 0usize;
        loop {
            let (tail, head) = tail_head(map, s).ok_or(RouteError::Unreachable)?;
            if path.is_empty() {
                path.push(head).map_err(|_| RouteError::PathTooLong)?;
            }
            path.push(tail).map_err(|_| RouteError::PathTooLong)?;
            let p = self.prev.get(usize::from(s)).copied().unwrap_or(NONE);
            if p == NONE {
                break;
            }
            s = p;
            guard += 1;
            if guard > states {
                return Err(RouteError::Unreachable);
            }
        }
        crate::slice::reverse(path);
        Ok(total)
    }
}
