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
//! Speed: the inter-route moves are scored from the change alone (O(1) per candidate, `moves.rs`)
//! over granular neighbourhoods (a target's nearest targets), so a scan is O(n·K); the giant
//! tour's GA budget shrinks with n ([`giant_budget`]); each changed route is re-optimised from the
//! targets next to the changed legs only (don't-look bits).
//!
//! Determinism: `runs` independent searches with ChaCha8 streams `(seed, run)`, synchronised
//! every [`MINMAX_EPOCH`] iterations (the worst run restarts from the best solution every fourth
//! epoch), so a run stopped by its iteration cap or stall rule is identical for identical inputs
//! whatever the thread count. The clock is read after every iteration, as a safety net only: a
//! run cut by it is the one thing that depends on the machine.

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::costs::Costs;
use super::local_search::LocalSearch;
use super::progress::{ProgressSink, SolverProgress, silent};
use super::{Matrix, Shape, TspOptions, solve_tsp};

mod moves;
mod search;
use moves::{Owners, Scratch};
use search::{MIGRATE_EVERY, Run};

/// Iterations per epoch of the min-max search (between synchronisations of the searches).
pub const MINMAX_EPOCH: u64 = 20;

/// Neighbour-list length of the per-route TSP local search.
const POLISH_NEIGHBOURS: usize = 8;

/// Guard on the inter-route moves of one local search, per target.
const MAX_MOVES_PER_TARGET: usize = 20;

/// Nearest targets kept per node.
const NEAR: usize = 40;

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
    /// Wall-clock cap (checked after every iteration of every search; a safety net when
    /// `max_iterations` is set, the budget otherwise).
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
    /// Where the solver reports the time spent of its budget after every epoch (the caller
    /// decides how to show it).
    pub progress: ProgressSink,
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
            progress: silent(),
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
    /// The energy matrix is not the size of the main matrix.
    #[error("energy objective: energy matrix is {got}×{got}, expected {expected}×{expected}")]
    EnergyMatrixSize {
        /// Its size.
        got: usize,
        /// The main matrix's size.
        expected: usize,
    },
    /// The endurance list does not give one endurance per vehicle.
    #[error("energy objective: {endurances} endurances for {vehicles} vehicles")]
    EnduranceCount {
        /// Endurances given.
        endurances: usize,
        /// Vehicles.
        vehicles: usize,
    },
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

