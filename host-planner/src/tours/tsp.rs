//! `solve_tsp`: closed tours from a depot and open paths with fixed ends over any cost matrix.
//!
//! Every shape is reduced to a closed tour on a derived matrix and solved by the memetic GA
//! (`ga.rs`). An open path `s → … → e` merges `s` and `e` into one node that leaves like `s`
//! and is entered like `e`; a path with a free end makes every return to `s` cost nothing.

use std::time::{Duration, Instant};

use super::Matrix;
use super::costs::Costs;
use super::ga::{self, GaConfig};
use super::progress::{ProgressSink, silent};

/// What kind of route to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A closed tour through every node, reported starting at `depot`.
    Closed {
        /// First node of the reported order.
        depot: usize,
    },
    /// An open path through every node from `start`, ending at `end` (or anywhere if `None`).
    Path {
        /// First node.
        start: usize,
        /// Last node, if fixed.
        end: Option<usize>,
    },
}

/// Options of `solve_tsp`. `Default` gives a closed tour from node 0, 10 s, 4 islands.
#[derive(Debug, Clone)]
pub struct TspOptions {
    /// Closed tour or open path.
    pub shape: Shape,
    /// Wall-clock budget, checked between epochs of [`EPOCH_GENERATIONS`] generations.
    pub time_limit: Duration,
    /// Seed of every random choice.
    pub seed: u64,
    /// Number of GA islands (fixed: the result does not depend on the number of threads).
    pub islands: usize,
    /// Run the islands on rayon's thread pool (same result as sequential).
    pub parallel: bool,
    /// Tours per island (0 = automatic: 12–40 by problem size).
    pub population: usize,
    /// Neighbour-list length K of the local search.
    pub neighbours: usize,
    /// Stop after this many generations.
    pub max_generations: Option<u64>,
    /// Stop once the best tour has not improved for this many generations
    /// (`None` = run until the time or generation limit).
    pub stall_generations: Option<u64>,
    /// Where the solver reports the time spent of its budget after every epoch (the caller
    /// decides how to show it).
    pub progress: ProgressSink,
}

/// Generations between migrations, clock checks and progress updates.
pub const EPOCH_GENERATIONS: u64 = ga::EPOCH;

impl Default for TspOptions {
    fn default() -> Self {
        Self {
            shape: Shape::Closed { depot: 0 },
            time_limit: Duration::from_secs(10),
            seed: 0,
            islands: 4,
            parallel: true,
            population: 0,
            neighbours: 10,
            max_generations: None,
            stall_generations: Some(400),
            progress: silent(),
        }
    }
}

/// A solved route.
#[derive(Debug, Clone, PartialEq)]
pub struct Tour {
    /// Node ids in visiting order: a closed tour starts at its depot and does not repeat it;
    /// a path lists every node from start to end.
    pub order: Vec<usize>,
    /// Cost under the input matrix (closing leg included for closed tours); `+∞` if the only
    /// tours found use a forbidden leg.
    pub cost: f64,
    /// GA generations run.
    pub generations: u64,
}

/// Why a TSP could not be posed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TspError {
    /// A depot, start or end index is not a node of the matrix.
    #[error("{what} node {index} is outside the matrix (n = {n})")]
    BadNode {
        /// "depot", "start" or "end".
        what: &'static str,
        /// The index given.
        index: usize,
        /// Matrix size.
        n: usize,
    },
}

