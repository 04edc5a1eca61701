//! The stages of [`super::compute`], one value in and one value out each, no I/O. Each stage
//! owns its error type; [`super::PlanError`] gathers them.

mod blobs;
mod exports;
mod schedules;
mod setup;
mod stops;
mod times;
mod tours;

pub use blobs::{BlobSet, blobs};
pub use exports::{Exports, exports};
pub use schedules::{ScheduleError, Scheduled, contingencies, schedules};
pub use setup::{Setup, SetupError, setup};
pub use stops::{InfeasibleReason, Stops, StopsError, stops};
pub use times::{Times, TimesError, travel_times};
pub use tours::{ToursError, fill_idle, tours};

use serde::Serialize;

use crate::roadmap::{self, RoadmapBuild, RoadmapError};

/// The pipeline's stages, in order, as timed in `timings.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Stage {
    /// Configuration, profile, traffic and targets files.
    #[serde(rename = "inputs")]
    Inputs,
    /// The map file.
    #[serde(rename = "map")]
    Map,
    /// Buffer, Voronoi, filter.
    #[serde(rename = "roadmap")]
    Roadmap,
    /// The base and the targets on the roadmap.
    #[serde(rename = "base+targets")]
    Stops,
    /// Turn-aware all-pairs travel times.
    #[serde(rename = "travel times")]
    TravelTimes,
    /// Allocation and tours.
    #[serde(rename = "tours")]
    Tours,
    /// Timed schedules and deconfliction.
    #[serde(rename = "schedules+deconfliction")]
    Schedules,
    /// Loss-of-one-vehicle contingencies.
    #[serde(rename = "contingencies")]
    Contingencies,
    /// Mission blobs.
    #[serde(rename = "blobs")]
    Blobs,
    /// GeoJSON, KML, figures.
    #[serde(rename = "exports")]
    Exports,
}

impl Stage {
    /// The stage's name in `timings.json` and on the console.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Inputs => "inputs",
            Stage::Map => "map",
            Stage::Roadmap => "roadmap",
            Stage::Stops => "base+targets",
            Stage::TravelTimes => "travel times",
            Stage::Tours => "tours",
            Stage::Schedules => "schedules+deconfliction",
            Stage::Contingencies => "contingencies",
            Stage::Blobs => "blobs",
            Stage::Exports => "exports",
        }
    }
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// Where the pipeline tells its caller how far it got. The caller decides how to show it (the
/// command prints lines on stderr; a library caller may ignore it with [`NoProgress`]).
pub trait Progress: Sync {
    /// A stage starts; `detail` says what it works on.
    fn stage(&self, stage: Stage, detail: &str);
    /// A long-running solver inside `stage` reports `done` of `total` units (its own units).
    fn advance(&self, stage: Stage, done: u64, total: u64) {
        let _ = (stage, done, total);
    }
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _: Stage, _: &str) {}
}

/// The roadmap stage failed.
#[derive(Debug, thiserror::Error)]
pub enum RoadmapStageError {
    /// Buffer, Voronoi or filter failed.
    #[error("roadmap")]
    Build(#[from] RoadmapError),
    /// Nothing is left to fly along.
    #[error("roadmap: the roadmap is empty: the buffered obstacles leave no free corridor")]
    Empty,
}

/// Map → buffered obstacles → Voronoi → filtered roadmap, refusing an empty one.
pub fn build_roadmap(
    map: &crate::map::MapData,
    setup: &Setup,
    params: &crate::roadmap::RoadmapParams,
) -> Result<RoadmapBuild, RoadmapStageError> {
    let build = roadmap::build(map, setup.budget.et1(), params)?;
    if build.roadmap.nodes.is_empty() {
        return Err(RoadmapStageError::Empty);
    }
    Ok(build)
}
