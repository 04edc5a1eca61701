//! Mission blobs: the planner's schedules turned into `sortie-core`'s [`Mission`] and encoded.
//!
//! One blob per vehicle. Every capacity of `sortie_core::config` is checked here with a message
//! that names the vehicle, what overflowed and by how much, before the core's encoder (which
//! validates again) runs; every blob is decoded back and compared with what was meant.
//!
//! What goes in, and the choices made where the format leaves room:
//! * the route as flown (already in the chosen launch direction, timed for it); `launch` is
//!   [`LaunchDirection::Forward`] relative to that stored route (the report records whether the
//!   planner reversed the tour solver's direction), so an onboard reversal command still means
//!   "fly the stored route backwards";
//! * every fleet layer of the band (sorted), `nominal` = this vehicle's layer, `fallback` = the
//!   first layer nobody uses, else the nearest other layer;
//! * the roadmap: all of it if it fits `MAX_NODES`/`MAX_EDGES`; otherwise the part this vehicle
//!   needs (the nodes of its route and contingency routes plus their neighbours, then without the
//!   neighbours), else a clear refusal;
//! * neighbours' schedules subsampled evenly to share `MAX_NEIGHBOUR_POINTS` (first and last
//!   points kept);
//! * contingencies: one per other vehicle whose loss is covered, times relative to the start.

use std::collections::BTreeMap;

use sortie_core::config::{
    MAX_BLOB_BYTES, MAX_EDGES, MAX_LAYERS, MAX_NEIGHBOUR_POINTS, MAX_NODES, MAX_VEHICLES,
    MAX_WAYPOINTS,
};
use sortie_core::mission::{
    self as core_mission, AltitudeLayers, Contingency, ErrorBudget, FailsafeConfig, GeoOrigin,
    LaunchDirection, Mission, NeighbourSchedule, RoadEdge, RoadNode, SchedulePoint, VehicleProfile,
    Waypoint,
};

use crate::roadmap::{NodeId, Roadmap};
use crate::schedule::{Schedule, TimedWaypoint};

/// Fleet-wide inputs shared by every blob.
#[derive(Debug, Clone)]
pub struct FleetContext<'a> {
    /// Mission origin.
    pub origin: GeoOrigin,
    /// The vehicle profile in the core's form.
    pub profile: VehicleProfile,
    /// The error budget in the core's form.
    pub budget: ErrorBudget,
    /// Altitudes of the band's layers, in the planner's order (index = layer id).
    pub layers: &'a [f64],
    /// The planner's roadmap.
    pub roadmap: &'a Roadmap,
    /// The base node.
    pub base: NodeId,
    /// Failsafe settings.
    pub failsafe: FailsafeConfig,
}

/// A blob that cannot be built: which vehicle and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("vehicle {vehicle}: {problem}")]
pub struct BlobError {
    /// Vehicle number (1-based, as in the file names).
    pub vehicle: usize,
    /// What is wrong.
    #[source]
    pub problem: BlobProblem,
}

/// Which route of a blob.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RouteKind {
    /// The vehicle's own route.
    Own,
    /// The contingency route for the loss of a vehicle (0-based).
    Contingency {
        /// The lost vehicle, 0-based.
        lost: usize,
    },
}

impl std::fmt::Display for RouteKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Own => f.write_str("the route"),
            Self::Contingency { lost } => write!(
                f,
                "the contingency route for the loss of vehicle {}",
                lost + 1
            ),
        }
    }
}

