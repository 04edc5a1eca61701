//! The memetic GA over closed tours: islands of locally optimal tours, DPX crossover, double-bridge
//! mutation, duplicate-free replacement, restarts on stagnation and ring migration.
//!
//! Determinism contract: each island owns a ChaCha8 stream derived from `(seed, island index)`;
//! islands run `EPOCH` generations independently (in parallel with rayon when asked), then join,
//! migrate in a fixed ring and check the stop rules. The number of islands is an option, not the
//! number of threads, so the result depends only on the input, the seed, the options and the
//! number of epochs completed. Generation caps and stall rules are counted in epochs, so runs
//! that stop by them are identical byte for byte; the wall-clock limit is only looked at between
//! epochs, so a run cut by the clock equals the deterministic run stopped at that epoch.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::costs::Costs;
use super::crossover::{double_bridge, dpx};
use super::local_search::LocalSearch;

/// Generations per epoch (between migrations and clock checks).
pub(crate) const EPOCH: u64 = 4;

/// Settings of one GA run (resolved from `TspOptions`).
#[derive(Debug, Clone)]
pub(crate) struct GaConfig {
    pub seed: u64,
    pub islands: usize,
    pub population: usize,
    pub parallel: bool,
    pub deadline: Option<Instant>,
    pub max_generations: Option<u64>,
    pub stall_generations: Option<u64>,
    pub mutation_rate: f64,
    pub restart_after: u64,
}

/// Result of a run.
#[derive(Debug, Clone)]
pub(crate) struct GaResult {
    pub tour: Vec<usize>,
    pub generations: u64,
}

#[derive(Debug, Clone)]
struct Indiv {
    tour: Vec<usize>,
    cost: f64,
    hash: u64,
}

fn mix(mut x: u64) -> u64 {
    x ^= x >> 33;
    x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
    x ^= x >> 33;
    x = x.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    x ^ (x >> 33)
}

/// Order-independent hash of a tour's edge set (undirected on symmetric costs).
fn edge_hash(t: &[usize], symmetric: bool) -> u64 {
    let n = t.len();
    (0..n)
        .map(|k| {
            let (mut a, mut b) = (t[k] as u64, t[(k + 1) % n] as u64);
            if symmetric && a > b {
                std::mem::swap(&mut a, &mut b);
            }
            mix(a << 32 | b)
        })
        .fold(0u64, u64::wrapping_add)
}

#[derive(Debug)]
struct Island {
    rng: ChaCha8Rng,
    pop: Vec<Indiv>,
    best: f64,
    since_best: u64,
}

impl Island {
    fn new(c: &Costs, cfg: &GaConfig, index: usize) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        rng.set_stream(index as u64);
        let mut isl = Self {
            rng,
            pop: Vec::new(),
            best: f64::INFINITY,
            since_best: 0,
        };
        let mut ls = LocalSearch::new(c);
        while isl.pop.len() < cfg.population {
            let t = random_greedy(c, &mut isl.rng);
            let ind = isl.polish(c, &mut ls, t);
            if !isl.is_dup(&ind) || isl.pop.len() + 1 >= cfg.population {
                isl.pop.push(ind);
            } else if isl.rng.random_bool(0.5) {
                isl.pop.push(ind); // tiny instances have few distinct local optima
            }
        }
        isl.best = isl.pop.iter().map(|i| i.cost).fold(f64::INFINITY, f64::min);
        isl
    }

    fn polish(&mut self, c: &Costs, ls: &mut LocalSearch<'_>, mut t: Vec<usize>) -> Indiv {
        let mut order = t.clone();
        shuffle(&mut order, &mut self.rng);
        let cost = ls.run(&mut t, &order);
        let hash = edge_hash(&t, c.symmetric);
        Indiv {
            tour: t,
            cost,
            hash,
        }
    }

    fn is_dup(&self, x: &Indiv) -> bool {
        self.pop
            .iter()
            .any(|p| p.hash == x.hash && (p.cost - x.cost).abs() < 1e-9 * (1.0 + x.cost.abs()))
    }

    fn generation(&mut self, c: &Costs, cfg: &GaConfig) {
        let mut ls = LocalSearch::new(c);
        let p = self.pop.len();
        for _ in 0..p {
            let i = self.rng.random_range(0..p);
            let mut j = self.rng.random_range(0..p);
            if p > 1 && j == i {
                j = (i + 1 + self.rng.random_range(0..p - 1)) % p;
            }
            let child = if self.rng.random_bool(cfg.mutation_rate) || p < 2 {
                None
            } else {
                dpx(c, &self.pop[i].tour, &self.pop[j].tour, &mut self.rng)
            };
            let child = child.unwrap_or_else(|| double_bridge(&self.pop[i].tour, &mut self.rng));
            let ind = self.polish(c, &mut ls, child);
            if self.is_dup(&ind) {
                continue;
            }
            let worse = if self.pop[i].cost >= self.pop[j].cost {
                i
            } else {
                j
            };
            if ind.cost < self.pop[worse].cost - c.eps {
                self.pop[worse] = ind;
            }
        }
        let best = self
            .pop
            .iter()
            .map(|i| i.cost)
            .fold(f64::INFINITY, f64::min);
        if best < self.best - c.eps {
            self.best = best;
            self.since_best = 0;
        } else {
            self.since_best += 1;
        }
        if self.since_best >= cfg.restart_after {
            self.restart(c);
        }
    }

    /// Keeps the best tour; the rest become kicked copies of it or fresh greedy tours.
    fn restart(&mut self, c: &Costs) {
        let mut ls = LocalSearch::new(c);
        let b = self.best_index();
        let keep = self.pop[b].clone();
        let p = self.pop.len();
        self.pop.clear();
        self.pop.push(keep.clone());
        let mut tries = 0;
        while self.pop.len() < p {
            let t = if self.rng.random_bool(0.5) {
                double_bridge(&keep.tour, &mut self.rng)
            } else {
                random_greedy(c, &mut self.rng)
            };
            let ind = self.polish(c, &mut ls, t);
            tries += 1;
            if !self.is_dup(&ind) || tries > 4 * p {
                self.pop.push(ind);
            }
        }
        self.since_best = 0;
    }

    fn best_index(&self) -> usize {
        (0..self.pop.len())
            .min_by(|&a, &b| self.pop[a].cost.total_cmp(&self.pop[b].cost))
            .unwrap_or(0)
    }

    fn worst_index(&self) -> usize {
        (0..self.pop.len())
            .max_by(|&a, &b| self.pop[a].cost.total_cmp(&self.pop[b].cost))
            .unwrap_or(0)
    }

    fn receive(&mut self, ind: Indiv, eps: f64) {
        if self.is_dup(&ind) {
            return;
        }
        let w = self.worst_index();
        if ind.cost < self.pop[w].cost - eps {
            if ind.cost < self.best - eps {
                self.best = ind.cost;
                self.since_best = 0;
            }
            self.pop[w] = ind;
        }
    }
}

