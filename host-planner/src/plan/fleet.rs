//! The fleet stage of the plan: tours → timed schedules → deconfliction → contingencies.
//!
//! Independent of how the tours were found: it needs the roadmap, a [`Router`] (recovered
//! shortest paths and their travel times), the vehicle profile and the separation rules.
//!
//! Launches are staggered: vehicle `i` (in priority order) launches at `i · Δ`, with `Δ` the
//! launch interval, because every tour starts from the one base and simultaneous launches from
//! one point cannot be separated by reversal or layers alone. The options tried for a vehicle, in
//! order, are: as planned; reversed; each other altitude layer (as planned, then reversed); then
//! the same again in later launch slots (slot `s` adds `s · n · Δ`, after every other launch).
//! The launch slots are an extension of the paper's two rules, used only when both fail.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use crate::contingency;
use crate::deconflict::{self, Deconfliction, FixedTrack, FlightOption, Separation};
use crate::roadmap::{EdgeId, NodeId, Roadmap};
use crate::schedule::{self, ProfileSample, RoadPath, Schedule, TimingSpec};
use crate::timing::profile::VehicleProfile;
use crate::timing::speed_profile::{SpeedProfile, SpeedProfileError};
use crate::timing::wind::Wind;
use crate::tours;

/// Shortest paths between roadmap nodes and their travel times.
pub trait Router {
    /// The recovered path from `from` to `to`, or `None` if unreachable.
    fn path(&self, from: NodeId, to: NodeId) -> Option<RoadPath>;
    /// The travel time from `from` to `to`, s (`INFINITY` if unreachable).
    fn time(&self, from: NodeId, to: NodeId) -> f64;
    /// The path from `from` to `to` for a vehicle that reached `from` along `arrived_by`: its
    /// first turn must be one the vehicle can fly after that edge. The default ignores the
    /// arrival (right for a vehicle that can stop and turn on the spot).
    fn path_after(&self, arrived_by: Option<EdgeId>, from: NodeId, to: NodeId) -> Option<RoadPath> {
        let _ = arrived_by;
        self.path(from, to)
    }
}

/// Everything the fleet stage needs besides the tours.
#[derive(Debug, Clone)]
pub struct FleetSetup<'a> {
    /// The roadmap.
    pub roadmap: &'a Roadmap,
    /// The base node (start and end of every tour).
    pub base: NodeId,
    /// The vehicle profile.
    pub profile: &'a VehicleProfile,
    /// The profile the schedules are timed with: `vmax` and `amax` reduced by the planning
    /// margins, so a vehicle that falls behind (turns, gusts) can catch up with its reference.
    pub timing_profile: VehicleProfile,
    /// Known mean wind.
    pub wind: Wind,
    /// Altitude layers, nominal first.
    pub layers: Vec<f64>,
    /// Separation between our vehicles.
    pub separation: Separation,
    /// Launch interval Δ, s.
    pub launch_interval_s: f64,
    /// Extra launch slots tried after reversal and layers fail.
    pub launch_slots: usize,
    /// Largest polyline simplification, metres (also bounded by half the edge clearance).
    pub simplify_tolerance_m: f64,
    /// Added to each leg's clearance for the corridor half-width stored onboard.
    pub half_width_extra_m: f64,
    /// Known traffic.
    pub traffic: Vec<FixedTrack>,
    /// How a fixed-wing vehicle flies U-turns.
    pub uturn: schedule::UTurnLoops,
}

/// The default U-turn loops: for turns sharper than 135°, loops of up to 5 m (reaching 10 m from
/// the node), at least 1.5 m, 3 m inside the node's clearance.
pub const UTURN_LOOPS: schedule::UTurnLoops = schedule::UTurnLoops {
    max_alpha: crate::paths::LOOP_MAX_ALPHA,
    size_max_m: 5.0,
    size_min_m: 1.5,
    margin_m: 3.0,
    need_clearance_m: 0.0,
};

