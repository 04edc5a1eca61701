//! The simulator's reference numbers (docs/method.md, Simulation and the robustness claim):
//! closed-loop square, the paper's gust, and a Monte Carlo campaign under GPS error and wind.
//!
//! `cargo run --release -p sortie-sim --example numbers`

use sortie_core::mission::VehicleProfile;
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, square, timed_route};
use sortie_sim::{
    Fleet, GpsConfig, GustConfig, GustSide, SimConfig, WindConfig, World, monte_carlo, run,
};

fn fleet(m: sortie_core::mission::Mission) -> Fleet {
    Fleet::from_missions(vec![m], 50.0).expect("valid fleet")
}

fn main() {
    let calm = SimConfig {
        gps: GpsConfig::PERFECT,
        ..SimConfig::default()
    };
    let world = World::empty();
    for (name, p) in [
        ("fixed-wing", VehicleProfile::paper_fixed_wing()),
        ("multirotor", VehicleProfile::paper_multirotor()),
    ] {
        let f = fleet(mission(0, 1, p, &square(50.0, &p, OPEN_FIELD_HALF_WIDTH)).expect("mission"));
        let v = run(&f, &world, &calm).vehicles[0].clone();
        println!(
            "square 4×50 m, {name}, calm, perfect GPS: max cross-track {:.3} m, max |x − x_ref| {:.3} m, max |arrival error| {:.3} s, flight {:.2} s (plan {:.2} s), {} / {} waypoints, margin max {}",
            v.max_cross_track,
            v.max_tracking_error,
            v.max_abs_arrival_error.unwrap_or(f64::NAN),
            v.flight_time,
            v.planned_flight_time,
            v.waypoints_reached,
            v.arrival_errors.len(),
            v.alarms.margin_max
        );
    }
    let p = VehicleProfile::paper_fixed_wing();
    let z = p.alt_nominal;
    let straight = fleet(
        mission(
            0,
            1,
            p,
            &timed_route(
                &[[0.0, 0.0, z], [1000.0, 0.0, z]],
                &p,
                OPEN_FIELD_HALF_WIDTH,
                0.0,
            ),
        )
        .expect("mission"),
    );
    for (label, gust) in [
        (
            "one gust (left)",
            GustConfig {
                first_onset: 3.0,
                period: 0.0,
                side: GustSide::Left,
                ..GustConfig::PAPER
            },
        ),
        ("gust every 20 s, alternating", GustConfig::PAPER),
        (
            "gust every 10 s, same side",
            GustConfig {
                period: 10.0,
                side: GustSide::Left,
                ..GustConfig::PAPER
            },
        ),
    ] {
        let cfg = SimConfig {
            wind: WindConfig {
                gust: Some(gust),
                ..WindConfig::default()
            },
            ..calm
        };
        let v = run(&straight, &world, &cfg).vehicles[0].clone();
        println!(
            "1 km straight at vmax, paper gust ({label}): max cross-track {:.3} m (budget e_wind 3.75 m; open loop ½a_wD² = 1.25 m)",
            v.max_cross_track
        );
    }
    for cruise in [10.0f32, 8.0] {
        let plan = VehicleProfile { vmax: cruise, ..p };
        let f = fleet(
            mission(
                0,
                1,
                p,
                &timed_route(
                    &[[0.0, 0.0, z], [1000.0, 0.0, z]],
                    &plan,
                    OPEN_FIELD_HALF_WIDTH,
                    0.0,
                ),
            )
            .expect("mission"),
        );
        let cfg = SimConfig {
            wind: WindConfig::from_speed_direction(3.0, 0.0),
            ..calm
        };
        let v = run(&f, &world, &cfg).vehicles[0].clone();
        println!(
            "1 km straight timed at {cruise} m/s, 3 m/s crosswind: max cross-track {:.2} m, max |x − x_ref| {:.2} m, final state {}, margin max {}",
            v.max_cross_track, v.max_tracking_error, v.final_state, v.alarms.margin_max
        );
    }
    let sq = fleet(mission(0, 1, p, &square(50.0, &p, OPEN_FIELD_HALF_WIDTH)).expect("mission"));
    let cfg = SimConfig {
        wind: WindConfig {
            gust: Some(GustConfig {
                side: GustSide::Random,
                ..GustConfig::PAPER
            }),
            ..WindConfig::default()
        },
        gps: GpsConfig::default(),
        ..SimConfig::default()
    };
    let c = monte_carlo(&sq, &world, &cfg, 2000, 1);
    let x = c.max_cross_track.expect("runs");
    println!(
        "Monte Carlo, square, CEP 2 m + paper gust (random side), 2000 runs, base seed 1: max cross-track mean {:.2} p50 {:.2} p95 {:.2} p99 {:.2} max {:.2} m (worst seed {}); incomplete runs {}",
        x.mean,
        x.p50,
        x.p95,
        x.p99,
        x.max,
        c.worst_cross_track.map_or(0, |r| r.seed),
        c.incomplete_runs
    );
}
