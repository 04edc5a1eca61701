//! Closed-loop tracking through the harness: the real core flying the square of issue 2 and the
//! paper's gust.

mod common;

use common::*;
use sortie_sim::{GustConfig, GustSide, SimConfig, WindConfig, World, run};

#[test]
fn square_route_fixed_wing_stays_within_the_road_width() {
    let p = fixed_wing();
    let m = run(&one(square_mission(p)), &World::empty(), &calm());
    let v = &m.vehicles[0];
    // Bound: the road width reserved for a 90° turn (docs/method.md, Road width et2), et2(90°) =
    // 3.75 + 2.5·(√2 − 1) ≈ 4.79 m.
    let bound = et2(&p, std::f64::consts::FRAC_PI_2);
    assert!(
        v.max_cross_track <= bound,
        "cross-track {} > et2 {bound}",
        v.max_cross_track
    );
    assert!(
        v.max_cross_track > 0.5,
        "corners must show some overshoot: {}",
        v.max_cross_track
    );
    assert!(v.completed, "route not completed: {:?}", v.transitions);
    let states: Vec<&str> = v.transitions.iter().map(|t| t.to.as_str()).collect();
    assert_eq!(states, ["Follow", "Done"]);
    // The core's monitor measures against the time-indexed leg, so the corner lag may raise a
    // caution for a few steps, never a breach.
    assert!(
        v.alarms.margin_max != "Breach" && v.alarms.margin_max != "Warning",
        "{:?}",
        v.alarms
    );
    // A corner cut on the inside leaves that waypoint unreached, and the core declares Done within
    // its arrival radius of the end, which may leave the waypoint just before it unpassed; the
    // last one counts as reached at Done.
    assert!(
        v.waypoints_reached + 2 >= v.arrival_errors.len(),
        "{:?}",
        v.arrival_errors
    );
    assert!(v.arrival_errors.last().is_some_and(|e| e.is_some()));
    let late = v.max_abs_arrival_error.expect("arrivals");
    assert!(late <= 1.5, "arrival error {late} s");
    assert!(
        (v.flight_time - v.planned_flight_time).abs() <= 1.0,
        "{} vs {}",
        v.flight_time,
        v.planned_flight_time
    );
    assert_eq!(v.max_altitude_error, 0.0);
}

#[test]
fn square_route_multirotor_hugs_the_corners() {
    let p = sortie_core::mission::VehicleProfile::paper_multirotor();
    let m = run(&one(square_mission(p)), &World::empty(), &calm());
    let v = &m.vehicles[0];
    // A hover-capable vehicle stops at each corner (vmin = 0, so the road width et2 is 0): what is
    // left is the overshoot of the velocity lag τv = 0.5 s (about 1.3 m). Bound: 1.5 m.
    assert!(
        v.max_cross_track <= 1.5,
        "cross-track {}",
        v.max_cross_track
    );
    assert!(v.completed);
}

fn gust(side: GustSide, period: f64) -> GustConfig {
    GustConfig {
        first_onset: 3.0,
        period,
        side,
        ..GustConfig::PAPER
    }
}

