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
use sortie_sim::{
    Campaign, Fleet, GustConfig, Obstacle, SimConfig, TraceConfig, World, WorldOptions,
};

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
pub fn world(obstacles: &[Vec<[f64; 2]>]) -> Result<World, String> {
    let obs: Vec<Obstacle> = obstacles
        .iter()
        .filter(|r| r.len() >= 3)
        .map(|r| Obstacle::polygon(r.clone()))
        .collect();
    World::new(obs, WorldOptions::default()).map_err(|e| e.to_string())
}

/// The fleet of a plan's blobs (decoded and validated once).
pub fn fleet(blobs: Vec<Vec<u8>>) -> Result<Fleet, String> {
    Fleet::from_blobs(blobs, CROSS_TRACK_CAP_M).map_err(|e| e.to_string())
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
) -> Result<Vec<Vec<FlownTime>>, String> {
    use rayon::prelude::*;
    let fleet = Fleet::from_blobs(blobs, CROSS_TRACK_CAP_M).map_err(|e| e.to_string())?;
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

/// Flies `blobs` over `world` `options.runs` times in parallel.
pub fn fly(blobs: Vec<Vec<u8>>, world: &World, options: FlyOptions) -> Result<FlyVerdict, String> {
    Ok(fly_fleet(&fleet(blobs)?, world, options))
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
) -> Result<Vec<TracedRun>, String> {
    let tc = TraceConfig {
        every: every_s,
        collision_clearance: options.e_map_m,
        separation: options.separation_m,
    };
    tc.validate()?;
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
                .map_err(|e| e.to_string())
        })
        .collect()
}

/// Flies `fleet` over `world` `options.runs` times in parallel.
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
}

/// Reads the blobs and the true obstacles of a plan directory.
pub fn load_plan_dir(dir: &std::path::Path) -> Result<PlanDir, String> {
    let mut blobs = Vec::new();
    for k in 1.. {
        let p = dir.join(format!("vehicle-{k}.sortie"));
        if !p.exists() {
            break;
        }
        blobs.push(std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?);
    }
    let Some(first) = blobs.first() else {
        return Err(format!(
            "{}: no vehicle-1.sortie: not a plan directory",
            dir.display()
        ));
    };
    let m = sortie_core::mission::decode(first)
        .map_err(|e| format!("{}: vehicle-1.sortie is rejected: {e:?}", dir.display()))?;
    let frame = crate::map::Frame::new(
        f64::from(m.origin.lon_e7) * 1e-7,
        f64::from(m.origin.lat_e7) * 1e-7,
    );
    let gj = dir.join("plan.geojson");
    let text = std::fs::read_to_string(&gj).map_err(|e| format!("{}: {e}", gj.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", gj.display()))?;
    let mut obstacles_enu = Vec::new();
    for (i, f) in v
        .get("features")
        .and_then(serde_json::Value::as_array)
        .ok_or_else(|| format!("{}: no features", gj.display()))?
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
            .ok_or_else(|| format!("{}: feature {i}: obstacle without a ring", gj.display()))?;
        let mut pts = Vec::with_capacity(ring.len());
        for c in ring {
            let (Some(lon), Some(lat)) = (
                c.get(0).and_then(serde_json::Value::as_f64),
                c.get(1).and_then(serde_json::Value::as_f64),
            ) else {
                return Err(format!("{}: feature {i}: bad coordinate", gj.display()));
            };
            pts.push(frame.to_enu(lon, lat));
        }
        obstacles_enu.push(pts);
    }
    Ok(PlanDir {
        blobs,
        obstacles_enu,
        e_map_m: f64::from(m.budget.e_map),
        separation_m: f64::from(m.failsafe.separation),
        wind: plan_wind(&dir.join("report.json"))?,
        frame,
    })
}

/// The `wind` of a plan's `report.json`: `None` if the file or the field is absent, an error
/// naming the file if it is not a valid wind.
fn plan_wind(path: &std::path::Path) -> Result<Option<Wind>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", path.display()))?;
    let Some(w) = v.get("wind") else {
        return Ok(None);
    };
    let wind: Wind = serde_json::from_value(w.clone()).map_err(|e| {
        format!(
            "{}: `wind` is not {{\"speed\": M/S, \"from_deg\": DEG}}: {e}",
            path.display()
        )
    })?;
    wind.validate()
        .map_err(|e| format!("{}: `wind`: {e}", path.display()))?;
    Ok(Some(wind))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::{FleetContext, build_blob, core_profile};
    use crate::plan::fleet::{schedule_fleet, tests as ft};
    use crate::timing::profile::VehicleProfile;
    use sortie_core::mission::{ErrorBudget, FailsafeConfig, GeoOrigin};

    #[test]
    fn quadrant_fleet_flies_without_collision_or_separation_loss() {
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
        // One 12 m square building in the middle of every grid cell: 23.75 m from the edges,
        // i.e. et1 (13.75) + the edges' stated clearance (10).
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
                .contains("every")
        );
    }
}
