//! Flying one or many vehicles together, lock-step at the control period `T`, each with its own
//! real [`sortie_core::autopilot::Autopilot`].
//!
//! One tick at mission time `t = k·T`, for every vehicle in input order:
//!
//! 1. the core steps on the estimate `truth + GPS error` (velocity: the true ground velocity),
//!    with the other airborne vehicles' estimates as neighbour reports taken at `t`;
//! 2. the metrics sample the truth at `t` (cross-track, clearance, reference error, limits,
//!    waypoint passages, alarms, state transitions);
//! 3. the vehicle model integrates to `t + T` with the core's setpoint and the local wind, and
//!    the wind and GPS processes advance.
//!
//! Then the separation of every pair of airborne vehicles is sampled. A vehicle waits at its first
//! waypoint while the core is in `PreFlight` (not airborne: no wind, no separation), is launched
//! at the planned speed of its first waypoint along the first leg (clamped into its speed band)
//! when the core leaves `PreFlight`, and stops (lands) when the core reports `Done`. A rejected
//! blob never flies. The run ends when every vehicle has stopped or `extra_time` after the latest
//! planned arrival.
//!
//! The per-tick path allocates nothing (transitions are pushed to a vector only when the state
//! changes). Expensive distance queries are skipped when a 1-Lipschitz bound proves they cannot
//! change the running extremum, so the reported extrema are exact.
//!
//! [`run_traced`] flies the same loop and also records per-vehicle samples and events
//! ([`crate::trace`]); the loop is generic over a `const TRACE: bool`, so [`run`] compiles none
//! of the recording code.

use rand_chacha::ChaCha8Rng;
use sortie_core::autopilot::{Autopilot, FlightState, MarginLevel, NeighbourReport, StepInput};
use sortie_core::config::{MAX_BLOB_BYTES, MAX_VEHICLES};
use sortie_core::mission::{self, DecodeError, Mission, ValidationError};

use crate::faults::{FaultCursor, FlightFaults, VehicleFaults};
use crate::gps::{GpsConfig, GpsError};
use crate::math::{V3, dot, from_f32, norm, scale, sub, to_f32};
use crate::metrics::{AlarmsSeen, FleetMetrics, Transition, VehicleMetrics};
use crate::route::{Passage, RouteGeometry};
use crate::seed::vehicle_rng;
use crate::trace::{FleetTrace, Recorder, TraceConfig, TraceSample, VehicleTrace};
use crate::vehicle::{VehicleLimits, VehicleState};
use crate::wind::{WindConfig, WindState};
use crate::world::World;

/// Settings of one run (everything but the missions and the world).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimConfig {
    /// Seed of every random stream of the run.
    pub seed: u64,
    /// Wind.
    pub wind: WindConfig,
    /// GPS error.
    pub gps: GpsConfig,
    /// How long past the latest planned arrival the run may go on, s.
    pub extra_time: f64,
    /// Skip distance queries that a Lipschitz bound proves cannot change an extremum (the
    /// result is identical; `false` queries every step, to verify exactly that).
    pub skip_bounds: bool,
}

impl Default for SimConfig {
    /// Seed 0, no wind, the paper's 2 m CEP, 60 s of slack, skip bounds on.
    fn default() -> Self {
        Self {
            seed: 0,
            wind: WindConfig::default(),
            gps: GpsConfig::default(),
            extra_time: 60.0,
            skip_bounds: true,
        }
    }
}

/// A cross-track cap that covers every error of interest (the paper's whole buffer is 13.75 m):
/// the usual argument of [`Fleet::from_missions`] and [`Fleet::from_blobs`], m.
pub const DEFAULT_CROSS_TRACK_CAP: f64 = 50.0;

/// Why a fleet cannot be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// No vehicle given.
    #[error("no mission to fly")]
    Empty,
    /// The cross-track cap is not positive and finite.
    #[error("cross-track cap {0} m must be positive")]
    BadCap(f64),
    /// More vehicles than the core supports.
    #[error("{0} vehicles: at most {MAX_VEHICLES} fly together")]
    TooManyVehicles(usize),
    /// A blob did not decode.
    #[error("mission {index}: blob rejected: {error}")]
    Decode {
        /// Input index.
        index: usize,
        /// The core's reason.
        error: DecodeError,
    },
    /// The control period is not positive and finite.
    #[error("mission {index}: control period {period} s is not positive")]
    BadPeriod {
        /// Input index.
        index: usize,
        /// The period.
        period: f64,
    },
    /// Vehicles would not run lock-step.
    #[error("mission {index}: control period {period} s differs from mission 0's {expected} s")]
    PeriodMismatch {
        /// Input index.
        index: usize,
        /// Its period.
        period: f64,
        /// The first mission's period.
        expected: f64,
    },
    /// A mission fails the core's validation.
    #[error("mission {index} (vehicle {vehicle}): {error}")]
    Invalid {
        /// Input index.
        index: usize,
        /// Vehicle id.
        vehicle: u8,
        /// The core's reason.
        error: ValidationError,
    },
    /// The trace settings are unusable.
    #[error(transparent)]
    BadTrace(#[from] crate::trace::TraceConfigError),
    /// Two missions carry the same vehicle id.
    #[error("missions {first} and {second} both carry vehicle id {vehicle}")]
    DuplicateVehicle {
        /// Earlier input index.
        first: usize,
        /// Later input index.
        second: usize,
        /// The id.
        vehicle: u8,
    },
}

