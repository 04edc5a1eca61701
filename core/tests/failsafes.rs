//! Every failsafe path of the state machine, flown with the Eq. (4) vehicle (deterministic, no
//! noise), asserting the state sequence and the logged events.
mod common;

use sortie_core::events::EventKind;
use sortie_core::mission::{FailsafeAction, Mission};
use sortie_core::tracker::Eq4Vehicle;
use sortie_core::{Autopilot, Command, FlightState, MarginLevel, NeighbourReport, StepInput, Vec3};

use FlightState::*;

/// The failsafe mission: the rich square mission with the neighbours' schedules moved far away
/// (so only the scenario's reports matter), node 2 too tight for a U-turn, and one contingency
/// (for the loss of vehicle 2).
fn scenario_mission(on_breach: FailsafeAction) -> Mission {
    let mut m = common::rich_mission();
    for p in m.neighbour_points.iter_mut() {
        p.pos[0] += 1000.0;
    }
    m.roadmap.nodes[2].clearance = 6.0;
    m.failsafe.on_breach = on_breach;
    m.failsafe.separation = 10.0;
    m.failsafe.horizon = 8.0;
    m
}

/// A neighbour on a straight line: (id, position at t0, velocity, t0, t1 of reports).
type Straight = (u8, [f32; 3], [f32; 3], f32, f32);

/// What the scenario does to the world at each step.
#[derive(Default)]
struct World {
    /// (time, displacement) applied to the vehicle once.
    kick: Option<(f32, [f32; 3])>,
    /// Position updates are missing in this time window.
    silent: Option<(f32, f32)>,
    /// Commands at given times.
    commands: Vec<(f32, Command)>,
    /// A neighbour flying a straight line: (id, position at t0, velocity, t0, t1 of reports).
    neighbour: Option<Straight>,
}

struct Run {
    states: Vec<FlightState>,
    events: Vec<EventKind>,
    track: Vec<(f32, [f32; 3])>,
    max_margin: MarginLevel,
    min_neighbour_distance: f32,
    done_at: Option<f32>,
    ap: Autopilot,
}

fn fly(
    m: &Mission,
    contingencies: &[sortie_core::mission::Contingency],
    world: &World,
    t_max: f32,
) -> Run {
    let blob = common::encode(m, contingencies);
    let mut ap = Autopilot::from_blob(&blob);
    let mut veh = Eq4Vehicle::new(m.route[0].pos, &m.profile);
    let mut run = Run {
        states: vec![ap.state()],
        events: Vec::new(),
        track: Vec::new(),
        max_margin: MarginLevel::Normal,
        min_neighbour_distance: f32::INFINITY,
        done_at: None,
        ap: Autopilot::from_blob(&blob),
    };
    let period = m.profile.period;
    let mut kicked = false;
    let steps = (t_max / period) as usize;
    for k in 0..steps {
        let t = k as f32 * period;
        if let Some((tk, d)) = world.kick
            && !kicked
            && t >= tk
        {
            kicked = true;
            for (x, dx) in veh.x.iter_mut().zip(d) {
                *x += dx;
            }
        }
        let command = world
            .commands
            .iter()
            .find(|(tc, _)| (t - tc).abs() < period * 0.5)
            .map(|c| c.1);
        let mut reports = Vec::new();
        if let Some((id, p0, v, t0, t1)) = world.neighbour {
            let p = [
                p0[0] + v[0] * (t - t0),
                p0[1] + v[1] * (t - t0),
                p0[2] + v[2] * (t - t0),
            ];
            if t >= t0 && t <= t1 {
                reports.push(NeighbourReport {
                    vehicle: id,
                    pos: p.into(),
                    vel: v.into(),
                    t,
                });
                let d = ((p[0] - veh.x[0]).powi(2)
                    + (p[1] - veh.x[1]).powi(2)
                    + (p[2] - veh.x[2]).powi(2))
                .sqrt();
                run.min_neighbour_distance = run.min_neighbour_distance.min(d);
            }
        }
        let fresh = !world.silent.is_some_and(|(a, b)| t >= a && t < b);
        let input = StepInput {
            t,
            position: veh.x,
            velocity: veh.v,
            fresh,
            command,
            neighbours: &reports,
            blob: &blob,
        };
        let out = ap.step(&input);
        if run.states.last() != Some(&out.state) {
            run.states.push(out.state);
        }
        if out.state == Done && run.done_at.is_none() {
            run.done_at = Some(t);
        }
        run.max_margin = run.max_margin.max(out.alarms.margin);
        veh.step(&out.velocity_setpoint);
        run.track.push((t, veh.x.into()));
    }
    run.events = ap.events().map(|e| e.kind).collect();
    run.ap = ap;
    run
}

