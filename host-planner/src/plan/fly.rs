//! Flying a plan in the simulation harness at the error budget's levels: GPS error with the
//! budget's CEP (`e_gps`), the paper's persistent gust (`a_w`), and the map error `e_map` as the
//! true obstacles lying up to `e_map` closer than mapped: a run collides when the clearance to the
//! mapped (unbuffered) obstacles drops below `e_map` — the distance to an obstacle grown by
//! `e_map` in every direction, the worst case of a map shifted by `e_map`.
//!
//! A loss of separation is two airborne vehicles closer (3D) than the onboard separation minimum
//! written in the blobs.

use rayon::prelude::*;
use serde::Serialize;
use sortie_sim::trace::TraceConfigError;
use sortie_sim::world::WorldError;
use sortie_sim::{
    Campaign, Fleet, GustConfig, Obstacle, SimConfig, SimError, TraceConfig, World, WorldOptions,
};

use std::path::{Path, PathBuf};

use sortie_core::config::MAX_BLOB_BYTES;
use sortie_core::mission::Mission;

use crate::export::trace_geojson::TracedRun;

use crate::timing::wind::Wind;

/// Cross-track errors are measured exactly up to this, metres.
pub const CROSS_TRACK_CAP_M: f64 = 50.0;

/// Settings of a simulation campaign over a plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlyOptions {
    /// Runs.
    pub runs: u64,
    /// Base seed.
    pub seed: u64,
    /// GPS CEP, m.
    pub gps_cep_m: f64,
    /// Gust acceleration, m/s² (0: none).
    pub gust_accel: f64,
    /// Steady wind, ENU m/s (the direction the air moves to).
    pub steady_wind: [f64; 3],
    /// Map error, m.
    pub e_map_m: f64,
    /// Separation minimum, m.
    pub separation_m: f64,
}

impl FlyOptions {
    /// Options for flying `plan`: its map error and onboard separation, `runs` runs from
    /// `seed`, GPS CEP 2 m (the paper's), calm air without gusts. Adjust the fields from there.
    pub fn for_plan(plan: &super::Plan, runs: u64, seed: u64) -> Self {
        Self {
            runs,
            seed,
            gps_cep_m: 2.0,
            gust_accel: 0.0,
            steady_wind: [0.0; 3],
            e_map_m: plan.budget.e_map_m,
            separation_m: plan.onboard_separation_m,
        }
    }
}

/// Flies an issued plan's blobs among its own mapped obstacles.
pub fn fly_plan(plan: &super::Plan, options: FlyOptions) -> Result<FlyVerdict, FlyError> {
    fly_among(plan.blobs.clone(), &plan.obstacles_enu, options)
}

/// Flies `blobs` among the mapped obstacles `obstacles` (outer rings, ENU metres).
pub fn fly_among(
    blobs: Vec<Vec<u8>>,
    obstacles: &[Vec<[f64; 2]>],
    options: FlyOptions,
) -> Result<FlyVerdict, FlyError> {
    fly(blobs, &world(obstacles)?, options)
}

/// The most vehicle-steps one campaign may simulate (runs × vehicles × control periods per
/// run, each run lasting until `extra_time` after the latest planned arrival): 10¹⁰, about a
/// quarter of an hour on two cores at the measured ~10⁷ vehicle-steps/s.
pub const MAX_VEHICLE_STEPS: u64 = 10_000_000_000;
/// The most runs of one campaign (each keeps a summary of ~100 bytes until the end).
pub const MAX_RUNS: u64 = 1_000_000;
/// The most trace samples one `--trace` may hold (runs × vehicles × samples), ~100 bytes each
/// in memory and more as GeoJSON text.
pub const MAX_TRACE_SAMPLES: u64 = 20_000_000;

