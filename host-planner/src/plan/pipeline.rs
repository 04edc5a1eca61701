//! [`plan`]: every stage of `sortie plan`, in order, each timed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use geo::Contains;
use serde_json::{Value, json};

use super::fleet::{self, ContingencyPlan, FleetPlan, FleetSetup, Router};
use super::report::{
    self, BudgetReport, ContingencyReport, InfeasibleTarget, Report, Timings, VehicleReport, r3,
};
use super::{PlanParams, split_plan_section};
use crate::budget::ErrorBudget;
use crate::config::Config;
use crate::deconflict::{self, FixedTrack, Separation};
use crate::export::geojson::LayerWriter;
use crate::export::{kml, plan_geojson, plan_svg};
use crate::map::{self, LoadOptions, MapData};
use crate::mission::{self, FleetContext};
use crate::paths::{self, TravelTimes};
use crate::roadmap::{self, EdgeId, NodeId, RoadmapBuild};
use crate::schedule::{RoadPath, Schedule};
use crate::timing::profile::VehicleProfile;
use crate::timing::wind::Wind;
use crate::tours::{self, Matrix, MinMaxObjective, MinMaxOptions};
use crate::traffic;

/// How targets are allocated to vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Division {
    /// Uniform region division (equal areas), one TSP per region.
    Urd,
    /// K-means + Voronoi regions, one TSP per region.
    Kvrd,
    /// The direct min-max mTSP (default).
    #[default]
    MinMax,
}

impl std::str::FromStr for Division {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "urd" => Ok(Division::Urd),
            "kvrd" => Ok(Division::Kvrd),
            "minmax" => Ok(Division::MinMax),
            o => Err(format!(
                "unknown division `{o}` (expected urd, kvrd or minmax)"
            )),
        }
    }
}

impl Division {
    fn name(self) -> &'static str {
        match self {
            Division::Urd => "urd",
            Division::Kvrd => "kvrd",
            Division::MinMax => "minmax",
        }
    }
}

/// What the allocation minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Objective {
    /// The longest tour's time (the mission time).
    #[default]
    Time,
    /// Total energy, each tour within the vehicle's endurance.
    Energy,
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "time" => Ok(Objective::Time),
            "energy" => Ok(Objective::Energy),
            o => Err(format!("unknown objective `{o}` (expected time or energy)")),
        }
    }
}

/// Everything `sortie plan` is asked.
#[derive(Debug, Clone)]
pub struct PlanInputs {
    /// Map file.
    pub map: PathBuf,
    /// Number of vehicles.
    pub vehicles: usize,
    /// Allocation method.
    pub division: Division,
    /// Objective.
    pub objective: Objective,
    /// Vehicle profile: built-in name or TOML file.
    pub profile: String,
    /// TOML configuration file.
    pub config: Option<PathBuf>,
    /// Base (lon, lat); default: the roadmap node nearest the mission area's centre.
    pub base: Option<[f64; 2]>,
    /// Targets file (GeoJSON points, or `lon,lat` lines); default: every roadmap node.
    pub targets: Option<PathBuf>,
    /// Known traffic file.
    pub traffic: Option<PathBuf>,
    /// Known mean wind (`--wind`); overrides the configuration's `[plan] wind`. `None`: the
    /// configuration's, else calm.
    pub wind: Option<Wind>,
    /// Seed.
    pub seed: u64,
    /// Write the blobs even if conflicts remain.
    pub allow_conflicts: bool,
    /// Progress on stderr.
    pub progress: bool,
}

impl PlanInputs {
    /// Defaults for a map and fleet size.
    pub fn new(map: PathBuf, vehicles: usize) -> Self {
        PlanInputs {
            map,
            vehicles,
            division: Division::MinMax,
            objective: Objective::Time,
            profile: "fixed-wing".into(),
            config: None,
            base: None,
            targets: None,
            traffic: None,
            wind: None,
            seed: 0,
            allow_conflicts: false,
            progress: false,
        }
    }
}

/// Why a plan could not be made. The message names the input and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// Bad request (fleet size, base, targets, options).
    #[error("{0}")]
    Input(String),
    /// A stage failed.
    #[error("{stage}: {msg}")]
    Stage {
        /// The stage.
        stage: &'static str,
        /// What happened.
        msg: String,
    },
    /// Conflicts that could not be resolved (and `--allow-conflicts` was not given).
    #[error(
        "{count} conflict(s) could not be resolved by reversal, altitude layers or launch slots \
         (first: vehicle {first}); no blob written (use --allow-conflicts to write them anyway)"
    )]
    Conflicts {
        /// Number of unresolved conflicts.
        count: usize,
        /// A description of the first.
        first: String,
        /// The report as far as it got (for inspection).
        report: Box<Report>,
    },
}

fn stage(stage: &'static str) -> impl Fn(String) -> PlanError {
    move |msg| PlanError::Stage { stage, msg }
}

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

/// The attribution line of the shipped maps (from `data/README.md`), by file name.
pub fn attribution_for(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if name.starts_with("prague-bubenec") {
        "Building footprints from the momepy `bubenec` dataset, © momepy contributors, BSD-3-Clause"
            .into()
    } else if name.contains(".osm") || name.starts_with("leeds-campus") {
        "© OpenStreetMap contributors. Data available under the Open Database License (ODbL) 1.0, \
         https://www.openstreetmap.org/copyright"
            .into()
    } else {
        "map data: see the input file's licence".into()
    }
}

/// Router over the all-pairs travel times.
struct MatrixRouter<'a> {
    tt: &'a TravelTimes,
    index: BTreeMap<NodeId, usize>,
}

impl Router for MatrixRouter<'_> {
    fn path(&self, from: NodeId, to: NodeId) -> Option<RoadPath> {
        let (i, j) = (*self.index.get(&from)?, *self.index.get(&to)?);
        self.tt.path(i, j).map(|p| RoadPath {
            nodes: p.nodes,
            edges: p.edges,
        })
    }
    fn time(&self, from: NodeId, to: NodeId) -> f64 {
        match (self.index.get(&from), self.index.get(&to)) {
            (Some(&i), Some(&j)) => self.tt.time(i, j).map_or(f64::INFINITY, f64::from),
            _ => f64::INFINITY,
        }
    }
    fn path_after(&self, arrived_by: Option<EdgeId>, from: NodeId, to: NodeId) -> Option<RoadPath> {
        let Some(e) = arrived_by else {
            return self.path(from, to);
        };
        let (i, j) = (*self.index.get(&from)?, *self.index.get(&to)?);
        self.tt.path_after(e, i, j).map(|p| RoadPath {
            nodes: p.nodes,
            edges: p.edges,
        })
    }
}

