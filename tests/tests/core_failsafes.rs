//! Every failsafe path of the onboard core, flown through the simulation harness's vehicle
//! model (fixed-wing limits: 5–10 m/s, 10 m/s², τv 0.5 s), the paper's persistent gust and a
//! seeded 2 m CEP GPS error, among true obstacles. Each scenario asserts the core's state
//! sequence and that no true obstacle is touched.
//!
//! The loop is written here (rather than `sortie_sim::run`) because the scenarios inject what
//! the fleet runner does not: a sideways jump, a silent position link, commands at given times
//! and a neighbour on a scripted line.

use sortie_core::events::EventKind;
use sortie_core::mission::{
    AltitudeLayers, Contingency, ErrorBudget, FailsafeAction, Mission, RoadEdge, RoadNode,
    VehicleProfile, Waypoint,
};
use sortie_core::{Autopilot, Command, FlightState, NeighbourReport, StepInput, Vec3};
use sortie_sim::gps::{GpsConfig, GpsError};
use sortie_sim::seed::vehicle_rng;
use sortie_sim::vehicle::{VehicleLimits, VehicleState};
use sortie_sim::wind::{GustConfig, WindConfig, WindState};
use sortie_sim::world::{Obstacle, World, WorldOptions};

use FlightState::*;

/// The square circuit (four 50 m legs at 30 m; every true building 15 m from the legs, so the
/// corridor half-width is 15 − e_map = 9 m) with a roadmap along it and a spur to the
/// base at (−20, 0); node 2 is too tight for a fixed-wing U-turn.
fn mission(on_breach: FailsafeAction) -> Mission {
    let mut m = Mission {
        vehicle_id: 1,
        fleet_size: 3,
        profile: VehicleProfile::paper_fixed_wing(),
        budget: ErrorBudget {
            e_map: 6.0,
            e_pos: 4.0,
            e_wind: 3.75,
            et1: 13.75,
        },
        layers: AltitudeLayers {
            nominal: 0,
            fallback: 1,
            ..Default::default()
        },
        ..Default::default()
    };
    // The schedule of the 1D optimal control (docs/method.md, Step 7: speed profiles): vmin = 5 m/s
    // at each corner, vmax = 10 m/s mid-leg (25 m at a mean 7.5 m/s per half-leg).
    let pts = [
        [0.0, 0.0],
        [25.0, 0.0],
        [50.0, 0.0],
        [50.0, 25.0],
        [50.0, 50.0],
        [25.0, 50.0],
        [0.0, 50.0],
        [0.0, 25.0],
        [0.0, 0.0],
    ];
    for (i, c) in pts.iter().enumerate() {
        let speed = if i % 2 == 0 { 5.0 } else { 10.0 };
        let w = Waypoint {
            pos: Vec3::new(c[0], c[1], 30.0),
            t: 1.0 + i as f32 * 25.0 / 7.5,
            speed,
            half_width: 9.0,
        };
        m.route.push(w).unwrap();
    }
    m.layers.layers.push(30.0).unwrap();
    m.layers.layers.push(45.0).unwrap();
    for (pos, c) in [
        ([0.0, 0.0], 8.0),
        ([50.0, 0.0], 9.0),
        ([50.0, 50.0], 6.0),
        ([0.0, 50.0], 11.0),
        ([-20.0, 0.0], 12.0),
    ] {
        m.roadmap
            .nodes
            .push(RoadNode {
                pos: pos.into(),
                clearance: c,
            })
            .unwrap();
    }
    for (a, b) in [(0, 1), (1, 2), (2, 3), (3, 0), (0, 4)] {
        m.roadmap
            .edges
            .push(RoadEdge {
                a,
                b,
                clearance: 7.5,
            })
            .unwrap();
    }
    m.roadmap.base = 4;
    m.failsafe.on_breach = on_breach;
    m.failsafe.separation = 10.0;
    m.failsafe.horizon = 8.0;
    m
}

/// `m` with 11 m corridors: a tracking allowance of 11 − 4 = 7 m, over twice the fixed-wing's
/// 3.125 m hold circle, so a breach is held on the circle (in the 9 m corridors of [`mission`]
/// the circle does not fit and a breach is flown on).
fn wide(mut m: Mission) -> Mission {
    for w in m.route.iter_mut() {
        w.half_width = 11.0;
    }
    m
}

