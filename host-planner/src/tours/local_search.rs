//! Local search on closed tours: 2-opt and Or-opt (segment insertion, the "or-2opt" 3-opt
//! subset) over K-nearest neighbour lists with don't-look bits.
//!
//! Asymmetric matrices are handled exactly: a 2-opt move pays the cost difference of walking the
//! reversed segment backwards (prefix sums of forward and backward leg costs make that O(1)),
//! and Or-opt tries every segment both as it is (no reversal: the pure 3-opt "or" move) and reversed.

use std::collections::VecDeque;

use super::Matrix;
use super::costs::Costs;

/// Reusable local-search state (buffers sized for one problem).
#[derive(Debug)]
pub(crate) struct LocalSearch<'a> {
    c: &'a Costs,
    t: Vec<usize>,
    pos: Vec<usize>,
    fwd: Vec<f64>,
    bwd: Vec<f64>,
    /// Asymmetric costs: `ef[k] = d(t[k], t[k+1])`, `eb[k] = d(t[k+1], t[k])` (cyclic), so a
    /// move re-derives the prefix sums from the legs it kept instead of re-reading the matrix.
    ef: Vec<f64>,
    eb: Vec<f64>,
    new_ef: Vec<f64>,
    new_eb: Vec<f64>,
    queue: VecDeque<usize>,
    queued: Vec<bool>,
    scratch: Vec<usize>,
    /// Most improving moves per [`LocalSearch::run`] (`None`: `1000 · n`, a guard only).
    max_moves: Option<usize>,
}

/// Longest segment Or-opt moves.
const OR_MAX: usize = 3;

impl<'a> LocalSearch<'a> {
    pub fn new(c: &'a Costs) -> Self {
        let n = c.n;
        Self {
            c,
            t: Vec::with_capacity(n),
            pos: vec![0; n],
            fwd: vec![0.0; n],
            bwd: vec![0.0; n],
            ef: vec![0.0; n],
            eb: vec![0.0; n],
            new_ef: vec![0.0; n],
            new_eb: vec![0.0; n],
            queue: VecDeque::with_capacity(n),
            queued: vec![false; n],
            scratch: Vec::with_capacity(n),
            max_moves: None,
        }
    }

    /// Caps the improving moves of each run (a deterministic work bound).
    pub fn with_max_moves(mut self, moves: usize) -> Self {
        self.max_moves = Some(moves);
        self
    }

    /// Improves `tour` in place to a local optimum; `order` is the initial don't-look queue
    /// (every node once, any order). Returns the working cost.
    pub fn run(&mut self, tour: &mut Vec<usize>, order: &[usize]) -> f64 {
        let n = self.c.n;
        self.t.clear();
        self.t.extend_from_slice(tour);
        if n >= 5 {
            self.reindex();
            self.queued.iter_mut().for_each(|q| *q = false);
            self.queue.clear();
            for &v in order {
                self.push(v);
            }
            // Every move lowers the cost by more than `eps`; the cap only guards against
            // rounding pathologies.
            let mut budget = self.max_moves.unwrap_or(1000 * n);
            while let Some(a) = self.queue.pop_front() {
                if budget == 0 {
                    break;
                }
                self.queued[a] = false;
                if self.two_opt(a) || self.or_opt(a) {
                    self.push(a);
                    budget -= 1;
                }
            }
        }
        tour.clear();
        tour.extend_from_slice(&self.t);
        self.c.tour_cost(tour)
    }

    fn push(&mut self, v: usize) {
        if !self.queued[v] {
            self.queued[v] = true;
            self.queue.push_back(v);
        }
    }

    /// Positions, leg costs and prefix sums of the current tour, from the matrix.
    fn reindex(&mut self) {
        let n = self.t.len();
        for (k, &v) in self.t.iter().enumerate() {
            self.pos[v] = k;
        }
        if !self.c.symmetric {
            for k in 0..n {
                let (u, v) = (self.t[k], self.t[(k + 1) % n]);
                self.ef[k] = self.c.d(u, v);
                self.eb[k] = self.c.d(v, u);
            }
            self.prefix_sums();
        }
    }

