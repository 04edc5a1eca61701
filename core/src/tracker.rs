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

use crate::geometry::{Vec3, ZERO3, is_finite3};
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
    /// The lowest airspeed the vehicle can fly, m/s (0 when it can hover): a command behind a
    /// vehicle that cannot stop is turned into a full-rate turn (see [`Self::command_in_wind`]).
    pub min_speed: f32,
}

impl Tracker {
    /// Tracker for a profile (`kp = 1/τx`, `kd = profile.damping`, limit `vmax`).
    pub fn new(p: &VehicleProfile, feed_forward: bool) -> Self {
        Self {
            kp: if p.tau_x > 0.0 { 1.0 / p.tau_x } else { 0.0 },
            kd: p.damping,
            feed_forward,
            limit: p.vmax,
            min_speed: if p.hover { 0.0 } else { p.vmin },
        }
    }

    /// Velocity command from the reference (`x_ref`, `v_ref`) and the estimate (`x̂`, `v̂`),
    /// limited in magnitude to `limit`, in calm air.
    pub fn command(&self, x_ref: &Vec3, v_ref: &Vec3, x_hat: &Vec3, v_hat: &Vec3) -> Vec3 {
        self.command_in_wind(x_ref, v_ref, x_hat, v_hat, &ZERO3)
    }

    /// Velocity command as [`Self::command`], with the wind estimate `ŵ` fed forward when the
    /// tracker feeds the reference forward: the vehicle's velocity loop holds an *air*
    /// velocity, so the air velocity that gives the reference's ground velocity is
    /// `v_ref − ŵ`. Without it a steady wind leaves a position bias of `ŵ·τx` on straight legs
    /// and, worse, every turn is started late by the drift. The literal Eq. (4)
    /// (`feed_forward = false`) ignores `ŵ`.
    pub fn command_in_wind(
        &self,
        x_ref: &Vec3,
        v_ref: &Vec3,
        x_hat: &Vec3,
        v_hat: &Vec3,
        wind: &Vec3,
    ) -> Vec3 {
        let (ff, w) = if self.feed_forward {
            (*v_ref, *wind)
        } else {
            (ZERO3, ZERO3)
        };
        let e = x_ref - x_hat;
        let damp = (ff - v_hat) * self.kd;
        let u = ((ff - w) + e * self.kp) + damp;
        let u = if self.feed_forward && self.min_speed > 0.0 {
            self.turn_toward(u, &(v_hat - w), &e)
        } else {
            u
        };
        limit_norm(u, self.limit)
    }

    /// A vehicle that cannot fly slower than `min_speed` cannot follow a command that points
    /// behind it: its velocity loop keeps the airspeed, so a command opposite to the air
    /// velocity `v_air` leaves no sideways acceleration and the vehicle flies on straight, away
    /// from the route. Such a command (more than 120° from `v_air`, horizontally; see
    /// [`TURN_BEHIND_COS`]) is replaced by one at 90° on the side the command lies on, at least `min_speed` long: the velocity loop
    /// then turns at its full rate towards it. Where the command is within a few degrees of
    /// straight behind, the side is the one the reference lies on (`e`), left if neither tells.
    fn turn_toward(&self, u: Vec3, v_air: &Vec3, e: &Vec3) -> Vec3 {
        let (ax, ay) = (v_air.x, v_air.y);
        let air_speed = libm::sqrtf(ax * ax + ay * ay);
        let (ux, uy) = (u.x, u.y);
        let u_speed = libm::sqrtf(ux * ux + uy * uy);
        if air_speed < 0.5 * self.min_speed
            || u_speed <= 0.0
            || ax * ux + ay * uy >= TURN_BEHIND_COS * air_speed * u_speed
        {
            return u;
        }
        let cross = ax * uy - ay * ux;
        let side = if cross.abs() > TURN_SIDE_SIN * air_speed * u_speed {
            cross
        } else {
            let by_error = ax * e.y - ay * e.x;
            if by_error != 0.0 { by_error } else { 1.0 }
        };
        let speed = u_speed.max(self.min_speed) / air_speed;
        let (px, py) = if side > 0.0 { (-ay, ax) } else { (ay, -ax) };
        Vec3::new(px * speed, py * speed, u.z)
    }
}