/// A 9 m kick: a breach of [`wide`]'s corridors too.
fn big_kick() -> Script {
    Script {
        kicks: vec![(12.0, [-9.0, 0.0, 0.0])],
        ..Default::default()
    }
}

/// True buildings 15 m from every leg: one inside the square, three outside (the west side is
/// open towards the base).
fn world() -> World {
    World::new(
        vec![
            Obstacle::rectangle(15.0, 15.0, 35.0, 35.0),
            Obstacle::rectangle(5.0, 65.0, 45.0, 80.0),
            Obstacle::rectangle(65.0, 5.0, 80.0, 45.0),
            Obstacle::rectangle(5.0, -30.0, 45.0, -15.0),
        ],
        WorldOptions::default(),
    )
    .unwrap()
}

/// The contingency for the loss of vehicle 2: the same circuit, relative times.
fn contingency() -> Contingency {
    let mut route = mission(FailsafeAction::HoldOnCentreline).route;
    for w in route.iter_mut() {
        w.t -= 1.0;
    }
    Contingency { lost: 2, route }
}

/// A scripted neighbour: (id, position at t0, velocity, t0, t1 of its reports).
type Line = (u8, [f64; 3], [f64; 3], f64, f64);

#[derive(Default)]
struct Script {
    /// Sideways displacements of the true vehicle, each once, at the first step at or after
    /// its time where `kick_where` (if any) holds for the true position while following.
    kicks: Vec<(f64, [f64; 3])>,
    kick_where: Option<fn([f64; 3]) -> bool>,
    silent: Option<(f64, f64)>,
    commands: Vec<(f64, Command)>,
    neighbour: Option<Line>,
}

#[derive(Debug, PartialEq)]
struct Outcome {
    states: Vec<FlightState>,
    events: Vec<EventKind>,
    min_clearance: f64,
    min_separation: f64,
    last: [f64; 3],
}

fn fly(m: &Mission, cont: &[Contingency], script: &Script, seed: u64, t_max: f64) -> Outcome {
    let mut buf = vec![0u8; 1 << 16];
    let n = sortie_core::mission::encode_with_contingencies(m, cont, &mut buf).unwrap();
    let blob = &buf[..n];
    let world = world();
    let limits = VehicleLimits::FIXED_WING;
    let wind_cfg = WindConfig {
        gust: Some(GustConfig::PAPER),
        ..Default::default()
    };
    let dt = f64::from(m.profile.period);
    let mut rng = vehicle_rng(seed, 1);
    let mut gps = GpsError::new(&GpsConfig::default(), dt, &mut rng);
    let mut wind = WindState::new(&wind_cfg, dt, &mut rng);
    let p0: [f64; 3] = m.route[0].pos.map(f64::from).into();
    let mut veh = VehicleState::new(p0, [0.0; 3], [1.0, 0.0, 0.0], &limits);
    let mut airborne = false;
    let mut ap = Autopilot::from_blob(blob);
    let mut out = Outcome {
        states: vec![ap.state()],
        events: Vec::new(),
        min_clearance: f64::INFINITY,
        min_separation: f64::INFINITY,
        last: p0,
    };
    let mut kicked = 0;
    for k in 0..(t_max / dt) as usize {
        let t = k as f64 * dt;
        if let Some(&(tk, d)) = script.kicks.get(kicked)
            && t >= tk
            && script
                .kick_where
                .is_none_or(|f| out.states.last() == Some(&Follow) && f(veh.position))
        {
            kicked += 1;
            for (x, dx) in veh.position.iter_mut().zip(d) {
                *x += dx;
            }
        }
        let w = if airborne {
            wind.wind(&wind_cfg)
        } else {
            [0.0; 3]
        };
        let ground = if airborne {
            veh.ground_velocity(w)
        } else {
            [0.0; 3]
        };
        let e = gps.error();
        let est = [
            veh.position[0] + e[0],
            veh.position[1] + e[1],
            veh.position[2] + e[2],
        ];
        let mut reports = Vec::new();
        if let Some((id, q0, v, t0, t1)) = script.neighbour
            && t >= t0
            && t <= t1
        {
            let q = [
                q0[0] + v[0] * (t - t0),
                q0[1] + v[1] * (t - t0),
                q0[2] + v[2] * (t - t0),
            ];
            reports.push(NeighbourReport {
                vehicle: id,
                pos: q.map(|x| x as f32).into(),
                vel: v.map(|x| x as f32).into(),
                t: t as f32,
            });
            let d = ((q[0] - veh.position[0]).powi(2)
                + (q[1] - veh.position[1]).powi(2)
                + (q[2] - veh.position[2]).powi(2))
            .sqrt();
            out.min_separation = out.min_separation.min(d);
        }
        let input = StepInput {
            t: t as f32,
            position: est.map(|x| x as f32).into(),
            velocity: ground.map(|x| x as f32).into(),
            fresh: !script.silent.is_some_and(|(a, b)| t >= a && t < b),
            command: script
                .commands
                .iter()
                .find(|(tc, _)| (t - tc).abs() < dt * 0.5)
                .map(|c| c.1),
            neighbours: &reports,
            blob,
        };
        let o = ap.step(&input);
        if out.states.last() != Some(&o.state) {
            out.states.push(o.state);
        }
        match o.state {
            PreFlight | Rejected => continue,
            Done => break,
            _ => {}
        }
        if !airborne {
            airborne = true;
            let dir = [
                f64::from(m.route[1].pos[0] - m.route[0].pos[0]),
                f64::from(m.route[1].pos[1] - m.route[0].pos[1]),
                0.0,
            ];
            let len = (dir[0] * dir[0] + dir[1] * dir[1]).sqrt().max(1e-9);
            let v = f64::from(m.route[0].speed);
            veh = VehicleState::new(
                veh.position,
                dir.map(|x| x / len * v),
                [1.0, 0.0, 0.0],
                &limits,
            );
        }
        veh.step(o.velocity_setpoint.map(f64::from).into(), w, dt, &limits);
        let g = veh.ground_velocity(w);
        wind.step(&wind_cfg, t + dt, dt, g, &mut rng);
        gps.step(&mut rng);
        out.min_clearance = out
            .min_clearance
            .min(world.clearance([veh.position[0], veh.position[1]]));
        out.last = veh.position;
    }
    out.events = ap.events().map(|e| e.kind).collect();
    out
}

