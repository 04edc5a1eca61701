//! The onboard step function and state machine.
//!
//! Plain inputs ([`StepInput`]: time, position/velocity estimate, optional command, neighbour
//! reports, the blob bytes) and plain outputs ([`StepOutput`]: velocity setpoint, reference,
//! state, alarms). The same code runs in the firmware, the simulator and unit tests.

use crate::events::{Event, EventKind, EventLog};
use crate::geometry::{self, Vec2, Vec3, ZERO2, ZERO3, clampf, flat};
use crate::margin::MarginMonitor;

/// How long the margin must stay at `Breach` before the breach failsafe acts, s: longer than a
/// spike of the position estimate (the simulated GPS error is correlated over ~0.3 s), short
/// next to the time a real drift takes to cross the corridor's `σ` allowance.
pub const BREACH_PERSIST_S: f32 = 0.5;
/// How long a vehicle holding after a breach must be back inside its corridor (margin below
/// `Warning`) before it resumes the route by itself, s.
pub const BREACH_RESUME_S: f32 = 3.0;
/// Longest hold after a breach before the vehicle gives up and returns to base, s.
pub const BREACH_HOLD_LIMIT_S: f32 = 60.0;
/// Breaches resumed from in one flight; the next one returns the vehicle to base.
pub const BREACH_MAX_RESUMES: u8 = 3;
use crate::mission::{self, DecodeError, FailsafeAction, LaunchDirection, Mission};
use crate::reference::{Phase, RefPoint, Reference};
use crate::replan;
use crate::route::RoutePlanner;
use crate::separation;
use crate::tracker::{Tracker, WindObserver};

mod clock;
mod estimate;
mod failsafe;
mod hold;
mod io;

use clock::ClockGuard;
pub use clock::{CLOCK_MAX_S, CLOCK_MAX_STEP_S, CLOCK_REBASE_STEPS};
use estimate::FixGate;
pub use estimate::{
    GATE_FLOOR_M, GATE_MAX_DRIFT_M, GATE_SIGMAS, PREFLIGHT_STEADY_S, VELOCITY_PLAUSIBLE_FACTOR,
};

pub use io::{Alarms, Command, FlightState, MarginLevel, NeighbourReport, StepInput, StepOutput};

/// Why the vehicle flies at the fallback layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum FallbackCause {
    /// Not at the fallback layer.
    Off = 0,
    /// A predicted conflict with a neighbour.
    Conflict = 1,
    /// A margin breach (or a commanded failsafe) chose the fallback layer.
    Breach = 2,
}

/// Outcome of the pre-flight check. `repr(u8)` with `Accepted = 0` (and [`FallbackCause::Off`]
/// = 0) keep [`Autopilot::empty`] all-zero, so a `static` of it lands in `.bss`, not `.data`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Rejection {
    Accepted = 0,
    Rejected(DecodeError) = 1,
}

/// A predicted conflict counts as cleared once the predicted separation reaches this multiple
/// of the separation distance.
pub const CLEAR_FACTOR: f32 = 1.5;

/// Vertical climb/descent rate used for layer changes, m/s.
pub const LAYER_RATE: f32 = 2.0;
/// Distance to the final waypoint within which a route counts as completed, m (at least).
pub const ARRIVAL_RADIUS: f32 = 2.0;

