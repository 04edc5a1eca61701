//! Flight traces: sampled at the interval from launch to landing, events for state changes,
//! alarms, failsafes, collisions and losses of separation at the exact step, and tracing changes
//! no metric.

mod common;

use common::*;
use sortie_core::mission::VehicleProfile;
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, timed_route};
use sortie_sim::{
    Fleet, FleetTrace, GpsConfig, GustConfig, Obstacle, SimConfig, SimError, TraceConfig,
    WindConfig, World, WorldOptions, run, run_traced,
};

fn traced(fleet: &Fleet, world: &World, cfg: &SimConfig, tc: &TraceConfig) -> FleetTrace {
    let (m, t) = run_traced(fleet, world, cfg, tc).expect("valid trace config");
    assert_eq!(m, run(fleet, world, cfg), "tracing changed the metrics");
    t
}

fn kinds(t: &FleetTrace, vehicle: usize) -> Vec<&'static str> {
    t.vehicles[vehicle].events.iter().map(|e| e.kind).collect()
}

#[test]
fn square_is_sampled_every_second_from_launch_to_landing() {
    let m = square_mission(fixed_wing());
    let start = m.route[0].pos;
    let end = m.route[m.route.len() - 1].pos;
    let fleet = one(m);
    let cfg = calm();
    let (metrics, trace) =
        run_traced(&fleet, &World::empty(), &cfg, &TraceConfig::default()).expect("trace");
    assert_eq!(metrics, run(&fleet, &World::empty(), &cfg));
    assert!((trace.interval - 1.0).abs() < 1e-6, "{}", trace.interval);
    assert_eq!(trace.period, fleet.period());
    let v = &trace.vehicles[0];
    let s = &v.samples;
    assert!(s.len() >= 20, "{} samples", s.len());

    // Start: the launch step at the first waypoint; end: the step the core reported Done.
    let first = s[0];
    assert_eq!(first.t, 0.0);
    assert_eq!(first.state, "Follow");
    for (got, want) in first.position.iter().zip(start.iter()) {
        assert!((got - f64::from(*want)).abs() < 1e-4);
    }
    let last = s[s.len() - 1];
    assert_eq!(last.state, "Done");
    let vm = &metrics.vehicles[0];
    assert!(
        (last.t - vm.flight_time).abs() < 1e-9,
        "{} vs {}",
        last.t,
        vm.flight_time
    );
    let d = ((last.position[0] - f64::from(end[0])).powi(2)
        + (last.position[1] - f64::from(end[1])).powi(2))
    .sqrt();
    assert!(d <= 4.0 + 0.2, "landed {d} m from the last waypoint");

    // Strictly increasing, every whole second in between present, and nothing else but event
    // steps and the end.
    let dt = trace.period;
    let event_times: Vec<f64> = v.events.iter().map(|e| e.t).collect();
    for w in s.windows(2) {
        assert!(w[1].t > w[0].t);
        assert!(w[1].t - w[0].t <= 1.0 + 1e-9, "gap {} → {}", w[0].t, w[1].t);
    }
    let whole = (1..)
        .map(f64::from)
        .take_while(|x| *x < last.t - 1e-9)
        .collect::<Vec<_>>();
    for x in &whole {
        assert!(
            s.iter().any(|p| (p.t - x).abs() < 1e-6),
            "no sample at {x} s"
        );
    }
    for p in s {
        let on_grid = ((p.t / dt).round() as u64).is_multiple_of(100);
        let event = event_times.iter().any(|e| (e - p.t).abs() < 1e-9);
        assert!(on_grid || event || p.t == last.t, "stray sample at {}", p.t);
        // The fixed-wing keeps flying at ≥ vmin; the core's state is recorded each sample.
        assert!(
            p.ground_speed >= 5.0 - 1e-6,
            "{} m/s at {}",
            p.ground_speed,
            p.t
        );
        assert!(p.cross_track >= 0.0 && p.cross_track < 5.0);
        assert_eq!(p.clearance, World::empty().cap());
    }
    // Launch at 0 s, the whole seconds, the landing: nothing else (both events are at those).
    assert_eq!(s.len(), whole.len() + 2);

    // Launch and landing are state-change events at the first and last sample.
    let st: Vec<(&str, &str)> = v
        .events
        .iter()
        .map(|e| (e.kind, e.detail.as_str()))
        .collect();
    assert_eq!(
        st,
        [
            ("state", "PreFlight -> Follow"),
            ("state", "Follow -> Done")
        ]
    );
    assert_eq!(v.events[0].t, first.t);
    assert_eq!(v.events[1].t, last.t);

    // A finer interval gives proportionally more samples.
    let fine = traced(
        &fleet,
        &World::empty(),
        &cfg,
        &TraceConfig {
            every: 0.25,
            ..TraceConfig::default()
        },
    );
    assert!((fine.interval - 0.25).abs() < 1e-6);
    let n = fine.vehicles[0].samples.len();
    assert!(
        (4 * s.len() - 8..=4 * s.len() + 4).contains(&n),
        "{n} vs {}",
        s.len()
    );
}

