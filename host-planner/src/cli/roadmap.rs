//! `sortie roadmap`: map → buffered obstacles → segment Voronoi → filtered roadmap, written as
//! GeoJSON layers, a JSON report and SVG figures like the paper's Fig. 2 (b), (e), (f), (g).

use anyhow::Context;
use serde_json::{Value, json};
use sortie_planner::budget::ErrorBudget;
use sortie_planner::config::Config;
use sortie_planner::map::{self, LoadOptions, MapData};
use sortie_planner::plan::output;
use sortie_planner::roadmap::{self, RoadmapBuild};
use std::path::{Path, PathBuf};

/// Arguments of `sortie roadmap`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Map file: .geojson / .json, .osm, or .osm.pbf.
    #[arg(long)]
    map: PathBuf,
    /// TOML configuration (sections `[budget]`, `[roadmap]`); defaults are the paper's.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Mission area as W,S,E,N in degrees (default: obstacles' bounding box + margin).
    #[arg(long, value_parser = super::values::area, allow_hyphen_values = true)]
    area: Option<[f64; 4]>,
    /// Keep every connected component, not only the largest.
    #[arg(long)]
    all_components: bool,
    /// Vehicle profile (`fixed-wing`, `multirotor`, or a TOML file): also compute the turn-aware
    /// travel-time matrix and summarise it in report.json under `travel_times`.
    #[arg(long)]
    profile: Option<String>,
    /// Mean wind for the travel times as `SPEED,FROM_DEG` (m/s; degrees clockwise from north).
    #[arg(long, requires = "profile")]
    wind: Option<sortie_planner::timing::Wind>,
    /// Target points (GeoJSON points, or `lon,lat` lines) instead of every roadmap node.
    #[arg(long, requires = "profile")]
    targets: Option<PathBuf>,
    /// Largest distance a target may be snapped to the roadmap, metres.
    #[arg(long, default_value_t = 100.0, requires = "targets")]
    max_snap: f64,
    /// What the paths minimise: time, distance or energy.
    #[arg(long, default_value = "time", requires = "profile")]
    objective: sortie_planner::paths::Objective,
    /// Largest width or height of the mission area, km (default: the configuration's
    /// `[roadmap] max_extent_km`, 20).
    #[arg(long, value_name = "KM", value_parser = super::values::extent_km)]
    max_extent_km: Option<f64>,
    /// Output folder (created and marked; an existing one must be empty or an earlier
    /// roadmap's).
    #[arg(long)]
    out: PathBuf,
    /// Write into an output folder sortie did not create (only the roadmap's own files are
    /// written; nothing else there is touched).
    #[arg(long)]
    force: bool,
}

/// Files this command writes.
const OUTPUTS: [&str; 6] = [
    "roadmap.geojson",
    "report.json",
    "fig_b_obstacles.svg",
    "fig_e_buffer.svg",
    "fig_f_voronoi.svg",
    "fig_g_roadmap.svg",
];

/// `sortie roadmap`'s folders.
const OWNER: output::Owner = output::Owner {
    command: "roadmap",
    ours: |name| OUTPUTS.contains(&name),
};

/// Runs `sortie roadmap`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut inputs: Vec<(&str, &Path)> = vec![("--map", args.map.as_path())];
    for (flag, p) in [("--config", &args.config), ("--targets", &args.targets)] {
        if let Some(p) = p {
            inputs.push((flag, p.as_path()));
        }
    }
    if let Some(p) = &args.profile {
        inputs.push(("--profile", Path::new(p)));
    }
    // Claim the output folder (refuse a foreign one, create and mark a new one) before any work.
    output::OutputDir::claim_for(&args.out, OWNER, args.force, &inputs, |out| {
        roadmap_into(&args, out)
    })
}

