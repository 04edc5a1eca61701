//! Tours on a real roadmap (issue 5, the paper's Fig. 14 in numbers): per-vehicle tour times with
//! URD, KVRD, KVRD + NEA and the direct min-max mTSP, for m = 2, 4, 8 vehicles.
//!
//! `cargo bench -p sortie-planner --bench regions` (or `cargo xtask bench regions`). Pipeline:
//! `map::load` → `roadmap::build` (et1 from the default error budget) → `paths::all_pairs` over
//! every roadmap node (built-in fixed-wing profile, calm, objective time). Targets are the nodes
//! reachable from and back to the base; the base (launch and return point of every vehicle, every
//! method) is the roadmap node nearest the mission-area centre.
//!
//! Environment: `SORTIE_BENCH_MAP=karhula.osm.pbf` (a file in `data/maps/` or a path),
//! `SORTIE_BENCH_M=2,4,8`, `SORTIE_BENCH_TSP_S=0.5` (per-TSP time limit, URD/KVRD/NEA),
//! `SORTIE_BENCH_MINMAX_S=20` (min-max time limit), `SORTIE_BENCH_NEA_MAX=40` (exchange cap),
//! `SORTIE_BENCH_TD=30` (NEA threshold Td, s), `SORTIE_BENCH_STRIDE=1` (use every k-th node).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use sortie_planner::budget::ErrorBudget;
use sortie_planner::config::Config;
use sortie_planner::map;
use sortie_planner::paths::{self, Objective};
use sortie_planner::roadmap::{self, Roadmap};
use sortie_planner::timing::{VehicleProfile, Wind};
use sortie_planner::tours::{self, Matrix, MinMaxOptions, NeaOptions, NeaResult, TspOptions};

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

fn env_list(name: &str, default: &[usize]) -> Vec<usize> {
    std::env::var(name)
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| default.to_vec())
}

/// The map file: `SORTIE_BENCH_MAP` as a path, else as a name in `data/maps/`.
fn map_path() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/maps");
    match std::env::var("SORTIE_BENCH_MAP") {
        Ok(p) if Path::new(&p).exists() => PathBuf::from(p),
        Ok(name) => dir.join(name),
        Err(_) => dir.join("karhula.osm.pbf"),
    }
}

/// One row of the table: tour time of each vehicle, s, and the wall time of the method.
struct Row {
    method: String,
    times: Vec<f64>,
    seconds: f64,
    note: String,
}

fn print_row(m: usize, r: &Row) {
    let max = r.times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = r.times.iter().copied().fold(f64::INFINITY, f64::min);
    let total: f64 = r.times.iter().sum();
    let each: Vec<String> = r.times.iter().map(|t| format!("{t:.0}")).collect();
    println!(
        "| {m} | {} | {max:.1} | {min:.1} | {:.1} | {total:.1} | {:.1} | {} | {} |",
        r.method,
        max - min,
        r.seconds,
        each.join(" / "),
        r.note
    );
}

/// Region pairs joined by a roadmap edge between two of their nodes (`local` maps a roadmap
/// node to its matrix index, `region_of` a matrix index to its region).
fn edge_adjacency(
    r: &Roadmap,
    local: &[Option<usize>],
    region_of: &[Option<usize>],
) -> Vec<(usize, usize)> {
    let mut pairs = BTreeSet::new();
    for e in &r.edges {
        let (Some(a), Some(b)) = (local[e.a as usize], local[e.b as usize]) else {
            continue;
        };
        if let (Some(p), Some(q)) = (region_of[a], region_of[b])
            && p != q
        {
            pairs.insert((p.min(q), p.max(q)));
        }
    }
    pairs.into_iter().collect()
}

/// Tours of the given regions (NEA with no exchange is exactly "one TSP per region").
fn region_tours(
    mat: &Matrix,
    base: usize,
    regions: Vec<Vec<usize>>,
    opts: &NeaOptions,
) -> NeaResult {
    let depots = vec![Some(base); regions.len()];
    tours::nea(mat, &depots, regions, opts)
}

