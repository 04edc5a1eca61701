//! `sortie verify <PLAN_DIR>`: a Monte Carlo campaign over a plan with every error source at
//! `--scale` times its budget value, one vehicle and one link lost per flight
//! ([`sortie_planner::plan::verify`]), and its report ([`sortie_planner::export::verify_report`])
//! in a folder owned by the command. Flights run on all cores (`--threads`), deterministic per
//! seed whatever the thread count; Ctrl-C stops after the flights under way and writes a report
//! that says it is partial.
//!
//! Exit code 1 when, at `--scale` ≤ 1, a flight touched a true obstacle or lost separation (the
//! report is written first), or when the campaign was interrupted.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use sortie_planner::export::verify_report::{self, markdown};
use sortie_planner::plan::output;
use sortie_planner::plan::verify::{Campaign, VerifyOptions};

/// Arguments of `sortie verify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan folder (from `sortie plan`).
    #[arg(value_name = "PLAN_DIR")]
    plan: PathBuf,
    /// Flights, each flying the whole fleet once.
    #[arg(long, default_value_t = 1000)]
    flights: u64,
    /// Every error source at S times its budget value (1: the budget; 1.5, 2: beyond it).
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "S",
        allow_negative_numbers = true
    )]
    scale: f64,
    /// Base seed of the campaign (flight i has seed run_seed(SEED, i)).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder for report.md, report.json, flights.csv and the figures.
    #[arg(long, default_value = "sortie-verify")]
    out: PathBuf,
    /// Write into an --out folder that `sortie verify` did not create (only its own files).
    #[arg(long)]
    force: bool,
    /// Steady wind instead of the plan's: speed in m/s and the direction it blows from.
    #[arg(long, value_name = "SPEED,DIR_DEG")]
    wind: Option<sortie_planner::timing::Wind>,
    /// Worker threads (default: every core). The results do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    #[command(flatten)]
    model: ModelArgs,
    /// Fly the blobs of a plan folder even when some are missing or foreign.
    #[arg(long)]
    partial: bool,
}

/// The switches of the error model, shared with `sortie simulate --scale`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct ModelArgs {
    /// No GPS jumps, dropouts or glitches.
    #[arg(long)]
    pub no_gps_events: bool,
    /// No turbulence.
    #[arg(long)]
    pub no_turbulence: bool,
    /// Lose no vehicle.
    #[arg(long)]
    pub no_vehicle_loss: bool,
    /// Lose no link.
    #[arg(long)]
    pub no_lost_link: bool,
}

impl ModelArgs {
    /// The campaign's options with these switches.
    pub fn options(&self, flights: u64, scale: f64, seed: u64, wind: [f64; 3]) -> VerifyOptions {
        VerifyOptions {
            gps_events: !self.no_gps_events,
            turbulence: !self.no_turbulence,
            lose_vehicle: !self.no_vehicle_loss,
            lost_link: !self.no_lost_link,
            ..VerifyOptions::full(flights, scale, seed, wind)
        }
    }
}

const OUTPUTS: [&str; 6] = [
    "report.md",
    "report.json",
    "flights.csv",
    "fig_clearance.svg",
    "fig_separation.svg",
    "fig_lead_time.svg",
];

const OWNER: output::Owner = output::Owner {
    command: "verify",
    ours: |name| OUTPUTS.contains(&name),
};

/// The steady wind of a campaign: `--wind`, else the plan's, else calm.
pub fn steady_wind(
    given: Option<sortie_planner::timing::Wind>,
    plan: Option<sortie_planner::timing::Wind>,
) -> [f64; 3] {
    use sortie_planner::plan::fly;
    match (given, plan) {
        (Some(w), _) | (None, Some(w)) => fly::steady_wind(&w),
        _ => [0.0; 3],
    }
}

/// Reads a plan folder for flying (whole unless `partial`), printing what could not be checked.
pub fn load_plan(dir: &Path, partial: bool) -> anyhow::Result<sortie_planner::plan::fly::PlanDir> {
    let d = sortie_planner::plan::fly::load_plan_dir(dir, !partial)?;
    for note in &d.unchecked {
        eprintln!("note: {}: {note}", dir.display());
    }
    Ok(d)
}

