//! `sortie plan` in a known wind (issue 6): travel times and schedules from the wind triangle,
//! the wind recorded in `report.json` and flown by `sortie simulate <DIR>`, and bad winds
//! refused clearly.
//!
//! Leeds campus (GeoJSON), 3 multirotors, a 4 m/s west wind (from 270°): the plan is valid
//! (every target once, no unresolved conflict, blobs decode) and 20 simulated runs in that
//! steady wind with GPS error (CEP 2 m) and the paper's gust have no collision, no loss of
//! separation, no incomplete run, and every vehicle's flown tour time within 10 % of its
//! planned one: the ground-frame reference is flyable.

mod plan_common;

use std::process::{Command, Output};

use plan_common::*;
use sortie_planner::plan::{self, Plan, PlanError, PlanInputs, fly};
use sortie_planner::timing::Wind;

const MAP: &str = "leeds-campus.geojson";

/// 4 m/s from the west.
const WEST_4: Wind = Wind {
    speed: 4.0,
    from_deg: 270.0,
};

fn leeds_inputs(vehicles: usize, wind: Option<Wind>, tag: &str) -> PlanInputs {
    let dir = temp_dir(tag);
    let mut i = PlanInputs::new(sortie_tests::data_path(&format!("maps/{MAP}")), vehicles);
    i.profile = "multirotor".into();
    i.config = Some(config_for(MAP, &dir));
    i.seed = 7;
    i.wind = wind;
    i
}

/// [`check_plan_valid`], and at most the base is left out of the requested targets.
fn check_valid(p: &Plan, what: &str) {
    check_plan_valid(p, what);
    assert!(
        p.report.targets_feasible + 1 >= p.report.targets_requested,
        "{what}: {} of {} targets infeasible: {:?}",
        p.report.infeasible_targets.len(),
        p.report.targets_requested,
        p.report.infeasible_targets
    );
}

fn fly_options(p: &Plan, wind: &Wind, runs: u64) -> fly::FlyOptions {
    fly::FlyOptions {
        gust_accel: 0.1,
        steady_wind: fly::steady_wind(wind),
        ..fly::FlyOptions::for_plan(p, runs, 11)
    }
}

/// The largest `|flown − planned| / planned` over every vehicle of every run.
fn worst_time_error(p: &Plan, wind: &Wind, runs: u64) -> (f64, String) {
    let world = fly::world(&p.obstacles_enu).unwrap();
    let times = fly::flown_times(p.blobs.clone(), &world, fly_options(p, wind, runs)).unwrap();
    let mut worst = (0.0, String::new());
    for (run, vs) in times.iter().enumerate() {
        for v in vs {
            let e = (v.flown_s - v.planned_s).abs() / v.planned_s;
            if e >= worst.0 {
                worst = (
                    e,
                    format!(
                        "run {run} vehicle {}: flown {:.1} s, planned {:.1} s{}",
                        v.vehicle + 1,
                        v.flown_s,
                        v.planned_s,
                        if v.completed { "" } else { " (incomplete)" }
                    ),
                );
            }
        }
    }
    worst
}

#[test]
fn leeds_multirotors_in_a_west_wind_fly_their_schedules() {
    let p = plan::plan(&leeds_inputs(3, Some(WEST_4), "wind-leeds"))
        .unwrap_or_else(|e| panic!("planning in {WEST_4}: {e}"));
    assert_eq!(p.report.wind, WEST_4, "report.json records the wind");
    let json = serde_json::to_value(&p.report).unwrap();
    assert_eq!(json["wind"]["speed"], 4.0);
    assert_eq!(json["wind"]["from_deg"], 270.0);
    check_valid(&p, "wind 4 m/s from 270°");

    let runs = 20;
    let v = fly::fly_plan(&p, fly_options(&p, &WEST_4, runs)).unwrap();
    assert_eq!(
        v.collision_runs, 0,
        "{} of {runs} runs came within e_map of an obstacle (min clearance {:.2} m)",
        v.collision_runs, v.min_clearance_m
    );
    assert_eq!(
        v.separation_loss_runs, 0,
        "{} of {runs} runs lost separation (min {:?} m)",
        v.separation_loss_runs, v.min_separation_m
    );
    assert_eq!(v.incomplete_runs, 0, "incomplete runs");
    let (err, at) = worst_time_error(&p, &WEST_4, runs);
    eprintln!(
        "wind plan: {runs} runs, min clearance {:.2} m, min separation {:?} m, max cross-track \
         {:.2} m, worst tour-time error {:.2} % ({at})",
        v.min_clearance_m,
        v.min_separation_m,
        v.max_cross_track_m,
        err * 100.0
    );
    assert!(
        err <= 0.10,
        "flown tour time {:.1} % off the plan ({at})",
        err * 100.0
    );
}

