//! The inter-route moves of the min-max local search, scored from the change alone.
//!
//! Every candidate is evaluated in O(1): a removal or an insertion changes two or three legs,
//! and a 2-opt* (tail exchange, no reversal, so exact on asymmetric costs) is priced from prefix
//! sums of each route's legs. Keys are built from the two changed route costs without copying
//! the solution ([`Keyer`]). Candidates are *granular*: a target is only inserted next to one of
//! its nearest targets (or next to a depot), swapped with one of its nearest targets, and tails
//! are only exchanged where a new leg joins a target to one of its nearest targets (or to a
//! depot), so one scan is O(n·K) instead of O(n²).

use super::{Problem, Sol, improves};

/// Nearest targets next to which a relocated target is tried.
const RELOCATE_NEAR: usize = 20;
/// Nearest targets (in other routes) a target is swapped with.
const SWAP_PARTNERS: usize = 12;
/// Nearest targets next to which each swapped target is re-inserted.
const SWAP_NEAR: usize = 10;
/// Nearest targets that may become a new leg's head in a 2-opt* move.
const TWO_OPT_NEAR: usize = 20;

/// Sentinel for "not in any route" in [`Owners`].
const NONE: usize = usize::MAX;

/// Where every target sits: `(route, index)`.
#[derive(Debug, Clone)]
pub(super) struct Owners(Vec<(usize, usize)>);

impl Owners {
    pub(super) fn new(n: usize, s: &Sol) -> Self {
        let mut o = Self(vec![(NONE, 0); n]);
        for k in 0..s.routes.len() {
            o.update(s, k);
        }
        o
    }

    /// Refreshes the entries of route `k` (targets never leave every route during a local
    /// search, so updating the changed routes is enough).
    pub(super) fn update(&mut self, s: &Sol, k: usize) {
        for (i, &v) in s.routes[k].iter().enumerate() {
            self.0[v] = (k, i);
        }
    }

    #[inline]
    fn get(&self, v: usize) -> (usize, usize) {
        self.0[v]
    }

    /// The route holding `v`, if any.
    pub(super) fn route_of(&self, v: usize) -> Option<usize> {
        let (k, _) = self.0[v];
        (k != NONE).then_some(k)
    }
}

/// Keys of candidate solutions that differ from the current one in two routes.
struct Keyer<'s> {
    costs: &'s [f64],
    limits: Option<&'s [f64]>,
    excess: f64,
    total: f64,
    /// Sorted-costs key: the routes longest first, so a candidate key is a merge, not a sort.
    order: Vec<usize>,
}

impl<'s> Keyer<'s> {
    fn new(p: &'s Problem<'_>, costs: &'s [f64]) -> Self {
        let limits = p.endurance.as_deref();
        let excess = limits.map_or(0.0, |e| {
            costs.iter().zip(e).map(|(c, e)| (c - e).max(0.0)).sum()
        });
        let mut order: Vec<usize> = Vec::new();
        if limits.is_none() {
            order.extend(0..costs.len());
            order.sort_by(|&x, &y| costs[y].total_cmp(&costs[x]).then(x.cmp(&y)));
        }
        Self {
            costs,
            limits,
            excess,
            total: costs.iter().sum(),
            order,
        }
    }

    /// The key with route `a` at cost `ca` and route `b` at cost `cb`, written into `out`.
    fn key2(&self, a: usize, ca: f64, b: usize, cb: f64, out: &mut Vec<f64>) {
        out.clear();
        match self.limits {
            Some(e) => {
                let ex = |k: usize, c: f64| (c - e[k]).max(0.0);
                let excess = self.excess - ex(a, self.costs[a]) - ex(b, self.costs[b])
                    + ex(a, ca)
                    + ex(b, cb);
                let total = self.total - self.costs[a] - self.costs[b] + ca + cb;
                out.push(excess.max(0.0));
                out.push(total);
            }
            None => {
                // The other routes in order, the two new costs merged in (longest first).
                let ins = if ca >= cb { [ca, cb] } else { [cb, ca] };
                let mut next = 0;
                for &k in &self.order {
                    if k == a || k == b {
                        continue;
                    }
                    let c = self.costs[k];
                    while next < 2 && ins[next] > c {
                        out.push(ins[next]);
                        next += 1;
                    }
                    out.push(c);
                }
                out.extend_from_slice(&ins[next..]);
            }
        }
    }
}