/// "N infeasible: K × reason; …" with each distinct reason once (most frequent first) and
/// the first target it applies to.
fn infeasible_summary(infeasible: &[InfeasibleTarget]) -> String {
    if infeasible.is_empty() {
        return "no target was given".into();
    }
    let mut by_reason: Vec<(&str, usize, usize)> = Vec::new();
    for t in infeasible {
        // Group by the reason's text before its first number-specific part.
        let key = t
            .reason
            .split(" with clearance")
            .next()
            .unwrap_or(&t.reason);
        match by_reason.iter_mut().find(|(k, _, _)| *k == key) {
            Some(r) => r.1 += 1,
            None => by_reason.push((key, 1, t.index)),
        }
    }
    by_reason.sort_by_key(|r| std::cmp::Reverse(r.1));
    let parts: Vec<String> = by_reason
        .iter()
        .map(|(k, n, first)| format!("{n} × {k} (first: target {first})"))
        .collect();
    format!(
        "all {} target(s) are infeasible: {}",
        infeasible.len(),
        parts.join("; ")
    )
}

fn progress(on: bool, msg: &str) {
    if on {
        eprintln!("[sortie plan] {msg}");
    }
}

/// Reads target points: GeoJSON (Point / MultiPoint features) or text lines `lon,lat`.
fn read_targets(path: &Path) -> Result<Vec<[f64; 2]>, PlanError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| PlanError::Input(format!("targets file {file}: cannot read: {e}")))?;
    let bad = |m: String| PlanError::Input(format!("targets file {file}: {m}"));
    let check = |p: [f64; 2], at: String| {
        if p.iter().all(|v| v.is_finite()) && p[0].abs() <= 180.0 && p[1].abs() <= 90.0 {
            Ok(p)
        } else {
            Err(bad(format!("{at}: ({}, {}) is not a lon/lat", p[0], p[1])))
        }
    };
    if text.trim_start().starts_with('{') {
        let v: Value =
            serde_json::from_str(&text).map_err(|e| bad(format!("not valid JSON: {e}")))?;
        let feats = v
            .get("features")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_else(|| vec![v.clone()]);
        let mut out = Vec::new();
        for (i, f) in feats.iter().enumerate() {
            let g = f.get("geometry").unwrap_or(f);
            let num = |c: &Value| -> Option<[f64; 2]> {
                Some([c.get(0)?.as_f64()?, c.get(1)?.as_f64()?])
            };
            match g.get("type").and_then(Value::as_str) {
                Some("Point") => {
                    let c = g
                        .get("coordinates")
                        .and_then(num)
                        .ok_or_else(|| bad(format!("feature {i}: bad Point coordinates")))?;
                    out.push(check(c, format!("feature {i}"))?);
                }
                Some("MultiPoint") => {
                    for (j, c) in g
                        .get("coordinates")
                        .and_then(Value::as_array)
                        .ok_or_else(|| bad(format!("feature {i}: bad MultiPoint")))?
                        .iter()
                        .enumerate()
                    {
                        let c = num(c).ok_or_else(|| bad(format!("feature {i} point {j}")))?;
                        out.push(check(c, format!("feature {i} point {j}"))?);
                    }
                }
                other => {
                    return Err(bad(format!(
                        "feature {i}: expected a Point or MultiPoint, found {other:?}"
                    )));
                }
            }
        }
        return Ok(out);
    }
    let mut out = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let parts: Vec<&str> = l.split(',').map(str::trim).collect();
        let p = match parts.as_slice() {
            [a, b] => [a.parse::<f64>(), b.parse::<f64>()],
            _ => return Err(bad(format!("line {}: expected `lon,lat`", ln + 1))),
        };
        let (Ok(lon), Ok(lat)) = (&p[0], &p[1]) else {
            return Err(bad(format!("line {}: `{l}` is not two numbers", ln + 1)));
        };
        out.push(check([*lon, *lat], format!("line {}", ln + 1))?);
    }
    if out.is_empty() {
        return Err(bad("no target points".into()));
    }
    Ok(out)
}

/// Which obstacle (if any) contains `p`, and whether `p` is inside the buffered obstacles.
fn obstacle_at(map: &MapData, build: &RoadmapBuild, p: [f64; 2]) -> (Option<String>, bool) {
    let pt = geo::Point::new(p[0], p[1]);
    let inside = map
        .obstacles
        .iter()
        .find(|o| o.polygon.contains(&pt))
        .map(|o| o.id.clone());
    let buffered = build.buffered.contains(&pt);
    (inside, buffered)
}

fn nearest_node(
    build: &RoadmapBuild,
    p: [f64; 2],
    allowed: &dyn Fn(usize) -> bool,
) -> Option<(NodeId, f64)> {
    build
        .roadmap
        .nodes
        .iter()
        .enumerate()
        .filter(|(i, _)| allowed(*i))
        .map(|(i, n)| (i as NodeId, (n.pos[0] - p[0]).hypot(n.pos[1] - p[1])))
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
}

/// Gives every vehicle without a target (matrix indices, the base `0` not listed) the target
/// whose move to it costs least under `cost` (its out-and-back trip minus what its removal
/// saves), taken from a tour that keeps at least one. Ties go to the lowest tour, then position.
/// Returns how many vehicles were filled.
fn fill_idle(tours: &mut [Vec<usize>], cost: &Matrix) -> usize {
    let mut filled = 0;
    for k in 0..tours.len() {
        if !tours[k].is_empty() {
            continue;
        }
        let mut best: Option<(f64, usize, usize)> = None;
        for (r, t) in tours.iter().enumerate() {
            if t.len() < 2 {
                continue;
            }
            for (i, &v) in t.iter().enumerate() {
                let prev = if i == 0 { 0 } else { t[i - 1] };
                let next = t.get(i + 1).copied().unwrap_or(0);
                let saved = cost.get(prev, v) + cost.get(v, next) - cost.get(prev, next);
                let delta = cost.get(0, v) + cost.get(v, 0) - saved;
                if best.is_none_or(|b| delta < b.0) {
                    best = Some((delta, r, i));
                }
            }
        }
        let Some((_, r, i)) = best else { break };
        let v = tours[r].remove(i);
        tours[k].push(v);
        filled += 1;
    }
    filled
}

