//! Generated cities (`sortie_planner::map::citygen`), both profiles: 4 vehicles are planned over
//! each city (seed 1) and an issued plan is flown `SORTIE_E2E_CITY_RUNS` times (default 5;
//! seed 2, GPS CEP 2 m, calm air, no gust: `sortie simulate DIR --seed 2`).
//!
//! Every city must end one of two ways: the plan is issued and every run is collision-free,
//! separated and complete (targets the planner cannot serve are listed in the report with the
//! reason); or the plan is refused with the reason. Anything else fails with the seed and the
//! commands that reproduce it.
//!
//! The maps are planned with a map geo-referenced to 2 m (`Nph` = 1, et1 = 9.75 m), as the
//! narrow-street maps of `plan_maps` are, so that streets from 19.5 m wide stay open.

mod plan_common;

use plan_common::temp_dir;
use sortie_planner::map::citygen;
use sortie_planner::plan::{self, PlanInputs, fly};

/// The configuration every city is planned with.
const CONFIG: &str = "[plan]\nsolver_iterations = 6\nimprove_rounds = 100\nregion_tsp_generations = 20\nnea_max_exchanges = 10\n[budget]\nn_ph = 1.0\n";

/// Small cities (41–160 stops), so the test stays short in the debug profile; seed 18 has targets
/// the fixed-wing cannot serve. `cargo xtask bench cities` flies hundreds more.
const FIXED_WING_SEEDS: [u64; 3] = [1, 7, 18];
const MULTIROTOR_SEEDS: [u64; 3] = [1, 7, 10];

fn runs() -> u64 {
    std::env::var("SORTIE_E2E_CITY_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5)
}

/// The shell commands that reproduce a city's plan and flights.
fn reproduce(seed: u64, profile: &str, runs: u64) -> String {
    format!(
        "sortie gen-city --seed {seed} --out city-{seed}.geojson && printf '{}' > city.toml && \
         sortie plan --map city-{seed}.geojson --vehicles 4 --profile {profile} --seed 1 \
         --config city.toml --out city-{seed}-{profile} && sortie simulate \
         city-{seed}-{profile} --runs {runs} --seed 2",
        CONFIG.replace('\n', "\\n")
    )
}

fn check_city(seed: u64, profile: &str) {
    let dir = temp_dir(&format!("city-{seed}-{profile}"));
    let map = dir.join(format!("city-{seed}.geojson"));
    std::fs::write(&map, citygen::generate(seed).to_geojson()).unwrap();
    let config = dir.join("city.toml");
    std::fs::write(&config, CONFIG).unwrap();
    let mut inputs = PlanInputs::new(map, 4);
    inputs.profile = profile.into();
    inputs.config = Some(config);
    inputs.seed = 1;
    let runs = runs();
    let how = reproduce(seed, profile, runs);
    let p = match plan::plan(&inputs) {
        Err(e) => {
            let reason = e.chain();
            assert!(
                !reason.is_empty(),
                "city {seed} {profile}: refused without a reason"
            );
            eprintln!("city {seed} {profile}: refused: {reason}");
            return;
        }
        Ok(p) => p,
    };
    let mut reasons: Vec<String> = p
        .report
        .infeasible_targets
        .iter()
        .map(|t| format!("{:?}", t.reason))
        .collect();
    reasons.sort();
    reasons.dedup();
    let v = fly::fly_plan(&p, fly::FlyOptions::for_plan(&p, runs, 2))
        .unwrap_or_else(|e| panic!("city {seed} {profile}: cannot fly the plan: {e}\n  {how}"));
    eprintln!(
        "city {seed} {profile}: {} targets, {} refused ({}), {runs} runs: {} collided, {} lost \
         separation, {} incomplete, max cross-track {:.1} m",
        p.report.targets_feasible,
        p.report.infeasible_targets.len(),
        reasons.join(", "),
        v.collision_runs,
        v.separation_loss_runs,
        v.incomplete_runs,
        v.max_cross_track_m
    );
    assert!(
        v.collision_runs == 0 && v.separation_loss_runs == 0 && v.incomplete_runs == 0,
        "city {seed} {profile}: of {runs} runs {} collided (min clearance {:.2} m), {} lost \
         separation (min {:?} m), {} incomplete (max cross-track {:.1} m)\n  reproduce: {how}",
        v.collision_runs,
        v.min_clearance_m,
        v.separation_loss_runs,
        v.min_separation_m,
        v.incomplete_runs,
        v.max_cross_track_m
    );
}

#[test]
fn fixed_wing_fleets_fly_generated_cities_or_are_refused() {
    for seed in FIXED_WING_SEEDS {
        check_city(seed, "fixed-wing");
    }
}

#[test]
fn multirotor_fleets_fly_generated_cities_or_are_refused() {
    for seed in MULTIROTOR_SEEDS {
        check_city(seed, "multirotor");
    }
}
