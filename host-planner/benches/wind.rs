//! Wind benchmark: does a fleet planned for a steady wind fly safely in it, or is the wind
//! refused? For each vehicle profile, map, wind speed and direction (8 directions, 45° apart)
//! `sortie plan` plans 4 vehicles (seed 1) in that wind, with its own wind check; an issued plan
//! is then flown `SORTIE_BENCH_WIND_RUNS` times (default 20, seed 2, GPS CEP 2 m, no gust) in
//! the same wind over the true buildings, as `sortie simulate DIR --runs 20 --seed 2` does.
//! Run with `cargo xtask bench wind` (release profile).
//!
//! `SORTIE_BENCH_WIND_PROFILES` (default `fixed-wing,multirotor`) and
//! `SORTIE_BENCH_WIND_SPEEDS` (default `0,2,4,6` for the fixed-wing, `0,2,4,6,8` for the
//! multirotor) narrow the sweep.

use std::path::PathBuf;

use sortie_planner::plan::{self, PlanError, PlanInputs, fly};
use sortie_planner::timing::Wind;

const MAPS: [&str; 3] = [
    "leeds-campus.geojson",
    "prague-bubenec.geojson",
    "karhula.osm.pbf",
];
const DIRECTIONS: [f64; 8] = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0];

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../data/maps")
        .join(rel)
}

fn env_list(name: &str) -> Option<Vec<String>> {
    std::env::var(name)
        .ok()
        .map(|s| s.split(',').map(|x| x.trim().to_owned()).collect())
}

/// A refusal in a few words: the stage that refused and the gist.
fn refusal(e: &PlanError) -> String {
    match e {
        PlanError::WindNotHeld {
            runs,
            collided,
            lost,
            incomplete,
            ..
        } => format!("refused: wind check ({collided}/{lost}/{incomplete} of {runs})"),
        PlanError::Conflicts { count, .. } => format!("refused: {count} conflict(s)"),
        other => match other.refusal() {
            plan::Refusal::Other => {
                let short: String = other.chain().chars().take(60).collect();
                format!("refused: {short}")
            }
            kind => format!("refused: {kind}"),
        },
    }
}

fn main() {
    let runs: u64 = std::env::var("SORTIE_BENCH_WIND_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let profiles = env_list("SORTIE_BENCH_WIND_PROFILES")
        .unwrap_or_else(|| vec!["fixed-wing".into(), "multirotor".into()]);
    println!(
        "4 vehicles, plan seed 1 (with its {}-run wind check), then {runs} runs, seed 2, GPS CEP 2 m, steady wind",
        plan::WIND_CHECK_RUNS
    );
    println!();
    println!(
        "| profile | map | wind m/s | from ° | plan | collision runs | separation-loss runs | incomplete runs | max cross-track m | min clearance m |"
    );
    println!("|---|---|---:|---:|---|---:|---:|---:|---:|---:|");
    for profile in &profiles {
        let default_speeds = if profile == "multirotor" {
            "0,2,4,6,8"
        } else {
            "0,2,4,6"
        };
        let speeds: Vec<f64> = env_list("SORTIE_BENCH_WIND_SPEEDS")
            .unwrap_or_else(|| default_speeds.split(',').map(str::to_owned).collect())
            .iter()
            .filter_map(|s| s.parse().ok())
            .collect();
        for map in MAPS {
            for &speed in &speeds {
                for &from_deg in &DIRECTIONS {
                    if speed == 0.0 && from_deg != 0.0 {
                        continue;
                    }
                    let wind = Wind { speed, from_deg };
                    let mut inputs = PlanInputs::new(data(map), 4);
                    inputs.profile = profile.parse().unwrap_or(plan::ProfileSpec::FixedWing);
                    inputs.seed = 1;
                    inputs.wind = Some(wind);
                    let row = match plan::plan(&inputs) {
                        Err(e) => format!("{} | | | | | |", refusal(&e)),
                        Ok(p) => {
                            let flown = fly::fly_plan(
                                &p,
                                fly::FlyOptions {
                                    steady_wind: fly::steady_wind(&wind),
                                    ..fly::FlyOptions::for_plan(&p, runs, 2)
                                },
                            );
                            match flown {
                                Ok(v) => format!(
                                    "issued | {} | {} | {} | {:.1} | {:.1} |",
                                    v.collision_runs,
                                    v.separation_loss_runs,
                                    v.incomplete_runs,
                                    v.max_cross_track_m,
                                    v.min_clearance_m
                                ),
                                Err(e) => format!("issued; not flown: {e} | | | | | |"),
                            }
                        }
                    };
                    println!("| {profile} | {map} | {speed} | {from_deg} | {row}");
                }
            }
        }
    }
}
