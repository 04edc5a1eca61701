//! Energy models: electrical power as a function of airspeed and tangential acceleration.
//!
//! Both models compute an aerodynamic shaft power `P_aero(v)`, add the kinetic term `m·a·v`
//! (negative while braking: no regeneration, so the shaft power is clamped at zero), divide by a
//! drive-train efficiency and add a constant avionics load:
//! `P(v, a) = max(0, P_aero(v) + m·a·v) / efficiency + avionics`.

use serde::{Deserialize, Serialize};

/// A vehicle's power model (TOML table `[energy]`, selected by `model = "..."`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum EnergyModel {
    /// Fixed wing: parasitic plus induced drag power, `P_aero = c1·v³ + c2/v`.
    FixedWing {
        /// Vehicle mass, kg.
        mass_kg: f64,
        /// Parasitic coefficient `½·ρ·CD0·S`, W/(m/s)³.
        c1: f64,
        /// Induced coefficient `2W²/(ρ·S·π·e·AR)`, W·m/s.
        c2: f64,
        /// Drive-train efficiency in (0, 1].
        efficiency: f64,
        /// Constant avionics and payload power, W.
        avionics_w: f64,
    },
    /// Rotary wing: blade profile, induced and parasite power (Zeng, Xu & Zhang 2019).
    Rotary {
        /// Vehicle mass, kg.
        mass_kg: f64,
        /// Blade profile power in hover `P0`, W.
        blade_profile_w: f64,
        /// Induced power in hover `Pi`, W.
        induced_hover_w: f64,
        /// Rotor blade tip speed `U`, m/s.
        tip_speed: f64,
        /// Mean rotor induced velocity in hover `v_h`, m/s.
        hover_induced_velocity: f64,
        /// Fuselage drag ratio `d0`.
        fuselage_drag_ratio: f64,
        /// Rotor solidity `s`.
        rotor_solidity: f64,
        /// Air density `ρ`, kg/m³.
        air_density: f64,
        /// Rotor disc area `A`, m².
        rotor_disc_area: f64,
        /// Drive-train efficiency in (0, 1].
        efficiency: f64,
        /// Constant avionics and payload power, W.
        avionics_w: f64,
    },
}

impl EnergyModel {
    /// Electrical power, W, at airspeed `v` (m/s) and tangential acceleration `a` (m/s²).
    /// `vmin` is the vehicle's minimum speed: a fixed wing's induced term is evaluated at no less
    /// than `vmin` (below it the vehicle is on its launch ramp).
    pub fn power(&self, v: f64, a: f64, vmin: f64) -> f64 {
        let v = v.max(0.0);
        match *self {
            EnergyModel::FixedWing {
                mass_kg,
                c1,
                c2,
                efficiency,
                avionics_w,
            } => {
                let vi = v.max(vmin).max(1e-3);
                let aero = c1 * v * v * v + c2 / vi;
                (aero + mass_kg * a * v).max(0.0) / efficiency + avionics_w
            }
            EnergyModel::Rotary {
                mass_kg,
                blade_profile_w,
                induced_hover_w,
                tip_speed,
                hover_induced_velocity,
                fuselage_drag_ratio,
                rotor_solidity,
                air_density,
                rotor_disc_area,
                efficiency,
                avionics_w,
            } => {
                let v2 = v * v;
                let vh2 = hover_induced_velocity * hover_induced_velocity;
                let blade = blade_profile_w * (1.0 + 3.0 * v2 / (tip_speed * tip_speed));
                let induced = induced_hover_w
                    * ((1.0 + v2 * v2 / (4.0 * vh2 * vh2)).sqrt() - v2 / (2.0 * vh2))
                        .max(0.0)
                        .sqrt();
                let parasite = 0.5
                    * fuselage_drag_ratio
                    * air_density
                    * rotor_solidity
                    * rotor_disc_area
                    * v2
                    * v;
                (blade + induced + parasite + mass_kg * a * v).max(0.0) / efficiency + avionics_w
            }
        }
    }

