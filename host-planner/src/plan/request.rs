//! What `sortie plan` is asked, before any file is read: the raw request of the command line
//! (or of a library caller). [`super::Inputs::load`] turns it into loaded, validated values.

use std::path::PathBuf;

use serde::Serialize;

use crate::coords::LonLat;
use crate::timing::wind::Wind;

/// How targets are allocated to vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Division {
    /// Uniform region division (equal areas), one TSP per region.
    Urd,
    /// K-means + Voronoi regions, one TSP per region.
    Kvrd,
    /// The direct min-max mTSP (default).
    #[default]
    #[serde(rename = "minmax")]
    MinMax,
}

/// An unknown name for an option that takes one of a fixed set of words.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{given}` (expected {expected})")]
pub struct UnknownName {
    /// What was being named (`division`, `objective`).
    pub what: &'static str,
    /// What was given.
    pub given: String,
    /// The accepted names.
    pub expected: &'static str,
}

impl std::str::FromStr for Division {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        match s {
            "urd" => Ok(Division::Urd),
            "kvrd" => Ok(Division::Kvrd),
            "minmax" => Ok(Division::MinMax),
            o => Err(UnknownName {
                what: "division",
                given: o.into(),
                expected: "urd, kvrd or minmax",
            }),
        }
    }
}

impl Division {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Division::Urd => "urd",
            Division::Kvrd => "kvrd",
            Division::MinMax => "minmax",
        }
    }
}

impl std::fmt::Display for Division {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// What the allocation minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The longest tour's time (the mission time).
    #[default]
    Time,
    /// Total energy, each tour within the vehicle's endurance.
    Energy,
}

impl std::str::FromStr for Objective {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        match s {
            "time" => Ok(Objective::Time),
            "energy" => Ok(Objective::Energy),
            o => Err(UnknownName {
                what: "objective",
                given: o.into(),
                expected: "time or energy",
            }),
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            Objective::Time => "time",
            Objective::Energy => "energy",
        })
    }
}

/// Which vehicle profile: a built-in one or a TOML file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ProfileSpec {
    /// The paper's fixed-wing (vmin 5, vmax 10 m/s).
    FixedWing,
    /// The built-in multirotor (hover-capable).
    Multirotor,
    /// A profile TOML file.
    File(PathBuf),
}

impl ProfileSpec {
    /// The name on the command line: `fixed-wing`, `multirotor` or the file's path.
    pub fn arg(&self) -> String {
        match self {
            ProfileSpec::FixedWing => "fixed-wing".into(),
            ProfileSpec::Multirotor => "multirotor".into(),
            ProfileSpec::File(p) => p.display().to_string(),
        }
    }
}

impl std::str::FromStr for ProfileSpec {
    type Err = std::convert::Infallible;
    /// `fixed-wing`, `multirotor`, or anything else as a file path.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "fixed-wing" => ProfileSpec::FixedWing,
            "multirotor" => ProfileSpec::Multirotor,
            path => ProfileSpec::File(PathBuf::from(path)),
        })
    }
}

impl From<&str> for ProfileSpec {
    fn from(s: &str) -> Self {
        match s.parse() {
            Ok(p) => p,
            Err(never) => match never {},
        }
    }
}

/// Everything `sortie plan` is asked, as given: file paths, not yet read.
#[derive(Debug, Clone)]
pub struct PlanInputs {
    /// Map file.
    pub map: PathBuf,
    /// Number of vehicles.
    pub vehicles: usize,
    /// Allocation method.
    pub division: Division,
    /// Objective.
    pub objective: Objective,
    /// Vehicle profile.
    pub profile: ProfileSpec,
    /// TOML configuration file.
    pub config: Option<PathBuf>,
    /// Base; default: the roadmap node nearest the mission area's centre.
    pub base: Option<LonLat>,
    /// Targets file (GeoJSON points, or `lon,lat` lines); default: every roadmap node.
    pub targets: Option<PathBuf>,
    /// Known traffic file.
    pub traffic: Option<PathBuf>,
    /// Known mean wind (`--wind`); overrides the configuration's `[plan] wind`. `None`: the
    /// configuration's, else calm.
    pub wind: Option<Wind>,
    /// Seed.
    pub seed: u64,
    /// Write the blobs even if conflicts remain.
    pub allow_conflicts: bool,
    /// Largest width or height of the mission area, km (`--max-extent-km`); `None`: the
    /// configuration's `[roadmap] max_extent_km`.
    pub max_extent_km: Option<f64>,
    /// Seeded flights of the whole fleet in the plan's wind (with GPS error) that must all be
    /// collision-free, separated and complete before a plan for a non-calm wind is issued
    /// (`--wind-check-runs`; 0: issue it unchecked).
    pub wind_check_runs: u64,
}

/// Default of [`PlanInputs::wind_check_runs`].
pub const WIND_CHECK_RUNS: u64 = 20;

impl PlanInputs {
    /// Defaults for a map and fleet size.
    pub fn new(map: PathBuf, vehicles: usize) -> Self {
        PlanInputs {
            map,
            vehicles,
            division: Division::MinMax,
            objective: Objective::Time,
            profile: ProfileSpec::FixedWing,
            config: None,
            base: None,
            targets: None,
            traffic: None,
            wind: None,
            seed: 0,
            allow_conflicts: false,
            max_extent_km: None,
            wind_check_runs: WIND_CHECK_RUNS,
        }
    }
}
