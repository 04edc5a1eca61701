//! All-pairs travel-time benchmark: turn-aware Dijkstra with path trees, on 1 and 2 threads.
//!
//! `cargo xtask bench paths` (or `cargo bench -p sortie-planner --bench paths`). Prints one row
//! per (graph, threads): nodes, edges, targets, seconds, peak resident memory (VmHWM, reset
//! before each run through /proc/self/clear_refs) and the matrix's own bytes.
//! `SORTIE_BENCH_SIZES=33,50,74` picks the synthetic grid sides, `SORTIE_BENCH_BUFFERS=13.75,10`
//! the buffers of the Karhula roadmaps, `SORTIE_BENCH_NO_MAP=1` skips Karhula.

use std::time::Instant;

use sortie_planner::budget::ErrorBudget;
use sortie_planner::config::Config;
use sortie_planner::map;
use sortie_planner::paths::{self, Objective, synthetic};
use sortie_planner::roadmap::{self, Roadmap};
use sortie_planner::timing::{VehicleProfile, Wind};

/// Peak resident set size of this process, MiB (Linux), after the last reset.
fn vm_hwm_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// CPU seconds (user + system) this process has used so far, from /proc/self/stat.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Resets the peak RSS counter to the current RSS (Linux ≥ 4.0).
fn reset_hwm() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn run(name: &str, r: &Roadmap, profile: &VehicleProfile, threads: usize) {
    let targets: Vec<u32> = (0..r.nodes.len() as u32).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    reset_hwm();
    let cpu0 = cpu_seconds();
    let start = Instant::now();
    let tt = pool
        .install(|| paths::all_pairs(r, &targets, profile, &Wind::CALM, Objective::Time))
        .expect("all pairs");
    let secs = start.elapsed().as_secs_f64();
    let cpu = match (cpu0, cpu_seconds()) {
        (Some(a), Some(b)) => format!("{:.2}", b - a),
        _ => "n/a".to_string(),
    };
    let hwm = vm_hwm_mib().map_or("n/a".to_string(), |m| format!("{m:.0}"));
    // Touch a path so recovery is part of what is measured to work.
    let ok = tt.path(0, targets.len() - 1).is_some() || tt.time(0, targets.len() - 1).is_none();
    println!(
        "| {name:<28} | {:>6} | {:>6} | {:>6} | {threads:>2} | {secs:>8.3} | {cpu:>7} | {hwm:>8} | {:>8.0} | {:>9} | {} |",
        r.nodes.len(),
        r.edges.len(),
        targets.len(),
        tt.memory_bytes() as f64 / (1024.0 * 1024.0),
        tt.unreachable,
        if ok { "ok" } else { "FAIL" }
    );
    drop(tt);
}

fn main() {
    let sizes: Vec<usize> = std::env::var("SORTIE_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![33, 50, 74]);
    println!(
        "all-pairs turn-aware travel times with path trees, calm, objective time \
         (fixed = fixed-wing, turns restricted by et2; multi = multirotor, every turn allowed)"
    );
    println!(
        "| graph                        |  nodes |  edges | targets| th |  seconds | CPU s | VmHWM MiB | matrix MiB | unreachable | path |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    if std::env::var("SORTIE_BENCH_NO_MAP").is_err() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/maps/karhula.osm.pbf");
        let cfg = Config::default();
        let et1 = ErrorBudget::new(&cfg.budget).expect("default budget").et1();
        let m = map::load(&path).expect("karhula map");
        // The paper's buffer, then thinner buffers for larger roadmaps of the same map.
        let buffers: Vec<f64> = std::env::var("SORTIE_BENCH_BUFFERS")
            .ok()
            .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
            .unwrap_or_else(|| vec![15.75, et1, 10.75, 10.0, 9.75]);
        for buffer in buffers {
            let build = roadmap::build(&m, buffer, &cfg.roadmap).expect("karhula roadmap");
            for profile in [VehicleProfile::fixed_wing(), VehicleProfile::multirotor()] {
                let name = format!("karhula et1={buffer:.2} {}", &profile.name[..5]);
                for threads in [1, 2] {
                    run(&name, &build.roadmap, &profile, threads);
                }
            }
        }
    }
    for side in sizes {
        let r = synthetic::grid(side, side, 40.0, 0.15, (6.0, 20.0), 1);
        let name = format!("grid {side}x{side}");
        for threads in [1, 2] {
            run(&name, &r, &VehicleProfile::fixed_wing(), threads);
        }
    }
}
