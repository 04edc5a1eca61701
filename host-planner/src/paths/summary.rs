//! A compact summary of a travel-time matrix for `report.json`.

use serde::Serialize;

use super::{Objective, TravelTimes};
use crate::timing::Wind;

/// Statistics of a [`TravelTimes`] matrix over its off-diagonal reachable legs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MatrixSummary {
    /// Vehicle profile name.
    pub profile: String,
    /// What the paths minimise.
    pub objective: Objective,
    /// Wind used.
    pub wind: Wind,
    /// Number of roadmap nodes searched.
    pub nodes: usize,
    /// Number of targets (matrix size).
    pub targets: usize,
    /// Ordered pairs `i ≠ j` with no feasible path.
    pub unreachable_pairs: usize,
    /// Up to 20 of them, `(i, j)` as target indices.
    pub unreachable_examples: Vec<(usize, usize)>,
    /// Turns refused because clearance < et2(α).
    pub refused_turns: usize,
    /// Directed edges the wind makes unflyable.
    pub unflyable_edges: usize,
    /// Shortest, mean and longest leg time, s.
    pub time_min_s: f64,
    /// Mean leg time, s.
    pub time_mean_s: f64,
    /// Longest leg time, s.
    pub time_max_s: f64,
    /// Mean leg energy, J.
    pub energy_mean_j: f64,
    /// Largest `|t_ij − t_ji|` over pairs reachable both ways, s (0 in calm air).
    pub max_asymmetry_s: f64,
    /// Bytes held by the matrix and its path trees.
    pub memory_bytes: usize,
}

impl MatrixSummary {
    /// Summarises `tt`, computed for the profile called `profile`.
    pub fn of(tt: &TravelTimes, profile: &str) -> Self {
        let n = tt.len();
        let (mut tmin, mut tmax, mut tsum, mut esum, mut count) =
            (f64::INFINITY, 0.0f64, 0.0f64, 0.0f64, 0usize);
        let mut asym = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                if i == j {
                    continue;
                }
                let t = tt.time[i * n + j];
                if !t.is_finite() {
                    continue;
                }
                let t = t as f64;
                tmin = tmin.min(t);
                tmax = tmax.max(t);
                tsum += t;
                esum += tt.energy[i * n + j] as f64;
                count += 1;
                let back = tt.time[j * n + i];
                if j > i && back.is_finite() {
                    asym = asym.max((t - back as f64).abs());
                }
            }
        }
        let mean = |s: f64| if count > 0 { s / count as f64 } else { 0.0 };
        MatrixSummary {
            profile: profile.to_string(),
            objective: tt.objective,
            wind: tt.wind,
            nodes: tt.n_nodes(),
            targets: n,
            unreachable_pairs: tt.unreachable,
            unreachable_examples: tt.unreachable_pairs().take(20).collect(),
            refused_turns: tt.refused_turns,
            unflyable_edges: tt.unflyable_edges,
            time_min_s: if count > 0 { tmin } else { 0.0 },
            time_mean_s: mean(tsum),
            time_max_s: tmax,
            energy_mean_j: mean(esum),
            max_asymmetry_s: asym,
            memory_bytes: tt.memory_bytes(),
        }
    }
}
