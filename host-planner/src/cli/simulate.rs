//! `sortie simulate <BLOB>...`: fly mission blobs together in the simulation harness and print
//! the metrics. Thin: decoding is `sortie_core`, flying and reporting are `sortie_sim`.
//!
//! `sortie simulate <DIR>`: a plan directory from `sortie plan` — the fleet from its
//! `vehicle-<k>.sortie` blobs, the true obstacles from its `plan.geojson`, the plan's wind
//! (`report.json`) as the steady wind unless `--wind` overrides it, GPS error (`--cep`),
//! the paper's gust and the map error at the error budget's levels, `--runs N` seeded runs in
//! parallel (`sortie_planner::plan::fly`). A run *collides* when a vehicle comes closer than
//! `e_map` to a mapped obstacle (the true one may be `e_map` closer); a *loss of separation* is
//! two airborne vehicles closer than the blobs' onboard separation minimum. Exit code 1 when
//! any run collides or loses separation.
//!
//! `--trace FILE` writes the flown tracks and events as GeoJSON
//! ([`sortie_planner::export::trace_geojson`]): in DIR mode of runs `0..--trace-runs` (replays
//! of the campaign's runs with the same seeds), converted to lon/lat with the plan's frame; in
//! BLOB mode of the one run, each vehicle converted with the geographic origin its blob carries
//! (a hand-built blob with origin 0°, 0° lands at 0°N 0°E). An existing FILE is refused unless
//! `--force`; the file is written to a temporary name and renamed into place.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use sortie_planner::export::trace_geojson::{TraceContext, TracedRun, trace_geojson};
use sortie_planner::map::Frame;
use sortie_planner::plan::output;
use sortie_sim::{Fleet, GpsConfig, GustConfig, SimConfig, TraceConfig, WindConfig, World, report};

/// Arguments of `sortie simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Mission blobs to fly together (one per vehicle), or one plan directory.
    #[arg(required = true, value_name = "BLOB|DIR")]
    blobs: Vec<PathBuf>,
    /// Plan-directory mode: number of seeded runs, in parallel (at least 1).
    #[arg(long, default_value_t = 20, value_parser = super::values::runs)]
    runs: u64,
    /// Seed of every random stream (GPS error, gust sides, turbulence).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print the metrics as JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Steady wind: speed in m/s and the direction it blows from, degrees clockwise from north.
    #[arg(long, value_name = "SPEED,DIR_DEG")]
    wind: Option<sortie_planner::timing::Wind>,
    /// Add the paper's persistent perpendicular gust (0.1 m/s² for 5 s, every 20 s from t = 10 s,
    /// alternating sides).
    #[arg(long)]
    gust: bool,
    /// GPS circular error probable, m (0 = perfect position).
    #[arg(long, default_value_t = 2.0, value_name = "M")]
    cep: f64,
    /// Write the flown tracks (one LineString per run and vehicle, [lon, lat, alt]) and the
    /// events (state changes, alarms, failsafes, collisions, losses of separation) as GeoJSON.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Sampling interval of the trace, seconds of mission time (rounded to control periods).
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 1.0,
        requires = "trace",
        allow_negative_numbers = true
    )]
    trace_every: f64,
    /// Plan-directory mode: trace runs 0..N of the campaign.
    #[arg(long, value_name = "N", default_value_t = 1, requires = "trace")]
    trace_runs: u64,
    /// Overwrite an existing trace FILE (never an input).
    #[arg(long, requires = "trace")]
    force: bool,
    /// Plan-directory mode: fly the blobs that are there even when some are missing or come
    /// from another plan.
    #[arg(long)]
    partial: bool,
    /// Plan-directory mode: fly `sortie verify`'s scenario at scale S (every error source at S
    /// times its budget, one vehicle and one link lost) instead of the budget-level runs;
    /// `--cep`, `--gust` do not apply.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    scale: Option<f64>,
    /// With --scale: fly only flight I of the campaign with base seed --seed (a replay of
    /// `sortie verify`'s flight I), with --trace if given.
    #[arg(long, value_name = "I", requires = "scale")]
    run: Option<u64>,
    #[command(flatten)]
    model: super::verify::ModelArgs,
}

/// Refuses a trace target that cannot or must not be written, before any work is done.
fn check_trace_target(path: &Path, force: bool) -> anyhow::Result<()> {
    let shown = path.display();
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => bail!("--trace {shown}: is a directory, not a file"),
        Ok(_) if !force => bail!(
            "--trace {shown}: the file already exists; refusing to overwrite it (pass --force to \
             replace it)"
        ),
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => bail!("--trace {shown}: {e}"),
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !parent.is_dir() {
        bail!(
            "--trace {shown}: directory {} does not exist",
            parent.display()
        );
    }
    if path.file_name().is_none() {
        bail!("--trace {shown}: not a file name");
    }
    Ok(())
}