/// The onboard autopilot: owns the decoded mission and all core state (fixed size).
#[derive(Clone, Debug)]
pub struct Autopilot {
    mission: Mission,
    state: FlightState,
    reject: Rejection,
    reference: Reference,
    tracker: Tracker,
    margin: MarginMonitor,
    planner: RoutePlanner,
    events: EventLog,
    /// Route time = mission time − offset (grows by the length of each hold).
    time_offset: f32,
    /// While holding: the hold point and the mission time the hold began.
    hold: Option<(Vec3, f32)>,
    /// Entry angle of the fixed-wing hold circle.
    hold_angle: f32,
    /// Direction of the fixed-wing hold circle: +1 anticlockwise, −1 clockwise.
    hold_dir: f32,
    /// Unit direction of the leg the hold left (zero where there is none): a fixed-wing
    /// resumes when its ground track points along it.
    hold_leg: Vec2,
    /// A `Resume` was commanded and waits for the ground track to point along the leg.
    resume_pending: bool,
    fallback: FallbackCause,
    /// Mission time since which no conflict has been predicted (while in conflict fallback).
    clear_since: Option<f32>,
    /// Commanded altitude (slews between layers at [`LAYER_RATE`]); NaN until first used.
    z_cmd: f32,
    breach_handled: bool,
    /// Mission time since which the margin has been at `Breach` (`None` below it): the breach
    /// failsafe acts once it has lasted [`BREACH_PERSIST_S`].
    breach_since: Option<f32>,
    /// Whether the current hold is the breach failsafe's (it ends by itself), not a command's.
    breach_hold: bool,
    /// Mission time a fixed-wing began flying on after a breach whose hold circle did not fit
    /// (see [`EventKind::BreachFlyOn`]).
    fly_on_since: Option<f32>,
    /// Mission time since which a breach hold has been back inside the corridor.
    inside_since: Option<f32>,
    /// The lost-link return to base could not be planned: the vehicle keeps flying its route
    /// (which ends at the base) until the link is back, instead of asking again every step.
    return_refused: bool,
    /// Breaches that ended in a hold this flight.
    breaches: u8,
    /// Whether the reference altitude is overridden by the fallback layer.
    layer_override: bool,
    link_lost: bool,
    /// The innovation gate of the position fixes.
    gate: FixGate,
    /// The launch was due but waited for a trusted fix.
    launch_held: bool,
    /// Mission time the route started (PreFlight → Follow).
    started_at: Option<f32>,
    /// The current estimate (input, or dead-reckoned through a link gap).
    est: (Vec3, Vec3),
    /// The last velocity setpoint sent.
    u_last: Vec3,
    /// The onboard wind estimate, fed forward by the tracker.
    wind: WindObserver,
    last_t: f32,
    /// The mission clock guard.
    clock: ClockGuard,
    lost: u16,
}

impl Autopilot {
    /// An autopilot for an already decoded and validated mission, in [`FlightState::PreFlight`].
    /// A mission whose launch direction is [`LaunchDirection::Reversed`] is reversed here.
    pub fn new(mission: Mission) -> Self {
        let mut a = Self::empty();
        a.tracker = Tracker::new(&mission.profile, true);
        a.mission = mission;
        a.reset();
        a
    }

    /// An autopilot with no mission (all zero, `const`: a firmware can keep it in a `static`
    /// in `.bss` and call [`Self::reload`] with the flash blob, so the ~160 KiB of core state is
    /// never built on the stack). Until a blob is loaded it stays in `PreFlight` with an empty
    /// route and commands zero velocity.
    pub const fn empty() -> Self {
        Self {
            mission: Mission::empty(),
            state: FlightState::PreFlight,
            reject: Rejection::Accepted,
            reference: Reference::new(),
            tracker: Tracker {
                kp: 0.0,
                kd: 0.0,
                feed_forward: false,
                limit: 0.0,
                min_speed: 0.0,
            },
            margin: MarginMonitor::new(),
            planner: RoutePlanner::new(),
            events: EventLog::new(),
            time_offset: 0.0,
            hold: None,
            hold_angle: 0.0,
            hold_dir: 1.0,
            hold_leg: ZERO2,
            resume_pending: false,
            fallback: FallbackCause::Off,
            clear_since: None,
            z_cmd: 0.0,
            breach_handled: false,
            breach_since: None,
            breach_hold: false,
            fly_on_since: None,
            return_refused: false,
            inside_since: None,
            breaches: 0,
            layer_override: false,
            link_lost: false,
            gate: FixGate::new(),
            launch_held: false,
            started_at: None,
            est: (ZERO3, ZERO3),
            u_last: ZERO3,
            wind: WindObserver::new(),
            last_t: 0.0,
            clock: ClockGuard::new(),
            lost: 0,
        }
    }