/// Why a blob cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlobProblem {
    /// A route has more waypoints than the core holds.
    #[error(
        "{route} has {waypoints} waypoints but the onboard core holds at most {MAX_WAYPOINTS} \
         (sortie_core::config::MAX_WAYPOINTS); use more vehicles or fewer targets"
    )]
    RouteOverCapacity {
        /// Which route.
        route: RouteKind,
        /// Its waypoints.
        waypoints: usize,
    },
    /// The roadmap the vehicle needs does not fit onboard.
    #[error(
        "the roadmap nodes this vehicle needs ({needed}) exceed the onboard capacity of \
         {MAX_NODES} nodes / {MAX_EDGES} edges (sortie_core::config); use more vehicles"
    )]
    RoadmapOverCapacity {
        /// Nodes needed.
        needed: usize,
    },
    /// More vehicles than the core knows.
    #[error("a fleet of {vehicles} exceeds the core's {MAX_VEHICLES} vehicles (MAX_VEHICLES)")]
    FleetOverCapacity {
        /// Vehicles in the fleet.
        vehicles: usize,
    },
    /// More altitude layers than the core holds.
    #[error(
        "{layers} altitude layers exceed the core's {MAX_LAYERS} (MAX_LAYERS); widen the layer spacing"
    )]
    LayersOverCapacity {
        /// Layers asked for.
        layers: usize,
    },
    /// The core's encoder refused the mission.
    #[error("the core refuses to encode the blob: {0:?}")]
    Encode(sortie_core::EncodeError),
    /// The encoded blob does not decode.
    #[error("the blob does not decode back: {0:?}")]
    DecodeBack(sortie_core::DecodeError),
    /// The blob decodes to something else.
    #[error("the decoded blob differs from the encoded mission")]
    RoundTripDiffers,
    /// A stored contingency does not decode.
    #[error("contingency {lost} does not decode: {error:?}")]
    ContingencyDecode {
        /// The lost vehicle, 0-based.
        lost: usize,
        /// The decoder's error.
        error: sortie_core::DecodeError,
    },
    /// A stored contingency decodes to another route.
    #[error("contingency for vehicle {} does not read back", .lost + 1)]
    ContingencyDiffers {
        /// The lost vehicle, 0-based.
        lost: usize,
    },
}

/// One encoded blob and what the report says about it.
#[derive(Debug, Clone)]
pub struct Blob {
    /// The bytes of `vehicle-<k>.sortie`.
    pub bytes: Vec<u8>,
    /// Roadmap nodes stored onboard.
    pub roadmap_nodes: usize,
    /// Roadmap edges stored onboard.
    pub roadmap_edges: usize,
    /// Whether the roadmap had to be cut to what the vehicle needs.
    pub roadmap_partial: bool,
    /// Neighbour points stored.
    pub neighbour_points: usize,
    /// Contingencies stored.
    pub contingencies: usize,
}

fn err(vehicle: usize, problem: BlobProblem) -> BlobError {
    BlobError {
        vehicle: vehicle + 1,
        problem,
    }
}

/// Converts timed waypoints to the core's, with times shifted by `t0`.
fn core_route(
    vehicle: usize,
    route: RouteKind,
    wps: &[TimedWaypoint],
    t0: f64,
) -> Result<heapless::Vec<Waypoint, MAX_WAYPOINTS>, BlobError> {
    let over = || {
        err(
            vehicle,
            BlobProblem::RouteOverCapacity {
                route,
                waypoints: wps.len(),
            },
        )
    };
    if wps.len() > MAX_WAYPOINTS {
        return Err(over());
    }
    let mut out = heapless::Vec::new();
    for w in wps {
        let wp = Waypoint {
            pos: sortie_core::Vec3::new(w.pos[0] as f32, w.pos[1] as f32, w.pos[2] as f32),
            t: (w.t - t0) as f32,
            speed: w.speed as f32,
            half_width: w.half_width as f32,
        };
        out.push(wp).map_err(|_| over())?;
    }
    Ok(out)
}

/// Subsamples a schedule to at most `budget` points (first and last kept).
fn compact(s: &Schedule, budget: usize) -> Vec<SchedulePoint> {
    let n = s.waypoints.len();
    let pick: Vec<usize> = if n <= budget {
        (0..n).collect()
    } else if budget < 2 {
        vec![]
    } else {
        let mut v: Vec<usize> = (0..budget).map(|k| k * (n - 1) / (budget - 1)).collect();
        v.dedup();
        v
    };
    pick.into_iter()
        .map(|i| {
            let w = &s.waypoints[i];
            SchedulePoint {
                pos: sortie_core::Vec3::new(w.pos[0] as f32, w.pos[1] as f32, w.pos[2] as f32),
                t: w.t as f32,
            }
        })
        .collect()
}