/// Lexicographic "a improves on b" for accepting local-search moves: the first entry that
/// differs by more than the tolerance is smaller, and no entry before it is larger at all. The
/// exact test on the prefix makes accepted moves strictly decreasing, so the search cannot
/// cycle through moves that are each "equal within tolerance" on the leading entries.
fn improves(a: &[f64], b: &[f64]) -> bool {
    for (x, y) in a.iter().zip(b) {
        let tol = REL * (1.0 + x.abs().max(y.abs()));
        if *x < y - tol {
            return true;
        }
        if *x > *y {
            return false;
        }
    }
    false
}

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

    fn route_cost(&self, k: usize, r: &[usize]) -> f64 {
        let d = self.depots[k];
        match (r.first(), r.last()) {
            (Some(&f), Some(&l)) => self.p.get(d, f) + self.p.path_cost(r) + self.p.get(l, d),
            _ => 0.0,
        }
    }

    /// Best place to insert `v` into route `k`: (position, added cost).
    fn best_insertion(&self, k: usize, r: &[usize], v: usize) -> (usize, f64) {
        let d = self.depots[k];
        let mut best = (0, f64::INFINITY);
        let mut prev = d;
        for (pos, &x) in r.iter().enumerate() {
            let delta = self.p.get(prev, v) + self.p.get(v, x) - self.p.get(prev, x);
            if delta < best.1 {
                best = (pos, delta);
            }
            prev = x;
        }
        let delta = self.p.get(prev, v) + self.p.get(v, d) - self.p.get(prev, d);
        if delta < best.1 {
            best = (r.len(), delta);
        }
        best
    }

    fn removal_gain(&self, k: usize, r: &[usize], i: usize) -> f64 {
        let d = self.depots[k];
        let prev = if i == 0 { d } else { r[i - 1] };
        let next = if i + 1 == r.len() { d } else { r[i + 1] };
        self.p.get(prev, r[i]) + self.p.get(r[i], next) - self.p.get(prev, next)
    }

    /// Re-optimises one route with the TSP local search (2-opt + Or-opt over neighbour lists
    /// with don't-look bits). `touched`: the targets next to the legs that changed since the
    /// route was last locally optimal (only they start in the queue); `None` = every node, in a
    /// random order. The neighbour lists come from the problem's nearest-target lists
    /// (filtered to the route, the depot merged in), so no O(r² log r) sort per call.
    fn polish_route(
        &self,
        k: usize,
        r: &mut Vec<usize>,
        touched: Option<&[usize]>,
        rng: &mut impl Rng,
    ) {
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
        let sub = self.p.sub(&nodes);
        let mut local = vec![usize::MAX; self.p.len()];
        for (i, &v) in nodes.iter().enumerate() {
            local[v] = i;
        }
        let kk = POLISH_NEIGHBOURS.min(nodes.len() - 1);
        let key = |i: usize, j: usize| sub.get(i, j).min(sub.get(j, i));
        let neigh: Vec<Vec<usize>> = (0..nodes.len())
            .map(|i| {
                let mut o: Vec<usize> = self.near[nodes[i]]
                    .iter()
                    .map(|&w| local[w])
                    .filter(|&j| j != usize::MAX && j != 0 && j != i)
                    .take(kk)
                    .collect();
                if i != 0 {
                    // The depot is no target, so not in the lists: merge it in.
                    let at = o.partition_point(|&j| key(i, j) <= key(i, 0));
                    if at < kk {
                        o.insert(at, 0);
                        o.truncate(kk);
                    }
                }
                if o.len() < kk {
                    // Too few route-mates among the nearest targets: sort them all.
                    let cmp =
                        |a: &usize, b: &usize| key(i, *a).total_cmp(&key(i, *b)).then(a.cmp(b));
                    o = (0..nodes.len()).filter(|&j| j != i).collect();
                    o.sort_by(cmp);
                    o.truncate(kk);
                }
                o
            })
            .collect();
        let c = Costs::with_neighbours(&sub, neigh);
        let mut ls = LocalSearch::new(&c);
        let mut t: Vec<usize> = (0..nodes.len()).collect();
        let order: Vec<usize> = match touched {
            None => {
                let mut order = t.clone();
                for i in (1..order.len()).rev() {
                    order.swap(i, rng.random_range(0..=i));
                }
                order
            }
            Some(tv) => std::iter::once(0)
                .chain(tv.iter().map(|&v| local[v]).filter(|&j| j != usize::MAX))
                .collect(),
        };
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

    /// Local search to a local optimum of relocate, swap and 2-opt* moves (`moves.rs`), each
    /// changed route re-optimised by the TSP local search. `touched`: the targets next to the
    /// legs changed since `s` was last a local optimum (`None`: `s` is arbitrary).
    fn improve(&self, s: &mut Sol, rng: &mut impl Rng, touched: Option<&[usize]>) {
        let m = s.routes.len();
        let mut owners = Owners::new(self.p.len(), s);
        match touched {
            None => {
                for k in 0..m {
                    self.polish_route(k, &mut s.routes[k], None, rng);
                    s.costs[k] = self.route_cost(k, &s.routes[k]);
                }
            }
            Some(t) => {
                let mut per: Vec<Vec<usize>> = vec![Vec::new(); m];
                for &v in t {
                    if let Some(k) = owners.route_of(v) {
                        per[k].push(v);
                    }
                }
                for (k, tk) in per.iter().enumerate() {
                    if !tk.is_empty() {
                        self.polish_route(k, &mut s.routes[k], Some(tk), rng);
                        s.costs[k] = self.route_cost(k, &s.routes[k]);
                    }
                }
            }
        }
        for k in 0..m {
            owners.update(s, k);
        }
        let mut sc = Scratch::default();
        // A guard only: every move strictly improves the key, so this is never reached.
        let mut moves_left = MAX_MOVES_PER_TARGET * self.targets.len().max(1);
        while moves_left > 0 {
            moves_left -= 1;
            let cur = self.key(&s.costs);
            let mut moved = None;
            'src: for a in self.sources(s) {
                for mv in [Self::relocate, Self::swap, Self::two_opt_star] {
                    if let Some(ap) = mv(self, s, a, &cur, &owners, &mut sc) {
                        moved = Some((a, ap));
                        break 'src;
                    }
                }
            }
            let Some((a, ap)) = moved else { break };
            for k in [a, ap.other] {
                owners.update(s, k);
                let tk: Vec<usize> = ap
                    .touched
                    .iter()
                    .copied()
                    .filter(|&v| owners.route_of(v) == Some(k))
                    .collect();
                self.polish_route(k, &mut s.routes[k], Some(&tk), rng);
                s.costs[k] = self.route_cost(k, &s.routes[k]);
                owners.update(s, k);
            }
        }
    }

    /// Ruin (a random target and its nearest targets) and recreate (cheapest-max insertion).
    /// Returns the targets next to the changed legs.
    fn perturb(&self, s: &mut Sol, rng: &mut impl Rng) -> Vec<usize> {
        let n_t = self.targets.len();
        if n_t == 0 {
            return Vec::new();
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
        let mut out = vec![false; self.p.len()];
        removed.iter().for_each(|&v| out[v] = true);
        // The targets next to each hole (they are joined by a new leg).
        let mut touched: Vec<usize> = Vec::with_capacity(4 * removed.len());
        for r in &mut s.routes {
            for i in 0..r.len() {
                if !out[r[i]] {
                    continue;
                }
                if i > 0 && !out[r[i - 1]] {
                    touched.push(r[i - 1]);
                }
                if i + 1 < r.len() && !out[r[i + 1]] {
                    touched.push(r[i + 1]);
                }
            }
            r.retain(|&v| !out[v]);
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
                let (pos, add) = self.best_insertion(b, &s.routes[b], v);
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
                touched.push(v);
            }
        }
        touched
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

/// GA budget of the giant tour over `n` nodes: (population, 0 = automatic; generations). Up
/// to 400 nodes the GA's own population and 40 generations; above, the work of one generation
/// grows with n (every child is locally optimised), so 12 tours and about 12,000 / n
/// generations (a multiple of the GA's epoch, at least one epoch): about 4 at 2,300 nodes.
fn giant_budget(n: usize) -> (usize, u64) {
    if n <= 400 {
        (0, 40)
    } else {
        let e = super::EPOCH_GENERATIONS;
        (12, ((12_000 / n as u64) / e * e).clamp(e, 40))
    }
}

/// Solves the min-max mTSP over `m`: vehicle `k` starts and ends at `depots[k]`; every other
/// node is a target visited exactly once.
///
/// The steps: check the inputs and pick the matrix the search optimises
/// ([`search_matrix`]), list the targets and their nearest targets ([`Problem::new`]), solve
/// the giant tour ([`Problem::giant_tour`]), run the synchronised searches from its split
/// ([`search`]), and report the best solution under the main matrix ([`Problem::solution`]).
pub fn solve_minmax(
    m: &Matrix,
    depots: &[usize],
    opts: &MinMaxOptions,
) -> Result<MinMaxSolution, MinMaxError> {
    let (p, endurance) = search_matrix(m, depots, &opts.objective)?;
    let prob = Problem::new(p, depots, endurance, opts.parallel);
    let started = Instant::now();
    let deadline = started + opts.time_limit;
    let giant = prob.giant_tour(opts);
    let (best, iterations) = search(&prob, &giant, opts, started, deadline);
    Ok(prob.solution(m, &best, iterations))
}

/// Checks the launch points and the objective's data against `m`; returns the matrix the
/// search optimises (`m` itself, or the energy matrix) and the endurances (energy only).
fn search_matrix<'a>(
    m: &'a Matrix,
    depots: &[usize],
    objective: &'a MinMaxObjective,
) -> Result<(&'a Matrix, Option<Vec<f64>>), MinMaxError> {
    let n = m.len();
    if depots.is_empty() {
        return Err(MinMaxError::NoVehicles);
    }
    if let Some((vehicle, &index)) = depots.iter().enumerate().find(|(_, d)| **d >= n) {
        return Err(MinMaxError::BadDepot { vehicle, index, n });
    }
    match objective {
        MinMaxObjective::LongestTour => Ok((m, None)),
        MinMaxObjective::Energy { energy, endurance } => {
            if energy.len() != n {
                return Err(MinMaxError::EnergyMatrixSize {
                    got: energy.len(),
                    expected: n,
                });
            }
            if endurance.len() != depots.len() {
                return Err(MinMaxError::EnduranceCount {
                    endurances: endurance.len(),
                    vehicles: depots.len(),
                });
            }
            Ok((energy, Some(endurance.clone())))
        }
    }
}