    /// Pre-flight check of the blob: decode and validate it. A rejected blob gives an autopilot
    /// in [`FlightState::Rejected`] that commands zero velocity and reports why
    /// ([`Self::rejection`]).
    pub fn from_blob(blob: &[u8]) -> Self {
        let mut a = Self::empty();
        a.reload(blob);
        a
    }

    /// Pre-flight check of a new blob into this autopilot, in place (no second mission on the
    /// stack): on success the state is [`FlightState::PreFlight`], else [`FlightState::Rejected`].
    pub fn reload(&mut self, blob: &[u8]) {
        match mission::decode_into(blob, &mut self.mission) {
            Ok(()) => {
                self.tracker = Tracker::new(&self.mission.profile, true);
                self.reset();
            }
            Err(e) => {
                self.mission.route.clear();
                self.state = FlightState::Rejected;
                self.reject = Rejection::Rejected(e);
                self.events.push(
                    0.0,
                    EventKind::State {
                        from: FlightState::PreFlight,
                        to: FlightState::Rejected,
                    },
                );
            }
        }
    }

    fn reset(&mut self) {
        self.state = FlightState::PreFlight;
        self.reject = Rejection::Accepted;
        self.reference = Reference::new();
        self.margin = MarginMonitor::new();
        self.planner.build(&self.mission.roadmap);
        self.time_offset = 0.0;
        self.hold = None;
        self.resume_pending = false;
        self.fallback = FallbackCause::Off;
        self.clear_since = None;
        self.z_cmd = f32::NAN;
        self.breach_handled = false;
        self.breach_since = None;
        self.breach_hold = false;
        self.fly_on_since = None;
        self.inside_since = None;
        self.return_refused = false;
        self.breaches = 0;
        self.layer_override = false;
        self.link_lost = false;
        self.started_at = None;
        self.u_last = ZERO3;
        self.wind = WindObserver::new();
        self.lost = 0;
        if self.mission.launch == LaunchDirection::Reversed {
            replan::reverse(&mut self.mission.route);
        }
        let (launch, half_width) = self
            .mission
            .route
            .first()
            .map_or((ZERO3, 0.0), |w| (w.pos, w.half_width));
        self.gate = FixGate::at(launch, half_width);
        self.launch_held = false;
        self.clock = ClockGuard::new();
        self.last_t = 0.0;
        self.est = (launch, ZERO3);
    }

    /// The current state.
    pub fn state(&self) -> FlightState {
        self.state
    }

    /// Why the blob was rejected, if it was.
    pub fn rejection(&self) -> Option<DecodeError> {
        match self.reject {
            Rejection::Accepted => None,
            Rejection::Rejected(e) => Some(e),
        }
    }

    /// The mission being flown (its route is the active one: reversed, contingency or return).
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// The event log (latest [`crate::config::MAX_EVENTS`] events).
    pub fn events(&self) -> impl Iterator<Item = &Event> {
        self.events.iter()
    }

    /// Removes and returns the oldest logged event (for the firmware's STATUSTEXT).
    pub fn pop_event(&mut self) -> Option<Event> {
        self.events.pop()
    }

    /// The onboard wind estimate, m/s (horizontal).
    pub fn wind_estimate(&self) -> Vec3 {
        self.wind.wind()
    }

    /// Bitmask of vehicles reported lost.
    pub fn lost_vehicles(&self) -> u16 {
        self.lost
    }

    /// The route planner (statistics of the last return-to-base search).
    pub fn route_planner(&self) -> &RoutePlanner {
        &self.planner
    }