/// A command more than 120° from the air velocity (cosine below this) is turned into a 90° one.
/// Up to 120° the velocity loop's own response still turns at `amax·cos(θ/2)`, at least half
/// its rate; beyond, that rate falls to nothing as the command reaches straight behind.
pub const TURN_BEHIND_COS: f32 = -0.5;

/// Below this sine of the angle between the command and the reversed air velocity, the turn's
/// side is taken from the position error instead (a command straight behind has no side).
pub const TURN_SIDE_SIN: f32 = 0.1;

/// Time constant of the wind estimate's low-pass filter, s: long against the velocity loop's
/// `τv` (so a manoeuvre is not mistaken for wind) and short against a leg.
pub const WIND_TAU_S: f32 = 2.0;
/// The wind estimate is at most this fraction of `vmax` (a larger one would mean the model is
/// wrong, and no plan is made for such a wind).
pub const WIND_MAX_FRACTION: f32 = 0.8;

/// The onboard wind estimate: the vehicle's velocity loop follows the setpoint as an *air*
/// velocity through the lag `τv` (within `amax` and the speed band), so the core predicts the air
/// velocity from its own setpoints and takes the wind as the low-passed difference between the
/// measured ground velocity and that prediction:
///
/// ```text
/// v_air(k+1) = v_air(k) + T·sat_amax((u(k) − v_air(k))/τv), kept within [vmin, vmax]
/// ŵ(k+1)     = ŵ(k) + (T/τw)·((v̂(k+1) − v_air(k+1))_horizontal − ŵ(k)),   |ŵ| ≤ 0.8·vmax
/// ```
///
/// The prediction is a filter of the setpoints, so an error in it decays with `τv`; it needs no
/// airspeed sensor. While the prediction had to apply a limit (`amax`, `vmin`, `vmax`), and for
/// `2·τv` after, the estimate is held: there the prediction is only as good as the model of the
/// limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindObserver {
    air: Vec3,
    wind: Vec3,
    running: bool,
    /// Periods left before the estimate learns again after the velocity loop was at a limit.
    settle: u32,
}

impl Default for WindObserver {
    fn default() -> Self {
        Self::new()
    }
}

impl WindObserver {
    /// No estimate yet (calm).
    pub const fn new() -> Self {
        Self {
            air: ZERO3,
            wind: ZERO3,
            running: false,
            settle: 0,
        }
    }

    /// The current estimate, m/s (horizontal; zero until the first update).
    pub fn wind(&self) -> Vec3 {
        self.wind
    }

    /// One control period: the setpoint `u` sent last period and the ground velocity `v̂`
    /// measured now. The first update starts the air velocity at `v̂` (calm assumed).
    pub fn update(&mut self, u: &Vec3, ground: &Vec3, p: &VehicleProfile) {
        if !self.running {
            self.air = *ground;
            self.wind = ZERO3;
            self.running = true;
            return;
        }
        let tau_v = p.tau_v.max(1e-3);
        let mut saturated = false;
        let mut a = (u - self.air) / tau_v;
        let an = a.norm();
        if an > p.amax && an > 0.0 {
            a *= p.amax / an;
            saturated = true;
        }
        let mut air = self.air + a * p.period;
        let speed = air.norm();
        if !p.hover && speed < p.vmin && speed > 1e-6 {
            air *= p.vmin / speed;
            saturated = true;
        } else if speed > p.vmax && speed > 0.0 {
            air *= p.vmax / speed;
            saturated = true;
        }
        self.air = air;
        // While the velocity loop is at a limit, and for two τv after, the prediction is only as
        // good as the model of that limit: the estimate waits.
        if saturated {
            self.settle = libm::ceilf(2.0 * tau_v / p.period.max(1e-4)) as u32;
            return;
        }
        if self.settle > 0 {
            self.settle -= 1;
            return;
        }
        let mut seen = ground - air;
        seen.z = 0.0;
        let gain = (p.period / WIND_TAU_S).clamp(0.0, 1.0);
        let w = self.wind + (seen - self.wind) * gain;
        let limit = WIND_MAX_FRACTION * p.vmax;
        self.wind = if !is_finite3(&w) {
            ZERO3
        } else if w.norm() > limit {
            w * (limit / w.norm())
        } else {
            w
        };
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
