//! A known mean wind: ground speed from the wind triangle, and the wind and obstacle allowances
//! `w_k`, `o_k` of Eq. (5) (docs/method.md, Allocation objective).

use serde::{Deserialize, Serialize};

/// The strongest wind accepted, m/s (a hurricane's; no small UAV flies in it, and the wind
/// triangle stays well inside `f64`).
pub const MAX_SPEED_MPS: f64 = 100.0;

/// A steady horizontal wind. `from_deg` is the meteorological direction the wind blows *from*,
/// degrees clockwise from north (a north wind, 0°, blows towards the south).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    /// Wind speed, m/s.
    pub speed: f64,
    /// Direction the wind comes from, degrees clockwise from north.
    pub from_deg: f64,
}

impl Wind {
    /// No wind.
    pub const CALM: Wind = Wind {
        speed: 0.0,
        from_deg: 0.0,
    };

    /// Checks that the speed is a number in [0, [`MAX_SPEED_MPS`]] and the direction one in
    /// [0, 360).
    pub fn validate(&self) -> Result<(), WindError> {
        if !(self.speed.is_finite() && (0.0..=MAX_SPEED_MPS).contains(&self.speed)) {
            return Err(WindError::Speed(self.speed));
        }
        if !(self.from_deg.is_finite() && (0.0..360.0).contains(&self.from_deg)) {
            return Err(WindError::Direction(self.from_deg));
        }
        Ok(())
    }

    /// Whether the wind speed is zero.
    pub fn is_calm(&self) -> bool {
        self.speed == 0.0
    }

    /// The velocity of the air mass in local ENU, m/s (`[east, north]`).
    pub fn velocity(&self) -> [f64; 2] {
        let r = self.from_deg.to_radians();
        [-self.speed * r.sin(), -self.speed * r.cos()]
    }

    /// Ground speed along the unit track direction `dir` when flying at airspeed `airspeed` with
    /// the heading that keeps the vehicle on track (the wind triangle):
    /// `vg = w·d + sqrt(va² − (w × d)²)`. `None` when the crosswind exceeds the airspeed or the
    /// headwind stops the vehicle: the track cannot be flown in that direction.
    pub fn ground_speed(&self, airspeed: f64, dir: [f64; 2]) -> Option<f64> {
        if self.is_calm() {
            return (airspeed > 0.0).then_some(airspeed);
        }
        let w = self.velocity();
        let along = w[0] * dir[0] + w[1] * dir[1];
        let cross = w[0] * dir[1] - w[1] * dir[0];
        let disc = airspeed * airspeed - cross * cross;
        if disc < 0.0 {
            return None;
        }
        let vg = along + disc.sqrt();
        (vg > 1e-6).then_some(vg)
    }

    /// The airspeed needed to make ground speed `ground` along the unit track `dir`.
    pub fn airspeed_for(&self, ground: f64, dir: [f64; 2]) -> f64 {
        let w = self.velocity();
        (ground * dir[0] - w[0]).hypot(ground * dir[1] - w[1])
    }
}

/// A wind whose speed or direction is out of range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum WindError {
    /// The speed is not a number of m/s in [0, [`MAX_SPEED_MPS`]].
    #[error("wind speed {0:?}: must be a number of m/s in [0, {MAX_SPEED_MPS}]")]
    Speed(f64),
    /// The direction is not a number of degrees in [0, 360).
    #[error("wind direction {0:?}: must be a number of degrees in [0, 360)")]
    Direction(f64),
}

/// Why a `SPEED,FROM_DEG` text is not a wind. The message quotes the text and, unlike most
/// errors of the planner, includes the reason itself: command-line parsers print only the
/// message, not its sources.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseWindError {
    /// Not two comma-separated fields.
    #[error("`{0}`: expected SPEED,FROM_DEG (m/s, degrees clockwise from north; e.g. 4,270)")]
    Shape(String),
    /// The speed field is not a number.
    #[error("`{text}`: wind speed `{field}` is not a number")]
    Speed {
        /// The whole text.
        text: String,
        /// The speed field.
        field: String,
    },
    /// The direction field is not a number.
    #[error("`{text}`: wind direction `{field}` is not a number")]
    Direction {
        /// The whole text.
        text: String,
        /// The direction field.
        field: String,
    },
    /// Two numbers, but not a wind.
    #[error("`{text}`: {reason}")]
    OutOfRange {
        /// The whole text.
        text: String,
        /// What is out of range.
        reason: WindError,
    },
}

impl std::str::FromStr for Wind {
    type Err = ParseWindError;

