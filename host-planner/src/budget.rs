//! Error budget (docs/method.md, Error budget): the obstacle buffer `et1` and the road width
//! `et2(α)`.
//!
//! Every error source of the paper's Section 2.1 becomes metres; their sum `et1` pads every
//! obstacle before the Voronoi stage. The defaults are the paper's numbers and give
//! `et1 = 2·3 + 2·2 + 3·1.25 = 13.75 m` (the paper's captions say 13.53 m, its text 13.75 m: we
//! compute from the parameters).

use serde::{Deserialize, Serialize};
use std::fmt;

/// Parameters of the error budget (TOML section `[budget]`); defaults are the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BudgetParams {
    /// GPS error of the photograph's geo-referencing, metres (paper: 2 m).
    pub e_gps_ref_m: f64,
    /// Multiplier on the geo-referencing error `Nph` (paper: 3).
    pub n_ph: f64,
    /// GPS circular error probable of the vehicle, metres (paper: 2 m).
    pub e_gps_m: f64,
    /// Multiplier on the vehicle position error `Npo` (paper: 2).
    pub n_po: f64,
    /// Wind gust acceleration `a_w`, m/s² (paper: 0.1).
    pub wind_accel_mps2: f64,
    /// Distance over which the gust acts uncorrected `d`, metres (paper: 50).
    pub wind_distance_m: f64,
    /// Cruise speed used for the gust exposure time `d / vmax`, m/s (paper: 10).
    pub vmax_mps: f64,
    /// Safety factor on the gust drift `S_w` (paper: 3).
    pub wind_safety: f64,
    /// Per-pass obstacle detection rate (paper: 83.2 %); reported as a miss probability only.
    pub detection_rate: f64,
    /// Number of detection passes `n` fused; the miss probability is `(1 - rate)^n`.
    pub detection_passes: u32,
    /// Corner detection error on curved boundaries (paper: 3.24 %); reported only, because the
    /// polygons are made to contain the obstacle.
    pub corner_error: f64,
}

impl Default for BudgetParams {
    fn default() -> Self {
        BudgetParams {
            e_gps_ref_m: 2.0,
            n_ph: 3.0,
            e_gps_m: 2.0,
            n_po: 2.0,
            wind_accel_mps2: 0.1,
            wind_distance_m: 50.0,
            vmax_mps: 10.0,
            wind_safety: 3.0,
            detection_rate: 0.832,
            detection_passes: 1,
            corner_error: 0.0324,
        }
    }
}

/// The evaluated error budget: each distance term in metres and the reported probabilities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorBudget {
    /// Map / photograph error `e_map = e_gps_ref · Nph`, metres.
    pub e_map_m: f64,
    /// Vehicle position error `e_pos = e_gps · Npo`, metres.
    pub e_pos_m: f64,
    /// Wind drift `e_wind = S_w · ½ a_w (d / vmax)²`, metres.
    pub e_wind_m: f64,
    /// Probability that an obstacle is missed by every detection pass (reported, not a distance).
    pub p_miss: f64,
    /// Corner detection error fraction (reported, not a distance).
    pub corner_error: f64,
}

/// A bad budget parameter (negative, non-finite or zero where it divides).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("budget parameter `{field}` = {value} is invalid: {why}")]
pub struct BudgetError {
    /// The TOML field name.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong with it.
    pub why: &'static str,
}

impl ErrorBudget {
    /// Evaluates the budget from its parameters; refuses negative or non-finite values.
    pub fn new(p: &BudgetParams) -> Result<Self, BudgetError> {
        let check = |field: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(BudgetError {
                    field,
                    value,
                    why: "must be finite and non-negative",
                })
            }
        };
        check("e_gps_ref_m", p.e_gps_ref_m)?;
        check("n_ph", p.n_ph)?;
        check("e_gps_m", p.e_gps_m)?;
        check("n_po", p.n_po)?;
        check("wind_accel_mps2", p.wind_accel_mps2)?;
        check("wind_distance_m", p.wind_distance_m)?;
        check("wind_safety", p.wind_safety)?;
        check("corner_error", p.corner_error)?;
        if !(p.vmax_mps.is_finite() && p.vmax_mps > 0.0) {
            return Err(BudgetError {
                field: "vmax_mps",
                value: p.vmax_mps,
                why: "must be finite and positive",
            });
        }
        if !(0.0..=1.0).contains(&p.detection_rate) {
            return Err(BudgetError {
                field: "detection_rate",
                value: p.detection_rate,
                why: "must be within [0, 1]",
            });
        }
        let t = p.wind_distance_m / p.vmax_mps;
        Ok(ErrorBudget {
            e_map_m: p.e_gps_ref_m * p.n_ph,
            e_pos_m: p.e_gps_m * p.n_po,
            e_wind_m: p.wind_safety * 0.5 * p.wind_accel_mps2 * t * t,
            p_miss: (1.0 - p.detection_rate).powi(p.detection_passes as i32),
            corner_error: p.corner_error,
        })
    }

    /// The total buffer distance `et1 = e_map + e_pos + e_wind`, metres.
    pub fn et1(&self) -> f64 {
        self.e_map_m + self.e_pos_m + self.e_wind_m
    }
}