/// The U-turn loops of a profile: [`UTURN_LOOPS`] with the profile's `et2(0)`.
pub fn uturn_loops(p: &VehicleProfile) -> schedule::UTurnLoops {
    schedule::UTurnLoops {
        need_clearance_m: crate::budget::et2(0.0, p.vmin, p.vmax, p.amax),
        ..UTURN_LOOPS
    }
}

/// A failure of the fleet stage, naming the vehicle (1-based) where there is one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FleetError {
    /// No leg between two stops continues from the edge the vehicle arrived along.
    #[error(
        "vehicle {vehicle}: no path from node {from} to node {to} that continues from the edge it arrived along"
    )]
    NoLeg {
        /// Vehicle.
        vehicle: usize,
        /// From this node.
        from: NodeId,
        /// To this node.
        to: NodeId,
    },
    /// Two legs do not join.
    #[error("vehicle {vehicle}")]
    Join {
        /// Vehicle.
        vehicle: usize,
        /// Where they do not.
        #[source]
        source: schedule::PathJoinError,
    },
    /// Every target of the tour is the base.
    #[error("vehicle {vehicle}: its tour has no leg to fly (all its targets are the base)")]
    EmptyTour {
        /// Vehicle.
        vehicle: usize,
    },
    /// The speed profile along the route.
    #[error("vehicle {vehicle}: speed profile")]
    SpeedProfile {
        /// Vehicle.
        vehicle: usize,
        /// Why.
        #[source]
        source: SpeedProfileError,
    },
    /// The timed waypoints.
    #[error("vehicle {vehicle}: schedule")]
    Schedule {
        /// Vehicle.
        vehicle: usize,
        /// Why.
        #[source]
        source: schedule::BuildError,
    },
    /// Deconfliction.
    #[error("deconfliction")]
    Deconfliction(#[source] deconflict::ResolveError),
    /// The contingencies' cost matrix.
    #[error("contingency costs")]
    ContingencyCosts(#[source] tours::MatrixError),
}

/// The outcome of scheduling and deconflicting a set of tours.
#[derive(Debug, Clone, Serialize)]
pub struct FleetPlan {
    /// Vehicle ids in priority order (index into `schedules`).
    pub vehicles: Vec<usize>,
    /// The chosen schedule of each vehicle.
    pub schedules: Vec<Schedule>,
    /// Conflicts found and how they were resolved (vehicle indices are real vehicle ids).
    pub deconfliction: Deconfliction,
}

/// The contingency plan for the loss of one vehicle.
#[derive(Debug, Clone, Serialize)]
pub struct ContingencyPlan {
    /// The lost vehicle.
    pub lost: usize,
    /// Survivors' schedules (times as if the loss happened at launch).
    pub fleet: FleetPlan,
}

/// `p` with `vmax` and `amax` reduced by the fractions `speed_margin` and `accel_margin`
/// (`vmax` never below `vmin`).
pub fn timing_profile(p: &VehicleProfile, speed_margin: f64, accel_margin: f64) -> VehicleProfile {
    let mut q = p.clone();
    q.vmax = (p.vmax * (1.0 - speed_margin)).max(p.vmin);
    q.amax = p.amax * (1.0 - accel_margin);
    q
}

/// The closed path base → tour → base (tour reversed if asked).
pub fn tour_path<R: Router>(
    setup: &FleetSetup<'_>,
    router: &R,
    vehicle: usize,
    tour: &[NodeId],
    reversed: bool,
) -> Result<RoadPath, FleetError> {
    let mut stops: Vec<NodeId> = Vec::with_capacity(tour.len() + 2);
    stops.push(setup.base);
    if reversed {
        stops.extend(tour.iter().rev());
    } else {
        stops.extend(tour.iter());
    }
    stops.push(setup.base);
    let mut path = RoadPath {
        nodes: vec![setup.base],
        edges: vec![],
    };
    for w in stops.windows(2) {
        if w[0] == w[1] {
            continue;
        }
        // Each leg continues from the edge the previous one arrived along, so a vehicle that
        // cannot stop never has to reverse on the spot at a target.
        let leg = router
            .path_after(path.edges.last().copied(), w[0], w[1])
            .ok_or(FleetError::NoLeg {
                vehicle: vehicle + 1,
                from: w[0],
                to: w[1],
            })?;
        path.extend(&leg).map_err(|source| FleetError::Join {
            vehicle: vehicle + 1,
            source,
        })?;
    }
    Ok(path)
}

/// Times a closed tour: geometry, simplification, speed profile (from `v0` at launch to rest
/// at landing), waypoints. The schedule is at layer 0, launch time 0.
pub fn time_tour<R: Router>(
    setup: &FleetSetup<'_>,
    router: &R,
    vehicle: usize,
    tour: &[NodeId],
    reversed: bool,
) -> Result<Schedule, FleetError> {
    let path = tour_path(setup, router, vehicle, tour, reversed)?;
    if path.edges.is_empty() {
        return Err(FleetError::EmptyTour {
            vehicle: vehicle + 1,
        });
    }
    let p = &setup.timing_profile;
    let g = schedule::path_geometry(setup.roadmap, &path, |alpha| {
        if p.is_straight_through(alpha) {
            f64::INFINITY
        } else {
            p.vmin
        }
    });
    let mut g = g;
    let mut tight_uturns = 0;
    if !p.hover_capable() {
        tight_uturns = schedule::insert_uturn_loops(&mut g, setup.roadmap, setup.uturn, p.vmin);
    }
    let mut g = schedule::simplify(&g, setup.simplify_tolerance_m);
    // Turns the profile does not slow for (gentle node turns, polyline arcs) are capped by
    // their curvature at half the (timing) acceleration, keeping the rest for tracking.
    schedule::curvature_caps(&mut g, 0.5 * p.amax);
    // The caps may not go below vmin for a vehicle that cannot fly slower. Caps are ground
    // speeds: in wind, the floor at a vertex is the ground speed at airspeed vmin along both
    // neighbouring segments (a tailwind turn is flown faster over the ground).
    if !p.hover_capable() {
        let n = g.points.len();
        for i in 0..n {
            let mut floor = p.vmin;
            for (a, b) in [(i.wrapping_sub(1), i), (i, i + 1)] {
                if a < n && b < n {
                    let (pa, pb) = (g.points[a], g.points[b]);
                    let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
                    let l = dx.hypot(dy);
                    if l > 0.0
                        && let Some(v) = setup.wind.ground_speed(p.vmin, [dx / l, dy / l])
                    {
                        floor = floor.max(v);
                    }
                }
            }
            g.caps[i] = g.caps[i].max(floor.min(setup.profile.vmax));
        }
    }
    // Ground speeds from the wind triangle at the timing airspeed, and never above the
    // vehicle's vmax: the core (which knows no wind) refuses faster route speeds.
    let sp = SpeedProfile::compute_with_ground_cap(
        &g.points,
        &g.caps,
        p,
        &setup.wind,
        setup.profile.vmax,
        p.v0,
        0.0,
    )
    .map_err(|source| FleetError::SpeedProfile {
        vehicle: vehicle + 1,
        source,
    })?;
    let samples: Vec<ProfileSample> = sp
        .samples
        .iter()
        .map(|s| ProfileSample {
            s: s.s,
            t: s.t,
            v: s.v,
            e: s.e,
        })
        .collect();
    let visits: Vec<NodeId> = if reversed {
        tour.iter().rev().copied().collect()
    } else {
        tour.to_vec()
    };
    schedule::build(
        &g,
        &samples,
        &sp.vertex_samples,
        visits,
        TimingSpec {
            vehicle,
            reversed,
            layer: 0,
            altitude_m: setup.layers[0],
            launch_t: 0.0,
            half_width_extra_m: setup.half_width_extra_m,
        },
    )
    .map(|mut s| {
        s.tight_uturns = tight_uturns;
        s
    })
    .map_err(|source| FleetError::Schedule {
        vehicle: vehicle + 1,
        source,
    })
}

/// The options of the vehicle at priority position `i` of `n`.
fn options(setup: &FleetSetup<'_>) -> Vec<FlightOption> {
    let mut out = Vec::new();
    for slot in 0..=setup.launch_slots {
        for layer in 0..setup.layers.len() {
            for reversed in [false, true] {
                out.push(FlightOption {
                    reversed,
                    layer,
                    launch_slot: slot,
                });
            }
        }
    }
    out
}

/// Shifts a layer-0, launch-0 schedule to a layer and launch time.
fn place(base: &Schedule, layer: usize, altitude: f64, launch_t: f64) -> Schedule {
    let mut s = base.clone();
    s.layer = layer;
    s.altitude_m = altitude;
    s.launch_t = launch_t;
    for w in &mut s.waypoints {
        w.pos[2] = altitude;
        w.t += launch_t;
    }
    s
}

/// Schedules and deconflicts the tours of `vehicles` (`tours[i]` belongs to `vehicles[i]`).
pub fn schedule_fleet<R: Router + Sync>(
    setup: &FleetSetup<'_>,
    router: &R,
    vehicles: &[usize],
    tours: &[Vec<NodeId>],
) -> Result<FleetPlan, FleetError> {
    use rayon::prelude::*;
    let n = vehicles.len();
    // Both directions of every tour, timed once (in parallel); layers and launch slots only
    // shift altitude and time.
    let timed: Vec<Result<[Schedule; 2], FleetError>> = vehicles
        .par_iter()
        .zip(tours.par_iter())
        .map(|(&v, t)| {
            Ok([
                time_tour(setup, router, v, t, false)?,
                time_tour(setup, router, v, t, true)?,
            ])
        })
        .collect();
    let timed: Vec<[Schedule; 2]> = timed.into_iter().collect::<Result<_, _>>()?;
    let opts = vec![options(setup); n];
    let launch = |i: usize, slot: usize| (i + slot * n) as f64 * setup.launch_interval_s;
    let build = |i: usize, o: FlightOption| {
        let s = place(
            &timed[i][usize::from(o.reversed)],
            o.layer,
            setup.layers[o.layer],
            launch(i, o.launch_slot),
        );
        Ok(s.track())
    };
    let (_, mut dec) = deconflict::resolve(&opts, &setup.traffic, setup.separation, build)
        .map_err(FleetError::Deconfliction)?;
    let schedules: Vec<Schedule> = dec
        .resolutions
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let o = r.chosen;
            place(
                &timed[i][usize::from(o.reversed)],
                o.layer,
                setup.layers[o.layer],
                launch(i, o.launch_slot),
            )
        })
        .collect();
    // Report real vehicle ids.
    let real = |i: usize| vehicles.get(i).copied().unwrap_or(i);
    for r in &mut dec.resolutions {
        r.vehicle = real(r.vehicle);
        for c in &mut r.conflicts {
            remap(c, &real);
        }
    }
    for c in &mut dec.unresolved {
        remap(c, &real);
    }
    Ok(FleetPlan {
        vehicles: vehicles.to_vec(),
        schedules,
        deconfliction: dec,
    })
}