/// A campaign too large to be flown, refused before anything is allocated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampaignError {
    /// `--runs 0`.
    #[error("--runs 0: a campaign needs at least one run")]
    NoRuns,
    /// More runs than [`MAX_RUNS`].
    #[error("--runs {runs}: more than the limit of {max} runs per campaign")]
    TooManyRuns {
        /// Runs asked for.
        runs: u64,
        /// The limit.
        max: u64,
    },
    /// More vehicle-steps than [`MAX_VEHICLE_STEPS`].
    #[error(
        "--runs {runs}: {runs} run(s) × {vehicles} vehicle(s) × {steps} steps per run = \
         {total:.2e} vehicle-steps, more than the limit of {max:.0e}; fly fewer runs"
    )]
    TooManySteps {
        /// Runs.
        runs: u64,
        /// Vehicles.
        vehicles: usize,
        /// Control periods per run.
        steps: u64,
        /// The product.
        total: f64,
        /// The limit.
        max: f64,
    },
    /// More trace samples than [`MAX_TRACE_SAMPLES`].
    #[error(
        "--trace-runs {runs}: {runs} run(s) × {vehicles} vehicle(s) × {samples} samples = \
         {total:.2e} trace samples, more than the limit of {max:.0e}; trace fewer runs or \
         raise --trace-every"
    )]
    TooManySamples {
        /// Traced runs.
        runs: u64,
        /// Vehicles.
        vehicles: usize,
        /// Samples per vehicle and run.
        samples: u64,
        /// The product.
        total: f64,
        /// The limit.
        max: f64,
    },
}

/// Why a plan's blobs could not be flown in the simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlyError {
    /// The mapped obstacles do not make a simulator world.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The blobs do not make a fleet, or a run could not be flown.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The campaign is too large.
    #[error(transparent)]
    Campaign(#[from] CampaignError),
    /// The trace settings are unusable.
    #[error(transparent)]
    Trace(#[from] TraceConfigError),
}

/// Control periods of one run of `fleet` at most (as `sortie_sim::run` counts them: until
/// `config.extra_time` after the latest planned arrival).
pub fn steps_per_run(fleet: &Fleet, config: &SimConfig) -> u64 {
    let end = fleet.planned_end() + config.extra_time.max(0.0);
    (end / fleet.period()).ceil().max(0.0) as u64 + 1
}

/// Checks a campaign of `runs` (and, with `trace = Some((traced_runs, every_s))`, the runs
/// traced every `every_s` seconds) against [`MAX_RUNS`], [`MAX_VEHICLE_STEPS`] and
/// [`MAX_TRACE_SAMPLES`] before any of it is flown. Runs last as [`sim_config`] sets them
/// (the simulator's default `extra_time` after the latest planned arrival).
pub fn check_campaign(
    fleet: &Fleet,
    runs: u64,
    trace: Option<(u64, f64)>,
) -> Result<(), CampaignError> {
    if runs == 0 {
        return Err(CampaignError::NoRuns);
    }
    if runs > MAX_RUNS {
        return Err(CampaignError::TooManyRuns {
            runs,
            max: MAX_RUNS,
        });
    }
    let steps = steps_per_run(fleet, &SimConfig::default());
    let vehicles = fleet.len();
    let total = runs as f64 * vehicles as f64 * steps as f64;
    if total > MAX_VEHICLE_STEPS as f64 {
        return Err(CampaignError::TooManySteps {
            runs,
            vehicles,
            steps,
            total,
            max: MAX_VEHICLE_STEPS as f64,
        });
    }
    if let Some((traced, every_s)) = trace {
        let stride = (every_s / fleet.period()).round().max(1.0);
        let samples = (steps as f64 / stride).ceil() as u64 + 1;
        let total = traced as f64 * vehicles as f64 * samples as f64;
        if total > MAX_TRACE_SAMPLES as f64 {
            return Err(CampaignError::TooManySamples {
                runs: traced,
                vehicles,
                samples,
                total,
                max: MAX_TRACE_SAMPLES as f64,
            });
        }
    }
    Ok(())
}

/// The verdict of a campaign.
#[derive(Debug, Clone, Serialize)]
pub struct FlyVerdict {
    /// Settings used.
    pub options: FlyOptions,
    /// Runs where a vehicle came closer than `e_map` to a mapped obstacle (or touched one).
    pub collision_runs: usize,
    /// Runs where two vehicles came closer than the separation minimum.
    pub separation_loss_runs: usize,
    /// Runs where some vehicle did not finish its route.
    pub incomplete_runs: usize,
    /// Smallest clearance to the mapped obstacles over all runs, m.
    pub min_clearance_m: f64,
    /// Smallest separation over all runs, m.
    pub min_separation_m: Option<f64>,
    /// Largest cross-track error over all runs, m.
    pub max_cross_track_m: f64,
    /// Vehicle-steps simulated.
    pub vehicle_steps: u64,
    /// The whole campaign (per-run summaries and statistics).
    pub campaign: Campaign,
}

/// The true world: the mapped obstacles (outer rings and holes as separate rings are not needed
/// for clearance; outer rings suffice for buildings), ENU metres.
pub fn world(obstacles: &[Vec<[f64; 2]>]) -> Result<World, WorldError> {
    let obs: Vec<Obstacle> = obstacles
        .iter()
        .filter(|r| r.len() >= 3)
        .map(|r| Obstacle::polygon(r.clone()))
        .collect();
    World::new(obs, WorldOptions::default())
}

/// The fleet of a plan's blobs (decoded and validated once).
pub fn fleet(blobs: Vec<Vec<u8>>) -> Result<Fleet, SimError> {
    Fleet::from_blobs(blobs, CROSS_TRACK_CAP_M)
}

/// The simulation settings of `options` (the seed is the base seed; runs derive theirs).
pub fn sim_config(options: &FlyOptions) -> SimConfig {
    let mut cfg = SimConfig {
        seed: options.seed,
        ..SimConfig::default()
    };
    cfg.gps.cep = options.gps_cep_m;
    cfg.wind.steady = options.steady_wind;
    cfg.wind.gust = (options.gust_accel > 0.0).then_some(GustConfig {
        accel: options.gust_accel,
        ..GustConfig::PAPER
    });
    cfg
}

/// The steady wind of the simulator (ENU m/s, the direction the air moves to) for a planning
/// wind (the direction it blows from).
pub fn steady_wind(w: &Wind) -> [f64; 3] {
    let [e, n] = w.velocity();
    [e, n, 0.0]
}

/// One vehicle's flown and planned times in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlownTime {
    /// Vehicle index (0-based).
    pub vehicle: usize,
    /// Launch to done (or to the end of the run), s.
    pub flown_s: f64,
    /// First to last waypoint of the blob's route, s.
    pub planned_s: f64,
    /// Whether the vehicle completed its route.
    pub completed: bool,
    /// Largest true airspeed while airborne, m/s.
    pub max_airspeed: f64,
}