    fn set_state(&mut self, t: f32, to: FlightState) {
        if self.state != to {
            let from = self.state;
            self.state = to;
            self.events.push(t, EventKind::State { from, to });
            info!("state change");
        }
    }

    fn layer_altitude(&self, index: u8) -> Option<f32> {
        self.mission.layers.layers.get(usize::from(index)).copied()
    }

    /// One control period.
    pub fn step(&mut self, input: &StepInput<'_>) -> StepOutput {
        let mut alarms = Alarms::default();
        if self.state == FlightState::Rejected {
            alarms.blob_rejected = true;
            return self.idle_output(alarms);
        }
        // 0. Mission clock: a refused time is replaced by the core's own count of periods.
        let t = self.clock(input.t);
        alarms.clock_refused = t != input.t;
        let input = &StepInput { t, ..*input };

        // 1. Position estimate and link monitor (dead-reckon through short gaps).
        let (pos, vel) = self.estimate(input);
        alarms.lost_link = self.link_lost;
        alarms.fix_rejected = input.fresh && self.gate.rejecting;
        // The wind estimate learns from accepted fixes in flight only.
        if input.fresh && !self.gate.rejecting && self.state != FlightState::PreFlight {
            let profile = self.mission.profile;
            self.wind.update(&self.u_last, &vel, &profile);
        }

        // 2. Commands.
        if let Some(c) = input.command {
            self.command(c, input, &pos, &vel, &mut alarms);
        }

        // A pending resume leaves the hold once the vehicle faces along the leg again.
        self.try_resume(t);

        // 3. Link-loss failsafe.
        if self.link_lost && self.is_flying_route() && !self.return_refused {
            let action = self.mission.failsafe.on_lost_link;
            self.failsafe(action, t, &pos, FallbackCause::Breach);
        }

        // 4. Reference.
        let mut r = self.reference_point(t);
        if self.state == FlightState::PreFlight && r.phase != Phase::Before {
            // A launch held for a trusted fix starts the route late, re-timed from the moment
            // of the launch. While held the reference stays at the first waypoint; the route
            // clock is not moved until the launch, so the held launch follows the mission
            // clock whatever it does.
            let t0 = self.mission.route.first().map_or(0.0, |w| w.t);
            let ready = self.fix_ready(t);
            if self.launch_held || !ready {
                let keep = self.time_offset;
                self.time_offset = t - t0;
                r = self.reference_point(t);
                if !ready {
                    self.time_offset = keep;
                }
            }
            if ready {
                self.launch_held = false;
                self.started_at = Some(t);
                self.set_state(t, FlightState::Follow);
            } else {
                self.launch_held = true;
                alarms.launch_held = true;
            }
        }
        let leg = self.leg_index(r.phase);

        // 5. Margin monitor on the active leg.
        let (cross_track, half_width) = self.leg_geometry(usize::from(leg), &pos);
        let before = self.margin.level();
        let reading = self.margin.update(
            cross_track,
            self.mission.budget.e_pos,
            half_width,
            &self.mission.failsafe,
        );
        if reading.level != before && self.state != FlightState::PreFlight {
            self.events.push(
                t,
                EventKind::Margin {
                    level: reading.level,
                    usage: reading.usage,
                },
            );
        }
        if self.state == FlightState::PreFlight {
            self.margin = MarginMonitor::new();
        }
        alarms.margin = if self.state == FlightState::PreFlight {
            MarginLevel::Normal
        } else {
            reading.level
        };
        // The breach alarm is raised at once; the failsafe acts only on a breach that lasts
        // BREACH_PERSIST_S, so a spike of the position estimate (a few GPS samples) does not
        // end a mission.
        if alarms.margin == MarginLevel::Breach {
            self.breach_since.get_or_insert(t);
        } else {
            self.breach_since = None;
        }
        let persisted = self
            .breach_since
            .is_some_and(|t0| t - t0 >= BREACH_PERSIST_S - 1e-4);
        if persisted && !self.breach_handled && self.is_flying_route() {
            self.breach_handled = true;
            self.breaches = self.breaches.saturating_add(1);
            let action = if self.breaches > BREACH_MAX_RESUMES {
                self.events.push(
                    t,
                    EventKind::BreachLimit {
                        breaches: self.breaches,
                    },
                );
                FailsafeAction::ReturnToBase
            } else {
                self.mission.failsafe.on_breach
            };
            if action != FailsafeAction::HoldOnCentreline || !self.fly_on_if_hold_misfits(t) {
                self.failsafe(action, t, &pos, FallbackCause::Breach);
            }
            self.breach_hold = self.state == FlightState::Hold;
            self.inside_since = None;
            r = self.reference_point(t);
        } else if self.breach_hold {
            self.end_breach_hold(t, &pos, reading.level);
            r = self.reference_point(t);
        } else if self.fly_on_since.is_some() {
            self.end_breach_fly_on(t, &pos, reading.level);
            r = self.reference_point(t);
        }

        // 6. Separation: predicted at the nominal altitude of the route.
        let nominal = Vec3::new(pos.x, pos.y, r.pos.z);
        let approach = separation::predict(
            &self.mission,
            input.neighbours,
            self.lost,
            &nominal,
            &vel,
            t,
        );
        alarms.neighbour_rejected = input
            .neighbours
            .iter()
            .any(|n| !separation::report_valid(&self.mission, n, t));
        let predicted_separation = approach.map_or(f32::INFINITY, |a| a.distance);
        let conflict = predicted_separation < self.mission.failsafe.separation;
        alarms.conflict = conflict;
        // Clearing needs 1.5 × the separation (hysteresis: a conflict found at the edge of the
        // horizon must not flicker away when the layer change slows the closing speed).
        let clear = predicted_separation >= CLEAR_FACTOR * self.mission.failsafe.separation;
        self.separation_logic(t, conflict, clear, approach);

        // 7. Altitude layer and completion.
        let r = self.apply_altitude(r, t);
        if matches!(
            self.state,
            FlightState::Follow | FlightState::Fallback | FlightState::Return
        ) && r.phase == Phase::After
        {
            let radius = ARRIVAL_RADIUS.max(self.mission.budget.e_pos);
            if (pos - r.pos).norm() <= radius {
                self.set_state(t, FlightState::Done);
            }
        }

        // 8. Tracker.
        let velocity_setpoint = match self.state {
            FlightState::PreFlight | FlightState::Rejected => ZERO3,
            _ => self
                .tracker
                .command_in_wind(&r.pos, &r.vel, &pos, &vel, &self.wind.wind()),
        };
        self.u_last = velocity_setpoint;
        StepOutput {
            velocity_setpoint,
            reference: r.pos,
            reference_velocity: r.vel,
            state: self.state,
            alarms,
            cross_track,
            leg,
            usage: reading.usage,
            predicted_separation,
        }
    }