/// Reusable buffers of one local search.
#[derive(Debug, Default)]
pub(super) struct Scratch {
    best: Vec<f64>,
    cand: Vec<f64>,
    gaps: Vec<(usize, usize)>,
    pre: Vec<Vec<f64>>,
    suf: Vec<Vec<f64>>,
}

impl Scratch {
    /// Scores a candidate; keeps it as the best so far when it beats it.
    fn offer(&mut self, keyer: &Keyer<'_>, a: usize, ca: f64, b: usize, cb: f64) -> bool {
        keyer.key2(a, ca, b, cb, &mut self.cand);
        if improves(&self.cand, &self.best) {
            std::mem::swap(&mut self.cand, &mut self.best);
            true
        } else {
            false
        }
    }
}

/// An applied move: the other changed route and the targets next to the changed legs (the
/// local search's starting queue when both routes are re-optimised).
pub(super) struct Applied {
    pub other: usize,
    pub touched: Vec<usize>,
}

/// Neighbours of position `i` in route `r` (targets only).
fn around(r: &[usize], i: usize, out: &mut Vec<usize>) {
    if i > 0 {
        out.push(r[i - 1]);
    }
    if i < r.len() {
        out.push(r[i]);
    }
}

impl Problem<'_> {
    /// Added cost of inserting `v` before original index `g` of route `k` (`g == len`: at the
    /// end) once the element at `skip` is removed: (position in the reduced route, delta).
    #[inline]
    fn gap_cost(
        &self,
        k: usize,
        r: &[usize],
        skip: Option<usize>,
        g: usize,
        v: usize,
    ) -> (usize, f64) {
        let d = self.depots[k];
        let mut q = g;
        if Some(q) == skip {
            q += 1;
        }
        let next = if q < r.len() { r[q] } else { d };
        let mut pi = g;
        let prev = loop {
            if pi == 0 {
                break d;
            }
            pi -= 1;
            if Some(pi) != skip {
                break r[pi];
            }
        };
        let pos = g - usize::from(skip.is_some_and(|s| s < g));
        (
            pos,
            self.p.get(prev, v) + self.p.get(v, next) - self.p.get(prev, next),
        )
    }

    /// Candidate gaps of route `k` for target `v`: next to each of its `SWAP_NEAR` nearest targets
    /// that lie in `k` (other than `skip`), at both depot ends and, with `skip`, in its slot.
    fn gaps_near(
        &self,
        owners: &Owners,
        k: usize,
        len: usize,
        skip: Option<usize>,
        v: usize,
        out: &mut Vec<(usize, usize)>,
    ) {
        out.clear();
        for &w in self.near[v].iter().take(SWAP_NEAR) {
            let (b, j) = owners.get(w);
            if b == k && Some(j) != skip {
                out.push((k, j));
                out.push((k, j + 1));
            }
        }
        out.push((k, 0));
        out.push((k, len));
        if let Some(s) = skip {
            out.push((k, s));
        }
    }

    /// Best relocation of a target of route `a` into another route.
    pub(super) fn relocate(
        &self,
        s: &mut Sol,
        a: usize,
        cur: &[f64],
        owners: &Owners,
        sc: &mut Scratch,
    ) -> Option<Applied> {
        let keyer = Keyer::new(self, &s.costs);
        sc.best.clear();
        sc.best.extend_from_slice(cur);
        let mut best: Option<(usize, usize, usize)> = None;
        let ra = &s.routes[a];
        let m = s.routes.len();
        for i in 0..ra.len() {
            let v = ra[i];
            let ca = s.costs[a] - self.removal_gain(a, ra, i);
            sc.gaps.clear();
            for &w in self.near[v].iter().take(RELOCATE_NEAR) {
                let (b, j) = owners.get(w);
                if b != a && b != NONE {
                    sc.gaps.push((b, j));
                    sc.gaps.push((b, j + 1));
                }
            }
            for b in (0..m).filter(|&b| b != a) {
                sc.gaps.push((b, 0));
                sc.gaps.push((b, s.routes[b].len()));
            }
            for gi in 0..sc.gaps.len() {
                let (b, g) = sc.gaps[gi];
                let (pos, add) = self.gap_cost(b, &s.routes[b], None, g, v);
                if sc.offer(&keyer, a, ca, b, s.costs[b] + add) {
                    best = Some((i, b, pos));
                }
            }
        }
        let (i, b, pos) = best?;
        let v = s.routes[a].remove(i);
        s.routes[b].insert(pos, v);
        let mut touched = vec![v];
        around(&s.routes[a], i, &mut touched);
        Some(Applied { other: b, touched })
    }

    /// Best exchange of a target of route `a` with one of its nearest targets in another
    /// route, each re-inserted at its best granular position.
    pub(super) fn swap(
        &self,
        s: &mut Sol,
        a: usize,
        cur: &[f64],
        owners: &Owners,
        sc: &mut Scratch,
    ) -> Option<Applied> {
        let keyer = Keyer::new(self, &s.costs);
        sc.best.clear();
        sc.best.extend_from_slice(cur);
        let mut best: Option<(usize, usize, usize, usize, usize)> = None;
        let ra = &s.routes[a];
        let m = s.routes.len();
        for i in 0..ra.len() {
            let v = ra[i];
            let gain_a = self.removal_gain(a, ra, i);
            for &w in self.near[v].iter().take(SWAP_PARTNERS) {
                let (b, j) = owners.get(w);
                if b == NONE || b == a || b >= m {
                    continue;
                }
                let rb = &s.routes[b];
                let mut ins_a = (0, f64::INFINITY);
                self.gaps_near(owners, a, ra.len(), Some(i), w, &mut sc.gaps);
                for &(_, g) in &sc.gaps {
                    let c = self.gap_cost(a, ra, Some(i), g, w);
                    if c.1 < ins_a.1 {
                        ins_a = c;
                    }
                }
                let mut ins_b = (0, f64::INFINITY);
                self.gaps_near(owners, b, rb.len(), Some(j), v, &mut sc.gaps);
                for &(_, g) in &sc.gaps {
                    let c = self.gap_cost(b, rb, Some(j), g, v);
                    if c.1 < ins_b.1 {
                        ins_b = c;
                    }
                }
                let ca = s.costs[a] - gain_a + ins_a.1;
                let cb = s.costs[b] - self.removal_gain(b, rb, j) + ins_b.1;
                if sc.offer(&keyer, a, ca, b, cb) {
                    best = Some((i, b, j, ins_a.0, ins_b.0));
                }
            }
        }
        let (i, b, j, pa, pb) = best?;
        let v = s.routes[a].remove(i);
        let w = s.routes[b].remove(j);
        let mut touched = vec![v, w];
        around(&s.routes[a], i, &mut touched);
        around(&s.routes[b], j, &mut touched);
        s.routes[a].insert(pa, w);
        s.routes[b].insert(pb, v);
        Some(Applied { other: b, touched })
    }

    /// Best 2-opt* move (exchange of tails) between route `a` and another route. Cut `(i, j)`:
    /// `a` keeps its first `i` targets and continues with `b`'s targets from `j`, `b` keeps its
    /// first `j` and continues with `a`'s from `i`; each returns to its own depot.
    pub(super) fn two_opt_star(
        &self,
        s: &mut Sol,
        a: usize,
        cur: &[f64],
        owners: &Owners,
        sc: &mut Scratch,
    ) -> Option<Applied> {
        let p = self.p;
        let m = s.routes.len();
        sc.pre.resize_with(m, Vec::new);
        sc.suf.resize_with(m, Vec::new);
        for k in 0..m {
            let r = &s.routes[k];
            let pre = &mut sc.pre[k];
            pre.clear();
            pre.push(0.0);
            let mut prev = self.depots[k];
            for &x in r {
                let last = pre[pre.len() - 1];
                pre.push(last + p.get(prev, x));
                prev = x;
            }
            let suf = &mut sc.suf[k];
            suf.clear();
            suf.resize(r.len() + 1, 0.0);
            for i in (0..r.len().saturating_sub(1)).rev() {
                suf[i] = suf[i + 1] + p.get(r[i], r[i + 1]);
            }
        }
        // Cost of route k's first i targets followed by `tail` from j, back to depot k.
        let joined = |k: usize, head: &[usize], i: usize, tail: &[usize], suf: &[f64], j: usize| {
            let d = self.depots[k];
            let x = if i == 0 { d } else { head[i - 1] };
            if j < tail.len() {
                sc_pre(&sc.pre, k, i) + p.get(x, tail[j]) + suf[j] + p.get(tail[tail.len() - 1], d)
            } else if i == 0 {
                0.0
            } else {
                sc_pre(&sc.pre, k, i) + p.get(x, d)
            }
        };
        let keyer = Keyer::new(self, &s.costs);
        let mut best_key = cur.to_vec();
        let mut cand = Vec::with_capacity(cur.len());
        let mut best: Option<(usize, usize, usize)> = None;
        let ra = &s.routes[a];
        let mut eval = |b: usize, i: usize, j: usize, best_key: &mut Vec<f64>| {
            let rb = &s.routes[b];
            if (i == ra.len() && j == rb.len()) || (i == 0 && j == 0) {
                return;
            }
            let ca = joined(a, ra, i, rb, &sc.suf[b], j);
            let cb = joined(b, rb, j, ra, &sc.suf[a], i);
            keyer.key2(a, ca, b, cb, &mut cand);
            if improves(&cand, best_key) {
                std::mem::swap(&mut cand, best_key);
                best = Some((b, i, j));
            }
        };
        for i in 0..=ra.len() {
            // New leg ra[i-1] → rb[j]: rb[j] one of ra[i-1]'s nearest targets.
            if i > 0 {
                for &w in self.near[ra[i - 1]].iter().take(TWO_OPT_NEAR) {
                    let (b, j) = owners.get(w);
                    if b != a && b != NONE {
                        eval(b, i, j, &mut best_key);
                    }
                }
            }
            // New leg rb[j-1] → ra[i]: rb[j-1] one of ra[i]'s nearest targets.
            if i < ra.len() {
                for &w in self.near[ra[i]].iter().take(TWO_OPT_NEAR) {
                    let (b, j) = owners.get(w);
                    if b != a && b != NONE {
                        eval(b, i, j + 1, &mut best_key);
                    }
                }
            }
            // Tails to or from a depot.
            for b in (0..m).filter(|&b| b != a) {
                eval(b, i, 0, &mut best_key);
                eval(b, i, s.routes[b].len(), &mut best_key);
            }
        }
        let (b, i, j) = best?;
        let mut touched = Vec::with_capacity(4);
        around(&s.routes[a], i, &mut touched);
        around(&s.routes[b], j, &mut touched);
        let tail_a = s.routes[a].split_off(i);
        let tail_b = s.routes[b].split_off(j);
        s.routes[a].extend(tail_b);
        s.routes[b].extend(tail_a);
        Some(Applied { other: b, touched })
    }
}

#[inline]
fn sc_pre(pre: &[Vec<f64>], k: usize, i: usize) -> f64 {
    pre[k][i]
}