/// Horizontally within `tol` of `b`, and vertically within 3σ of the GPS's vertical error
/// (the vehicle flies its estimate: 1.5 × 2 m CEP / 1.1774 per axis ≈ 2.5 m, so 7.6 m).
fn near(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    let sigma_v = GpsConfig::default().sigma() * GpsConfig::default().vertical_ratio;
    (a[0] - b[0]).hypot(a[1] - b[1]) <= tol && (a[2] - b[2]).abs() <= 3.0 * sigma_v
}

fn has(o: &Outcome, f: impl Fn(&EventKind) -> bool) -> bool {
    o.events.iter().any(f)
}

/// Seeds each scenario is flown with (GPS error and gust side draws); a failure names its seed.
const SEEDS: [u64; 6] = [2017, 1, 2, 3, 9, 20];

fn kick() -> Script {
    Script {
        kicks: vec![(12.0, [-7.0, 0.0, 0.0])],
        ..Default::default()
    }
}

#[test]
fn nominal_flight_completes_clear_of_obstacles_and_is_deterministic() {
    for seed in SEEDS {
        let m = mission(FailsafeAction::HoldOnCentreline);
        let a = fly(&m, &[], &Script::default(), seed, 60.0);
        assert_eq!(a.states, [PreFlight, Follow, Done], "seed {seed}");
        assert!(!has(&a, |e| matches!(
            e,
            EventKind::Margin {
                level: sortie_core::MarginLevel::Breach,
                ..
            }
        )));
        assert!(
            a.min_clearance > 0.0,
            "touched an obstacle: {}",
            a.min_clearance
        );
        assert_eq!(a, fly(&m, &[], &Script::default(), seed, 60.0));
    }
}

