//! Verification campaigns: a plan's blobs flown many times with every error source drawn at `S`
//! times its budget value and the faults of [`sortie_sim::faults`] (one vehicle lost, one link
//! lost), against the *true* obstacles — the mapped ones each moved by `S · e_map`.
//!
//! One engine serves `sortie verify` (the campaign) and `sortie simulate --scale` (one flight of
//! it, traced): flight `i` of a campaign with base seed `b` has seed `run_seed(b, i)`, and its
//! faults, wind and GPS come from that seed alone ([`Campaign::flight`]), so the result of a
//! flight does not depend on the thread count or on which other flights were flown.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;
use serde::Serialize;
use sortie_sim::faults::{ErrorModel, FlightFaults};
use sortie_sim::{Fleet, FleetMetrics, Obstacle, SimConfig, TraceConfig, World, WorldOptions};

use super::fly::{CROSS_TRACK_CAP_M, CampaignError, FlyError, MAX_RUNS, steps_per_run};
use crate::export::trace_geojson::TracedRun;

/// The most flights one verification campaign may fly (each keeps a record of ~150 bytes).
pub const MAX_FLIGHTS: u64 = MAX_RUNS;
/// Flights flown between two checks of the interrupt flag: an interrupted campaign keeps every
/// whole block, so a partial report covers flights `0..k·BLOCK`.
pub const BLOCK: u64 = 256;

/// What a campaign flies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VerifyOptions {
    /// Flights (each flies the whole fleet once).
    pub flights: u64,
    /// `S`.
    pub scale: f64,
    /// Base seed.
    pub seed: u64,
    /// Steady wind, ENU m/s (the direction the air moves to).
    pub steady_wind: [f64; 3],
    /// GPS jumps, dropouts and glitches.
    pub gps_events: bool,
    /// Turbulence.
    pub turbulence: bool,
    /// One vehicle lost per flight.
    pub lose_vehicle: bool,
    /// One link lost per flight.
    pub lost_link: bool,
}

impl VerifyOptions {
    /// Every source and fault on.
    pub fn full(flights: u64, scale: f64, seed: u64, steady_wind: [f64; 3]) -> Self {
        Self {
            flights,
            scale,
            seed,
            steady_wind,
            gps_events: true,
            turbulence: true,
            lose_vehicle: true,
            lost_link: true,
        }
    }

    /// The `sortie` options that select this model (beyond `--scale` and `--seed`), for replay
    /// commands: empty when everything is on.
    pub fn model_flags(&self) -> String {
        let mut f = String::new();
        for (on, flag) in [
            (self.gps_events, " --no-gps-events"),
            (self.turbulence, " --no-turbulence"),
            (self.lose_vehicle, " --no-vehicle-loss"),
            (self.lost_link, " --no-lost-link"),
        ] {
            if !on {
                f.push_str(flag);
            }
        }
        f
    }
}

/// Why a campaign cannot be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// `--scale` is not a non-negative number.
    #[error("--scale {0}: must be a number ≥ 0 (1 = every error source at its budget value)")]
    BadScale(f64),
    /// Too many or no flights.
    #[error("--flights {flights}: {why}")]
    Flights {
        /// Asked for.
        flights: u64,
        /// What is wrong.
        why: String,
    },
    /// The fleet, world or campaign size.
    #[error(transparent)]
    Fly(#[from] FlyError),
}

