//! `sortie plan`: map → deconflicted, checked mission blobs and exports in one directory.
//!
//! Writes `<OUT>/vehicle-<k>.sortie` (k from 1), `plan.geojson`, `plan.kml`, `report.json`
//! (deterministic), `timings.json` (wall-clock stage times), `summary.txt` and the SVG figures.
//! The output folder must be new, empty, or an earlier plan's (its `.sortie-plan` marker and
//! plan files only; [`output`]); anything else is refused before any work unless `--force`. The
//! folder is created and marked before planning starts, and nothing else is written unless the
//! whole plan succeeded.

use std::path::PathBuf;

use anyhow::Context;
use sortie_planner::coords::LonLat;
use sortie_planner::plan::{
    self, Division, Inputs, Objective, PlanError, PlanInputs, ProfileSpec, Progress, Stage, output,
};

/// Progress of `sortie plan` as lines on stderr.
struct StderrProgress;

impl Progress for StderrProgress {
    fn stage(&self, _: Stage, detail: &str) {
        eprintln!("[sortie plan] {detail}");
    }
}

/// Arguments of `sortie plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Map: GeoJSON, OSM XML (.osm) or PBF (.osm.pbf) building footprints.
    #[arg(long)]
    pub map: PathBuf,
    /// Number of vehicles (1–16).
    #[arg(long)]
    pub vehicles: usize,
    /// Allocation: urd, kvrd or minmax.
    #[arg(long, default_value = "minmax")]
    pub division: Division,
    /// Objective: time (shortest mission) or energy (least total energy).
    #[arg(long, default_value = "time")]
    pub objective: Objective,
    /// Vehicle profile: `fixed-wing`, `multirotor` or a TOML file.
    #[arg(long, default_value = "fixed-wing")]
    pub profile: ProfileSpec,
    /// TOML configuration (sections [budget], [roadmap], [plan]).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Base as LON,LAT (default: the roadmap node nearest the mission area's centre).
    #[arg(long, value_parser = super::values::lonlat, allow_hyphen_values = true)]
    pub base: Option<LonLat>,
    /// Targets: GeoJSON points or `lon,lat` lines (default: every roadmap node).
    #[arg(long)]
    pub targets: Option<PathBuf>,
    /// Known traffic: GeoJSON LineStrings with per-vertex times, or CSV id,t,lon,lat,alt.
    #[arg(long)]
    pub traffic: Option<PathBuf>,
    /// Known mean wind as SPEED,DIR_DEG: m/s and the direction it blows from, degrees clockwise
    /// from north (as `sortie roadmap --wind` and `sortie simulate --wind`). Overrides the
    /// configuration's `[plan] wind`. Travel times and schedules then use the wind triangle.
    #[arg(long, value_name = "SPEED,DIR_DEG")]
    pub wind: Option<sortie_planner::timing::Wind>,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the blobs even when conflicts remain (they are reported).
    #[arg(long)]
    pub allow_conflicts: bool,
    /// Largest width or height of the mission area, km (default: the configuration's
    /// `[roadmap] max_extent_km`, 20).
    #[arg(long, value_name = "KM", value_parser = super::values::extent_km)]
    pub max_extent_km: Option<f64>,
    /// In a non-calm `--wind`, the plan is flown this many times (seeded, GPS CEP 2 m) before it
    /// is issued, and refused unless every flight is collision-free, separated and complete
    /// (0: issue it unchecked).
    #[arg(long, value_name = "N", default_value_t = sortie_planner::plan::WIND_CHECK_RUNS)]
    pub wind_check_runs: u64,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into an output folder sortie did not create (only the plan's own files are
    /// written; nothing else there is touched).
    #[arg(long)]
    pub force: bool,
}

/// Prints the map's repairs and refusals on stderr (all of them are in `report.json`).
pub fn print_map_warnings(map: &std::path::Path, warnings: &[sortie_planner::map::MapWarning]) {
    const SHOWN: usize = 20;
    for w in warnings.iter().take(SHOWN) {
        eprintln!("warning: map {}: {w}", map.display());
    }
    if warnings.len() > SHOWN {
        eprintln!(
            "warning: map {}: and {} more (listed in report.json)",
            map.display(),
            warnings.len() - SHOWN
        );
    }
}

/// Runs `sortie plan`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut inputs_given: Vec<(&str, &std::path::Path)> = vec![("--map", args.map.as_path())];
    for (flag, p) in [
        ("--config", &args.config),
        ("--targets", &args.targets),
        ("--traffic", &args.traffic),
    ] {
        if let Some(p) = p {
            inputs_given.push((flag, p.as_path()));
        }
    }
    if let ProfileSpec::File(p) = &args.profile {
        inputs_given.push(("--profile", p.as_path()));
    }
    // Claim the output folder (refuse a foreign one, create and mark a new one) before any work.
    output::OutputDir::claim_for(&args.out, output::PLAN, args.force, &inputs_given, |out| {
        plan_into(&args, out)
    })
}

/// Plans and writes into the claimed folder.
fn plan_into(args: &Args, out_dir: &output::OutputDir) -> anyhow::Result<()> {
    let request = PlanInputs {
        map: args.map.clone(),
        vehicles: args.vehicles,
        division: args.division,
        objective: args.objective,
        profile: args.profile.clone(),
        config: args.config.clone(),
        base: args.base,
        targets: args.targets.clone(),
        traffic: args.traffic.clone(),
        wind: args.wind,
        seed: args.seed,
        allow_conflicts: args.allow_conflicts,
        max_extent_km: args.max_extent_km,
        wind_check_runs: args.wind_check_runs,
    };
    eprintln!("[sortie plan] reading {}", args.map.display());
    let inputs = Inputs::load(&request)?;
    print_map_warnings(&args.map, &inputs.map.warnings);
    let p = match plan::compute(&inputs, &StderrProgress) {
        Ok(p) => p,
        Err(e @ PlanError::Conflicts { .. }) => {
            if let PlanError::Conflicts { report, .. } = &e {
                eprint!("{}", plan::report::summary(report, "(nothing written)"));
            }
            return Err(e.into());
        }
        Err(e) => return Err(e).with_context(|| format!("planning over {}", args.map.display())),
    };
    let out = args.out.display().to_string();
    let summary = plan::report::summary(&p.report, &out);
    out_dir.write(&p.files(&summary))?;
    print!("{summary}");
    for (stage, ms) in &p.timings.stage_ms {
        eprintln!("  {stage:<26} {ms:>9.1} ms");
    }
    eprintln!("  {:<26} {:>9.1} ms", "total", p.timings.total_ms);
    Ok(())
}
