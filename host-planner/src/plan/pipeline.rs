//! [`plan`]: load the inputs, run the stages in order (each timed), and hand back every output
//! in memory. [`compute`] is the pure part: it reads and writes nothing.

use std::path::Path;
use std::time::Instant;

use super::error::PlanError;
use super::fleet::{ContingencyPlan, FleetPlan};
use super::inputs::Inputs;
use super::report::{self, BudgetReport, ContingencyReport, Report, Timings, WindCheck, r3};
use super::request::PlanInputs;
use super::stages::{self, BlobSet, NoProgress, Progress, Scheduled, Setup, Stage, Stops};
use crate::budget::ErrorBudget;
use crate::deconflict;
use crate::roadmap::RoadmapBuild;
use crate::schedule::Schedule;

/// A finished plan, in memory.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The deterministic report.
    pub report: Report,
    /// Wall-clock stage times.
    pub timings: Timings,
    /// `vehicle-<k>.sortie` bytes, k = index + 1.
    pub blobs: Vec<Vec<u8>>,
    /// `plan.geojson`.
    pub geojson: String,
    /// `plan.kml`.
    pub kml: String,
    /// SVG figures `(file name, content)`.
    pub figures: Vec<(String, String)>,
    /// The chosen schedules.
    pub schedules: Vec<Schedule>,
    /// Original obstacles' outer rings, ENU metres (the true world of a simulation).
    pub obstacles_enu: Vec<Vec<[f64; 2]>>,
    /// The error budget.
    pub budget: ErrorBudget,
    /// The onboard separation minimum written in the blobs, m.
    pub onboard_separation_m: f64,
    /// Roadmap node positions, ENU metres (index = node id).
    pub node_positions: Vec<[f64; 2]>,
}

impl Plan {
    /// Every output file `(name, bytes)` in a fixed order.
    pub fn files(&self, summary: &str) -> Vec<(String, Vec<u8>)> {
        let mut out: Vec<(String, Vec<u8>)> = self
            .blobs
            .iter()
            .enumerate()
            .map(|(k, b)| (format!("vehicle-{}.sortie", k + 1), b.clone()))
            .collect();
        let report = serde_json::to_string_pretty(&self.report).unwrap_or_default() + "\n";
        let timings = serde_json::to_string_pretty(&self.timings).unwrap_or_default() + "\n";
        out.push(("plan.geojson".into(), self.geojson.clone().into_bytes()));
        out.push(("plan.kml".into(), self.kml.clone().into_bytes()));
        out.push(("report.json".into(), report.into_bytes()));
        out.push(("timings.json".into(), timings.into_bytes()));
        out.push(("summary.txt".into(), summary.as_bytes().to_vec()));
        for (n, s) in &self.figures {
            out.push((n.clone(), s.clone().into_bytes()));
        }
        out
    }
}

/// The attribution line of the shipped maps (as their licences ask), by file name.
pub fn attribution_for(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if name.starts_with("prague-bubenec") {
        "Building footprints from the momepy `bubenec` dataset, © momepy contributors, BSD-3-Clause"
            .into()
    } else if name.contains(".osm") || name.starts_with("leeds-campus") {
        crate::map::OSM_ATTRIBUTION.into()
    } else {
        "map data: see the input file's licence".into()
    }
}

/// Loads the request's files and computes the plan, reporting nothing. Writes nothing.
pub fn plan(request: &PlanInputs) -> Result<Plan, PlanError> {
    compute(&Inputs::load(request)?, &NoProgress)
}

