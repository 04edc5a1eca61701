//! Opt-in flight traces: what each vehicle did over time, for maps, figures and debugging.
//!
//! [`crate::fleet::run_traced`] flies a fleet exactly like [`crate::fleet::run`] (same metrics,
//! bit for bit; tested) and also records, per vehicle:
//!
//! * **samples** of the true state — time, true ENU position, speed over ground (|ground
//!   velocity|, 3D), the core's flight state and margin level, the cross-track error to the
//!   planned polyline (the harness's exact metric, capped like it), the core's own cross-track to
//!   its current leg, and the clearance to the true obstacles. Samples are taken while the
//!   vehicle is airborne: at launch, at every multiple of [`TraceConfig::every`] of mission time
//!   (rounded to a whole number of control periods, at least one), at every step that logs an
//!   event, at the step the core reports `Done`, and at the run's last step — so a trace always
//!   includes its start and its end;
//! * **events**: everything the core's own event log records (state changes — those into `Hold`,
//!   `Fallback` or `Return` are reported as `failsafe` — margin level changes, predicted
//!   conflicts, layer changes, contingencies, link loss, return-to-base planning, refused
//!   commands), drained after every step so its 32-entry ring never drops one; and the harness's
//!   own findings: `collision` when the clearance to the true obstacles first drops below
//!   [`TraceConfig::collision_clearance`] (and `collision_cleared` when it rises back above it,
//!   with the smallest clearance in between), `separation_loss` when two airborne vehicles come
//!   closer (3D) than [`TraceConfig::separation`] (and `separation_regained`), recorded for
//!   both vehicles.
//!
//! The harness skips distance queries that a Lipschitz bound proves cannot change an extremum; a
//! traced run also lets the event thresholds into those bounds, so every threshold crossing is
//! found at the exact step (the metrics stay identical because the skipping is exact either way).
//! With tracing off none of this code is compiled into the run loop (a const generic), so an
//! untraced run is as fast as before.

use serde::Serialize;
use sortie_core::autopilot::{FlightState, MarginLevel};
use sortie_core::events::{Event, EventKind};

use crate::math::V3;

/// What to trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct TraceConfig {
    /// Sampling interval of mission time, s (rounded to whole control periods, at least one).
    pub every: f64,
    /// A `collision` event is logged when the clearance to the true obstacles drops below this,
    /// m (0: touching; `sortie simulate <DIR>` uses the map error `e_map`).
    pub collision_clearance: f64,
    /// A `separation_loss` event is logged when two airborne vehicles come closer than this (3D),
    /// m (0: never; `sortie simulate` uses the blobs' onboard separation minimum).
    pub separation: f64,
}

impl Default for TraceConfig {
    /// One sample per second, collisions at contact, no separation events.
    fn default() -> Self {
        Self {
            every: 1.0,
            collision_clearance: 0.0,
            separation: 0.0,
        }
    }
}

/// A [`TraceConfig`] field out of range; the message names the field.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TraceConfigError {
    /// `every` is not a positive number of seconds.
    #[error("trace interval `every` = {0} s must be a positive number of seconds")]
    Every(f64),
    /// `collision_clearance` is not finite.
    #[error("trace `collision_clearance` = {0} m must be finite")]
    CollisionClearance(f64),
    /// `separation` is not a non-negative number of metres.
    #[error("trace `separation` = {0} m must be a non-negative number of metres")]
    Separation(f64),
}

impl TraceConfig {
    /// Checks the fields (the error names the field).
    pub fn validate(&self) -> Result<(), TraceConfigError> {
        if !(self.every.is_finite() && self.every > 0.0) {
            return Err(TraceConfigError::Every(self.every));
        }
        if !self.collision_clearance.is_finite() {
            return Err(TraceConfigError::CollisionClearance(
                self.collision_clearance,
            ));
        }
        if !(self.separation.is_finite() && self.separation >= 0.0) {
            return Err(TraceConfigError::Separation(self.separation));
        }
        Ok(())
    }

    /// The sampling stride in control periods of `dt` (at least 1).
    pub fn stride(&self, dt: f64) -> u64 {
        let k = (self.every / dt).round();
        if k.is_finite() && k >= 1.0 {
            k as u64
        } else {
            1
        }
    }
}

/// One sample of a vehicle's true state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TraceSample {
    /// Mission time, s.
    pub t: f64,
    /// True position, ENU metres (`z` = height above the origin).
    pub position: V3,
    /// Speed over ground, |ground velocity| (3D), m/s.
    pub ground_speed: f64,
    /// The core's flight state after this step.
    pub state: &'static str,
    /// The core's margin alarm level at this step.
    pub margin: &'static str,
    /// Horizontal distance of the true position to the planned polyline, m (capped at the
    /// fleet's cross-track cap).
    pub cross_track: f64,
    /// The core's cross-track error to its current leg (from its position estimate), m.
    pub core_cross_track: f64,
    /// Signed clearance to the true obstacles, m (capped at the world's cap).
    pub clearance: f64,
}

