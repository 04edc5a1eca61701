//! `sortie simulate`: fly mission blobs in the simulation harness.
//!
//! * `sortie simulate <DIR>`: a plan directory from `sortie plan` — the fleet from its
//!   `vehicle-<k>.sortie` blobs, the true obstacles from its `plan.geojson`, GPS error, the
//!   paper's gust and the map error at the error budget's levels; `--runs N` seeded runs in
//!   parallel. A run *collides* when a vehicle comes closer than `e_map` to a mapped obstacle
//!   (the true obstacle may be `e_map` closer than mapped); a *loss of separation* is two
//!   airborne vehicles closer than the onboard separation minimum of the blobs.
//! * `sortie simulate <BLOB>...`: the given blobs over an empty world.
//!
//! Exit code 1 when any run collides or loses separation.

use std::path::PathBuf;

use anyhow::Context;
use sortie_planner::plan::fly;

/// Arguments of `sortie simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A plan directory, or one or more blob files.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Number of seeded runs (in parallel).
    #[arg(long, default_value_t = 20)]
    pub runs: u64,
    /// Base seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// GPS circular error probable, m (the budget's `e_gps`).
    #[arg(long, default_value_t = 2.0)]
    pub gps_cep: f64,
    /// Gust acceleration, m/s² (the paper's 0.1; 0 for none).
    #[arg(long, default_value_t = 0.1)]
    pub gust: f64,
    /// Print the verdict as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `sortie simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (blobs, obstacles, e_map, sep) = if args.inputs.len() == 1 && args.inputs[0].is_dir() {
        let d = fly::load_plan_dir(&args.inputs[0]).map_err(anyhow::Error::msg)?;
        (d.blobs, d.obstacles_enu, d.e_map_m, d.separation_m)
    } else {
        let mut blobs = Vec::new();
        for p in &args.inputs {
            blobs.push(std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?);
        }
        let first = sortie_core::mission::decode(&blobs[0])
            .map_err(|e| anyhow::anyhow!("{}: blob rejected: {e:?}", args.inputs[0].display()))?;
        (
            blobs,
            vec![],
            f64::from(first.budget.e_map),
            f64::from(first.failsafe.separation),
        )
    };
    let world = fly::world(&obstacles).map_err(anyhow::Error::msg)?;
    let t0 = std::time::Instant::now();
    let v = fly::fly(
        blobs,
        &world,
        fly::FlyOptions {
            runs: args.runs,
            seed: args.seed,
            gps_cep_m: args.gps_cep,
            gust_accel: args.gust,
            e_map_m: e_map,
            separation_m: sep,
        },
    )
    .map_err(anyhow::Error::msg)?;
    let secs = t0.elapsed().as_secs_f64();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "{} runs in {secs:.2} s ({:.1} runs/s, {:.2e} vehicle-steps/s)",
            args.runs,
            args.runs as f64 / secs.max(1e-9),
            v.vehicle_steps as f64 / secs.max(1e-9)
        );
        println!(
            "  collisions (closer than e_map = {e_map:.2} m to a mapped obstacle): {} run(s)",
            v.collision_runs
        );
        println!(
            "  losses of separation (< {sep:.2} m): {} run(s); incomplete: {}",
            v.separation_loss_runs, v.incomplete_runs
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
        anyhow::bail!(
            "{} run(s) collided and {} lost separation",
            v.collision_runs,
            v.separation_loss_runs
        );
    }
    Ok(())
}