/// The runs of [`fly`] (same seeds, same settings) flown again, keeping each vehicle's flown and
/// planned tour time: does the fleet keep to its schedule?
pub fn flown_times(
    blobs: Vec<Vec<u8>>,
    world: &World,
    options: FlyOptions,
) -> Result<Vec<Vec<FlownTime>>, FlyError> {
    let fleet = fleet(blobs)?;
    check_campaign(&fleet, options.runs, None)?;
    let cfg = sim_config(&options);
    Ok((0..options.runs)
        .into_par_iter()
        .map(|i| {
            let c = SimConfig {
                seed: sortie_sim::seed::run_seed(options.seed, i),
                ..cfg
            };
            sortie_sim::run(&fleet, world, &c)
                .vehicles
                .iter()
                .enumerate()
                .map(|(k, v)| FlownTime {
                    vehicle: k,
                    flown_s: v.flight_time,
                    planned_s: v.planned_flight_time,
                    completed: v.completed,
                    max_airspeed: v.max_airspeed,
                })
                .collect()
        })
        .collect())
}

/// Flies `blobs` over `world` `options.runs` times in parallel, after [`check_campaign`].
pub fn fly(
    blobs: Vec<Vec<u8>>,
    world: &World,
    options: FlyOptions,
) -> Result<FlyVerdict, FlyError> {
    let fleet = fleet(blobs)?;
    check_campaign(&fleet, options.runs, None)?;
    Ok(fly_fleet(&fleet, world, options))
}

