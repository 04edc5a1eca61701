//! The onboard step function and state machine.
//!
//! Plain inputs ([`StepInput`]: time, position/velocity estimate, optional command, neighbour
//! reports, the blob bytes) and plain outputs ([`StepOutput`]: velocity setpoint, reference,
//! state, alarms). The same code runs in the firmware, the simulator and unit tests.

use crate::events::{Event, EventKind, EventLog};
use crate::margin::MarginMonitor;
use crate::mission::{self, DecodeError, FailsafeAction, LaunchDirection, Mission, Waypoint};
use crate::reference::{Phase, RefPoint, Reference};
use crate::replan;
use crate::route::RoutePlanner;
use crate::separation;
use crate::tracker::Tracker;
use crate::vec3;

/// The state of the onboard state machine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum FlightState {
    /// Blob accepted; waiting for the route's start time.
    #[default]
    PreFlight,
    /// The blob failed its pre-flight check: the vehicle must not fly (zero setpoint).
    Rejected,
    /// Following the timed route.
    Follow,
    /// Holding on the current leg's centreline (reference frozen).
    Hold,
    /// Following the route at the fallback altitude layer.
    Fallback,
    /// Flying the roadmap back to the base node.
    Return,
    /// Route (or return) completed.
    Done,
}

/// Graded margin alarm level.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum MarginLevel {
    /// Within the caution threshold.
    #[default]
    Normal,
    /// Above the caution fraction of the corridor.
    Caution,
    /// Above the warning fraction.
    Warning,
    /// Cross-track error plus uncertainty reached the corridor half-width.
    Breach,
}

/// Alarms raised in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Alarms {
    /// Margin monitor level.
    pub margin: MarginLevel,
    /// The blob was rejected at pre-flight.
    pub blob_rejected: bool,
    /// No position update for longer than the lost-link timeout.
    pub lost_link: bool,
    /// A neighbour is predicted to come closer than the separation distance.
    pub conflict: bool,
    /// A command or contingency could not be carried out.
    pub command_failed: bool,
}

/// A command from the ground or the fleet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Command {
    /// Reverse the launch direction (accepted before the route starts).
    ReverseLaunch,
    /// Vehicle `k` is lost: switch to the contingency schedule for its loss.
    VehicleLost(u8),
    /// Hold on the current leg's centreline.
    Hold,
    /// Resume the route after a hold (re-timed from now).
    Resume,
    /// Return to base along the roadmap.
    ReturnToBase,
}

/// A neighbour's reported state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct NeighbourReport {
    /// Neighbour vehicle id.
    pub vehicle: u8,
    /// Position, local ENU metres.
    pub pos: [f32; 3],
    /// Velocity, m/s.
    pub vel: [f32; 3],
    /// Mission time of the report, s.
    pub t: f32,
}

/// Inputs of one control step.
#[derive(Clone, Copy, Debug)]
pub struct StepInput<'a> {
    /// Mission time, s.
    pub t: f32,
    /// Position estimate, local ENU metres.
    pub position: [f32; 3],
    /// Velocity estimate, m/s.
    pub velocity: [f32; 3],
    /// Whether `position`/`velocity` are a fresh update this step (false = link silent).
    pub fresh: bool,
    /// A command received this step.
    pub command: Option<Command>,
    /// Latest neighbour reports.
    pub neighbours: &'a [NeighbourReport],
    /// The blob bytes (for on-demand sections such as contingencies); may be empty.
    pub blob: &'a [u8],
}

impl<'a> StepInput<'a> {
    /// A fresh position/velocity update with no command, neighbours or blob.
    pub fn new(t: f32, position: [f32; 3], velocity: [f32; 3]) -> Self {
        Self {
            t,
            position,
            velocity,
            fresh: true,
            command: None,
            neighbours: &[],
            blob: &[],
        }
    }
}

/// Outputs of one control step.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepOutput {
    /// Velocity setpoint for the vehicle's autopilot, ENU m/s.
    pub velocity_setpoint: [f32; 3],
    /// Reference point position.
    pub reference: [f32; 3],
    /// Reference point velocity.
    pub reference_velocity: [f32; 3],
    /// State after this step.
    pub state: FlightState,
    /// Alarms.
    pub alarms: Alarms,
    /// Cross-track error from the current leg's centreline, m.
    pub cross_track: f32,
    /// Index of the current leg (0 before the route).
    pub leg: u16,
    /// Corridor usage of the margin monitor (≥ 1 = breach).
    pub usage: f32,
    /// Closest predicted approach to a neighbour within the horizon, m (∞ if none).
    pub predicted_separation: f32,
}

