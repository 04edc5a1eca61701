//! Turn-aware travel times between the base and the targets, and the targets they make
//! infeasible (no path from the base and back that a next leg can continue).

use std::collections::BTreeMap;

use super::{InfeasibleReason, Setup, Stops};
use crate::paths::{self, PathsError, TravelTimes};
use crate::plan::fleet::Router;
use crate::plan::inputs::Inputs;
use crate::plan::report::InfeasibleTarget;
use crate::roadmap::{EdgeId, NodeId, RoadmapBuild};
use crate::schedule::RoadPath;
use crate::tours::Matrix;

/// The travel times of a plan and the feasible stops.
#[derive(Debug)]
pub struct Times {
    /// All-pairs times over [`Stops::all`] (index 0 the base).
    pub tt: TravelTimes,
    /// The roadmap node of every index of `tt`.
    pub stops: Vec<NodeId>,
    /// Indices into `stops` of the base (first) and the feasible targets: the tour matrices'
    /// rows.
    pub keep: Vec<usize>,
    /// Roadmap node → index of `tt` (built once for every [`Times::router`]).
    index: BTreeMap<NodeId, usize>,
}

impl Times {
    /// Number of feasible targets.
    pub fn feasible(&self) -> usize {
        self.keep.len() - 1
    }

    /// The time matrix over `keep` (unreachable pairs infinite).
    pub fn time_matrix(&self) -> Matrix {
        let k = &self.keep;
        Matrix::from_fn(k.len(), |i, j| {
            self.tt.time(k[i], k[j]).map_or(f64::INFINITY, f64::from)
        })
    }

    /// The energy matrix over `keep` (unreachable pairs infinite).
    pub fn energy_matrix(&self) -> Matrix {
        let k = &self.keep;
        Matrix::from_fn(k.len(), |i, j| {
            self.tt.energy(k[i], k[j]).map_or(f64::INFINITY, f64::from)
        })
    }

    /// The roadmap node of a matrix row.
    pub fn node(&self, row: usize) -> NodeId {
        self.stops[self.keep[row]]
    }

    /// A [`Router`] over these times.
    pub fn router(&self) -> MatrixRouter<'_> {
        MatrixRouter {
            tt: &self.tt,
            index: &self.index,
        }
    }
}

/// The travel-time stage failed, or left too little to plan.
#[derive(Debug, thiserror::Error)]
pub enum TimesError {
    /// The all-pairs search failed.
    #[error("travel times")]
    Paths(#[from] PathsError),
    /// No target is feasible.
    #[error("no feasible target to visit for the {profile} profile: {summary}")]
    NoFeasibleTarget {
        /// Profile name.
        profile: String,
        /// The reasons, grouped ([`infeasible_summary`]).
        summary: String,
    },
    /// Fewer feasible targets than vehicles.
    #[error(
        "--vehicles {vehicles} is more than the {feasible} feasible target(s): every vehicle needs one"
    )]
    TooFewTargets {
        /// Vehicles requested.
        vehicles: usize,
        /// Feasible targets.
        feasible: usize,
    },
}

/// Computes the travel times over the stops and moves the targets the base cannot reach (or
/// return from) to `stops.infeasible`.
pub fn travel_times(
    inputs: &Inputs,
    setup: &Setup,
    build: &RoadmapBuild,
    stops: &mut Stops,
) -> Result<Times, TimesError> {
    let all = stops.all();
    let tt = paths::all_pairs_continuing(
        &build.roadmap,
        &all,
        &inputs.profile,
        &setup.wind,
        paths::Objective::Time,
    )?;
    let mut keep: Vec<usize> = vec![0];
    for (i, &n) in all.iter().enumerate().skip(1) {
        if tt.time(0, i).is_some() && tt.time(i, 0).is_some() {
            keep.push(i);
        } else {
            stops.infeasible.push(InfeasibleTarget {
                index: i - 1,
                lonlat: inputs
                    .map
                    .frame
                    .lonlat(build.roadmap.nodes[n as usize].pos.into()),
                reason: InfeasibleReason::NoContinuingPath,
            });
        }
    }
    let index = all.iter().enumerate().map(|(i, &n)| (n, i)).collect();
    let times = Times {
        tt,
        stops: all,
        keep,
        index,
    };
    let feasible = times.feasible();
    if feasible == 0 {
        return Err(TimesError::NoFeasibleTarget {
            profile: inputs.profile.name.clone(),
            summary: infeasible_summary(&stops.infeasible),
        });
    }
    let vehicles = inputs.request.vehicles;
    if vehicles > feasible {
        return Err(TimesError::TooFewTargets { vehicles, feasible });
    }
    Ok(times)
}

/// "all N target(s) are infeasible: K × reason (first: target i); …" with each kind of reason
/// once, most frequent first.
pub fn infeasible_summary(infeasible: &[InfeasibleTarget]) -> String {
    if infeasible.is_empty() {
        return "no target was given".into();
    }
    let mut by_kind: Vec<(&InfeasibleTarget, usize)> = Vec::new();
    for t in infeasible {
        match by_kind
            .iter_mut()
            .find(|(first, _)| first.reason.kind() == t.reason.kind())
        {
            Some(r) => r.1 += 1,
            None => by_kind.push((t, 1)),
        }
    }
    by_kind.sort_by_key(|r| std::cmp::Reverse(r.1));
    let parts: Vec<String> = by_kind
        .iter()
        .map(|(first, n)| format!("{n} × {} (first: target {})", first.reason, first.index))
        .collect();
    format!(
        "all {} target(s) are infeasible: {}",
        infeasible.len(),
        parts.join("; ")
    )
}

/// Router over the all-pairs travel times.
#[derive(Debug)]
pub struct MatrixRouter<'a> {
    tt: &'a TravelTimes,
    index: &'a BTreeMap<NodeId, usize>,
}

impl Router for MatrixRouter<'_> {
    fn path(&self, from: NodeId, to: NodeId) -> Option<RoadPath> {
        let (i, j) = (*self.index.get(&from)?, *self.index.get(&to)?);
        self.tt.path(i, j).map(|p| RoadPath {
            nodes: p.nodes,
            edges: p.edges,
        })
    }
    fn time(&self, from: NodeId, to: NodeId) -> f64 {
        match (self.index.get(&from), self.index.get(&to)) {
            (Some(&i), Some(&j)) => self.tt.time(i, j).map_or(f64::INFINITY, f64::from),
            _ => f64::INFINITY,
        }
    }
    fn path_after(&self, arrived_by: Option<EdgeId>, from: NodeId, to: NodeId) -> Option<RoadPath> {
        let Some(e) = arrived_by else {
            return self.path(from, to);
        };
        let (i, j) = (*self.index.get(&from)?, *self.index.get(&to)?);
        self.tt.path_after(e, i, j).map(|p| RoadPath {
            nodes: p.nodes,
            edges: p.edges,
        })
    }
}
