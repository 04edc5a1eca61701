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
    /// The GPS fault in the time window `[t0, t1)`.
    fault: Option<(f32, f32, Fault)>,
    /// A report with vehicle id 255 at the vehicle's own position, every step.
    rogue_neighbour: bool,
    /// The mission clock given to the core is off by `shift` in `[t0, t1)`: (t0, t1, shift).
    clock_shift: Option<(f32, f32, f32)>,
    /// From this time on, the blob handed to the core is this one.
    blob_from: Option<(f32, Vec<u8>)>,
}

/// What a faulty receiver reports.
#[derive(Clone, Copy)]
enum Fault {
    /// Position and velocity NaN.
    Nan,
    /// The true position shifted by this offset.
    Offset([f32; 3]),
}

struct Run {
    states: Vec<FlightState>,
    events: Vec<EventKind>,
    track: Vec<(f32, [f32; 3])>,
    max_margin: MarginLevel,
    min_neighbour_distance: f32,
    done_at: Option<f32>,
    ap: Autopilot,
    /// Largest distance of the true vehicle from the square's outline, m.
    max_off_route: f32,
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
        max_off_route: 0.0,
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
        if world.rogue_neighbour {
            reports.push(NeighbourReport {
                vehicle: 255,
                pos: veh.x,
                vel: veh.v,
                t,
            });
        }
        let fresh = !world.silent.is_some_and(|(a, b)| t >= a && t < b);
        let (mut position, mut velocity) = (veh.x, veh.v);
        match world.fault {
            Some((a, b, Fault::Nan)) if t >= a && t < b => {
                position = Vec3::repeat(f32::NAN);
                velocity = Vec3::repeat(f32::NAN);
            }
            Some((a, b, Fault::Offset(d))) if t >= a && t < b => position += Vec3::from(d),
            _ => {}
        }
        let blob_now = match &world.blob_from {
            Some((tb, b)) if t >= *tb => b.as_slice(),
            _ => blob.as_slice(),
        };
        let t_core = match world.clock_shift {
            Some((a, b, shift)) if t >= a && t < b => t + shift,
            _ => t,
        };
        let input = StepInput {
            t: t_core,
            position,
            velocity,
            fresh,
            command,
            neighbours: &reports,
            blob: blob_now,
        };
        let out = ap.step(&input);
        if run.states.last() != Some(&out.state) {
            run.states.push(out.state);
        }
        if out.state == Done && run.done_at.is_none() {
            run.done_at = Some(t);
        }
        // Counted while flying: at `Done` the vehicle lands (as in the simulator), while this
        // loop goes on stepping a point mass that a fixed-wing's commands now circle.
        if out.state != Done {
            run.max_margin = run.max_margin.max(out.alarms.margin);
        }
        assert!(
            out.velocity_setpoint.iter().all(|c| c.is_finite())
                && out.velocity_setpoint.norm() <= m.profile.vmax + 1e-3,
            "setpoint {:?} at t = {t}",
            out.velocity_setpoint
        );
        // Drained every step, as the firmware does for its STATUSTEXT: the core's log is a ring
        // of the latest events, and a long hold fills it.
        while let Some(e) = ap.pop_event() {
            run.events.push(e.kind);
        }
        veh.step(&out.velocity_setpoint);
        run.track.push((t, veh.x.into()));
        run.max_off_route = run.max_off_route.max(off_square(veh.x.into()));
    }
    run.ap = ap;
    run
}