impl SimError {
    /// The input index of the mission the error is about, if it is about one.
    pub fn index(&self) -> Option<usize> {
        match self {
            Self::Decode { index, .. }
            | Self::BadPeriod { index, .. }
            | Self::PeriodMismatch { index, .. }
            | Self::Invalid { index, .. } => Some(*index),
            Self::DuplicateVehicle { second, .. } => Some(*second),
            Self::Empty | Self::BadCap(_) | Self::TooManyVehicles(_) | Self::BadTrace(_) => None,
        }
    }
}

/// One prepared mission: decoded, with its route geometry and limits.
#[derive(Debug, Clone)]
struct Entry {
    mission: Box<Mission>,
    blob: Vec<u8>,
    route: RouteGeometry,
    limits: VehicleLimits,
}

/// Missions prepared for flying (decoded once; reused by every run of a campaign).
#[derive(Debug, Clone)]
pub struct Fleet {
    entries: Vec<Entry>,
    period: f64,
    cross_track_cap: f64,
}

impl Fleet {
    /// Prepares decoded missions. Cross-track errors are exact up to `cross_track_cap` metres.
    pub fn from_missions(missions: Vec<Mission>, cross_track_cap: f64) -> Result<Self, SimError> {
        let with_blobs = missions.into_iter().map(|m| (m, Vec::new())).collect();
        Self::build(with_blobs, cross_track_cap)
    }

    /// Decodes and prepares blobs (the bytes are kept for the core's on-demand sections).
    pub fn from_blobs(blobs: Vec<Vec<u8>>, cross_track_cap: f64) -> Result<Self, SimError> {
        let mut with_blobs = Vec::with_capacity(blobs.len());
        for (index, blob) in blobs.into_iter().enumerate() {
            let m = mission::decode(&blob).map_err(|error| SimError::Decode { index, error })?;
            with_blobs.push((m, blob));
        }
        Self::build(with_blobs, cross_track_cap)
    }

    fn build(missions: Vec<(Mission, Vec<u8>)>, cap: f64) -> Result<Self, SimError> {
        if !(cap.is_finite() && cap > 0.0) {
            return Err(SimError::BadCap(cap));
        }
        if missions.is_empty() {
            return Err(SimError::Empty);
        }
        if missions.len() > MAX_VEHICLES {
            return Err(SimError::TooManyVehicles(missions.len()));
        }
        let mut entries: Vec<Entry> = Vec::with_capacity(missions.len());
        let mut period = 0.0;
        for (index, (m, blob)) in missions.into_iter().enumerate() {
            let p = &m.profile;
            let this = f64::from(p.period);
            if !(this.is_finite() && this > 0.0) {
                return Err(SimError::BadPeriod {
                    index,
                    period: this,
                });
            }
            if index == 0 {
                period = this;
            } else if (this - period).abs() > 1e-9 {
                return Err(SimError::PeriodMismatch {
                    index,
                    period: this,
                    expected: period,
                });
            }
            if let Err(error) = mission::validate::mission(&m) {
                return Err(SimError::Invalid {
                    index,
                    vehicle: m.vehicle_id,
                    error,
                });
            }
            if let Some(first) = entries
                .iter()
                .position(|e| e.mission.vehicle_id == m.vehicle_id)
            {
                return Err(SimError::DuplicateVehicle {
                    first,
                    second: index,
                    vehicle: m.vehicle_id,
                });
            }
            let limits = VehicleLimits {
                vmin: f64::from(p.vmin),
                vmax: f64::from(p.vmax),
                amax: f64::from(p.amax),
                tau_v: f64::from(p.tau_v),
                hover: p.hover,
            };
            let route = RouteGeometry::from_waypoints(&m.route, cap);
            entries.push(Entry {
                mission: Box::new(m),
                blob,
                route,
                limits,
            });
        }
        Ok(Self {
            entries,
            period,
            cross_track_cap: cap,
        })
    }

    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the fleet is empty (never: construction refuses it).
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The common control period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The missions, in input order.
    pub fn missions(&self) -> impl Iterator<Item = &Mission> {
        self.entries.iter().map(|e| e.mission.as_ref())
    }