/// What one flight of a campaign measured (compact: kept for every flight).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlightRecord {
    /// Flight index.
    pub index: u64,
    /// Its seed.
    pub seed: u64,
    /// Smallest clearance of any vehicle to the true obstacles, m (negative: inside).
    pub min_clearance: f64,
    /// The vehicle (1-based) and time of `min_clearance`.
    pub min_clearance_vehicle: u8,
    /// When, s.
    pub min_clearance_t: Option<f64>,
    /// Each vehicle's smallest true clearance, m, in vehicle order.
    pub vehicle_clearances: Vec<f64>,
    /// Lead of the margin alarm up at the closest approach, s (`None`: no alarm up then).
    pub closest_alarm_lead: Option<f64>,
    /// First contact with a true obstacle (clearance < 0), s, over the fleet.
    pub contact_t: Option<f64>,
    /// Lead of the margin alarm up at that contact, s.
    pub contact_alarm_lead: Option<f64>,
    /// Whether that contact came of a lost link: while the vehicle's link was lost, or after it
    /// came back but before its margin monitor was back at `Normal`.
    pub contact_blind: bool,
    /// When the smallest separation happened, s.
    pub min_separation_t: Option<f64>,
    /// When the other vehicles were told of the loss (`VehicleLost`), s.
    pub loss_told_t: Option<f64>,
    /// Smallest separation between two airborne vehicles, m.
    pub min_separation: Option<f64>,
    /// Whether it fell below the onboard separation minimum.
    pub separation_loss: bool,
    /// Whether a vehicle that was not lost did not finish (landed at base or route end).
    pub incomplete: bool,
    /// Largest horizontal GPS error over the fleet, as a fraction of `e_pos`.
    pub gps_used: f64,
    /// Largest corridor usage of the cores' margin monitors: estimated cross-track over the
    /// tracking allowance `w − e_pos` of the leg (≥ 1: breach).
    pub tracking_used: f64,
    /// Largest true cross-track from the planned route while following it, m.
    pub max_cross_track: f64,
    /// Vehicles with a margin alarm at some time.
    pub alarmed_vehicles: u8,
    /// The lost vehicle (1-based).
    pub lost_vehicle: Option<u8>,
    /// The vehicle (1-based) whose link was lost.
    pub lost_link_vehicle: Option<u8>,
    /// Vehicle-steps simulated.
    pub vehicle_steps: u64,
}

/// A plan prepared for a campaign: the fleet, the true world (allowing the map error) and the
/// model.
#[derive(Debug)]
pub struct Campaign {
    fleet: Fleet,
    world: World,
    model: ErrorModel,
    config: SimConfig,
    options: VerifyOptions,
    separation_m: f64,
}

impl Campaign {
    /// Prepares `blobs` among the mapped obstacles `obstacles` (outer rings, ENU metres) for
    /// `options`; refuses an unusable scale or size before anything is flown.
    pub fn new(
        blobs: Vec<Vec<u8>>,
        obstacles: &[Vec<[f64; 2]>],
        options: VerifyOptions,
    ) -> Result<Self, VerifyError> {
        if !(options.scale.is_finite() && options.scale >= 0.0 && options.scale <= 100.0) {
            return Err(VerifyError::BadScale(options.scale));
        }
        if options.flights == 0 || options.flights > MAX_FLIGHTS {
            return Err(VerifyError::Flights {
                flights: options.flights,
                why: if options.flights == 0 {
                    "a campaign needs at least one flight".into()
                } else {
                    format!("more than the limit of {MAX_FLIGHTS} flights per campaign")
                },
            });
        }
        let fleet = Fleet::from_blobs(blobs, CROSS_TRACK_CAP_M).map_err(FlyError::from)?;
        let first = fleet
            .missions()
            .next()
            .map(|m| (m.budget, m.profile, m.failsafe));
        let Some((budget, profile, failsafe)) = first else {
            return Err(FlyError::Sim(sortie_sim::SimError::Empty).into());
        };
        let model = ErrorModel {
            gps_events: options.gps_events,
            turbulence: options.turbulence,
            lose_vehicle: options.lose_vehicle,
            lost_link: options.lost_link,
            ..ErrorModel::full(
                options.scale,
                f64::from(budget.e_map),
                f64::from(budget.e_pos),
            )
        };
        let base = SimConfig {
            seed: options.seed,
            wind: sortie_sim::WindConfig {
                steady: options.steady_wind,
                ..Default::default()
            },
            ..SimConfig::default()
        };
        let config = model.sim_config(
            &base,
            0.5 * f64::from(profile.vmin + profile.vmax),
            f64::from(profile.alt_nominal),
        );
        let steps = steps_per_run(&fleet, &config);
        let total = options.flights as f64 * fleet.len() as f64 * steps as f64;
        if total > super::fly::MAX_VEHICLE_STEPS as f64 {
            return Err(FlyError::Campaign(CampaignError::TooManySteps {
                runs: options.flights,
                vehicles: fleet.len(),
                steps,
                total,
                max: super::fly::MAX_VEHICLE_STEPS as f64,
            })
            .into());
        }
        let obs: Vec<Obstacle> = obstacles
            .iter()
            .filter(|r| r.len() >= 3)
            .map(|r| Obstacle::polygon(r.clone()))
            .collect();
        let world = World::with_map_error(obs, WorldOptions::default(), model.map_shift())
            .map_err(FlyError::from)?;
        Ok(Self {
            fleet,
            world,
            model,
            config,
            options,
            separation_m: f64::from(failsafe.separation),
        })
    }

