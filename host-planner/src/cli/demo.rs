//! `sortie demo`: plans 4 vehicles over a real map embedded in the binary (Prague Bubeneč, 144
//! building footprints), flies the plan in the simulation harness at the error budget's levels,
//! and writes everything into `./sortie-demo/`.
//!
//! The directory is the demo's own: it carries a marker file `.sortie-demo` (the shared
//! [`output`] rule of every command's folders). If `./sortie-demo` exists without the marker
//! and is not empty, or holds files the demo does not write, the demo refuses and touches
//! nothing.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use sortie_planner::plan::{self, PlanInputs, fly, output};

/// The embedded map.
const MAP: &[u8] = include_bytes!("../../../data/maps/prague-bubenec.geojson");
/// Its file name inside the demo directory.
const MAP_NAME: &str = "prague-bubenec.geojson";
/// Its attribution (data/README.md).
const ATTRIBUTION: &str =
    "Building footprints from the momepy `bubenec` dataset, © momepy contributors, BSD-3-Clause";
/// The demo's folders: the marker `.sortie-demo` makes `./sortie-demo` ours.
const OWNER: output::Owner = output::Owner {
    command: "demo",
    ours,
};
/// Simulated flights.
const RUNS: u64 = 20;
/// The demo's configuration: Bubeneč's streets are narrower than twice the paper's 13.75 m
/// buffer, so the demo assumes a better geo-referenced map (`Nph` = 1: e_map = 2 m, et1 =
/// 9.75 m); the position error stays the paper's. Written next to the map as `demo.toml`.
const CONFIG: &str = "# sortie demo: the paper's budget with a map geo-referenced to 2 m (Nph = 1)\n[budget]\nn_ph = 1.0\n";

/// Arguments of `sortie demo` (none).
#[derive(Debug, clap::Args)]
pub struct Args {}

fn ours(name: &str) -> bool {
    output::is_plan_file(name)
        || name == MAP_NAME
        || name == "simulation.json"
        || name == "demo.toml"
}

/// Runs `sortie demo`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let dir = Path::new("sortie-demo");
    output::OutputDir::claim_for(dir, OWNER, false, &[], |out| demo_into(dir, out, t0))
}

/// Plans, flies and writes into the claimed `./sortie-demo`.
fn demo_into(dir: &Path, out: &output::OutputDir, t0: Instant) -> anyhow::Result<()> {
    // The planner reads the map and the configuration from the folder.
    out.write(&[
        (MAP_NAME.to_string(), MAP.to_vec()),
        ("demo.toml".to_string(), CONFIG.as_bytes().to_vec()),
    ])?;
    println!(
        "sortie demo: 4 multirotor UAVs over Prague Bubeneč (144 buildings), map geo-referenced to 2 m"
    );
    println!("  map: {ATTRIBUTION}");

    let mut inputs = PlanInputs::new(dir.join(MAP_NAME), 4);
    inputs.profile = plan::ProfileSpec::Multirotor;
    inputs.config = Some(dir.join("demo.toml"));
    let p = plan::plan(&inputs).context("planning the demo mission")?;
    let summary = plan::report::summary(&p.report, "sortie-demo");
    let mut files = p.files(&summary);

    let t_sim = Instant::now();
    let verdict = fly::fly_plan(
        &p,
        fly::FlyOptions {
            gust_accel: 0.1,
            ..fly::FlyOptions::for_plan(&p, RUNS, 1)
        },
    )?;
    let sim_s = t_sim.elapsed().as_secs_f64();
    files.push((
        "simulation.json".into(),
        (serde_json::to_string_pretty(&verdict)? + "\n").into_bytes(),
    ));
    out.write(&files)?;

    print!("{summary}");
    println!(
        "  simulation: {RUNS} seeded flights of the fleet (GPS CEP 2 m, the paper's gust, map error {:.1} m): \
         {} collision(s), {} loss(es) of separation (< {:.1} m), {} incomplete",
        p.budget.e_map_m,
        verdict.collision_runs,
        verdict.separation_loss_runs,
        p.onboard_separation_m,
        verdict.incomplete_runs
    );
    println!(
        "    min clearance to the mapped buildings {:.2} m, min separation {}, max cross-track {:.2} m ({:.1} runs/s)",
        verdict.min_clearance_m,
        verdict
            .min_separation_m
            .map_or("n/a".to_string(), |s| format!("{s:.2} m")),
        verdict.max_cross_track_m,
        RUNS as f64 / sim_s.max(1e-9)
    );
    println!("  look at:");
    println!(
        "    sortie-demo/plan.kml             (Google Earth: routes at altitude, buildings, buffers)"
    );
    println!("    sortie-demo/plan.geojson         (QGIS / geojson.io: roadmap layers + routes)");
    println!(
        "    sortie-demo/fig11-routes.svg     (the deconflicted routes), fig10-allocation.svg"
    );
    println!("    sortie-demo/report.json          (everything, deterministic), simulation.json");
    println!(
        "    sortie-demo/vehicle-1.sortie ... (the blobs: `sortie inspect sortie-demo/vehicle-1.sortie`)"
    );
    println!("  done in {:.2} s", t0.elapsed().as_secs_f64());
    Ok(())
}