/// The onboard roadmap: the full one if it fits, else the part around `needed`.
fn onboard_roadmap(
    vehicle: usize,
    r: &Roadmap,
    base: NodeId,
    needed: &[NodeId],
) -> Result<(sortie_core::mission::Roadmap, bool), BlobError> {
    let fits = |n: usize, e: usize| n <= MAX_NODES && e <= MAX_EDGES;
    let all: Vec<NodeId> = (0..r.nodes.len() as NodeId).collect();
    let mut set: Vec<NodeId> = needed.to_vec();
    set.push(base);
    set.sort_unstable();
    set.dedup();
    let with_neighbours = {
        let mut s = set.clone();
        for &n in &set {
            s.extend(r.adjacency[n as usize].iter().map(|(_, o)| *o));
        }
        s.sort_unstable();
        s.dedup();
        s
    };
    for (cand, partial) in [(all, false), (with_neighbours, true), (set, true)] {
        let index: BTreeMap<NodeId, u16> = cand
            .iter()
            .enumerate()
            .map(|(i, &n)| (n, i as u16))
            .collect();
        let edges: Vec<RoadEdge> = r
            .edges
            .iter()
            .filter_map(|e| {
                let (a, b) = (index.get(&e.a)?, index.get(&e.b)?);
                (a != b).then_some(RoadEdge {
                    a: *a,
                    b: *b,
                    clearance: e.clearance as f32,
                })
            })
            .collect();
        if !fits(cand.len(), edges.len()) {
            continue;
        }
        let mut out = sortie_core::mission::Roadmap::default();
        for &n in &cand {
            let node = &r.nodes[n as usize];
            let _ = out.nodes.push(RoadNode {
                pos: sortie_core::Vec2::new(node.pos[0] as f32, node.pos[1] as f32),
                clearance: node.clearance as f32,
            });
        }
        for e in edges {
            let _ = out.edges.push(e);
        }
        out.base = index.get(&base).copied().unwrap_or(0);
        return Ok((out, partial));
    }
    Err(err(
        vehicle,
        BlobProblem::RoadmapOverCapacity {
            needed: needed.len(),
        },
    ))
}