#[test]
fn breach_returns_to_base() {
    for seed in SEEDS {
        let o = fly(
            &mission(FailsafeAction::ReturnToBase),
            &[],
            &kick(),
            seed,
            80.0,
        );
        assert_eq!(o.states, [PreFlight, Follow, Return, Done], "seed {seed}");
        assert!(has(&o, |e| matches!(
            e,
            EventKind::ReturnPlanned { nodes: 4, .. }
        )));
        assert!(
            o.min_clearance > 0.0,
            "touched an obstacle: {}",
            o.min_clearance
        );
        assert!(
            near(o.last, [-20.0, 0.0, 30.0], 6.0),
            "ended at {:?}",
            o.last
        );
    }
}

#[test]
fn breach_holds_then_resumes() {
    for seed in SEEDS {
        let mut s = big_kick();
        s.commands.push((20.0, Command::Resume));
        let o = fly(
            &wide(mission(FailsafeAction::HoldOnCentreline)),
            &[],
            &s,
            seed,
            80.0,
        );
        assert_eq!(
            o.states,
            [PreFlight, Follow, Hold, Follow, Done],
            "seed {seed}"
        );
        assert!(
            o.min_clearance > 0.0,
            "touched an obstacle: {}",
            o.min_clearance
        );
    }
}

#[test]
fn breach_hold_resumes_by_itself_once_back_inside_the_corridor() {
    for seed in SEEDS {
        let o = fly(
            &wide(mission(FailsafeAction::HoldOnCentreline)),
            &[],
            &big_kick(),
            seed,
            80.0,
        );
        assert_eq!(
            o.states,
            [PreFlight, Follow, Hold, Follow, Done],
            "seed {seed}: {:?}",
            o.events
        );
        let held = o.events.iter().find_map(|e| match e {
            EventKind::BreachResume { held } => Some(*held),
            _ => None,
        });
        assert!(
            held.is_some_and(|h| h >= sortie_core::autopilot::BREACH_RESUME_S),
            "seed {seed}: {held:?}"
        );
        assert!(
            o.min_clearance > 0.0,
            "touched an obstacle: {}",
            o.min_clearance
        );
    }
}

/// In the 9 m corridors the hold circle does not fit (3.125 m > half of the 5 m allowance):
/// the breach is flown on along the route, on time, and ends by itself once back inside.
#[test]
fn breach_where_the_hold_circle_does_not_fit_is_flown_on() {
    for seed in SEEDS {
        let o = fly(
            &mission(FailsafeAction::HoldOnCentreline),
            &[],
            &kick(),
            seed,
            80.0,
        );
        assert_eq!(
            o.states,
            [PreFlight, Follow, Done],
            "seed {seed}: {:?}",
            o.events
        );
        assert!(
            has(&o, |e| matches!(e, EventKind::BreachFlyOn { .. })),
            "seed {seed}: {:?}",
            o.events
        );
        assert!(
            has(&o, |e| matches!(
                e,
                EventKind::BreachResume { held } if *held >= sortie_core::autopilot::BREACH_RESUME_S
            )),
            "seed {seed}: {:?}",
            o.events
        );
        assert!(
            o.min_clearance > 0.0,
            "touched an obstacle: {}",
            o.min_clearance
        );
    }
}

/// `m` with its circuit flown `n` times (each lap re-timed after the one before).
fn laps(mut m: Mission, n: usize) -> Mission {
    let lap: Vec<Waypoint> = m.route.iter().copied().collect();
    let period = lap[lap.len() - 1].t - lap[0].t;
    for k in 1..n {
        for w in &lap[1..] {
            let mut w = *w;
            w.t += k as f32 * period;
            m.route.push(w).unwrap();
        }
    }
    m
}

#[test]
fn a_breach_that_keeps_recurring_returns_the_vehicle_to_base() {
    let max = usize::from(sortie_core::autopilot::BREACH_MAX_RESUMES);
    for seed in SEEDS {
        let m = laps(wide(mission(FailsafeAction::HoldOnCentreline)), 5);
        let s = Script {
            // Each kick 9 m west, mid-way along the western leg (away from every building).
            kicks: (0..=max)
                .map(|i| (12.0 + 28.0 * i as f64, [-9.0, 0.0, 0.0]))
                .collect(),
            kick_where: Some(|p| p[0].abs() < 3.0 && (15.0..35.0).contains(&p[1])),
            ..Default::default()
        };
        let o = fly(&m, &[], &s, seed, 250.0);
        let mut expected = vec![PreFlight, Follow];
        for _ in 0..max {
            expected.extend([Hold, Follow]);
        }
        expected.extend([Return, Done]);
        assert_eq!(o.states, expected, "seed {seed}: {:?}", o.events);
        assert!(
            has(&o, |e| matches!(
                e,
                EventKind::BreachLimit { breaches } if usize::from(*breaches) == max + 1
            )),
            "seed {seed}: {:?}",
            o.events
        );
        assert!(
            o.min_clearance > 0.0,
            "touched an obstacle: {}",
            o.min_clearance
        );
    }
}