fn shuffle(v: &mut [usize], rng: &mut impl Rng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

/// Randomised nearest neighbour: from a random node, step to one of the two nearest unvisited
/// neighbours (the nearest with probability 2/3), falling back to the nearest unvisited node.
fn random_greedy(c: &Costs, rng: &mut impl Rng) -> Vec<usize> {
    let n = c.n;
    let mut seen = vec![false; n];
    let mut x = rng.random_range(0..n);
    let mut t = Vec::with_capacity(n);
    seen[x] = true;
    t.push(x);
    while t.len() < n {
        let mut cand = c.neigh[x].iter().copied().filter(|&v| !seen[v]);
        let first = cand.next();
        let second = cand.next();
        let next = match (first, second) {
            (Some(a), Some(b)) => {
                if rng.random_bool(2.0 / 3.0) {
                    a
                } else {
                    b
                }
            }
            (Some(a), None) => a,
            _ => (0..n)
                .filter(|&v| !seen[v])
                .min_by(|&p, &q| c.d(x, p).total_cmp(&c.d(x, q)).then(p.cmp(&q)))
                .unwrap_or(0),
        };
        seen[next] = true;
        t.push(next);
        x = next;
    }
    t
}

/// Runs the GA; `on_epoch(generations, best cost)` is called after every epoch.
pub(crate) fn run(c: &Costs, cfg: &GaConfig, mut on_epoch: impl FnMut(u64, f64)) -> GaResult {
    let build = |i: usize| Island::new(c, cfg, i);
    let mut islands: Vec<Island> = if cfg.parallel {
        (0..cfg.islands).into_par_iter().map(build).collect()
    } else {
        (0..cfg.islands).map(build).collect()
    };
    let global = |isl: &[Island]| {
        let mut best: Option<&Indiv> = None;
        for is in isl {
            let b = &is.pop[is.best_index()];
            if best.is_none_or(|x| b.cost < x.cost) {
                best = Some(b);
            }
        }
        best.cloned().unwrap_or(Indiv {
            tour: Vec::new(),
            cost: f64::INFINITY,
            hash: 0,
        })
    };
    let mut best = global(&islands);
    let mut generations = 0u64;
    let mut stall = 0u64;
    loop {
        let out_of_time = cfg.deadline.is_some_and(|d| Instant::now() >= d);
        let capped = cfg.max_generations.is_some_and(|g| generations >= g);
        let stalled = cfg.stall_generations.is_some_and(|s| stall >= s);
        if out_of_time || capped || stalled {
            break;
        }
        let step = |is: &mut Island| (0..EPOCH).for_each(|_| is.generation(c, cfg));
        if cfg.parallel {
            islands.par_iter_mut().for_each(step);
        } else {
            islands.iter_mut().for_each(step);
        }
        generations += EPOCH;
        if islands.len() > 1 {
            let emigrants: Vec<Indiv> = islands
                .iter()
                .map(|is| is.pop[is.best_index()].clone())
                .collect();
            let k = islands.len();
            for (i, e) in emigrants.into_iter().enumerate() {
                islands[(i + 1) % k].receive(e, c.eps);
            }
        }
        let g = global(&islands);
        if g.cost < best.cost - c.eps {
            best = g;
            stall = 0;
        } else {
            stall += EPOCH;
        }
        on_epoch(generations, best.cost);
    }
    GaResult {
        tour: best.tour,
        generations,
    }
}