/// Solves a TSP over `m` with the memetic GA. See [`TspOptions`] for the determinism contract.
pub fn solve_tsp(m: &Matrix, opts: &TspOptions) -> Result<Tour, TspError> {
    let n = m.len();
    let check = |what, index: usize| {
        if index < n {
            Ok(())
        } else {
            Err(TspError::BadNode { what, index, n })
        }
    };
    if n == 0 {
        return Ok(Tour {
            order: Vec::new(),
            cost: 0.0,
            generations: 0,
        });
    }
    match opts.shape {
        Shape::Closed { depot } => {
            check("depot", depot)?;
            let (t, g) = solve_closed(m, opts);
            let k = t.iter().position(|&v| v == depot).unwrap_or(0);
            let order: Vec<usize> = t[k..].iter().chain(&t[..k]).copied().collect();
            Ok(Tour {
                cost: m.closed_cost(&order),
                order,
                generations: g,
            })
        }
        Shape::Path { start, end: None } => {
            check("start", start)?;
            let d = Matrix::from_fn(n, |i, j| if j == start { 0.0 } else { m.get(i, j) });
            let (t, g) = solve_closed(&d, opts);
            let k = t.iter().position(|&v| v == start).unwrap_or(0);
            let order: Vec<usize> = t[k..].iter().chain(&t[..k]).copied().collect();
            Ok(Tour {
                cost: m.path_cost(&order),
                order,
                generations: g,
            })
        }
        Shape::Path {
            start,
            end: Some(end),
        } => {
            check("start", start)?;
            check("end", end)?;
            if start == end {
                let o = TspOptions {
                    shape: Shape::Closed { depot: start },
                    ..opts.clone()
                };
                let mut t = solve_tsp(m, &o)?;
                t.order.push(start);
                return Ok(t);
            }
            // Node 0 of the derived matrix is the merged start/end.
            let others: Vec<usize> = (0..n).filter(|&v| v != start && v != end).collect();
            let orig = |k: usize, leaving: bool| {
                if k == 0 {
                    if leaving { start } else { end }
                } else {
                    others[k - 1]
                }
            };
            let d = Matrix::from_fn(n - 1, |i, j| m.get(orig(i, true), orig(j, false)));
            let (t, g) = solve_closed(&d, opts);
            let k = t.iter().position(|&v| v == 0).unwrap_or(0);
            let mut order = vec![start];
            order.extend(t[k + 1..].iter().chain(&t[..k]).map(|&v| others[v - 1]));
            order.push(end);
            Ok(Tour {
                cost: m.path_cost(&order),
                order,
                generations: g,
            })
        }
    }
}

/// Closed tour over all nodes of `m` (any rotation) and the generations run.
fn solve_closed(m: &Matrix, opts: &TspOptions) -> (Vec<usize>, u64) {
    let n = m.len();
    if n <= 4 {
        return (brute_force(m), 0);
    }
    let c = Costs::new(m, opts.neighbours.max(4));
    let started = Instant::now();
    let population = if opts.population > 0 {
        opts.population
    } else {
        (n / 3).clamp(12, 40)
    };
    let cfg = GaConfig {
        seed: opts.seed,
        islands: opts.islands.max(1),
        population,
        parallel: opts.parallel,
        deadline: Some(started + opts.time_limit),
        max_generations: opts.max_generations,
        stall_generations: opts.stall_generations,
        mutation_rate: 0.1,
        restart_after: 25,
    };
    let limit_ms = opts.time_limit.as_millis().max(1) as u64;
    let result = ga::run(&c, &cfg, |gens, best| {
        let elapsed_ms = (started.elapsed().as_millis() as u64).min(limit_ms);
        opts.progress.update(
            elapsed_ms,
            limit_ms,
            &format!(
                "{:.0?} limit · gen {gens} · best {best:.2}",
                opts.time_limit
            ),
        );
    });
    opts.progress.finish();
    (result.tour, result.generations)
}

/// Exact tour for n ≤ 4 by enumeration (node 0 fixed).
fn brute_force(m: &Matrix) -> Vec<usize> {
    let n = m.len();
    let mut rest: Vec<usize> = (1..n).collect();
    let mut best = (f64::INFINITY, (0..n).collect::<Vec<_>>());
    permute(&mut rest, 0, &mut |p| {
        let t: Vec<usize> = std::iter::once(0).chain(p.iter().copied()).collect();
        let c = m.closed_cost(&t);
        if c < best.0 {
            best = (c, t);
        }
    });
    best.1
}

fn permute(v: &mut Vec<usize>, k: usize, f: &mut impl FnMut(&[usize])) {
    if k == v.len() {
        f(v);
        return;
    }
    for i in k..v.len() {
        v.swap(k, i);
        permute(v, k + 1, f);
        v.swap(k, i);
    }
}