    /// Parses `SPEED,FROM_DEG` (m/s; the direction the wind blows from, degrees clockwise from
    /// north), the form of every `--wind` option.
    fn from_str(s: &str) -> Result<Self, ParseWindError> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let [a, b] = parts[..] else {
            return Err(ParseWindError::Shape(s.to_string()));
        };
        let speed: f64 = a.parse().map_err(|_| ParseWindError::Speed {
            text: s.to_string(),
            field: a.to_string(),
        })?;
        let from_deg: f64 = b.parse().map_err(|_| ParseWindError::Direction {
            text: s.to_string(),
            field: b.to_string(),
        })?;
        let w = Wind { speed, from_deg };
        w.validate().map_err(|reason| ParseWindError::OutOfRange {
            text: s.to_string(),
            reason,
        })?;
        Ok(w)
    }
}

impl std::fmt::Display for Wind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} m/s from {}°", self.speed, self.from_deg)
    }
}

/// The per-vehicle allowances of Eq. (5) (docs/method.md, Allocation objective), added to a tour's
/// travel time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Allowances {
    /// `w_k`: time added by the known wind (the tour's time in wind minus its calm time), s.
    /// Negative when the wind helps overall.
    pub wind_s: f64,
    /// `o_k`: time reserved for detours around unexpected obstacles, s.
    pub obstacles_s: f64,
}

/// Computes `w_k` and `o_k` for one tour. `calm_s` and `windy_s` are the tour's travel times
/// without and with the wind (sums of the two travel-time matrices along the tour);
/// `obstacle_fraction` is the reserve for unexpected obstacles as a fraction of the windy time
/// (the paper gives no number; the planner's configuration supplies it, e.g. 0.1).
pub fn allowances(calm_s: f64, windy_s: f64, obstacle_fraction: f64) -> Allowances {
    Allowances {
        wind_s: windy_s - calm_s,
        obstacles_s: obstacle_fraction.max(0.0) * windy_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headwind_tailwind_and_crosswind_follow_the_wind_triangle() {
        // A west wind (from 270°) blows towards the east.
        let w = Wind {
            speed: 3.0,
            from_deg: 270.0,
        };
        let east = [1.0, 0.0];
        let north = [0.0, 1.0];
        assert!((w.ground_speed(10.0, east).unwrap() - 13.0).abs() < 1e-9);
        assert!((w.ground_speed(10.0, [-1.0, 0.0]).unwrap() - 7.0).abs() < 1e-9);
        let cross = w.ground_speed(10.0, north).unwrap();
        assert!((cross - 91f64.sqrt()).abs() < 1e-9);
        assert!((w.airspeed_for(cross, north) - 10.0).abs() < 1e-9);
        assert!(Wind::CALM.ground_speed(10.0, east) == Some(10.0));
    }

    #[test]
    fn a_wind_stronger_than_the_vehicle_makes_tracks_unflyable() {
        let w = Wind {
            speed: 12.0,
            from_deg: 0.0,
        };
        assert!(w.ground_speed(10.0, [0.0, 1.0]).is_none(), "into the wind");
        assert!(w.ground_speed(10.0, [1.0, 0.0]).is_none(), "crosswind");
        assert!(w.ground_speed(10.0, [0.0, -1.0]).is_some(), "downwind");
    }

    #[test]
    fn parses_speed_and_direction_and_refuses_the_rest() {
        let w: Wind = "4, 270".parse().unwrap();
        assert_eq!(
            w,
            Wind {
                speed: 4.0,
                from_deg: 270.0
            }
        );
        assert_eq!(w.to_string(), "4 m/s from 270°");
        for (bad, says) in [
            ("abc", "SPEED,FROM_DEG"),
            ("4", "SPEED,FROM_DEG"),
            ("4,270,1", "SPEED,FROM_DEG"),
            ("x,270", "speed `x`"),
            ("4,west", "direction `west`"),
            ("-1,90", "m/s in [0, 100]"),
            ("inf,90", "m/s in [0, 100]"),
            ("101,90", "m/s in [0, 100]"),
            ("4,NaN", "direction"),
            ("4,1e30", "degrees in [0, 360)"),
            ("4,360", "degrees in [0, 360)"),
            ("4,-90", "degrees in [0, 360)"),
        ] {
            let e = bad.parse::<Wind>().unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn allowances_are_the_wind_delta_and_a_fraction() {
        let a = allowances(100.0, 112.0, 0.1);
        assert!((a.wind_s - 12.0).abs() < 1e-12);
        assert!((a.obstacles_s - 11.2).abs() < 1e-12);
    }
}