/// Traces of the campaign's runs `0..runs`: the same seeds as [`fly_fleet`]'s runs (so the same
/// flights, metric for metric), replayed with the recorder on, in parallel, in index order.
/// Collision events at the map error `e_map`, separation events at the onboard minimum.
pub fn trace_runs(
    fleet: &Fleet,
    world: &World,
    options: FlyOptions,
    runs: u64,
    every_s: f64,
) -> Result<Vec<TracedRun>, FlyError> {
    let tc = TraceConfig {
        every: every_s,
        collision_clearance: options.e_map_m,
        separation: options.separation_m,
    };
    tc.validate()?;
    check_campaign(fleet, runs, Some((runs, every_s)))?;
    let cfg = sim_config(&options);
    (0..runs)
        .into_par_iter()
        .map(|run| {
            let c = SimConfig {
                seed: sortie_sim::seed::run_seed(options.seed, run),
                ..cfg
            };
            sortie_sim::run_traced(fleet, world, &c, &tc)
                .map(|(metrics, trace)| TracedRun {
                    run,
                    metrics,
                    trace,
                })
                .map_err(FlyError::from)
        })
        .collect()
}

/// Flies `fleet` over `world` `options.runs` times in parallel. The caller checks the size
/// first ([`check_campaign`]); [`fly`] does.
pub fn fly_fleet(fleet: &Fleet, world: &World, options: FlyOptions) -> FlyVerdict {
    let cfg = sim_config(&options);
    let campaign = sortie_sim::monte_carlo(fleet, world, &cfg, options.runs, options.seed);
    let collision_runs = campaign
        .runs
        .iter()
        .filter(|r| r.touched || r.min_clearance < options.e_map_m)
        .count();
    let separation_loss_runs = campaign
        .runs
        .iter()
        .filter(|r| r.min_separation.is_some_and(|s| s < options.separation_m))
        .count();
    let min_clearance_m = campaign
        .runs
        .iter()
        .map(|r| r.min_clearance)
        .fold(f64::INFINITY, f64::min);
    let min_separation_m = campaign
        .runs
        .iter()
        .filter_map(|r| r.min_separation)
        .reduce(f64::min);
    let max_cross_track_m = campaign
        .runs
        .iter()
        .map(|r| r.max_cross_track)
        .fold(0.0, f64::max);
    FlyVerdict {
        options,
        collision_runs,
        separation_loss_runs,
        incomplete_runs: campaign.incomplete_runs,
        min_clearance_m,
        min_separation_m,
        max_cross_track_m,
        vehicle_steps: campaign.vehicle_steps,
        campaign,
    }
}

/// A plan directory read back for simulation.
#[derive(Debug, Clone)]
pub struct PlanDir {
    /// `vehicle-1.sortie`, `vehicle-2.sortie`, ... in order.
    pub blobs: Vec<Vec<u8>>,
    /// The mapped obstacles' outer rings (from `plan.geojson`, layer `obstacle`), ENU metres in
    /// the blobs' frame.
    pub obstacles_enu: Vec<Vec<[f64; 2]>>,
    /// The map error of the blobs' budget, m.
    pub e_map_m: f64,
    /// The onboard separation minimum of the blobs, m.
    pub separation_m: f64,
    /// The wind the plan was made for (`report.json`'s `wind`); `None` when the report does not
    /// record one (a plan from before the field existed).
    pub wind: Option<Wind>,
    /// The plan's frame, recovered from the blobs' origin (the planner's `map::Frame` origin,
    /// stored rounded to 1e-7° ≈ 1 cm): ENU metres ↔ lon/lat as in `plan.geojson`.
    pub frame: crate::map::Frame,
    /// What the whole-plan check could not check (e.g. no `report.json` to compare the blobs'
    /// CRCs with), for the console.
    pub unchecked: Vec<String>,
}