fn has(events: &[EventKind], f: impl Fn(&EventKind) -> bool) -> bool {
    events.iter().any(f)
}

fn final_pos(run: &Run) -> [f32; 3] {
    run.track.last().unwrap().1
}

fn near(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt() <= tol
}

#[test]
fn nominal_flight_raises_no_alarm() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let run = fly(&m, &[], &World::default(), 30.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert_eq!(run.max_margin, MarginLevel::Normal);
    assert!(near(final_pos(&run), [0.0, 0.0, 30.0], 2.0));
}

/// A 5 m sideways jump on leg 1 (x = 50 line) at t = 9 s: the estimate is 5 m off the
/// centreline, beyond the 7.75 − 4 = 3.75 m allowance.
fn kick() -> World {
    World {
        kick: Some((9.0, [-5.0, 0.0, 0.0])),
        ..Default::default()
    }
}

#[test]
fn breach_holds_on_the_centreline_then_resumes_retimed() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let mut w = kick();
    w.commands.push((20.0, Command::Resume));
    let run = fly(&m, &[], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Hold, Follow, Done]);
    assert_eq!(run.max_margin, MarginLevel::Breach);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::Margin {
            level: MarginLevel::Breach,
            ..
        }
    )));
    // While holding, the fixed-wing circles a point of leg 1's centreline (x = 50) at vmin on
    // a circle of radius 1.25·vmin²/amax = 3.125 m.
    let lap = 2.0 * std::f32::consts::PI * 3.125 / 5.0;
    let held: Vec<[f32; 3]> = run
        .track
        .iter()
        .filter(|(t, _)| (14.0..14.0 + lap).contains(t))
        .map(|s| s.1)
        .collect();
    let cx = held.iter().map(|p| p[0]).sum::<f32>() / held.len() as f32;
    let cy = held.iter().map(|p| p[1]).sum::<f32>() / held.len() as f32;
    assert!((cx - 50.0).abs() < 0.3, "circle centre x {cx}");
    for p in &held {
        let r = ((p[0] - cx).powi(2) + (p[1] - cy).powi(2)).sqrt();
        assert!((2.5..4.0).contains(&r), "radius {r} at {p:?}");
    }
    // Re-timed: the route ends ~11 s (the hold) after its planned end (26 s).
    let done = run.done_at.unwrap();
    assert!(done > 26.0 + 10.0 && done < 26.0 + 12.5, "done at {done}");
}

#[test]
fn breach_climbs_to_the_fallback_layer() {
    let m = scenario_mission(FailsafeAction::ClimbToFallback);
    let run = fly(&m, &[], &kick(), 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Fallback, Done]);
    assert!(has(
        &run.events,
        |e| matches!(e, EventKind::Layer { altitude } if *altitude == 40.0)
    ));
    assert!((final_pos(&run)[2] - 40.0).abs() < 0.1);
}