/// Something that happened to a vehicle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceEvent {
    /// Mission time, s.
    pub t: f64,
    /// The vehicle's true position then, ENU metres.
    pub position: V3,
    /// What: `state`, `failsafe`, `margin`, `conflict`, `conflict_cleared`, `layer`,
    /// `launch_reversed`, `contingency`, `contingency_missing`, `link_lost`, `link_restored`,
    /// `return_planned`, `return_failed`, `command_rejected`, `collision`, `collision_cleared`,
    /// `separation_loss`, `separation_regained` (or `core_event` for a kind this harness does
    /// not know yet).
    pub kind: &'static str,
    /// Human-readable details (states, levels, distances).
    pub detail: String,
    /// The other vehicle's id, for conflicts and separation events.
    pub other: Option<u8>,
}

/// The trace of one vehicle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleTrace {
    /// Vehicle id from the blob.
    pub vehicle_id: u8,
    /// Samples in time order (empty if the vehicle never flew).
    pub samples: Vec<TraceSample>,
    /// Events in time order.
    pub events: Vec<TraceEvent>,
}

/// The traces of one run of a fleet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FleetTrace {
    /// Seed of the run.
    pub seed: u64,
    /// Control period, s.
    pub period: f64,
    /// Effective sampling interval (whole control periods), s.
    pub interval: f64,
    /// The settings.
    pub config: TraceConfig,
    /// Per vehicle, in input order.
    pub vehicles: Vec<VehicleTrace>,
}

/// The name of a flight state.
pub fn state_name(s: FlightState) -> &'static str {
    match s {
        FlightState::PreFlight => "PreFlight",
        FlightState::Rejected => "Rejected",
        FlightState::Follow => "Follow",
        FlightState::Hold => "Hold",
        FlightState::Fallback => "Fallback",
        FlightState::Return => "Return",
        FlightState::Done => "Done",
        #[allow(unreachable_patterns)] // `FlightState` is non-exhaustive
        _ => "Unknown",
    }
}

/// The name of a margin level.
pub fn margin_name(m: MarginLevel) -> &'static str {
    match m {
        MarginLevel::Normal => "Normal",
        MarginLevel::Caution => "Caution",
        MarginLevel::Warning => "Warning",
        MarginLevel::Breach => "Breach",
    }
}

/// Kind, detail and other vehicle of a core event.
pub fn describe(e: &Event) -> (&'static str, String, Option<u8>) {
    match e.kind {
        EventKind::State { from, to } => {
            let kind = match to {
                FlightState::Hold | FlightState::Fallback | FlightState::Return => "failsafe",
                _ => "state",
            };
            (
                kind,
                format!("{} -> {}", state_name(from), state_name(to)),
                None,
            )
        }
        EventKind::Margin { level, usage } => (
            "margin",
            format!("{} (corridor usage {usage:.2})", margin_name(level)),
            None,
        ),
        EventKind::ConflictPredicted { vehicle, distance } => (
            "conflict",
            format!("vehicle {vehicle} predicted at {distance:.2} m"),
            Some(vehicle),
        ),
        EventKind::ConflictCleared => ("conflict_cleared", String::new(), None),
        EventKind::Layer { altitude } => {
            ("layer", format!("target altitude {altitude:.1} m"), None)
        }
        EventKind::LaunchReversed => ("launch_reversed", String::new(), None),
        EventKind::Contingency { lost, waypoints } => (
            "contingency",
            format!("vehicle {lost} lost: new route of {waypoints} waypoints"),
            Some(lost),
        ),
        EventKind::ContingencyMissing { lost } => (
            "contingency_missing",
            format!("vehicle {lost} lost: no contingency in the blob"),
            Some(lost),
        ),
        EventKind::LinkLost => ("link_lost", String::new(), None),
        EventKind::LinkRestored => ("link_restored", String::new(), None),
        EventKind::FixRejected { distance } => (
            "fix_rejected",
            format!("fix {distance:.1} m from the prediction"),
            None,
        ),
        EventKind::ClockAdopted { jump } => (
            "clock_adopted",
            format!("mission clock jumped {jump:.3} s"),
            None,
        ),
        EventKind::BreachResume { held } => (
            "breach_resume",
            format!("back inside the corridor after a {held:.1} s hold: resuming"),
            None,
        ),
        EventKind::BreachFlyOn { radius, allowance } => (
            "breach_fly_on",
            format!(
                "hold circle {radius:.2} m does not fit the {allowance:.2} m tracking allowance: flying on"
            ),
            None,
        ),
        EventKind::BreachLimit { breaches } => (
            "breach_limit",
            format!("breach {breaches}: hold limit reached, returning to base"),
            None,
        ),
        EventKind::ReturnPlanned { nodes, length } => (
            "return_planned",
            format!("{nodes} roadmap nodes, {length:.1} m"),
            None,
        ),
        EventKind::ReturnFailed => ("return_failed", String::new(), None),
        EventKind::CommandRejected => ("command_rejected", String::new(), None),
        #[allow(unreachable_patterns)] // `EventKind` is non-exhaustive
        _ => ("core_event", format!("{:?}", e.kind), None),
    }
}