    fn idle_output(&self, alarms: Alarms) -> StepOutput {
        StepOutput {
            velocity_setpoint: ZERO3,
            reference: self.est.0,
            reference_velocity: ZERO3,
            state: self.state,
            alarms,
            cross_track: 0.0,
            leg: 0,
            usage: 0.0,
            predicted_separation: f32::INFINITY,
        }
    }

    /// Whether the vehicle is on its route (where failsafes apply) rather than already in one.
    fn is_flying_route(&self) -> bool {
        matches!(self.state, FlightState::Follow | FlightState::Fallback)
    }

    /// The reference at mission time `t`, honouring holds and the hold time offset.
    fn reference_point(&mut self, t: f32) -> RefPoint {
        if let (FlightState::Hold, Some((p, since))) = (self.state, self.hold) {
            let phase = self
                .reference
                .at(&self.mission.route, self.hold_route_time())
                .phase;
            let (pos, vel) = hold::hold_pattern(
                &self.mission.profile,
                &p,
                &self.est.0,
                (self.hold_angle, self.hold_dir),
                t - since,
            );
            return RefPoint {
                pos,
                vel,
                phase: if phase == Phase::After {
                    Phase::OnLeg(self.leg_index(phase))
                } else {
                    phase
                },
            };
        }
        self.reference.at(&self.mission.route, t - self.time_offset)
    }

