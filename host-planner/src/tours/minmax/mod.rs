//! Direct min-max mTSP: every vehicle leaves its launch point and returns to it, every target is
//! visited exactly once, and the objective is the longest tour (or the total energy under each
//! vehicle's endurance).
//!
//! Method: a giant TSP tour cut by an optimal min-max split (dynamic programming), then iterated
//! local search. The local search moves targets out of the critical (longest) tour: relocate to
//! the best position of another tour, swap with a nearby target of another tour, and 2-opt*
//! (exchange of tour tails, no reversal, so exact on asymmetric costs); every changed tour is
//! re-optimised with the TSP local search (2-opt + Or-opt). The perturbation is ruin and
//! recreate: a target and its nearest targets are removed and reinserted greedily where they
//! stay under the current bound at the least added length. For min-max each search works on
//! a bounded version: total excess over a bound just below the best longest tour (weighted
//! `PENALTY`), then total length, which is a far smoother landscape than the maximum itself; the
//! bound drops whenever a better longest tour appears. Acceptance is record-to-record (within
//! `DEVIATION` = 3 % of the record under the current bound); a search that has not improved for
//! `RESTART_AFTER` iterations restarts from the split of the giant tour at a random rotation.
//!
//! Solutions are compared lexicographically on the tour costs sorted longest first (so ties on
//! the longest tour are broken by the second longest, and so on); for the energy objective on
//! (energy over endurance summed over vehicles, total energy).
//!
//! Determinism: `runs` independent searches with ChaCha8 streams `(seed, run)`, synchronised
//! every [`MINMAX_EPOCH`] iterations (the clock is only read there; the worst run restarts from
//! the best solution every fourth epoch), so a run stopped by its iteration cap or stall rule is
//! identical for identical inputs whatever the thread count.

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::costs::Costs;
use super::local_search::LocalSearch;
use super::{Matrix, Shape, TspOptions, solve_tsp};

mod search;
use search::{MIGRATE_EVERY, Run};

/// Iterations per epoch of the min-max search.
pub const MINMAX_EPOCH: u64 = 20;

/// What the min-max solver minimises.
#[derive(Debug, Clone, PartialEq)]
pub enum MinMaxObjective {
    /// The longest tour under the main matrix (the mission time).
    LongestTour,
    /// Total energy under `energy`, each vehicle's tour energy within `endurance[k]`.
    Energy {
        /// Energy per leg (same nodes as the main matrix).
        energy: Matrix,
        /// Energy available to each vehicle.
        endurance: Vec<f64>,
    },
}

/// Options of [`solve_minmax`].
#[derive(Debug, Clone)]
pub struct MinMaxOptions {
    /// The objective.
    pub objective: MinMaxObjective,
    /// Wall-clock budget, read between epochs.
    pub time_limit: Duration,
    /// Seed of every random choice.
    pub seed: u64,
    /// Independent searches (fixed; not the number of threads).
    pub runs: usize,
    /// Run the searches on rayon's pool (same result as sequential).
    pub parallel: bool,
    /// Stop after this many iterations per run.
    pub max_iterations: Option<u64>,
    /// Stop once the best solution has not improved for this many iterations.
    pub stall_iterations: Option<u64>,
    /// Draw a progress bar on stderr once the run lasts longer than a moment.
    pub progress: bool,
}

impl Default for MinMaxOptions {
    fn default() -> Self {
        Self {
            objective: MinMaxObjective::LongestTour,
            time_limit: Duration::from_secs(10),
            seed: 0,
            runs: 4,
            parallel: true,
            max_iterations: None,
            stall_iterations: None,
            progress: false,
        }
    }
}