/// Per-vehicle recording state during a traced run.
#[derive(Debug)]
pub(crate) struct Recorder {
    pub(crate) trace: VehicleTrace,
    /// Smallest clearance of the current below-threshold episode (NaN when outside).
    pub(crate) collision_min: f64,
    /// Take a sample at this step (a harness event was logged during it) or, for an event at the
    /// end of the previous step, at this one.
    pub(crate) sample_next: bool,
}

impl Recorder {
    pub(crate) fn new(vehicle_id: u8) -> Self {
        Self {
            trace: VehicleTrace {
                vehicle_id,
                samples: Vec::new(),
                events: Vec::new(),
            },
            collision_min: f64::NAN,
            sample_next: false,
        }
    }

    /// Adds a sample unless one was taken at this time already.
    pub(crate) fn sample(&mut self, s: TraceSample) {
        if self.trace.samples.last().is_some_and(|l| l.t == s.t) {
            return;
        }
        self.trace.samples.push(s);
    }

    pub(crate) fn event(
        &mut self,
        t: f64,
        position: V3,
        kind: &'static str,
        detail: String,
        other: Option<u8>,
    ) {
        self.trace.events.push(TraceEvent {
            t,
            position,
            kind,
            detail,
            other,
        });
    }

    /// Feeds an exact clearance query; logs threshold crossings (and asks for a sample then).
    pub(crate) fn clearance(&mut self, t: f64, position: V3, value: f64, threshold: f64) {
        let inside = !self.collision_min.is_nan();
        let events = self.trace.events.len();
        if value < threshold {
            if inside {
                self.collision_min = self.collision_min.min(value);
            } else {
                self.collision_min = value;
                self.event(
                    t,
                    position,
                    "collision",
                    format!("clearance {value:.2} m < {threshold:.2} m"),
                    None,
                );
            }
        } else if inside {
            let min = self.collision_min;
            self.collision_min = f64::NAN;
            self.event(
                t,
                position,
                "collision_cleared",
                format!("clearance back to {value:.2} m (smallest {min:.2} m)"),
                None,
            );
        }
        if self.trace.events.len() > events {
            self.sample_next = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stride_rounds_to_whole_periods() {
        let c = |every| TraceConfig {
            every,
            ..TraceConfig::default()
        };
        assert_eq!(c(1.0).stride(0.01), 100);
        assert_eq!(c(0.5).stride(0.1), 5);
        assert_eq!(c(0.001).stride(0.01), 1);
        assert_eq!(c(0.026).stride(0.01), 3);
        assert!(c(0.0).validate().is_err());
        assert!(
            c(f64::NAN)
                .validate()
                .unwrap_err()
                .to_string()
                .contains("every")
        );
        let bad = TraceConfig {
            separation: -1.0,
            ..TraceConfig::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("separation")
        );
        assert!(TraceConfig::default().validate().is_ok());
    }

    #[test]
    fn failsafe_states_are_reported_as_failsafe() {
        let e = |to| Event {
            t: 1.0,
            kind: EventKind::State {
                from: FlightState::Follow,
                to,
            },
        };
        assert_eq!(describe(&e(FlightState::Hold)).0, "failsafe");
        assert_eq!(describe(&e(FlightState::Return)).0, "failsafe");
        assert_eq!(describe(&e(FlightState::Done)).0, "state");
        assert_eq!(describe(&e(FlightState::Done)).1, "Follow -> Done");
    }

    #[test]
    fn clearance_episodes_are_logged_once_with_their_minimum() {
        let mut r = Recorder::new(3);
        let p = [0.0; 3];
        for (t, v) in [
            (0.0, 9.0),
            (1.0, 5.0),
            (2.0, 4.0),
            (3.0, 5.5),
            (4.0, 7.0),
            (5.0, 5.9),
        ] {
            r.clearance(t, p, v, 6.0);
        }
        let kinds: Vec<_> = r.trace.events.iter().map(|e| (e.t, e.kind)).collect();
        assert_eq!(
            kinds,
            [
                (1.0, "collision"),
                (4.0, "collision_cleared"),
                (5.0, "collision")
            ]
        );
        assert!(r.trace.events[1].detail.contains("smallest 4.00"));
    }
}
