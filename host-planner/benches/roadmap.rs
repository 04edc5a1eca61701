//! Roadmap benchmark: per real map, the median over several runs of each stage (buffer,
//! free_space, voronoi, filter) and of the total, the counts before and after filtering, and the
//! process's peak memory. Run with `cargo xtask bench roadmap` (release profile).
//!
//! Set `SORTIE_BENCH_RUNS` to change the number of runs (default 7).

use sortie_planner::budget::ErrorBudget;
use sortie_planner::map;
use sortie_planner::roadmap::{self, RoadmapParams};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../data/maps")
        .join(rel)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

/// CPU time this thread has run, seconds (Linux `/proc/thread-self/schedstat`), so the numbers
/// can be read apart from wall time on a shared, loaded machine.
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

fn main() {
    let runs: usize = std::env::var("SORTIE_BENCH_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(7)
        .max(1);
    let et1 = ErrorBudget::default().et1();
    let params = RoadmapParams::default();
    let only = std::env::var("SORTIE_BENCH_MAP").ok();
    let maps = [
        "prague-bubenec.geojson",
        "leeds-campus.geojson",
        "leeds-campus.osm.pbf",
        "kirchberg.osm",
        "karhula.osm.pbf",
    ];
    println!(
        "roadmap benchmark: et1 = {et1} m, grid {} m, {runs} runs, medians in ms",
        params.grid_m
    );
    println!(
        "{:<24} {:>6} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9} {:>8} {:>7} {:>7} {:>6} {:>6} {:>9}",
        "map",
        "obst",
        "sites",
        "load",
        "buffer",
        "free",
        "voronoi",
        "(sweep)",
        "filter",
        "b->f tot",
        "b->f cpu",
        "vd edges",
        "cand",
        "edges",
        "nodes",
        "split",
        "peak MiB"
    );
    for m in maps {
        if only.as_deref().is_some_and(|o| !m.contains(o)) {
            continue;
        }
        let path = data(m);
        let t = Instant::now();
        let md = match map::load(&path) {
            Ok(md) => md,
            Err(e) => {
                println!("{m:<24} load failed: {e}");
                continue;
            }
        };
        let load_ms = t.elapsed().as_secs_f64() * 1e3;
        let mut stages: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        let mut totals = Vec::new();
        let mut cpu = Vec::new();
        let mut last = None;
        for _ in 0..runs {
            let t = Instant::now();
            let c0 = thread_cpu_s();
            let b = roadmap::build(&md, et1, &params).expect("roadmap builds on the real maps");
            cpu.push((thread_cpu_s() - c0) * 1e3);
            totals.push(t.elapsed().as_secs_f64() * 1e3);
            for (k, v) in &b.stage_ms {
                stages.entry(k.clone()).or_default().push(*v);
            }
            last = Some(b);
        }
        let b = last.expect("runs >= 1");
        let st = |k: &str| median(stages.get(k).cloned().unwrap_or_default());
        println!(
            "{:<24} {:>6} {:>7} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>9.1} {:>9.1} {:>9.1} {:>8} {:>7} {:>7} {:>6} {:>6} {:>9.1}",
            m,
            md.obstacles.len(),
            b.voronoi_sites,
            load_ms,
            st("buffer"),
            st("free_space"),
            st("voronoi"),
            st("voronoi_sweep"),
            st("filter"),
            median(totals),
            median(cpu),
            b.stats.voronoi_edges,
            b.stats.candidates,
            b.stats.edges,
            b.stats.nodes,
            b.stats.split_nodes,
            peak_rss_mib()
        );
    }
    println!(
        "(b->f tot = buffer -> free space -> Voronoi -> filter, the whole roadmap::build, wall;"
    );
    println!(
        " b->f cpu = the same as CPU time of the thread; (sweep) = boostvoronoi's part of voronoi;"
    );
    println!(
        " vd edges = primary finite Voronoi edges, cand = of those in free space and not touching;"
    );
    println!(
        " edges/nodes = final roadmap, split = nodes cutting edges > max_edge_length_m; peak MiB = VmHWM of the process so far)"
    );
    println!("load average at the end: {}", load_average());
}