    /// Latest planned arrival over the fleet, s.
    pub fn planned_end(&self) -> f64 {
        self.entries
            .iter()
            .filter_map(|e| e.route.times().last().copied())
            .fold(0.0, f64::max)
    }

    /// The cross-track cap the routes were prepared with, m.
    pub fn cross_track_cap(&self) -> f64 {
        self.cross_track_cap
    }
}

/// Running state of one vehicle during a run.
struct Flyer<'a> {
    entry: &'a Entry,
    /// The true vehicle's limits (the mission's, with the fault model's time constant).
    limits: VehicleLimits,
    faults: Option<&'a VehicleFaults>,
    cursor: FaultCursor,
    /// Per true obstacle `[dx, dy, g]` (empty: as mapped).
    shifts: &'a [[f64; 3]],
    lost: bool,
    max_usage: f64,
    /// Onset of the margin alarm episode under way (level above normal).
    margin_onset: Option<f64>,
    min_cl_alarm: Option<f64>,
    first_contact: Option<(f64, Option<f64>)>,
    /// The link was lost and the vehicle has not been back at a normal margin since.
    blind: bool,
    contact_blind: bool,
    autopilot: Box<Autopilot>,
    truth: VehicleState,
    gps: GpsError,
    wind: WindState,
    rng: ChaCha8Rng,
    state: FlightState,
    airborne: bool,
    stopped: bool,
    launch_t: Option<f64>,
    stop_t: Option<f64>,
    estimate: V3,
    ground_velocity: V3,
    passage: Passage,
    arrivals: Vec<f64>,
    // Lipschitz caches: last exact query (position, value); infinitely far before the first.
    xt_at: [f64; 2],
    xt_val: f64,
    cl_at: [f64; 2],
    cl_val: f64,
    // Running extrema.
    max_xt: f64,
    max_xt_t: f64,
    max_track2: f64,
    max_alt: f64,
    min_cl: f64,
    min_cl_t: Option<f64>,
    /// Upper bound of the distance flown so far (Σ T·(vmax + |wind|₁)), for separation skipping.
    odometer: f64,
    max_speed2: f64,
    min_speed2: f64,
    max_acc2: f64,
    max_gps2: f64,
    transitions: Vec<Transition>,
    margin_max: MarginLevel,
    alarms: AlarmsSeen,
    /// Traced runs only: the recorder and the collision-event threshold (−∞ untraced).
    rec: Option<Box<Recorder>>,
    cl_threshold: f64,
}

impl<'a> Flyer<'a> {
    fn new(
        entry: &'a Entry,
        config: &SimConfig,
        dt: f64,
        world: &World,
        trace: Option<&TraceConfig>,
        faults: Option<&'a VehicleFaults>,
        shifts: &'a [[f64; 3]],
    ) -> Self {
        // One stream per vehicle id, so the input order does not change anyone's randomness.
        let mut rng = vehicle_rng(config.seed, usize::from(entry.mission.vehicle_id));
        let gps = GpsError::new(&config.gps, dt, &mut rng);
        let wind = WindState::new(&config.wind, dt, &mut rng);
        let pts = entry.route.points();
        let start = pts.first().copied().unwrap_or([0.0; 3]);
        let heading =
            pts.iter()
                .find(|p| norm(sub(**p, start)) > 1e-6)
                .map_or([1.0, 0.0, 0.0], |p| {
                    let d = sub(*p, start);
                    scale(d, 1.0 / norm(d))
                });
        let speed0 = entry
            .mission
            .route
            .first()
            .map_or(0.0, |w| f64::from(w.speed));
        let mut limits = entry.limits;
        if let Some(f) = faults
            && f.tau_factor.is_finite()
            && f.tau_factor > 0.0
        {
            limits.tau_v *= f.tau_factor;
        }
        let truth = VehicleState::new(start, scale(heading, speed0), heading, &limits);
        let autopilot = Box::new(Autopilot::new((*entry.mission).clone()));
        let state = autopilot.state();
        let cap = world.cap();
        Self {
            entry,
            limits,
            faults,
            cursor: FaultCursor::default(),
            shifts,
            lost: false,
            max_usage: 0.0,
            margin_onset: None,
            min_cl_alarm: None,
            first_contact: None,
            blind: false,
            contact_blind: false,
            autopilot,
            truth,
            gps,
            wind,
            rng,
            state,
            airborne: false,
            stopped: false,
            launch_t: None,
            stop_t: None,
            estimate: start,
            ground_velocity: [0.0; 3],
            passage: Passage::default(),
            arrivals: vec![f64::NAN; pts.len()],
            xt_at: [f64::INFINITY; 2],
            xt_val: 0.0,
            cl_at: [f64::INFINITY; 2],
            cl_val: cap,
            max_xt: 0.0,
            max_xt_t: 0.0,
            max_track2: 0.0,
            max_alt: 0.0,
            min_cl: cap,
            min_cl_t: None,
            odometer: 0.0,
            max_speed2: 0.0,
            min_speed2: f64::INFINITY,
            max_acc2: 0.0,
            max_gps2: 0.0,
            transitions: Vec::with_capacity(8),
            margin_max: MarginLevel::Normal,
            alarms: AlarmsSeen::default(),
            rec: trace.map(|_| Box::new(Recorder::new(entry.mission.vehicle_id))),
            cl_threshold: trace.map_or(f64::NEG_INFINITY, |c| c.collision_clearance),
        }
    }

