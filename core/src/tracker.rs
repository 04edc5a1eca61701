//! The discrete tracker of Eq. (4) (docs/method.md, Tracking), in `f32`.
//!
//! ```text
//! x(k+1) = x(k) + T·v(k)                                  (the vehicle)
//! v(k+1) = v(k) + (T/τv)·(u(k) − v(k))                     (its velocity loop, time constant τv)
//! u(k)   = (x_ref(k) − x̂(k))/τx  [+ v_ref(k)]  + kd·([v_ref(k)] − v̂(k))   (this module)
//! ```
//!
//! With `kd = 0` and no feed-forward, `u` is exactly the paper's command `(x_ref − x̂)/τx`. At the
//! paper's parameters (τx 0.25 s, τv 0.5 s) that loop is under-damped: its characteristic
//! polynomial `τv·τx·s² + τx·s + 1` has damping ratio `ζ = ½·√(τx/τv) ≈ 0.354`, so a unit step
//! overshoots by about 30 % (the paper's "ripples"). The method asks for no overshoot; the velocity
//! damping term `kd` gives `τv·s² + (1 + kd)·s + 1/τx`, critically damped for
//! `kd = 2·√(τv/τx) − 1` ([`critical_damping`], ≈ 1.83 there). `kd` is a profile field, so the
//! literal Eq. (4) stays one setting away.

use crate::geometry::{Vec3, ZERO3};
use crate::mission::VehicleProfile;

/// The damping gain `kd` that makes the continuous loop critically damped (`ζ = 1`), plus 2 % so
/// the discrete loop at `T ≪ τv` keeps real poles.
pub fn critical_damping(tau_x: f32, tau_v: f32) -> f32 {
    if tau_x <= 0.0 || tau_v <= 0.0 {
        return 0.0;
    }
    (2.0 * 1.02 * libm::sqrtf(tau_v / tau_x) - 1.0).max(0.0)
}

/// The onboard tracker: gains from the profile.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Tracker {
    /// Position gain `1/τx`, 1/s.
    pub kp: f32,
    /// Velocity damping gain `kd` (dimensionless).
    pub kd: f32,
    /// Whether the reference velocity is fed forward.
    pub feed_forward: bool,
    /// Command magnitude limit, m/s (the profile's `vmax`).
    pub limit: f32,
}

impl Tracker {
    /// Tracker for a profile (`kp = 1/τx`, `kd = profile.damping`, limit `vmax`).
    pub fn new(p: &VehicleProfile, feed_forward: bool) -> Self {
        Self {
            kp: if p.tau_x > 0.0 { 1.0 / p.tau_x } else { 0.0 },
            kd: p.damping,
            feed_forward,
            limit: p.vmax,
        }
    }

    /// Velocity command from the reference (`x_ref`, `v_ref`) and the estimate (`x̂`, `v̂`),
    /// limited in magnitude to `limit`.
    pub fn command(&self, x_ref: &Vec3, v_ref: &Vec3, x_hat: &Vec3, v_hat: &Vec3) -> Vec3 {
        let ff = if self.feed_forward { *v_ref } else { ZERO3 };
        let e = x_ref - x_hat;
        let damp = (ff - v_hat) * self.kd;
        let u = (ff + e * self.kp) + damp;
        limit_norm(u, self.limit)
    }
}

/// Scales `u` down to magnitude `limit` if it is longer (a non-finite `u` becomes zero).
pub fn limit_norm(u: Vec3, limit: f32) -> Vec3 {
    let n = u.norm();
    if !n.is_finite() {
        return ZERO3;
    }
    if n > limit && n > 0.0 {
        u * (limit / n)
    } else {
        u
    }
}

/// The vehicle line of Eq. (4): a point mass whose velocity follows the command with a
/// first-order lag `τv`, stepped at `T`. For tests and examples (the simulator has the full
/// model with limits, wind and GPS error).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eq4Vehicle {
    /// Position, m.
    pub x: Vec3,
    /// Velocity, m/s.
    pub v: Vec3,
    /// Velocity time constant τv, s.
    pub tau_v: f32,
    /// Period T, s.
    pub period: f32,
}

impl Eq4Vehicle {
    /// A vehicle at rest at `x`.
    pub fn new(x: Vec3, p: &VehicleProfile) -> Self {
        Self {
            x,
            v: ZERO3,
            tau_v: p.tau_v,
            period: p.period,
        }
    }

    /// One period under velocity command `u`.
    pub fn step(&mut self, u: &Vec3) {
        let x = self.x + self.v * self.period;
        let dv = (u - self.v) * (self.period / self.tau_v);
        self.v += dv;
        self.x = x;
    }
}
