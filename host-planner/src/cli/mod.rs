//! Command-line front end: raw arguments (clap) per subcommand, one file each.

use clap::{Parser, Subcommand};

mod demo;
mod gen_city;
mod inspect;
mod plan;
mod progress_bar;
mod roadmap;
mod simulate;
mod tsp;
mod values;
mod verify;

/// Plan, check and simulate collision-free UAV surveillance missions.
#[derive(Debug, Parser)]
#[command(name = "sortie", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Build the Voronoi roadmap of a map and write it with figures and a report.
    Roadmap(roadmap::Args),
    /// Solve a TSPLIB instance (one vehicle) or its min-max mTSP (several).
    Tsp(tsp::Args),
    /// Plan a whole mission: roadmap, times, tours, deconfliction, blobs, exports.
    Plan(plan::Args),
    /// Plan and simulate 4 vehicles over the embedded default map into ./sortie-demo/.
    Demo(demo::Args),
    /// Fly mission blobs (or a plan directory) in the simulation harness and report metrics.
    Simulate(simulate::Args),
    /// Fly a plan many times with every error source at S × its budget and faults injected, and
    /// write a report.
    Verify(verify::Args),
    /// Print what a mission blob holds.
    Inspect(inspect::Args),
    /// Write the generated city map of a seed as GeoJSON (for `sortie plan --map`).
    GenCity(gen_city::Args),
}

/// Runs the chosen subcommand.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Roadmap(a) => roadmap::run(a),
        Command::Tsp(a) => tsp::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Verify(a) => verify::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::GenCity(a) => gen_city::run(a),
    }
}