#[test]
fn breach_returns_to_base_along_the_roadmap_with_the_turn_constraint() {
    let m = scenario_mission(FailsafeAction::ReturnToBase);
    let run = fly(&m, &[], &kick(), 60.0);
    assert_eq!(run.states, [PreFlight, Follow, Return, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::ReturnPlanned { nodes: 4, .. }
    )));
    // Path 2 → 3 → 0 → 4: node 2 is too tight for the U-turn back via node 1.
    let route: Vec<[f32; 2]> = run
        .ap
        .mission()
        .route
        .iter()
        .map(|w| [w.pos[0], w.pos[1]])
        .collect();
    assert_eq!(
        route[1..],
        [[50.0, 50.0], [0.0, 50.0], [0.0, 0.0], [-20.0, 0.0]]
    );
    assert!(near(final_pos(&run), [-20.0, 0.0, 30.0], 2.5));
    // After the breach (t = 9 s) the vehicle goes on to (50, 50), then via (0, 50) home, and
    // never turns back to (50, 0).
    let after: Vec<[f32; 3]> = run
        .track
        .iter()
        .filter(|(t, _)| *t > 9.5)
        .map(|s| s.1)
        .collect();
    assert!(after.iter().any(|x| near(*x, [0.0, 50.0, 30.0], 3.0)));
    assert!(!after.iter().any(|x| near(*x, [50.0, 0.0, 30.0], 10.0)));
}

#[test]
fn neighbour_conflict_switches_layer_and_back() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    // Vehicle 0 flies head-on down leg 1 (x = 50) at 30 m, reported from t = 7 to 20 s; the
    // two meet at t ≈ 14.6 s, about 7 s after the conflict is first predicted (horizon 8 s).
    let w = World {
        neighbour: Some((0, [50.0, 120.0, 30.0], [0.0, -8.0, 0.0], 7.0, 20.0)),
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Fallback, Follow, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::ConflictPredicted { vehicle: 0, .. }
    )));
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::ConflictCleared
    )));
    assert!(has(
        &run.events,
        |e| matches!(e, EventKind::Layer { altitude } if *altitude == 40.0)
    ));
    assert!(
        run.min_neighbour_distance >= 9.0,
        "separation lost: {}",
        run.min_neighbour_distance
    );
    assert!(
        (final_pos(&run)[2] - 30.0).abs() < 0.1,
        "back on the nominal layer"
    );
}

#[test]
fn neighbour_schedule_predicts_conflict_without_reports() {
    let mut m = scenario_mission(FailsafeAction::HoldOnCentreline);
    // Vehicle 2's schedule crosses leg 1 head-on at 30 m between t = 8 and 14 s.
    let s = m.neighbours[1];
    let pts = &mut m.neighbour_points[usize::from(s.start)..usize::from(s.start + s.len)];
    for (p, (y, t)) in pts
        .iter_mut()
        .zip([(80.0, 7.0), (32.0, 13.0), (-16.0, 19.0)])
    {
        p.pos = [50.0, y, 30.0].into();
        p.t = t;
    }
    let run = fly(&m, &[], &World::default(), 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Fallback, Follow, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::ConflictPredicted { vehicle: 2, .. }
    )));
}

#[test]
fn lost_vehicle_switches_to_its_contingency_retimed_from_now() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        commands: vec![(10.0, Command::VehicleLost(2))],
        ..Default::default()
    };
    let run = fly(&m, &[common::contingency_for(2)], &w, 50.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::Contingency {
            lost: 2,
            waypoints: 6
        }
    )));
    let r = &run.ap.mission().route;
    // Starts where the vehicle was at t = 10 s, finishes leg 1, and flies the contingency
    // circuit rotated to start there, at (50, 50), re-timed from now.
    assert!((r[0].t - 10.0).abs() < 1e-4 && (r[0].pos[0] - 50.0).abs() < 0.5);
    assert_eq!([r[1].pos[0], r[1].pos[1]], [50.0, 50.0]);
    assert_eq!([r[2].pos[0], r[2].pos[1]], [0.0, 50.0]);
    assert_eq!([r[5].pos[0], r[5].pos[1]], [50.0, 50.0]);
    let d = 50.0 - r[0].pos[1];
    assert!(
        (r[1].t - (10.0 + d / 7.0)).abs() < 1e-3,
        "cruise 7 m/s: {}",
        r[1].t
    );
    assert!(
        (r[2].t - r[1].t - 50.0 / 8.0).abs() < 1e-3,
        "contingency timing kept"
    );
    assert!(near(final_pos(&run), [50.0, 50.0, 30.0], 2.0));
    assert_eq!(run.ap.lost_vehicles(), 1 << 2);
}