/// A min-max solution.
#[derive(Debug, Clone, PartialEq)]
pub struct MinMaxSolution {
    /// Tour of vehicle `k`: its launch point first (not repeated at the end), then its targets.
    pub tours: Vec<Vec<usize>>,
    /// Closed-tour cost of each vehicle under the main matrix.
    pub costs: Vec<f64>,
    /// Longest of `costs`.
    pub max_cost: f64,
    /// Sum of `costs`.
    pub total_cost: f64,
    /// Energy of each tour (energy objective only).
    pub energies: Option<Vec<f64>>,
    /// False when some tour exceeds its vehicle's endurance or uses a forbidden leg.
    pub feasible: bool,
    /// Iterations run (summed over the searches).
    pub iterations: u64,
}

/// Why a min-max problem could not be posed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MinMaxError {
    /// No vehicles.
    #[error("min-max mTSP needs at least one vehicle")]
    NoVehicles,
    /// A launch point is not a node of the matrix.
    #[error("launch point {index} of vehicle {vehicle} is outside the matrix (n = {n})")]
    BadDepot {
        /// Vehicle index.
        vehicle: usize,
        /// The node given.
        index: usize,
        /// Matrix size.
        n: usize,
    },
    /// The energy matrix or endurance list does not match.
    #[error("energy objective: {0}")]
    BadEnergy(String),
}

#[derive(Debug, Clone)]
struct Problem<'a> {
    /// The matrix the search optimises (time, or energy).
    p: &'a Matrix,
    depots: Vec<usize>,
    targets: Vec<usize>,
    /// Per node: nearest targets by the search matrix (both directions), nearest first.
    near: Vec<Vec<usize>>,
    endurance: Option<Vec<f64>>,
}

#[derive(Debug, Clone)]
struct Sol {
    routes: Vec<Vec<usize>>,
    costs: Vec<f64>,
}

const REL: f64 = 1e-9;

/// Lexicographic "a is better than b".
fn better(a: &[f64], b: &[f64]) -> bool {
    for (x, y) in a.iter().zip(b) {
        let tol = REL * (1.0 + x.abs().max(y.abs()));
        if *x < y - tol {
            return true;
        }
        if *x > y + tol {
            return false;
        }
    }
    false
}

