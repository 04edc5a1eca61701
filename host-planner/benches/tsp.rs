//! TSP and min-max mTSP benchmark over the TSPLIB instances in `data/tsplib/`.
//!
//! `cargo bench -p sortie-planner --bench tsp` (or `cargo xtask bench tsp`) prints two tables:
//! the single-vehicle TSP (TSPLIB distance) at time limits of 1 s and 10 s with the gap to
//! `OPTIMA.txt`, and the min-max mTSP (depot = node 1, unrounded Euclidean) for M = 2, 3, 5, 7
//! with the gap to the best-known longest tours (LKH-3 min-max, 10 runs).
//!
//! Environment: `SORTIE_BENCH_QUICK=1` runs only eil51 and berlin52 at 1 s;
//! `SORTIE_BENCH_LIMITS=1,10` sets the time limits; `SORTIE_BENCH_PART=tsp|minmax` runs one table.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use sortie_planner::tours::{self, MinMaxOptions, Shape, TspOptions};

const INSTANCES: [&str; 5] = ["eil51", "berlin52", "st70", "eil76", "rat99"];
const VEHICLES: [usize; 4] = [2, 3, 5, 7];

/// Best-known min-max longest tours (issue 5), `None` where none is given.
fn best_known(name: &str, m: usize) -> Option<f64> {
    let row: [f64; 4] = match name {
        "eil51" => [222.73, 159.57, 118.13, 112.07],
        "berlin52" => [4110.21, 3069.59, 2440.92, 2440.92],
        "eil76" => [280.85, 195.72, 142.90, 127.56],
        "rat99" => [665.99, 517.72, 450.46, 436.94],
        _ => return None,
    };
    VEHICLES.iter().position(|&v| v == m).map(|k| row[k])
}

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/tsplib")
}

fn optimum(name: &str) -> Option<f64> {
    let text = std::fs::read_to_string(data_dir().join("OPTIMA.txt")).ok()?;
    text.lines().filter(|l| !l.starts_with('#')).find_map(|l| {
        let mut f = l.split_whitespace();
        (f.next()? == name).then(|| f.next()?.parse().ok())?
    })
}

fn main() {
    let quick = std::env::var("SORTIE_BENCH_QUICK").is_ok_and(|v| v != "0");
    let part = std::env::var("SORTIE_BENCH_PART").unwrap_or_default();
    let limits: Vec<f64> = std::env::var("SORTIE_BENCH_LIMITS")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| if quick { vec![1.0] } else { vec![1.0, 10.0] });
    let names: &[&str] = if quick { &INSTANCES[..2] } else { &INSTANCES };
    let load = |name: &str| {
        let path = data_dir().join(format!("{name}.tsp"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        tours::tsplib::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    };
    if part.is_empty() || part == "tsp" {
        println!(
            "## TSP (TSPLIB distance, seed 0, 4 islands, stops at the limit or after 400 stalled generations)\n"
        );
        println!("| instance | optimum | limit s | length | gap % | seconds | generations |");
        println!("|---|---:|---:|---:|---:|---:|---:|");
        for &name in names {
            let inst = load(name);
            let m = inst.tsplib_matrix();
            let opt = optimum(name);
            for &lim in &limits {
                let opts = TspOptions {
                    shape: Shape::Closed { depot: 0 },
                    time_limit: Duration::from_secs_f64(lim),
                    ..TspOptions::default()
                };
                let t0 = Instant::now();
                let tour = tours::solve_tsp(&m, &opts).expect("valid instance");
                let s = t0.elapsed().as_secs_f64();
                let gap = opt.map_or("-".into(), |o| {
                    format!("{:.2}", 100.0 * (tour.cost - o) / o)
                });
                let o = opt.map_or("-".into(), |o| format!("{o}"));
                println!(
                    "| {name} | {o} | {lim} | {} | {gap} | {s:.3} | {} |",
                    tour.cost, tour.generations
                );
            }
        }
        println!();
    }
    if part.is_empty() || part == "minmax" {
        println!("## Min-max mTSP (depot node 1, unrounded Euclidean, seed 0)\n");
        println!("| instance | M | limit s | longest | best known | gap % | total | seconds |");
        println!("|---|---:|---:|---:|---:|---:|---:|---:|");
        let mut gaps: Vec<f64> = Vec::new();
        for &name in names {
            let inst = load(name);
            let m = inst.euclidean_matrix();
            for &v in &VEHICLES {
                for &lim in &limits {
                    let opts = MinMaxOptions {
                        time_limit: Duration::from_secs_f64(lim),
                        ..MinMaxOptions::default()
                    };
                    let t0 = Instant::now();
                    let sol = tours::solve_minmax(&m, &vec![0; v], &opts).expect("valid instance");
                    let s = t0.elapsed().as_secs_f64();
                    let bk = best_known(name, v);
                    let gap = bk.map(|b| 100.0 * (sol.max_cost - b) / b);
                    if let (Some(g), true) = (gap, lim >= 10.0) {
                        gaps.push(g);
                    }
                    println!(
                        "| {name} | {v} | {lim} | {:.2} | {} | {} | {:.2} | {s:.3} |",
                        sol.max_cost,
                        bk.map_or("-".into(), |b| format!("{b:.2}")),
                        gap.map_or("-".into(), |g| format!("{g:.2}")),
                        sol.total_cost
                    );
                }
            }
        }
        if !gaps.is_empty() {
            let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
            let worst = gaps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            println!(
                "\nmin-max gap at ≥10 s: mean {mean:.2} %, worst {worst:.2} % over {} cases",
                gaps.len()
            );
        }
    }
}