/// Builds the roadmap and writes it into the claimed folder.
fn roadmap_into(args: &Args, out: &output::OutputDir) -> anyhow::Result<()> {
    let mut cfg = match &args.config {
        Some(p) => Config::from_file(p)?,
        None => Config::default(),
    };
    if args.all_components {
        cfg.roadmap.keep_all_components = true;
    }
    let budget = ErrorBudget::new(&cfg.budget)?;
    if let Some(profile) = &args.profile {
        // Refuse a bad profile before the (slow) roadmap build.
        sortie_planner::timing::VehicleProfile::load(profile)?;
    }
    let map = map::load_with(
        &args.map,
        &LoadOptions {
            area_lonlat: args.area,
            margin_m: cfg.roadmap.area_margin_m,
            max_extent_km: args.max_extent_km.unwrap_or(cfg.roadmap.max_extent_km),
        },
    )?;
    let et1 = budget.et1();
    let build = roadmap::build(&map, et1, &cfg.roadmap)
        .with_context(|| format!("roadmap of {}", args.map.display()))?;
    print!("{budget}");
    for w in &map.warnings {
        println!("warning: {w}");
    }
    let s = &build.stats;
    println!(
        "{} obstacles, {} Voronoi sites; Voronoi {} vertices / {} edges; roadmap {} nodes / {} edges in {} component(s)",
        map.obstacles.len(),
        build.voronoi_sites,
        s.voronoi_vertices,
        s.voronoi_edges,
        s.nodes,
        s.edges,
        s.components
    );
    if build.roadmap.edges.is_empty() {
        println!("the roadmap is empty: no edge survives the filters");
    }
    let mut files: Vec<(String, Vec<u8>)> = vec![(
        "roadmap.geojson".into(),
        roadmap::layers::geojson(&map, &build)
            .to_string()
            .into_bytes(),
    )];
    let mut report_json = report(args, &cfg, &budget, &map, &build);
    if let Some(profile) = &args.profile {
        let targets = match &args.targets {
            Some(path) => sortie_planner::paths::report::TargetSource::File {
                path,
                max_snap_m: args.max_snap,
            },
            None => sortie_planner::paths::report::TargetSource::AllNodes,
        };
        let stage = sortie_planner::paths::report::run(
            &build.roadmap,
            &map.frame,
            &build.buffered.0,
            profile,
            args.wind.unwrap_or_default(),
            targets,
            args.objective,
        )?;
        let s = &stage.summary;
        println!(
            "travel times ({}): {} targets, legs {:.1}–{:.1} s (mean {:.1} s), {} unreachable pairs, {} turns refused, {:.0} ms",
            s.profile,
            s.targets,
            s.time_min_s,
            s.time_max_s,
            s.time_mean_s,
            s.unreachable_pairs,
            s.refused_turns,
            stage.search_ms
        );
        report_json["travel_times"] = stage.report_json();
    }
    files.push((
        "report.json".into(),
        serde_json::to_string_pretty(&report_json)?.into_bytes(),
    ));
    let figs = roadmap::layers::figures(&map, &build);
    for (name, svg) in roadmap::layers::FIGURE_FILES.iter().zip(figs) {
        files.push(((*name).to_string(), svg.into_bytes()));
    }
    out.write(&files)?;
    println!("wrote {} files to {}", files.len(), args.out.display());
    Ok(())
}

fn report(
    args: &Args,
    cfg: &Config,
    budget: &ErrorBudget,
    map: &MapData,
    b: &RoadmapBuild,
) -> Value {
    let r = &cfg.roadmap;
    let (_, turns) = roadmap::admissible_turns(
        &b.roadmap,
        r.turn_vmin_mps,
        r.turn_vmax_mps,
        r.turn_amax_mps2,
    );
    let total: f64 = ["buffer", "free_space", "voronoi", "filter"]
        .iter()
        .filter_map(|k| b.stage_ms.get(*k))
        .sum();
    let (w, s) = map.frame.to_lonlat([map.area[0], map.area[1]]);
    let (e, n) = map.frame.to_lonlat([map.area[2], map.area[3]]);
    json!({
        "map": args.map.display().to_string(),
        "obstacles": map.obstacles.len(),
        "warnings": map.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "origin_lonlat": [map.frame.origin_lon(), map.frame.origin_lat()],
        "area_enu_m": map.area,
        "area_lonlat": [w, s, e, n],
        "et1_m": budget.et1(),
        "budget": budget,
        "budget_breakdown": budget.to_string().lines().map(str::trim).collect::<Vec<_>>(),
        "buffer_distance_m": b.buffer_distance_m,
        "grid_m": r.grid_m,
        "arc_max_deviation_m": r.arc_max_deviation_m,
        "voronoi_sites": b.voronoi_sites,
        "nodes": b.stats.nodes,
        "edges": b.stats.edges,
        "components": b.stats.components,
        "filter": b.stats,
        "turns": {
            "profile": {"vmin_mps": r.turn_vmin_mps, "vmax_mps": r.turn_vmax_mps, "amax_mps2": r.turn_amax_mps2},
            "stats": turns,
        },
        "stage_ms": b.stage_ms,
        "total_ms": total,
    })
}