fn remap(c: &mut deconflict::Conflict, real: &impl Fn(usize) -> usize) {
    c.vehicle = real(c.vehicle);
    if let deconflict::Other::Vehicle { index } = &mut c.with {
        *index = real(*index);
    }
}

/// The contingency plans: for each vehicle, the survivors' re-allocated, timed, deconflicted
/// schedules.
pub fn contingencies<R: Router + Sync>(
    setup: &FleetSetup<'_>,
    router: &R,
    tours: &[Vec<NodeId>],
    improve_rounds: usize,
) -> Result<Vec<ContingencyPlan>, FleetError> {
    let m = tours.len();
    if m < 2 {
        return Ok(vec![]);
    }
    // One dense matrix over the base and the tours' stops (index 0 = the base), filled once in
    // parallel, so the re-allocations read costs by index.
    let mut stops: Vec<NodeId> = std::iter::once(setup.base)
        .chain(tours.iter().flatten().copied())
        .collect();
    stops[1..].sort_unstable();
    stops.dedup();
    let index: BTreeMap<NodeId, usize> = stops.iter().enumerate().map(|(i, &n)| (n, i)).collect();
    let k = stops.len();
    let data: Vec<f64> = (0..k * k)
        .into_par_iter()
        .map(|x| {
            let (a, b) = (x / k, x % k);
            if a == b {
                0.0
            } else {
                router.time(stops[a], stops[b])
            }
        })
        .collect();
    let cost = tours::Matrix::from_row_major(
        k,
        data.into_iter()
            .map(|v| if v.is_nan() { f64::INFINITY } else { v })
            .collect(),
    )
    .map_err(FleetError::ContingencyCosts)?;
    let tours_ix: Vec<Vec<usize>> = tours
        .iter()
        .map(|t| t.iter().map(|n| index[n]).collect())
        .collect();
    // The losses are independent: planned in parallel, collected in vehicle order.
    (0..m)
        .into_par_iter()
        .map(|lost| {
            let survivors = contingency::reallocate(0, &tours_ix, lost, &cost, improve_rounds);
            let vehicles: Vec<usize> = survivors.iter().map(|(k, _)| *k).collect();
            let new_tours: Vec<Vec<NodeId>> = survivors
                .into_iter()
                .map(|(_, t)| t.into_iter().map(|x| stops[x]).collect())
                .collect();
            let fleet = schedule_fleet(setup, router, &vehicles, &new_tours)?;
            Ok(ContingencyPlan { lost, fleet })
        })
        .collect()
}

