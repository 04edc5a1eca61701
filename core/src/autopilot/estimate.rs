//! The position estimate and its innovation gate (docs/method.md, Onboard estimate).
//!
//! A fresh fix is accepted only if it is finite, its velocity is plausible for the vehicle, and
//! it lies within the gate around the dead-reckoned prediction:
//!
//! ```text
//! gate(Δt) = GATE_SIGMAS · e_pos + GATE_FLOOR_M + min(vmax · Δt, GATE_MAX_DRIFT_M)
//! ```
//!
//! where `Δt` is the time since the last accepted fix. A vehicle that was really pushed off (a
//! gust, a kick) is re-acquired after about `distance / vmax` seconds; a fix that jumped farther
//! than the vehicle could have flown since the last good one (a GPS glitch, a spoofed or biased
//! receiver) never is. Until the first accepted fix the prediction is the launch point: the core
//! never flies on an input it has not checked, and before launch every fix is gated against the
//! launch point (the vehicle stands there). Rejected fixes are counted and alarmed; after
//! the lost-link timeout without an accepted fix the lost-link failsafe acts, and the first
//! accepted fix afterwards restores the link.

use super::Autopilot;
use super::io::{FlightState, StepInput};
use crate::events::EventKind;
use crate::geometry::{Vec3, ZERO3, is_finite3};

/// Gate radius in units of the position error `e_pos`.
pub const GATE_SIGMAS: f32 = 3.0;
/// Gate radius floor, m (so a zero `e_pos` still tolerates float noise and sampling jitter).
pub const GATE_FLOOR_M: f32 = 2.0;
/// Largest dead-reckoning drift the gate allows for, m: a fix farther than this from the
/// prediction is never accepted, however long the outage.
pub const GATE_MAX_DRIFT_M: f32 = 150.0;
/// A velocity estimate above this multiple of `vmax` is implausible (ground speed is at most the
/// airspeed plus a wind the vehicle can still fly in).
pub const VELOCITY_PLAUSIBLE_FACTOR: f32 = 2.0;
/// After a fix was rejected before launch, the launch waits until fixes have been accepted
/// without a break for this long, s.
pub const PREFLIGHT_STEADY_S: f32 = 1.0;

/// The gate's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct FixGate {
    /// Mission time of the last accepted fix.
    pub last_accept: Option<f32>,
    /// Fixes rejected since the mission was loaded.
    pub rejected: u32,
    /// Whether the latest fresh fix was rejected (an event is logged once per run of rejections).
    pub rejecting: bool,
    /// Whether any fix was rejected before launch.
    pub rejected_preflight: bool,
    /// Mission time since which fixes have been accepted without a rejection in between.
    pub steady_since: Option<f32>,
    /// Where the vehicle stands before launch: the first waypoint of the route as loaded
    /// (a reversal or contingency before launch does not move the vehicle).
    pub launch_point: Vec3,
    /// Half-width of the corridor at the launch point, m.
    pub launch_half_width: f32,
}

impl FixGate {
    /// An empty gate (`const`, for [`Autopilot::empty`]).
    pub const fn new() -> Self {
        Self {
            last_accept: None,
            rejected: 0,
            rejecting: false,
            rejected_preflight: false,
            steady_since: None,
            launch_point: ZERO3,
            launch_half_width: 0.0,
        }
    }

    /// A fresh gate for a vehicle standing at `launch_point`.
    pub const fn at(launch_point: Vec3, launch_half_width: f32) -> Self {
        let mut g = Self::new();
        g.launch_point = launch_point;
        g.launch_half_width = launch_half_width;
        g
    }
}

impl Autopilot {
    /// Gate radius `Δt` seconds after the last accepted fix, m.
    pub fn gate_radius(&self, dt: f32) -> f32 {
        let p = &self.mission.profile;
        let drift = (p.vmax * dt.max(0.0)).min(GATE_MAX_DRIFT_M);
        GATE_SIGMAS * self.mission.budget.e_pos + GATE_FLOOR_M + drift
    }

    /// Fixes rejected by the innovation gate since the mission was loaded.
    pub fn fixes_rejected(&self) -> u32 {
        self.gate.rejected
    }

