//! What a run measures, per vehicle and for the fleet. Every field is a plain number or string so
//! the CLI can print it as a table or JSON; "never happened" is `None` (JSON `null`).

use serde::Serialize;

/// A change of the core's flight state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transition {
    /// Mission time, s.
    pub t: f64,
    /// State before.
    pub from: String,
    /// State after.
    pub to: String,
}

/// Alarms the core raised during the flight: how many steps each was up, and the first time.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct AlarmsSeen {
    /// Highest margin level reached (`Normal`, `Caution`, `Warning`, `Breach`).
    pub margin_max: String,
    /// Steps with a margin level above normal.
    pub margin_steps: u64,
    /// First time the margin level rose above normal, s.
    pub margin_first: Option<f64>,
    /// Steps with the blob-rejected alarm.
    pub blob_rejected_steps: u64,
    /// Steps with the lost-link alarm.
    pub lost_link_steps: u64,
    /// Steps with a predicted-conflict alarm.
    pub conflict_steps: u64,
    /// First time a conflict was predicted, s.
    pub conflict_first: Option<f64>,
    /// Steps with a failed command.
    pub command_failed_steps: u64,
    /// Fresh fixes the core's innovation gate rejected.
    pub fix_rejected_steps: u64,
    /// Steps the launch waited for a trusted fix.
    pub launch_held_steps: u64,
    /// Steps whose mission time the core's clock guard refused.
    pub clock_refused_steps: u64,
    /// Steps with at least one neighbour report ignored as invalid.
    pub neighbour_rejected_steps: u64,
}

/// Metrics of one vehicle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleMetrics {
    /// Vehicle id from the blob.
    pub vehicle_id: u8,
    /// Largest horizontal distance of the true position to the planned route polyline while
    /// following it, m (clamped to `cross_track_cap`).
    pub max_cross_track: f64,
    /// When it happened, s.
    pub max_cross_track_t: f64,
    /// The clamp of `max_cross_track`, m.
    pub cross_track_cap: f64,
    /// Largest 3D distance of the true position to the core's reference point, m.
    pub max_tracking_error: f64,
    /// Largest |true altitude − reference altitude|, m.
    pub max_altitude_error: f64,
    /// Smallest signed clearance to the true obstacles while airborne, m (negative: inside).
    /// Clamped to `clearance_cap`.
    pub min_clearance: f64,
    /// When it happened, s.
    pub min_clearance_t: Option<f64>,
    /// The clamp of `min_clearance`, m.
    pub clearance_cap: f64,
    /// Whether the vehicle touched or entered an obstacle (clearance ≤ 0).
    pub touched_obstacle: bool,
    /// Smallest 3D distance to any other airborne vehicle, m.
    pub min_separation: Option<f64>,
    /// Arrival-time error at each waypoint (actual − planned, s); `None` if never reached.
    pub arrival_errors: Vec<Option<f64>>,
    /// Largest |arrival-time error| over the reached waypoints, s.
    pub max_abs_arrival_error: Option<f64>,
    /// Waypoints reached, of `arrival_errors.len()`.
    pub waypoints_reached: usize,
    /// Time from launch to done (or to the end of the run), s.
    pub flight_time: f64,
    /// Planned time from the first to the last waypoint, s.
    pub planned_flight_time: f64,
    /// Whether the core reached `Done`.
    pub completed: bool,
    /// Largest and smallest true airspeed while airborne, m/s.
    pub max_airspeed: f64,
    /// Smallest true airspeed while airborne, m/s.
    pub min_airspeed: f64,
    /// Largest acceleration applied, m/s².
    pub max_acceleration: f64,
    /// Largest horizontal GPS error while airborne, m.
    pub max_gps_error: f64,
    /// Final state of the core.
    pub final_state: String,
    /// State transitions, in order.
    pub transitions: Vec<Transition>,
    /// Alarms raised.
    pub alarms: AlarmsSeen,
    /// Whether the fault model removed the vehicle during the run ([`crate::faults`]).
    pub lost: bool,
    /// Largest corridor usage of the core's margin monitor while following (estimated
    /// cross-track over the tracking allowance `w − e_pos` of the leg; ≥ 1 is a breach).
    pub max_usage: f64,
    /// First time the true clearance fell below zero (contact with a true obstacle), s.
    pub first_contact_t: Option<f64>,
    /// Onset of the margin alarm (level above normal) that was up at the first contact, s.
    pub contact_alarm_t: Option<f64>,
    /// Whether the first contact came on the consequences of a lost link: while the core's
    /// lost-link alarm was up, or after it cleared but before the margin monitor was back at
    /// `Normal` (the vehicle still returning to its corridor).
    pub contact_blind: bool,
    /// Onset of the margin alarm that was up at the closest approach (`min_clearance_t`), s.
    pub min_clearance_alarm_t: Option<f64>,
}

/// Metrics of one run of the fleet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FleetMetrics {
    /// Seed of the run.
    pub seed: u64,
    /// Simulated time, s.
    pub duration: f64,
    /// Vehicle-steps simulated (airborne or waiting).
    pub vehicle_steps: u64,
    /// Per vehicle, in input order.
    pub vehicles: Vec<VehicleMetrics>,
    /// Smallest 3D distance between two airborne vehicles, m.
    pub min_separation: Option<f64>,
    /// The pair (vehicle ids) and time of `min_separation`.
    pub min_separation_pair: Option<(u8, u8)>,
    /// When the smallest separation happened, s.
    pub min_separation_t: Option<f64>,
}

impl FleetMetrics {
    /// Largest cross-track error over the fleet, m.
    pub fn max_cross_track(&self) -> f64 {
        self.vehicles
            .iter()
            .map(|v| v.max_cross_track)
            .fold(0.0, f64::max)
    }

    /// Smallest obstacle clearance over the fleet, m.
    pub fn min_clearance(&self) -> f64 {
        self.vehicles
            .iter()
            .map(|v| v.min_clearance)
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether any vehicle touched an obstacle.
    pub fn any_touched(&self) -> bool {
        self.vehicles.iter().any(|v| v.touched_obstacle)
    }

    /// Largest |arrival-time error| over the fleet, s.
    pub fn max_abs_arrival_error(&self) -> Option<f64> {
        self.vehicles
            .iter()
            .filter_map(|v| v.max_abs_arrival_error)
            .reduce(f64::max)
    }

    /// Whether every vehicle completed its route (a vehicle the fault model removed does not
    /// count against it).
    pub fn all_completed(&self) -> bool {
        self.vehicles.iter().all(|v| v.completed || v.lost)
    }
}