/// Why the vehicle flies at the fallback layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FallbackCause {
    Conflict,
    Breach,
}

/// The hold pattern around `centre`, `dt` seconds into the hold: a hover-capable vehicle holds
/// the point; a fixed-wing, which cannot fly slower than vmin, circles it anticlockwise at vmin
/// on the tightest comfortable circle, radius `1.25·vmin²/amax` (80 % of amax), entered at the
/// angle `a0` where the circle's direction matches the vehicle's heading. The circle is centred
/// on the centreline, so the corridor it needs is that radius plus the tracking error.
fn hold_pattern(
    p: &crate::mission::VehicleProfile,
    centre: &[f32; 3],
    a0: f32,
    dt: f32,
) -> ([f32; 3], [f32; 3]) {
    if p.hover || p.vmin <= 0.0 || p.amax <= 0.0 {
        return (*centre, [0.0; 3]);
    }
    let r = 1.25 * p.vmin * p.vmin / p.amax;
    let w = p.vmin / r;
    let a = a0 + w * dt.max(0.0);
    let (s, c) = (libm::sinf(a), libm::cosf(a));
    (
        [centre[0] + r * c, centre[1] + r * s, centre[2]],
        [-r * w * s, r * w * c, 0.0],
    )
}

/// Vertical climb/descent rate used for layer changes, m/s.
pub const LAYER_RATE: f32 = 2.0;
/// Distance to the final waypoint within which a route counts as completed, m (at least).
pub const ARRIVAL_RADIUS: f32 = 2.0;