    fn report(&self, t: f64) -> NeighbourReport {
        NeighbourReport {
            vehicle: self.entry.mission.vehicle_id,
            pos: to_f32(self.estimate),
            vel: to_f32(self.ground_velocity),
            t: t as f32,
        }
    }

    /// Core step, metrics at `t`, then integration to `t + dt`. Traced runs (`TRACE`) also record
    /// the core's events and, when `due` (or at launch, an event or the end), a sample.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn tick<const TRACE: bool>(
        &mut self,
        t: f64,
        dt: f64,
        neighbours: &[NeighbourReport],
        config: &SimConfig,
        world: &World,
        due: bool,
    ) {
        let mut fresh = true;
        let mut command = None;
        let mut offset = [0.0; 3];
        if let Some(f) = self.faults {
            let sf = self.cursor.at(f, t);
            if sf.lost {
                self.lose(t);
                return;
            }
            if sf.jump {
                self.gps.redraw_bias(&mut self.rng);
            }
            fresh = !sf.silent;
            command = sf.command;
            offset = sf.offset;
        }
        // The estimate (what the vehicle reports, and the GPS error measured) is truth + GPS
        // error; a glitch offsets only the fix given to the core, whose gate should reject it.
        let e = self.gps.error();
        let p = self.truth.position;
        self.estimate = [p[0] + e[0], p[1] + e[1], p[2] + e[2]];
        let fix = [
            self.estimate[0] + offset[0],
            self.estimate[1] + offset[1],
            self.estimate[2] + offset[2],
        ];
        let velocity = if self.airborne {
            self.ground_velocity
        } else {
            [0.0; 3]
        };
        let mut input = StepInput::new(t as f32, to_f32(fix), to_f32(velocity));
        input.neighbours = neighbours;
        input.blob = &self.entry.blob;
        input.fresh = fresh;
        input.command = command;
        let out = self.autopilot.step(&input);

        if out.state != self.state {
            self.transitions.push(Transition {
                t,
                from: format!("{:?}", self.state),
                to: format!("{:?}", out.state),
            });
            self.state = out.state;
        }
        self.count_alarms(&out.alarms, t);
        let logged = TRACE && self.drain_core_events(t);
        match out.state {
            FlightState::PreFlight => return,
            FlightState::Rejected | FlightState::Done => {
                if TRACE && self.airborne {
                    // The landing point: the last sample of the track.
                    self.record_sample(t, &out, world);
                }
                if out.state == FlightState::Done && self.stop_t.is_none() {
                    // The core judged the route complete: its last waypoint is reached now.
                    let times = self.entry.route.times();
                    if let (Some(slot), Some(tp)) = (self.arrivals.last_mut(), times.last())
                        && slot.is_nan()
                    {
                        *slot = t - tp;
                    }
                }
                self.airborne = false;
                self.stopped = true;
                if self.stop_t.is_none() {
                    self.stop_t = Some(t);
                }
                return;
            }
            _ => {}
        }
        let mut launched = false;
        if !self.airborne {
            self.airborne = true;
            self.launch_t = Some(t);
            self.ground_velocity = self.truth.ground_velocity(self.wind.wind(&config.wind));
            launched = true;
        }
        let following = matches!(
            out.state,
            FlightState::Follow | FlightState::Hold | FlightState::Fallback
        );
        if following {
            self.max_usage = self.max_usage.max(f64::from(out.usage));
        }
        self.sample::<TRACE>(t, &out.reference, following, config.skip_bounds, world);
        if TRACE {
            let next = self.rec.as_ref().is_some_and(|r| r.sample_next);
            if due || launched || logged || next {
                self.record_sample(t, &out, world);
            }
        }

        let wind = self.wind.wind(&config.wind);
        self.truth
            .step(from_f32(out.velocity_setpoint), wind, dt, &self.limits);
        // |v_air| ≤ vmax and |w|₂ ≤ |w|₁ bound this step's displacement.
        self.odometer += dt * (self.limits.vmax + wind[0].abs() + wind[1].abs() + wind[2].abs());
        let acc2 = dot(self.truth.last_acceleration, self.truth.last_acceleration);
        self.max_acc2 = self.max_acc2.max(acc2);
        let s2 = dot(self.truth.air_velocity, self.truth.air_velocity);
        self.max_speed2 = self.max_speed2.max(s2);
        self.min_speed2 = self.min_speed2.min(s2);
        self.wind.step(
            &config.wind,
            t + dt,
            dt,
            self.ground_velocity,
            &mut self.rng,
        );
        self.ground_velocity = self.truth.ground_velocity(self.wind.wind(&config.wind));
        self.gps.step(&mut self.rng);
    }

    #[inline]
    fn sample<const TRACE: bool>(
        &mut self,
        t: f64,
        reference: &sortie_core::Vec3,
        following: bool,
        skip: bool,
        world: &World,
    ) {
        let p = self.truth.position;
        let pxy = [p[0], p[1]];
        let r = from_f32(*reference);
        let d = sub(p, r);
        self.max_track2 = self.max_track2.max(dot(d, d));
        self.max_alt = self.max_alt.max(d[2].abs());
        let e = sub(self.estimate, p);
        self.max_gps2 = self.max_gps2.max(e[0] * e[0] + e[1] * e[1]);

        if following {
            // The distance to the route is 1-Lipschitz: since the last exact query it is at most
            // `xt_val + moved`, so query only when that could exceed the running maximum.
            let (dx, dy) = (pxy[0] - self.xt_at[0], pxy[1] - self.xt_at[1]);
            let slack = self.max_xt - self.xt_val;
            if !skip || slack < 0.0 || dx * dx + dy * dy > slack * slack {
                let v = self.entry.route.cross_track(p);
                self.xt_at = pxy;
                self.xt_val = v;
                if v > self.max_xt {
                    self.max_xt = v;
                    self.max_xt_t = t;
                }
            }
        }
        // Likewise the clearance is at least `cl_val − moved`. A traced run also queries whenever
        // the clearance could be below its collision-event threshold, so crossings are exact.
        let (dx, dy) = (pxy[0] - self.cl_at[0], pxy[1] - self.cl_at[1]);
        // Queries also happen whenever the clearance could be below zero, so the first contact
        // is exact.
        let slack = if TRACE {
            self.cl_val - self.min_cl.max(self.cl_threshold).max(0.0)
        } else {
            self.cl_val - self.min_cl.max(0.0)
        };
        if !skip || dx * dx + dy * dy > slack * slack || self.min_cl_t.is_none() || slack < 0.0 {
            let v = world.clearance_shifted(pxy, self.shifts);
            self.cl_at = pxy;
            self.cl_val = v;
            if v < self.min_cl || self.min_cl_t.is_none() {
                self.min_cl = self.min_cl.min(v);
                self.min_cl_t = Some(t);
                self.min_cl_alarm = self.margin_onset;
            }
            if v < 0.0 && self.first_contact.is_none() {
                self.first_contact = Some((t, self.margin_onset));
                self.contact_blind = self.blind;
            }
            if TRACE && let Some(r) = self.rec.as_mut() {
                r.clearance(t, p, v, self.cl_threshold);
            }
        }
        self.passage
            .update(&self.entry.route, p, t, &mut self.arrivals);
    }

    /// Moves the core's logged events into the trace; whether there were any.
    fn drain_core_events(&mut self, t: f64) -> bool {
        let Some(rec) = self.rec.as_mut() else {
            return false;
        };
        let mut any = false;
        while let Some(e) = self.autopilot.pop_event() {
            let (kind, detail, other) = crate::trace::describe(&e);
            rec.event(t, self.truth.position, kind, detail, other);
            any = true;
        }
        any
    }

    /// Records the true state at `t` (traced runs only).
    fn record_sample(&mut self, t: f64, out: &sortie_core::autopilot::StepOutput, world: &World) {
        let p = self.truth.position;
        let Some(rec) = self.rec.as_mut() else {
            return;
        };
        rec.sample_next = false;
        rec.sample(TraceSample {
            t,
            position: p,
            ground_speed: norm(self.ground_velocity),
            state: crate::trace::state_name(out.state),
            margin: crate::trace::margin_name(out.alarms.margin),
            cross_track: self.entry.route.cross_track(p),
            core_cross_track: f64::from(out.cross_track),
            clearance: world.clearance_shifted([p[0], p[1]], self.shifts),
        });
    }

    fn count_alarms(&mut self, a: &sortie_core::autopilot::Alarms, t: f64) {
        if a.margin == MarginLevel::Normal {
            self.margin_onset = None;
            self.blind &= a.lost_link;
        } else {
            self.margin_onset.get_or_insert(t);
            self.alarms.margin_steps += 1;
            self.alarms.margin_first.get_or_insert(t);
            self.margin_max = self.margin_max.max(a.margin);
        }
        if a.blob_rejected {
            self.alarms.blob_rejected_steps += 1;
        }
        if a.lost_link {
            self.blind = true;
            self.alarms.lost_link_steps += 1;
        }
        if a.conflict {
            self.alarms.conflict_steps += 1;
            self.alarms.conflict_first.get_or_insert(t);
        }
        if a.command_failed {
            self.alarms.command_failed_steps += 1;
        }
        self.alarms.fix_rejected_steps += u64::from(a.fix_rejected);
        self.alarms.launch_held_steps += u64::from(a.launch_held);
        self.alarms.clock_refused_steps += u64::from(a.clock_refused);
        self.alarms.neighbour_rejected_steps += u64::from(a.neighbour_rejected);
    }

    /// The fault model removes the vehicle at `t`: it stops where it is, not completed.
    fn lose(&mut self, t: f64) {
        self.lost = true;
        self.airborne = false;
        self.stopped = true;
        self.stop_t.get_or_insert(t);
    }

    fn finish(mut self, end_t: f64, min_sep2: f64, world: &World) -> VehicleMetrics {
        let arrivals: Vec<Option<f64>> = self
            .arrivals
            .iter()
            .map(|&e| if e.is_nan() { None } else { Some(e) })
            .collect();
        let reached = arrivals.iter().flatten().count();
        let max_abs = arrivals.iter().flatten().map(|e| e.abs()).reduce(f64::max);
        let times = self.entry.route.times();
        let planned = match (times.first(), times.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        };
        let flight_time = self
            .launch_t
            .map_or(0.0, |l| self.stop_t.unwrap_or(end_t) - l);
        self.alarms.margin_max = format!("{:?}", self.margin_max);
        let flew = self.launch_t.is_some();
        VehicleMetrics {
            vehicle_id: self.entry.mission.vehicle_id,
            max_cross_track: self.max_xt,
            max_cross_track_t: self.max_xt_t,
            cross_track_cap: self.entry.route.cap(),
            max_tracking_error: self.max_track2.sqrt(),
            max_altitude_error: self.max_alt,
            min_clearance: self.min_cl,
            min_clearance_t: self.min_cl_t,
            clearance_cap: world.cap(),
            touched_obstacle: self.min_cl <= 0.0,
            min_separation: min_sep2.is_finite().then(|| min_sep2.sqrt()),
            arrival_errors: arrivals,
            max_abs_arrival_error: max_abs,
            waypoints_reached: reached,
            flight_time,
            planned_flight_time: planned,
            completed: self.state == FlightState::Done,
            max_airspeed: self.max_speed2.sqrt(),
            min_airspeed: if flew { self.min_speed2.sqrt() } else { 0.0 },
            max_acceleration: self.max_acc2.sqrt(),
            max_gps_error: self.max_gps2.sqrt(),
            final_state: format!("{:?}", self.state),
            transitions: self.transitions,
            alarms: self.alarms,
            lost: self.lost,
            max_usage: self.max_usage,
            first_contact_t: self.first_contact.map(|c| c.0),
            contact_alarm_t: self.first_contact.and_then(|c| c.1),
            contact_blind: self.contact_blind,
            min_clearance_alarm_t: self.min_cl_alarm,
        }
    }
}