#[test]
fn tracing_changes_no_metric_and_is_deterministic() {
    let w = World::new(
        vec![
            Obstacle::rectangle(10.0, 8.0, 30.0, 20.0),
            Obstacle::rectangle(20.0, 45.0, 30.0, 55.0),
        ],
        WorldOptions::default(),
    )
    .expect("world");
    let p = fixed_wing();
    let z = p.alt_nominal;
    let a = mission(
        0,
        2,
        p,
        &sortie_sim::scenario::square(50.0, &p, OPEN_FIELD_HALF_WIDTH),
    )
    .expect("a");
    let b = mission(
        1,
        2,
        p,
        &timed_route(
            &[[25.0, -40.0, z + 5.0], [25.0, 90.0, z + 5.0]],
            &p,
            OPEN_FIELD_HALF_WIDTH,
            1.0,
        ),
    )
    .expect("b");
    let fleet = Fleet::from_missions(vec![a, b], 50.0).expect("fleet");
    for skip_bounds in [true, false] {
        for seed in [3u64, 4] {
            let cfg = SimConfig {
                seed,
                wind: WindConfig {
                    gust: Some(GustConfig::PAPER),
                    ..WindConfig::from_speed_direction(1.5, 200.0)
                },
                gps: GpsConfig::default(),
                skip_bounds,
                ..SimConfig::default()
            };
            // Thresholds that fire (buildings crossed, vehicles meeting) and ones that do not.
            for tc in [
                TraceConfig::default(),
                TraceConfig {
                    every: 0.3,
                    collision_clearance: 12.0,
                    separation: 30.0,
                },
            ] {
                let t = traced(&fleet, &w, &cfg, &tc);
                assert_eq!(t, traced(&fleet, &w, &cfg, &tc), "same seed, same trace");
                assert_eq!(t.seed, seed);
            }
        }
    }
}

#[test]
fn collisions_are_found_at_the_exact_step_with_or_without_skip_bounds() {
    // The square's third leg crosses a building; a second building is 8 m off the first leg.
    let w = World::new(
        vec![
            Obstacle::rectangle(10.0, 8.0, 30.0, 20.0),
            Obstacle::rectangle(20.0, 45.0, 30.0, 55.0),
        ],
        WorldOptions::default(),
    )
    .expect("world");
    let fleet = one(square_mission(fixed_wing()));
    let tc = TraceConfig {
        collision_clearance: 9.0,
        ..TraceConfig::default()
    };
    let fast = traced(&fleet, &w, &calm(), &tc);
    let exact = traced(
        &fleet,
        &w,
        &SimConfig {
            skip_bounds: false,
            ..calm()
        },
        &tc,
    );
    assert_eq!(fast, exact);
    let ev: Vec<_> = fast.vehicles[0]
        .events
        .iter()
        .filter(|e| e.kind.starts_with("collision"))
        .collect();
    // Below 9 m along the first leg (8 m off), cleared, then into the building on the third leg.
    let k: Vec<&str> = ev.iter().map(|e| e.kind).collect();
    assert_eq!(
        k,
        [
            "collision",
            "collision_cleared",
            "collision",
            "collision_cleared"
        ],
        "{ev:#?}"
    );
    assert!(
        ev[0].position[0] < 15.0 && ev[0].position[1].abs() < 1.0,
        "{:?}",
        ev[0]
    );
    assert!(
        ev[1].detail.contains("smallest 7.") || ev[1].detail.contains("smallest 8."),
        "{}",
        ev[1].detail
    );
    assert!(
        ev[3].detail.contains("smallest -"),
        "inside the building: {}",
        ev[3].detail
    );
    // A sample at each event step lies on the track at the event's position.
    let s = &fast.vehicles[0].samples;
    for e in &ev {
        let p = s
            .iter()
            .find(|p| p.t == e.t)
            .expect("a sample at the event");
        assert_eq!(p.position, e.position);
        assert_eq!(p.clearance < 9.0, e.kind == "collision");
    }
}