    /// The settings.
    pub fn options(&self) -> &VerifyOptions {
        &self.options
    }

    /// The error model.
    pub fn model(&self) -> &ErrorModel {
        &self.model
    }

    /// The run settings every flight starts from (its seed replaced by the flight's).
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The fleet.
    pub fn fleet(&self) -> &Fleet {
        &self.fleet
    }

    /// The true obstacles (as mapped; each flight moves them).
    pub fn obstacle_count(&self) -> usize {
        self.world.obstacles().len()
    }

    /// The onboard separation minimum, m.
    pub fn separation_m(&self) -> f64 {
        self.separation_m
    }

    /// The seed, settings and faults of flight `index`.
    pub fn scenario(&self, index: u64) -> (SimConfig, FlightFaults) {
        let seed = sortie_sim::seed::run_seed(self.options.seed, index);
        let faults = FlightFaults::draw(&self.model, &self.fleet, self.obstacle_count(), seed);
        (
            SimConfig {
                seed,
                ..self.config
            },
            faults,
        )
    }

    /// Flies flight `index`.
    pub fn flight(&self, index: u64) -> FlightRecord {
        let (config, faults) = self.scenario(index);
        let m = sortie_sim::run_faulted(&self.fleet, &self.world, &config, &faults);
        self.record(index, &m, &faults)
    }

    /// Flies flight `index` with the recorder on (the same flight as [`Self::flight`]):
    /// collision events at contact with a true obstacle, separation events at the onboard
    /// minimum.
    pub fn traced(&self, index: u64, every_s: f64) -> Result<(FlightRecord, TracedRun), FlyError> {
        let tc = TraceConfig {
            every: every_s,
            collision_clearance: 0.0,
            separation: self.separation_m,
        };
        tc.validate()?;
        super::fly::check_campaign(&self.fleet, 1, Some((1, every_s)))?;
        let (config, faults) = self.scenario(index);
        let (metrics, trace) =
            sortie_sim::run_traced_faulted(&self.fleet, &self.world, &config, &tc, &faults)?;
        let record = self.record(index, &metrics, &faults);
        Ok((
            record,
            TracedRun {
                run: index,
                metrics,
                trace,
            },
        ))
    }