/// Flies the fleet once over `world` and returns its metrics.
pub fn run(fleet: &Fleet, world: &World, config: &SimConfig) -> FleetMetrics {
    run_loop::<false>(fleet, world, config, None, &FlightFaults::none()).0
}

/// Flies the fleet once with `faults` injected ([`crate::faults`]): the true obstacles moved by
/// `faults.shifts` (the world must allow that much map error, [`World::with_map_error`]), each
/// vehicle's time constant, fix outages, glitches, GPS jumps, loss and commands.
pub fn run_faulted(
    fleet: &Fleet,
    world: &World,
    config: &SimConfig,
    faults: &FlightFaults,
) -> FleetMetrics {
    run_loop::<false>(fleet, world, config, None, faults).0
}

/// Flies the fleet once like [`run`] (the metrics are identical) and also records each
/// vehicle's trace ([`crate::trace`]). Refuses unusable trace settings.
pub fn run_traced(
    fleet: &Fleet,
    world: &World,
    config: &SimConfig,
    trace: &TraceConfig,
) -> Result<(FleetMetrics, FleetTrace), SimError> {
    run_traced_faulted(fleet, world, config, trace, &FlightFaults::none())
}

/// [`run_traced`] with `faults` injected, as [`run_faulted`] flies them.
pub fn run_traced_faulted(
    fleet: &Fleet,
    world: &World,
    config: &SimConfig,
    trace: &TraceConfig,
    faults: &FlightFaults,
) -> Result<(FleetMetrics, FleetTrace), SimError> {
    trace.validate()?;
    let (metrics, vehicles) = run_loop::<true>(fleet, world, config, Some(trace), faults);
    let stride = trace.stride(fleet.period);
    Ok((
        metrics,
        FleetTrace {
            seed: config.seed,
            period: fleet.period,
            interval: stride as f64 * fleet.period,
            config: *trace,
            vehicles,
        },
    ))
}