    /// Like [`Self::reindex`] after `t` changed while `pos`, `ef` and `eb` still describe the
    /// previous tour: every leg the move kept (either direction) takes its cost from there, so
    /// only the few new legs read the matrix. The prefix sums are the same numbers a full
    /// [`Self::reindex`] computes.
    fn refresh(&mut self) {
        let n = self.t.len();
        if !self.c.symmetric {
            for k in 0..n {
                let (u, v) = (self.t[k], self.t[(k + 1) % n]);
                let (pu, pv) = (self.pos[u], self.pos[v]);
                if pv == (pu + 1) % n {
                    self.new_ef[k] = self.ef[pu];
                    self.new_eb[k] = self.eb[pu];
                } else if pu == (pv + 1) % n {
                    self.new_ef[k] = self.eb[pv];
                    self.new_eb[k] = self.ef[pv];
                } else {
                    self.new_ef[k] = self.c.d(u, v);
                    self.new_eb[k] = self.c.d(v, u);
                }
            }
            std::mem::swap(&mut self.ef, &mut self.new_ef);
            std::mem::swap(&mut self.eb, &mut self.new_eb);
        }
        for (k, &v) in self.t.iter().enumerate() {
            self.pos[v] = k;
        }
        if !self.c.symmetric {
            self.prefix_sums();
        }
    }

    fn prefix_sums(&mut self) {
        let n = self.t.len();
        let (mut f, mut b) = (0.0, 0.0);
        for k in 0..n {
            self.fwd[k] = f;
            self.bwd[k] = b;
            if k + 1 < n {
                f += self.ef[k];
                b += self.eb[k];
            }
        }
    }

    #[inline]
    fn succ(&self, v: usize) -> usize {
        self.t[(self.pos[v] + 1) % self.t.len()]
    }

    #[inline]
    fn pred(&self, v: usize) -> usize {
        let n = self.t.len();
        self.t[(self.pos[v] + n - 1) % n]
    }

    /// Gain of reversing positions `p+1..=q` (`p < q`), negative = improvement.
    fn two_opt_delta(&self, p: usize, q: usize) -> f64 {
        let n = self.t.len();
        let (a, b, c, d) = (self.t[p], self.t[p + 1], self.t[q], self.t[(q + 1) % n]);
        let mut delta = self.c.d(a, c) + self.c.d(b, d) - self.c.d(a, b) - self.c.d(c, d);
        if !self.c.symmetric {
            delta += (self.bwd[q] - self.bwd[p + 1]) - (self.fwd[q] - self.fwd[p + 1]);
        }
        delta
    }

    fn two_opt(&mut self, a: usize) -> bool {
        let n = self.t.len();
        let i = self.pos[a];
        for k in 0..self.c.neigh[a].len() {
            let cn = self.c.neigh[a][k];
            let j = self.pos[cn];
            for (x, y) in [(i, j), ((i + n - 1) % n, (j + n - 1) % n)] {
                let (p, q) = if x < y { (x, y) } else { (y, x) };
                if q <= p + 1 || (p == 0 && q == n - 1) {
                    continue;
                }
                if self.two_opt_delta(p, q) < -self.c.eps {
                    let ends = [self.t[p], self.t[p + 1], self.t[q], self.t[(q + 1) % n]];
                    self.reverse(p + 1, q);
                    ends.into_iter().for_each(|v| self.push(v));
                    return true;
                }
            }
        }
        false
    }

    /// Reverses positions `i..=j` (`i ≤ j`); on symmetric costs the shorter side is reversed.
    fn reverse(&mut self, i: usize, j: usize) {
        let n = self.t.len();
        let (mut lo, mut hi, len) = if self.c.symmetric && 2 * (j - i + 1) > n {
            (j + 1, i + n - 1, n - (j - i + 1))
        } else {
            (i, j, j - i + 1)
        };
        let symmetric = self.c.symmetric;
        for _ in 0..len / 2 {
            let (a, b) = (lo % n, hi % n);
            self.t.swap(a, b);
            if symmetric {
                self.pos[self.t[a]] = a;
                self.pos[self.t[b]] = b;
            }
            lo += 1;
            hi = hi + n - 1;
        }
        if !symmetric {
            self.refresh();
        }
    }

    fn or_opt(&mut self, a: usize) -> bool {
        let n = self.t.len();
        let i = self.pos[a];
        for len in 1..=OR_MAX.min(n - 3) {
            for start in [i, (i + n + 1 - len) % n] {
                if self.try_segment(start, len) {
                    return true;
                }
                if len == 1 {
                    break;
                }
            }
        }
        false
    }