/// The whole plan from loaded inputs: every stage in order, each timed. Reads and writes no
/// file; `progress` hears when each stage starts.
pub fn compute(inputs: &Inputs, progress: &dyn Progress) -> Result<Plan, PlanError> {
    let t_all = Instant::now();
    let mut timings = Timings::default();
    timings.push_ms(Stage::Inputs, inputs.load_ms[0]);
    timings.push_ms(Stage::Map, inputs.load_ms[1]);
    let mut notes: Vec<String> = Vec::new();

    let t = Instant::now();
    progress.stage(Stage::Roadmap, "building the roadmap");
    let setup = stages::setup(inputs)?;
    let build = stages::build_roadmap(&inputs.map, &setup, &inputs.config.roadmap)?;
    timings.push(Stage::Roadmap, t);

    let t = Instant::now();
    let mut stops = stages::stops(inputs, &setup, &build)?;
    timings.push(Stage::Stops, t);

    let t = Instant::now();
    let detail = format!("travel times between {} stops", stops.targets.len() + 1);
    progress.stage(Stage::TravelTimes, &detail);
    let times = stages::travel_times(inputs, &setup, &build, &mut stops)?;
    timings.push(Stage::TravelTimes, t);

    let t = Instant::now();
    let (division, m) = (inputs.request.division, inputs.request.vehicles);
    progress.stage(
        Stage::Tours,
        &format!("tours: {division} for {m} vehicle(s)"),
    );
    let tours = stages::tours(inputs, &build, &times, &mut notes)?;
    timings.push(Stage::Tours, t);

    let t = Instant::now();
    progress.stage(Stage::Schedules, "timing and deconflicting the schedules");
    let base = stops.base;
    let scheduled = stages::schedules(inputs, &setup, &build, base, &times, &tours, &mut notes)?;
    timings.push(Stage::Schedules, t);

    let t = Instant::now();
    progress.stage(Stage::Contingencies, "contingencies (loss of each vehicle)");
    let conts = stages::contingencies(inputs, &scheduled, &times, &tours, &mut notes)?;
    timings.push(Stage::Contingencies, t);

    let feasible = times.feasible();
    let mut rep = build_report(inputs, &setup, &build, &stops, &scheduled, &conts, feasible);
    rep.notes = notes;
    check_conflicts(inputs, &scheduled, &rep)?;

    let t = Instant::now();
    let fp = &scheduled.fleet;
    let layers = &scheduled.setup.layers;
    let blobs: BlobSet = stages::blobs(inputs, &setup, &build, base, fp, layers, &conts)?;
    rep.per_vehicle.clone_from(&blobs.per_vehicle);
    timings.push(Stage::Blobs, t);

    let t = Instant::now();
    let exports = stages::exports(&inputs.map, &build, fp, base, &rep);
    timings.push(Stage::Exports, t);
    rep.wind_check = check_wind(inputs, &setup, &blobs, &exports.obstacles_enu)?;
    timings.total_ms = inputs.load_ms.iter().sum::<f64>() + t_all.elapsed().as_secs_f64() * 1e3;

    Ok(Plan {
        report: rep,
        timings,
        blobs: blobs.blobs,
        geojson: exports.geojson,
        kml: exports.kml,
        figures: exports.figures,
        schedules: scheduled.fleet.schedules,
        obstacles_enu: exports.obstacles_enu,
        budget: setup.budget,
        onboard_separation_m: blobs.onboard_separation_m,
        node_positions: build.roadmap.nodes.iter().map(|n| n.pos).collect(),
    })
}

/// GPS error of the wind check's flights, m CEP (the simulator's default receiver).
const WIND_CHECK_CEP_M: f64 = 2.0;

/// Flies the fleet `inputs.request.wind_check_runs` times in the plan's own (non-calm) wind,
/// with GPS error, over the true (unbuffered) buildings: the plan is issued only if every
/// flight is collision-free, separated and complete.
fn check_wind(
    inputs: &Inputs,
    setup: &Setup,
    blobs: &BlobSet,
    obstacles_enu: &[Vec<[f64; 2]>],
) -> Result<Option<WindCheck>, PlanError> {
    let runs = inputs.request.wind_check_runs;
    if setup.wind.is_calm() || runs == 0 {
        return Ok(None);
    }
    let options = super::fly::FlyOptions {
        runs,
        seed: inputs.request.seed,
        gps_cep_m: WIND_CHECK_CEP_M,
        gust_accel: 0.0,
        steady_wind: super::fly::steady_wind(&setup.wind),
        e_map_m: setup.budget.e_map_m,
        separation_m: blobs.onboard_separation_m,
    };
    let v = super::fly::fly_among(blobs.blobs.clone(), obstacles_enu, options)
        .map_err(PlanError::WindCheck)?;
    if v.collision_runs + v.separation_loss_runs + v.incomplete_runs > 0 {
        return Err(PlanError::WindNotHeld {
            speed: setup.wind.speed,
            from_deg: setup.wind.from_deg,
            runs,
            collided: v.collision_runs,
            lost: v.separation_loss_runs,
            incomplete: v.incomplete_runs,
            min_clearance_m: v.min_clearance_m,
            max_cross_track_m: v.max_cross_track_m,
        });
    }
    Ok(Some(WindCheck {
        wind: setup.wind,
        runs,
        seed: inputs.request.seed,
        gps_cep_m: WIND_CHECK_CEP_M,
        min_clearance_m: v.min_clearance_m,
        min_separation_m: v.min_separation_m,
        max_cross_track_m: v.max_cross_track_m,
    }))
}

