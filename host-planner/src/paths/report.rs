//! The travel-time stage as one call for the command line: profile, targets, wind → matrix and
//! the JSON block that `sortie roadmap --profile` writes into `report.json`.

use std::path::Path;
use std::time::Instant;

use geo::Polygon;
use serde_json::{Value, json};

use super::{MatrixSummary, Objective, PathsError, TravelTimes, all_pairs};
use crate::map::Frame;
use crate::roadmap::Roadmap;
use crate::timing::targets::{self, TargetSet, TargetsError};
use crate::timing::{ProfileError, VehicleProfile, Wind};

/// Why the travel-time stage failed.
#[derive(Debug, thiserror::Error)]
pub enum TimesError {
    /// The vehicle profile is invalid.
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// The target file is invalid.
    #[error(transparent)]
    Targets(#[from] TargetsError),
    /// The target file cannot be read.
    #[error("targets {path}: cannot read: {error}")]
    Io {
        /// File path.
        path: String,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The search failed.
    #[error(transparent)]
    Paths(#[from] PathsError),
    /// No target is feasible.
    #[error("targets {path}: none of the {given} targets can be flown to")]
    NoTargets {
        /// File path.
        path: String,
        /// Number of targets given.
        given: usize,
    },
}

/// Where the targets come from.
#[derive(Debug, Clone, Copy)]
pub enum TargetSource<'a> {
    /// Every roadmap node (the paper).
    AllNodes,
    /// A GeoJSON file (`.geojson` / `.json`) of points, or a text file of `lon,lat` lines,
    /// snapped onto the roadmap's edges within `max_snap_m` (edges are split at the targets,
    /// points within 1 m of a node go to the node).
    File {
        /// The file.
        path: &'a Path,
        /// Largest snap distance, m.
        max_snap_m: f64,
    },
}

/// The travel-time stage's outputs.
#[derive(Debug)]
pub struct TimesStage {
    /// The profile used.
    pub profile: VehicleProfile,
    /// The matrix.
    pub times: TravelTimes,
    /// Snapped and infeasible user targets (`None` for all nodes).
    pub targets: Option<TargetSet>,
    /// The roadmap with edges split at the user targets (`None` for all nodes: the input one);
    /// the matrix's node ids refer to it.
    pub roadmap: Option<Roadmap>,
    /// Summary for the report.
    pub summary: MatrixSummary,
    /// Wall time of the all-pairs search, ms.
    pub search_ms: f64,
    /// With a wind: per-leg time added by the wind over calm air (the `w_k` of Eq. (5),
    /// docs/method.md, Allocation objective, leg by leg; a tour's `w_k` is the sum over its legs,
    /// see [`crate::timing::wind::allowances`]).
    pub wind_increase: Option<WindIncrease>,
}

/// Statistics of the per-leg wind increase `t_wind − t_calm` over legs reachable in both.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WindIncrease {
    /// Smallest increase, s (negative: the wind helps).
    pub min_s: f64,
    /// Mean increase, s.
    pub mean_s: f64,
    /// Largest increase, s.
    pub max_s: f64,
    /// Legs flyable in calm air but not in this wind.
    pub lost_legs: usize,
}

impl WindIncrease {
    /// Compares a windy matrix with the calm one over the same targets.
    pub fn between(calm: &TravelTimes, windy: &TravelTimes) -> Self {
        let (mut min_s, mut max_s, mut sum, mut count, mut lost_legs) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize, 0usize);
        for (c, w) in calm.time.iter().zip(&windy.time) {
            match (c.is_finite(), w.is_finite()) {
                (true, true) => {
                    let d = f64::from(*w) - f64::from(*c);
                    min_s = min_s.min(d);
                    max_s = max_s.max(d);
                    sum += d;
                    count += 1;
                }
                (true, false) => lost_legs += 1,
                _ => {}
            }
        }
        if count == 0 {
            (min_s, max_s) = (0.0, 0.0);
        }
        WindIncrease {
            min_s,
            mean_s: if count > 0 { sum / count as f64 } else { 0.0 },
            max_s,
            lost_legs,
        }
    }
}

impl TimesStage {
    /// The `travel_times` block of `report.json`.
    pub fn report_json(&self) -> Value {
        let p = &self.profile;
        json!({
            "profile": {
                "name": p.name, "vmin_mps": p.vmin, "vmax_mps": p.vmax, "amax_mps2": p.amax,
                "hover_capable": p.hover_capable(),
            },
            "summary": self.summary,
            "search_ms": self.search_ms,
            "wind_increase": self.wind_increase,
            "targets": self.targets.as_ref().map(|t| json!({
                "snapped": t.snapped, "infeasible": t.infeasible,
            })),
        })
    }
}

/// Runs the stage: loads `profile` (built-in name or TOML path), resolves the targets, and
/// computes the all-pairs matrix in `wind`.
pub fn run(
    roadmap: &Roadmap,
    frame: &Frame,
    buffered: &[Polygon<f64>],
    profile: &str,
    wind: Wind,
    target_source: TargetSource<'_>,
    objective: Objective,
) -> Result<TimesStage, TimesError> {
    let profile = VehicleProfile::load(profile)?;
    let (nodes, target_set, split) = match target_source {
        TargetSource::AllNodes => (targets::all_nodes(roadmap), None, None),
        TargetSource::File { path, max_snap_m } => {
            let name = path.display().to_string();
            let points = targets::read(path)?;
            let (split, set) = targets::snap_to_edges(
                &points,
                |lon, lat| frame.to_enu(lon, lat),
                roadmap,
                buffered,
                max_snap_m,
                1.0,
            );
            let nodes = set.nodes();
            if nodes.is_empty() {
                return Err(TimesError::NoTargets {
                    path: name,
                    given: points.len(),
                });
            }
            (nodes, Some(set), Some(split))
        }
    };
    let searched = split.as_ref().unwrap_or(roadmap);
    let start = Instant::now();
    let times = all_pairs(searched, &nodes, &profile, &wind, objective)?;
    let search_ms = start.elapsed().as_secs_f64() * 1e3;
    let summary = MatrixSummary::of(&times, &profile.name);
    let wind_increase = if wind.is_calm() {
        None
    } else {
        let calm = all_pairs(searched, &nodes, &profile, &Wind::CALM, objective)?;
        Some(WindIncrease::between(&calm, &times))
    };
    Ok(TimesStage {
        wind_increase,
        profile,
        times,
        targets: target_set,
        roadmap: split,
        summary,
        search_ms,
    })
}