/// The onboard autopilot: owns the decoded mission and all core state (fixed size).
#[derive(Clone, Debug)]
pub struct Autopilot {
    mission: Mission,
    state: FlightState,
    reject: Option<DecodeError>,
    reference: Reference,
    tracker: Tracker,
    margin: MarginMonitor,
    planner: RoutePlanner,
    events: EventLog,
    /// Route time = mission time − offset (grows by the length of each hold).
    time_offset: f32,
    /// While holding: the hold point and the mission time the hold began.
    hold: Option<([f32; 3], f32)>,
    /// Entry angle of the fixed-wing hold circle.
    hold_angle: f32,
    /// A `Resume` was commanded and waits for the hold circle to face along the leg.
    resume_pending: bool,
    fallback: Option<FallbackCause>,
    /// Mission time since which no conflict has been predicted (while in conflict fallback).
    clear_since: Option<f32>,
    /// Commanded altitude (slews between layers at [`LAYER_RATE`]); NaN until first used.
    z_cmd: f32,
    breach_handled: bool,
    /// Whether the reference altitude is overridden by the fallback layer.
    layer_override: bool,
    link_lost: bool,
    /// Mission time of the last fresh position update.
    last_fix: Option<f32>,
    /// Mission time the route started (PreFlight → Follow).
    started_at: Option<f32>,
    /// The current estimate (input, or dead-reckoned through a link gap).
    est: ([f32; 3], [f32; 3]),
    /// The last velocity setpoint sent.
    u_last: [f32; 3],
    last_t: f32,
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
            reject: None,
            reference: Reference::new(),
            tracker: Tracker {
                kp: 0.0,
                kd: 0.0,
                feed_forward: false,
                limit: 0.0,
            },
            margin: MarginMonitor::new(),
            planner: RoutePlanner::new(),
            events: EventLog::new(),
            time_offset: 0.0,
            hold: None,
            hold_angle: 0.0,
            resume_pending: false,
            fallback: None,
            clear_since: None,
            z_cmd: 0.0,
            breach_handled: false,
            layer_override: false,
            link_lost: false,
            last_fix: None,
            started_at: None,
            est: ([0.0; 3], [0.0; 3]),
            u_last: [0.0; 3],
            last_t: 0.0,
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
                self.reject = Some(e);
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
        self.reject = None;
        self.reference = Reference::new();
        self.margin = MarginMonitor::new();
        self.planner.build(&self.mission.roadmap);
        self.time_offset = 0.0;
        self.hold = None;
        self.resume_pending = false;
        self.fallback = None;
        self.clear_since = None;
        self.z_cmd = f32::NAN;
        self.breach_handled = false;
        self.layer_override = false;
        self.link_lost = false;
        self.last_fix = None;
        self.started_at = None;
        self.u_last = [0.0; 3];
        self.lost = 0;
        if self.mission.launch == LaunchDirection::Reversed {
            replan::reverse(&mut self.mission.route);
        }
    }

    /// The current state.
    pub fn state(&self) -> FlightState {
        self.state
    }

    /// Why the blob was rejected, if it was.
    pub fn rejection(&self) -> Option<DecodeError> {
        self.reject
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
        let t = input.t;
        let mut alarms = Alarms::default();
        if self.state == FlightState::Rejected || !t.is_finite() {
            alarms.blob_rejected = self.state == FlightState::Rejected;
            return self.idle_output(input, alarms);
        }

        // 1. Position estimate and link monitor (dead-reckon through short gaps).
        let (pos, vel) = self.estimate(input);
        alarms.lost_link = self.link_lost;

        // 2. Commands.
        if let Some(c) = input.command {
            self.command(c, input, &pos, &vel, &mut alarms);
        }

        // A pending resume leaves the hold once the vehicle faces along the leg again.
        self.try_resume(t);

        // 3. Link-loss failsafe.
        if self.link_lost && self.is_flying_route() {
            let action = self.mission.failsafe.on_lost_link;
            self.failsafe(action, t, &pos, FallbackCause::Breach);
        }

        // 4. Reference.
        let mut r = self.reference_point(t);
        if self.state == FlightState::PreFlight && r.phase != Phase::Before {
            self.started_at = Some(t);
            self.set_state(t, FlightState::Follow);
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
        if alarms.margin == MarginLevel::Breach && !self.breach_handled && self.is_flying_route() {
            self.breach_handled = true;
            let action = self.mission.failsafe.on_breach;
            self.failsafe(action, t, &pos, FallbackCause::Breach);
            r = self.reference_point(t);
        }

        // 6. Separation: predicted at the nominal altitude of the route.
        let nominal = [pos[0], pos[1], r.pos[2]];
        let approach = separation::predict(
            &self.mission,
            input.neighbours,
            self.lost,
            &nominal,
            &vel,
            t,
        );
        let predicted_separation = approach.map_or(f32::INFINITY, |a| a.distance);
        let conflict = predicted_separation < self.mission.failsafe.separation;
        alarms.conflict = conflict;
        self.separation_logic(t, conflict, approach);

        // 7. Altitude layer and completion.
        let r = self.apply_altitude(r, t);
        if matches!(
            self.state,
            FlightState::Follow | FlightState::Fallback | FlightState::Return
        ) && r.phase == Phase::After
        {
            let radius = ARRIVAL_RADIUS.max(self.mission.budget.e_pos);
            if vec3::dist(&pos, &r.pos) <= radius {
                self.set_state(t, FlightState::Done);
            }
        }

        // 8. Tracker.
        let velocity_setpoint = match self.state {
            FlightState::PreFlight | FlightState::Rejected => [0.0; 3],
            _ => self.tracker.command(&r.pos, &r.vel, &pos, &vel),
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

    fn idle_output(&self, input: &StepInput<'_>, alarms: Alarms) -> StepOutput {
        StepOutput {
            velocity_setpoint: [0.0; 3],
            reference: input.position,
            reference_velocity: [0.0; 3],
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

    /// The position estimate: the input when fresh; otherwise dead reckoning with the vehicle
    /// line of Eq. (4) driven by our own last setpoint (the vehicle's autopilot keeps following
    /// it), from the last estimate.
    fn estimate(&mut self, input: &StepInput<'_>) -> ([f32; 3], [f32; 3]) {
        let t = input.t;
        let dt = (t - self.last_t).clamp(0.0, 1.0);
        self.last_t = t;
        let valid = input
            .position
            .iter()
            .chain(input.velocity.iter())
            .all(|x| x.is_finite());
        if input.fresh && valid {
            if self.link_lost {
                self.link_lost = false;
                self.events.push(t, EventKind::LinkRestored);
            }
            self.last_fix = Some(t);
            self.est = (input.position, input.velocity);
            return self.est;
        }
        let since = self.last_fix.unwrap_or(self.started_at.unwrap_or(t));
        if !self.link_lost
            && self.state != FlightState::PreFlight
            && t - since > self.mission.failsafe.lost_link_timeout
        {
            self.link_lost = true;
            self.events.push(t, EventKind::LinkLost);
            warn!("link lost");
        }
        if self.last_fix.is_none() {
            return (input.position, [0.0; 3]);
        }
        let (p, v) = self.est;
        let tau_v = self.mission.profile.tau_v.max(1e-3);
        let dv = vec3::scale(&vec3::sub(&self.u_last, &v), dt / tau_v);
        self.est = (vec3::add(&p, &vec3::scale(&v, dt)), vec3::add(&v, &dv));
        self.est
    }

    fn command(
        &mut self,
        c: Command,
        input: &StepInput<'_>,
        pos: &[f32; 3],
        _vel: &[f32; 3],
        alarms: &mut Alarms,
    ) {
        let t = input.t;
        let ok = match c {
            Command::ReverseLaunch => {
                if self.state == FlightState::PreFlight {
                    replan::reverse(&mut self.mission.route);
                    self.reference = Reference::new();
                    self.events.push(t, EventKind::LaunchReversed);
                    true
                } else {
                    false
                }
            }
            Command::VehicleLost(k) => self.contingency(k, input, pos),
            Command::Hold => {
                if self.is_flying_route() {
                    self.failsafe(
                        FailsafeAction::HoldOnCentreline,
                        t,
                        pos,
                        FallbackCause::Breach,
                    );
                    true
                } else {
                    false
                }
            }
            Command::Resume => {
                if self.state == FlightState::Hold && self.hold.is_some() {
                    self.resume_pending = true;
                    true
                } else {
                    false
                }
            }
            Command::ReturnToBase => {
                if matches!(
                    self.state,
                    FlightState::Follow | FlightState::Fallback | FlightState::Hold
                ) {
                    self.failsafe(FailsafeAction::ReturnToBase, t, pos, FallbackCause::Breach);
                    true
                } else {
                    false
                }
            }
        };
        if !ok {
            alarms.command_failed = true;
            self.events.push(t, EventKind::CommandRejected);
        }
    }

    fn contingency(&mut self, k: u8, input: &StepInput<'_>, pos: &[f32; 3]) -> bool {
        let t = input.t;
        if k >= 16 || k == self.mission.vehicle_id {
            return false;
        }
        self.lost |= 1u16 << k;
        if !matches!(
            self.state,
            FlightState::PreFlight
                | FlightState::Follow
                | FlightState::Fallback
                | FlightState::Hold
        ) {
            return false;
        }
        let index = self.mission.contingencies;
        let covered = index.covered & (1u16 << k) != 0;
        if !covered {
            self.events
                .push(t, EventKind::ContingencyMissing { lost: k });
            return false;
        }
        // Keep what the transit needs before the route buffer is overwritten.
        let dep = self.departure(t, pos);
        let loaded = mission::contingency_at(input.blob, &index, k, &mut self.mission.route);
        let ok = matches!(loaded, Ok(true))
            && replan::rotate_to_nearest(&mut self.mission.route, &dep.ahead.pos).is_ok()
            && replan::prefix_transit(&mut self.mission, &mut self.planner, &dep, t).is_ok();
        if !ok {
            // The route buffer may be partly overwritten: the only safe route left is home.
            self.events
                .push(t, EventKind::ContingencyMissing { lost: k });
            self.mission.route.clear();
            self.return_home(t, pos, None);
            return false;
        }
        let n = u16::try_from(self.mission.route.len()).unwrap_or(u16::MAX);
        self.events.push(
            t,
            EventKind::Contingency {
                lost: k,
                waypoints: n,
            },
        );
        self.reference = Reference::new();
        self.time_offset = 0.0;
        self.hold = None;
        if self.state != FlightState::PreFlight {
            self.set_state(t, FlightState::Follow);
        }
        true
    }

    /// Leaves a hold after a `Resume` command: at once for a hover-capable vehicle; for a
    /// fixed-wing when its hold circle next passes the entry angle, where it flies along the leg
    /// (resuming mid-circle would point it the wrong way). The route is re-timed by the length
    /// of the hold.
    fn try_resume(&mut self, t: f32) {
        let (FlightState::Hold, true, Some((_, since))) =
            (self.state, self.resume_pending, self.hold)
        else {
            return;
        };
        let p = &self.mission.profile;
        let aligned = if p.hover || p.vmin <= 0.0 || p.amax <= 0.0 {
            true
        } else {
            let r = 1.25 * p.vmin * p.vmin / p.amax;
            let lap = core::f32::consts::TAU * r / p.vmin;
            let into = libm::fmodf((t - since).max(0.0), lap);
            into < p.period * 1.5
        };
        if aligned {
            self.resume_pending = false;
            self.time_offset += t - since;
            self.hold = None;
            self.breach_handled = false;
            self.set_state(t, FlightState::Follow);
        }
    }

    /// Where the vehicle leaves its route now (for a transit or the return).
    fn departure(&mut self, t: f32, pos: &[f32; 3]) -> replan::Departure {
        let phase = self.reference_point(t).phase;
        let leg = usize::from(self.leg_index(phase));
        let route = &self.mission.route;
        let (ahead, half_width, heading) = match (route.get(leg), route.get(leg + 1)) {
            (Some(a), Some(b)) => (*b, a.half_width, [b.pos[0] - a.pos[0], b.pos[1] - a.pos[1]]),
            (Some(a), None) => (*a, a.half_width, [0.0; 2]),
            _ => (
                Waypoint {
                    pos: *pos,
                    t,
                    speed: 0.0,
                    half_width: self.mission.budget.et1,
                },
                self.mission.budget.et1,
                [0.0; 2],
            ),
        };
        let z = if self.z_cmd.is_finite() {
            self.z_cmd
        } else {
            pos[2]
        };
        replan::Departure {
            pos: *pos,
            ahead,
            heading,
            half_width,
            z: vec3::clampf(
                z,
                self.mission.profile.alt_min,
                self.mission.profile.alt_max,
            ),
        }
    }

    /// Carries out a failsafe action.
    fn failsafe(&mut self, action: FailsafeAction, t: f32, pos: &[f32; 3], cause: FallbackCause) {
        match action {
            FailsafeAction::HoldOnCentreline => {
                if self.state == FlightState::Hold {
                    return;
                }
                let r = self.reference_point(t);
                let leg = usize::from(self.leg_index(r.phase));
                let route = &self.mission.route;
                let point = match (route.get(leg), route.get(leg + 1)) {
                    (Some(a), Some(b)) => crate::geometry::closest_on_segment(pos, &a.pos, &b.pos),
                    _ => r.pos,
                };
                let heading = match (route.get(leg), route.get(leg + 1)) {
                    (Some(a), Some(b)) => [b.pos[0] - a.pos[0], b.pos[1] - a.pos[1]],
                    _ => [0.0, 1.0],
                };
                // Anticlockwise circle: direction (−sin a, cos a) equals the heading at a0.
                self.hold_angle = libm::atan2f(-heading[0], heading[1]);
                self.hold = Some((point, t));
                self.resume_pending = false;
                self.set_state(t, FlightState::Hold);
            }
            FailsafeAction::ClimbToFallback => {
                self.fallback = Some(cause);
                self.clear_since = None;
                self.set_state(t, FlightState::Fallback);
            }
            FailsafeAction::ReturnToBase => {
                let r = self.reference_point(t);
                let leg = usize::from(self.leg_index(r.phase));
                self.return_home(t, pos, Some(leg));
            }
        }
    }

    /// Plans and enters the return to base; holds where it is if no route exists.
    fn return_home(&mut self, t: f32, pos: &[f32; 3], leg: Option<usize>) {
        let route = &self.mission.route;
        let (ahead, hw, heading) = match leg.and_then(|i| Some((route.get(i)?, route.get(i + 1)?)))
        {
            Some((a, b)) => (*b, a.half_width, [b.pos[0] - a.pos[0], b.pos[1] - a.pos[1]]),
            None => (
                Waypoint {
                    pos: *pos,
                    t,
                    speed: 0.0,
                    half_width: self.mission.budget.et1,
                },
                self.mission.budget.et1,
                [0.0; 2],
            ),
        };
        let z = if self.z_cmd.is_finite() {
            self.z_cmd
        } else {
            pos[2]
        };
        let z = vec3::clampf(
            z,
            self.mission.profile.alt_min,
            self.mission.profile.alt_max,
        );
        // Work on a copy of the route header so a failure can fall back to holding.
        let saved_first = self.mission.route.first().copied();
        match replan::return_to_base(
            &mut self.mission,
            &mut self.planner,
            pos,
            &ahead,
            hw,
            heading,
            z,
            t,
        ) {
            Ok((nodes, length)) => {
                self.events
                    .push(t, EventKind::ReturnPlanned { nodes, length });
                self.reference = Reference::new();
                self.time_offset = 0.0;
                self.hold = None;
                self.fallback = None;
                self.set_state(t, FlightState::Return);
            }
            Err(_) => {
                self.events.push(t, EventKind::ReturnFailed);
                // return_to_base only rewrites the route after a path was found, so on error the
                // route is intact, unless the path did not fit; then hold where we are.
                if self.mission.route.len() < 2 {
                    self.mission.route.clear();
                    let w = Waypoint {
                        pos: [pos[0], pos[1], z],
                        t,
                        speed: 0.0,
                        half_width: saved_first.map_or(self.mission.budget.et1, |w| w.half_width),
                    };
                    let _ = self.mission.route.push(w);
                    let _ = self.mission.route.push(Waypoint { t: t + 1.0, ..w });
                }
                self.hold = Some(([pos[0], pos[1], z], t));
                self.resume_pending = false;
                self.hold_angle = 0.0;
                self.set_state(t, FlightState::Hold);
            }
        }
    }

    fn separation_logic(&mut self, t: f32, conflict: bool, approach: Option<separation::Approach>) {
        match (self.state, self.fallback) {
            (FlightState::Follow, _) if conflict => {
                if let Some(a) = approach {
                    self.events.push(
                        t,
                        EventKind::ConflictPredicted {
                            vehicle: a.vehicle,
                            distance: a.distance,
                        },
                    );
                }
                self.fallback = Some(FallbackCause::Conflict);
                self.clear_since = None;
                self.set_state(t, FlightState::Fallback);
            }
            (FlightState::Fallback, Some(FallbackCause::Conflict)) => {
                if conflict {
                    self.clear_since = None;
                } else {
                    let since = *self.clear_since.get_or_insert(t);
                    if t - since >= self.mission.failsafe.clear_time {
                        self.events.push(t, EventKind::ConflictCleared);
                        self.fallback = None;
                        self.clear_since = None;
                        self.set_state(t, FlightState::Follow);
                    }
                }
            }
            _ => {}
        }
    }

    /// The reference at mission time `t`, honouring holds and the hold time offset.
    fn reference_point(&mut self, t: f32) -> RefPoint {
        if let (FlightState::Hold, Some((p, since))) = (self.state, self.hold) {
            let phase = self
                .reference
                .at(&self.mission.route, self.hold_route_time())
                .phase;
            let (pos, vel) = hold_pattern(&self.mission.profile, &p, self.hold_angle, t - since);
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
        let overriding = self.fallback.is_some()
            && !matches!(self.state, FlightState::Follow | FlightState::Return);
        let target = if overriding {
            self.layer_altitude(self.mission.layers.fallback)
                .unwrap_or(r.pos[2])
        } else {
            r.pos[2]
        };
        if !self.z_cmd.is_finite() {
            self.z_cmd = r.pos[2];
        }
        let dz_max = LAYER_RATE * self.mission.profile.period;
        let dz = target - self.z_cmd;
        let before = self.z_cmd;
        if dz.abs() <= dz_max && !overriding {
            // On the route's own altitude profile: pass it through with its velocity.
            self.z_cmd = target;
        } else {
            self.z_cmd += vec3::clampf(dz, -dz_max, dz_max);
            r.vel[2] = (self.z_cmd - before) / self.mission.profile.period;
        }
        if overriding != self.layer_override {
            // Logged when the target layer changes (fallback on or off), not on arrival.
            self.layer_override = overriding;
            self.events
                .push(self.last_t, EventKind::Layer { altitude: target });
        }
        r.pos[2] = self.z_cmd;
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
    fn one_leg(&self, i: usize, x: &[f32; 3]) -> Option<(f32, f32)> {
        let route = &self.mission.route;
        let flat = |p: &[f32; 3]| [p[0], p[1], 0.0];
        let a = route.get(i)?;
        let b = route.get(i + 1)?;
        Some((
            crate::geometry::segment_distance(&flat(x), &flat(&a.pos), &flat(&b.pos)),
            a.half_width,
        ))
    }

    /// The corridor the vehicle is in around leg `i`: the corridors of consecutive legs overlap
    /// at their shared waypoint, so the position is judged against whichever of the previous,
    /// current and next leg leaves it the most room (a turn that swings wide past a waypoint is
    /// still inside the next leg's corridor). Returns (cross-track, half-width) of that leg.
    fn leg_geometry(&self, i: usize, x: &[f32; 3]) -> (f32, f32) {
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
            (None, Some(a)) => (
                vec3::dist(&[x[0], x[1], 0.0], &[a.pos[0], a.pos[1], 0.0]),
                a.half_width,
            ),
            (None, None) => (0.0, f32::INFINITY),
        }
    }
}