    /// Whether the pre-flight fix history allows the launch at `t`: at least one accepted fix,
    /// and if any was rejected before launch, accepted fixes without a break for
    /// [`PREFLIGHT_STEADY_S`].
    pub(super) fn fix_ready(&self, t: f32) -> bool {
        match self.gate.steady_since {
            None => false,
            Some(_) if !self.gate.rejected_preflight => true,
            Some(t0) => t - t0 >= PREFLIGHT_STEADY_S - 1e-4,
        }
    }

    /// The prediction a fix is gated against: dead reckoning with the vehicle line of Eq. (4)
    /// driven by our own last setpoint (the vehicle's autopilot keeps following it, as an air
    /// velocity, so the ground velocity tends to the setpoint plus the wind estimate), from the
    /// last estimate; the launch point before the first accepted fix.
    fn predict(&self, dt: f32) -> (Vec3, Vec3) {
        if self.on_ground() {
            return (self.gate.launch_point, ZERO3);
        }
        let (p, v) = self.est;
        let tau_v = self.mission.profile.tau_v.max(1e-3);
        let dv = (self.u_last + self.wind.wind() - v) * (dt / tau_v);
        (p + v * dt, v + dv)
    }

    /// Whether the vehicle stands at its launch point: before launch, or before any fix was
    /// accepted.
    fn on_ground(&self) -> bool {
        self.gate.last_accept.is_none() || self.state == FlightState::PreFlight
    }

    /// Whether a fresh fix passes the gate around `predicted`.
    fn plausible(&self, input: &StepInput<'_>, predicted: &Vec3) -> bool {
        if !(is_finite3(&input.position) && is_finite3(&input.velocity)) {
            return false;
        }
        let p = &self.mission.profile;
        let v_max = VELOCITY_PLAUSIBLE_FACTOR * p.vmax + GATE_FLOOR_M;
        if input.velocity.norm() > v_max {
            return false;
        }
        let since = self.gate.last_accept.map_or(0.0, |t0| input.t - t0);
        let radius = if self.on_ground() {
            // Before launch every fix must be at the launch point, within the first corridor.
            self.gate_radius(0.0) + self.gate.launch_half_width
        } else {
            self.gate_radius(since)
        };
        (input.position - predicted).norm() <= radius
    }

    /// The position estimate for this step (the accepted fix, or the prediction), and the link
    /// monitor: no accepted fix for the lost-link timeout sets `link_lost`.
    pub(super) fn estimate(&mut self, input: &StepInput<'_>) -> (Vec3, Vec3) {
        let t = input.t;
        let dt = (t - self.last_t).clamp(0.0, 1.0);
        self.last_t = t;
        let predicted = self.predict(dt);
        if input.fresh {
            if self.plausible(input, &predicted.0) {
                self.accept(input);
                return self.est;
            }
            self.reject(input, &predicted.0);
        }
        let since = self
            .gate
            .last_accept
            .unwrap_or(self.started_at.unwrap_or(t));
        if !self.link_lost
            && self.state != FlightState::PreFlight
            && t - since > self.mission.failsafe.lost_link_timeout
        {
            self.link_lost = true;
            self.events.push(t, EventKind::LinkLost);
            warn!("link lost");
        }
        self.est = predicted;
        self.est
    }

    fn accept(&mut self, input: &StepInput<'_>) {
        let t = input.t;
        if self.link_lost {
            self.link_lost = false;
            self.return_refused = false;
            self.events.push(t, EventKind::LinkRestored);
        }
        self.gate.rejecting = false;
        self.gate.last_accept = Some(t);
        self.gate.steady_since.get_or_insert(t);
        self.est = (input.position, input.velocity);
    }

    fn reject(&mut self, input: &StepInput<'_>, predicted: &Vec3) {
        self.gate.rejected = self.gate.rejected.saturating_add(1);
        self.gate.steady_since = None;
        if self.state == FlightState::PreFlight {
            self.gate.rejected_preflight = true;
        }
        if !self.gate.rejecting {
            self.gate.rejecting = true;
            let jump = (input.position - predicted).norm();
            self.events.push(
                input.t,
                EventKind::FixRejected {
                    distance: if jump.is_finite() {
                        jump
                    } else {
                        f32::INFINITY
                    },
                },
            );
            warn!("fix rejected");
        }
    }
}
