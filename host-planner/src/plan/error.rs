//! [`PlanError`]: why a plan could not be made, one variant per stage, each keeping the stage's
//! own error as its source.

use super::inputs::InputError;
use super::report::{ConflictReport, Report};
use super::stages::{
    RoadmapStageError, ScheduleError, SetupError, StopsError, TimesError, ToursError,
};
use crate::mission::{BlobError, BlobProblem};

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
    /// The wind check could not be flown.
    #[error("wind check")]
    WindCheck(#[source] super::fly::FlyError),
    /// The fleet does not hold its corridors in the plan's wind (flown before issuing).
    #[error(
        "--wind {speed},{from_deg}: the fleet cannot hold its corridors in this wind: of {runs} \
         seeded flights, {collided} came closer than the map error to a building (closest \
         {min_clearance_m:.1} m), {lost} lost separation and {incomplete} did not finish \
         (largest cross-track {max_cross_track_m:.1} m); no blob written (plan for a lower \
         wind or a vehicle with more airspeed, or pass --wind-check-runs 0 to issue it \
         unchecked)"
    )]
    WindNotHeld {
        /// Wind speed, m/s.
        speed: f64,
        /// Direction it blows from, degrees.
        from_deg: f64,
        /// Flights flown.
        runs: u64,
        /// Flights with a collision.
        collided: usize,
        /// Flights with a loss of separation.
        lost: usize,
        /// Flights not completed.
        incomplete: usize,
        /// Smallest clearance to a mapped obstacle, m.
        min_clearance_m: f64,
        /// Largest cross-track error, m.
        max_cross_track_m: f64,
    },
    /// Conflicts that could not be resolved (and `--allow-conflicts` was not given).
    #[error(
        "{count} conflict(s) could not be resolved by reversal, altitude layers or launch slots \
         (first: vehicle {first}); no blob written (use --allow-conflicts to write them anyway)"
    )]
    Conflicts {
        /// Number of unresolved conflicts.
        count: usize,
        /// The first.
        first: ConflictReport,
        /// The report as far as it got (for inspection).
        report: Box<Report>,
    },
}

impl PlanError {
    /// The message with every source, `outer: inner: …`, as the command prints it.
    pub fn chain(&self) -> String {
        crate::error_chain(self)
    }

    /// The kind of refusal, for tables that count refusals by reason.
    pub fn refusal(&self) -> Refusal {
        match self {
            Self::WindNotHeld { .. } => Refusal::WindNotHeld,
            Self::Conflicts { .. } => Refusal::Conflicts,
            Self::Blobs(BlobError {
                problem:
                    BlobProblem::RouteOverCapacity { .. }
                    | BlobProblem::RoadmapOverCapacity { .. }
                    | BlobProblem::FleetOverCapacity { .. }
                    | BlobProblem::LayersOverCapacity { .. },
                ..
            }) => Refusal::OnboardCapacity,
            Self::Tours(ToursError::Endurance)
            | Self::Schedules(ScheduleError::Endurance { .. }) => Refusal::Endurance,
            Self::Times(TimesError::NoFeasibleTarget { .. }) => Refusal::NoFeasibleTarget,
            _ => Refusal::Other,
        }
    }
}

/// What kind of refusal a [`PlanError`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Refusal {
    /// The fleet did not hold its corridors in the plan's wind.
    WindNotHeld,
    /// Conflicts no reversal, layer or launch slot resolved.
    Conflicts,
    /// A route, the roadmap, the fleet or the layers exceed what the onboard core holds.
    OnboardCapacity,
    /// A tour is longer than the vehicle's endurance.
    Endurance,
    /// No target can be served safely.
    NoFeasibleTarget,
    /// Any other error (an input, a stage that failed).
    Other,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::WindNotHeld => "wind check",
            Self::Conflicts => "unresolved conflicts",
            Self::OnboardCapacity => "over the onboard core's capacity",
            Self::Endurance => "endurance",
            Self::NoFeasibleTarget => "no feasible target",
            Self::Other => "other",
        })
    }
}
