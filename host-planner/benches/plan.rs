//! Plan benchmark: wall time of every stage of `sortie plan` (median over runs) for 4 vehicles on
//! each real map and 16 (and 8) on the largest (Karhula), plus simulation runs per second of the
//! resulting fleet. Run with `cargo xtask bench plan` (release profile).
//!
//! Configurations: Prague Bubeneč and Kirchberg with `Nph` = 1 (their streets close under the
//! paper's 13.75 m buffer), the others with the paper's budget; the default solver budget.
//! `SORTIE_BENCH_RUNS` sets the runs per case (default 3); `SORTIE_BENCH_PROFILE` the vehicle
//! profile (default `multirotor`).

use std::path::PathBuf;
use std::time::Instant;

use sortie_planner::plan::{self, PlanInputs, fly};

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../data/maps")
        .join(rel)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let runs: usize = std::env::var("SORTIE_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let profile = std::env::var("SORTIE_BENCH_PROFILE").unwrap_or_else(|_| "multirotor".into());
    let tmp = std::env::temp_dir().join(format!("sortie-bench-plan-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).expect("temp dir");
    let cfg_small = tmp.join("nph1.toml");
    std::fs::write(&cfg_small, "[budget]\nn_ph = 1.0\n").expect("config");
    let cases: &[(&str, usize)] = &[
        ("prague-bubenec.geojson", 4),
        ("leeds-campus.geojson", 4),
        ("kirchberg.osm", 4),
        ("karhula.osm.pbf", 4),
        ("karhula.osm.pbf", 8),
        ("karhula.osm.pbf", 16),
    ];
    println!("sortie plan, profile {profile}, median of {runs} run(s), milliseconds per stage");
    let mut header = false;
    for &(map, m) in cases {
        let mut inputs = PlanInputs::new(data(map), m);
        inputs.profile = profile.parse().unwrap_or(plan::ProfileSpec::Multirotor);
        if map.starts_with("prague") || map.starts_with("kirchberg") {
            inputs.config = Some(cfg_small.clone());
        }
        let mut stage_runs: Vec<Vec<(String, f64)>> = Vec::new();
        let mut last = None;
        let mut failure = None;
        for _ in 0..runs {
            let t = Instant::now();
            match plan::plan(&inputs) {
                Ok(p) => {
                    let mut st: Vec<(String, f64)> = p
                        .timings
                        .stage_ms
                        .iter()
                        .map(|(s, ms)| (s.name().to_string(), *ms))
                        .collect();
                    st.push(("total".into(), t.elapsed().as_secs_f64() * 1e3));
                    stage_runs.push(st);
                    last = Some(p);
                }
                Err(e) => {
                    failure = Some(e.chain());
                    break;
                }
            }
        }
        if let Some(e) = failure {
            println!("{map:<24} m={m:<3} FAILED: {e}");
            continue;
        }
        let names: Vec<String> = stage_runs[0].iter().map(|(n, _)| n.clone()).collect();
        if !header {
            print!("{:<24} {:>4} {:>6}", "map", "m", "nodes");
            for n in &names {
                print!(" {:>12}", n.split('+').next().unwrap_or(n));
            }
            println!(" {:>10} {:>8}", "sim run/s", "mission s");
            header = true;
        }
        let p = last.expect("a plan");
        print!("{map:<24} {m:>4} {:>6}", p.report.roadmap_nodes);
        for (i, _) in names.iter().enumerate() {
            print!(
                " {:>12.1}",
                median(stage_runs.iter().map(|r| r[i].1).collect())
            );
        }
        // Simulation throughput of this fleet.
        let sims = 16;
        let t = Instant::now();
        let v = fly::fly_plan(
            &p,
            fly::FlyOptions {
                gust_accel: 0.1,
                ..fly::FlyOptions::for_plan(&p, sims, 1)
            },
        )
        .expect("simulation");
        let rate = sims as f64 / t.elapsed().as_secs_f64();
        println!(
            " {rate:>10.1} {:>8.1}   (collisions {}, LoS {})",
            p.report.max_tour_time_s, v.collision_runs, v.separation_loss_runs
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