    fn record(&self, index: u64, m: &FleetMetrics, faults: &FlightFaults) -> FlightRecord {
        let mut worst = (f64::INFINITY, 0usize);
        for (k, v) in m.vehicles.iter().enumerate() {
            if v.min_clearance < worst.0 {
                worst = (v.min_clearance, k);
            }
        }
        let wv = &m.vehicles[worst.1];
        let lead = |t: Option<f64>, onset: Option<f64>| match (t, onset) {
            (Some(t), Some(o)) => Some(t - o),
            _ => None,
        };
        let contact = m
            .vehicles
            .iter()
            .filter_map(|v| {
                v.first_contact_t
                    .map(|t| (t, v.contact_alarm_t, v.contact_blind))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let e_pos = self.model.e_pos.max(1e-9);
        let one_based = |k: usize| u8::try_from(k + 1).unwrap_or(u8::MAX);
        FlightRecord {
            index,
            seed: m.seed,
            min_clearance: worst.0,
            min_clearance_vehicle: one_based(worst.1),
            min_clearance_t: wv.min_clearance_t,
            vehicle_clearances: m.vehicles.iter().map(|v| v.min_clearance).collect(),
            closest_alarm_lead: lead(wv.min_clearance_t, wv.min_clearance_alarm_t),
            contact_t: contact.map(|c| c.0),
            contact_alarm_lead: contact.and_then(|c| c.1.map(|o| c.0 - o)),
            contact_blind: contact.is_some_and(|c| c.2),
            min_separation_t: m.min_separation_t,
            loss_told_t: faults
                .lost_vehicle
                .and_then(|k| faults.vehicles.get(k))
                .and_then(|v| v.lost_at)
                .map(|t| t + sortie_sim::faults::DETECTION_DELAY_S),
            min_separation: m.min_separation,
            separation_loss: m.min_separation.is_some_and(|s| s < self.separation_m),
            incomplete: !m.all_completed(),
            gps_used: m
                .vehicles
                .iter()
                .map(|v| v.max_gps_error)
                .fold(0.0, f64::max)
                / e_pos,
            tracking_used: m.vehicles.iter().map(|v| v.max_usage).fold(0.0, f64::max),
            max_cross_track: m.max_cross_track(),
            alarmed_vehicles: u8::try_from(
                m.vehicles
                    .iter()
                    .filter(|v| v.alarms.margin_steps > 0)
                    .count(),
            )
            .unwrap_or(u8::MAX),
            lost_vehicle: faults.lost_vehicle.map(one_based),
            lost_link_vehicle: faults.lost_link.map(|l| one_based(l.0)),
            vehicle_steps: m.vehicle_steps,
        }
    }

    /// Flies every flight in parallel on the current rayon pool, in blocks of [`BLOCK`];
    /// `done` counts finished flights (for a progress bar) and `stop` ends the campaign after
    /// the blocks under way. Returns the records of flights `0..k` in index order, `k` a
    /// multiple of [`BLOCK`] or all of them.
    pub fn fly(&self, done: &AtomicU64, stop: &AtomicBool) -> Vec<FlightRecord> {
        let n = self.options.flights;
        let mut out = Vec::with_capacity(usize::try_from(n).unwrap_or(0));
        let mut start = 0;
        while start < n && !stop.load(Ordering::Relaxed) {
            let end = (start + BLOCK).min(n);
            let block: Vec<FlightRecord> = (start..end)
                .into_par_iter()
                .map(|i| {
                    let r = self.flight(i);
                    done.fetch_add(1, Ordering::Relaxed);
                    r
                })
                .collect();
            out.extend(block);
            start = end;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quadrant plan of `fly`'s tests, flown by a small campaign.
    #[test]
    fn a_campaign_is_deterministic_and_its_flights_replay() {
        let (blobs, obstacles) = super::super::fly::tests::quadrant_plan();
        let options = VerifyOptions::full(6, 1.0, 3, [0.0; 3]);
        let c = Campaign::new(blobs.clone(), &obstacles, options).unwrap();
        let (done, stop) = (AtomicU64::new(0), AtomicBool::new(false));
        let a = c.fly(&done, &stop);
        assert_eq!(done.load(Ordering::Relaxed), 6);
        assert_eq!(a.len(), 6);
        // Every flight loses a vehicle and a link, and none touches the true obstacles.
        for r in &a {
            assert!(r.lost_vehicle.is_some() && r.lost_link_vehicle.is_some());
            assert_ne!(r.lost_vehicle, r.lost_link_vehicle);
            assert!(r.contact_t.is_none(), "flight {}: {r:?}", r.index);
            assert!(r.min_clearance > 0.0);
        }
        // On one thread the same records; a traced flight is the same flight.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = pool.install(|| c.fly(&AtomicU64::new(0), &AtomicBool::new(false)));
        assert_eq!(a, b);
        let (r, t) = c.traced(4, 1.0).unwrap();
        assert_eq!(r, a[4]);
        assert_eq!(t.run, 4);
        // Stopped before it starts: nothing flown.
        let none = c.fly(&AtomicU64::new(0), &AtomicBool::new(true));
        assert!(none.is_empty());
        // Beyond the budget the true obstacles come closer.
        let far = Campaign::new(
            blobs,
            &obstacles,
            VerifyOptions {
                scale: 2.0,
                ..options
            },
        )
        .unwrap()
        .fly(&AtomicU64::new(0), &AtomicBool::new(false));
        let min = |v: &[FlightRecord]| {
            v.iter()
                .map(|r| r.min_clearance)
                .fold(f64::INFINITY, f64::min)
        };
        assert!(min(&far) < min(&a), "{} vs {}", min(&far), min(&a));
    }

    #[test]
    fn bad_options_are_refused_before_flying() {
        let (blobs, obstacles) = super::super::fly::tests::quadrant_plan();
        let o = VerifyOptions::full(1, f64::NAN, 0, [0.0; 3]);
        let e = Campaign::new(blobs.clone(), &obstacles, o).unwrap_err();
        assert!(e.to_string().contains("--scale NaN"), "{e}");
        let o = VerifyOptions::full(0, 1.0, 0, [0.0; 3]);
        let e = Campaign::new(blobs, &obstacles, o).unwrap_err();
        assert!(e.to_string().contains("--flights 0"), "{e}");
    }
}