#[test]
fn breach_climbs_to_the_fallback_layer() {
    for seed in SEEDS {
        let o = fly(
            &mission(FailsafeAction::ClimbToFallback),
            &[],
            &kick(),
            seed,
            80.0,
        );
        assert_eq!(o.states, [PreFlight, Follow, Fallback, Done], "seed {seed}");
        assert!(o.min_clearance > 0.0);
        assert!(
            near(o.last, [o.last[0], o.last[1], 45.0], 0.0),
            "altitude {}",
            o.last[2]
        );
    }
}

#[test]
fn neighbour_conflict_changes_layer_and_back() {
    for seed in SEEDS {
        let s = Script {
            neighbour: Some((0, [50.0, 150.0, 30.0], [0.0, -8.0, 0.0], 7.0, 24.0)),
            ..Default::default()
        };
        let o = fly(
            &mission(FailsafeAction::HoldOnCentreline),
            &[],
            &s,
            seed,
            80.0,
        );
        assert_eq!(
            o.states,
            [PreFlight, Follow, Fallback, Follow, Done],
            "seed {seed}"
        );
        assert!(o.min_separation >= 8.0, "separation {}", o.min_separation);
        assert!(o.min_clearance > 0.0);
    }
}

#[test]
fn lost_vehicle_switches_to_its_contingency() {
    for seed in SEEDS {
        let s = Script {
            commands: vec![(10.0, Command::VehicleLost(2))],
            ..Default::default()
        };
        let o = fly(
            &mission(FailsafeAction::HoldOnCentreline),
            &[contingency()],
            &s,
            seed,
            80.0,
        );
        assert_eq!(o.states, [PreFlight, Follow, Done], "seed {seed}");
        assert!(
            has(&o, |e| matches!(e, EventKind::Contingency { lost: 2, .. })),
            "{:?}",
            o.events
        );
        assert!(o.min_clearance > 0.0);
        // Re-timed from t = 10 s on leg (50, 0) → (50, 25): the circuit now starts and ends there.
        assert!(
            near(o.last, [50.0, 25.0, 30.0], 6.0),
            "ended at {:?}",
            o.last
        );
    }
}

#[test]
fn lost_link_returns_to_base_on_dead_reckoning() {
    for seed in SEEDS {
        let s = Script {
            silent: Some((10.0, 1000.0)),
            ..Default::default()
        };
        let o = fly(
            &mission(FailsafeAction::HoldOnCentreline),
            &[],
            &s,
            seed,
            80.0,
        );
        assert_eq!(o.states, [PreFlight, Follow, Return, Done], "seed {seed}");
        assert!(has(&o, |e| matches!(e, EventKind::LinkLost)));
        assert!(
            o.min_clearance > 0.0,
            "touched an obstacle: {}",
            o.min_clearance
        );
        assert!(
            near(o.last, [-20.0, 0.0, 30.0], 10.0),
            "ended at {:?}",
            o.last
        );
    }
}

#[test]
fn rejected_blob_never_leaves_the_ground() {
    let m = mission(FailsafeAction::HoldOnCentreline);
    let mut buf = vec![0u8; 1 << 16];
    let n = sortie_core::mission::encode(&m, &mut buf).unwrap();
    buf[n - 3] ^= 0x10;
    let mut ap = Autopilot::from_blob(&buf[..n]);
    assert_eq!(ap.state(), Rejected);
    for k in 0..2000 {
        let o = ap.step(&StepInput::new(
            k as f32 * 0.01,
            Vec3::new(0.0, 0.0, 30.0),
            Vec3::zeros(),
        ));
        assert_eq!((o.state, o.velocity_setpoint), (Rejected, Vec3::zeros()));
    }
}