#[test]
fn contingency_transit_follows_the_roadmap() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    // An open contingency route for the loss of vehicle 0: from (0, 0) home to (-20, 0). From
    // the end of leg 1, (50, 50), heading north, the direct roadmap edge 2 → 1 is a U-turn that
    // node 2 is too tight for, so the transit goes 2 → 3 → 0 (a straight transit would cut the
    // diagonal).
    let mut route = heapless::Vec::new();
    for (k, p) in [[0.0, 0.0], [-20.0, 0.0]].iter().enumerate() {
        let t = [0.0, 2.5][k];
        route
            .push(sortie_core::mission::Waypoint {
                pos: [p[0], p[1], 30.0].into(),
                t,
                speed: 8.0,
                half_width: 7.0,
            })
            .unwrap();
    }
    let c = sortie_core::mission::Contingency { lost: 0, route };
    let w = World {
        commands: vec![(10.0, Command::VehicleLost(0))],
        ..Default::default()
    };
    let run = fly(&m, &[c], &w, 50.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    let r: Vec<[f32; 2]> = run
        .ap
        .mission()
        .route
        .iter()
        .map(|w| [w.pos[0], w.pos[1]])
        .collect();
    assert_eq!(
        r[1..],
        [[50.0, 50.0], [0.0, 50.0], [0.0, 0.0], [-20.0, 0.0]]
    );
    assert!(near(final_pos(&run), [-20.0, 0.0, 30.0], 2.0));
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::Contingency {
            lost: 0,
            waypoints: 5
        }
    )));
}

#[test]
fn lost_vehicle_without_contingency_keeps_the_route_and_says_so() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        commands: vec![(10.0, Command::VehicleLost(0))],
        ..Default::default()
    };
    let run = fly(&m, &[common::contingency_for(2)], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::ContingencyMissing { lost: 0 }
    )));
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::CommandRejected
    )));
    assert!(near(final_pos(&run), [0.0, 0.0, 30.0], 2.0));
}

#[test]
fn lost_link_returns_to_base_by_dead_reckoning() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        silent: Some((10.0, 30.0)),
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 60.0);
    assert_eq!(run.states, [PreFlight, Follow, Return, Done]);
    let lost = run
        .events
        .iter()
        .position(|e| matches!(e, EventKind::LinkLost))
        .unwrap();
    let planned = run
        .events
        .iter()
        .position(|e| matches!(e, EventKind::ReturnPlanned { .. }))
        .unwrap();
    assert!(lost < planned);
    assert!(has(&run.events, |e| matches!(e, EventKind::LinkRestored)));
    assert!(near(final_pos(&run), [-20.0, 0.0, 30.0], 2.5));
}

#[test]
fn launch_reversal_before_start_flies_the_circuit_backwards() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        commands: vec![(0.5, Command::ReverseLaunch), (5.0, Command::ReverseLaunch)],
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert!(has(&run.events, |e| matches!(e, EventKind::LaunchReversed)));
    // The second reversal (in flight) is refused.
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::CommandRejected
    )));
    // First corner reached is (0, 50), not (50, 0).
    let first = run
        .track
        .iter()
        .find(|(_, x)| near(*x, [0.0, 50.0, 30.0], 2.0) || near(*x, [50.0, 0.0, 30.0], 2.0))
        .unwrap();
    assert!(near(first.1, [0.0, 50.0, 30.0], 2.0));
    let r = &run.ap.mission().route;
    assert_eq!(r[0].t, 1.0);
    assert!((r[4].t - m.route[4].t).abs() < 1e-4);
}