/// Distance of `p` (horizontally) from the outline of the 50 m square or the base leg.
fn off_square(p: [f32; 3]) -> f32 {
    let seg = |a: [f32; 2], b: [f32; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let s = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        ((p[0] - a[0] - s * dx).powi(2) + (p[1] - a[1] - s * dy).powi(2)).sqrt()
    };
    [
        ([0.0, 0.0], [50.0, 0.0]),
        ([50.0, 0.0], [50.0, 50.0]),
        ([50.0, 50.0], [0.0, 50.0]),
        ([0.0, 50.0], [0.0, 0.0]),
        ([0.0, 0.0], [-20.0, 0.0]),
    ]
    .iter()
    .map(|&(a, b)| seg(a, b))
    .fold(f32::INFINITY, f32::min)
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

/// An operator's hold on leg 1 (x = 50 line) at t = 9 s, resumed at 24 s.
#[test]
fn hold_circles_the_centreline_then_resumes_retimed() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        commands: vec![(9.0, Command::Hold), (24.0, Command::Resume)],
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 50.0);
    assert_eq!(run.states, [PreFlight, Follow, Hold, Follow, Done]);
    // The circle (3.125 m) fits the corridor's 3.75 m allowance: no warning.
    assert!(
        run.max_margin < MarginLevel::Warning,
        "{:?}",
        run.max_margin
    );
    // While holding, the fixed-wing circles a point of leg 1's centreline (x = 50) at vmin on
    // a circle of radius 1.25·vmin²/amax = 3.125 m (the vehicle, lagging by τv, flies inside
    // it).
    let lap = 2.0 * std::f32::consts::PI * 3.125 / 5.0;
    let held: Vec<[f32; 3]> = run
        .track
        .iter()
        .filter(|(t, _)| (14.0..14.0 + lap).contains(t))
        .map(|s| s.1)
        .collect();
    let cx = held.iter().map(|p| p[0]).sum::<f32>() / held.len() as f32;
    let cy = held.iter().map(|p| p[1]).sum::<f32>() / held.len() as f32;
    assert!((cx - 50.0).abs() < 0.5, "circle centre x {cx}");
    for p in &held {
        let r = ((p[0] - cx).powi(2) + (p[1] - cy).powi(2)).sqrt();
        assert!((1.8..3.5).contains(&r), "radius {r} at {p:?}");
    }
    // Still on the same circle laps later: the orbit does not drift off its centre (the
    // centre of each lap, one every half lap until the resume, stays within 0.5 m of the
    // centreline and within 1 m of the others).
    let centres: Vec<(f32, f32)> = (0..7)
        .map(|k| {
            let t0 = 9.5 + k as f32 * lap / 2.0;
            let lap_track: Vec<[f32; 3]> = run
                .track
                .iter()
                .filter(|(t, _)| (t0..t0 + lap).contains(t))
                .map(|s| s.1)
                .collect();
            let n = lap_track.len() as f32;
            (
                lap_track.iter().map(|p| p[0]).sum::<f32>() / n,
                lap_track.iter().map(|p| p[1]).sum::<f32>() / n,
            )
        })
        .collect();
    for &(x, y) in &centres {
        assert!((x - 50.0).abs() < 0.5, "lap centres {centres:?}");
        for &(x2, y2) in &centres {
            assert!((x - x2).hypot(y - y2) < 1.0, "lap centres {centres:?}");
        }
    }
    // Resumed once flying along the leg (within a lap of the command), and re-timed: the
    // route ends the hold's length (15 s, and up to a lap more) after its planned end (26 s).
    let done = run.done_at.unwrap();
    assert!(
        done > 26.0 + 14.5 && done < 26.0 + 15.0 + lap,
        "done at {done}"
    );
}

