//! The mission clock guard (docs/method.md, Onboard estimate).
//!
//! The mission time of each step must be finite, within [`CLOCK_MAX_S`], and follow the previous
//! step by at most [`CLOCK_MAX_STEP_S`] without running backwards. A step whose time does not
//! is computed at the core's own count instead (the last time plus one control period), and
//! counted and alarmed: a glitching clock neither stops nor throws the vehicle. A new clock that runs consistently (each
//! refused step continuing the one before by the same rule) for [`CLOCK_REBASE_STEPS`] steps in
//! a row is a clock really reset or re-synchronised, not a glitch: it is adopted from then on,
//! and the adoption is logged. The
//! route in flight does not jump with the clock: every mission time the core keeps (the route time
//! offset, the hold, breach, conflict and fix times) moves by the jump, so the vehicle goes on
//! from where it was.

use super::{Autopilot, FlightState};
use crate::events::EventKind;

/// Largest forward step of the mission clock between two control steps, s.
pub const CLOCK_MAX_STEP_S: f32 = 1.0;
/// Mission times beyond ± this are never believed, s (27.8 h: twice the longest route time
/// a blob may hold, [`crate::config::MAX_MISSION_TIME_S`]).
pub const CLOCK_MAX_S: f32 = 2.0 * crate::config::MAX_MISSION_TIME_S;
/// Consecutive discontinuous steps after which the new clock is adopted.
pub const CLOCK_REBASE_STEPS: u16 = 50;

/// The guard's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct ClockGuard {
    /// Whether a step has been accepted since the mission was loaded.
    pub started: bool,
    /// Consecutive refused steps on which a new clock ran consistently.
    pub bad_run: u16,
    /// Mission time of the last refused step (the new clock being watched).
    pub candidate: f32,
    /// Steps refused since the mission was loaded.
    pub refused: u32,
}

impl ClockGuard {
    /// A guard before the first step (`const`, for [`Autopilot::empty`]).
    pub const fn new() -> Self {
        Self {
            started: false,
            bad_run: 0,
            candidate: f32::NAN,
            refused: 0,
        }
    }
}

impl Autopilot {
    /// Control steps refused for their mission time since the mission was loaded.
    pub fn clock_steps_refused(&self) -> u32 {
        self.clock.refused
    }

    /// The mission time to compute the step at, given the input's `t` (see the module
    /// documentation).
    pub(super) fn clock(&mut self, t: f32) -> f32 {
        let own = self.last_t + self.mission.profile.period;
        if !t.is_finite() || t.abs() > CLOCK_MAX_S {
            // From here on the core's own count is the clock to continue.
            self.clock.started = true;
            self.refuse_clock(f32::NAN);
            return own;
        }
        let dt = t - self.last_t;
        if !self.clock.started || (0.0..=CLOCK_MAX_STEP_S).contains(&dt) {
            self.clock.started = true;
            self.clock.bad_run = 0;
            return t;
        }
        self.refuse_clock(t);
        if self.clock.bad_run >= CLOCK_REBASE_STEPS {
            self.clock.bad_run = 0;
            self.events.push(t, EventKind::ClockAdopted { jump: dt });
            warn!("mission clock adopted");
            self.shift_clock(dt - self.mission.profile.period);
            return t;
        }
        own
    }

    /// Moves every mission time the core keeps by `jump` (the new clock minus the old).
    fn shift_clock(&mut self, jump: f32) {
        let shift = |t: &mut Option<f32>| {
            if let Some(t) = t {
                *t += jump;
            }
        };
        // Before launch the route waits for its scheduled time on the new clock (the fleet's
        // launches are timed against each other); in flight it goes on from where it was.
        if self.state != FlightState::PreFlight {
            self.time_offset += jump;
        }
        if let Some((_, since)) = &mut self.hold {
            *since += jump;
        }
        shift(&mut self.clear_since);
        shift(&mut self.breach_since);
        shift(&mut self.inside_since);
        shift(&mut self.fly_on_since);
        shift(&mut self.started_at);
        shift(&mut self.gate.last_accept);
        shift(&mut self.gate.steady_since);
        self.last_t += jump;
    }

    /// Counts a refused step at `t` (NaN: a time that can never be adopted).
    fn refuse_clock(&mut self, t: f32) {
        let c = &mut self.clock;
        c.refused = c.refused.saturating_add(1);
        let step = t - c.candidate;
        // A new clock must run: a frozen one is never adopted.
        c.bad_run = if step > 0.0 && step <= CLOCK_MAX_STEP_S {
            c.bad_run.saturating_add(1)
        } else if t.is_nan() {
            0
        } else {
            1
        };
        c.candidate = t;
    }
}