#[test]
fn paper_gust_deviation_stays_under_spec_e_wind() {
    let p = fixed_wing();
    let e_wind = 3.75; // docs/method.md, Error budget: S_w · ½ a_w (d / vmax)² = 3 × 1.25 m
    let open_loop = GustConfig::PAPER.open_loop_displacement();
    assert!((open_loop - 1.25).abs() < 1e-12);
    // (steady wind, gust side, gust period, planned cruise speed). With a steady wind the route
    // is timed slower (8 or 7 m/s) so the 10 m/s airframe can crab into it: a plan at vmax in
    // a crosswind is infeasible whatever the tracker does.
    let cases = [
        (WindConfig::default(), GustSide::Left, 0.0, 10.0),
        (WindConfig::default(), GustSide::Alternate, 20.0, 10.0),
        (WindConfig::default(), GustSide::Right, 10.0, 10.0),
        (
            WindConfig::from_speed_direction(3.0, 0.0),
            GustSide::Left,
            10.0,
            8.0,
        ),
        (
            WindConfig::from_speed_direction(3.0, 135.0),
            GustSide::Random,
            12.0,
            7.0,
        ),
    ];
    for (steady, side, period, cruise) in cases {
        let plan = sortie_core::mission::VehicleProfile { vmax: cruise, ..p };
        let z = p.alt_nominal;
        let route = sortie_sim::scenario::timed_route(
            &[[0.0, 0.0, z], [1000.0, 0.0, z]],
            &plan,
            sortie_sim::scenario::OPEN_FIELD_HALF_WIDTH,
            0.0,
        );
        let fleet = one(sortie_sim::scenario::mission(0, 1, p, &route).expect("valid"));
        let still = SimConfig {
            wind: steady,
            ..calm()
        };
        let base = run(&fleet, &World::empty(), &still).vehicles[0].max_cross_track;
        let cfg = SimConfig {
            wind: WindConfig {
                gust: Some(gust(side, period)),
                ..steady
            },
            ..calm()
        };
        let v = run(&fleet, &World::empty(), &cfg).vehicles[0].clone();
        let case = format!(
            "gust {side:?} every {period} s, steady {:?}, cruise {cruise}",
            steady.steady
        );
        assert!(v.completed, "{case}: {} {:?}", v.final_state, v.transitions);
        assert!(
            v.max_cross_track < e_wind,
            "{case}: deviation {} ≥ 3.75 m",
            v.max_cross_track
        );
        // The tracker does better than no correction at all, and (in still air, where nothing
        // else moves the vehicle off the line) the gust does push.
        assert!(
            v.max_cross_track < open_loop,
            "{case}: {}",
            v.max_cross_track
        );
        if steady.steady == [0.0; 3] {
            assert!(
                v.max_cross_track > base + 0.01,
                "{case}: gust had no effect ({} vs {base})",
                v.max_cross_track
            );
        }
    }
}

#[test]
fn paper_gust_on_the_square_adds_little_to_the_corners() {
    let p = fixed_wing();
    let fleet = one(square_mission(p));
    let base = run(&fleet, &World::empty(), &calm()).vehicles[0].max_cross_track;
    let cfg = SimConfig {
        wind: WindConfig {
            gust: Some(gust(GustSide::Left, 10.0)),
            ..WindConfig::default()
        },
        ..calm()
    };
    let gusty = run(&fleet, &World::empty(), &cfg).vehicles[0].max_cross_track;
    assert!(gusty - base < 0.5, "gust adds {} m to {base}", gusty - base);
    assert!(gusty <= et2(&p, std::f64::consts::FRAC_PI_2));
}

#[test]
fn climbs_and_descents_are_tracked_in_3d() {
    let p = fixed_wing();
    let c = [[0.0, 0.0, 30.0], [200.0, 0.0, 45.0], [400.0, 0.0, 25.0]];
    let route =
        sortie_sim::scenario::timed_route(&c, &p, sortie_sim::scenario::OPEN_FIELD_HALF_WIDTH, 0.0);
    let fleet = one(sortie_sim::scenario::mission(0, 1, p, &route).expect("valid"));
    let v = run(&fleet, &World::empty(), &calm()).vehicles[0].clone();
    assert!(v.completed, "{:?}", v.transitions);
    // 15 m up over 200 m, then 20 m down: the vertical lag stays well under a metre, and the
    // speed band holds in 3D.
    assert!(
        v.max_altitude_error > 0.01 && v.max_altitude_error < 1.0,
        "altitude error {}",
        v.max_altitude_error
    );
    assert!(v.max_cross_track < 0.5, "{}", v.max_cross_track);
    assert!(v.min_airspeed >= 5.0 - 1e-9 && v.max_airspeed <= 10.0 + 1e-9);
}
