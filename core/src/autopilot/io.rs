//! The plain inputs and outputs of the onboard step, and the state and alarm types.

use crate::geometry::Vec3;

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
    /// This step's fix failed the innovation gate (not finite, implausible, or a jump).
    pub fix_rejected: bool,
    /// The launch waits for a trusted fix.
    pub launch_held: bool,
    /// A neighbour report was ignored (unknown or own id, not finite, too old or from the
    /// future).
    pub neighbour_rejected: bool,
    /// This step's mission time was not finite, out of range or discontinuous: the step was
    /// computed at the core's own count of control periods instead.
    pub clock_refused: bool,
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
    pub pos: Vec3,
    /// Velocity, m/s.
    pub vel: Vec3,
    /// Mission time of the report, s.
    pub t: f32,
}

/// Inputs of one control step.
#[derive(Clone, Copy, Debug)]
pub struct StepInput<'a> {
    /// Mission time, s.
    pub t: f32,
    /// Position estimate, local ENU metres.
    pub position: Vec3,
    /// Velocity estimate, m/s.
    pub velocity: Vec3,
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
    pub fn new(t: f32, position: Vec3, velocity: Vec3) -> Self {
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
    pub velocity_setpoint: Vec3,
    /// Reference point position.
    pub reference: Vec3,
    /// Reference point velocity.
    pub reference_velocity: Vec3,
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
