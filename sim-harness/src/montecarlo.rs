//! Monte Carlo campaigns: `N` runs of one fleet with seeds derived from a base seed, in parallel
//! with rayon, aggregated. The result depends only on the inputs and the base seed, never on the
//! number of threads (runs are collected in index order).

use rayon::prelude::*;
use serde::Serialize;

use crate::fleet::{Fleet, SimConfig, run};
use crate::metrics::FleetMetrics;
use crate::seed::run_seed;
use crate::world::World;

/// The headline numbers of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunSummary {
    /// Run index in the campaign.
    pub index: u64,
    /// Seed of the run (replay it with `SimConfig { seed, .. }`).
    pub seed: u64,
    /// Largest cross-track error over the fleet, m.
    pub max_cross_track: f64,
    /// Smallest obstacle clearance over the fleet, m.
    pub min_clearance: f64,
    /// Whether any vehicle touched an obstacle.
    pub touched: bool,
    /// Smallest separation between vehicles, m.
    pub min_separation: Option<f64>,
    /// Largest |arrival-time error|, s.
    pub max_abs_arrival_error: Option<f64>,
    /// Whether every vehicle completed.
    pub completed: bool,
    /// Vehicle-steps simulated.
    pub vehicle_steps: u64,
}

impl RunSummary {
    /// Summarises one run's metrics.
    pub fn of(index: u64, m: &FleetMetrics) -> Self {
        Self {
            index,
            seed: m.seed,
            max_cross_track: m.max_cross_track(),
            min_clearance: m.min_clearance(),
            touched: m.any_touched(),
            min_separation: m.min_separation,
            max_abs_arrival_error: m.max_abs_arrival_error(),
            completed: m.all_completed(),
            vehicle_steps: m.vehicle_steps,
        }
    }
}

/// Distribution of one metric over the runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Number of samples.
    pub n: usize,
    /// Smallest.
    pub min: f64,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile (nearest rank).
    pub p95: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// Statistics of the finite samples; `None` if there are none.
    pub fn of(samples: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = samples.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let rank = |q: f64| v[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(Self {
            n,
            min: v[0],
            mean: v.iter().sum::<f64>() / n as f64,
            p50: rank(0.5),
            p95: rank(0.95),
            p99: rank(0.99),
            max: v[n - 1],
        })
    }
}

/// Aggregated result of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Campaign {
    /// Base seed.
    pub base_seed: u64,
    /// Every run's summary, in index order.
    pub runs: Vec<RunSummary>,
    /// Max cross-track error per run, m.
    pub max_cross_track: Option<Stats>,
    /// Min clearance per run, m.
    pub min_clearance: Option<Stats>,
    /// Min separation per run, m.
    pub min_separation: Option<Stats>,
    /// Max |arrival error| per run, s.
    pub max_abs_arrival_error: Option<Stats>,
    /// Runs in which a vehicle touched an obstacle.
    pub touched_runs: usize,
    /// Runs in which some vehicle did not complete.
    pub incomplete_runs: usize,
    /// The run with the largest cross-track error.
    pub worst_cross_track: Option<RunSummary>,
    /// The run with the smallest clearance.
    pub worst_clearance: Option<RunSummary>,
    /// Vehicle-steps over all runs.
    pub vehicle_steps: u64,
}

/// Runs `runs` flights of `fleet` (run `i` uses seed [`run_seed`]`(base_seed, i)`; every other
/// setting from `config`) on the current rayon pool, and aggregates them.
pub fn monte_carlo(
    fleet: &Fleet,
    world: &World,
    config: &SimConfig,
    runs: u64,
    base_seed: u64,
) -> Campaign {
    let summaries: Vec<RunSummary> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let cfg = SimConfig {
                seed: run_seed(base_seed, i),
                ..*config
            };
            RunSummary::of(i, &run(fleet, world, &cfg))
        })
        .collect();
    aggregate(base_seed, summaries)
}

fn aggregate(base_seed: u64, runs: Vec<RunSummary>) -> Campaign {
    let worst_cross_track = runs.iter().copied().reduce(|a, b| {
        if b.max_cross_track > a.max_cross_track {
            b
        } else {
            a
        }
    });
    let worst_clearance = runs.iter().copied().reduce(|a, b| {
        if b.min_clearance < a.min_clearance {
            b
        } else {
            a
        }
    });
    Campaign {
        base_seed,
        max_cross_track: Stats::of(runs.iter().map(|r| r.max_cross_track)),
        min_clearance: Stats::of(runs.iter().map(|r| r.min_clearance)),
        min_separation: Stats::of(runs.iter().filter_map(|r| r.min_separation)),
        max_abs_arrival_error: Stats::of(runs.iter().filter_map(|r| r.max_abs_arrival_error)),
        touched_runs: runs.iter().filter(|r| r.touched).count(),
        incomplete_runs: runs.iter().filter(|r| !r.completed).count(),
        worst_cross_track,
        worst_clearance,
        vehicle_steps: runs.iter().map(|r| r.vehicle_steps).sum(),
        runs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_nearest_rank() {
        let s = Stats::of((1..=100).map(f64::from)).unwrap();
        assert_eq!(
            (s.min, s.p50, s.p95, s.p99, s.max),
            (1.0, 50.0, 95.0, 99.0, 100.0)
        );
        assert!((s.mean - 50.5).abs() < 1e-12);
        assert!(Stats::of([f64::NAN]).is_none());
    }
}
