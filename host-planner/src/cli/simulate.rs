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

use std::path::PathBuf;

use anyhow::{Context, bail};
use sortie_sim::{Fleet, GpsConfig, GustConfig, SimConfig, WindConfig, World, report};

/// Arguments of `sortie simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Mission blobs to fly together (one per vehicle), or one plan directory.
    #[arg(required = true, value_name = "BLOB|DIR")]
    blobs: Vec<PathBuf>,
    /// Plan-directory mode: number of seeded runs, in parallel.
    #[arg(long, default_value_t = 20)]
    runs: u64,
    /// Seed of every random stream (GPS error, gust sides, turbulence).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print the metrics as JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Steady wind: speed in m/s and the direction it blows from, degrees clockwise from north.
    #[arg(long, value_name = "SPEED,DIR_DEG", value_parser = parse_wind)]
    wind: Option<(f64, f64)>,
    /// Add the paper's persistent perpendicular gust (0.1 m/s² for 5 s, every 20 s from t = 10 s,
    /// alternating sides).
    #[arg(long)]
    gust: bool,
    /// GPS circular error probable, m (0 = perfect position).
    #[arg(long, default_value_t = 2.0, value_name = "M")]
    cep: f64,
}

fn parse_wind(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("`{s}`: expected SPEED,DIR_DEG (e.g. 3,270)"))?;
    let speed: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("`{a}`: wind speed is not a number"))?;
    let dir: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("`{b}`: wind direction is not a number"))?;
    if !(speed.is_finite() && speed >= 0.0 && dir.is_finite()) {
        return Err(format!("`{s}`: speed must be ≥ 0 and the direction finite"));
    }
    Ok((speed, dir))
}

/// Runs `sortie simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.cep.is_finite() && args.cep >= 0.0) {
        bail!(
            "--cep {}: must be a non-negative number of metres",
            args.cep
        );
    }
    if args.blobs.len() == 1 && args.blobs[0].is_dir() {
        return simulate_dir(&args);
    }
    let names: Vec<String> = args.blobs.iter().map(|p| p.display().to_string()).collect();
    let mut blobs = Vec::with_capacity(args.blobs.len());
    for (path, name) in args.blobs.iter().zip(&names) {
        let bytes = std::fs::read(path).with_context(|| format!("{name}: cannot read"))?;
        sortie_core::mission::decode(&bytes)
            .map_err(|e| anyhow::anyhow!("{name}: not a valid mission blob: {e}"))?;
        blobs.push(bytes);
    }
    let config = SimConfig {
        seed: args.seed,
        wind: WindConfig {
            gust: args.gust.then_some(GustConfig::PAPER),
            ..args.wind.map_or_else(WindConfig::default, |(speed, dir)| {
                WindConfig::from_speed_direction(speed, dir)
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
    let metrics = sortie_sim::run(&fleet, &world, &config);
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

/// `sortie simulate <DIR>`.
fn simulate_dir(args: &Args) -> anyhow::Result<()> {
    use sortie_planner::plan::fly;
    let dir = &args.blobs[0];
    let d = fly::load_plan_dir(dir).map_err(anyhow::Error::msg)?;
    let world = fly::world(&d.obstacles_enu).map_err(anyhow::Error::msg)?;
    // The steady wind: `--wind`, else the wind the plan was made for (report.json), else calm.
    let (steady_wind, wind_from) = match (args.wind, d.wind) {
        (Some((speed, dir)), _) => (
            WindConfig::from_speed_direction(speed, dir).steady,
            format!("{speed} m/s from {dir}° (--wind)"),
        ),
        (None, Some(w)) if !w.is_calm() => (fly::steady_wind(&w), format!("{w} (the plan's)")),
        _ => ([0.0; 3], "calm".to_string()),
    };
    let t0 = std::time::Instant::now();
    let v = fly::fly(
        d.blobs,
        &world,
        fly::FlyOptions {
            runs: args.runs,
            seed: args.seed,
            gps_cep_m: args.cep,
            gust_accel: GustConfig::PAPER.accel,
            steady_wind,
            e_map_m: d.e_map_m,
            separation_m: d.separation_m,
        },
    )
    .map_err(anyhow::Error::msg)?;
    let secs = t0.elapsed().as_secs_f64();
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
