//! `report.json` (deterministic: no wall-clock values) and the terminal summary.
//!
//! Wall-clock stage times live in [`Timings`] (`timings.json`), which is the only output that
//! changes from one identical run to the next.

use std::fmt::Write;

use serde::Serialize;

use crate::coords::LonLat;
use crate::deconflict::{Conflict, Deconfliction, Other, Separation};
use crate::plan::request::{Division, Objective};
use crate::plan::stages::{InfeasibleReason, Stage};
use crate::timing::wind::Wind;

/// Error budget as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetReport {
    /// Map error, m.
    pub e_map_m: f64,
    /// Position error, m.
    pub e_pos_m: f64,
    /// Wind allowance, m.
    pub e_wind_m: f64,
    /// Total buffer et1, m.
    pub et1_m: f64,
    /// Probability that an obstacle is missed by detection (reported, not a distance).
    pub p_miss: f64,
}

/// A target that cannot be visited, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InfeasibleTarget {
    /// Index in the targets file (0-based).
    pub index: usize,
    /// Where it is.
    pub lonlat: LonLat,
    /// Why.
    pub reason: InfeasibleReason,
}

/// One vehicle's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleReport {
    /// Vehicle number (1-based, as in `vehicle-<k>.sortie`).
    pub vehicle: usize,
    /// Blob file name.
    pub blob: String,
    /// Blob size, bytes.
    pub blob_bytes: usize,
    /// The blob's own CRC-32 (header bytes 12..16, over its header and payload), as 8 hex
    /// digits: `sortie simulate <DIR>` checks each blob of the folder against it.
    pub blob_crc32: String,
    /// Targets visited.
    pub targets: usize,
    /// Launch to landing, s.
    pub tour_time_s: f64,
    /// Launch time, s.
    pub launch_t_s: f64,
    /// Length, m.
    pub length_m: f64,
    /// Energy, J.
    pub energy_j: f64,
    /// Altitude layer, m.
    pub altitude_m: f64,
    /// Flown against the tour solver's direction.
    pub reversed: bool,
    /// Waypoints in the blob.
    pub waypoints: usize,
    /// Roadmap nodes carried onboard.
    pub onboard_nodes: usize,
    /// Roadmap edges carried onboard.
    pub onboard_edges: usize,
    /// Whether the onboard roadmap is the part this vehicle needs, not all of it.
    pub onboard_roadmap_partial: bool,
    /// Contingency schedules in the blob.
    pub contingencies: usize,
    /// Smallest corridor half-width along the route, m.
    pub min_half_width_m: f64,
}

/// One conflict as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConflictReport {
    /// Vehicle number (1-based).
    pub vehicle: usize,
    /// `vehicle <k>` or `traffic "<id>"`.
    pub with: String,
    /// Lost-separation interval, s.
    pub t_start_s: f64,
    /// End of the interval, s.
    pub t_end_s: f64,
    /// Smallest horizontal distance, m.
    pub min_horizontal_m: f64,
    /// Where (lon, lat).
    pub lonlat: [f64; 2],
}

impl std::fmt::Display for ConflictReport {
    /// `<vehicle> with <other> from <start> s to <end> s`, as the refusal of a plan names it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} with {} from {:.1} s to {:.1} s",
            self.vehicle, self.with, self.t_start_s, self.t_end_s
        )
    }
}

/// How one vehicle's conflicts were resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolutionReport {
    /// Vehicle number (1-based).
    pub vehicle: usize,
    /// Conflicts found with its plan as first proposed.
    pub conflicts: Vec<ConflictReport>,
    /// `none needed`, `reversed`, `layer 40 m`, `reversed, layer 40 m`, `launch slot 1`...
    pub resolution: String,
    /// Whether it is conflict-free.
    pub resolved: bool,
}

/// A contingency as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContingencyReport {
    /// The lost vehicle (1-based).
    pub lost: usize,
    /// Survivors' tour times, s (vehicle number, time).
    pub tour_times_s: Vec<(usize, f64)>,
    /// Longest survivor tour, s.
    pub max_tour_time_s: f64,
    /// Conflicts found among the survivors and resolved.
    pub conflicts_found: usize,
    /// Whether every survivor is conflict-free.
    pub resolved: bool,
}

/// The flights of a plan in its own wind that passed before it was issued: the highest steady
/// wind the plan was checked for.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindCheck {
    /// The steady wind flown (the plan's).
    pub wind: Wind,
    /// Seeded flights of the whole fleet, every one collision-free, separated and complete.
    pub runs: u64,
    /// Base seed of the flights.
    pub seed: u64,
    /// GPS CEP of the flights, m.
    pub gps_cep_m: f64,
    /// Smallest clearance to a mapped obstacle, m.
    pub min_clearance_m: f64,
    /// Smallest separation between two vehicles, m (`None`: a single vehicle).
    pub min_separation_m: Option<f64>,
    /// Largest cross-track error, m.
    pub max_cross_track_m: f64,
}

