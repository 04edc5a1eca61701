//! Node exchange (NEA, docs/method.md, Step 9-3: NEA): equalise region tour times by moving single
//! nodes between adjacent regions.
//!
//! While two adjacent regions' tour times differ by more than `Td`, the node of the longer tour
//! that is closest to the adjacent (shorter) tour moves into it; both TSPs are re-solved and the
//! mTSP constraint `|t_p − t_q| ≤ Tt` is re-checked. An exchange is kept only if it lowers
//! `max − min`; the pairs are tried from the largest difference down, and NEA stops when
//! `max − min < Td` or no exchange lowers it any more. So `max − min` never increases.

use super::{Matrix, Shape, Tour, TspOptions, solve_tsp};

/// Options of [`nea`].
#[derive(Debug, Clone)]
pub struct NeaOptions {
    /// Threshold `Td`: stop once `max − min < td`; only pairs differing by more than it exchange.
    pub td: f64,
    /// The mTSP constraint `Tt` re-checked after every exchange.
    pub tt: f64,
    /// Adjacent region pairs; `None` = every pair is adjacent.
    pub adjacency: Option<Vec<(usize, usize)>>,
    /// Upper bound on exchanges.
    pub max_exchanges: usize,
    /// How each region's TSP is (re-)solved; the seed is offset per solve.
    pub tsp: TspOptions,
}

impl Default for NeaOptions {
    fn default() -> Self {
        Self {
            td: 0.0,
            tt: f64::INFINITY,
            adjacency: None,
            max_exchanges: 1000,
            tsp: TspOptions {
                time_limit: std::time::Duration::from_secs(2),
                stall_generations: Some(40),
                ..TspOptions::default()
            },
        }
    }
}

/// One accepted exchange.
#[derive(Debug, Clone, PartialEq)]
pub struct Exchange {
    /// The node moved.
    pub node: usize,
    /// Region it left (the longer tour).
    pub from: usize,
    /// Region it joined.
    pub to: usize,
    /// `(t_from, t_to)` before the exchange.
    pub times_before: (f64, f64),
    /// `(t_from, t_to)` after re-solving both.
    pub times_after: (f64, f64),
    /// `max − min` over all regions before.
    pub spread_before: f64,
    /// `max − min` after.
    pub spread_after: f64,
    /// Whether every pair now satisfies `|t_p − t_q| ≤ Tt`.
    pub constraint_ok: bool,
}

/// Why NEA stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NeaStop {
    /// `max − min < Td`.
    WithinThreshold,
    /// No exchange between adjacent regions lowers `max − min`.
    NoDecrease,
    /// `max_exchanges` reached.
    ExchangeLimit,
}

/// Result of [`nea`].
#[derive(Debug, Clone, PartialEq)]
pub struct NeaResult {
    /// Region node sets after the exchanges (the depot is not included).
    pub regions: Vec<Vec<usize>>,
    /// Tour of each region (starting at its depot when it has one).
    pub tours: Vec<Tour>,
    /// Accepted exchanges in order.
    pub exchanges: Vec<Exchange>,
    /// Final `max − min`.
    pub spread: f64,
    /// Final check of `|t_p − t_q| ≤ Tt` for all pairs.
    pub constraint_ok: bool,
    /// Why it stopped.
    pub stop: NeaStop,
}

#[derive(Debug)]
struct Solver<'a> {
    m: &'a Matrix,
    depots: &'a [Option<usize>],
    opts: &'a NeaOptions,
    solves: u64,
}

impl Solver<'_> {
    /// Closed tour over region `k`'s nodes (from its depot, if any), in original node ids.
    fn solve(&mut self, k: usize, nodes: &[usize]) -> Tour {
        let mut all: Vec<usize> = self.depots.get(k).copied().flatten().into_iter().collect();
        all.extend(
            nodes
                .iter()
                .copied()
                .filter(|v| Some(*v) != self.depots.get(k).copied().flatten()),
        );
        let sub = self.m.sub(&all);
        self.solves += 1;
        let o = TspOptions {
            shape: Shape::Closed { depot: 0 },
            seed: self.opts.tsp.seed.wrapping_add(self.solves),
            progress: super::silent(),
            ..self.opts.tsp.clone()
        };
        match solve_tsp(&sub, &o) {
            Ok(t) => Tour {
                order: t.order.iter().map(|&i| all[i]).collect(),
                cost: t.cost,
                generations: t.generations,
            },
            Err(_) => Tour {
                order: all.clone(),
                cost: self.m.closed_cost(&all),
                generations: 0,
            },
        }
    }
}

