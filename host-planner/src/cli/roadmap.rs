//! `sortie roadmap`: map → buffered obstacles → segment Voronoi → filtered roadmap, written as
//! GeoJSON layers, a JSON report and SVG figures like the paper's Fig. 2 (b), (e), (f), (g).

use anyhow::{Context, bail};
use serde_json::{Map, Value, json};
use sortie_planner::budget::ErrorBudget;
use sortie_planner::config::Config;
use sortie_planner::export::geojson::LayerWriter;
use sortie_planner::export::svg::{Canvas, Style};
use sortie_planner::map::{self, LoadOptions, MapData};
use sortie_planner::roadmap::{self, RoadmapBuild};
use std::path::{Path, PathBuf};

/// Arguments of `sortie roadmap`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Map file: .geojson / .json, .osm, or .osm.pbf.
    #[arg(long)]
    map: PathBuf,
    /// TOML configuration (sections [budget], [roadmap]); defaults are the paper's.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Mission area as W,S,E,N in degrees (default: obstacles' bounding box + margin).
    #[arg(long, value_parser = parse_area, allow_hyphen_values = true)]
    area: Option<[f64; 4]>,
    /// Keep every connected component, not only the largest.
    #[arg(long)]
    all_components: bool,
    /// Output directory (created; must be empty or hold only this command's files).
    #[arg(long)]
    out: PathBuf,
}

fn parse_area(s: &str) -> Result<[f64; 4], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("expected W,S,E,N numbers: {e}"))?;
    <[f64; 4]>::try_from(v).map_err(|v| format!("expected 4 numbers W,S,E,N, got {}", v.len()))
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

/// Refuses a directory that holds anything but this command's own files.
fn check_out_dir(dir: &Path) -> anyhow::Result<()> {
    if !dir.exists() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        return Ok(());
    }
    if !dir.is_dir() {
        bail!("--out {} exists and is not a directory", dir.display());
    }
    let mut foreign: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !OUTPUTS.contains(&n.as_str()))
        .collect();
    foreign.sort();
    if !foreign.is_empty() {
        let shown: Vec<&str> = foreign.iter().take(8).map(String::as_str).collect();
        bail!(
            "--out {} is not empty and holds files this command did not write ({}{}); choose another directory",
            dir.display(),
            shown.join(", "),
            if foreign.len() > 8 { ", ..." } else { "" }
        );
    }
    Ok(())
}

/// Runs `sortie roadmap`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = match &args.config {
        Some(p) => Config::from_file(p)?,
        None => Config::default(),
    };
    if args.all_components {
        cfg.roadmap.keep_all_components = true;
    }
    let budget = ErrorBudget::new(&cfg.budget)?;
    let map = map::load_with(
        &args.map,
        &LoadOptions {
            area_lonlat: args.area,
            margin_m: cfg.roadmap.area_margin_m,
        },
    )?;
    check_out_dir(&args.out)?;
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
    let write = |name: &str, text: String| -> anyhow::Result<()> {
        let p = args.out.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))
    };
    write("roadmap.geojson", geojson_layers(&map, &build).to_string())?;
    write(
        "report.json",
        serde_json::to_string_pretty(&report(&args, &cfg, &budget, &map, &build))?,
    )?;
    let figs = figures(&map, &build);
    for (name, svg) in OUTPUTS[2..].iter().zip(figs) {
        write(name, svg)?;
    }
    println!("wrote {} files to {}", OUTPUTS.len(), args.out.display());
    Ok(())
}

fn props(pairs: &[(&str, Value)]) -> Map<String, Value> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

fn round3(v: f64) -> f64 {
    (v * 1e3).round() / 1e3
}

fn geojson_layers(map: &MapData, b: &RoadmapBuild) -> Value {
    let mut w = LayerWriter::new(map.frame);
    for o in &map.obstacles {
        let mut p = o.properties.clone();
        p.insert("id".into(), Value::from(o.id.as_str()));
        w.polygon("obstacle", &o.polygon, p);
    }
    for poly in &b.buffered {
        w.polygon(
            "buffer",
            poly,
            props(&[("buffer_m", json!(round3(b.buffer_distance_m)))]),
        );
    }
    for (i, e) in b.roadmap.edges.iter().enumerate() {
        w.linestring(
            "edge",
            &e.polyline,
            props(&[
                ("id", json!(i)),
                ("a", json!(e.a)),
                ("b", json!(e.b)),
                ("length_m", json!(round3(e.length))),
                ("clearance_m", json!(round3(e.clearance))),
            ]),
        );
    }
    for (i, n) in b.roadmap.nodes.iter().enumerate() {
        w.point(
            "node",
            n.pos,
            props(&[
                ("id", json!(i)),
                ("degree", json!(b.roadmap.adjacency[i].len())),
                ("clearance_m", json!(round3(n.clearance))),
            ]),
        );
    }
    w.finish(props(&[(
        "attribution",
        json!(
            "Derived from the input map; OSM-derived data © OpenStreetMap contributors, ODbL 1.0"
        ),
    )]))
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
    let total: f64 = b.stage_ms.values().sum();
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

/// Figures (b) obstacles, (e) buffer, (f) Voronoi, (g) filtered roadmap.
fn figures(map: &MapData, b: &RoadmapBuild) -> Vec<String> {
    let area = map.area;
    let canvas = || Canvas::new(area, 1200.0);
    let obstacle = Style::fill("#444444");
    let buffer = Style::fill("#f4a259").with_opacity(0.55);
    let frame = Style::stroke("#000000", 1.0);
    let base = |c: &mut Canvas, with_buffer: bool| {
        c.rect(area, frame);
        if with_buffer {
            c.multipolygon(&b.buffered, buffer);
        }
        for o in &map.obstacles {
            c.polygon(&o.polygon, obstacle);
        }
    };
    let mut fb = canvas();
    base(&mut fb, false);
    fb.text_px(
        10.0,
        24.0,
        18.0,
        &format!("(b) obstacles: {}", map.obstacles.len()),
    );
    let mut fe = canvas();
    base(&mut fe, true);
    fe.text_px(
        10.0,
        24.0,
        18.0,
        &format!("(e) buffered by {:.2} m", b.buffer_distance_m),
    );
    let mut ff = canvas();
    base(&mut ff, true);
    for pl in &b.raw_voronoi {
        ff.polyline(pl, Style::stroke("#1f77b4", 0.6));
    }
    ff.text_px(
        10.0,
        24.0,
        18.0,
        &format!("(f) segment Voronoi: {} edges", b.stats.voronoi_edges),
    );
    let mut fg = canvas();
    base(&mut fg, true);
    for e in &b.roadmap.edges {
        fg.polyline(&e.polyline, Style::stroke("#d62728", 1.6));
    }
    for n in &b.roadmap.nodes {
        fg.circle(n.pos, 2.2, Style::fill("#2ca02c"));
    }
    fg.text_px(
        10.0,
        24.0,
        18.0,
        &format!(
            "(g) roadmap: {} nodes, {} edges",
            b.stats.nodes, b.stats.edges
        ),
    );
    vec![fb.finish(), fe.finish(), ff.finish(), fg.finish()]
}