/// Waypoints of `s` (outside the launch and landing ramps, where the ground speed is below
/// `vmin` by design) whose planned ground speed needs an airspeed below `vmin` in `wind`.
fn below_vmin_airspeed(s: &Schedule, wind: &Wind, vmin: f64) -> usize {
    s.waypoints
        .windows(2)
        .filter(|w| {
            let (dx, dy) = (w[1].pos[0] - w[0].pos[0], w[1].pos[1] - w[0].pos[1]);
            let l = dx.hypot(dy);
            l > 1e-6
                && w[0].speed >= vmin - 1e-9
                && wind.airspeed_for(w[0].speed, [dx / l, dy / l]) < vmin - 1e-6
        })
        .count()
}

/// The wind to plan in: `--wind`, else the configuration's `[plan] wind`, else calm. Refused
/// (naming where it came from) when it is not slower than the airspeed the schedules are timed
/// at: with a wind `W ≥ va` every ground velocity `air + wind` has a downwind component
/// `≥ W − va ≥ 0`, so no closed tour can return to the base and every target would be
/// unreachable.
fn plan_wind(
    inputs: &PlanInputs,
    params: &PlanParams,
    profile: &VehicleProfile,
    timing: &VehicleProfile,
) -> Result<Wind, PlanError> {
    let (wind, source) = match (inputs.wind, params.wind) {
        (Some(w), _) => (w, "--wind".to_string()),
        (None, Some(w)) => (
            w,
            format!(
                "[plan] wind of config {}",
                inputs
                    .config
                    .as_deref()
                    .map_or(String::new(), |p| p.display().to_string())
            ),
        ),
        (None, None) => return Ok(Wind::CALM),
    };
    wind.validate()
        .map_err(|e| PlanError::Input(format!("{source}: {e}")))?;
    if wind.speed >= timing.vmax {
        return Err(PlanError::Input(format!(
            "{source} {},{}: the wind ({wind}) is not slower than the airspeed the schedules are \
             timed at, {:.2} m/s (profile `{}`: vmax {} m/s less [plan] speed_margin {}); against \
             it the vehicle makes no headway, so no tour can return to the base and every \
             target is unreachable",
            wind.speed, wind.from_deg, timing.vmax, profile.name, profile.vmax, params.speed_margin
        )));
    }
    Ok(wind)
}