/// A 5 m sideways jump on leg 1 beyond the corridor's allowance: the breach holds, and the
/// hold ends by itself once the vehicle has been back inside for `BREACH_RESUME_S`.
#[test]
fn breach_holds_on_the_centreline_then_resumes_retimed() {
    // Corridors 3 m wider than the scenario's: a 6.75 m tracking allowance, over twice the
    // hold circle's 3.125 m radius, so the circle fits; an 8 m kick breaches it.
    let mut m = scenario_mission(FailsafeAction::HoldOnCentreline);
    for w in m.route.iter_mut() {
        w.half_width += 3.0;
    }
    let world = World {
        kick: Some((9.0, [-8.0, 0.0, 0.0])),
        ..Default::default()
    };
    let run = fly(&m, &[], &world, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Hold, Follow, Done]);
    assert!(!has(&run.events, |e| matches!(
        e,
        EventKind::BreachFlyOn { .. }
    )));
    assert_eq!(run.max_margin, MarginLevel::Breach);
    let held = run
        .events
        .iter()
        .find_map(|e| match e {
            EventKind::BreachResume { held } => Some(*held),
            _ => None,
        })
        .expect("the breach hold ends by itself");
    assert!(
        held >= sortie_core::autopilot::BREACH_RESUME_S,
        "held {held}"
    );
    // During the hold the vehicle stays within the circle's radius (plus the jump it is
    // recovering from) of leg 1's centreline.
    let hold_x: Vec<f32> = run
        .track
        .iter()
        .filter(|(t, _)| (9.6..9.0 + held).contains(t))
        .map(|s| s.1[0])
        .collect();
    assert!(!hold_x.is_empty());
    assert!(hold_x.iter().all(|x| (x - 50.0).abs() < 8.5), "{hold_x:?}");
    // Re-timed: the route ends at least the hold's length after its planned end (26 s), and
    // at most a lap of the hold circle (waiting to face along the leg) later.
    let lap = 2.0 * std::f32::consts::PI * 3.125 / 5.0;
    let done = run.done_at.unwrap();
    assert!(
        done > 26.0 + held - 0.5 && done < 26.0 + held + lap + 1.0,
        "done at {done}, held {held}"
    );
}

/// In the scenario's corridors (tracking allowance 7.75 − 4 = 3.75 m) the fixed-wing's hold
/// circle (3.125 m) does not fit: after the kick's breach it flies on along the route, on time,
/// and the breach ends once it is back inside.
#[test]
fn breach_where_the_hold_circle_does_not_fit_flies_on() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let run = fly(&m, &[], &kick(), 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert_eq!(run.max_margin, MarginLevel::Breach);
    let fly_on = run
        .events
        .iter()
        .find_map(|e| match e {
            EventKind::BreachFlyOn { radius, allowance } => Some((*radius, *allowance)),
            _ => None,
        })
        .expect("the breach is flown on");
    assert!(
        (fly_on.0 - 3.125).abs() < 1e-4 && (fly_on.1 - 3.75).abs() < 1e-4,
        "{fly_on:?}"
    );
    let held = run
        .events
        .iter()
        .find_map(|e| match e {
            EventKind::BreachResume { held } => Some(*held),
            _ => None,
        })
        .expect("the breach ends by itself");
    assert!(
        held >= sortie_core::autopilot::BREACH_RESUME_S,
        "held {held}"
    );
    // Not re-timed: the route ends when planned (26 s), give or take the arrival.
    let done = run.done_at.unwrap();
    assert!((done - 26.0).abs() < 1.0, "done at {done}");
    // Flying the centreline brings it straight back: within the kick of leg 1 after it.
    let after: Vec<f32> = run
        .track
        .iter()
        .filter(|(t, _)| (9.1..12.0).contains(t))
        .map(|s| s.1[0])
        .collect();
    assert!(after.iter().all(|x| (x - 50.0).abs() < 5.5), "{after:?}");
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

/// Two cores flying `line_mission` head on with the prediction horizon `horizon`: each one's
/// states, and the closest they came.
fn head_on(horizon: f32) -> ([Vec<FlightState>; 2], f32, Vec<(f32, EventKind)>) {
    let ms = [line_mission(0, true), line_mission(1, false)].map(|mut m| {
        m.failsafe.horizon = horizon;
        m
    });
    let blobs: Vec<Vec<u8>> = ms.iter().map(|m| common::encode(m, &[])).collect();
    let mut aps: Vec<Autopilot> = blobs.iter().map(|b| Autopilot::from_blob(b)).collect();
    let mut vs: Vec<Eq4Vehicle> = ms
        .iter()
        .map(|m| Eq4Vehicle::new(m.route[0].pos, &m.profile))
        .collect();
    let mut states: [Vec<FlightState>; 2] = [vec![PreFlight], vec![PreFlight]];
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
    let ev = aps[1].events().map(|e| (e.t, e.kind)).collect();
    (states, min_d, ev)
}

#[test]
fn two_cores_head_on_only_the_higher_id_changes_layer() {
    let ([s0, s1], min_d, ev) = head_on(8.0);
    assert_eq!(s0, [PreFlight, Follow, Done]);
    assert_eq!(s1, [PreFlight, Follow, Fallback, Follow, Done], "{ev:?}");
    assert!(min_d >= 10.0, "separation {min_d}");
}

/// With a 1 s horizon (the planner's default) the conflict is first seen inside half the
/// horizon, where the lower id would yield too; it sees the other already climbing and keeps
/// its layer, so the two do not meet again at the fallback layer.
#[test]
fn two_cores_with_a_short_horizon_do_not_both_change_layer() {
    let ([s0, s1], _, ev) = head_on(1.0);
    assert_eq!(s0, [PreFlight, Follow, Done]);
    assert_eq!(s1, [PreFlight, Follow, Fallback, Follow, Done], "{ev:?}");
}

/// docs/method.md, Onboard estimate: until the first fix is accepted the core neither trusts
/// nor flies on what the receiver says; the launch waits for a steady run of good fixes and
/// the route is re-timed from the launch.
#[test]
fn nan_fixes_before_the_first_valid_fix_delay_the_launch_then_the_mission_completes() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        fault: Some((0.0, 3.0, Fault::Nan)),
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 45.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::FixRejected { distance } if distance.is_infinite()
    )));
    assert!(
        run.ap.fixes_rejected() as f32 >= 2.9 / m.profile.period,
        "{}",
        run.ap.fixes_rejected()
    );
    // Launch at 3 s + PREFLIGHT_STEADY_S instead of 1 s: the 25 s circuit ends 3 s late.
    let done = run.done_at.unwrap();
    assert!((28.5..30.5).contains(&done), "done at {done}");
    assert!(near(final_pos(&run), [0.0, 0.0, 30.0], 2.0));
    assert!(run.max_off_route < 2.0, "off route {}", run.max_off_route);
}