/// Drops every contingency in which some survivor's route has more than `max_waypoints`
/// waypoints (the onboard capacity), for the whole fleet, with a note naming the loss, the
/// vehicle and the count. On that loss every survivor then flies on with its own deconflicted
/// schedule; storing the contingency for only some survivors would mix plans that were never
/// deconflicted against each other.
pub fn drop_oversized_contingencies(
    conts: Vec<ContingencyPlan>,
    max_waypoints: usize,
    notes: &mut Vec<String>,
) -> Vec<ContingencyPlan> {
    conts
        .into_iter()
        .filter(|c| {
            let too_long = c
                .fleet
                .schedules
                .iter()
                .find(|s| s.waypoints.len() > max_waypoints);
            if let Some(s) = too_long {
                notes.push(format!(
                    "contingency for the loss of vehicle {} not stored: vehicle {}'s route for it \
                     has {} waypoints, more than the onboard {max_waypoints} \
                     (sortie_core::config::MAX_WAYPOINTS); on that loss the others fly on with \
                     their own plans",
                    c.lost + 1,
                    s.vehicle + 1,
                    s.waypoints.len(),
                ));
            }
            too_long.is_none()
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::roadmap::{Edge, Node};

    /// A `w × h` grid roadmap with `step` spacing, clearance 10 m everywhere.
    pub(crate) fn grid(w: usize, h: usize, step: f64) -> Roadmap {
        let mut nodes = Vec::new();
        for j in 0..h {
            for i in 0..w {
                nodes.push(Node {
                    pos: [i as f64 * step, j as f64 * step],
                    clearance: 10.0,
                });
            }
        }
        let mut edges = Vec::new();
        let id = |i: usize, j: usize| (j * w + i) as NodeId;
        for j in 0..h {
            for i in 0..w {
                let mut add = |a: NodeId, b: NodeId| {
                    let (pa, pb) = (nodes[a as usize].pos, nodes[b as usize].pos);
                    edges.push(Edge {
                        a,
                        b,
                        polyline: vec![pa, pb],
                        length: step,
                        clearance: 10.0,
                    });
                };
                if i + 1 < w {
                    add(id(i, j), id(i + 1, j));
                }
                if j + 1 < h {
                    add(id(i, j), id(i, j + 1));
                }
            }
        }
        Roadmap::new(nodes, edges)
    }

    /// Plain Dijkstra by length with path recovery (test router).
    pub(crate) struct LengthRouter<'a>(pub &'a Roadmap);

    impl LengthRouter<'_> {
        fn search(&self, from: NodeId, to: NodeId) -> Option<(f64, RoadPath)> {
            use std::cmp::Reverse;
            use std::collections::BinaryHeap;
            let r = self.0;
            let n = r.nodes.len();
            let mut dist = vec![f64::INFINITY; n];
            let mut prev: Vec<Option<(NodeId, u32)>> = vec![None; n];
            let mut heap = BinaryHeap::new();
            dist[from as usize] = 0.0;
            heap.push(Reverse(((0.0f64).to_bits(), from)));
            while let Some(Reverse((bits, u))) = heap.pop() {
                let d = f64::from_bits(bits);
                if d > dist[u as usize] {
                    continue;
                }
                if u == to {
                    break;
                }
                for &(e, v) in &r.adjacency[u as usize] {
                    let nd = d + r.edges[e as usize].length;
                    if nd < dist[v as usize] {
                        dist[v as usize] = nd;
                        prev[v as usize] = Some((u, e));
                        heap.push(Reverse((nd.to_bits(), v)));
                    }
                }
            }
            if !dist[to as usize].is_finite() {
                return None;
            }
            let mut nodes = vec![to];
            let mut edges = vec![];
            let mut cur = to;
            while let Some((p, e)) = prev[cur as usize] {
                nodes.push(p);
                edges.push(e);
                cur = p;
                if cur == from {
                    break;
                }
            }
            nodes.reverse();
            edges.reverse();
            Some((dist[to as usize], RoadPath { nodes, edges }))
        }
    }

    impl Router for LengthRouter<'_> {
        fn path(&self, from: NodeId, to: NodeId) -> Option<RoadPath> {
            self.search(from, to).map(|x| x.1)
        }
        fn time(&self, from: NodeId, to: NodeId) -> f64 {
            self.search(from, to).map_or(f64::INFINITY, |x| x.0 / 8.0)
        }
    }

    pub(crate) fn setup<'a>(r: &'a Roadmap, p: &'a VehicleProfile, base: NodeId) -> FleetSetup<'a> {
        FleetSetup {
            roadmap: r,
            base,
            profile: p,
            timing_profile: timing_profile(p, 0.15, 0.2),
            wind: Wind::CALM,
            layers: deconflict::altitude_layers(25.0, 50.0, 30.0, 20.0),
            separation: Separation {
                horizontal_m: 15.5,
                vertical_m: 20.0,
            },
            launch_interval_s: 3.5,
            launch_slots: 2,
            simplify_tolerance_m: 0.5,
            half_width_extra_m: 7.75,
            traffic: vec![],
            uturn: UTURN_LOOPS,
        }
    }

    /// Quadrant tours on a 7 × 7 grid from the centre node.
    pub(crate) fn quadrant_tours() -> (Roadmap, NodeId, Vec<Vec<NodeId>>) {
        let r = grid(7, 7, 60.0);
        let base = (3 * 7 + 3) as NodeId;
        let mut tours = vec![Vec::new(); 4];
        for j in 0..7 {
            for i in 0..7 {
                let n = (j * 7 + i) as NodeId;
                if n == base {
                    continue;
                }
                let q = usize::from(i > 3 || (i == 3 && j > 3))
                    + 2 * usize::from(j > 3 || (j == 3 && i < 3));
                tours[q].push(n);
            }
        }
        (r, base, tours)
    }

    #[test]
    fn quadrant_fleet_is_deconflicted_and_every_target_visited_once() {
        let (r, base, tours) = quadrant_tours();
        let p = VehicleProfile::fixed_wing();
        let s = setup(&r, &p, base);
        let router = LengthRouter(&r);
        let fp = schedule_fleet(&s, &router, &[0, 1, 2, 3], &tours).unwrap();
        assert!(
            fp.deconfliction.unresolved.is_empty(),
            "{:?}",
            fp.deconfliction.unresolved
        );
        let tracks: Vec<_> = fp.schedules.iter().map(Schedule::track).collect();
        assert!(deconflict::all_conflicts(&tracks, &[], s.separation).is_empty());
        let mut seen: Vec<NodeId> = fp.schedules.iter().flat_map(|s| s.visits.clone()).collect();
        seen.sort_unstable();
        assert_eq!(seen.len(), 48);
        seen.dedup();
        assert_eq!(seen.len(), 48);
        for sc in &fp.schedules {
            // The route passes through each target it claims and starts and ends at the base.
            let nodes: Vec<NodeId> = sc.waypoints.iter().filter_map(|w| w.node).collect();
            assert!(sc.visits.iter().all(|v| nodes.contains(v)));
            assert_eq!(sc.waypoints.first().unwrap().node, Some(base));
            assert_eq!(sc.waypoints.last().unwrap().node, Some(base));
            assert!(sc.waypoints.windows(2).all(|w| w[1].t > w[0].t));
        }
        // Launches are staggered.
        assert!(fp.schedules[1].launch_t > fp.schedules[0].launch_t);
    }

    #[test]
    fn contingencies_cover_every_loss_and_are_deconflicted() {
        let (r, base, tours) = quadrant_tours();
        let p = VehicleProfile::fixed_wing();
        let s = setup(&r, &p, base);
        let router = LengthRouter(&r);
        let cs = contingencies(&s, &router, &tours, 200).unwrap();
        assert_eq!(cs.len(), 4);
        for c in &cs {
            assert!(!c.fleet.vehicles.contains(&c.lost));
            let mut seen: Vec<NodeId> = c
                .fleet
                .schedules
                .iter()
                .flat_map(|s| s.visits.clone())
                .collect();
            seen.sort_unstable();
            seen.dedup();
            assert_eq!(seen.len(), 48, "loss of {}", c.lost);
            assert!(c.fleet.deconfliction.unresolved.is_empty());
        }
    }

    #[test]
    fn contingencies_over_the_onboard_capacity_are_dropped_with_a_note() {
        let (r, base, tours) = quadrant_tours();
        let p = VehicleProfile::fixed_wing();
        let s = setup(&r, &p, base);
        let cs = contingencies(&s, &LengthRouter(&r), &tours, 200).unwrap();
        let longest = |c: &ContingencyPlan| {
            c.fleet
                .schedules
                .iter()
                .map(|s| s.waypoints.len())
                .max()
                .unwrap()
        };
        let mut sizes: Vec<usize> = cs.iter().map(longest).collect();
        sizes.sort_unstable();
        // A capacity between the smallest and the largest contingency keeps exactly those that fit.
        let cap = sizes[0];
        let fit = cs.iter().filter(|c| longest(c) <= cap).count();
        let mut notes = Vec::new();
        let kept = drop_oversized_contingencies(cs.clone(), cap, &mut notes);
        assert_eq!(kept.len(), fit);
        assert_eq!(notes.len(), cs.len() - fit);
        assert!(kept.iter().all(|c| longest(c) <= cap));
        for n in &notes {
            assert!(
                n.contains("not stored") && n.contains(&format!("onboard {cap}")),
                "{n}"
            );
        }
        // A roomy capacity keeps every one and says nothing.
        let mut none = Vec::new();
        assert_eq!(
            drop_oversized_contingencies(cs, usize::MAX, &mut none).len(),
            4
        );
        assert!(none.is_empty());
    }
}