/// The deterministic plan report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Program and format.
    pub generator: String,
    /// The map file as given.
    pub map: String,
    /// Attribution of the map data (from data/README.md for the shipped maps).
    pub attribution: String,
    /// Obstacles read.
    pub obstacles: usize,
    /// Map warnings (repaired geometry etc.).
    pub map_warnings: Vec<String>,
    /// Seed.
    pub seed: u64,
    /// Vehicles.
    pub vehicles: usize,
    /// Vehicle profile name.
    pub profile: String,
    /// Allocation method.
    pub division: Division,
    /// Objective.
    pub objective: Objective,
    /// The known mean wind the travel times and schedules were computed in (speed 0: calm);
    /// `sortie simulate <DIR>` flies it as the steady wind unless told otherwise.
    pub wind: Wind,
    /// The plan flown in its own wind before it was issued (`None`: calm, or unchecked).
    pub wind_check: Option<WindCheck>,
    /// Error budget.
    pub budget: BudgetReport,
    /// Roadmap size.
    pub roadmap_nodes: usize,
    /// Roadmap size.
    pub roadmap_edges: usize,
    /// Base (lon, lat) and its roadmap node.
    pub base_lonlat: [f64; 2],
    /// Base node id.
    pub base_node: u32,
    /// Distance from the requested base to the node used, m.
    pub base_snap_m: f64,
    /// Targets requested (roadmap nodes by default).
    pub targets_requested: usize,
    /// Targets planned.
    pub targets_feasible: usize,
    /// Targets that cannot be visited.
    pub infeasible_targets: Vec<InfeasibleTarget>,
    /// Separation rules.
    pub separation: Separation,
    /// Altitude layers, m (nominal first).
    pub layers_m: Vec<f64>,
    /// Launch interval, s.
    pub launch_interval_s: f64,
    /// Per-vehicle figures.
    pub per_vehicle: Vec<VehicleReport>,
    /// Longest tour, s (the mission time).
    pub max_tour_time_s: f64,
    /// Shortest tour, s.
    pub min_tour_time_s: f64,
    /// Sum of energies, J.
    pub total_energy_j: f64,
    /// Every conflict found and its resolution.
    pub deconfliction: Vec<ResolutionReport>,
    /// Conflicts left (empty unless `--allow-conflicts`).
    pub unresolved_conflicts: Vec<ConflictReport>,
    /// Known traffic considered.
    pub traffic: Vec<String>,
    /// Loss-of-one-vehicle contingencies.
    pub contingencies: Vec<ContingencyReport>,
    /// Notes from the stages (solver details, NEA exchanges, travel-time summary...).
    pub notes: Vec<String>,
}

/// Wall-clock times (`timings.json`), excluded from the deterministic report.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Timings {
    /// `(stage, milliseconds)` in pipeline order.
    pub stage_ms: Vec<(Stage, f64)>,
    /// Total, ms.
    pub total_ms: f64,
}

impl Timings {
    /// Records a stage.
    pub fn push(&mut self, stage: Stage, since: std::time::Instant) {
        self.push_ms(stage, since.elapsed().as_secs_f64() * 1e3);
    }

    /// Records a stage measured elsewhere.
    pub fn push_ms(&mut self, stage: Stage, ms: f64) {
        self.total_ms += ms;
        self.stage_ms.push((stage, ms));
    }
}

/// Rounds for stable, readable JSON.
pub fn r3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// A conflict in report form; `to_lonlat` converts ENU to (lon, lat).
pub fn conflict_report(c: &Conflict, to_lonlat: &dyn Fn([f64; 2]) -> [f64; 2]) -> ConflictReport {
    let ll = to_lonlat([c.encounter.at[0], c.encounter.at[1]]);
    ConflictReport {
        vehicle: c.vehicle + 1,
        with: match &c.with {
            Other::Vehicle { index } => format!("vehicle {}", index + 1),
            Other::Traffic { name } => name.clone(),
        },
        t_start_s: r3(c.encounter.t_start),
        t_end_s: r3(c.encounter.t_end),
        min_horizontal_m: r3(c.encounter.min_horizontal_m),
        lonlat: [(ll[0] * 1e7).round() / 1e7, (ll[1] * 1e7).round() / 1e7],
    }
}

/// The resolutions in report form.
pub fn resolution_reports(
    d: &Deconfliction,
    layers: &[f64],
    to_lonlat: &dyn Fn([f64; 2]) -> [f64; 2],
) -> Vec<ResolutionReport> {
    d.resolutions
        .iter()
        .map(|r| {
            let o = r.chosen;
            let mut parts: Vec<String> = Vec::new();
            if o.reversed {
                parts.push("reversed launch direction".into());
            }
            if o.layer != 0 {
                parts.push(format!("altitude layer {} m", layers[o.layer]));
            }
            if o.launch_slot != 0 {
                parts.push(format!("launch slot {}", o.launch_slot));
            }
            let resolution = if !r.resolved {
                "unresolved".to_string()
            } else if r.conflicts.is_empty() {
                "none needed".to_string()
            } else {
                parts.join(", ")
            };
            ResolutionReport {
                vehicle: r.vehicle + 1,
                conflicts: r
                    .conflicts
                    .iter()
                    .map(|c| conflict_report(c, to_lonlat))
                    .collect(),
                resolution,
                resolved: r.resolved,
            }
        })
        .collect()
}

