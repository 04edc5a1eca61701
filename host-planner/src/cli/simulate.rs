//! `sortie simulate <BLOB>...`: fly mission blobs together in the simulation harness and print
//! the metrics. Thin: decoding is `sortie_core`, flying and reporting are `sortie_sim`.

use std::path::PathBuf;

use anyhow::{Context, bail};
use sortie_sim::{Fleet, GpsConfig, GustConfig, SimConfig, WindConfig, World, report};

/// Arguments of `sortie simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Mission blobs to fly together (one per vehicle).
    #[arg(required = true, value_name = "BLOB")]
    blobs: Vec<PathBuf>,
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
    let fleet = Fleet::from_blobs(blobs, config.cross_track_cap).map_err(|e| {
        match e.index().and_then(|i| names.get(i)) {
            Some(name) => anyhow::anyhow!("{name}: {e}"),
            None => anyhow::anyhow!("{e}"),
        }
    })?;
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