impl<'a> Problem<'a> {
    /// The problem over the search matrix `p`: every node that is no launch point is a target;
    /// each node's [`NEAR`] nearest targets (by the shorter direction, ties by index).
    fn new(p: &'a Matrix, depots: &[usize], endurance: Option<Vec<f64>>, parallel: bool) -> Self {
        let n = p.len();
        let mut is_depot = vec![false; n];
        depots.iter().for_each(|&d| is_depot[d] = true);
        let targets: Vec<usize> = (0..n).filter(|&v| !is_depot[v]).collect();
        let nearest = |v: usize| {
            let mut o: Vec<usize> = targets.iter().copied().filter(|&t| t != v).collect();
            let key = |t: usize| p.get(v, t).min(p.get(t, v));
            let cmp = |a: &usize, b: &usize| key(*a).total_cmp(&key(*b)).then(a.cmp(b));
            if NEAR < o.len() {
                o.select_nth_unstable_by(NEAR, cmp);
                o.truncate(NEAR);
            }
            o.sort_by(cmp);
            o
        };
        let near: Vec<Vec<usize>> = if parallel {
            (0..n).into_par_iter().map(nearest).collect()
        } else {
            (0..n).map(nearest).collect()
        };
        Problem {
            p,
            depots: depots.to_vec(),
            targets,
            near,
            endurance,
        }
    }