/// Refuses a trace file that is one of the inputs: a blob, or a file of the plan folder.
fn check_trace_not_input(path: &Path, inputs: &[PathBuf], dir_mode: bool) -> anyhow::Result<()> {
    let mut files: Vec<PathBuf> = Vec::new();
    if dir_mode {
        let dir = &inputs[0];
        for entry in std::fs::read_dir(dir)
            .with_context(|| format!("{}: cannot list the plan folder", dir.display()))?
            .flatten()
        {
            files.push(entry.path());
        }
    } else {
        files.extend(inputs.iter().cloned());
    }
    let flag = if dir_mode { "plan file" } else { "BLOB" };
    let given: Vec<(&str, &Path)> = files.iter().map(|p| (flag, p.as_path())).collect();
    output::check_not_input(path, &given).map_err(|e| anyhow::anyhow!("--trace: {e}"))?;
    Ok(())
}

/// Warns when blobs flown together do not look like one plan (fleet size, vehicle numbers,
/// origin): they are flown anyway, as asked.
fn warn_mixed_blobs(names: &[String], missions: &[sortie_core::mission::Mission]) {
    let Some(first) = missions.first() else {
        return;
    };
    for (name, m) in names.iter().zip(missions) {
        if usize::from(m.fleet_size) != missions.len() {
            eprintln!(
                "warning: {name}: a blob of a fleet of {}, flown with {} blob(s)",
                m.fleet_size,
                missions.len()
            );
        }
        if m.origin != first.origin {
            eprintln!(
                "warning: {name}: its mission origin differs from {}'s (another plan or map)",
                names[0]
            );
        }
    }
}

/// Writes the trace of `runs` to `path` via a temporary file in the same directory and a
/// rename; reports what was written on stderr (`--json`) or stdout.
fn write_trace(
    path: &Path,
    force: bool,
    runs: &[TracedRun],
    ctx: &TraceContext<'_>,
    json: bool,
) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let (text, counts) = trace_geojson(runs, ctx);
    // Checked before the flights; checked again in case the file appeared meanwhile.
    check_trace_target(path, force)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, text.as_bytes())
        .with_context(|| format!("--trace: cannot write {}", tmp.display()))?;
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        bail!("--trace {}: cannot rename into place: {e}", path.display());
    }
    let ms = 1e3 * t0.elapsed().as_secs_f64();
    let line = format!(
        "trace: {} ({} track(s), {} samples, {} events; {} bytes) written in {ms:.1} ms",
        path.display(),
        counts.tracks,
        counts.samples,
        counts.events,
        text.len()
    );
    if json {
        eprintln!("{line}");
    } else {
        println!("{line}");
    }
    Ok(())
}

/// The frame of a blob's geographic origin.
fn origin_frame(m: &sortie_core::Mission) -> Frame {
    Frame::new(
        f64::from(m.origin.lon_e7) * 1e-7,
        f64::from(m.origin.lat_e7) * 1e-7,
    )
}

