//! Every input of a plan, read and validated before any computation: the configuration, the
//! vehicle profile, the traffic and target files and the map. This is the only place the
//! pipeline touches the file system on its way in; the stages after it are pure.

use std::path::{Path, PathBuf};

use super::request::{PlanInputs, ProfileSpec};
use super::{ParamsError, PlanParams, parse_config};
use crate::config::Config;
use crate::coords::LonLat;
use crate::map::{self, LoadOptions, MapData, MapError};
use crate::timing::profile::{ProfileError, VehicleProfile};
use crate::timing::targets::{self, TargetsError};
use crate::traffic::{self, Traffic, TrafficError};

/// A plan's inputs, loaded.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// The request they were loaded from.
    pub request: PlanInputs,
    /// `[budget]` and `[roadmap]` of the configuration (defaults without one).
    pub config: Config,
    /// `[plan]` of the configuration.
    pub params: PlanParams,
    /// The vehicle profile.
    pub profile: VehicleProfile,
    /// Known traffic (empty without a file).
    pub traffic: Vec<Traffic>,
    /// Target points; `None`: every roadmap node.
    pub targets: Option<Vec<LonLat>>,
    /// The map.
    pub map: MapData,
    /// Wall-clock ms spent reading (the configuration and small files; the map).
    pub load_ms: [f64; 2],
}

/// Why the inputs could not be loaded, naming the file or option.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// `--vehicles 0`.
    #[error("--vehicles 0: a plan needs at least one vehicle")]
    NoVehicles,
    /// More vehicles than the onboard core flies together.
    #[error(
        "--vehicles {given}: the onboard core flies fleets of at most {max} (sortie_core::config::MAX_VEHICLES)"
    )]
    TooManyVehicles {
        /// Requested.
        given: usize,
        /// The core's limit.
        max: usize,
    },
    /// The configuration file cannot be read.
    #[error("config {}: cannot read", path.display())]
    ConfigRead {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The configuration file is not valid.
    #[error("config {}", path.display())]
    Config {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the field.
        source: ParamsError,
    },
    /// The vehicle profile.
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// The traffic file.
    #[error(transparent)]
    Traffic(#[from] TrafficError),
    /// The targets file.
    #[error(transparent)]
    Targets(#[from] TargetsError),
    /// A targets file with no point.
    #[error("targets {}: no target points", path.display())]
    NoTargets {
        /// The file.
        path: PathBuf,
    },
    /// The map.
    #[error(transparent)]
    Map(#[from] MapError),
}

impl Inputs {
    /// Reads every file the request names and checks the request's own values.
    pub fn load(request: &PlanInputs) -> Result<Inputs, InputError> {
        let m = request.vehicles;
        if m == 0 {
            return Err(InputError::NoVehicles);
        }
        let max = sortie_core::config::MAX_VEHICLES;
        if m > max {
            return Err(InputError::TooManyVehicles { given: m, max });
        }
        let t = std::time::Instant::now();
        let (config, params) = match &request.config {
            None => (Config::default(), PlanParams::default()),
            Some(p) => read_config(p)?,
        };
        let profile = match &request.profile {
            ProfileSpec::File(p) => VehicleProfile::load(&p.display().to_string())?,
            builtin => VehicleProfile::load(&builtin.arg())?,
        };
        let traffic = match &request.traffic {
            Some(p) => traffic::load(p)?,
            None => vec![],
        };
        let targets = match &request.targets {
            Some(p) => Some(read_targets(p)?),
            None => None,
        };
        let small_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = std::time::Instant::now();
        let map = map::load_with(
            &request.map,
            &LoadOptions {
                area_lonlat: None,
                margin_m: config.roadmap.area_margin_m,
                max_extent_km: request
                    .max_extent_km
                    .unwrap_or(config.roadmap.max_extent_km),
            },
        )?;
        Ok(Inputs {
            request: request.clone(),
            config,
            params,
            profile,
            traffic,
            targets,
            map,
            load_ms: [small_ms, t.elapsed().as_secs_f64() * 1e3],
        })
    }
}

/// Reads a configuration: `[plan]` for the planner, the rest for the stages' own [`Config`].
fn read_config(path: &Path) -> Result<(Config, PlanParams), InputError> {
    let text = std::fs::read_to_string(path).map_err(|source| InputError::ConfigRead {
        path: path.to_path_buf(),
        source,
    })?;
    let bad = |source: ParamsError| InputError::Config {
        path: path.to_path_buf(),
        source,
    };
    parse_config(&text).map_err(bad)
}

/// Reads the target points of a file with the roadmap's target reader.
fn read_targets(path: &Path) -> Result<Vec<LonLat>, InputError> {
    let points = targets::read(path)?;
    if points.is_empty() {
        return Err(InputError::NoTargets {
            path: path.to_path_buf(),
        });
    }
    Ok(points.into_iter().map(|p| LonLat::from(p.lonlat)).collect())
}
