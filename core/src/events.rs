//! The event log: every state change and failsafe decision, in a fixed ring buffer.

use heapless::Deque;

use crate::autopilot::{FlightState, MarginLevel};
use crate::config::MAX_EVENTS;

/// What happened.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum EventKind {
    /// The state machine changed state.
    State {
        /// Previous state.
        from: FlightState,
        /// New state.
        to: FlightState,
    },
    /// The margin alarm level changed.
    Margin {
        /// New level.
        level: MarginLevel,
        /// Corridor usage at the change.
        usage: f32,
    },
    /// A neighbour is predicted closer than the separation distance.
    ConflictPredicted {
        /// Neighbour id.
        vehicle: u8,
        /// Predicted minimum distance, m.
        distance: f32,
    },
    /// The predicted conflict has stayed clear for the configured time.
    ConflictCleared,
    /// The commanded altitude layer changed.
    Layer {
        /// New target altitude, m.
        altitude: f32,
    },
    /// The launch direction was reversed.
    LaunchReversed,
    /// Switched to the contingency schedule for the loss of a vehicle.
    Contingency {
        /// Lost vehicle id.
        lost: u8,
        /// Waypoints of the new route.
        waypoints: u16,
    },
    /// A contingency was asked for but the blob has none for that vehicle (or it is unreadable).
    ContingencyMissing {
        /// Lost vehicle id.
        lost: u8,
    },
    /// No position update for longer than the lost-link timeout.
    LinkLost,
    /// Position updates resumed.
    LinkRestored,
    /// A fix failed the innovation gate (logged once per run of rejected fixes).
    FixRejected {
        /// Distance of the fix from the prediction, m (∞ for a non-finite fix).
        distance: f32,
    },
    /// The mission clock jumped and stayed discontinuous, and was adopted.
    ClockAdopted {
        /// The jump, s.
        jump: f32,
    },
    /// A breach hold (or a breach flown on) ends: the vehicle has been back inside its corridor
    /// for `BREACH_RESUME_S` and resumes the route once its ground track next points along the
    /// leg.
    BreachResume {
        /// How long the hold (or the flight on) lasted, s.
        held: f32,
    },
    /// A fixed-wing's breach failsafe chose the hold, but the hold circle does not fit the
    /// leg's corridor (its radius is over half the tracking allowance `w − e_pos`): circling
    /// would take the vehicle farther out than the breach did. It flies on along its route
    /// instead, and the breach ends as a hold does (`BreachResume` once back inside for
    /// `BREACH_RESUME_S`, `BreachLimit` after `BREACH_HOLD_LIMIT_S`).
    BreachFlyOn {
        /// The hold circle's radius, m.
        radius: f32,
        /// The leg's tracking allowance `w − e_pos`, m.
        allowance: f32,
    },
    /// A breach hold gives up: still outside the corridor after `BREACH_HOLD_LIMIT_S`, or the
    /// breach recurred `BREACH_MAX_RESUMES` times; the vehicle returns to base.
    BreachLimit {
        /// Breaches so far in this flight.
        breaches: u8,
    },
    /// A return-to-base route was planned on the roadmap.
    ReturnPlanned {
        /// Roadmap nodes on the path.
        nodes: u16,
        /// Path length, m.
        length: f32,
    },
    /// No return-to-base route could be planned: a vehicle following its route follows it on (it
    /// ends at the base); one that was not holds where it is.
    ReturnFailed,
    /// A command was refused in the current state.
    CommandRejected,
}

/// One logged event.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Event {
    /// Mission time, s.
    pub t: f32,
    /// What happened.
    pub kind: EventKind,
}

/// Ring buffer of the latest [`MAX_EVENTS`] events; the oldest is dropped when full.
#[derive(Clone, Debug, Default)]
pub struct EventLog {
    ring: Deque<Event, MAX_EVENTS>,
    total: u32,
}

impl EventLog {
    /// An empty log.
    pub const fn new() -> Self {
        Self {
            ring: Deque::new(),
            total: 0,
        }
    }

    /// Appends an event, dropping the oldest if full.
    pub fn push(&mut self, t: f32, kind: EventKind) {
        if self.ring.is_full() {
            let _ = self.ring.pop_front();
        }
        let _ = self.ring.push_back(Event { t, kind });
        self.total = self.total.wrapping_add(1);
    }

    /// Removes and returns the oldest event.
    pub fn pop(&mut self) -> Option<Event> {
        self.ring.pop_front()
    }

    /// Events currently held, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Event> {
        self.ring.iter()
    }

    /// Events ever logged (including dropped ones).
    pub fn total(&self) -> u32 {
        self.total
    }
}