/// A mission blob file that cannot be flown.
#[derive(Debug, thiserror::Error)]
pub enum BlobFileError {
    /// The file cannot be read.
    #[error("{}: cannot read", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Longer than any blob can be.
    #[error(
        "{}: more than {max} bytes, the largest a mission blob can be \
         (sortie_core::config::MAX_BLOB_BYTES): not a mission blob",
        path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit, bytes.
        max: usize,
    },
    /// The bytes are not a valid blob.
    #[error("{}: not a valid mission blob: {error}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The decoder's verdict.
        error: sortie_core::mission::DecodeError,
    },
}

/// Reads a mission blob file: at most [`MAX_BLOB_BYTES`] + 1 bytes are read (a longer file,
/// `/dev/zero` included, is refused without reading on), and the bytes are decoded and
/// validated. Returns the bytes and the decoded mission.
pub fn read_blob(path: &Path) -> Result<(Vec<u8>, Mission), BlobFileError> {
    use std::io::Read;
    let read = |source| BlobFileError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(read)?;
    let mut bytes = Vec::new();
    file.take(MAX_BLOB_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(read)?;
    if bytes.len() > MAX_BLOB_BYTES {
        return Err(BlobFileError::TooLarge {
            path: path.to_path_buf(),
            max: MAX_BLOB_BYTES,
        });
    }
    let mission = sortie_core::mission::decode(&bytes).map_err(|error| BlobFileError::Invalid {
        path: path.to_path_buf(),
        error,
    })?;
    Ok((bytes, mission))
}

/// The CRC-32 a blob carries in its header (bytes 12..16, over the header and payload), as 8
/// hex digits; `None` for bytes too short to hold a header.
pub fn blob_crc32(bytes: &[u8]) -> Option<String> {
    let b: [u8; 4] = bytes.get(12..16)?.try_into().ok()?;
    Some(format!("{:08x}", u32::from_le_bytes(b)))
}

/// Why a plan folder cannot be flown as a whole.
#[derive(Debug, thiserror::Error)]
pub enum PlanDirError {
    /// No `vehicle-1.sortie`.
    #[error("{}: no vehicle-1.sortie: not a plan folder", dir.display())]
    NotAPlan {
        /// The folder.
        dir: PathBuf,
    },
    /// The folder cannot be listed.
    #[error("{}: cannot list the plan folder", dir.display())]
    List {
        /// The folder.
        dir: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A blob of the fleet is not there.
    #[error(
        "{}: {missing} is missing: {by} (refusing to fly part of a fleet; pass --partial to \
         fly the blobs that are there)",
        dir.display()
    )]
    Missing {
        /// The folder.
        dir: PathBuf,
        /// The missing file.
        missing: String,
        /// What says it belongs to the plan.
        by: String,
    },
    /// A blob that does not belong with the others.
    #[error(
        "{}: not from the same plan as the other blobs: {why} (pass --partial to fly them \
         anyway)",
        path.display()
    )]
    Foreign {
        /// The blob.
        path: PathBuf,
        /// What differs.
        why: String,
    },
    /// A blob file.
    #[error(transparent)]
    Blob(#[from] BlobFileError),
    /// `plan.geojson` or `report.json` cannot be read or used.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// `vehicle-<k>.sortie` → k.
fn vehicle_number(name: &str) -> Option<usize> {
    let k = name.strip_prefix("vehicle-")?.strip_suffix(".sortie")?;
    if k.is_empty() || !k.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    k.parse().ok()
}

/// The per-vehicle `(blob, blob_crc32)` of a plan's `report.json`, and its `vehicles`.
struct ReportedFleet {
    vehicles: usize,
    crcs: Vec<(String, Option<String>)>,
}

fn reported_fleet(v: &serde_json::Value) -> Option<ReportedFleet> {
    let vehicles = usize::try_from(v.get("vehicles")?.as_u64()?).ok()?;
    let crcs = v
        .get("per_vehicle")
        .and_then(serde_json::Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|r| {
                    let blob = r.get("blob")?.as_str()?.to_string();
                    let crc = r
                        .get("blob_crc32")
                        .and_then(serde_json::Value::as_str)
                        .map(str::to_string);
                    Some((blob, crc))
                })
                .collect()
        })
        .unwrap_or_default();
    Some(ReportedFleet { vehicles, crcs })
}