#[test]
fn the_wind_changes_the_schedules_and_a_calm_plan_falls_behind_in_it() {
    // The same fleet planned in calm air is timed faster upwind than the vehicle can fly: in
    // the wind it falls behind its reference. (This is what the wind-aware timing prevents;
    // the test above flies the windy plan.)
    let calm = plan::plan(&leeds_inputs(3, None, "wind-calm")).unwrap();
    assert!(calm.report.wind.is_calm());
    let windy = plan::plan(&leeds_inputs(3, Some(WEST_4), "wind-windy")).unwrap();
    assert_ne!(
        calm.report.max_tour_time_s, windy.report.max_tour_time_s,
        "the wind changes the schedules"
    );
    let (calm_err, _) = worst_time_error(&calm, &WEST_4, 4);
    let (windy_err, _) = worst_time_error(&windy, &WEST_4, 4);
    eprintln!(
        "in 4 m/s from 270°: calm plan {:.2} % off its tour times, wind plan {:.2} %; \
         mission time calm {:.1} s, wind {:.1} s",
        calm_err * 100.0,
        windy_err * 100.0,
        calm.report.max_tour_time_s,
        windy.report.max_tour_time_s
    );
    assert!(
        calm_err > windy_err,
        "calm plan {:.1} % off in the wind, windy plan {:.1} %",
        calm_err * 100.0,
        windy_err * 100.0
    );
}

#[test]
fn a_wind_stronger_than_the_vehicle_is_refused_naming_it() {
    let i = leeds_inputs(
        3,
        Some(Wind {
            speed: 50.0,
            from_deg: 90.0,
        }),
        "wind-gale",
    );
    match plan::plan(&i) {
        Err(PlanError::Setup(e)) => {
            let m = e.to_string();
            assert!(
                m.contains("--wind 50,90") && m.contains("unreachable") && m.contains("8.50 m/s"),
                "{m}"
            );
        }
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("a 50 m/s wind was planned"),
    }
    // Just above the planning airspeed (vmax 10 m/s less the 15 % margin) is refused too.
    let i = leeds_inputs(
        3,
        Some(Wind {
            speed: 9.0,
            from_deg: 0.0,
        }),
        "wind-strong",
    );
    assert!(
        matches!(plan::plan(&i), Err(PlanError::Setup(e)) if e.to_string().contains("speed_margin")),
        "a 9 m/s wind against an 8.5 m/s planning airspeed"
    );
}

#[test]
fn a_config_wind_is_used_and_a_bad_one_named() {
    let dir = temp_dir("wind-config");
    let cfg = dir.join("wind.toml");
    std::fs::write(
        &cfg,
        "[plan]\nsolver_iterations = 6\nimprove_rounds = 100\nwind = { speed = 3.0, from_deg = 180.0 }\n",
    )
    .unwrap();
    let mut i = leeds_inputs(2, None, "wind-config-plan");
    i.config = Some(cfg.clone());
    let p = plan::plan(&i).unwrap();
    assert_eq!(
        p.report.wind,
        Wind {
            speed: 3.0,
            from_deg: 180.0
        }
    );
    // --wind overrides it.
    i.wind = Some(WEST_4);
    assert_eq!(plan::plan(&i).unwrap().report.wind, WEST_4);
    std::fs::write(&cfg, "[plan]\nwind = { speed = 3.0, direction = 180.0 }\n").unwrap();
    i.wind = None;
    match plan::plan(&i) {
        Err(e @ PlanError::Input(_)) => {
            let m = e.chain();
            assert!(m.contains("direction") && m.contains("wind.toml"), "{m}")
        }
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("a bad [plan] wind was accepted"),
    }
}