impl Problem<'_> {
    fn key(&self, costs: &[f64]) -> Vec<f64> {
        match &self.endurance {
            None => {
                let mut k = costs.to_vec();
                k.sort_by(|a, b| b.total_cmp(a));
                k
            }
            Some(e) => {
                let excess = costs.iter().zip(e).map(|(c, e)| (c - e).max(0.0)).sum();
                vec![excess, costs.iter().sum()]
            }
        }
    }

    fn key_with(&self, costs: &[f64], changes: &[(usize, f64)]) -> Vec<f64> {
        let mut c = costs.to_vec();
        for &(k, v) in changes {
            c[k] = v;
        }
        self.key(&c)
    }

    fn route_cost(&self, k: usize, r: &[usize]) -> f64 {
        let d = self.depots[k];
        match (r.first(), r.last()) {
            (Some(&f), Some(&l)) => self.p.get(d, f) + self.p.path_cost(r) + self.p.get(l, d),
            _ => 0.0,
        }
    }

    /// Best place to insert `v` into route `k` with its element `skip` removed:
    /// (position in the reduced route, added cost).
    fn best_insertion(&self, k: usize, r: &[usize], skip: Option<usize>, v: usize) -> (usize, f64) {
        let d = self.depots[k];
        let mut best = (0, f64::INFINITY);
        let mut prev = d;
        let mut pos = 0;
        for (i, &x) in r.iter().enumerate() {
            if Some(i) == skip {
                continue;
            }
            let delta = self.p.get(prev, v) + self.p.get(v, x) - self.p.get(prev, x);
            if delta < best.1 {
                best = (pos, delta);
            }
            prev = x;
            pos += 1;
        }
        let delta = self.p.get(prev, v) + self.p.get(v, d) - self.p.get(prev, d);
        if delta < best.1 {
            best = (pos, delta);
        }
        best
    }

    fn removal_gain(&self, k: usize, r: &[usize], i: usize) -> f64 {
        let d = self.depots[k];
        let prev = if i == 0 { d } else { r[i - 1] };
        let next = if i + 1 == r.len() { d } else { r[i + 1] };
        self.p.get(prev, r[i]) + self.p.get(r[i], next) - self.p.get(prev, next)
    }

    /// Re-optimises one route with the TSP local search.
    fn polish_route(&self, k: usize, r: &mut Vec<usize>, rng: &mut impl Rng) {
        if r.len() < 4 {
            if r.len() == 3 {
                // Three targets: try the other orientation (asymmetric) and the three orders.
                let cands = [
                    [r[0], r[1], r[2]],
                    [r[0], r[2], r[1]],
                    [r[1], r[0], r[2]],
                    [r[2], r[1], r[0]],
                    [r[1], r[2], r[0]],
                    [r[2], r[0], r[1]],
                ];
                let best = cands.iter().min_by(|a, b| {
                    self.route_cost(k, &a[..])
                        .total_cmp(&self.route_cost(k, &b[..]))
                });
                if let Some(b) = best {
                    r.copy_from_slice(b);
                }
            }
            return;
        }
        let nodes: Vec<usize> = std::iter::once(self.depots[k])
            .chain(r.iter().copied())
            .collect();
        let c = Costs::new(&self.p.sub(&nodes), 8);
        let mut ls = LocalSearch::new(&c);
        let mut t: Vec<usize> = (0..nodes.len()).collect();
        let mut order = t.clone();
        for i in (1..order.len()).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        ls.run(&mut t, &order);
        let z = t.iter().position(|&v| v == 0).unwrap_or(0);
        let rotated: Vec<usize> = t[z + 1..]
            .iter()
            .chain(&t[..z])
            .map(|&i| nodes[i])
            .collect();
        if self.route_cost(k, &rotated) < self.route_cost(k, r) {
            *r = rotated;
        }
    }

    fn eval(&self, routes: Vec<Vec<usize>>) -> Sol {
        let costs = routes
            .iter()
            .enumerate()
            .map(|(k, r)| self.route_cost(k, r))
            .collect();
        Sol { routes, costs }
    }

    /// The routes moves start from, longest first (min-max), or every route (energy).
    fn sources(&self, s: &Sol) -> Vec<usize> {
        let mut order: Vec<usize> = (0..s.routes.len()).collect();
        if self.endurance.is_none() {
            order.sort_by(|&x, &y| s.costs[y].total_cmp(&s.costs[x]).then(x.cmp(&y)));
        }
        order
    }

    /// Local search to a local optimum of relocate, swap and 2-opt* moves.
    fn improve(&self, s: &mut Sol, rng: &mut impl Rng) {
        let m = s.routes.len();
        for k in 0..m {
            self.polish_route(k, &mut s.routes[k], rng);
            s.costs[k] = self.route_cost(k, &s.routes[k]);
        }
        loop {
            let cur = self.key(&s.costs);
            let mut moved = None;
            'src: for a in self.sources(s) {
                for mv in [Self::relocate, Self::swap, Self::two_opt_star] {
                    if let Some(b) = mv(self, s, a, &cur) {
                        moved = Some((a, b));
                        break 'src;
                    }
                }
            }
            let Some((a, b)) = moved else { break };
            for k in [a, b] {
                self.polish_route(k, &mut s.routes[k], rng);
                s.costs[k] = self.route_cost(k, &s.routes[k]);
            }
        }
    }

    fn relocate(&self, s: &mut Sol, a: usize, cur: &[f64]) -> Option<usize> {
        let mut best: Option<(Vec<f64>, usize, usize, usize)> = None;
        for i in 0..s.routes[a].len() {
            let v = s.routes[a][i];
            let ca = s.costs[a] - self.removal_gain(a, &s.routes[a], i);
            for b in 0..s.routes.len() {
                if b == a {
                    continue;
                }
                let (pos, add) = self.best_insertion(b, &s.routes[b], None, v);
                let key = self.key_with(&s.costs, &[(a, ca), (b, s.costs[b] + add)]);
                if better(&key, best.as_ref().map_or(cur, |x| &x.0)) {
                    best = Some((key, i, b, pos));
                }
            }
        }
        let (_, i, b, pos) = best?;
        let v = s.routes[a].remove(i);
        s.routes[b].insert(pos, v);
        Some(b)
    }

    fn swap(&self, s: &mut Sol, a: usize, cur: &[f64]) -> Option<usize> {
        let m = s.routes.len();
        let mut owner = vec![(usize::MAX, 0); self.p.len()];
        for (k, r) in s.routes.iter().enumerate() {
            for (i, &v) in r.iter().enumerate() {
                owner[v] = (k, i);
            }
        }
        let mut best: Option<(Vec<f64>, usize, usize, usize, usize, usize)> = None;
        for i in 0..s.routes[a].len() {
            let v = s.routes[a][i];
            for &w in self.near[v].iter().take(12) {
                let (b, j) = owner[w];
                if b == usize::MAX || b == a || b >= m {
                    continue;
                }
                let (pa, add_a) = self.best_insertion(a, &s.routes[a], Some(i), w);
                let (pb, add_b) = self.best_insertion(b, &s.routes[b], Some(j), v);
                let ca = s.costs[a] - self.removal_gain(a, &s.routes[a], i) + add_a;
                let cb = s.costs[b] - self.removal_gain(b, &s.routes[b], j) + add_b;
                let key = self.key_with(&s.costs, &[(a, ca), (b, cb)]);
                if better(&key, best.as_ref().map_or(cur, |x| &x.0)) {
                    best = Some((key, i, b, j, pa, pb));
                }
            }
        }
        let (_, i, b, j, pa, pb) = best?;
        let v = s.routes[a].remove(i);
        let w = s.routes[b].remove(j);
        s.routes[a].insert(pa, w);
        s.routes[b].insert(pb, v);
        Some(b)
    }

    fn two_opt_star(&self, s: &mut Sol, a: usize, cur: &[f64]) -> Option<usize> {
        let p = self.p;
        let prefix = |k: usize, r: &[usize]| {
            let mut out = vec![0.0; r.len() + 1];
            let mut prev = self.depots[k];
            for (i, &x) in r.iter().enumerate() {
                out[i + 1] = out[i] + p.get(prev, x);
                prev = x;
            }
            out
        };
        let inner_suffix = |r: &[usize]| {
            let mut out = vec![0.0; r.len() + 1];
            for i in (0..r.len().saturating_sub(1)).rev() {
                out[i] = out[i + 1] + p.get(r[i], r[i + 1]);
            }
            out
        };
        // Cost of `head` (first i of route k, from depot k) followed by `tail` (from j) back to depot k.
        let joined = |k: usize,
                      pre: &[f64],
                      head: &[usize],
                      i: usize,
                      tail: &[usize],
                      suf: &[f64],
                      j: usize| {
            let d = self.depots[k];
            let x = if i == 0 { d } else { head[i - 1] };
            if j < tail.len() {
                pre[i] + p.get(x, tail[j]) + suf[j] + p.get(tail[tail.len() - 1], d)
            } else if i == 0 {
                0.0
            } else {
                pre[i] + p.get(x, d)
            }
        };
        let ra = &s.routes[a];
        let (pre_a, suf_a) = (prefix(a, ra), inner_suffix(ra));
        let mut best: Option<(Vec<f64>, usize, usize, usize)> = None;
        for b in 0..s.routes.len() {
            if b == a {
                continue;
            }
            let rb = &s.routes[b];
            let (pre_b, suf_b) = (prefix(b, rb), inner_suffix(rb));
            for i in 0..=ra.len() {
                for j in 0..=rb.len() {
                    if (i == ra.len() && j == rb.len()) || (i == 0 && j == 0) {
                        continue;
                    }
                    let ca = joined(a, &pre_a, ra, i, rb, &suf_b, j);
                    let cb = joined(b, &pre_b, rb, j, ra, &suf_a, i);
                    let key = self.key_with(&s.costs, &[(a, ca), (b, cb)]);
                    if better(&key, best.as_ref().map_or(cur, |x| &x.0)) {
                        best = Some((key, b, i, j));
                    }
                }
            }
        }
        let (_, b, i, j) = best?;
        let tail_a = s.routes[a].split_off(i);
        let tail_b = s.routes[b].split_off(j);
        s.routes[a].extend(tail_b);
        s.routes[b].extend(tail_a);
        Some(b)
    }

    /// Ruin (a random target and its nearest targets) and recreate (cheapest-max insertion).
    fn perturb(&self, s: &mut Sol, rng: &mut impl Rng) {
        let n_t = self.targets.len();
        if n_t == 0 {
            return;
        }
        let q_max = (n_t / 3).clamp(3, 40).min(n_t);
        let q = rng.random_range(2.min(q_max)..=q_max);
        // Half the time the ruin starts in the longest tour, which decides the objective.
        let longest = (0..s.routes.len())
            .max_by(|&x, &y| s.costs[x].total_cmp(&s.costs[y]).then(y.cmp(&x)))
            .unwrap_or(0);
        let seed =
            if self.endurance.is_none() && !s.routes[longest].is_empty() && rng.random_bool(0.5) {
                s.routes[longest][rng.random_range(0..s.routes[longest].len())]
            } else {
                self.targets[rng.random_range(0..n_t)]
            };
        let mut removed: Vec<usize> = std::iter::once(seed)
            .chain(self.near[seed].iter().copied())
            .take(q)
            .collect();
        for r in &mut s.routes {
            r.retain(|v| !removed.contains(v));
        }
        for (k, r) in s.routes.iter().enumerate() {
            s.costs[k] = self.route_cost(k, r);
        }
        for i in (1..removed.len()).rev() {
            removed.swap(i, rng.random_range(0..=i));
        }
        // Recreate: cheapest insertion among the tours that stay within the current longest
        // tour (energy: within endurance); if none, the insertion that keeps the tour shortest.
        let cap = |s: &Sol, b: usize| match &self.endurance {
            None => s.costs.iter().copied().fold(0.0, f64::max),
            Some(e) => e[b],
        };
        for v in removed {
            let mut fit: Option<(f64, usize, usize)> = None;
            let mut over: Option<(f64, usize, usize)> = None;
            for b in 0..s.routes.len() {
                let (pos, add) = self.best_insertion(b, &s.routes[b], None, v);
                let noisy = add * (1.0 + 0.1 * rng.random::<f64>());
                if s.costs[b] + add <= cap(s, b) {
                    if fit.is_none_or(|x| noisy < x.0) {
                        fit = Some((noisy, b, pos));
                    }
                } else {
                    let after = (s.costs[b] + add) / cap(s, b).max(1e-12);
                    if over.is_none_or(|x| after < x.0) {
                        over = Some((after, b, pos));
                    }
                }
            }
            if let Some((_, b, pos)) = fit.or(over) {
                s.routes[b].insert(pos, v);
                s.costs[b] = self.route_cost(b, &s.routes[b]);
            }
        }
    }

    /// Min-max split of a giant tour (targets in order) into consecutive routes, vehicle by vehicle.
    fn split(&self, g: &[usize]) -> Vec<Vec<usize>> {
        let (m, n) = (self.depots.len(), g.len());
        let scale: Vec<f64> = (0..m)
            .map(|k| {
                self.endurance
                    .as_ref()
                    .map_or(1.0, |e| 1.0 / e[k].max(1e-12))
            })
            .collect();
        let mut pre = vec![0.0; n + 1];
        for i in 1..n {
            pre[i + 1] = pre[i] + self.p.get(g[i - 1], g[i]);
        }
        let seg = |k: usize, j: usize, i: usize| {
            if i == j {
                return 0.0;
            }
            let d = self.depots[k];
            (self.p.get(d, g[j]) + (pre[i] - pre[j + 1]) + self.p.get(g[i - 1], d)) * scale[k]
        };
        let mut f = vec![vec![f64::INFINITY; n + 1]; m + 1];
        let mut back = vec![vec![0usize; n + 1]; m + 1];
        f[0][0] = 0.0;
        for k in 1..=m {
            for i in 0..=n {
                for j in 0..=i {
                    let v = f[k - 1][j].max(seg(k - 1, j, i));
                    if v < f[k][i] {
                        f[k][i] = v;
                        back[k][i] = j;
                    }
                }
            }
        }
        let mut routes = vec![Vec::new(); m];
        let mut i = n;
        for k in (1..=m).rev() {
            let j = back[k][i];
            routes[k - 1] = g[j..i].to_vec();
            i = j;
        }
        routes
    }
}

