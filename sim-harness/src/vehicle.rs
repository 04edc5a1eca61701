//! The vehicle the core flies: a point mass whose air-relative velocity follows the core's
//! velocity setpoint through a first-order lag `τv`, with the profile's limits enforced at every
//! step.
//!
//! One step of length `T` (explicit Euler, as the paper's Eq. 4):
//!
//! ```text
//! a      = (v_cmd − v_air) / τv            desired acceleration of the air velocity
//! a      = a · min(1, amax / |a|)          |a| ≤ amax
//! fixed-wing: the component of a along v_air is raised so that |v_air| + T·a∥ ≥ vmin
//! v_air' = v_air + T·a, then scaled down radially if |v_air'| > vmax
//! x'     = x + T·(v_air + w)               ground velocity = air velocity + wind
//! ```
//!
//! Raising `a∥` towards zero only shrinks `|a|`, and the radial scale-down is the projection
//! onto the convex ball `|v| ≤ vmax`, which never lengthens the step; so both limits hold
//! exactly (up to rounding) at every step. The limits apply to the air-relative velocity: that
//! is what a wing stalls or overspeeds on. The ground speed is `|v_air + w|`.

use crate::math::{V3, add, dot, norm, scale, sub};

/// Dynamic limits and time constants of one vehicle type, in SI units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VehicleLimits {
    /// Minimum airspeed, m/s (0 for a hover-capable vehicle).
    pub vmin: f64,
    /// Maximum airspeed, m/s.
    pub vmax: f64,
    /// Maximum acceleration magnitude, m/s².
    pub amax: f64,
    /// Velocity time constant `τv`, s.
    pub tau_v: f64,
    /// Whether the vehicle may hover (`|v| < vmin` allowed); a fixed-wing may not.
    pub hover: bool,
}

impl VehicleLimits {
    /// The paper's fixed-wing vehicle (Section 4.1): 5–10 m/s, 10 m/s², `τv` = 0.5 s.
    pub const FIXED_WING: Self = Self {
        vmin: 5.0,
        vmax: 10.0,
        amax: 10.0,
        tau_v: 0.5,
        hover: false,
    };

    /// The effective lower speed bound: `vmin` for a fixed-wing, 0 when hovering is allowed.
    pub fn min_speed(&self) -> f64 {
        if self.hover { 0.0 } else { self.vmin }
    }
}

/// The true state of one vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleState {
    /// True position, ENU metres from the mission origin.
    pub position: V3,
    /// Air-relative velocity, m/s.
    pub air_velocity: V3,
    /// Acceleration applied during the last step, m/s² (for limit checks).
    pub last_acceleration: V3,
}

impl VehicleState {
    /// A vehicle at `position` flying `air_velocity` (clamped into the speed band; a fixed-wing
    /// given a zero velocity is started at `vmin` along `heading`, a unit vector).
    pub fn new(position: V3, air_velocity: V3, heading: V3, limits: &VehicleLimits) -> Self {
        let speed = norm(air_velocity);
        let lo = limits.min_speed();
        let v = if speed > limits.vmax {
            scale(air_velocity, limits.vmax / speed)
        } else if speed < lo {
            if speed > 1e-9 {
                scale(air_velocity, lo / speed)
            } else {
                scale(heading, lo)
            }
        } else {
            air_velocity
        };
        Self {
            position,
            air_velocity: v,
            last_acceleration: [0.0; 3],
        }
    }

    /// Ground velocity for a given wind.
    #[inline]
    pub fn ground_velocity(&self, wind: V3) -> V3 {
        add(self.air_velocity, wind)
    }