fn run(args: &[&str]) -> Output {
    Command::new(sortie())
        .args(args)
        .output()
        .expect("run sortie")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn cli_plans_in_the_wind_and_simulate_flies_it_by_default() {
    let dir = temp_dir("wind-cli");
    let cfg = config_for(MAP, &dir);
    let map = sortie_tests::data_path(&format!("maps/{MAP}"));
    let out = dir.join("plan");
    let (map_s, cfg_s, out_s) = (
        map.display().to_string(),
        cfg.display().to_string(),
        out.display().to_string(),
    );
    let base = [
        "plan",
        "--map",
        &map_s,
        "--vehicles",
        "3",
        "--profile",
        "multirotor",
        "--config",
        &cfg_s,
        "--out",
        &out_s,
    ];
    // A malformed wind is a usage error (exit code 2) naming the option.
    let o = run(&[&base[..], &["--wind", "abc"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("--wind") && text(&o).contains("SPEED,FROM_DEG"),
        "{}",
        text(&o)
    );
    assert!(!out.exists(), "nothing written on a usage error");
    // A gale is refused with the reason, nothing written.
    let o = run(&[&base[..], &["--wind", "50,90"]].concat());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("no headway"), "{}", text(&o));
    assert!(
        !out.join("report.json").exists(),
        "nothing written on an error"
    );
    // 4 m/s from the west: planned, recorded, and flown by default.
    let o = run(&[&base[..], &["--wind", "4,270"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("wind: 4 m/s from 270°"), "{}", text(&o));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["wind"]["speed"], 4.0);
    assert_eq!(report["wind"]["from_deg"], 270.0);
    let o = run(&["simulate", &out_s, "--runs", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("steady wind 4 m/s from 270° (the plan's)"),
        "{}",
        text(&o)
    );
    // --wind overrides the plan's wind.
    let o = run(&["simulate", &out_s, "--runs", "1", "--wind", "2,90"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("steady wind 2 m/s from 90° (--wind)"),
        "{}",
        text(&o)
    );
}

/// A plan is issued for a wind only if the fleet holds its corridors in it: either the plan is
/// refused naming the wind and what went wrong, or it records the flights it passed and a
/// fresh campaign (other seeds, with the paper's gust) in that wind is safe and complete too.
#[test]
fn a_fixed_wing_plan_in_wind_is_flown_safely_or_refused() {
    for (wind, tag) in [
        (WEST_4, "wind-fw-west4"),
        (
            Wind {
                speed: 6.0,
                from_deg: 225.0,
            },
            "wind-fw-sw6",
        ),
    ] {
        let mut i = leeds_inputs(4, Some(wind), tag);
        i.profile = "fixed-wing".into();
        i.seed = 1;
        match plan::plan(&i) {
            Err(e @ PlanError::WindNotHeld { .. }) => {
                let m = e.chain();
                let arg = format!("--wind {},{}", wind.speed, wind.from_deg);
                assert!(
                    m.contains(&arg) && m.contains("cannot hold its corridors"),
                    "{m}"
                );
                if let PlanError::WindNotHeld {
                    runs,
                    collided,
                    lost,
                    incomplete,
                    ..
                } = e
                {
                    assert_eq!(runs, plan::WIND_CHECK_RUNS);
                    assert!(
                        collided + lost + incomplete > 0,
                        "refused without a failure"
                    );
                }
            }
            Err(e) => panic!("{wind}: unexpected error {}", e.chain()),
            Ok(p) => {
                let check = p
                    .report
                    .wind_check
                    .as_ref()
                    .expect("the wind check is recorded");
                assert_eq!(check.wind, wind);
                assert_eq!(check.runs, plan::WIND_CHECK_RUNS);
                let v = fly::fly_plan(&p, fly_options(&p, &wind, 8)).unwrap();
                assert_eq!(
                    (v.collision_runs, v.separation_loss_runs, v.incomplete_runs),
                    (0, 0, 0),
                    "{wind}: an issued plan failed in its wind"
                );
            }
        }
    }
}