    /// The named numeric parameters, for validation (`energy.<name>`).
    pub(crate) fn fields(&self) -> Vec<(&'static str, f64)> {
        match *self {
            EnergyModel::FixedWing {
                mass_kg,
                c1,
                c2,
                efficiency,
                avionics_w,
            } => vec![
                ("mass_kg", mass_kg),
                ("c1", c1),
                ("c2", c2),
                ("efficiency", efficiency),
                ("avionics_w", avionics_w),
            ],
            EnergyModel::Rotary {
                mass_kg,
                blade_profile_w,
                induced_hover_w,
                tip_speed,
                hover_induced_velocity,
                fuselage_drag_ratio,
                rotor_solidity,
                air_density,
                rotor_disc_area,
                efficiency,
                avionics_w,
            } => vec![
                ("mass_kg", mass_kg),
                ("blade_profile_w", blade_profile_w),
                ("induced_hover_w", induced_hover_w),
                ("tip_speed", tip_speed),
                ("hover_induced_velocity", hover_induced_velocity),
                ("fuselage_drag_ratio", fuselage_drag_ratio),
                ("rotor_solidity", rotor_solidity),
                ("air_density", air_density),
                ("rotor_disc_area", rotor_disc_area),
                ("efficiency", efficiency),
                ("avionics_w", avionics_w),
            ],
        }
    }

    /// Energy, J, of a constant-acceleration phase from speed `v_start` to `v_end` over `dt`
    /// seconds (Simpson's rule on 16 intervals; exact for a cruise phase).
    pub fn phase_energy(&self, v_start: f64, v_end: f64, dt: f64, vmin: f64) -> f64 {
        if dt <= 0.0 {
            return 0.0;
        }
        let a = (v_end - v_start) / dt;
        if a == 0.0 {
            return self.power(v_start, 0.0, vmin) * dt;
        }
        const N: usize = 16;
        let h = dt / N as f64;
        let mut sum = 0.0;
        for k in 0..=N {
            let w = if k == 0 || k == N {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sum += w * self.power(v_start + a * h * k as f64, a, vmin);
        }
        sum * h / 3.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed() -> EnergyModel {
        EnergyModel::FixedWing {
            mass_kg: 2.0,
            c1: 0.0092,
            c2: 62.0,
            efficiency: 0.5,
            avionics_w: 5.0,
        }
    }

    #[test]
    fn fixed_wing_cruise_power_matches_hand_computation() {
        // (0.0092·1000 + 62/10) / 0.5 + 5 = 35.8 W.
        assert!((fixed().power(10.0, 0.0, 5.0) - 35.8).abs() < 1e-9);
    }

    #[test]
    fn braking_never_draws_negative_shaft_power_and_accelerating_costs_more() {
        let m = fixed();
        assert!((m.power(10.0, -100.0, 5.0) - 5.0).abs() < 1e-9);
        assert!(m.power(8.0, 10.0, 5.0) > m.power(8.0, 0.0, 5.0));
    }

    #[test]
    fn phase_energy_of_a_ramp_includes_the_kinetic_energy() {
        let m = EnergyModel::FixedWing {
            mass_kg: 2.0,
            c1: 0.0,
            c2: 0.0,
            efficiency: 1.0,
            avionics_w: 0.0,
        };
        // ½·2·(10² − 5²) = 75 J.
        assert!((m.phase_energy(5.0, 10.0, 0.5, 5.0) - 75.0).abs() < 1e-6);
    }

    #[test]
    fn rotary_hover_power_is_blade_plus_induced() {
        let m = EnergyModel::Rotary {
            mass_kg: 2.0,
            blade_profile_w: 79.86,
            induced_hover_w: 88.63,
            tip_speed: 120.0,
            hover_induced_velocity: 4.03,
            fuselage_drag_ratio: 0.6,
            rotor_solidity: 0.05,
            air_density: 1.225,
            rotor_disc_area: 0.503,
            efficiency: 1.0,
            avionics_w: 0.0,
        };
        assert!((m.power(0.0, 0.0, 0.0) - (79.86 + 88.63)).abs() < 1e-9);
    }
}
