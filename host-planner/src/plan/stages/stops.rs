//! The base and the targets on the roadmap: each requested point is checked against the mission
//! area, the obstacles and their buffer, and snapped to its nearest node; dead ends a vehicle
//! that cannot stop has no room to turn around at are refused.

use geo::Contains;

use super::Setup;
use crate::coords::{Enu, LonLat};
use crate::map::MapData;
use crate::plan::inputs::Inputs;
use crate::plan::report::InfeasibleTarget;
use crate::roadmap::{NodeId, RoadmapBuild};

/// Why a target cannot be visited.
#[derive(Debug, Clone, PartialEq)]
pub enum InfeasibleReason {
    /// The point lies inside an obstacle.
    InsideObstacle {
        /// The obstacle's id.
        id: String,
    },
    /// The point lies inside the buffer around the obstacles.
    InsideBuffer {
        /// The buffer, m.
        et1: f64,
    },
    /// A dead end too narrow for a vehicle that cannot stop to turn around.
    DeadEnd {
        /// The node's clearance, m.
        clearance: f64,
        /// The profile's vmin, m/s.
        vmin: f64,
        /// The clearance a turn-around needs, `et2(0)`, m.
        need: f64,
    },
    /// No path from the base and back that can be continued after arriving.
    NoContinuingPath,
}

impl InfeasibleReason {
    /// A short name of the kind of reason (its variant), for grouping.
    pub fn kind(&self) -> &'static str {
        match self {
            InfeasibleReason::InsideObstacle { .. } => "inside obstacle",
            InfeasibleReason::InsideBuffer { .. } => "within et1 of an obstacle",
            InfeasibleReason::DeadEnd { .. } => "dead end too narrow to turn around",
            InfeasibleReason::NoContinuingPath => "no continuing path",
        }
    }
}

impl std::fmt::Display for InfeasibleReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InfeasibleReason::InsideObstacle { id } => write!(f, "inside obstacle `{id}`"),
            InfeasibleReason::InsideBuffer { et1 } => {
                write!(f, "within et1 = {et1:.2} m of an obstacle")
            }
            InfeasibleReason::DeadEnd {
                clearance,
                vmin,
                need,
            } => write!(
                f,
                "dead end with clearance {clearance:.2} m: a vehicle with vmin {vmin} m/s needs \
                 et2(0) = {need:.2} m to turn around"
            ),
            InfeasibleReason::NoContinuingPath => f.write_str(
                "no flyable path from and back to the base that can be continued after arriving \
                 (turn or clearance limits)",
            ),
        }
    }
}

impl serde::Serialize for InfeasibleReason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The base and the targets, as roadmap nodes.
#[derive(Debug, Clone)]
pub struct Stops {
    /// The base node.
    pub base: NodeId,
    /// Distance from the requested base to the base node, m.
    pub base_snap_m: f64,
    /// Target nodes (distinct, without the base), in request order.
    pub targets: Vec<NodeId>,
    /// Targets requested.
    pub requested: usize,
    /// Targets refused so far, with the reason.
    pub infeasible: Vec<InfeasibleTarget>,
}

impl Stops {
    /// The base followed by the targets: the stops the travel-time matrix is built over.
    pub fn all(&self) -> Vec<NodeId> {
        std::iter::once(self.base)
            .chain(self.targets.iter().copied())
            .collect()
    }
}

/// A base or target the request places where no plan can use it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StopsError {
    /// The base is outside the mission area.
    #[error("--base {base} lies outside the mission area of {map}")]
    BaseOutsideArea {
        /// The base.
        base: LonLat,
        /// The map file.
        map: String,
    },
    /// The base is inside an obstacle.
    #[error("--base {base} lies inside obstacle `{id}`")]
    BaseInsideObstacle {
        /// The base.
        base: LonLat,
        /// The obstacle.
        id: String,
    },
    /// The base is inside the buffer.
    #[error("--base {base} lies within et1 = {et1:.2} m of an obstacle (inside the buffer)")]
    BaseInBuffer {
        /// The base.
        base: LonLat,
        /// The buffer, m.
        et1: f64,
    },
    /// A target is outside the mission area.
    #[error("target {index} ({}, {}) lies outside the mission area of {map}", at.lon, at.lat)]
    TargetOutsideArea {
        /// Index in the targets file.
        index: usize,
        /// The target.
        at: LonLat,
        /// The map file.
        map: String,
    },
}