fn spread(t: &[Tour]) -> f64 {
    let max = t.iter().map(|t| t.cost).fold(f64::NEG_INFINITY, f64::max);
    let min = t.iter().map(|t| t.cost).fold(f64::INFINITY, f64::min);
    if t.is_empty() { 0.0 } else { max - min }
}

/// Runs NEA over `regions` (node sets of `m`). `depots[k]`, when `Some`, is the launch point
/// every tour of region `k` starts and ends at; `depots` may be shorter than `regions`.
pub fn nea(
    m: &Matrix,
    depots: &[Option<usize>],
    regions: Vec<Vec<usize>>,
    opts: &NeaOptions,
) -> NeaResult {
    let mut s = Solver {
        m,
        depots,
        opts,
        solves: 0,
    };
    let mut regions = regions;
    let mut tours: Vec<Tour> = regions
        .iter()
        .enumerate()
        .map(|(k, r)| s.solve(k, r))
        .collect();
    let r = regions.len();
    let pairs: Vec<(usize, usize)> = opts
        .adjacency
        .clone()
        .unwrap_or_else(|| {
            (0..r)
                .flat_map(|p| (p + 1..r).map(move |q| (p, q)))
                .collect()
        })
        .into_iter()
        .filter(|&(p, q)| p < r && q < r && p != q)
        .collect();
    let mut exchanges = Vec::new();
    let stop = loop {
        let sp = spread(&tours);
        if sp < opts.td {
            break NeaStop::WithinThreshold;
        }
        if exchanges.len() >= opts.max_exchanges {
            break NeaStop::ExchangeLimit;
        }
        // Adjacent pairs as (longer, shorter), largest difference first.
        let mut cands: Vec<(usize, usize)> = pairs
            .iter()
            .map(|&(p, q)| {
                if tours[p].cost >= tours[q].cost {
                    (p, q)
                } else {
                    (q, p)
                }
            })
            .filter(|&(p, q)| tours[p].cost - tours[q].cost > opts.td && regions[p].len() > 1)
            .collect();
        cands.sort_by(|a, b| {
            let (da, db) = (
                tours[a.0].cost - tours[a.1].cost,
                tours[b.0].cost - tours[b.1].cost,
            );
            db.total_cmp(&da).then(a.cmp(b))
        });
        cands.dedup();
        let mut accepted = false;
        for (p, q) in cands {
            let dp = depots.get(p).copied().flatten();
            let target: Vec<usize> = tours[q].order.clone();
            let near = |v: usize| {
                target
                    .iter()
                    .map(|&u| m.get(v, u).min(m.get(u, v)))
                    .fold(f64::INFINITY, f64::min)
            };
            let Some(v) = regions[p]
                .iter()
                .copied()
                .filter(|&v| Some(v) != dp)
                .min_by(|&a, &b| near(a).total_cmp(&near(b)).then(a.cmp(&b)))
            else {
                continue;
            };
            let np: Vec<usize> = regions[p].iter().copied().filter(|&x| x != v).collect();
            let mut nq = regions[q].clone();
            nq.push(v);
            let (tp, tq) = (s.solve(p, &np), s.solve(q, &nq));
            let mut trial = tours.clone();
            trial[p] = tp;
            trial[q] = tq;
            let sp_new = spread(&trial);
            if sp_new < sp - 1e-12 * (1.0 + sp.abs()) {
                exchanges.push(Exchange {
                    node: v,
                    from: p,
                    to: q,
                    times_before: (tours[p].cost, tours[q].cost),
                    times_after: (trial[p].cost, trial[q].cost),
                    spread_before: sp,
                    spread_after: sp_new,
                    constraint_ok: sp_new <= opts.tt,
                });
                regions[p] = np;
                regions[q] = nq;
                tours = trial;
                accepted = true;
                break;
            }
        }
        if !accepted {
            break NeaStop::NoDecrease;
        }
    };
    let sp = spread(&tours);
    NeaResult {
        regions,
        tours,
        exchanges,
        spread: sp,
        constraint_ok: sp <= opts.tt,
        stop,
    }
}