fn main() {
    let path = map_path();
    let ms = env_list("SORTIE_BENCH_M", &[2, 4, 8]);
    let tsp_s = env_f64("SORTIE_BENCH_TSP_S", 0.5);
    let minmax_s = env_f64("SORTIE_BENCH_MINMAX_S", 20.0);
    let nea_max = env_f64("SORTIE_BENCH_NEA_MAX", 40.0) as usize;
    let td = env_f64("SORTIE_BENCH_TD", 30.0);
    let stride = (env_f64("SORTIE_BENCH_STRIDE", 1.0) as usize).max(1);

    let cfg = Config::default();
    let et1 = ErrorBudget::new(&cfg.budget).expect("default budget").et1();
    let t0 = Instant::now();
    let md = map::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let build = roadmap::build(&md, et1, &cfg.roadmap)
        .unwrap_or_else(|e| panic!("{}: roadmap: {e}", path.display()));
    let r = &build.roadmap;
    let t_roadmap = t0.elapsed().as_secs_f64();

    // Base: the roadmap node nearest the mission-area centre.
    let [w, s, e, n] = md.area;
    let centre = [(w + e) / 2.0, (s + n) / 2.0];
    let base_node = (0..r.nodes.len())
        .min_by(|&a, &b| {
            let d = |i: usize| {
                let p = r.nodes[i].pos;
                (p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)
            };
            d(a).total_cmp(&d(b)).then(a.cmp(&b))
        })
        .expect("roadmap has nodes");
    let mut candidates: Vec<u32> = (0..r.nodes.len())
        .step_by(stride)
        .map(|i| i as u32)
        .collect();
    if !candidates.contains(&(base_node as u32)) {
        candidates.push(base_node as u32);
        candidates.sort_unstable();
    }

    let t1 = Instant::now();
    let tt = paths::all_pairs(
        r,
        &candidates,
        &VehicleProfile::fixed_wing(),
        &Wind::CALM,
        Objective::Time,
    )
    .expect("all pairs");
    let t_paths = t1.elapsed().as_secs_f64();
    let nc = candidates.len();
    let full = Matrix::from_row_major(nc, tt.time.iter().map(|&t| f64::from(t)).collect())
        .expect("travel-time matrix");
    let bi = candidates
        .iter()
        .position(|&v| v as usize == base_node)
        .expect("base is a candidate");
    // Targets: nodes the base reaches and that reach the base back.
    let keep: Vec<usize> = (0..nc)
        .filter(|&i| full.get(bi, i).is_finite() && full.get(i, bi).is_finite())
        .collect();
    let mat = full.sub(&keep);
    let base = keep.iter().position(|&i| i == bi).expect("base kept");
    let nk = keep.len();
    let inf_pairs = (0..nk * nk)
        .filter(|&k| !mat.as_slice()[k].is_finite())
        .count();
    let positions: Vec<[f64; 2]> = keep
        .iter()
        .map(|&i| r.nodes[candidates[i] as usize].pos)
        .collect();
    let mut local = vec![None; r.nodes.len()];
    for (k, &i) in keep.iter().enumerate() {
        local[candidates[i] as usize] = Some(k);
    }
    // Regions are divided over the targets without the base (it belongs to every tour).
    let others: Vec<usize> = (0..nk).filter(|&i| i != base).collect();
    let other_pos: Vec<[f64; 2]> = others.iter().map(|&i| positions[i]).collect();
    let lift = |regions: Vec<Vec<usize>>| -> Vec<Vec<usize>> {
        regions
            .into_iter()
            .map(|g| g.into_iter().map(|i| others[i]).collect())
            .collect()
    };

    println!(
        "## Tours on {} (roadmap {} nodes / {} edges, et1 = {et1:.2} m; {:.1} s roadmap, {:.1} s all-pairs)\n",
        path.file_name().map_or("?".into(), |f| f.to_string_lossy()),
        r.nodes.len(),
        r.edges.len(),
        t_roadmap,
        t_paths
    );
    println!(
        "targets: {nk} of {nc} nodes{} (the rest cannot reach the base or be reached from it), \
         {inf_pairs} unreachable ordered pairs among them; base = roadmap node {base_node} at \
         ({:.0}, {:.0}) m, nearest the area centre ({:.0}, {:.0}); fixed-wing, calm, seed 0\n",
        if stride > 1 {
            format!(" (every {stride}th node)")
        } else {
            String::new()
        },
        r.nodes[base_node].pos[0],
        r.nodes[base_node].pos[1],
        centre[0],
        centre[1],
    );
    println!(
        "| m | method | max s | min s | max − min s | total s | seconds | tour time per vehicle, s | note |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---|---|");

    let tsp = TspOptions {
        time_limit: Duration::from_secs_f64(tsp_s),
        stall_generations: Some(40),
        ..TspOptions::default()
    };
    let no_exchange = NeaOptions {
        td,
        max_exchanges: 0,
        tsp: tsp.clone(),
        ..NeaOptions::default()
    };
    for &m in &ms {
        // URD: equal-area strips across the longer side.
        let t = Instant::now();
        let urd = region_tours(
            &mat,
            base,
            lift(tours::urd(&other_pos, md.area, m)),
            &no_exchange,
        );
        let sizes: Vec<String> = urd.regions.iter().map(|g| g.len().to_string()).collect();
        print_row(
            m,
            &Row {
                method: "URD".into(),
                times: urd.tours.iter().map(|t| t.cost).collect(),
                seconds: t.elapsed().as_secs_f64(),
                note: format!("targets {}", sizes.join("/")),
            },
        );

        // KVRD: k-means, Voronoi cells of the centroids.
        let t = Instant::now();
        let (kregions, _) = tours::kvrd(&other_pos, m, 0);
        let kregions = lift(kregions);
        let kv = region_tours(&mat, base, kregions.clone(), &no_exchange);
        let kv_s = t.elapsed().as_secs_f64();
        let sizes: Vec<String> = kv.regions.iter().map(|g| g.len().to_string()).collect();
        print_row(
            m,
            &Row {
                method: "KVRD".into(),
                times: kv.tours.iter().map(|t| t.cost).collect(),
                seconds: kv_s,
                note: format!("targets {}", sizes.join("/")),
            },
        );

        // KVRD + NEA over the cells that share a roadmap edge.
        let t = Instant::now();
        let mut region_of = vec![None; nk];
        for (k, g) in kregions.iter().enumerate() {
            for &i in g {
                region_of[i] = Some(k);
            }
        }
        let adjacency = edge_adjacency(r, &local, &region_of);
        let opts = NeaOptions {
            td,
            max_exchanges: nea_max,
            adjacency: Some(adjacency.clone()),
            tsp: tsp.clone(),
            ..NeaOptions::default()
        };
        let ne = region_tours(&mat, base, kregions, &opts);
        print_row(
            m,
            &Row {
                method: "KVRD+NEA".into(),
                times: ne.tours.iter().map(|t| t.cost).collect(),
                seconds: t.elapsed().as_secs_f64(),
                note: format!(
                    "{} exchanges, stop {:?}, {} adjacent pairs",
                    ne.exchanges.len(),
                    ne.stop,
                    adjacency.len()
                ),
            },
        );

        // Direct min-max mTSP, every vehicle from the base.
        let t = Instant::now();
        let mm = tours::solve_minmax(
            &mat,
            &vec![base; m],
            &MinMaxOptions {
                time_limit: Duration::from_secs_f64(minmax_s),
                ..MinMaxOptions::default()
            },
        )
        .expect("min-max");
        print_row(
            m,
            &Row {
                method: "min-max".into(),
                times: mm.costs.clone(),
                seconds: t.elapsed().as_secs_f64(),
                note: format!("{} iterations", mm.iterations),
            },
        );
    }
    println!(
        "\nLegend: times are closed-tour flight times from and back to the base, s (turn-aware \
         fixed-wing travel times, targets passed at vmin). URD = equal-area strips, KVRD = k-means \
         Voronoi cells (seed 0), one GA TSP per region ({tsp_s} s limit, stops after 40 stalled \
         generations); KVRD+NEA = node exchange from the KVRD regions (Td = {td} s, at most \
         {nea_max} exchanges, regions adjacent when a roadmap edge joins them; its seconds include \
         the initial KVRD tours); min-max = direct min-max mTSP ({minmax_s} s limit, 4 searches). \
         \"seconds\" is wall time of the method on the shared machine."
    );
}