/// Computes the whole plan in memory. Nothing is written.
pub fn plan(inputs: &PlanInputs) -> Result<Plan, PlanError> {
    let mut timings = Timings::default();
    let t_all = Instant::now();
    let m = inputs.vehicles;
    if m == 0 {
        return Err(PlanError::Input(
            "--vehicles 0: a plan needs at least one vehicle".into(),
        ));
    }
    if m > sortie_core::config::MAX_VEHICLES {
        return Err(PlanError::Input(format!(
            "--vehicles {m}: the onboard core flies fleets of at most {} (sortie_core::config::MAX_VEHICLES)",
            sortie_core::config::MAX_VEHICLES
        )));
    }

    // Configuration, profile, budget.
    let t = Instant::now();
    let (cfg, params) = match &inputs.config {
        None => (Config::default(), PlanParams::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| {
                PlanError::Input(format!("config {}: cannot read: {e}", p.display()))
            })?;
            let (rest, params) = split_plan_section(&text)
                .map_err(|e| PlanError::Input(format!("config {}: {e}", p.display())))?;
            let cfg = Config::from_toml_str(&rest)
                .map_err(|e| PlanError::Input(format!("config {}: {e}", p.display())))?;
            (cfg, params)
        }
    };
    let profile =
        VehicleProfile::load(&inputs.profile).map_err(|e| PlanError::Input(e.to_string()))?;
    let budget = ErrorBudget::new(&cfg.budget).map_err(|e| PlanError::Input(e.to_string()))?;
    let et1 = budget.et1();
    let timing_profile = fleet::timing_profile(&profile, params.speed_margin, params.accel_margin);
    let wind = plan_wind(inputs, &params, &profile, &timing_profile)?;
    let traffic_in = match &inputs.traffic {
        Some(p) => traffic::load(p).map_err(|e| PlanError::Input(e.to_string()))?,
        None => vec![],
    };
    let target_points = match &inputs.targets {
        Some(p) => Some(read_targets(p)?),
        None => None,
    };
    timings.push("inputs", t);

    // Map and roadmap.
    let t = Instant::now();
    progress(
        inputs.progress,
        &format!("reading {}", inputs.map.display()),
    );
    let map = map::load_with(
        &inputs.map,
        &LoadOptions {
            area_lonlat: None,
            margin_m: cfg.roadmap.area_margin_m,
        },
    )
    .map_err(|e| PlanError::Input(e.to_string()))?;
    timings.push("map", t);
    let t = Instant::now();
    progress(inputs.progress, "building the roadmap");
    let build =
        roadmap::build(&map, et1, &cfg.roadmap).map_err(|e| stage("roadmap")(e.to_string()))?;
    if build.roadmap.nodes.is_empty() {
        return Err(stage("roadmap")(
            "the roadmap is empty: the buffered obstacles leave no free corridor".into(),
        ));
    }
    timings.push("roadmap", t);
    let frame = map.frame;
    let to_ll = |p: [f64; 2]| {
        let (lon, lat) = frame.to_lonlat(p);
        [lon, lat]
    };
    let area = map.area;
    let in_area =
        |p: [f64; 2]| p[0] >= area[0] && p[0] <= area[2] && p[1] >= area[1] && p[1] <= area[3];

    // Base.
    let t = Instant::now();
    let base_req = match inputs.base {
        Some([lon, lat]) => {
            let p = frame.to_enu(lon, lat);
            if !in_area(p) {
                return Err(PlanError::Input(format!(
                    "--base {lon},{lat} lies outside the mission area of {}",
                    inputs.map.display()
                )));
            }
            let (inside, buffered) = obstacle_at(&map, &build, p);
            if let Some(id) = inside {
                return Err(PlanError::Input(format!(
                    "--base {lon},{lat} lies inside obstacle `{id}`"
                )));
            }
            if buffered {
                return Err(PlanError::Input(format!(
                    "--base {lon},{lat} lies within et1 = {et1:.2} m of an obstacle (inside the buffer)"
                )));
            }
            p
        }
        None => [0.5 * (area[0] + area[2]), 0.5 * (area[1] + area[3])],
    };
    let (base, base_snap) = nearest_node(&build, base_req, &|_| true)
        .ok_or_else(|| stage("base")("the roadmap has no node".into()))?;

    // Targets.
    let mut infeasible: Vec<InfeasibleTarget> = Vec::new();
    let mut targets: Vec<NodeId> = Vec::new();
    let requested;
    match &target_points {
        None => {
            requested = build.roadmap.nodes.len();
            targets.extend((0..build.roadmap.nodes.len() as NodeId).filter(|&n| n != base));
        }
        Some(pts) => {
            requested = pts.len();
            for (i, ll) in pts.iter().enumerate() {
                let p = frame.to_enu(ll[0], ll[1]);
                if !in_area(p) {
                    return Err(PlanError::Input(format!(
                        "target {i} ({}, {}) lies outside the mission area of {}",
                        ll[0],
                        ll[1],
                        inputs.map.display()
                    )));
                }
                let (inside, buffered) = obstacle_at(&map, &build, p);
                let reason = match (inside, buffered) {
                    (Some(id), _) => Some(format!("inside obstacle `{id}`")),
                    (None, true) => Some(format!("within et1 = {et1:.2} m of an obstacle")),
                    _ => None,
                };
                if let Some(reason) = reason {
                    infeasible.push(InfeasibleTarget {
                        index: i,
                        lonlat: *ll,
                        reason,
                    });
                    continue;
                }
                if let Some((n, _)) = nearest_node(&build, p, &|_| true)
                    && n != base
                    && !targets.contains(&n)
                {
                    targets.push(n);
                }
            }
        }
    }
    // A vehicle that cannot stop turns around at a dead end only if the node has room for the
    // turn circle (SPEC: et2(0) = b1 + 2·rmin); otherwise the target is infeasible.
    if !profile.hover_capable() {
        let need = crate::budget::et2(0.0, profile.vmin, profile.vmax, profile.amax);
        let r = &build.roadmap;
        targets.retain(|&n| {
            let node = &r.nodes[n as usize];
            let dead_end = r.adjacency[n as usize].len() <= 1;
            if dead_end && node.clearance < need {
                infeasible.push(InfeasibleTarget {
                    index: n as usize,
                    lonlat: to_ll(node.pos),
                    reason: format!(
                        "dead end with clearance {:.2} m: a vehicle with vmin {} m/s needs et2(0) = {need:.2} m to turn around",
                        node.clearance, profile.vmin
                    ),
                });
                false
            } else {
                true
            }
        });
    }
    timings.push("base+targets", t);

    // Travel times.
    let t = Instant::now();
    progress(
        inputs.progress,
        &format!("travel times between {} stops", targets.len() + 1),
    );
    let mut stops: Vec<NodeId> = vec![base];
    stops.extend(&targets);
    let tt = paths::all_pairs_continuing(
        &build.roadmap,
        &stops,
        &profile,
        &wind,
        paths::Objective::Time,
    )
    .map_err(|e| stage("travel times")(e.to_string()))?;
    // Targets the base cannot reach (or return from) are infeasible.
    let mut keep: Vec<usize> = vec![0];
    for (i, &n) in stops.iter().enumerate().skip(1) {
        if tt.time(0, i).is_some() && tt.time(i, 0).is_some() {
            keep.push(i);
        } else {
            infeasible.push(InfeasibleTarget {
                index: i - 1,
                lonlat: to_ll(build.roadmap.nodes[n as usize].pos),
                reason: "no flyable path from and back to the base that can be continued after \
                         arriving (turn or clearance limits)"
                    .into(),
            });
        }
    }
    let feasible = keep.len() - 1;
    if feasible == 0 {
        return Err(PlanError::Input(format!(
            "no feasible target to visit for the {} profile: {}",
            profile.name,
            infeasible_summary(&infeasible)
        )));
    }
    if m > feasible {
        return Err(PlanError::Input(format!(
            "--vehicles {m} is more than the {feasible} feasible target(s): every vehicle needs one"
        )));
    }
    timings.push("travel times", t);

    // Allocation and tours.
    let t = Instant::now();
    progress(
        inputs.progress,
        &format!("tours: {} for {m} vehicle(s)", inputs.division.name()),
    );
    let n = keep.len();
    let matrix = Matrix::from_fn(n, |i, j| {
        tt.time(keep[i], keep[j]).map_or(f64::INFINITY, f64::from)
    });
    let mut notes: Vec<String> = Vec::new();
    if inputs.objective == Objective::Energy && inputs.division != Division::MinMax {
        return Err(PlanError::Input(format!(
            "--objective energy needs --division minmax: --division {} balances tour times \
             region by region and has no energy objective",
            inputs.division.name()
        )));
    }
    let energy_matrix = (inputs.objective == Objective::Energy).then(|| {
        Matrix::from_fn(n, |i, j| {
            tt.energy(keep[i], keep[j]).map_or(f64::INFINITY, f64::from)
        })
    });
    let objective = match &energy_matrix {
        None => MinMaxObjective::LongestTour,
        Some(energy) => {
            let limit = profile.endurance.energy_j.unwrap_or(f64::INFINITY);
            MinMaxObjective::Energy {
                energy: energy.clone(),
                endurance: vec![limit; m],
            }
        }
    };
    let tours_idx: Vec<Vec<usize>> = match inputs.division {
        Division::MinMax => {
            // Iterations are cheap on small problems: the budget grows as 2,000 / n (×1…×8).
            let iterations = params.solver_iterations * (2000 / n.max(1)).clamp(1, 8) as u64;
            let opts = MinMaxOptions {
                objective,
                time_limit: Duration::from_secs_f64(params.solver_time_s),
                seed: inputs.seed,
                runs: 2,
                parallel: true,
                max_iterations: Some(iterations),
                stall_iterations: Some(iterations / 2),
                progress: inputs.progress,
            };
            let sol = tours::solve_minmax(&matrix, &vec![0; m], &opts)
                .map_err(|e| stage("tours")(e.to_string()))?;
            if !sol.feasible {
                return Err(stage("tours")(
                    "no allocation keeps every tour within the vehicle's endurance".into(),
                ));
            }
            notes.push(format!(
                "min-max mTSP: longest {:.1} s, total {:.1} s, {} iterations",
                sol.max_cost, sol.total_cost, sol.iterations
            ));
            if let Some(e) = &sol.energies {
                if profile.endurance.energy_j.is_none()
                    && let Some(t) = profile.endurance.time_s
                {
                    notes.push(format!(
                        "energy objective: the profile's endurance is a flight time ({t} s), \
                         which the energy search does not bound; it is checked on the flown schedules"
                    ));
                }
                notes.push(format!(
                    "energy objective: {:.1} kJ in total over the travel-time matrix (largest tour {:.1} kJ)",
                    e.iter().sum::<f64>() / 1e3,
                    e.iter().copied().fold(0.0, f64::max) / 1e3
                ));
            }
            let mut tours: Vec<Vec<usize>> = sol
                .tours
                .into_iter()
                .map(|t| t.into_iter().filter(|&i| i != 0).collect())
                .collect();
            let filled = fill_idle(&mut tours, energy_matrix.as_ref().unwrap_or(&matrix));
            if filled > 0 {
                notes.push(format!(
                    "{filled} vehicle(s) left without a target by the solver (the least-energy \
                     allocation saves their trips out of and back into the base) each took the \
                     target that costs least to move: every vehicle of --vehicles {m} flies"
                ));
            }
            tours
        }
        Division::Urd | Division::Kvrd => {
            // Region division over the target positions (matrix indices 1..n), one TSP per
            // region from the base, then NEA (node exchange) to equalise the tour times.
            let pos: Vec<[f64; 2]> = (1..n)
                .map(|i| build.roadmap.nodes[stops[keep[i]] as usize].pos)
                .collect();
            let (regions, adjacency) = if inputs.division == Division::Urd {
                (
                    tours::urd(&pos, map.area, m),
                    Some(tours::strip_adjacency(m)),
                )
            } else {
                (tours::kvrd(&pos, m, inputs.seed).0, None)
            };
            let regions: Vec<Vec<usize>> = regions
                .into_iter()
                .map(|r| r.into_iter().map(|i| i + 1).collect())
                .collect();
            if let Some(k) = regions.iter().position(Vec::is_empty) {
                return Err(PlanError::Input(format!(
                    "--division {}: region {} holds no target; use fewer vehicles or --division minmax",
                    inputs.division.name(),
                    k + 1
                )));
            }
            let opts = tours::NeaOptions {
                adjacency,
                tsp: tours::TspOptions {
                    time_limit: Duration::from_secs_f64(params.solver_time_s),
                    seed: inputs.seed,
                    max_generations: Some(params.region_tsp_generations),
                    stall_generations: Some(40),
                    ..tours::TspOptions::default()
                },
                max_exchanges: params.nea_max_exchanges,
                ..tours::NeaOptions::default()
            };
            let res = tours::nea(&matrix, &vec![Some(0); m], regions, &opts);
            notes.push(format!(
                "{} + NEA: {} exchange(s), spread {:.1} s, stop {:?}",
                inputs.division.name(),
                res.exchanges.len(),
                res.spread,
                res.stop
            ));
            res.tours
                .into_iter()
                .map(|t| t.order.into_iter().filter(|&i| i != 0).collect())
                .collect()
        }
    };
    // Matrix index → roadmap node.
    let tours_nodes: Vec<Vec<NodeId>> = tours_idx
        .iter()
        .map(|t| t.iter().map(|&i| stops[keep[i]]).collect())
        .collect();
    if let Some(k) = tours_nodes.iter().position(Vec::is_empty) {
        return Err(stage("tours")(format!(
            "vehicle {} was given no target",
            k + 1
        )));
    }
    timings.push("tours", t);

    // Timed schedules + deconfliction.
    let t = Instant::now();
    progress(inputs.progress, "timing and deconflicting the schedules");
    let separation = Separation {
        horizontal_m: params
            .separation_m
            .unwrap_or(2.0 * (budget.e_pos_m + budget.e_wind_m + profile.vmax * profile.tau_x)),
        vertical_m: params.vertical_separation_m,
    };
    let layers = deconflict::altitude_layers(
        profile.altitude_min,
        profile.altitude_max,
        profile.altitude_normal,
        params.vertical_separation_m,
    );
    let launch_interval_s = params.launch_interval_s.unwrap_or_else(|| {
        let v = profile.vmin.max(0.5 * profile.vmax);
        (2.0 * separation.horizontal_m / v).ceil() / 2.0
    });
    let traffic_tracks: Vec<FixedTrack> = traffic::to_fixed_tracks(
        &traffic_in,
        |lon, lat| frame.to_enu(lon, lat),
        params.traffic_buffer_m,
        0.5 * separation.horizontal_m,
        separation.vertical_m,
    )
    .map_err(PlanError::Input)?;
    let setup = FleetSetup {
        roadmap: &build.roadmap,
        base,
        profile: &profile,
        timing_profile,
        wind,
        layers: layers.clone(),
        separation,
        launch_interval_s,
        launch_slots: params.launch_slots,
        simplify_tolerance_m: params.simplify_tolerance_m,
        half_width_extra_m: budget.e_pos_m + budget.e_wind_m,
        traffic: traffic_tracks,
        uturn: fleet::uturn_loops(&profile),
    };
    let index: BTreeMap<NodeId, usize> = stops.iter().enumerate().map(|(i, &n)| (n, i)).collect();
    let router = MatrixRouter { tt: &tt, index };
    let vehicles: Vec<usize> = (0..m).collect();
    let fp: FleetPlan = fleet::schedule_fleet(&setup, &router, &vehicles, &tours_nodes)
        .map_err(|e| stage("schedules")(e.0))?;
    let tight: usize = fp.schedules.iter().map(|s| s.tight_uturns).sum();
    if tight > 0 {
        notes.push(format!(
            "{tight} U-turn(s) at nodes too tight for a turning loop (clearance below et2(0)); flown with the smallest loop, inside the buffer margin"
        ));
    }
    if !wind.is_calm() && !profile.hover_capable() {
        let slow: usize = fp
            .schedules
            .iter()
            .map(|s| below_vmin_airspeed(s, &wind, profile.vmin))
            .sum();
        if slow > 0 {
            notes.push(format!(
                "wind: {slow} waypoint(s) flown at vmin over the ground with a tailwind need an \
                 airspeed below vmin {} m/s (turn speeds are ground speeds); the vehicle will \
                 fly them faster than planned",
                profile.vmin
            ));
        }
    }
    for s in &fp.schedules {
        profile
            .endurance
            .check(s.tour_time_s, s.energy_j)
            .map_err(|e| stage("endurance")(format!("vehicle {}: {e}", s.vehicle + 1)))?;
    }
    timings.push("schedules+deconfliction", t);

    // Contingencies.
    let t = Instant::now();
    let conts: Vec<ContingencyPlan> = if params.contingencies && m >= 2 {
        progress(inputs.progress, "contingencies (loss of each vehicle)");
        fleet::contingencies(&setup, &router, &tours_nodes, params.improve_rounds)
            .map_err(|e| stage("contingencies")(e.0))?
    } else {
        vec![]
    };
    // A contingency some survivor's route cannot hold onboard is dropped for the whole fleet
    // (said in the notes): on that loss every survivor flies on with its own deconflicted
    // schedule, and the lost vehicle's targets stay unvisited. Storing it for only some
    // survivors would mix plans that were never deconflicted against each other.
    let conts =
        fleet::drop_oversized_contingencies(conts, sortie_core::config::MAX_WAYPOINTS, &mut notes);
    timings.push("contingencies", t);

    // Report (before blobs, so a conflict refusal can carry it).
    let per_conflict = |c: &deconflict::Conflict| report::conflict_report(c, &to_ll);
    let deconf = report::resolution_reports(&fp.deconfliction, &layers, &to_ll);
    let unresolved: Vec<_> = fp
        .deconfliction
        .unresolved
        .iter()
        .map(per_conflict)
        .collect();
    let cont_reports: Vec<ContingencyReport> = conts
        .iter()
        .map(|c| {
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
        })
        .collect();
    let onboard_sep = params.onboard_separation_m.unwrap_or(2.0 * budget.e_pos_m);
    let mut rep = Report {
        generator: format!(
            "sortie {} plan, blob format v{}",
            env!("CARGO_PKG_VERSION"),
            sortie_core::mission::VERSION
        ),
        map: inputs.map.display().to_string(),
        attribution: attribution_for(&inputs.map),
        obstacles: map.obstacles.len(),
        map_warnings: map.warnings.iter().map(|w| w.to_string()).collect(),
        seed: inputs.seed,
        vehicles: m,
        profile: profile.name.clone(),
        division: inputs.division.name().into(),
        objective: match inputs.objective {
            Objective::Time => "time".into(),
            Objective::Energy => "energy".into(),
        },
        wind,
        budget: BudgetReport {
            e_map_m: r3(budget.e_map_m),
            e_pos_m: r3(budget.e_pos_m),
            e_wind_m: r3(budget.e_wind_m),
            et1_m: r3(et1),
            p_miss: budget.p_miss,
        },
        roadmap_nodes: build.roadmap.nodes.len(),
        roadmap_edges: build.roadmap.edges.len(),
        base_lonlat: {
            let ll = to_ll(build.roadmap.nodes[base as usize].pos);
            [(ll[0] * 1e7).round() / 1e7, (ll[1] * 1e7).round() / 1e7]
        },
        base_node: base,
        base_snap_m: r3(base_snap),
        targets_requested: requested,
        targets_feasible: feasible,
        infeasible_targets: infeasible,
        separation,
        layers_m: layers.clone(),
        launch_interval_s,
        per_vehicle: vec![],
        max_tour_time_s: r3(fp
            .schedules
            .iter()
            .map(|s| s.tour_time_s)
            .fold(0.0, f64::max)),
        min_tour_time_s: r3(fp
            .schedules
            .iter()
            .map(|s| s.tour_time_s)
            .fold(f64::INFINITY, f64::min)),
        total_energy_j: r3(fp.schedules.iter().map(|s| s.energy_j).sum()),
        deconfliction: deconf,
        unresolved_conflicts: unresolved,
        traffic: traffic_in.iter().map(|t| t.id.clone()).collect(),
        contingencies: cont_reports,
        notes,
    };
    // Independent final check of the chosen schedules.
    let tracks: Vec<_> = fp.schedules.iter().map(Schedule::track).collect();
    let remaining = deconflict::all_conflicts(&tracks, &setup.traffic, separation);
    if !remaining.is_empty() && !inputs.allow_conflicts {
        let first = &remaining[0];
        let c = report::conflict_report(first, &to_ll);
        return Err(PlanError::Conflicts {
            count: remaining.len(),
            first: format!(
                "{} with {} from {:.1} s to {:.1} s",
                c.vehicle, c.with, c.t_start_s, c.t_end_s
            ),
            report: Box::new(rep),
        });
    }

    // Blobs. Onboard, a vehicle that predicts a conflict climbs or descends to its fallback
    // layer; so that it does not evade into a layer other vehicles fly, the blobs also carry
    // the midpoints between consecutive planned layers (used by no plan) as fallbacks.
    let t = Instant::now();
    let mut blob_layers = layers.clone();
    let mut sorted = layers.clone();
    sorted.sort_by(f64::total_cmp);
    for w in sorted.windows(2) {
        if blob_layers.len() < sortie_core::config::MAX_LAYERS {
            blob_layers.push(0.5 * (w[0] + w[1]));
        }
    }
    let ctx = FleetContext {
        origin: sortie_core::mission::GeoOrigin {
            lat_e7: (frame.origin_lat() * 1e7).round() as i32,
            lon_e7: (frame.origin_lon() * 1e7).round() as i32,
            alt_m: 0.0,
        },
        profile: mission::core_profile(&profile),
        budget: sortie_core::mission::ErrorBudget {
            e_map: budget.e_map_m as f32,
            e_pos: budget.e_pos_m as f32,
            e_wind: budget.e_wind_m as f32,
            et1: et1 as f32,
        },
        layers: &blob_layers,
        roadmap: &build.roadmap,
        base,
        // The plan separates the vehicles in time, space and layer; the onboard predictor is
        // the last line against unplanned deviations, so it looks only 1 s ahead (a longer
        // horizon sends vehicles to their fallback layer on planned, separated crossings).
        failsafe: sortie_core::mission::FailsafeConfig {
            separation: onboard_sep as f32,
            horizon: params.onboard_horizon_s as f32,
            ..Default::default()
        },
    };
    let mut blobs = Vec::with_capacity(m);
    for k in 0..m {
        let mine: Vec<(usize, &Schedule)> = conts
            .iter()
            .filter(|c| c.lost != k)
            .filter_map(|c| {
                let i = c.fleet.vehicles.iter().position(|&v| v == k)?;
                Some((c.lost, &c.fleet.schedules[i]))
            })
            .collect();
        let b = mission::build_blob(&ctx, &fp.schedules, k, &mine)
            .map_err(|e| stage("blobs")(e.to_string()))?;
        let s = &fp.schedules[k];
        rep.per_vehicle.push(VehicleReport {
            vehicle: k + 1,
            blob: format!("vehicle-{}.sortie", k + 1),
            blob_bytes: b.bytes.len(),
            targets: s.visits.len(),
            tour_time_s: r3(s.tour_time_s),
            launch_t_s: r3(s.launch_t),
            length_m: r3(s.length_m),
            energy_j: r3(s.energy_j),
            altitude_m: s.altitude_m,
            reversed: s.reversed,
            waypoints: s.waypoints.len(),
            onboard_nodes: b.roadmap_nodes,
            onboard_edges: b.roadmap_edges,
            onboard_roadmap_partial: b.roadmap_partial,
            contingencies: b.contingencies,
            min_half_width_m: r3(s
                .waypoints
                .iter()
                .map(|w| w.half_width)
                .fold(f64::INFINITY, f64::min)),
        });
        blobs.push(b.bytes);
    }
    timings.push("blobs", t);

    // Exports.
    let t = Instant::now();
    let obstacles_enu: Vec<Vec<[f64; 2]>> = map
        .obstacles
        .iter()
        .map(|o| o.polygon.exterior().coords().map(|c| [c.x, c.y]).collect())
        .collect();
    let buffers_enu: Vec<Vec<[f64; 2]>> = build
        .buffered
        .iter()
        .map(|p| p.exterior().coords().map(|c| [c.x, c.y]).collect())
        .collect();
    let geojson = plan_geojson_text(&map, &build, &fp.schedules, &rep, &to_ll, &fp);
    let kml_text = kml::render(&kml::KmlPlan {
        name: format!("sortie plan: {}", rep.map),
        ground_elevation_m: 0.0,
        routes: fp
            .schedules
            .iter()
            .map(|s| kml::KmlRoute {
                name: format!("vehicle {}", s.vehicle + 1),
                description: format!(
                    "layer {} m, tour {:.1} s, {:.0} m, launch at {:.1} s{}",
                    s.altitude_m,
                    s.tour_time_s,
                    s.length_m,
                    s.launch_t,
                    if s.reversed { ", reversed" } else { "" }
                ),
                coords: s
                    .waypoints
                    .iter()
                    .map(|w| {
                        let ll = to_ll([w.pos[0], w.pos[1]]);
                        [ll[0], ll[1], w.pos[2]]
                    })
                    .collect(),
            })
            .collect(),
        obstacles: map
            .obstacles
            .iter()
            .map(|o| {
                std::iter::once(o.polygon.exterior())
                    .chain(o.polygon.interiors())
                    .map(|r| r.coords().map(|c| to_ll([c.x, c.y])).collect())
                    .collect()
            })
            .collect(),
        buffers: build
            .buffered
            .iter()
            .map(|p| {
                std::iter::once(p.exterior())
                    .chain(p.interiors())
                    .map(|r| r.coords().map(|c| to_ll([c.x, c.y])).collect())
                    .collect()
            })
            .collect(),
        base: Some(to_ll(build.roadmap.nodes[base as usize].pos)),
        attribution: rep.attribution.clone(),
    });
    let figures = figures(&build, &obstacles_enu, &buffers_enu, &fp, base, &rep);
    timings.push("exports", t);
    timings.total_ms = t_all.elapsed().as_secs_f64() * 1e3;

    Ok(Plan {
        report: rep,
        timings,
        blobs,
        geojson,
        kml: kml_text,
        figures,
        schedules: fp.schedules,
        obstacles_enu,
        budget,
        onboard_separation_m: onboard_sep,
        node_positions: build.roadmap.nodes.iter().map(|n| n.pos).collect(),
    })
}

