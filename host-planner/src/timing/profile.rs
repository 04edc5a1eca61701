//! Vehicle profiles as data: speed bounds, acceleration, tracker constants, altitude band, energy
//! model and endurance, read from TOML. Two profiles are built in (`fixed-wing`, the paper's
//! numbers, and `multirotor`); any other name is read as a file path.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::energy::EnergyModel;

const FIXED_WING: &str = include_str!("../../profiles/fixed-wing.toml");
const MULTIROTOR: &str = include_str!("../../profiles/multirotor.toml");

/// The names of the built-in profiles.
pub const BUILT_IN: [&str; 2] = ["fixed-wing", "multirotor"];

/// Why a profile could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    /// The file could not be read.
    #[error("vehicle profile {source_name}: cannot read: {error}")]
    Io {
        /// File path.
        source_name: String,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The TOML did not parse or had a missing, unknown or mistyped field.
    #[error("vehicle profile {source_name}: {message}")]
    Parse {
        /// File path or built-in name.
        source_name: String,
        /// The TOML parser's message (names the field and line).
        message: String,
    },
    /// A field holds an impossible value.
    #[error("vehicle profile {source_name}: field `{field}`: {problem}")]
    Invalid {
        /// File path or built-in name.
        source_name: String,
        /// The offending field, e.g. `vmin` or `energy.efficiency`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

/// How long the vehicle can fly: usable energy or flight time (exactly one of them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Endurance {
    /// Usable battery / fuel energy, J.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_j: Option<f64>,
    /// Flight time, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
}

/// Why a tour exceeds the vehicle's endurance.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EnduranceExceeded {
    /// Needs more energy than the vehicle carries.
    #[error("needs {needed_j:.0} J but the vehicle carries {limit_j:.0} J")]
    Energy {
        /// Energy the tour needs, J.
        needed_j: f64,
        /// Endurance limit, J.
        limit_j: f64,
    },
    /// Takes longer than the vehicle can fly.
    #[error("takes {needed_s:.1} s but the vehicle flies at most {limit_s:.1} s")]
    Time {
        /// Tour time, s.
        needed_s: f64,
        /// Endurance limit, s.
        limit_s: f64,
    },
}

impl Endurance {
    /// Checks a tour's time and energy against the limit.
    pub fn check(&self, time_s: f64, energy_j: f64) -> Result<(), EnduranceExceeded> {
        if let Some(limit_j) = self.energy_j
            && energy_j > limit_j
        {
            return Err(EnduranceExceeded::Energy {
                needed_j: energy_j,
                limit_j,
            });
        }
        if let Some(limit_s) = self.time_s
            && time_s > limit_s
        {
            return Err(EnduranceExceeded::Time {
                needed_s: time_s,
                limit_s,
            });
        }
        Ok(())
    }
}

/// One vehicle type (docs/method.md, Vehicles). All values SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleProfile {
    /// Profile name.
    pub name: String,
    /// Minimum airspeed, m/s (0 for a hover-capable vehicle).
    pub vmin: f64,
    /// Maximum airspeed, m/s.
    pub vmax: f64,
    /// Speed at launch, m/s.
    pub v0: f64,
    /// Maximum tangential acceleration and deceleration, m/s².
    pub amax: f64,
    /// Largest deviation from straight (degrees) that a node can be flown through without
    /// slowing to `vmin`.
    pub straight_tolerance_deg: f64,
    /// Tracker position time constant `τx`, s.
    pub tau_x: f64,
    /// Tracker velocity time constant `τv`, s.
    pub tau_v: f64,
    /// Control period `T`, s.
    pub period: f64,
    /// Lowest altitude layer, m.
    pub altitude_min: f64,
    /// Highest altitude layer, m.
    pub altitude_max: f64,
    /// Normal altitude, m.
    pub altitude_normal: f64,
    /// Power model.
    pub energy: EnergyModel,
    /// Endurance limit.
    pub endurance: Endurance,
}

impl VehicleProfile {
    /// Loads a built-in profile by name (`fixed-wing`, `multirotor`) or a TOML file by path.
    pub fn load(name_or_path: &str) -> Result<Self, ProfileError> {
        match name_or_path {
            "fixed-wing" => Self::from_toml(FIXED_WING, "fixed-wing"),
            "multirotor" => Self::from_toml(MULTIROTOR, "multirotor"),
            path => {
                let text =
                    std::fs::read_to_string(Path::new(path)).map_err(|error| ProfileError::Io {
                        source_name: path.to_string(),
                        error,
                    })?;
                Self::from_toml(&text, path)
            }
        }
    }

    /// The paper's fixed-wing profile.
    pub fn fixed_wing() -> Self {
        Self::from_toml(FIXED_WING, "fixed-wing").expect("built-in fixed-wing profile is valid")
    }

    /// The built-in hover-capable multirotor profile.
    pub fn multirotor() -> Self {
        Self::from_toml(MULTIROTOR, "multirotor").expect("built-in multirotor profile is valid")
    }

