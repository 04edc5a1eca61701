//! One independent min-max search: bounded-excess iterated local search with restarts.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use std::time::Instant;

use super::{Problem, Sol, better};

/// One independent search.
#[derive(Debug)]
pub(super) struct Run<'a> {
    pub(super) rng: ChaCha8Rng,
    /// The problem this search optimises: for min-max, total excess over a bound just below
    /// the best longest tour, then total length (a smoother landscape than the maximum).
    pub(super) search: Problem<'a>,
    pub(super) cur: Sol,
    /// Best solution under `search` since the bound last moved (record-to-record reference).
    pub(super) rec: Sol,
    /// Best solution under the true objective.
    pub(super) bst: Sol,
    pub(super) since: u64,
    /// The giant tour (targets) restarts split at a random rotation.
    pub(super) giant: Vec<usize>,
}

/// Record-to-record deviation accepted above the record.
const DEVIATION: f64 = 0.03;

/// Non-improving iterations after which a search restarts from the split of the giant tour at
/// a random rotation and orientation (a fresh sector partition).
const RESTART_AFTER: u64 = 100;

/// Epochs between migrations of the best solution into the worst search.
pub(super) const MIGRATE_EVERY: u64 = 4;

/// Weight of the excess over the bound against the total length in the acceptance test.
const PENALTY: f64 = 2.0;

impl Run<'_> {
    fn scalar(&self, s: &Sol) -> f64 {
        let k = self.search.key(&s.costs);
        if k.len() == 2 {
            PENALTY * k[0] + k[1]
        } else {
            k[0]
        }
    }

    /// Restarts from `s` (a new best): for min-max the bound drops just below its longest tour.
    pub(super) fn adopt(&mut self, s: &Sol, minmax: bool) {
        if minmax {
            let max = s.costs.iter().copied().fold(0.0, f64::max);
            self.search.endurance = Some(vec![max * (1.0 - 1e-4); s.costs.len()]);
        }
        self.cur = s.clone();
        self.rec = s.clone();
    }

    /// Runs `iterations` iterations, or fewer if the wall-clock safety `deadline` passes
    /// (checked after every iteration); returns the iterations run.
    pub(super) fn epoch(
        &mut self,
        prob: &Problem<'_>,
        minmax: bool,
        iterations: u64,
        deadline: Instant,
    ) -> u64 {
        for done in 0..iterations {
            if done > 0 && Instant::now() >= deadline {
                return done;
            }
            let mut cand = self.cur.clone();
            let touched = self.search.perturb(&mut cand, &mut self.rng);
            self.search
                .improve(&mut cand, &mut self.rng, Some(&touched));
            if better(&prob.key(&cand.costs), &prob.key(&self.bst.costs)) {
                self.bst = cand.clone();
                self.since = 0;
                if minmax {
                    self.adopt(&cand, true);
                    continue;
                }
            } else {
                self.since += 1;
            }
            let (fc, fr, fu) = (
                self.scalar(&cand),
                self.scalar(&self.rec),
                self.scalar(&self.cur),
            );

            if fc < fr {
                self.rec = cand.clone();
            }
            if fc < fu || fc <= fr + DEVIATION * fr.abs() {
                self.cur = cand;
            }
            if self.since > 0 && self.since.is_multiple_of(RESTART_AFTER) {
                if !self.giant.is_empty() {
                    let k = self.rng.random_range(0..self.giant.len());
                    let mut g: Vec<usize> = self.giant[k..]
                        .iter()
                        .chain(&self.giant[..k])
                        .copied()
                        .collect();
                    if self.rng.random_bool(0.5) {
                        g.reverse();
                    }
                    let mut s = self.search.eval(self.search.split(&g));
                    self.search.improve(&mut s, &mut self.rng, None);
                    self.cur = s.clone();
                    self.rec = s;
                } else {
                    self.cur = self.rec.clone();
                }
            }
        }
        iterations
    }
}