/// Runs `sortie verify`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let plan_files: Vec<PathBuf> = std::fs::read_dir(&args.plan)
        .with_context(|| format!("{}: cannot list the plan folder", args.plan.display()))?
        .flatten()
        .map(|e| e.path())
        .collect();
    let mut inputs: Vec<(&str, &Path)> = vec![("PLAN_DIR", args.plan.as_path())];
    inputs.extend(plan_files.iter().map(|p| ("plan file", p.as_path())));
    // A failed verdict is a result, not a failed run: the folder keeps its report and marker,
    // and the exit code says it after the report is written.
    let failed = output::OutputDir::claim_for(&args.out, OWNER, args.force, &inputs, |out| {
        verify_into(&args, out)
    })?;
    match failed {
        Some(why) => bail!("{why}"),
        None => Ok(()),
    }
}

/// Flies the campaign and writes its report into the claimed folder; `Some(why)` when the
/// campaign was interrupted or, at `--scale` ≤ 1, failed.
fn verify_into(args: &Args, out: &output::OutputDir) -> anyhow::Result<Option<String>> {
    let d = load_plan(&args.plan, args.partial)?;
    let wind = steady_wind(args.wind, d.wind);
    let options = args
        .model
        .options(args.flights, args.scale, args.seed, wind);
    let campaign = Campaign::new(d.blobs, &d.obstacles_enu, options)?;
    let threads = args.threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    if threads == 0 || threads > 1024 {
        bail!("--threads {threads}: must be between 1 and 1024");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")?;

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        // A second Ctrl-C ends the program at once.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!(
                "\ninterrupted: finishing the flights under way, then writing a partial report"
            );
        });
    }
    let done = Arc::new(AtomicU64::new(0));
    let bar = indicatif::ProgressBar::new(args.flights);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "verify {bar:40} {pos}/{len} flights  {per_sec}  ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let t0 = Instant::now();
    let finished = AtomicBool::new(false);
    let records = std::thread::scope(|s| {
        s.spawn(|| {
            while !finished.load(Ordering::Relaxed) {
                bar.set_position(done.load(Ordering::Relaxed));
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        let r = pool.install(|| campaign.fly(&done, &stop));
        finished.store(true, Ordering::Relaxed);
        r
    });
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let steps: u64 = records.iter().map(|r| r.vehicle_steps).sum();
    let plan_name = args.plan.display().to_string();
    let mut extra = String::new();
    if let Some(w) = args.wind {
        extra.push_str(&format!(" --wind {},{}", w.speed, w.from_deg));
    }
    if args.partial {
        extra.push_str(" --partial");
    }
    let summary = verify_report::summarize(&campaign, &plan_name, &records, &extra);
    let files: Vec<(String, Vec<u8>)> = verify_report::report_files(
        &summary,
        &records,
        campaign.separation_m(),
        markdown(&summary, wall, threads, steps),
    )?
    .into_iter()
    .map(|(name, text)| (name.to_string(), text.into_bytes()))
    .collect();
    out.write(&files)?;
    println!("{}", summary.verdict);
    println!(
        "{} flights ({} vehicle-flights, {steps} vehicle-steps) in {wall:.1} s on {threads} \
         thread(s): {:.2e} vehicle-steps/s; report: {}",
        summary.flights,
        summary.vehicle_flights,
        steps as f64 / wall.max(1e-9),
        out.path().join("report.md").display()
    );
    if summary.partial {
        return Ok(Some(format!(
            "interrupted after {} of {} flights: the report in {} is partial",
            summary.flights,
            summary.flights_requested,
            out.path().display()
        )));
    }
    if summary.scale <= 1.0 && (summary.contact_flights > 0 || summary.separation_loss_flights > 0)
    {
        return Ok(Some(summary.verdict));
    }
    Ok(None)
}
