//! Generated-city benchmark: for each profile (fixed-wing, multirotor) and each city seed
//! `0..SORTIE_BENCH_CITIES` (default 300) of `sortie_planner::map::citygen`, plan 4 vehicles
//! (seed 1, a map geo-referenced to 2 m: `Nph` = 1) and fly an issued plan
//! `SORTIE_BENCH_RUNS` times (default 10; seed 2, GPS CEP 2 m, calm air, no gust), as
//! `sortie gen-city --seed N --out city.geojson`, `sortie plan --map city.geojson --vehicles 4
//! --seed 1 --config city.toml` and `sortie simulate DIR --runs 10 --seed 2` do. Cities run in
//! parallel. Run with `cargo xtask bench cities` (release profile).
//!
//! A city passes when its plan is refused with a reason, or when every run is collision-free,
//! separated and complete; the table lists the seeds of every other city.

use rayon::prelude::*;
use sortie_planner::map::citygen;
use sortie_planner::plan::{self, PlanError, PlanInputs, fly};
use std::collections::BTreeMap;

/// The configuration every city is planned with.
const CONFIG: &str = "[plan]\nsolver_iterations = 6\nimprove_rounds = 100\nregion_tsp_generations = 20\nnea_max_exchanges = 10\n[budget]\nn_ph = 1.0\n";

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// What happened to one city.
enum Outcome {
    /// Refused, with the gist of the reason.
    Refused(String),
    /// Planned and flown.
    Flown {
        refused_targets: usize,
        collided: usize,
        lost: usize,
        incomplete: usize,
        max_cross_track_m: f64,
    },
    /// Planned but could not be flown.
    NotFlown(String),
}

/// A refusal in a few words: its kind, or the start of the message.
fn refusal(e: &PlanError) -> String {
    match e.refusal() {
        plan::Refusal::Other => e.chain().chars().take(70).collect(),
        kind => kind.to_string(),
    }
}

fn city(dir: &std::path::Path, seed: u64, profile: &str, runs: u64) -> Outcome {
    let map = dir.join(format!("city-{seed}-{profile}.geojson"));
    let config = dir.join("city.toml");
    if std::fs::write(&map, citygen::generate(seed).to_geojson()).is_err() {
        return Outcome::NotFlown("cannot write the map".into());
    }
    let mut inputs = PlanInputs::new(map.clone(), 4);
    inputs.profile = profile.parse().unwrap_or(plan::ProfileSpec::FixedWing);
    inputs.config = Some(config);
    inputs.seed = 1;
    let out = match plan::plan(&inputs) {
        Err(e) => Outcome::Refused(refusal(&e)),
        Ok(p) => {
            let flown = fly::fly_plan(&p, fly::FlyOptions::for_plan(&p, runs, 2));
            match flown {
                Ok(v) => Outcome::Flown {
                    refused_targets: p.report.infeasible_targets.len(),
                    collided: v.collision_runs,
                    lost: v.separation_loss_runs,
                    incomplete: v.incomplete_runs,
                    max_cross_track_m: v.max_cross_track_m,
                },
                Err(e) => Outcome::NotFlown(e.to_string()),
            }
        }
    };
    let _ = std::fs::remove_file(&map);
    out
}

fn main() {
    let cities = env_u64("SORTIE_BENCH_CITIES", 300);
    let runs = env_u64("SORTIE_BENCH_RUNS", 10);
    let dir = std::env::temp_dir().join(format!("sortie-bench-cities-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    std::fs::write(dir.join("city.toml"), CONFIG).expect("configuration");
    let t0 = std::time::Instant::now();
    println!(
        "{cities} generated cities (seeds 0..{cities}), 4 vehicles, plan seed 1 (Nph = 1), then {runs} runs, seed 2, GPS CEP 2 m, calm air"
    );
    println!();
    println!(
        "| profile | cities | planned | refused (reasons) | runs flown | collision runs | separation-loss runs | incomplete runs | targets refused | max cross-track m | failing seeds |"
    );
    println!("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---|");
    for profile in ["fixed-wing", "multirotor"] {
        let outcomes: Vec<(u64, Outcome)> = (0..cities)
            .into_par_iter()
            .map(|seed| (seed, city(&dir, seed, profile, runs)))
            .collect();
        let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
        let (mut planned, mut flown, mut collided, mut lost, mut incomplete, mut targets) =
            (0, 0, 0, 0, 0, 0);
        let mut cross = 0.0_f64;
        let mut failing: Vec<String> = Vec::new();
        for (seed, o) in &outcomes {
            match o {
                Outcome::Refused(r) => *reasons.entry(r.clone()).or_default() += 1,
                Outcome::NotFlown(e) => {
                    planned += 1;
                    failing.push(format!("{seed} (not flown: {e})"));
                }
                Outcome::Flown {
                    refused_targets,
                    collided: c,
                    lost: l,
                    incomplete: i,
                    max_cross_track_m,
                } => {
                    planned += 1;
                    flown += runs;
                    collided += c;
                    lost += l;
                    incomplete += i;
                    targets += refused_targets;
                    cross = cross.max(*max_cross_track_m);
                    if c + l + i > 0 {
                        failing.push(format!("{seed} ({c}/{l}/{i})"));
                    }
                }
            }
        }
        let refused: usize = reasons.values().sum();
        let reasons: Vec<String> = reasons.iter().map(|(r, n)| format!("{n} {r}")).collect();
        println!(
            "| {profile} | {cities} | {planned} | {refused}{} | {flown} | {collided} | {lost} | {incomplete} | {targets} | {cross:.1} | {} |",
            if reasons.is_empty() {
                String::new()
            } else {
                format!(" ({})", reasons.join("; "))
            },
            if failing.is_empty() {
                "none".into()
            } else {
                failing.join(", ")
            }
        );
    }
    println!();
    println!(
        "Failing seeds are listed as seed (collision / separation-loss / incomplete runs). Reproduce one with `sortie gen-city --seed N --out city.geojson`, then `sortie plan --map city.geojson --vehicles 4 --profile P --seed 1 --config city.toml --out DIR` with city.toml = {CONFIG:?}, then `sortie simulate DIR --runs {runs} --seed 2`. Wall time {:.0} s.",
        t0.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