/// An independent final check of the chosen schedules: conflicts left are refused (carrying
/// the report) unless `--allow-conflicts`.
fn check_conflicts(inputs: &Inputs, s: &Scheduled<'_>, rep: &Report) -> Result<(), PlanError> {
    let tracks: Vec<_> = s.fleet.schedules.iter().map(Schedule::track).collect();
    let remaining = deconflict::all_conflicts(&tracks, &s.setup.traffic, s.setup.separation);
    if remaining.is_empty() || inputs.request.allow_conflicts {
        return Ok(());
    }
    let frame = inputs.map.frame;
    Err(PlanError::Conflicts {
        count: remaining.len(),
        first: report::conflict_report(&remaining[0], &|p| frame.lonlat_array(p)),
        report: Box::new(rep.clone()),
    })
}

/// The deterministic report (per-vehicle figures are added with the blobs).
fn build_report(
    inputs: &Inputs,
    setup: &Setup,
    build: &RoadmapBuild,
    stops: &Stops,
    s: &Scheduled<'_>,
    conts: &[ContingencyPlan],
    feasible: usize,
) -> Report {
    let (req, map, budget) = (&inputs.request, &inputs.map, &setup.budget);
    let frame = map.frame;
    let to_ll = |p: [f64; 2]| frame.lonlat_array(p);
    let fp: &FleetPlan = &s.fleet;
    let tour_times = fp.schedules.iter().map(|s| s.tour_time_s);
    Report {
        generator: format!(
            "sortie {} plan, blob format v{}",
            env!("CARGO_PKG_VERSION"),
            sortie_core::mission::VERSION
        ),
        map: req.map.display().to_string(),
        attribution: attribution_for(&req.map),
        obstacles: map.obstacles.len(),
        map_warnings: map.warnings.iter().map(|w| w.to_string()).collect(),
        seed: req.seed,
        vehicles: req.vehicles,
        profile: inputs.profile.name.clone(),
        division: req.division,
        objective: req.objective,
        wind: setup.wind,
        wind_check: None,
        budget: BudgetReport {
            e_map_m: r3(budget.e_map_m),
            e_pos_m: r3(budget.e_pos_m),
            e_wind_m: r3(budget.e_wind_m),
            et1_m: r3(budget.et1()),
            p_miss: budget.p_miss,
        },
        roadmap_nodes: build.roadmap.nodes.len(),
        roadmap_edges: build.roadmap.edges.len(),
        base_lonlat: frame
            .lonlat(build.roadmap.nodes[stops.base as usize].pos.into())
            .rounded_e7()
            .into(),
        base_node: stops.base,
        base_snap_m: r3(stops.base_snap_m),
        targets_requested: stops.requested,
        targets_feasible: feasible,
        infeasible_targets: stops.infeasible.clone(),
        separation: s.setup.separation,
        layers_m: s.setup.layers.clone(),
        launch_interval_s: s.setup.launch_interval_s,
        per_vehicle: vec![],
        max_tour_time_s: r3(tour_times.clone().fold(0.0, f64::max)),
        min_tour_time_s: r3(tour_times.fold(f64::INFINITY, f64::min)),
        total_energy_j: r3(fp.schedules.iter().map(|s| s.energy_j).sum()),
        deconfliction: report::resolution_reports(&fp.deconfliction, &s.setup.layers, &to_ll),
        unresolved_conflicts: fp
            .deconfliction
            .unresolved
            .iter()
            .map(|c| report::conflict_report(c, &to_ll))
            .collect(),
        traffic: inputs.traffic.iter().map(|t| t.id.clone()).collect(),
        contingencies: conts.iter().map(contingency_report).collect(),
        notes: vec![],
    }
}

fn contingency_report(c: &ContingencyPlan) -> ContingencyReport {
    let times: Vec<(usize, f64)> = c
        .fleet
        .schedules
        .iter()
        .map(|s| (s.vehicle + 1, r3(s.tour_time_s)))
        .collect();
    ContingencyReport {
        lost: c.lost + 1,
        max_tour_time_s: times.iter().map(|x| x.1).fold(0.0, f64::max),
        tour_times_s: times,
        conflicts_found: c
            .fleet
            .deconfliction
            .resolutions
            .iter()
            .map(|r| r.conflicts.len())
            .sum(),
        resolved: c.fleet.deconfliction.unresolved.is_empty(),
    }
}
