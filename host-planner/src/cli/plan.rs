//! `sortie plan`: map → deconflicted, checked mission blobs and exports in one directory.
//!
//! Writes `<OUT>/vehicle-<k>.sortie` (k from 1), `plan.geojson`, `plan.kml`, `report.json`
//! (deterministic), `timings.json` (wall-clock stage times), `summary.txt` and the SVG figures.
//! The output directory must be new, empty, or hold only files of an earlier plan; anything
//! else is refused before any work, and nothing is written unless the whole plan succeeded.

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
    #[arg(long, value_parser = parse_lonlat, allow_hyphen_values = true)]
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
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// Parses `LON,LAT`.
pub fn parse_lonlat(s: &str) -> Result<LonLat, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [a, b] => match (a.parse::<f64>(), b.parse::<f64>()) {
            (Ok(lon), Ok(lat))
                if lon.is_finite()
                    && lat.is_finite()
                    && lon.abs() <= 180.0
                    && lat.abs() <= 90.0 =>
            {
                Ok(LonLat::new(lon, lat))
            }
            _ => Err(format!("`{s}` is not LON,LAT in degrees")),
        },
        _ => Err(format!("`{s}` is not LON,LAT")),
    }
}

/// Runs `sortie plan`.
pub fn run(args: Args) -> anyhow::Result<()> {
    // Refuse a foreign output directory before doing any work.
    output::check_dir(&args.out, &output::is_plan_file)?;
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
    };
    eprintln!("[sortie plan] reading {}", args.map.display());
    let inputs =
        Inputs::load(&request).with_context(|| format!("planning over {}", args.map.display()))?;
    let p = match plan::compute(&inputs, &StderrProgress) {
        Ok(p) => p,
        Err(PlanError::Conflicts {
            count,
            first,
            report,
        }) => {
            eprint!("{}", plan::report::summary(&report, "(nothing written)"));
            anyhow::bail!(
                "{count} unresolved conflict(s), first: vehicle {first}; no blob written \
                 (use --allow-conflicts to write them anyway)"
            );
        }
        Err(e) => return Err(e).with_context(|| format!("planning over {}", args.map.display())),
    };
    let out = args.out.display().to_string();
    let summary = plan::report::summary(&p.report, &out);
    output::write_files(&args.out, &p.files(&summary))?;
    print!("{summary}");
    for (stage, ms) in &p.timings.stage_ms {
        eprintln!("  {stage:<26} {ms:>9.1} ms");
    }
    eprintln!("  {:<26} {:>9.1} ms", "total", p.timings.total_ms);
    Ok(())
}