#[test]
fn blob_launch_direction_reversed_is_honoured() {
    let mut m = scenario_mission(FailsafeAction::HoldOnCentreline);
    m.launch = sortie_core::mission::LaunchDirection::Reversed;
    let run = fly(&m, &[], &World::default(), 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert_eq!(
        [
            run.ap.mission().route[1].pos[0],
            run.ap.mission().route[1].pos[1]
        ],
        [0.0, 50.0]
    );
}

#[test]
fn rejected_blob_never_flies() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let mut blob = common::encode(&m, &[]);
    let last = blob.len() - 1;
    blob[last] ^= 0x01;
    let mut ap = Autopilot::from_blob(&blob);
    assert!(matches!(
        ap.rejection(),
        Some(sortie_core::DecodeError::BadCrc { .. })
    ));
    for k in 0..3000 {
        let out = ap.step(&StepInput::new(
            k as f32 * 0.01,
            Vec3::new(0.0, 0.0, 30.0),
            Vec3::zeros(),
        ));
        assert_eq!(out.state, Rejected);
        assert_eq!(out.velocity_setpoint, Vec3::zeros());
        assert!(out.alarms.blob_rejected);
    }
}

/// A straight 200 m route at 30 m, flown east (`east`) or west at 8 m/s from t = 1 s.
fn line_mission(id: u8, east: bool) -> Mission {
    let mut m = common::square_mission();
    m.vehicle_id = id;
    m.fleet_size = 2;
    m.layers.layers[1] = 45.0;
    m.failsafe.separation = 10.0;
    m.failsafe.horizon = 8.0;
    m.route.clear();
    let (a, b) = if east { (0.0, 200.0) } else { (200.0, 0.0) };
    for (k, x) in [a, b].iter().enumerate() {
        m.route
            .push(sortie_core::mission::Waypoint {
                pos: [*x, 0.0, 30.0].into(),
                t: 1.0 + 25.0 * k as f32,
                speed: 8.0,
                half_width: 7.75,
            })
            .unwrap();
    }
    m
}

#[test]
fn two_cores_head_on_only_the_higher_id_changes_layer() {
    let ms = [line_mission(0, true), line_mission(1, false)];
    let blobs: Vec<Vec<u8>> = ms.iter().map(|m| common::encode(m, &[])).collect();
    let mut aps: Vec<Autopilot> = blobs.iter().map(|b| Autopilot::from_blob(b)).collect();
    let mut vs: Vec<Eq4Vehicle> = ms
        .iter()
        .map(|m| Eq4Vehicle::new(m.route[0].pos, &m.profile))
        .collect();
    let mut states: Vec<Vec<FlightState>> = vec![vec![PreFlight]; 2];
    let mut min_d = f32::INFINITY;
    for k in 0..3000 {
        let t = k as f32 * 0.01;
        let reports: Vec<NeighbourReport> = (0..2)
            .map(|i| NeighbourReport {
                vehicle: i as u8,
                pos: vs[i].x,
                vel: vs[i].v,
                t,
            })
            .collect();
        for i in 0..2 {
            let mut input = StepInput::new(t, vs[i].x, vs[i].v);
            let others = [reports[1 - i]];
            input.neighbours = &others;
            let out = aps[i].step(&input);
            if states[i].last() != Some(&out.state) {
                states[i].push(out.state);
            }
            vs[i].step(&out.velocity_setpoint);
        }
        let d = ((vs[0].x[0] - vs[1].x[0]).powi(2)
            + (vs[0].x[1] - vs[1].x[1]).powi(2)
            + (vs[0].x[2] - vs[1].x[2]).powi(2))
        .sqrt();
        min_d = min_d.min(d);
    }
    let ev: Vec<_> = aps[1].events().map(|e| (e.t, e.kind)).collect();
    assert_eq!(states[0], [PreFlight, Follow, Done]);
    assert_eq!(
        states[1],
        [PreFlight, Follow, Fallback, Follow, Done],
        "{ev:?}"
    );
    assert!(min_d >= 10.0, "separation {min_d}");
}