/// Checks that the blobs `found` (by vehicle number, sorted) of `dir` make one whole plan: the
/// numbers run 1..=n with none missing, every blob is vehicle k of a fleet of n with the first
/// blob's origin, budget and profile, and — where `report.json` lists them — the plan's fleet
/// size and each blob's CRC. Returns what could not be checked.
fn check_whole(
    dir: &Path,
    found: &[(usize, Vec<u8>, Mission)],
    report: Option<&ReportedFleet>,
) -> Result<Vec<String>, PlanDirError> {
    let name = |k: usize| format!("vehicle-{k}.sortie");
    let first = &found[0].2;
    let fleet = usize::from(first.fleet_size);
    let n = found.len().max(fleet).max(report.map_or(0, |r| r.vehicles));
    for k in 1..=n {
        if !found.iter().any(|(j, _, _)| *j == k) {
            let by = match report {
                Some(r) if r.vehicles >= k => {
                    format!("report.json plans {} vehicles", r.vehicles)
                }
                _ if fleet >= k => format!(
                    "{} is vehicle {} of a fleet of {fleet}",
                    name(found[0].0),
                    first.vehicle_id + 1
                ),
                _ => format!("the folder holds {}", name(found[found.len() - 1].0)),
            };
            return Err(PlanDirError::Missing {
                dir: dir.to_path_buf(),
                missing: name(k),
                by,
            });
        }
    }
    let foreign = |k: usize, why: String| PlanDirError::Foreign {
        path: dir.join(name(k)),
        why,
    };
    if let Some(r) = report
        && r.vehicles != found.len()
    {
        return Err(foreign(
            found.len(),
            format!(
                "report.json plans {} vehicles, the folder holds {} blobs",
                r.vehicles,
                found.len()
            ),
        ));
    }
    for (k, bytes, m) in found {
        let k = *k;
        if usize::from(m.fleet_size) != found.len() {
            return Err(foreign(
                k,
                format!(
                    "it is a blob of a fleet of {}, the folder holds {} blobs",
                    m.fleet_size,
                    found.len()
                ),
            ));
        }
        if usize::from(m.vehicle_id) + 1 != k {
            return Err(foreign(
                k,
                format!("it holds vehicle {}, not vehicle {k}", m.vehicle_id + 1),
            ));
        }
        if m.origin != first.origin {
            return Err(foreign(
                k,
                format!(
                    "its mission origin differs from {}'s (another map or area)",
                    name(found[0].0)
                ),
            ));
        }
        if m.budget != first.budget || m.profile != first.profile {
            return Err(foreign(
                k,
                format!(
                    "its error budget or vehicle profile differs from {}'s",
                    name(found[0].0)
                ),
            ));
        }
        let listed = report.and_then(|r| r.crcs.iter().find(|(b, _)| *b == name(k)));
        if let (Some((_, Some(want))), Some(got)) = (listed, blob_crc32(bytes))
            && *want != got
        {
            return Err(foreign(
                k,
                format!("its CRC-32 is {got}, report.json's plan has {want}"),
            ));
        }
    }
    let mut unchecked = Vec::new();
    let has_crcs = report.is_some_and(|r| r.crcs.iter().any(|(_, c)| c.is_some()));
    if !has_crcs {
        unchecked.push(
            "no blob CRCs in report.json: the blobs were checked against each other only \
             (fleet size, vehicle numbers, origin, budget, profile)"
                .to_string(),
        );
    }
    Ok(unchecked)
}