fn plan_geojson_text(
    map: &MapData,
    build: &RoadmapBuild,
    schedules: &[Schedule],
    rep: &Report,
    to_ll: &dyn Fn([f64; 2]) -> [f64; 2],
    fp: &FleetPlan,
) -> String {
    let props = |pairs: Vec<(&str, Value)>| -> serde_json::Map<String, Value> {
        pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    };
    let mut w = LayerWriter::new(map.frame);
    for o in &map.obstacles {
        let mut p = o.properties.clone();
        p.insert("id".into(), json!(o.id));
        w.polygon("obstacle", &o.polygon, p);
    }
    for poly in &build.buffered {
        w.polygon(
            "buffer",
            poly,
            props(vec![("buffer_m", json!(r3(build.buffer_distance_m)))]),
        );
    }
    for (i, e) in build.roadmap.edges.iter().enumerate() {
        w.linestring(
            "edge",
            &e.polyline,
            props(vec![
                ("id", json!(i)),
                ("a", json!(e.a)),
                ("b", json!(e.b)),
                ("length_m", json!(r3(e.length))),
                ("clearance_m", json!(r3(e.clearance))),
            ]),
        );
    }
    for (i, n) in build.roadmap.nodes.iter().enumerate() {
        w.point(
            "node",
            n.pos,
            props(vec![
                ("id", json!(i)),
                ("clearance_m", json!(r3(n.clearance))),
            ]),
        );
    }
    let mut fc = w.finish(props(vec![("attribution", json!(rep.attribution))]));
    let mut extra: Vec<Value> = schedules
        .iter()
        .map(|s| {
            plan_geojson::route(&plan_geojson::RouteFeature {
                vehicle: s.vehicle + 1,
                coords: s
                    .waypoints
                    .iter()
                    .map(|wp| {
                        let ll = to_ll([wp.pos[0], wp.pos[1]]);
                        [ll[0], ll[1], wp.pos[2]]
                    })
                    .collect(),
                altitude_m: s.altitude_m,
                tour_time_s: s.tour_time_s,
                length_m: s.length_m,
                energy_j: s.energy_j,
                reversed: s.reversed,
                launch_t_s: s.launch_t,
                targets: s.visits.len(),
            })
        })
        .collect();
    extra.push(plan_geojson::point(
        "base",
        rep.base_lonlat,
        props(vec![("node", json!(rep.base_node))]),
    ));
    for r in &fp.deconfliction.resolutions {
        for c in &r.conflicts {
            let cr = report::conflict_report(c, to_ll);
            extra.push(plan_geojson::point(
                "conflict",
                cr.lonlat,
                props(vec![
                    ("vehicle", json!(cr.vehicle)),
                    ("with", json!(cr.with)),
                    ("t_start_s", json!(cr.t_start_s)),
                    ("t_end_s", json!(cr.t_end_s)),
                    ("resolved", json!(r.resolved)),
                ]),
            ));
        }
    }
    if let Some(arr) = fc.get_mut("features").and_then(Value::as_array_mut) {
        arr.extend(extra);
    }
    fc.to_string()
}

