//! The onboard step function and state machine.
//!
//! Plain inputs ([`StepInput`]: time, position/velocity estimate, optional command, neighbour
//! reports, the blob bytes) and plain outputs ([`StepOutput`]: velocity setpoint, reference,
//! state, alarms). The same code runs in the firmware, the simulator and unit tests.

use crate::mission::{self, DecodeError, Mission};
use crate::reference::{Phase, RefPoint, Reference};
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
}

/// The onboard autopilot: owns the decoded mission and all core state.
#[derive(Clone, Debug)]
pub struct Autopilot {
    mission: Mission,
    state: FlightState,
    reject: Option<DecodeError>,
    reference: Reference,
    tracker: Tracker,
}

/// Distance to the final waypoint within which the route counts as completed, m (at least).
const ARRIVAL_RADIUS: f32 = 2.0;

impl Autopilot {
    /// An autopilot for an already decoded and validated mission, in [`FlightState::PreFlight`].
    pub fn new(mission: Mission) -> Self {
        let tracker = Tracker::new(&mission.profile, true);
        Self {
            mission,
            state: FlightState::PreFlight,
            reject: None,
            reference: Reference::new(),
            tracker,
        }
    }

    /// Pre-flight check of the blob: decode and validate it. A rejected blob gives an autopilot
    /// in [`FlightState::Rejected`] that commands zero velocity and reports why
    /// ([`Self::rejection`]).
    pub fn from_blob(blob: &[u8]) -> Self {
        match mission::decode(blob) {
            Ok(m) => Self::new(m),
            Err(e) => {
                let mut a = Self::new(Mission::default());
                a.state = FlightState::Rejected;
                a.reject = Some(e);
                a
            }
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

    /// The mission being flown.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// One control period.
    pub fn step(&mut self, input: &StepInput<'_>) -> StepOutput {
        let mut alarms = Alarms::default();
        if self.state == FlightState::Rejected {
            alarms.blob_rejected = true;
            return StepOutput {
                velocity_setpoint: [0.0; 3],
                reference: input.position,
                reference_velocity: [0.0; 3],
                state: self.state,
                alarms,
                cross_track: 0.0,
                leg: 0,
            };
        }
        let r: RefPoint = self.reference.at(&self.mission.route, input.t);
        if self.state == FlightState::PreFlight && r.phase != Phase::Before {
            self.state = FlightState::Follow;
        }
        let leg = match r.phase {
            Phase::OnLeg(i) => i,
            Phase::Before => 0,
            Phase::After => {
                u16::try_from(self.mission.route.len().saturating_sub(2)).unwrap_or(u16::MAX)
            }
        };
        let cross_track = self.cross_track(usize::from(leg), &input.position);
        if self.state == FlightState::Follow && r.phase == Phase::After {
            let radius = ARRIVAL_RADIUS.max(self.mission.budget.e_pos);
            if vec3::dist(&input.position, &r.pos) <= radius {
                self.state = FlightState::Done;
            }
        }
        let velocity_setpoint = match self.state {
            FlightState::PreFlight | FlightState::Rejected => [0.0; 3],
            _ => self
                .tracker
                .command(&r.pos, &r.vel, &input.position, &input.velocity),
        };
        StepOutput {
            velocity_setpoint,
            reference: r.pos,
            reference_velocity: r.vel,
            state: self.state,
            alarms,
            cross_track,
            leg,
        }
    }

    /// Distance of `x` from the centreline of leg `i` (the segment, clamped at its ends).
    fn cross_track(&self, i: usize, x: &[f32; 3]) -> f32 {
        let route = &self.mission.route;
        match (route.get(i), route.get(i + 1)) {
            (Some(a), Some(b)) => crate::geometry::segment_distance(x, &a.pos, &b.pos),
            (Some(a), None) => vec3::dist(x, &a.pos),
            _ => 0.0,
        }
    }
}
