//! [`PlanError`]: why a plan could not be made, one variant per stage, each keeping the stage's
//! own error as its source.

use super::inputs::InputError;
use super::report::Report;
use super::stages::{
    RoadmapStageError, ScheduleError, SetupError, StopsError, TimesError, ToursError,
};
use crate::mission::BlobError;

/// Why a plan could not be made. The message (with its sources) names the input and what is
/// wrong.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// An input file or option.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The budget or the wind.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The roadmap.
    #[error(transparent)]
    Roadmap(#[from] RoadmapStageError),
    /// The base or a target.
    #[error(transparent)]
    Stops(#[from] StopsError),
    /// The travel times, or the targets they leave.
    #[error(transparent)]
    Times(#[from] TimesError),
    /// The allocation and tours.
    #[error(transparent)]
    Tours(#[from] ToursError),
    /// The schedules, the endurance or the contingencies.
    #[error(transparent)]
    Schedules(#[from] ScheduleError),
    /// A blob.
    #[error("blobs")]
    Blobs(#[from] BlobError),
    /// Conflicts that could not be resolved (and `--allow-conflicts` was not given).
    #[error(
        "{count} conflict(s) could not be resolved by reversal, altitude layers or launch slots \
         (first: vehicle {first}); no blob written (use --allow-conflicts to write them anyway)"
    )]
    Conflicts {
        /// Number of unresolved conflicts.
        count: usize,
        /// A description of the first.
        first: String,
        /// The report as far as it got (for inspection).
        report: Box<Report>,
    },
}

impl PlanError {
    /// The message with every source, `outer: inner: …`, as the command prints it.
    pub fn chain(&self) -> String {
        crate::error_chain(self)
    }
}