fn run_loop<const TRACE: bool>(
    fleet: &Fleet,
    world: &World,
    config: &SimConfig,
    trace: Option<&TraceConfig>,
    faults: &FlightFaults,
) -> (FleetMetrics, Vec<VehicleTrace>) {
    let dt = fleet.period;
    let mut flyers: Vec<Flyer<'_>> = fleet
        .entries
        .iter()
        .enumerate()
        .map(|(i, e)| {
            Flyer::new(
                e,
                config,
                dt,
                world,
                trace,
                faults.vehicles.get(i),
                &faults.shifts,
            )
        })
        .collect();
    let n = flyers.len();
    let end = fleet.planned_end() + config.extra_time.max(0.0);
    let steps_max = (end / dt).ceil().max(0.0) as u64 + 1;
    let mut reports: Vec<NeighbourReport> = Vec::with_capacity(n);
    let mut slot_of: Vec<usize> = vec![usize::MAX; n];
    // Compact per-tick copies for the pair loop, and per pair (distance, odometer sum) at its
    // last exact check.
    let mut pos: Vec<V3> = vec![[0.0; 3]; n];
    let mut airborne: Vec<bool> = vec![false; n];
    let mut odometer: Vec<f64> = vec![0.0; n];
    let mut min_sep2: Vec<f64> = vec![f64::INFINITY; n];
    let mut pairs: Vec<(f64, f64)> = vec![(f64::NEG_INFINITY, 0.0); n * n.saturating_sub(1) / 2];
    let mut fleet_min2 = f64::INFINITY;
    let mut min_pair: Option<(usize, usize)> = None;
    let mut min_sep_t = None;
    let mut vehicle_steps = 0u64;
    // Traced runs: sampling stride, separation-event threshold², and per pair the smallest
    // squared distance of its current loss of separation (NaN when separated).
    let stride = trace.map_or(1, |c| c.stride(dt));
    let sep_threshold2 = trace.map_or(0.0, |c| c.separation * c.separation);
    let mut sep_loss: Vec<f64> = if TRACE {
        vec![f64::NAN; pairs.len()]
    } else {
        Vec::new()
    };
    let mut t = 0.0;
    let mut k = 0u64;
    while k < steps_max {
        t = k as f64 * dt;
        let due = TRACE && (k.is_multiple_of(stride) || k + 1 == steps_max);
        // Neighbour reports at t: every airborne vehicle's estimate (none for a lone vehicle).
        reports.clear();
        if n > 1 {
            for (i, f) in flyers.iter().enumerate() {
                slot_of[i] = usize::MAX;
                if f.airborne {
                    slot_of[i] = reports.len();
                    reports.push(f.report(t));
                }
            }
        }
        let mut active = 0;
        for i in 0..n {
            if flyers[i].stopped {
                continue;
            }
            active += 1;
            vehicle_steps += 1;
            let s = slot_of[i];
            if s != usize::MAX && !reports.is_empty() {
                let last = reports.len() - 1;
                reports.swap(s, last);
                flyers[i].tick::<TRACE>(t, dt, &reports[..last], config, world, due);
                reports.swap(s, last);
            } else {
                flyers[i].tick::<TRACE>(t, dt, &reports, config, world, due);
            }
        }
        if active == 0 {
            break;
        }
        // Separation of the airborne pairs, sampled on the integrated positions (time t + T).
        for (i, f) in flyers.iter().enumerate() {
            pos[i] = f.truth.position;
            airborne[i] = f.airborne;
            odometer[i] = f.odometer;
        }
        let mut p = 0;
        for i in 0..n {
            for j in (i + 1)..n {
                let pair = &mut pairs[p];
                p += 1;
                if !(airborne[i] && airborne[j]) {
                    pair.0 = f64::NEG_INFINITY; // force an exact check once both fly
                    if TRACE {
                        sep_loss[p - 1] = f64::NAN; // an episode ends when one lands
                    }
                    continue;
                }
                // Since the last exact check the distance shrank by at most the two odometers'
                // advance: skip while that bound keeps both vehicles' minima unchanged (and, when
                // tracing, while it proves the pair is not below the event threshold).
                let bound = pair.0 - (odometer[i] + odometer[j] - pair.1);
                let floor2 = if TRACE {
                    min_sep2[i].max(min_sep2[j]).max(sep_threshold2)
                } else {
                    min_sep2[i].max(min_sep2[j])
                };
                if config.skip_bounds && bound > 0.0 && bound * bound >= floor2 {
                    continue;
                }
                let d = sub(pos[i], pos[j]);
                let d2 = dot(d, d);
                *pair = (d2.sqrt(), odometer[i] + odometer[j]);
                if TRACE {
                    separation_event(
                        &mut flyers,
                        &mut sep_loss[p - 1],
                        (i, j),
                        &pos,
                        d2,
                        t + dt,
                        sep_threshold2,
                    );
                }
                if d2 < min_sep2[i] {
                    min_sep2[i] = d2;
                }
                if d2 < min_sep2[j] {
                    min_sep2[j] = d2;
                }
                if d2 < fleet_min2 {
                    fleet_min2 = d2;
                    min_pair = Some((i, j));
                    min_sep_t = Some(t + dt);
                }
            }
        }
        k += 1;
    }
    let ids: Vec<u8> = flyers.iter().map(|f| f.entry.mission.vehicle_id).collect();
    let traces: Vec<VehicleTrace> = if TRACE {
        flyers
            .iter_mut()
            .filter_map(|f| f.rec.take())
            .map(|mut r| {
                // Harness events of a step come after the core's; keep time order.
                r.trace.events.sort_by(|a, b| a.t.total_cmp(&b.t));
                r.trace
            })
            .collect()
    } else {
        Vec::new()
    };
    let vehicles = flyers
        .into_iter()
        .zip(&min_sep2)
        .map(|(f, &s2)| f.finish(t, s2, world))
        .collect();
    let metrics = FleetMetrics {
        seed: config.seed,
        duration: t,
        vehicle_steps,
        vehicles,
        min_separation: fleet_min2.is_finite().then(|| fleet_min2.sqrt()),
        min_separation_pair: min_pair.map(|(i, j)| (ids[i], ids[j])),
        min_separation_t: min_sep_t,
    };
    (metrics, traces)
}