    /// Advances one period `dt` with velocity setpoint `command` (ground-frame, from the core)
    /// and local wind `wind`.
    #[inline]
    pub fn step(&mut self, command: V3, wind: V3, dt: f64, limits: &VehicleLimits) {
        let v = self.air_velocity;
        // Ground motion uses the velocity at the start of the step (explicit Euler, Eq. 4).
        self.position = add(self.position, scale(add(v, wind), dt));

        let mut a = scale(sub(command, v), 1.0 / limits.tau_v);
        let an2 = dot(a, a);
        if an2 > limits.amax * limits.amax {
            a = scale(a, limits.amax / an2.sqrt());
        }
        let mut v_new = add(v, scale(a, dt));
        let s2 = dot(v_new, v_new);
        if !limits.hover && s2 < limits.vmin * limits.vmin {
            // Too slow: raise the along-velocity component of `a` just enough (this shortens
            // `a`, so |a| ≤ amax still holds) that the speed stays at vmin.
            let speed = norm(v);
            if speed > 1e-12 {
                let u = scale(v, 1.0 / speed);
                let a_par = dot(a, u);
                let floor = (limits.vmin - speed) / dt; // ≤ 0 while speed ≥ vmin
                if a_par < floor {
                    a = add(a, scale(u, floor - a_par));
                }
                v_new = add(v, scale(a, dt));
            }
        }
        let s2 = dot(v_new, v_new);
        if s2 > limits.vmax * limits.vmax {
            v_new = scale(v_new, limits.vmax / s2.sqrt());
        }
        self.last_acceleration = scale(sub(v_new, v), 1.0 / dt);
        self.air_velocity = v_new;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.01;

    #[test]
    fn first_order_lag_reaches_the_command() {
        let lim = VehicleLimits {
            amax: 1e9,
            ..VehicleLimits::FIXED_WING
        };
        let mut s = VehicleState::new([0.0; 3], [6.0, 0.0, 0.0], [1.0, 0.0, 0.0], &lim);
        for _ in 0..50 {
            s.step([8.0, 0.0, 0.0], [0.0; 3], DT, &lim);
        }
        // After one τv (0.5 s) the lag has covered 1 − (1 − T/τv)^50 ≈ 63.6 % of the step.
        let frac = (s.air_velocity[0] - 6.0) / 2.0;
        assert!(
            (frac - (1.0 - (1.0f64 - DT / 0.5).powi(50))).abs() < 1e-9,
            "{frac}"
        );
    }

    #[test]
    fn fixed_wing_never_slows_below_vmin_nor_exceeds_limits() {
        let lim = VehicleLimits::FIXED_WING;
        let mut s = VehicleState::new([0.0; 3], [10.0, 0.0, 0.0], [1.0, 0.0, 0.0], &lim);
        // Command a full reversal and a standstill: the wing must turn at ≥ vmin.
        for k in 0..2000 {
            let cmd = if k < 1000 {
                [-10.0, 0.0, 0.0]
            } else {
                [0.0, 0.0, 0.0]
            };
            s.step(cmd, [0.0; 3], DT, &lim);
            let sp = norm(s.air_velocity);
            assert!(
                sp >= lim.vmin - 1e-9 && sp <= lim.vmax + 1e-9,
                "speed {sp} at {k}"
            );
            assert!(
                norm(s.last_acceleration) <= lim.amax * (1.0 + 1e-9),
                "accel at {k}"
            );
        }
    }

    #[test]
    fn hover_vehicle_can_stop() {
        let lim = VehicleLimits {
            vmin: 0.0,
            hover: true,
            ..VehicleLimits::FIXED_WING
        };
        let mut s = VehicleState::new([0.0; 3], [5.0, 0.0, 0.0], [1.0, 0.0, 0.0], &lim);
        for _ in 0..1000 {
            s.step([0.0; 3], [0.0; 3], DT, &lim);
        }
        assert!(norm(s.air_velocity) < 1e-6);
    }

    #[test]
    fn wind_drifts_ground_track() {
        let lim = VehicleLimits::FIXED_WING;
        let mut s = VehicleState::new([0.0; 3], [5.0, 0.0, 0.0], [1.0, 0.0, 0.0], &lim);
        for _ in 0..100 {
            s.step([5.0, 0.0, 0.0], [0.0, 2.0, 0.0], DT, &lim);
        }
        assert!((s.position[0] - 5.0).abs() < 1e-9 && (s.position[1] - 2.0).abs() < 1e-9);
    }
}