    /// Parses and validates a profile; `source_name` names it in errors.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ProfileError> {
        let p: VehicleProfile = toml::from_str(text).map_err(|e| ProfileError::Parse {
            source_name: source_name.to_string(),
            message: e.to_string(),
        })?;
        p.validate(source_name)?;
        Ok(p)
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self, source_name: &str) -> Result<(), ProfileError> {
        let bad = |field: &str, problem: String| ProfileError::Invalid {
            source_name: source_name.to_string(),
            field: field.to_string(),
            problem,
        };
        let scalars = [
            ("vmin", self.vmin),
            ("vmax", self.vmax),
            ("v0", self.v0),
            ("amax", self.amax),
            ("straight_tolerance_deg", self.straight_tolerance_deg),
            ("tau_x", self.tau_x),
            ("tau_v", self.tau_v),
            ("period", self.period),
            ("altitude_min", self.altitude_min),
            ("altitude_max", self.altitude_max),
            ("altitude_normal", self.altitude_normal),
        ];
        for (field, v) in scalars {
            if !v.is_finite() || v < 0.0 {
                return Err(bad(field, format!("must be finite and ≥ 0, got {v}")));
            }
        }
        for (field, v) in [
            ("vmax", self.vmax),
            ("amax", self.amax),
            ("tau_x", self.tau_x),
            ("tau_v", self.tau_v),
            ("period", self.period),
        ] {
            if v == 0.0 {
                return Err(bad(field, "must be > 0".to_string()));
            }
        }
        if self.vmin > self.vmax {
            return Err(bad(
                "vmin",
                format!("vmin {} exceeds vmax {}", self.vmin, self.vmax),
            ));
        }
        if self.v0 > self.vmax {
            return Err(bad(
                "v0",
                format!("v0 {} exceeds vmax {}", self.v0, self.vmax),
            ));
        }
        if self.straight_tolerance_deg >= 90.0 {
            return Err(bad(
                "straight_tolerance_deg",
                format!("must be < 90, got {}", self.straight_tolerance_deg),
            ));
        }
        if self.altitude_min > self.altitude_max {
            return Err(bad(
                "altitude_min",
                format!(
                    "altitude_min {} exceeds altitude_max {}",
                    self.altitude_min, self.altitude_max
                ),
            ));
        }
        if !(self.altitude_min..=self.altitude_max).contains(&self.altitude_normal) {
            return Err(bad(
                "altitude_normal",
                format!(
                    "{} is outside [altitude_min, altitude_max] = [{}, {}]",
                    self.altitude_normal, self.altitude_min, self.altitude_max
                ),
            ));
        }
        for (field, v) in self.energy.fields() {
            let name = format!("energy.{field}");
            if !v.is_finite() || v < 0.0 {
                return Err(bad(&name, format!("must be finite and ≥ 0, got {v}")));
            }
            if field == "efficiency" && (v == 0.0 || v > 1.0) {
                return Err(bad(&name, format!("must be in (0, 1], got {v}")));
            }
        }
        match (self.endurance.energy_j, self.endurance.time_s) {
            (None, None) => {
                return Err(bad(
                    "endurance",
                    "give exactly one of energy_j or time_s".to_string(),
                ));
            }
            (Some(_), Some(_)) => {
                return Err(bad(
                    "endurance",
                    "give exactly one of energy_j or time_s, not both".to_string(),
                ));
            }
            (Some(v), None) | (None, Some(v)) => {
                let field = if self.endurance.energy_j.is_some() {
                    "endurance.energy_j"
                } else {
                    "endurance.time_s"
                };
                if !v.is_finite() || v <= 0.0 {
                    return Err(bad(field, format!("must be finite and > 0, got {v}")));
                }
            }
        }
        self.check_derived(&bad)
    }

    /// Every field can be finite while what the planner computes from them overflows
    /// (`vmin = vmax = 1e200`: `rmin = vmin² / amax = ∞`; found by the `config` fuzz target's
    /// checks): such a profile is refused rather than planned with infinite turn radii, braking
    /// distances or power.
    fn check_derived(
        &self,
        bad: &dyn Fn(&str, String) -> ProfileError,
    ) -> Result<(), ProfileError> {
        let derived = [
            ("vmin", "rmin = vmin² / amax", self.rmin()),
            (
                "vmax",
                "the braking distance (vmax² − vmin²) / (2·amax)",
                self.braking_distance(),
            ),
            ("energy", "the power at vmin", self.power(self.vmin, 0.0)),
            (
                "energy",
                "the power at vmax and amax",
                self.power(self.vmax, self.amax),
            ),
        ];
        for (field, what, v) in derived {
            if !v.is_finite() {
                return Err(bad(
                    field,
                    format!("{what} overflows to {v}: far outside any vehicle's range"),
                ));
            }
        }
        Ok(())
    }

    /// Whether the vehicle can hover (`vmin = 0`): it may stop at turns and needs no road width.
    pub fn hover_capable(&self) -> bool {
        self.vmin == 0.0
    }

    /// Minimum turn radius `rmin = vmin² / amax`, m.
    pub fn rmin(&self) -> f64 {
        self.vmin * self.vmin / self.amax
    }

    /// Braking distance from `vmax` to `vmin`, `b1 = (vmax² − vmin²) / (2·amax)`, m.
    pub fn braking_distance(&self) -> f64 {
        (self.vmax * self.vmax - self.vmin * self.vmin) / (2.0 * self.amax)
    }

    /// Electrical power at airspeed `v` and tangential acceleration `a`, W.
    pub fn power(&self, v: f64, a: f64) -> f64 {
        self.energy.power(v, a, self.vmin)
    }

    /// Whether a node with turn angle `alpha` (π = straight through) is flown without slowing.
    pub fn is_straight_through(&self, alpha: f64) -> bool {
        std::f64::consts::PI - alpha <= self.straight_tolerance_deg.to_radians()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_profiles_load_with_the_papers_numbers() {
        let p = VehicleProfile::load("fixed-wing").unwrap();
        assert_eq!((p.vmin, p.vmax, p.v0, p.amax), (5.0, 10.0, 0.0, 10.0));
        assert_eq!((p.tau_x, p.tau_v, p.period), (0.25, 0.5, 0.01));
        assert_eq!(
            (p.altitude_min, p.altitude_max, p.altitude_normal),
            (25.0, 50.0, 30.0)
        );
        assert!((p.braking_distance() - 3.75).abs() < 1e-12);
        assert!((p.rmin() - 2.5).abs() < 1e-12);
        assert!(!p.hover_capable());
        assert!(VehicleProfile::load("multirotor").unwrap().hover_capable());
    }

    fn with(key: &str, value: &str) -> String {
        FIXED_WING
            .lines()
            .map(|l| {
                if l.split('=').next().map(str::trim) == Some(key) {
                    format!("{key} = {value}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    fn field_of(err: ProfileError) -> String {
        match err {
            ProfileError::Invalid { field, .. } => field,
            other => panic!("expected Invalid, got {other}"),
        }
    }

    #[test]
    fn invalid_profiles_are_refused_naming_the_field() {
        let cases = [
            ("vmin", "12.0", "vmin"),
            ("amax", "0.0", "amax"),
            ("tau_v", "-0.5", "tau_v"),
            ("altitude_normal", "60.0", "altitude_normal"),
            ("efficiency", "1.5", "energy.efficiency"),
            ("c2", "-1.0", "energy.c2"),
            ("energy_j", "0.0", "endurance.energy_j"),
        ];
        for (key, value, field) in cases {
            let err = VehicleProfile::from_toml(&with(key, value), "test.toml").unwrap_err();
            assert!(err.to_string().contains("test.toml"));
            assert_eq!(field_of(err), field, "{key} = {value}");
        }
    }

    /// Fields that are each finite but overflow what is computed from them (the `config` fuzz
    /// target's finiteness checks on an accepted profile).
    #[test]
    fn overflowing_derived_values_are_refused() {
        let huge = with("vmin", "1e200").replace("vmax = 10.0", "vmax = 1e200");
        let err = VehicleProfile::from_toml(&huge, "huge.toml").unwrap_err();
        assert!(err.to_string().contains("huge.toml"), "{err}");
        assert_eq!(field_of(err), "vmin");
        let tiny_amax = with("amax", "1e-310");
        assert_eq!(
            field_of(VehicleProfile::from_toml(&tiny_amax, "t.toml").unwrap_err()),
            "vmin"
        );
        let fast = with("vmax", "1e110");
        assert_eq!(
            field_of(VehicleProfile::from_toml(&fast, "f.toml").unwrap_err()),
            "energy"
        );
    }

    #[test]
    fn unknown_and_missing_fields_are_parse_errors_naming_them() {
        let typo = FIXED_WING.replace("vmax =", "v_max =");
        let msg = VehicleProfile::from_toml(&typo, "typo.toml")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("v_max") || msg.contains("vmax"), "{msg}");
        assert!(matches!(
            VehicleProfile::load("/nonexistent/profile.toml"),
            Err(ProfileError::Io { .. })
        ));
    }

    #[test]
    fn endurance_check_reports_what_is_exceeded() {
        let p = VehicleProfile::fixed_wing();
        assert!(p.endurance.check(100.0, 1000.0).is_ok());
        assert!(matches!(
            p.endurance.check(100.0, 1e9),
            Err(EnduranceExceeded::Energy { .. })
        ));
        let m = VehicleProfile::multirotor();
        assert!(matches!(
            m.endurance.check(1e5, 0.0),
            Err(EnduranceExceeded::Time { .. })
        ));
    }
}