/// The human summary printed on the terminal (and saved as `summary.txt`).
pub fn summary(r: &Report, out_dir: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sortie plan: {} ({} obstacles), {} × {}, division {}, objective {}, seed {}",
        r.map, r.obstacles, r.vehicles, r.profile, r.division, r.objective, r.seed
    );
    let _ = writeln!(
        s,
        "  budget: et1 = {:.2} m (map {:.2} + position {:.2} + wind {:.2}); p_miss {:.4}",
        r.budget.et1_m, r.budget.e_map_m, r.budget.e_pos_m, r.budget.e_wind_m, r.budget.p_miss
    );
    if r.wind.is_calm() {
        let _ = writeln!(s, "  wind: calm");
    } else {
        let _ = writeln!(
            s,
            "  wind: {} (travel times and schedules in ground speeds from the wind triangle)",
            r.wind
        );
        match &r.wind_check {
            Some(c) => {
                let _ = writeln!(
                    s,
                    "  wind check: {} seeded flights in {} (GPS CEP {:.0} m): all complete, \
                     closest {:.1} m to a building, largest cross-track {:.1} m",
                    c.runs, c.wind, c.gps_cep_m, c.min_clearance_m, c.max_cross_track_m
                );
            }
            None => {
                let _ = writeln!(s, "  wind check: none (--wind-check-runs 0)");
            }
        }
    }
    let _ = writeln!(
        s,
        "  roadmap: {} nodes, {} edges; base node {} ({:.6}, {:.6}), snapped {:.1} m",
        r.roadmap_nodes,
        r.roadmap_edges,
        r.base_node,
        r.base_lonlat[0],
        r.base_lonlat[1],
        r.base_snap_m
    );
    let _ = writeln!(
        s,
        "  targets: {} planned of {} requested, {} infeasible",
        r.targets_feasible,
        r.targets_requested,
        r.infeasible_targets.len()
    );
    let _ = writeln!(
        s,
        "  separation: {:.2} m horizontal, {:.1} m vertical; layers {:?} m; launch every {:.1} s",
        r.separation.horizontal_m, r.separation.vertical_m, r.layers_m, r.launch_interval_s
    );
    let _ = writeln!(
        s,
        "  {:>7} {:>7} {:>10} {:>10} {:>11} {:>8} {:>8} {:>9}",
        "vehicle",
        "targets",
        "tour (s)",
        "length (m)",
        "energy (kJ)",
        "alt (m)",
        "reversed",
        "blob (B)"
    );
    for v in &r.per_vehicle {
        let _ = writeln!(
            s,
            "  {:>7} {:>7} {:>10.1} {:>10.0} {:>11.1} {:>8.0} {:>8} {:>9}",
            v.vehicle,
            v.targets,
            v.tour_time_s,
            v.length_m,
            v.energy_j / 1e3,
            v.altitude_m,
            if v.reversed { "yes" } else { "no" },
            v.blob_bytes
        );
    }
    let _ = writeln!(
        s,
        "  mission time {:.1} s (shortest tour {:.1} s, spread {:.1} s), energy {:.1} kJ",
        r.max_tour_time_s,
        r.min_tour_time_s,
        r.max_tour_time_s - r.min_tour_time_s,
        r.total_energy_j / 1e3
    );
    let found: usize = r.deconfliction.iter().map(|d| d.conflicts.len()).sum();
    let _ = writeln!(
        s,
        "  conflicts: {found} found, {} unresolved",
        r.unresolved_conflicts.len()
    );
    for d in r.deconfliction.iter().filter(|d| !d.conflicts.is_empty()) {
        let with: Vec<&str> = d.conflicts.iter().map(|c| c.with.as_str()).collect();
        let _ = writeln!(
            s,
            "    vehicle {}: {} conflict(s) with {} → {}",
            d.vehicle,
            d.conflicts.len(),
            with.join(", "),
            d.resolution
        );
    }
    if !r.contingencies.is_empty() {
        let worst = r
            .contingencies
            .iter()
            .map(|c| c.max_tour_time_s)
            .fold(0.0, f64::max);
        let ok = r.contingencies.iter().filter(|c| c.resolved).count();
        let _ = writeln!(
            s,
            "  contingencies: the loss of {} of {} vehicles covered ({ok} conflict-free), worst mission time {worst:.1} s",
            r.contingencies.len(),
            r.per_vehicle.len()
        );
    }
    let dropped = r
        .notes
        .iter()
        .filter(|n| n.starts_with("contingency for the loss"))
        .count();
    if dropped > 0 {
        let _ = writeln!(
            s,
            "  contingencies: {dropped} not stored (a survivor's route would exceed the onboard \
             waypoint capacity; report.json notes say which)"
        );
    }
    let _ = writeln!(s, "  written to {out_dir}/");
    s
}