/// Builds, encodes and decodes back the blob of vehicle `k`. `schedules` are all vehicles'
/// chosen schedules; `contingencies` are `(lost vehicle, this vehicle's schedule for it)`.
pub fn build_blob(
    ctx: &FleetContext<'_>,
    schedules: &[Schedule],
    k: usize,
    contingencies: &[(usize, &Schedule)],
) -> Result<Blob, BlobError> {
    let m = schedules.len();
    if m > MAX_VEHICLES {
        return Err(err(k, BlobProblem::FleetOverCapacity { vehicles: m }));
    }
    if ctx.layers.len() > MAX_LAYERS {
        return Err(err(
            k,
            BlobProblem::LayersOverCapacity {
                layers: ctx.layers.len(),
            },
        ));
    }
    let own = &schedules[k];
    let route = core_route(k, RouteKind::Own, &own.waypoints, 0.0)?;

    // Layers: sorted ascending for the core; map planner layer ids to sorted indices.
    let mut order: Vec<usize> = (0..ctx.layers.len()).collect();
    order.sort_by(|a, b| ctx.layers[*a].total_cmp(&ctx.layers[*b]));
    let sorted_index = |layer: usize| order.iter().position(|&l| l == layer).unwrap_or(0);
    let nominal = sorted_index(own.layer);
    let used: Vec<usize> = schedules.iter().map(|s| sorted_index(s.layer)).collect();
    let fallback = (0..order.len())
        .filter(|&i| i != nominal)
        .min_by_key(|&i| (used.contains(&i), i.abs_diff(nominal), i))
        .unwrap_or(nominal);
    let mut layers = AltitudeLayers {
        layers: heapless::Vec::new(),
        nominal: nominal as u8,
        fallback: fallback as u8,
    };
    for &l in &order {
        let _ = layers.layers.push(ctx.layers[l] as f32);
    }

    // Neighbours.
    let mut neighbours: heapless::Vec<NeighbourSchedule, MAX_VEHICLES> = heapless::Vec::new();
    let mut points: heapless::Vec<SchedulePoint, MAX_NEIGHBOUR_POINTS> = heapless::Vec::new();
    let share = MAX_NEIGHBOUR_POINTS / m.saturating_sub(1).max(1);
    for (j, s) in schedules.iter().enumerate() {
        if j == k {
            continue;
        }
        let pts = compact(s, share);
        let start = points.len() as u16;
        for p in &pts {
            let _ = points.push(*p);
        }
        let _ = neighbours.push(NeighbourSchedule {
            vehicle: j as u8,
            start,
            len: pts.len() as u16,
        });
    }

    // Roadmap nodes this vehicle needs.
    let mut needed: Vec<NodeId> = own.waypoints.iter().filter_map(|w| w.node).collect();
    for (_, c) in contingencies {
        needed.extend(c.waypoints.iter().filter_map(|w| w.node));
    }
    needed.sort_unstable();
    needed.dedup();
    let (roadmap, partial) = onboard_roadmap(k, ctx.roadmap, ctx.base, &needed)?;

    let mut cont: Vec<Contingency> = Vec::new();
    for (lost, s) in contingencies {
        let t0 = s.waypoints.first().map_or(0.0, |w| w.t);
        cont.push(Contingency {
            lost: *lost as u8,
            route: core_route(k, RouteKind::Contingency { lost: *lost }, &s.waypoints, t0)?,
        });
    }

    let mission = Mission {
        vehicle_id: k as u8,
        fleet_size: m as u8,
        origin: ctx.origin,
        profile: ctx.profile,
        budget: ctx.budget,
        route,
        launch: LaunchDirection::Forward,
        layers,
        roadmap,
        neighbours,
        neighbour_points: points,
        failsafe: ctx.failsafe,
        contingencies: Default::default(),
    };
    let mut buf = vec![0u8; MAX_BLOB_BYTES];
    let len = core_mission::encode_with_contingencies(&mission, &cont, &mut buf)
        .map_err(|e| err(k, BlobProblem::Encode(e)))?;
    buf.truncate(len);
    // Decode every blob back before reporting success.
    let back = core_mission::decode(&buf).map_err(|e| err(k, BlobProblem::DecodeBack(e)))?;
    let same = back.route == mission.route
        && back.layers == mission.layers
        && back.roadmap == mission.roadmap
        && back.neighbour_points == mission.neighbour_points
        && back.origin == mission.origin
        && usize::from(back.contingencies.count) == cont.len();
    if !same {
        return Err(err(k, BlobProblem::RoundTripDiffers));
    }
    for c in &cont {
        let mut r = heapless::Vec::new();
        let found = core_mission::contingency(&buf, &back, c.lost, &mut r).map_err(|error| {
            err(
                k,
                BlobProblem::ContingencyDecode {
                    lost: usize::from(c.lost),
                    error,
                },
            )
        })?;
        if !found || r != c.route {
            return Err(err(
                k,
                BlobProblem::ContingencyDiffers {
                    lost: usize::from(c.lost),
                },
            ));
        }
    }
    Ok(Blob {
        bytes: buf,
        roadmap_nodes: mission.roadmap.nodes.len(),
        roadmap_edges: mission.roadmap.edges.len(),
        roadmap_partial: partial,
        neighbour_points: mission.neighbour_points.len(),
        contingencies: cont.len(),
    })
}