/// Runs `sortie simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.cep.is_finite() && args.cep >= 0.0) {
        bail!(
            "--cep {}: must be a non-negative number of metres",
            args.cep
        );
    }
    let dir_mode = args.blobs.len() == 1 && args.blobs[0].is_dir();
    if let Some(path) = &args.trace {
        if !(args.trace_every.is_finite() && args.trace_every > 0.0) {
            bail!(
                "--trace-every {}: must be a positive number of seconds",
                args.trace_every
            );
        }
        if args.trace_runs == 0 {
            bail!("--trace-runs 0: trace at least one run");
        }
        if dir_mode && args.trace_runs > args.runs {
            bail!(
                "--trace-runs {}: more than the {} run(s) of --runs",
                args.trace_runs,
                args.runs
            );
        }
        if !dir_mode && args.trace_runs > 1 {
            bail!(
                "--trace-runs {}: blobs are flown once (seed --seed); trace more runs of a plan \
                 directory with --runs",
                args.trace_runs
            );
        }
        check_trace_target(path, args.force)?;
        check_trace_not_input(path, &args.blobs, dir_mode)?;
    }
    let model_set = args.model.no_gps_events
        || args.model.no_turbulence
        || args.model.no_vehicle_loss
        || args.model.no_lost_link;
    if args.scale.is_none() && model_set {
        bail!(
            "--no-gps-events, --no-turbulence, --no-vehicle-loss and --no-lost-link need --scale"
        );
    }
    if args.scale.is_some() && !dir_mode {
        bail!("--scale flies a plan directory (`sortie simulate DIR --scale S`), not blobs");
    }
    if let Some(scale) = args.scale {
        return simulate_scenario(&args, scale);
    }
    if dir_mode {
        return simulate_dir(&args);
    }
    let names: Vec<String> = args.blobs.iter().map(|p| p.display().to_string()).collect();
    let mut blobs = Vec::with_capacity(args.blobs.len());
    let mut missions = Vec::with_capacity(args.blobs.len());
    for path in &args.blobs {
        let (bytes, mission) = sortie_planner::plan::fly::read_blob(path)?;
        blobs.push(bytes);
        missions.push(mission);
    }
    warn_mixed_blobs(&names, &missions);
    let config = SimConfig {
        seed: args.seed,
        wind: WindConfig {
            gust: args.gust.then_some(GustConfig::PAPER),
            ..args.wind.map_or_else(WindConfig::default, |w| {
                WindConfig::from_speed_direction(w.speed, w.from_deg)
            })
        },
        gps: GpsConfig {
            cep: args.cep,
            ..GpsConfig::default()
        },
        ..SimConfig::default()
    };
    let fleet = Fleet::from_blobs(blobs, sortie_sim::fleet::DEFAULT_CROSS_TRACK_CAP).map_err(
        |e| match e.index().and_then(|i| names.get(i)) {
            Some(name) => anyhow::anyhow!("{name}: {e}"),
            None => anyhow::anyhow!("{e}"),
        },
    )?;
    let world = World::empty();
    let metrics = match &args.trace {
        None => sortie_sim::run(&fleet, &world, &config),
        Some(path) => {
            let tc = TraceConfig {
                every: args.trace_every,
                collision_clearance: 0.0,
                separation: fleet
                    .missions()
                    .map(|m| f64::from(m.failsafe.separation))
                    .fold(f64::INFINITY, f64::min),
            };
            let (metrics, trace) = sortie_sim::run_traced(&fleet, &world, &config, &tc)?;
            let frames: Vec<Frame> = fleet.missions().map(origin_frame).collect();
            let run = TracedRun {
                run: 0,
                metrics: metrics.clone(),
                trace,
            };
            let ctx = TraceContext {
                frames: &frames,
                files: &names,
                obstacles: !world.obstacles().is_empty(),
            };
            write_trace(
                path,
                args.force,
                std::slice::from_ref(&run),
                &ctx,
                args.json,
            )?;
            metrics
        }
    };
    if args.json {
        let out = serde_json::json!({
            "files": names,
            "config": config,
            "obstacles": world.obstacles().len(),
            "metrics": metrics,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print!(
            "{}",
            report::metrics_table(&metrics, &names, !world.obstacles().is_empty())
        );
    }
    Ok(())
}

/// `sortie simulate <DIR> --scale S`: flights of `sortie verify`'s campaign (all of `--runs`,
/// or `--run I` alone), through the same engine.
fn simulate_scenario(args: &Args, scale: f64) -> anyhow::Result<()> {
    use sortie_planner::plan::verify::Campaign;
    let dir = &args.blobs[0];
    let d = super::verify::load_plan(dir, args.partial)?;
    let wind = super::verify::steady_wind(args.wind, d.wind);
    let (first, count) = match args.run {
        Some(i) => (i, 1),
        None => (0, args.runs),
    };
    if args.trace.is_some() && args.run.is_none() && args.runs > 1 {
        bail!("--scale --trace: trace one flight, chosen with --run I");
    }
    let flights = first.checked_add(count).context("--run: too large")?;
    let options = args.model.options(flights, scale, args.seed, wind);
    let campaign = Campaign::new(d.blobs, &d.obstacles_enu, options)?;
    let t0 = Instant::now();
    let records: Vec<_> = if let Some(path) = &args.trace {
        let (record, run) = campaign.traced(first, args.trace_every)?;
        let frames = vec![d.frame; campaign.fleet().len()];
        let ctx = TraceContext {
            frames: &frames,
            files: &[],
            obstacles: true,
        };
        write_trace(
            path,
            args.force,
            std::slice::from_ref(&run),
            &ctx,
            args.json,
        )?;
        vec![record]
    } else {
        use rayon::prelude::*;
        (first..flights)
            .into_par_iter()
            .map(|i| campaign.flight(i))
            .collect()
    };
    let secs = t0.elapsed().as_secs_f64();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&records)?);
    } else {
        println!(
            "{}: {} flight(s) of the verification scenario at S = {scale} (seed {}) in {secs:.2} s",
            dir.display(),
            records.len(),
            args.seed
        );
        for r in &records {
            println!(
                "  flight {:>6} seed {:>20}: true clearance {:>7.2} m (vehicle {} at {}), separation {}, lost vehicle {}, lost link {}{}{}",
                r.index,
                r.seed,
                r.min_clearance,
                r.min_clearance_vehicle,
                r.min_clearance_t
                    .map_or("–".into(), |t| format!("{t:.1} s")),
                r.min_separation
                    .map_or("n/a".into(), |s| format!("{s:.2} m")),
                r.lost_vehicle.map_or("–".into(), |k| k.to_string()),
                r.lost_link_vehicle.map_or("–".into(), |k| k.to_string()),
                if r.contact_t.is_some() {
                    ", CONTACT"
                } else {
                    ""
                },
                if r.incomplete { ", incomplete" } else { "" },
            );
        }
    }
    let contacts = records.iter().filter(|r| r.contact_t.is_some()).count();
    let losses = records.iter().filter(|r| r.separation_loss).count();
    if contacts > 0 || losses > 0 {
        bail!("{contacts} flight(s) touched a true obstacle and {losses} lost separation");
    }
    Ok(())
}