/// Traced runs: logs a pair's loss / regain of separation (for both vehicles) from an exact
/// squared distance `d2` at time `t`; `episode` is the pair's smallest squared distance of the
/// current loss (NaN when separated).
fn separation_event(
    flyers: &mut [Flyer<'_>],
    episode: &mut f64,
    (i, j): (usize, usize),
    pos: &[V3],
    d2: f64,
    t: f64,
    threshold2: f64,
) {
    let ids = [
        flyers[i].entry.mission.vehicle_id,
        flyers[j].entry.mission.vehicle_id,
    ];
    let (kind, detail) = if d2 < threshold2 {
        if episode.is_nan() {
            *episode = d2;
            (
                "separation_loss",
                format!("{:.2} m < {:.2} m", d2.sqrt(), threshold2.sqrt()),
            )
        } else {
            *episode = episode.min(d2);
            return;
        }
    } else if !episode.is_nan() {
        let min = episode.sqrt();
        *episode = f64::NAN;
        (
            "separation_regained",
            format!("{:.2} m again (smallest {min:.2} m)", d2.sqrt()),
        )
    } else {
        return;
    };
    for (me, other) in [(i, ids[1]), (j, ids[0])] {
        if let Some(r) = flyers[me].rec.as_mut() {
            r.event(t, pos[me], kind, detail.clone(), Some(other));
            r.sample_next = true;
        }
    }
}

/// Encodes a mission into a fresh blob (helper for tests and tools that build missions in code).
pub fn encode_blob(m: &Mission) -> Result<Vec<u8>, sortie_core::mission::EncodeError> {
    let mut buf = vec![0u8; MAX_BLOB_BYTES];
    let n = mission::encode(m, &mut buf)?;
    buf.truncate(n);
    Ok(buf)
}