/// A receiver that starts reporting 1 km east at t = 9 s and never recovers: every fix is
/// rejected, the vehicle dead-reckons, and the lost-link failsafe takes it home.
#[test]
fn persistent_one_km_offset_is_rejected_and_the_lost_link_failsafe_returns_home() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        fault: Some((9.0, f32::INFINITY, Fault::Offset([1000.0, 0.0, 0.0]))),
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 70.0);
    assert_eq!(run.states, [PreFlight, Follow, Return, Done]);
    let rejected = run
        .events
        .iter()
        .position(|e| matches!(e, EventKind::FixRejected { distance } if *distance > 900.0))
        .expect("the jump is rejected");
    let lost = run
        .events
        .iter()
        .position(|e| matches!(e, EventKind::LinkLost))
        .expect("no accepted fix for the timeout is a lost link");
    assert!(rejected < lost);
    assert!(near(final_pos(&run), [-20.0, 0.0, 30.0], 2.5));
    assert!(run.max_off_route < 3.0, "off route {}", run.max_off_route);
}

/// A half-second glitch of 1 km: rejected, flown through on dead reckoning, mission complete.
#[test]
fn transient_one_km_jump_is_flown_through() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        fault: Some((9.0, 9.5, Fault::Offset([0.0, 1000.0, 0.0]))),
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::FixRejected { .. }
    )));
    assert!(!has(&run.events, |e| matches!(e, EventKind::LinkLost)));
    // Every fix of the glitch, 0.5 s at the control period, and no other.
    let glitch = (0.5 / m.profile.period).round() as u32;
    assert_eq!(run.ap.fixes_rejected(), glitch);
    assert!(near(final_pos(&run), [0.0, 0.0, 30.0], 2.0));
    assert!(run.max_off_route < 2.0, "off route {}", run.max_off_route);
}