    fn hold_route_time(&self) -> f32 {
        self.hold.map_or(0.0, |(_, since)| since - self.time_offset)
    }

    /// Replaces the reference altitude by the commanded layer, slewing at [`LAYER_RATE`].
    fn apply_altitude(&mut self, mut r: RefPoint, _t: f32) -> RefPoint {
        // The fallback layer holds while the cause lasts, including after arrival.
        let overriding = self.fallback != FallbackCause::Off
            && !matches!(self.state, FlightState::Follow | FlightState::Return);
        let target = if overriding {
            self.layer_altitude(self.mission.layers.fallback)
                .unwrap_or(r.pos.z)
        } else {
            r.pos.z
        };
        if !self.z_cmd.is_finite() {
            self.z_cmd = r.pos.z;
        }
        let dz_max = LAYER_RATE * self.mission.profile.period;
        let dz = target - self.z_cmd;
        let before = self.z_cmd;
        if dz.abs() <= dz_max && !overriding {
            // On the route's own altitude profile: pass it through with its velocity.
            self.z_cmd = target;
        } else {
            self.z_cmd += clampf(dz, -dz_max, dz_max);
            r.vel.z = (self.z_cmd - before) / self.mission.profile.period;
        }
        if overriding != self.layer_override {
            // Logged when the target layer changes (fallback on or off), not on arrival.
            self.layer_override = overriding;
            self.events
                .push(self.last_t, EventKind::Layer { altitude: target });
        }
        r.pos.z = self.z_cmd;
        r
    }

    fn leg_index(&self, phase: Phase) -> u16 {
        match phase {
            Phase::OnLeg(i) => i,
            Phase::Before => 0,
            Phase::After => {
                u16::try_from(self.mission.route.len().saturating_sub(2)).unwrap_or(u16::MAX)
            }
        }
    }

    /// Horizontal distance of `x` from the centreline of leg `i`, and the leg's half-width.
    /// Cross-track is measured horizontally: a layer change is not a corridor excursion.
    fn one_leg(&self, i: usize, x: &Vec3) -> Option<(f32, f32)> {
        let route = &self.mission.route;
        let a = route.get(i)?;
        let b = route.get(i + 1)?;
        Some((
            geometry::segment_distance(&flat(x), &flat(&a.pos), &flat(&b.pos)),
            a.half_width,
        ))
    }

    /// The corridor the vehicle is in around leg `i`: the corridors of consecutive legs overlap
    /// at their shared waypoint, so the position is judged against whichever of the previous,
    /// current and next leg leaves it the most room (a turn that swings wide past a waypoint is
    /// still inside the next leg's corridor). Returns (cross-track, half-width) of that leg.
    fn leg_geometry(&self, i: usize, x: &Vec3) -> (f32, f32) {
        let sigma = self.mission.budget.e_pos;
        let room = |(xte, hw): (f32, f32)| hw - sigma - xte;
        let mut best: Option<(f32, f32)> = None;
        for j in [i.checked_sub(1), Some(i), Some(i + 1)]
            .into_iter()
            .flatten()
        {
            if let Some(c) = self.one_leg(j, x)
                && best.is_none_or(|b| room(c) > room(b))
            {
                best = Some(c);
            }
        }
        match (best, self.mission.route.get(i)) {
            (Some(b), _) => b,
            (None, Some(a)) => ((flat(x) - flat(&a.pos)).norm(), a.half_width),
            (None, None) => (0.0, f32::INFINITY),
        }
    }
}
