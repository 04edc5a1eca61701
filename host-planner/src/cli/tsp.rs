//! `sortie tsp FILE.tsp [--vehicles M] [--time-limit S] [--seed N] [--json]`.
//!
//! One vehicle: the TSPLIB distance of the file, closed tour, prints the length. Several: the
//! min-max mTSP of mTSPLIB (depot = node 1, closed tours, unrounded Euclidean distance), prints
//! the longest and the total. Node ids are printed 1-based, as in the file.
//! Exit codes: 0 solved, 1 bad input (the message names the file and line).

use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context;

use super::{progress_bar, values};
use sortie_planner::tours::{self, MinMaxOptions, Shape, TspOptions};

/// Arguments of `sortie tsp`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// TSPLIB file (EUC_2D, CEIL_2D, GEO, ATT or EXPLICIT).
    file: PathBuf,
    /// Number of vehicles; more than one solves the min-max mTSP from node 1.
    #[arg(long, default_value_t = 1)]
    vehicles: usize,
    /// Time limit in seconds (at most one day).
    #[arg(long, default_value_t = 10.0, value_parser = values::time_limit)]
    time_limit: f64,
    /// Random seed (same seed, same tours).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `sortie tsp`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let text = read_text(&args.file)?;
    let inst = tours::tsplib::parse(&text).with_context(|| format!("{}", args.file.display()))?;
    if args.vehicles == 0 {
        anyhow::bail!("--vehicles must be at least 1");
    }
    let time_limit = Duration::from_secs_f64(args.time_limit);
    // The bar is drawn only for a person reading the terminal, not under --json.
    let bar = |template: &'static str| {
        if args.json {
            tours::silent()
        } else {
            progress_bar::Bar::sink(template)
        }
    };
    let started = Instant::now();
    let one = |v: usize| v + 1;
    let mut out = std::io::stdout().lock();
    if args.vehicles == 1 {
        let m = inst.tsplib_matrix();
        let opts = TspOptions {
            shape: Shape::Closed { depot: 0 },
            time_limit,
            seed: args.seed,
            progress: bar("{spinner} tsp [{bar:30}] {elapsed}/{msg}"),
            ..TspOptions::default()
        };
        let tour = tours::solve_tsp(&m, &opts)?;
        let seconds = started.elapsed().as_secs_f64();
        let ids: Vec<usize> = tour.order.iter().copied().map(one).collect();
        if args.json {
            let v = serde_json::json!({
                "objective": "length", "length": tour.cost, "total_length": tour.cost,
                "tours": [ids], "seconds": seconds,
            });
            writeln!(out, "{v}")?;
        } else {
            writeln!(
                out,
                "{}: length {} ({} nodes, {:.2} s)",
                inst.name,
                tour.cost,
                ids.len(),
                seconds
            )?;
            writeln!(out, "tour: {}", join(&ids))?;
        }
    } else {
        let m = inst.euclidean_matrix();
        let opts = MinMaxOptions {
            time_limit,
            seed: args.seed,
            progress: bar("{spinner} min-max [{bar:30}] {elapsed} {msg}"),
            ..MinMaxOptions::default()
        };
        let depots = vec![0; args.vehicles];
        let sol = tours::solve_minmax(&m, &depots, &opts)?;
        let seconds = started.elapsed().as_secs_f64();
        let routes: Vec<Vec<usize>> = sol
            .tours
            .iter()
            .map(|t| t.iter().copied().map(one).collect())
            .collect();
        if args.json {
            let v = serde_json::json!({
                "objective": "max_length", "max_length": sol.max_cost, "total_length": sol.total_cost,
                "tours": routes, "seconds": seconds,
            });
            writeln!(out, "{v}")?;
        } else {
            writeln!(
                out,
                "{}: {} vehicles, longest {:.2}, total {:.2} ({:.2} s)",
                inst.name, args.vehicles, sol.max_cost, sol.total_cost, seconds
            )?;
            for (k, (r, c)) in routes.iter().zip(&sol.costs).enumerate() {
                writeln!(out, "vehicle {}: {:.2}: {}", k + 1, c, join(r))?;
            }
        }
    }
    Ok(())
}

/// Reads a TSPLIB file of at most [`tours::tsplib::MAX_FILE_BYTES`].
fn read_text(path: &std::path::Path) -> anyhow::Result<String> {
    use std::io::Read;
    let shown = path.display();
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {shown}"))?;
    let max = tours::tsplib::MAX_FILE_BYTES;
    let mut bytes = Vec::new();
    file.take(max as u64 + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {shown}"))?;
    if bytes.len() > max {
        anyhow::bail!("{shown}: more than {max} bytes, the largest TSPLIB file sortie reads");
    }
    String::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "{shown}: not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })
}

fn join(ids: &[usize]) -> String {
    ids.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(" ")
}