/// The core's profile from the planner's.
pub fn core_profile(p: &crate::timing::profile::VehicleProfile) -> VehicleProfile {
    let (tau_x, tau_v) = (p.tau_x as f32, p.tau_v as f32);
    VehicleProfile {
        vmin: p.vmin as f32,
        vmax: p.vmax as f32,
        amax: p.amax as f32,
        tau_x,
        tau_v,
        period: p.period as f32,
        alt_min: p.altitude_min as f32,
        alt_max: p.altitude_max as f32,
        alt_nominal: p.altitude_normal as f32,
        hover: p.vmin == 0.0,
        damping: sortie_core::tracker::critical_damping(tau_x, tau_v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roadmap::{Edge, Node};
    use crate::schedule::Schedule;

    fn sched(vehicle: usize, layer: usize, z: f64, t0: f64) -> Schedule {
        let pts = [[0.0, 0.0], [100.0, 0.0], [100.0, 50.0], [0.0, 0.0]];
        let mut t = t0;
        let waypoints = pts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if i > 0 {
                    t += 20.0;
                }
                TimedWaypoint {
                    pos: [p[0], p[1], z],
                    t,
                    speed: 8.0,
                    half_width: 12.0,
                    node: Some(i as NodeId % 3),
                }
            })
            .collect();
        Schedule {
            vehicle,
            reversed: false,
            layer,
            altitude_m: z,
            launch_t: t0,
            visits: vec![1, 2],
            waypoints,
            tour_time_s: 60.0,
            length_m: 261.8,
            energy_j: 1000.0,
            tight_uturns: 0,
        }
    }

    fn roadmap() -> Roadmap {
        let n = |x, y| Node {
            pos: [x, y],
            clearance: 5.0,
        };
        let e = |a, b, pa: [f64; 2], pb: [f64; 2]| Edge {
            a,
            b,
            polyline: vec![pa, pb],
            length: 1.0,
            clearance: 4.0,
        };
        Roadmap::new(
            vec![n(0.0, 0.0), n(100.0, 0.0), n(100.0, 50.0)],
            vec![
                e(0, 1, [0.0, 0.0], [100.0, 0.0]),
                e(1, 2, [100.0, 0.0], [100.0, 50.0]),
                e(2, 0, [100.0, 50.0], [0.0, 0.0]),
            ],
        )
    }

    #[test]
    fn blobs_encode_decode_with_neighbours_layers_and_contingencies() {
        let r = roadmap();
        let layers = [30.0, 40.0, 50.0];
        let ctx = FleetContext {
            origin: GeoOrigin {
                lat_e7: 501_000_000,
                lon_e7: 144_000_000,
                alt_m: 0.0,
            },
            profile: VehicleProfile::paper_fixed_wing(),
            budget: ErrorBudget {
                e_map: 6.0,
                e_pos: 4.0,
                e_wind: 3.75,
                et1: 13.75,
            },
            layers: &layers,
            roadmap: &r,
            base: 0,
            failsafe: FailsafeConfig::default(),
        };
        let s = vec![sched(0, 0, 30.0, 0.0), sched(1, 1, 40.0, 4.0)];
        let cont = sched(0, 0, 30.0, 0.0);
        let b = build_blob(&ctx, &s, 0, &[(1, &cont)]).unwrap();
        let m = core_mission::decode(&b.bytes).unwrap();
        assert_eq!(m.route.len(), 4);
        assert_eq!(m.layers.nominal, 0);
        // Nobody uses 50 m: that is the fallback.
        assert_eq!(m.layers.fallback, 2);
        assert_eq!(m.neighbours.len(), 1);
        assert_eq!(m.roadmap.nodes.len(), 3);
        assert_eq!(b.contingencies, 1);
        let b1 = build_blob(&ctx, &s, 1, &[]).unwrap();
        let m1 = core_mission::decode(&b1.bytes).unwrap();
        assert_eq!(m1.layers.nominal, 1);
        assert_eq!(m1.route[0].t, 4.0);
    }

    #[test]
    fn too_many_waypoints_is_refused_with_the_capacity_named() {
        let r = roadmap();
        let layers = [30.0];
        let ctx = FleetContext {
            origin: GeoOrigin::default(),
            profile: VehicleProfile::paper_fixed_wing(),
            budget: ErrorBudget {
                e_map: 6.0,
                e_pos: 4.0,
                e_wind: 3.75,
                et1: 13.75,
            },
            layers: &layers,
            roadmap: &r,
            base: 0,
            failsafe: FailsafeConfig::default(),
        };
        let mut s = sched(0, 0, 30.0, 0.0);
        let w = s.waypoints[1];
        s.waypoints = (0..MAX_WAYPOINTS + 1)
            .map(|i| TimedWaypoint {
                t: i as f64,
                pos: [i as f64, 0.0, 30.0],
                ..w
            })
            .collect();
        let e = build_blob(&ctx, &[s], 0, &[]).unwrap_err();
        assert!(e.to_string().contains("MAX_WAYPOINTS"), "{e}");
        assert!(e.to_string().starts_with("vehicle 1"), "{e}");
    }
}