/// `sortie simulate <DIR>`.
fn simulate_dir(args: &Args) -> anyhow::Result<()> {
    use sortie_planner::plan::fly;
    let dir = &args.blobs[0];
    let d = super::verify::load_plan(dir, args.partial)?;
    let world = fly::world(&d.obstacles_enu)?;
    // The steady wind: `--wind`, else the wind the plan was made for (report.json), else calm.
    let (steady_wind, wind_from) = match (args.wind, d.wind) {
        (Some(w), _) => (
            WindConfig::from_speed_direction(w.speed, w.from_deg).steady,
            format!("{w} (--wind)"),
        ),
        (None, Some(w)) if !w.is_calm() => (fly::steady_wind(&w), format!("{w} (the plan's)")),
        _ => ([0.0; 3], "calm".to_string()),
    };
    let fleet = fly::fleet(d.blobs)?;
    let trace = args
        .trace
        .as_ref()
        .map(|_| (args.trace_runs, args.trace_every));
    fly::check_campaign(&fleet, args.runs, trace)?;
    let options = fly::FlyOptions {
        runs: args.runs,
        seed: args.seed,
        gps_cep_m: args.cep,
        gust_accel: GustConfig::PAPER.accel,
        steady_wind,
        e_map_m: d.e_map_m,
        separation_m: d.separation_m,
    };
    let t0 = Instant::now();
    let v = fly::fly_fleet(&fleet, &world, options);
    let secs = t0.elapsed().as_secs_f64();
    // The trace is written before the verdict: it matters most when a run went wrong.
    if let Some(path) = &args.trace {
        let runs = fly::trace_runs(&fleet, &world, options, args.trace_runs, args.trace_every)?;
        let frames = vec![d.frame; fleet.len()];
        let ctx = TraceContext {
            frames: &frames,
            files: &[],
            obstacles: !world.obstacles().is_empty(),
        };
        write_trace(path, args.force, &runs, &ctx, args.json)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "{}: {} runs in {secs:.2} s ({:.1} runs/s, {:.2e} vehicle-steps/s)",
            dir.display(),
            args.runs,
            args.runs as f64 / secs.max(1e-9),
            v.vehicle_steps as f64 / secs.max(1e-9)
        );
        println!("  steady wind {wind_from}");
        println!(
            "  collisions (closer than e_map = {:.2} m to a mapped obstacle): {} run(s)",
            d.e_map_m, v.collision_runs
        );
        println!(
            "  losses of separation (< {:.2} m): {} run(s); incomplete: {}",
            d.separation_m, v.separation_loss_runs, v.incomplete_runs
        );
        println!(
            "  min clearance {:.2} m, min separation {}, max cross-track {:.2} m",
            v.min_clearance_m,
            v.min_separation_m
                .map_or("n/a".into(), |s| format!("{s:.2} m")),
            v.max_cross_track_m
        );
        for r in &v.campaign.runs {
            println!(
                "  run {:>3} seed {:>20}: clearance {:>7.2} m, separation {:>7}, cross-track {:>6.2} m{}",
                r.index,
                r.seed,
                r.min_clearance,
                r.min_separation.map_or("n/a".into(), |s| format!("{s:.2}")),
                r.max_cross_track,
                if r.completed { "" } else { ", incomplete" }
            );
        }
    }
    if v.collision_runs > 0 || v.separation_loss_runs > 0 {
        bail!(
            "{} run(s) collided and {} lost separation",
            v.collision_runs,
            v.separation_loss_runs
        );
    }
    Ok(())
}