/// Reads the blobs and the true obstacles of a plan directory. With `whole`, the blobs must
/// make the whole plan ([`check_whole`]: none missing, none foreign); without, the blobs that
/// are there are flown, in vehicle order.
pub fn load_plan_dir(dir: &Path, whole: bool) -> Result<PlanDir, PlanDirError> {
    let list = |source| PlanDirError::List {
        dir: dir.to_path_buf(),
        source,
    };
    let mut numbers: Vec<usize> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(list)? {
        let entry = entry.map_err(list)?;
        if let Some(k) = vehicle_number(&entry.file_name().to_string_lossy()) {
            numbers.push(k);
        }
    }
    numbers.sort_unstable();
    numbers.dedup();
    if numbers.is_empty() {
        return Err(PlanDirError::NotAPlan {
            dir: dir.to_path_buf(),
        });
    }
    if numbers.len() > sortie_core::config::MAX_VEHICLES {
        return Err(PlanDirError::File {
            path: dir.to_path_buf(),
            message: format!(
                "{} vehicle blobs, more than a fleet can have ({})",
                numbers.len(),
                sortie_core::config::MAX_VEHICLES
            ),
        });
    }
    let mut found = Vec::with_capacity(numbers.len());
    for k in numbers {
        let (bytes, m) = read_blob(&dir.join(format!("vehicle-{k}.sortie")))?;
        found.push((k, bytes, m));
    }
    let report_path = dir.join("report.json");
    let report = read_json_if_there(&report_path)?;
    let unchecked = if whole {
        check_whole(
            dir,
            &found,
            report.as_ref().and_then(reported_fleet).as_ref(),
        )?
    } else {
        Vec::new()
    };
    let m = found[0].2.clone();
    let frame = crate::map::Frame::new(
        f64::from(m.origin.lon_e7) * 1e-7,
        f64::from(m.origin.lat_e7) * 1e-7,
    );
    let obstacles_enu = plan_obstacles(&dir.join("plan.geojson"), &frame)?;
    let wind = match &report {
        Some(v) => plan_wind(&report_path, v)?,
        None => None,
    };
    Ok(PlanDir {
        blobs: found.into_iter().map(|(_, b, _)| b).collect(),
        obstacles_enu,
        e_map_m: f64::from(m.budget.e_map),
        separation_m: f64::from(m.failsafe.separation),
        wind,
        frame,
        unchecked,
    })
}