    /// Tries moving the segment of `len` nodes starting at position `s` next to a neighbour.
    fn try_segment(&mut self, s: usize, len: usize) -> bool {
        let n = self.t.len();
        let c = self.c;
        let s0 = self.t[s];
        let sl = self.t[(s + len - 1) % n];
        let prev = self.t[(s + n - 1) % n];
        let next = self.t[(s + len) % n];
        let removed = c.d(prev, s0) + c.d(sl, next) - c.d(prev, next);
        let (mut inner_f, mut inner_b) = (0.0, 0.0);
        if !c.symmetric {
            for k in 0..len - 1 {
                let (u, v) = (self.t[(s + k) % n], self.t[(s + k + 1) % n]);
                inner_f += c.d(u, v);
                inner_b += c.d(v, u);
            }
        }
        let in_seg = |pos: &[usize], v: usize| (pos[v] + n - s) % n < len;
        for e in [s0, sl] {
            for &cn in &c.neigh[e] {
                if in_seg(&self.pos, cn) {
                    continue;
                }
                for (x, y) in [(cn, self.succ(cn)), (self.pred(cn), cn)] {
                    if in_seg(&self.pos, x) || in_seg(&self.pos, y) {
                        continue;
                    }
                    let base = removed + c.d(x, y);
                    let keep = c.d(x, s0) + c.d(sl, y) - base;
                    let flip = c.d(x, sl) + c.d(s0, y) + inner_b - inner_f - base;
                    let (delta, reversed) = if keep <= flip {
                        (keep, false)
                    } else {
                        (flip, true)
                    };
                    if delta < -c.eps {
                        self.move_segment(s, len, x, reversed);
                        [prev, next, s0, sl, x, y]
                            .into_iter()
                            .for_each(|v| self.push(v));
                        return true;
                    }
                }
            }
        }
        false
    }

    fn move_segment(&mut self, s: usize, len: usize, x: usize, reversed: bool) {
        let n = self.t.len();
        let mut seg: Vec<usize> = (0..len).map(|k| self.t[(s + k) % n]).collect();
        if reversed {
            seg.reverse();
        }
        self.scratch.clear();
        for k in 0..n - len {
            let v = self.t[(s + len + k) % n];
            self.scratch.push(v);
            if v == x {
                self.scratch.extend_from_slice(&seg);
            }
        }
        std::mem::swap(&mut self.t, &mut self.scratch);
        self.refresh();
    }
}

/// Improves the closed route `depot → route → depot` over `m` with this local search (all
/// nodes queued, in route order), at most `max_moves` improving moves; `route` is replaced only
/// by a strictly cheaper one, so it never gets longer.
pub(crate) fn improve_route(m: &Matrix, depot: usize, route: &mut Vec<usize>, max_moves: usize) {
    if route.len() < 4 {
        return;
    }
    let nodes: Vec<usize> = std::iter::once(depot)
        .chain(route.iter().copied())
        .collect();
    let c = Costs::new(&m.sub(&nodes), 8);
    let mut ls = LocalSearch::new(&c).with_max_moves(max_moves);
    let mut t: Vec<usize> = (0..nodes.len()).collect();
    let order = t.clone();
    ls.run(&mut t, &order);
    let z = t.iter().position(|&v| v == 0).unwrap_or(0);
    let better: Vec<usize> = t[z + 1..]
        .iter()
        .chain(&t[..z])
        .map(|&i| nodes[i])
        .collect();
    let cost = |r: &[usize]| {
        let inner: f64 = r.windows(2).map(|w| m.get(w[0], w[1])).sum();
        m.get(depot, r[0]) + inner + m.get(r[r.len() - 1], depot)
    };
    if cost(&better) < cost(route) {
        *route = better;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn untangles_a_crossed_square_tour() {
        let pts: Vec<[f64; 2]> = (0..12).map(|k| [(k % 4) as f64, (k / 4) as f64]).collect();
        let m = Matrix::euclidean(&pts);
        for sym in [true, false] {
            let m = if sym {
                m.clone()
            } else {
                Matrix::from_fn(12, |i, j| m.get(i, j) + if i < j { 0.5 } else { 0.0 })
            };
            let c = Costs::new(&m, 8);
            let mut ls = LocalSearch::new(&c);
            let mut t: Vec<usize> = vec![0, 5, 2, 7, 4, 9, 6, 11, 8, 1, 10, 3];
            let before = c.tour_cost(&t);
            let order: Vec<usize> = (0..12).collect();
            let after = ls.run(&mut t, &order);
            assert!(after < before);
            let mut s = t.clone();
            s.sort_unstable();
            assert_eq!(s, order);
            assert!((after - c.tour_cost(&t)).abs() < 1e-9);
        }
    }
}