impl Default for ErrorBudget {
    fn default() -> Self {
        ErrorBudget::new(&BudgetParams::default()).expect("the paper's defaults are valid")
    }
}

impl fmt::Display for ErrorBudget {
    /// A printable breakdown, one source per line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error budget (metres):")?;
        writeln!(f, "  map / photograph  e_map  = {:>7.3}", self.e_map_m)?;
        writeln!(f, "  vehicle position  e_pos  = {:>7.3}", self.e_pos_m)?;
        writeln!(f, "  wind gust         e_wind = {:>7.3}", self.e_wind_m)?;
        writeln!(f, "  total             et1    = {:>7.3}", self.et1())?;
        writeln!(
            f,
            "  (reported) missed-obstacle probability {:.4}, corner error {:.2} %",
            self.p_miss,
            self.corner_error * 100.0
        )
    }
}

/// Road width `et2(α)` a vehicle needs at a node where it turns by the angle `α` between the two
/// edges (`α = π` straight through, `α → 0` a U-turn), after the prior work's Fig. 6
/// (docs/method.md, Road width et2): `et2 = b1 + b2`, `b1 = (vmax² − vmin²)/(2·amax)` (braking to
/// `vmin`), `b2 = rmin·(csc(α/2) − 1)`, `rmin = vmin²/amax`.
///
/// * The paper reports `3.75 + 0.29 = 4.04 m` for `α = 120°` with the fixed-wing profile
///   (`vmin` 5, `vmax` 10, `amax` 10); the formula gives `b2 = 2.5·(csc 60° − 1) = 0.387 m`, so
///   `et2 = 4.137 m`. We implement the formula.
/// * `b2` diverges as `α → 0`; a U-turn instead needs room for a turn circle, `b1 + 2·rmin`.
///   We cap `b2` at `2·rmin` (reached at `α = 2·asin(1/3) ≈ 38.9°`): any sharper turn can be flown
///   as the turn circle, and `α = 0` gives exactly the U-turn value.
/// * A hover-capable vehicle (`vmin = 0`) stops and turns in place: `et2 = 0`.
///
/// Angles outside `[0, π]` are clamped into it.
pub fn et2(alpha: f64, vmin: f64, vmax: f64, amax: f64) -> f64 {
    if vmin <= 0.0 {
        return 0.0;
    }
    let alpha = alpha.clamp(0.0, std::f64::consts::PI);
    let b1 = ((vmax * vmax - vmin * vmin) / (2.0 * amax)).max(0.0);
    let rmin = vmin * vmin / amax;
    let half = 0.5 * alpha;
    let b2 = if half.sin() <= 1.0 / 3.0 {
        2.0 * rmin
    } else {
        (rmin * (1.0 / half.sin() - 1.0)).min(2.0 * rmin)
    };
    b1 + b2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_give_the_papers_13_75_m() {
        let b = ErrorBudget::default();
        assert!((b.e_map_m - 6.0).abs() < 1e-12);
        assert!((b.e_pos_m - 4.0).abs() < 1e-12);
        assert!((b.e_wind_m - 3.75).abs() < 1e-12);
        assert!((b.et1() - 13.75).abs() < 1e-12);
        assert!((b.p_miss - 0.168).abs() < 1e-12);
        assert!(b.to_string().contains("13.750"));
    }

    #[test]
    fn et2_at_120_degrees_is_the_formula_not_the_papers_0_29() {
        let a = 120f64.to_radians();
        let v = et2(a, 5.0, 10.0, 10.0);
        assert!((v - (3.75 + 2.5 * (1.0 / 60f64.to_radians().sin() - 1.0))).abs() < 1e-12);
        assert!((v - 4.137).abs() < 1e-3);
    }

    #[test]
    fn u_turn_needs_a_turn_circle_and_hover_needs_nothing() {
        assert!((et2(0.0, 5.0, 10.0, 10.0) - (3.75 + 5.0)).abs() < 1e-12);
        assert!((et2(0.3, 5.0, 10.0, 10.0) - (3.75 + 5.0)).abs() < 1e-12);
        assert_eq!(et2(0.5, 0.0, 10.0, 10.0), 0.0);
        // Monotone: sharper turns never need less room.
        let mut last = f64::INFINITY;
        for i in 0..=180 {
            let v = et2((i as f64).to_radians(), 5.0, 10.0, 10.0);
            assert!(v <= last + 1e-12);
            last = v;
        }
    }

    #[test]
    fn negative_parameter_is_refused_by_name() {
        let p = BudgetParams {
            e_gps_m: -1.0,
            ..BudgetParams::default()
        };
        assert_eq!(ErrorBudget::new(&p).unwrap_err().field, "e_gps_m");
    }
}