/// Solves the min-max mTSP over `m`: vehicle `k` starts and ends at `depots[k]`; every other
/// node is a target visited exactly once.
pub fn solve_minmax(
    m: &Matrix,
    depots: &[usize],
    opts: &MinMaxOptions,
) -> Result<MinMaxSolution, MinMaxError> {
    let n = m.len();
    if depots.is_empty() {
        return Err(MinMaxError::NoVehicles);
    }
    if let Some((vehicle, &index)) = depots.iter().enumerate().find(|(_, d)| **d >= n) {
        return Err(MinMaxError::BadDepot { vehicle, index, n });
    }
    let (p, endurance) = match &opts.objective {
        MinMaxObjective::LongestTour => (m, None),
        MinMaxObjective::Energy { energy, endurance } => {
            if energy.len() != n {
                return Err(MinMaxError::BadEnergy(format!(
                    "energy matrix is {}×{0}, expected {n}×{n}",
                    energy.len()
                )));
            }
            if endurance.len() != depots.len() {
                return Err(MinMaxError::BadEnergy(format!(
                    "{} endurances for {} vehicles",
                    endurance.len(),
                    depots.len()
                )));
            }
            (energy, Some(endurance.clone()))
        }
    };
    let mut is_depot = vec![false; n];
    depots.iter().for_each(|&d| is_depot[d] = true);
    let targets: Vec<usize> = (0..n).filter(|&v| !is_depot[v]).collect();
    let near = (0..n)
        .map(|v| {
            let mut o: Vec<usize> = targets.iter().copied().filter(|&t| t != v).collect();
            let key = |t: usize| p.get(v, t).min(p.get(t, v));
            o.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
            o.truncate(40);
            o
        })
        .collect();
    let prob = Problem {
        p,
        depots: depots.to_vec(),
        targets,
        near,
        endurance,
    };
    let started = Instant::now();
    let deadline = started + opts.time_limit;

    // Giant tour through the first launch point and every target, then the min-max split.
    let mut giant_nodes = vec![depots[0]];
    giant_nodes.extend(&prob.targets);
    let gm = p.sub(&giant_nodes);
    let tsp = TspOptions {
        shape: Shape::Closed { depot: 0 },
        time_limit: opts.time_limit / 10,
        seed: opts.seed,
        islands: 1,
        parallel: false,
        max_generations: Some(40),
        stall_generations: Some(12),
        ..TspOptions::default()
    };
    let giant = solve_tsp(&gm, &tsp)
        .map(|t| t.order)
        .unwrap_or_else(|_| (0..giant_nodes.len()).collect());
    let g: Vec<usize> = giant.iter().skip(1).map(|&i| giant_nodes[i]).collect();
    let runs = opts.runs.max(1);
    let minmax = prob.endurance.is_none();
    let mut states: Vec<Run<'_>> = (0..runs)
        .map(|r| {
            let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
            rng.set_stream(r as u64 + 1);
            let mut s = prob.eval(prob.split(&g));
            if r % 2 == 1 {
                let mut rev = g.clone();
                rev.reverse();
                s = prob.eval(prob.split(&rev));
            }
            prob.improve(&mut s, &mut rng);
            let mut run = Run {
                rng,
                search: prob.clone(),
                cur: s.clone(),
                rec: s.clone(),
                bst: s.clone(),
                since: 0,
                giant: g.clone(),
            };
            run.adopt(&s, minmax);
            run
        })
        .collect();
    let best_of = |st: &[Run<'_>]| {
        let mut b = &st[0].bst;
        for x in st {
            if better(&prob.key(&x.bst.costs), &prob.key(&b.costs)) {
                b = &x.bst;
            }
        }
        b.clone()
    };
    let mut best = best_of(&states);
    let (mut iters, mut stall, mut epoch) = (0u64, 0u64, 0u64);
    let mut bar: Option<indicatif::ProgressBar> = None;
    loop {
        let out_of_time = Instant::now() >= deadline;
        let capped = opts.max_iterations.is_some_and(|c| iters >= c);
        let stalled = opts.stall_iterations.is_some_and(|c| stall >= c);
        if out_of_time || capped || stalled || prob.targets.is_empty() {
            break;
        }
        let step = |run: &mut Run<'_>| run.epoch(&prob, minmax);
        if opts.parallel {
            states.par_iter_mut().for_each(step);
        } else {
            states.iter_mut().for_each(step);
        }
        iters += MINMAX_EPOCH;
        epoch += 1;
        let b = best_of(&states);
        if better(&prob.key(&b.costs), &prob.key(&best.costs)) {
            best = b;
            stall = 0;
        } else {
            stall += MINMAX_EPOCH;
        }
        if epoch.is_multiple_of(MIGRATE_EVERY) && runs > 1 {
            let worst = (0..runs)
                .max_by(|&x, &y| {
                    let (kx, ky) = (
                        prob.key(&states[x].bst.costs),
                        prob.key(&states[y].bst.costs),
                    );
                    if better(&ky, &kx) {
                        std::cmp::Ordering::Greater
                    } else if better(&kx, &ky) {
                        std::cmp::Ordering::Less
                    } else {
                        y.cmp(&x)
                    }
                })
                .unwrap_or(0);
            states[worst].adopt(&best, minmax);
        }
        if opts.progress {
            let el = started.elapsed();
            if bar.is_none() && el > Duration::from_millis(300) {
                let pb = indicatif::ProgressBar::new(opts.time_limit.as_millis().max(1) as u64);
                pb.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{spinner} min-max [{bar:30}] {elapsed} {msg}",
                    )
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                bar = Some(pb);
            }
            if let Some(pb) = &bar {
                pb.set_position(el.as_millis() as u64);
                pb.set_message(format!(
                    "iter {iters} · longest {:.2}",
                    best.costs.iter().copied().fold(0.0, f64::max)
                ));
            }
        }
    }
    if let Some(pb) = bar {
        pb.finish_and_clear();
    }
    let tours: Vec<Vec<usize>> = best
        .routes
        .iter()
        .enumerate()
        .map(|(k, r)| {
            std::iter::once(depots[k])
                .chain(r.iter().copied())
                .collect()
        })
        .collect();
    let costs: Vec<f64> = tours.iter().map(|t| m.closed_cost(t)).collect();
    let energies = prob
        .endurance
        .as_ref()
        .map(|_| tours.iter().map(|t| p.closed_cost(t)).collect::<Vec<f64>>());
    let feasible = costs.iter().all(|c| c.is_finite())
        && match (&energies, &prob.endurance) {
            (Some(e), Some(end)) => e.iter().zip(end).all(|(e, l)| *e <= *l),
            _ => true,
        };
    Ok(MinMaxSolution {
        max_cost: costs.iter().copied().fold(0.0, f64::max),
        total_cost: costs.iter().sum(),
        tours,
        costs,
        energies,
        feasible,
        iterations: iters * runs as u64,
    })
}
