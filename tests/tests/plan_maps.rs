//! End to end on every map in `data/maps/`: plan 4 vehicles, check the plan independently, and
//! fly it at the error budget's levels.
//!
//! Checks per map: every route keeps at least `et1` from every original obstacle (exact
//! segment distances, 1 cm tolerance), with `et1` computed by the test from the budget formula
//! over its configuration's values (`plan_common::TestBudget`); every feasible target is visited exactly once; no
//! unresolved conflict (re-checked on the timed tracks); every blob decodes; and
//! `SORTIE_E2E_RUNS` (default 100) seeded simulated flights with GPS error (CEP 2 m), the
//! paper's gust and the map error `e_map` have zero collisions and zero losses of separation.
//!
//! Every map is flown with both profiles: multirotors, and the paper's fixed-wing (which cannot
//! fly slower than 5 m/s, so its tours only arrive at a target along an edge it can go on from
//! with a turn the node's clearance allows). Kirchberg's streets are too narrow for any
//! fixed-wing turn; its fixed-wing test checks that the planner refuses with the reason.

mod plan_common;

use plan_common::*;
use sortie_planner::deconflict;
use sortie_planner::plan::fly;
use sortie_planner::schedule::Schedule;

fn check_plan(map: &str, profile: &str) {
    let p = plan_map(map, 4, profile, 7);
    // The buffer every route must keep, from the budget formula over the values the test's
    // configuration sets (not the plan's report, which is checked against it).
    let et1 = budget_for(map).et1();
    assert!(
        (p.report.budget.et1_m - et1).abs() < 1e-3,
        "{map}: the plan buffers by et1 = {} m, the budget formula gives {et1} m",
        p.report.budget.et1_m
    );
    // Routes keep et1 from every original obstacle.
    for s in &p.schedules {
        let line: Vec<[f64; 2]> = s.waypoints.iter().map(|w| [w.pos[0], w.pos[1]]).collect();
        let d = min_distance_to_obstacles(&line, &p.obstacles_enu);
        assert!(
            d >= et1 - 0.01,
            "{map}: vehicle {} passes {d:.3} m from an obstacle (et1 {et1})",
            s.vehicle + 1
        );
    }
    // Every feasible target exactly once.
    let mut visits: Vec<u32> = p.schedules.iter().flat_map(|s| s.visits.clone()).collect();
    assert_eq!(
        visits.len(),
        p.report.targets_feasible,
        "{map}: visit count"
    );
    visits.sort_unstable();
    visits.dedup();
    assert_eq!(
        visits.len(),
        p.report.targets_feasible,
        "{map}: a target visited twice"
    );
    for s in &p.schedules {
        for v in &s.visits {
            let q = p.node_positions[*v as usize];
            let flown = s
                .waypoints
                .iter()
                .any(|w| (w.pos[0] - q[0]).hypot(w.pos[1] - q[1]) < 0.25);
            assert!(
                flown,
                "{map}: vehicle {} claims target {v} it does not fly to",
                s.vehicle + 1
            );
        }
    }
    // A vehicle that cannot stop only reverses where its turning loop fits the node.
    for s in &p.schedules {
        assert_eq!(
            s.tight_uturns,
            0,
            "{map}: vehicle {} has tight U-turns",
            s.vehicle + 1
        );
    }
    // No unresolved conflict.
    assert!(
        p.report.unresolved_conflicts.is_empty(),
        "{map}: unresolved conflicts"
    );
    let tracks: Vec<_> = p.schedules.iter().map(Schedule::track).collect();
    assert!(
        deconflict::all_conflicts(&tracks, &[], p.report.separation).is_empty(),
        "{map}: the final tracks conflict"
    );
    // Blobs decode and carry the routes.
    for (k, b) in p.blobs.iter().enumerate() {
        let m =
            sortie_core::mission::decode(b).unwrap_or_else(|e| panic!("{map}: blob {k}: {e:?}"));
        assert_eq!(usize::from(m.vehicle_id), k);
        assert_eq!(m.route.len(), p.schedules[k].waypoints.len());
    }
    // Simulated flights at the budget's error levels.
    let runs = runs();
    let v = fly::fly_plan(
        &p,
        fly::FlyOptions {
            gust_accel: 0.1,
            e_map_m: budget_for(map).e_map(),
            ..fly::FlyOptions::for_plan(&p, runs, 11)
        },
    )
    .unwrap();
    assert_eq!(
        v.collision_runs, 0,
        "{map}: {} of {runs} runs came within e_map of an obstacle (min clearance {:.2} m)",
        v.collision_runs, v.min_clearance_m
    );
    assert_eq!(
        v.separation_loss_runs, 0,
        "{map}: {} of {runs} runs lost separation (min {:?} m)",
        v.separation_loss_runs, v.min_separation_m
    );
    assert_eq!(v.incomplete_runs, 0, "{map}: incomplete runs");
}