fn figures(
    build: &RoadmapBuild,
    obstacles: &[Vec<[f64; 2]>],
    buffers: &[Vec<[f64; 2]>],
    fp: &FleetPlan,
    base: NodeId,
    rep: &Report,
) -> Vec<(String, String)> {
    let r = &build.roadmap;
    let node = |n: NodeId| r.nodes[n as usize].pos;
    let base_p = node(base);
    let roadmap_lines: Vec<Vec<[f64; 2]>> = r.edges.iter().map(|e| e.polyline.clone()).collect();
    // Fig. 9/10 analogue: the allocation — targets by vehicle, tours as visiting order.
    let alloc = plan_svg::Figure {
        title: format!(
            "Allocation ({}): targets and visiting order of {} vehicles",
            rep.division, rep.vehicles
        ),
        obstacles: obstacles.to_vec(),
        buffers: buffers.to_vec(),
        roadmap: roadmap_lines.clone(),
        vehicles: fp
            .schedules
            .iter()
            .map(|s| {
                let mut line = vec![base_p];
                line.extend(s.visits.iter().map(|&n| node(n)));
                line.push(base_p);
                plan_svg::VehicleLayer {
                    label: format!("UAV {}: {} targets", s.vehicle + 1, s.visits.len()),
                    line,
                    targets: s.visits.iter().map(|&n| node(n)).collect(),
                }
            })
            .collect(),
        base: Some(base_p),
        marks: vec![],
        footer: rep.attribution.clone(),
    };
    // Fig. 11 analogue: the timed, deconflicted routes.
    let mut marks = Vec::new();
    for (i, c) in fp
        .deconfliction
        .resolutions
        .iter()
        .flat_map(|r| r.conflicts.iter())
        .enumerate()
    {
        marks.push((
            [c.encounter.at[0], c.encounter.at[1]],
            format!("c{}", i + 1),
        ));
    }
    let routes = plan_svg::Figure {
        title:
            "Collision-free routes (timed, deconflicted): circles mark conflicts found and resolved"
                .into(),
        obstacles: obstacles.to_vec(),
        buffers: buffers.to_vec(),
        roadmap: vec![],
        vehicles: fp
            .schedules
            .iter()
            .map(|s| plan_svg::VehicleLayer {
                label: format!(
                    "UAV {} · {} m · {:.0} s{}",
                    s.vehicle + 1,
                    s.altitude_m,
                    s.tour_time_s,
                    if s.reversed { " · reversed" } else { "" }
                ),
                line: s.waypoints.iter().map(|w| [w.pos[0], w.pos[1]]).collect(),
                targets: vec![],
            })
            .collect(),
        base: Some(base_p),
        marks,
        footer: rep.attribution.clone(),
    };
    vec![
        (
            "fig10-allocation.svg".into(),
            plan_svg::render(&alloc, 900.0),
        ),
        ("fig11-routes.svg".into(), plan_svg::render(&routes, 900.0)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idle_vehicles_take_the_cheapest_target_to_move() {
        // Base 0 and targets 1..=4 on a line at x = 0, 10, 20, 30, 40: one tour visits them all.
        let d = Matrix::from_fn(5, |i, j| (10.0 * (i as f64 - j as f64)).abs());
        let mut tours = vec![vec![1, 2, 3, 4], vec![], vec![]];
        assert_eq!(fill_idle(&mut tours, &d), 2);
        // On a line removing a target saves nothing, so the cheapest to move is the one nearest
        // the base (out and back 20 m for 1, then 40 m for 2; 3 and 4 would cost 60 m).
        assert_eq!(tours, vec![vec![3, 4], vec![1], vec![2]]);
        let mut one = vec![vec![1], vec![]];
        assert_eq!(fill_idle(&mut one, &d), 0, "nothing to spare");
        assert_eq!(one, vec![vec![1], vec![]]);
    }

    #[test]
    fn tailwind_legs_at_vmin_over_the_ground_are_counted() {
        let wp = |x: f64, t: f64, speed: f64| crate::schedule::TimedWaypoint {
            pos: [x, 0.0, 30.0],
            t,
            speed,
            half_width: 10.0,
            node: None,
        };
        // Launch ramp (0 m/s), east at 5 m/s, back west at 5 m/s, landing.
        let s = Schedule {
            vehicle: 0,
            reversed: false,
            layer: 0,
            altitude_m: 30.0,
            launch_t: 0.0,
            visits: vec![],
            waypoints: vec![
                wp(0.0, 0.0, 0.0),
                wp(10.0, 4.0, 5.0),
                wp(60.0, 14.0, 5.0),
                wp(10.0, 24.0, 5.0),
                wp(0.0, 28.0, 0.0),
            ],
            tour_time_s: 28.0,
            length_m: 120.0,
            energy_j: 0.0,
            tight_uturns: 0,
        };
        let west_3 = Wind {
            speed: 3.0,
            from_deg: 270.0,
        };
        // Only the eastbound leg (tailwind: airspeed 2 m/s) is below vmin 5 m/s.
        assert_eq!(below_vmin_airspeed(&s, &west_3, 5.0), 1);
        assert_eq!(below_vmin_airspeed(&s, &Wind::CALM, 5.0), 0);
    }
}