/// The obstacles' outer rings of a `plan.geojson`, ENU metres in `frame`.
fn plan_obstacles(
    gj: &Path,
    frame: &crate::map::Frame,
) -> Result<Vec<Vec<[f64; 2]>>, PlanDirError> {
    let bad = |message: String| PlanDirError::File {
        path: gj.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(gj).map_err(|e| bad(format!("cannot read: {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let mut obstacles_enu = Vec::new();
    for (i, f) in v
        .get("features")
        .and_then(serde_json::Value::as_array)
        .ok_or_else(|| bad("no features".into()))?
        .iter()
        .enumerate()
    {
        if f.pointer("/properties/layer")
            .and_then(serde_json::Value::as_str)
            != Some("obstacle")
        {
            continue;
        }
        let ring = f
            .pointer("/geometry/coordinates/0")
            .and_then(serde_json::Value::as_array)
            .ok_or_else(|| bad(format!("feature {i}: obstacle without a ring")))?;
        let mut pts = Vec::with_capacity(ring.len());
        for c in ring {
            let (Some(lon), Some(lat)) = (
                c.get(0).and_then(serde_json::Value::as_f64),
                c.get(1).and_then(serde_json::Value::as_f64),
            ) else {
                return Err(bad(format!("feature {i}: bad coordinate")));
            };
            pts.push(frame.to_enu(lon, lat));
        }
        obstacles_enu.push(pts);
    }
    Ok(obstacles_enu)
}

/// A JSON file, or `None` if it is not there.
fn read_json_if_there(path: &Path) -> Result<Option<serde_json::Value>, PlanDirError> {
    let bad = |message: String| PlanDirError::File {
        path: path.to_path_buf(),
        message,
    };
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(bad(format!("cannot read: {e}"))),
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| bad(format!("not JSON: {e}")))
}

/// The `wind` of a plan's `report.json`: `None` if the field is absent, an error naming the
/// file if it is not a valid wind.
fn plan_wind(path: &Path, v: &serde_json::Value) -> Result<Option<Wind>, PlanDirError> {
    let bad = |message: String| PlanDirError::File {
        path: path.to_path_buf(),
        message,
    };
    let Some(w) = v.get("wind") else {
        return Ok(None);
    };
    let wind: Wind = serde_json::from_value(w.clone()).map_err(|e| {
        bad(format!(
            "`wind` is not {{\"speed\": M/S, \"from_deg\": DEG}}: {e}"
        ))
    })?;
    wind.validate().map_err(|e| bad(format!("`wind`: {e}")))?;
    Ok(Some(wind))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mission::{FleetContext, build_blob, core_profile};
    use crate::plan::fleet::{schedule_fleet, tests as ft};
    use crate::timing::profile::VehicleProfile;
    use sortie_core::mission::{ErrorBudget, FailsafeConfig, GeoOrigin};

    /// Four fixed-wings on the quadrant tours, and one 12.5 m square building in the middle of
    /// every grid cell, 23.75 m from the edges: et1 (13.75) + the edges' stated clearance (10).
    pub(crate) fn quadrant_plan() -> (Vec<Vec<u8>>, Vec<Vec<[f64; 2]>>) {
        let (r, base, tours) = ft::quadrant_tours();
        let p = VehicleProfile::fixed_wing();
        let setup = ft::setup(&r, &p, base);
        let router = ft::LengthRouter(&r);
        let fp = schedule_fleet(&setup, &router, &[0, 1, 2, 3], &tours).unwrap();
        let ctx = FleetContext {
            origin: GeoOrigin {
                lat_e7: 500_000_000,
                lon_e7: 140_000_000,
                alt_m: 0.0,
            },
            profile: core_profile(&p),
            budget: ErrorBudget {
                e_map: 6.0,
                e_pos: 4.0,
                e_wind: 3.75,
                et1: 13.75,
            },
            layers: &setup.layers,
            roadmap: &r,
            base,
            failsafe: FailsafeConfig {
                separation: 8.0,
                ..FailsafeConfig::default()
            },
        };
        let blobs: Vec<Vec<u8>> = (0..4)
            .map(|k| build_blob(&ctx, &fp.schedules, k, &[]).unwrap().bytes)
            .collect();
        let mut obstacles = Vec::new();
        for j in 0..6 {
            for i in 0..6 {
                let (cx, cy) = (30.0 + 60.0 * i as f64, 30.0 + 60.0 * j as f64);
                obstacles.push(vec![
                    [cx - 6.25, cy - 6.25],
                    [cx + 6.25, cy - 6.25],
                    [cx + 6.25, cy + 6.25],
                    [cx - 6.25, cy + 6.25],
                ]);
            }
        }
        (blobs, obstacles)
    }

    #[test]
    fn quadrant_fleet_flies_without_collision_or_separation_loss() {
        let (blobs, obstacles) = quadrant_plan();
        let w = world(&obstacles).unwrap();
        let blobs_again = blobs.clone();
        let v = fly(
            blobs,
            &w,
            FlyOptions {
                runs: 8,
                seed: 1,
                gps_cep_m: 2.0,
                gust_accel: 0.1,
                steady_wind: [0.0; 3],
                e_map_m: 6.0,
                separation_m: 8.0,
            },
        )
        .unwrap();
        assert_eq!(v.collision_runs, 0, "min clearance {}", v.min_clearance_m);
        assert_eq!(v.separation_loss_runs, 0, "{:?}", v.min_separation_m);
        assert_eq!(v.incomplete_runs, 0);

        // Traced replays are the campaign's runs: same seeds, same summaries.
        let f = fleet(blobs_again).unwrap();
        let traced = trace_runs(&f, &w, v.options, 3, 1.0).unwrap();
        assert_eq!(traced.len(), 3);
        for (t, r) in traced.iter().zip(&v.campaign.runs) {
            assert_eq!(t.run, r.index);
            assert_eq!(t.trace.seed, r.seed);
            assert_eq!(
                sortie_sim::montecarlo::RunSummary::of(t.run, &t.metrics),
                *r
            );
            assert_eq!(t.trace.vehicles.len(), 4);
            assert!(t.trace.vehicles.iter().all(|v| v.samples.len() > 10));
        }
        assert!(
            trace_runs(&f, &w, v.options, 1, 0.0)
                .unwrap_err()
                .to_string()
                .contains("every")
        );
    }
}