/// A report from vehicle 255 (not in the 3-vehicle fleet) at the vehicle's own position, all
/// flight long: ignored, so no layer change.
#[test]
fn neighbour_report_with_an_unknown_id_is_ignored() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        rogue_neighbour: true,
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert!(!has(&run.events, |e| matches!(
        e,
        EventKind::ConflictPredicted { .. }
    )));
    assert!(near(final_pos(&run), [0.0, 0.0, 30.0], 2.0));
}

/// The blob handed to the core after takeoff is not the one it validated: a contingency with
/// NaN times (sealed with a correct CRC), or the validated blob with a flipped byte. Either
/// way the schedule is refused, and the route being flown is kept and completed.
#[test]
fn corrupted_contingency_at_the_switch_keeps_the_route_and_completes() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let good = common::contingency_for(2);
    let mut bad = good.clone();
    bad.route[2].t = f32::NAN;
    let foreign = common::seal(&common::raw_sections(&m, &[bad]));
    let mut flipped = common::encode(&m, std::slice::from_ref(&good));
    let last = flipped.len() - 1;
    flipped[last] ^= 0x40;
    for blob in [foreign, flipped] {
        let w = World {
            commands: vec![(10.0, Command::VehicleLost(2))],
            blob_from: Some((5.0, blob)),
            ..Default::default()
        };
        let run = fly(&m, std::slice::from_ref(&good), &w, 40.0);
        assert_eq!(run.states, [PreFlight, Follow, Done]);
        assert!(has(&run.events, |e| matches!(
            e,
            EventKind::ContingencyMissing { lost: 2 }
        )));
        assert!(!has(&run.events, |e| matches!(
            e,
            EventKind::Contingency { .. }
        )));
        assert_eq!(run.ap.mission().route.len(), m.route.len());
        assert!(near(final_pos(&run), [0.0, 0.0, 30.0], 2.0));
    }
}

/// A 0.3 s clock glitch of +1000 s mid-flight: the core counts its own periods through it, and
/// the mission ends on time.
#[test]
fn clock_glitch_is_flown_through_on_the_own_count() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        clock_shift: Some((9.0, 9.3, 1000.0)),
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert_eq!(
        run.ap.clock_steps_refused(),
        (0.3 / m.profile.period).round() as u32
    );
    assert!(!has(&run.events, |e| matches!(
        e,
        EventKind::ClockAdopted { .. }
    )));
    let done = run.done_at.unwrap();
    assert!((25.5..27.0).contains(&done), "done at {done}");
    assert!(run.max_off_route < 2.0, "off route {}", run.max_off_route);
}

/// The clock is reset 5 s back at t = 9 s for good: after the adoption delay the new clock is
/// adopted, the route goes on from where it was (no jump back along the route), and the
/// mission completes 5 s later on the new clock.
#[test]
fn clock_reset_is_adopted_and_the_route_goes_on() {
    let m = scenario_mission(FailsafeAction::HoldOnCentreline);
    let w = World {
        clock_shift: Some((9.0, f32::INFINITY, -5.0)),
        ..Default::default()
    };
    let run = fly(&m, &[], &w, 40.0);
    assert_eq!(run.states, [PreFlight, Follow, Done]);
    assert!(has(&run.events, |e| matches!(
        e,
        EventKind::ClockAdopted { jump } if (*jump + 5.0).abs() < 0.05
    )));
    assert_eq!(
        run.ap.clock_steps_refused(),
        u32::from(sortie_core::autopilot::CLOCK_REBASE_STEPS)
    );
    // Done at 26 s of route time, which is 26 s on the true clock of the test.
    let done = run.done_at.unwrap();
    assert!((25.5..27.0).contains(&done), "done at {done}");
    assert!(run.max_off_route < 2.0, "off route {}", run.max_off_route);
}