#[test]
fn losses_of_separation_are_logged_for_both_vehicles() {
    let p = fixed_wing();
    let z = p.alt_nominal;
    // East along y = 0 and north along x = 100, crossing at (100, 0) at one altitude.
    let a = timed_route(
        &[[0.0, 0.0, z], [200.0, 0.0, z]],
        &p,
        OPEN_FIELD_HALF_WIDTH,
        0.0,
    );
    let b = timed_route(
        &[[100.0, -100.0, z], [100.0, 100.0, z]],
        &p,
        OPEN_FIELD_HALF_WIDTH,
        0.0,
    );
    let fleet = Fleet::from_missions(
        vec![
            mission(0, 2, p, &a).expect("a"),
            mission(1, 2, p, &b).expect("b"),
        ],
        50.0,
    )
    .expect("fleet");
    let tc = TraceConfig {
        separation: 20.0,
        ..TraceConfig::default()
    };
    let t = traced(&fleet, &World::empty(), &calm(), &tc);
    let exact = traced(
        &fleet,
        &World::empty(),
        &SimConfig {
            skip_bounds: false,
            ..calm()
        },
        &tc,
    );
    assert_eq!(t, exact);
    for (v, other) in [(0usize, 1u8), (1, 0)] {
        let ev: Vec<_> = t.vehicles[v]
            .events
            .iter()
            .filter(|e| e.kind.starts_with("separation"))
            .collect();
        assert_eq!(ev.len(), 2, "{ev:#?}");
        assert_eq!(ev[0].kind, "separation_loss");
        assert_eq!(ev[1].kind, "separation_regained");
        assert!(ev.iter().all(|e| e.other == Some(other)));
        // Both reach the crossing after ~10 s: the loss starts when they are 20 m apart.
        assert!(ev[0].t > 5.0 && ev[0].t < ev[1].t && ev[1].t < ev[0].t + 6.0);
        assert!(ev[1].detail.contains("smallest"), "{}", ev[1].detail);
    }
    // The two vehicles log the same instants, each at its own position.
    let times = |v: usize| {
        t.vehicles[v]
            .events
            .iter()
            .filter(|e| e.kind.starts_with("separation"))
            .map(|e| e.t)
            .collect::<Vec<_>>()
    };
    assert_eq!(times(0), times(1));
    // No threshold, no event.
    let none = traced(&fleet, &World::empty(), &calm(), &TraceConfig::default());
    assert!(!kinds(&none, 0).iter().any(|k| k.starts_with("separation")));
}

#[test]
fn margin_alarms_and_failsafes_are_events() {
    // 1 km timed at 10 m/s = vmax in a 3 m/s crosswind: the plan cannot be flown and the vehicle
    // drifts ~12 m off track (issue 2's finding); in a 6 m corridor the margin monitor climbs to a
    // breach and the core's failsafe takes over: the hold circle does not fit the corridor, so the
    // fixed-wing flies on; after the breach limit the return to base cannot be planned (no
    // roadmap), so it keeps following the route.
    let p = fixed_wing();
    let z = p.alt_nominal;
    let plan = VehicleProfile { vmax: 10.0, ..p };
    let m = mission(
        0,
        1,
        p,
        &timed_route(&[[0.0, 0.0, z], [1000.0, 0.0, z]], &plan, 6.0, 0.0),
    )
    .expect("mission");
    let cfg = SimConfig {
        wind: WindConfig::from_speed_direction(3.0, 0.0),
        ..calm()
    };
    let t = traced(&one(m), &World::empty(), &cfg, &TraceConfig::default());
    let v = &t.vehicles[0];
    let k = kinds(&t, 0);
    assert!(k.contains(&"margin"), "{k:?}");
    assert!(
        v.events
            .iter()
            .any(|e| e.kind == "margin" && e.detail.starts_with("Breach")),
        "{:#?}",
        v.events
    );
    for kind in ["breach_fly_on", "breach_limit", "return_failed"] {
        assert!(k.contains(&kind), "{kind}: {k:?}");
    }
    // Samples carry the state and the margin level.
    assert!(v.samples.iter().all(|s| s.state != "Hold"));
    assert!(v.samples.iter().any(|s| s.state == "Follow"));
    assert!(v.samples.iter().any(|s| s.margin == "Breach"));
    // Events are in time order.
    assert!(v.events.windows(2).all(|w| w[0].t <= w[1].t));
}

#[test]
fn bad_trace_settings_are_refused_naming_the_field() {
    let fleet = one(square_mission(fixed_wing()));
    for (tc, field) in [
        (
            TraceConfig {
                every: 0.0,
                ..TraceConfig::default()
            },
            "every",
        ),
        (
            TraceConfig {
                every: f64::INFINITY,
                ..TraceConfig::default()
            },
            "every",
        ),
        (
            TraceConfig {
                separation: f64::NAN,
                ..TraceConfig::default()
            },
            "separation",
        ),
    ] {
        match run_traced(&fleet, &World::empty(), &calm(), &tc) {
            Err(e @ SimError::BadTrace(_)) => assert!(e.to_string().contains(field), "{e}"),
            other => panic!("{field}: expected a refusal, got {:?}", other.map(|_| ())),
        }
    }
}