/// Which obstacle (if any) contains `p`, and whether `p` is inside the buffered obstacles.
fn obstacle_at(map: &MapData, build: &RoadmapBuild, p: Enu) -> (Option<String>, bool) {
    let pt = geo::Point::new(p.e, p.n);
    let inside = map
        .obstacles
        .iter()
        .find(|o| o.polygon.contains(&pt))
        .map(|o| o.id.clone());
    (inside, build.buffered.contains(&pt))
}

/// The node nearest `p` (ties to the lowest id).
fn nearest_node(build: &RoadmapBuild, p: Enu) -> Option<(NodeId, f64)> {
    build
        .roadmap
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (i as NodeId, Enu::from(n.pos).distance(p)))
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
}

fn in_area(area: [f64; 4], p: Enu) -> bool {
    p.e >= area[0] && p.e <= area[2] && p.n >= area[1] && p.n <= area[3]
}

/// Places the base and the targets on the roadmap.
pub fn stops(inputs: &Inputs, setup: &Setup, build: &RoadmapBuild) -> Result<Stops, StopsError> {
    let (map, et1) = (&inputs.map, setup.budget.et1());
    let map_name = inputs.request.map.display().to_string();
    let area = map.area;
    let base_req = match inputs.request.base {
        Some(base) => {
            let p = map.frame.enu(base);
            if !in_area(area, p) {
                return Err(StopsError::BaseOutsideArea {
                    base,
                    map: map_name,
                });
            }
            match obstacle_at(map, build, p) {
                (Some(id), _) => return Err(StopsError::BaseInsideObstacle { base, id }),
                (None, true) => return Err(StopsError::BaseInBuffer { base, et1 }),
                (None, false) => p,
            }
        }
        None => Enu::new(0.5 * (area[0] + area[2]), 0.5 * (area[1] + area[3])),
    };
    // The roadmap stage refuses an empty roadmap, so a nearest node exists.
    let (base, base_snap_m) = nearest_node(build, base_req).unwrap_or((0, 0.0));
    let mut s = Stops {
        base,
        base_snap_m,
        targets: Vec::new(),
        requested: 0,
        infeasible: Vec::new(),
    };
    match &inputs.targets {
        None => {
            s.requested = build.roadmap.nodes.len();
            s.targets
                .extend((0..build.roadmap.nodes.len() as NodeId).filter(|&n| n != base));
        }
        Some(points) => {
            s.requested = points.len();
            for (index, &at) in points.iter().enumerate() {
                let p = map.frame.enu(at);
                if !in_area(area, p) {
                    return Err(StopsError::TargetOutsideArea {
                        index,
                        at,
                        map: map_name,
                    });
                }
                let reason = match obstacle_at(map, build, p) {
                    (Some(id), _) => Some(InfeasibleReason::InsideObstacle { id }),
                    (None, true) => Some(InfeasibleReason::InsideBuffer { et1 }),
                    (None, false) => None,
                };
                if let Some(reason) = reason {
                    s.infeasible.push(InfeasibleTarget {
                        index,
                        lonlat: at,
                        reason,
                    });
                    continue;
                }
                if let Some((n, _)) = nearest_node(build, p)
                    && n != base
                    && !s.targets.contains(&n)
                {
                    s.targets.push(n);
                }
            }
        }
    }
    if !inputs.profile.hover_capable() {
        refuse_narrow_dead_ends(inputs, build, &mut s);
    }
    Ok(s)
}

/// A vehicle that cannot stop turns around at a dead end only if the node has room for the turn
/// circle (docs/method.md, Road width et2: `et2(0) = b1 + 2·rmin`); otherwise the target is
/// infeasible.
fn refuse_narrow_dead_ends(inputs: &Inputs, build: &RoadmapBuild, s: &mut Stops) {
    let p = &inputs.profile;
    let need = crate::budget::et2(0.0, p.vmin, p.vmax, p.amax);
    let r = &build.roadmap;
    let frame = inputs.map.frame;
    let infeasible = &mut s.infeasible;
    s.targets.retain(|&n| {
        let node = &r.nodes[n as usize];
        let dead_end = r.adjacency[n as usize].len() <= 1;
        if dead_end && node.clearance < need {
            infeasible.push(InfeasibleTarget {
                index: n as usize,
                lonlat: frame.lonlat(node.pos.into()),
                reason: InfeasibleReason::DeadEnd {
                    clearance: node.clearance,
                    vmin: p.vmin,
                    need,
                },
            });
            false
        } else {
            true
        }
    });
}