#[test]
fn prague_bubenec_end_to_end() {
    check_plan("prague-bubenec.geojson", "multirotor");
}

#[test]
fn prague_bubenec_fixed_wing_end_to_end() {
    check_plan("prague-bubenec.geojson", "fixed-wing");
}

#[test]
fn leeds_campus_geojson_end_to_end() {
    check_plan("leeds-campus.geojson", "multirotor");
}

#[test]
fn leeds_campus_geojson_fixed_wing_end_to_end() {
    check_plan("leeds-campus.geojson", "fixed-wing");
}

#[test]
fn leeds_campus_pbf_end_to_end() {
    check_plan("leeds-campus.osm.pbf", "multirotor");
}

#[test]
fn leeds_campus_pbf_fixed_wing_end_to_end() {
    check_plan("leeds-campus.osm.pbf", "fixed-wing");
}

#[test]
fn kirchberg_end_to_end() {
    check_plan("kirchberg.osm", "multirotor");
}

#[test]
fn karhula_end_to_end() {
    check_plan("karhula.osm.pbf", "multirotor");
}

#[test]
fn karhula_fixed_wing_end_to_end() {
    check_plan("karhula.osm.pbf", "fixed-wing");
}

#[test]
fn same_input_and_seed_give_identical_blobs_and_report() {
    let a = plan_map("leeds-campus.geojson", 3, "fixed-wing", 42);
    let b = plan_map("leeds-campus.geojson", 3, "fixed-wing", 42);
    assert_eq!(a.blobs, b.blobs);
    let ra = serde_json::to_string(&a.report).unwrap();
    let rb = serde_json::to_string(&b.report).unwrap();
    assert_eq!(ra, rb);
    assert_eq!(a.geojson, b.geojson);
    assert_eq!(a.kml, b.kml);
}

#[test]
fn kirchberg_fixed_wing_is_refused_with_the_reason() {
    // At Nph = 1 every Kirchberg node has under 3.8 m of clearance: no turn a fixed-wing slows
    // for fits (et2 needs the braking room b1 = 3.75 m plus the turn's excursion).
    let dir = temp_dir("kirchberg-fw");
    let mut i =
        sortie_planner::plan::PlanInputs::new(sortie_tests::data_path("maps/kirchberg.osm"), 4);
    i.profile = "fixed-wing".into();
    i.config = Some(config_for("kirchberg.osm", &dir));
    let err = sortie_planner::plan::plan(&i).unwrap_err().chain();
    assert!(err.contains("no feasible target"), "{err}");
    assert!(err.contains("fixed-wing"), "{err}");
    assert!(err.contains("turn or clearance limits"), "{err}");
}

#[test]
fn region_division_plans_visit_every_target_once() {
    for division in [
        sortie_planner::plan::Division::Urd,
        sortie_planner::plan::Division::Kvrd,
    ] {
        let dir = temp_dir(&format!("div-{division:?}"));
        let mut i = sortie_planner::plan::PlanInputs::new(
            sortie_tests::data_path("maps/leeds-campus.geojson"),
            3,
        );
        i.profile = "multirotor".into();
        i.division = division;
        i.config = Some(config_for("leeds-campus.geojson", &dir));
        let p = sortie_planner::plan::plan(&i).unwrap();
        let mut v: Vec<u32> = p.schedules.iter().flat_map(|s| s.visits.clone()).collect();
        let n = v.len();
        v.sort_unstable();
        v.dedup();
        assert_eq!(n, p.report.targets_feasible, "{division:?}");
        assert_eq!(v.len(), n, "{division:?}");
        assert!(p.report.unresolved_conflicts.is_empty());
        assert!(
            p.report.notes.iter().any(|s| s.contains("NEA")),
            "{division:?}"
        );
    }
}