    /// The giant TSP tour through the first launch point and every target (the launch point
    /// left out), solved with the GA budget of [`giant_budget`]; if the TSP solver refuses,
    /// the targets in index order.
    fn giant_tour(&self, opts: &MinMaxOptions) -> Vec<usize> {
        let mut giant_nodes = vec![self.depots[0]];
        giant_nodes.extend(&self.targets);
        let gm = self.p.sub(&giant_nodes);
        let (population, generations) = giant_budget(giant_nodes.len());
        let tsp = TspOptions {
            shape: Shape::Closed { depot: 0 },
            // A safety net only: the generation cap bounds the work.
            time_limit: opts.time_limit,
            seed: opts.seed,
            islands: 1,
            parallel: false,
            population,
            max_generations: Some(generations),
            stall_generations: Some(12),
            ..TspOptions::default()
        };
        let giant = solve_tsp(&gm, &tsp)
            .map(|t| t.order)
            .unwrap_or_else(|_| (0..giant_nodes.len()).collect());
        giant.iter().skip(1).map(|&i| giant_nodes[i]).collect()
    }

    /// Search `r` of [`search`]: its own ChaCha8 stream `(seed, r + 1)`, started from the
    /// split of the giant tour (reversed for odd `r`), locally optimised.
    fn start_run(&self, giant: &[usize], seed: u64, r: usize) -> Run<'a> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(r as u64 + 1);
        let mut s = if r % 2 == 1 {
            let mut rev = giant.to_vec();
            rev.reverse();
            self.eval(self.split(&rev))
        } else {
            self.eval(self.split(giant))
        };
        self.improve(&mut s, &mut rng, None);
        let mut run = Run {
            rng,
            search: self.clone(),
            cur: s.clone(),
            rec: s.clone(),
            bst: s.clone(),
            since: 0,
            giant: giant.to_vec(),
        };
        run.adopt(&s, self.endurance.is_none());
        run
    }

    /// The best solution of the searches (the first of equals).
    fn best_of(&self, runs: &[Run<'_>]) -> Sol {
        let mut b = &runs[0].bst;
        for x in runs {
            if better(&self.key(&x.bst.costs), &self.key(&b.costs)) {
                b = &x.bst;
            }
        }
        b.clone()
    }

    /// The search whose best solution is the worst (the last of equals).
    fn worst_of(&self, runs: &[Run<'_>]) -> usize {
        (0..runs.len())
            .max_by(|&x, &y| {
                let (kx, ky) = (self.key(&runs[x].bst.costs), self.key(&runs[y].bst.costs));
                if better(&ky, &kx) {
                    std::cmp::Ordering::Greater
                } else if better(&kx, &ky) {
                    std::cmp::Ordering::Less
                } else {
                    y.cmp(&x)
                }
            })
            .unwrap_or(0)
    }

    /// The answer: each route with its launch point first, its costs under the main matrix
    /// `m`, its energies under the search matrix (energy objective), and feasibility.
    fn solution(&self, m: &Matrix, best: &Sol, iterations: u64) -> MinMaxSolution {
        let tours: Vec<Vec<usize>> = best
            .routes
            .iter()
            .enumerate()
            .map(|(k, r)| {
                std::iter::once(self.depots[k])
                    .chain(r.iter().copied())
                    .collect()
            })
            .collect();
        let costs: Vec<f64> = tours.iter().map(|t| m.closed_cost(t)).collect();
        let energies = self.endurance.as_ref().map(|_| {
            tours
                .iter()
                .map(|t| self.p.closed_cost(t))
                .collect::<Vec<f64>>()
        });
        let feasible = costs.iter().all(|c| c.is_finite())
            && match (&energies, &self.endurance) {
                (Some(e), Some(end)) => e.iter().zip(end).all(|(e, l)| *e <= *l),
                _ => true,
            };
        MinMaxSolution {
            max_cost: costs.iter().copied().fold(0.0, f64::max),
            total_cost: costs.iter().sum(),
            tours,
            costs,
            energies,
            feasible,
            iterations,
        }
    }
}

/// The synchronised searches: `opts.runs` searches started from the giant tour's split run
/// [`MINMAX_EPOCH`] iterations at a time; after every epoch the best solution is updated and,
/// every [`MIGRATE_EVERY`] epochs, the worst search restarts from it. Stops at the iteration
/// cap, the stall limit or the `deadline`. Returns the best solution and the iterations run
/// (summed over the searches).
fn search(
    prob: &Problem<'_>,
    giant: &[usize],
    opts: &MinMaxOptions,
    started: Instant,
    deadline: Instant,
) -> (Sol, u64) {
    let runs = opts.runs.max(1);
    let minmax = prob.endurance.is_none();
    let start = |r: usize| prob.start_run(giant, opts.seed, r);
    let mut states: Vec<Run<'_>> = if opts.parallel {
        (0..runs).into_par_iter().map(start).collect()
    } else {
        (0..runs).map(start).collect()
    };
    let mut best = prob.best_of(&states);
    let (mut iters, mut stall, mut epoch, mut total) = (0u64, 0u64, 0u64, 0u64);
    let mut reporter = Reporter::new(opts, started);
    loop {
        let out_of_time = Instant::now() >= deadline;
        let capped = opts.max_iterations.is_some_and(|c| iters >= c);
        let stalled = opts.stall_iterations.is_some_and(|c| stall >= c);
        if out_of_time || capped || stalled || prob.targets.is_empty() {
            break;
        }
        let k = opts
            .max_iterations
            .map_or(MINMAX_EPOCH, |c| (c - iters).min(MINMAX_EPOCH));
        let step = |run: &mut Run<'_>| run.epoch(prob, minmax, k, deadline);
        let done: Vec<u64> = if opts.parallel {
            states.par_iter_mut().map(step).collect()
        } else {
            states.iter_mut().map(step).collect()
        };
        total += done.iter().sum::<u64>();
        iters += k;
        epoch += 1;
        let b = prob.best_of(&states);
        if better(&prob.key(&b.costs), &prob.key(&best.costs)) {
            best = b;
            stall = 0;
        } else {
            stall += k;
        }
        if epoch.is_multiple_of(MIGRATE_EVERY) && runs > 1 {
            let worst = prob.worst_of(&states);
            states[worst].adopt(&best, minmax);
        }
        reporter.update(iters, &best);
    }
    reporter.finish();
    (best, total)
}

/// What [`search`] tells the options' [`SolverProgress`] sink after every epoch: the time spent
/// of the limit, the iterations and the best longest tour.
struct Reporter<'a> {
    sink: &'a dyn SolverProgress,
    started: Instant,
    limit: Duration,
}

impl<'a> Reporter<'a> {
    fn new(opts: &'a MinMaxOptions, started: Instant) -> Self {
        Reporter {
            sink: opts.progress.as_ref(),
            started,
            limit: opts.time_limit,
        }
    }

    /// Reports the elapsed time, the iterations and the best longest tour.
    fn update(&mut self, iters: u64, best: &Sol) {
        let msg = format!(
            "iter {iters} · longest {:.2}",
            best.costs.iter().copied().fold(0.0, f64::max)
        );
        self.sink.update(
            self.started.elapsed().as_millis() as u64,
            self.limit.as_millis().max(1) as u64,
            &msg,
        );
    }

    fn finish(self) {
        self.sink.finish();
    }
}
