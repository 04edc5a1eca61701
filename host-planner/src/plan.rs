//! The whole plan, `sortie plan` as a library call: map → budget → roadmap → targets → travel
//! times → allocation and tours → timed schedules → deconfliction → contingencies → blobs and
//! exports. [`plan`] computes everything in memory; [`output::write`] writes the directory.
//!
//! Determinism: the same inputs and seed give byte-identical blobs and `report.json`. Wall-clock
//! stage times are kept out of the report, in `timings.json`.

mod error;
pub mod fleet;
pub mod fly;
mod inputs;
pub mod output;
mod pipeline;
pub mod report;
mod request;
pub mod stages;
pub mod verify;
#[cfg(test)]
mod wind_tests;

pub use error::{PlanError, Refusal};
pub use inputs::{InputError, Inputs};
pub use pipeline::{Plan, compute, plan};
pub use request::{Division, Objective, PlanInputs, ProfileSpec, UnknownName, WIND_CHECK_RUNS};
pub use stages::{NoProgress, Progress, Stage};

use serde::{Deserialize, Serialize};

use crate::timing::wind::Wind;

/// The `[plan]` section of the TOML configuration (every field optional).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanParams {
    /// Horizontal separation between our vehicles, m. Default `2 · (e_pos + e_wind + vmax·τx)`:
    /// each vehicle may be off its schedule by its position error, the wind allowance and the
    /// tracker's lag at full speed.
    pub separation_m: Option<f64>,
    /// Vertical separation, m: vehicles on layers this far apart are separated. Also the
    /// spacing of the altitude layers inside the band (nominal first).
    pub vertical_separation_m: f64,
    /// Launch interval between consecutive vehicles, s. Default: the time to fly the horizontal
    /// separation at `max(vmin, vmax / 2)`, rounded up to 0.5 s.
    pub launch_interval_s: Option<f64>,
    /// Extra launch slots tried when reversal and layers both fail.
    pub launch_slots: usize,
    /// Horizontal buffer around known traffic when the traffic file gives none, m.
    pub traffic_buffer_m: f64,
    /// Wall-clock cap of the tour solver, s (a safety limit: the deterministic budget is
    /// `solver_iterations`, so the same seed gives the same tours on any machine unless the
    /// cap is hit).
    pub solver_time_s: f64,
    /// Iterations of the min-max search per run for 2,000 or more stops; smaller problems get
    /// `2000 / n` times as many (at most 8×), since an iteration's work grows with n. The
    /// search also stops after half as many without improvement.
    pub solver_iterations: u64,
    /// `--division urd|kvrd`: GA generations of each region's TSP (re-)solve.
    pub region_tsp_generations: u64,
    /// `--division urd|kvrd`: most NEA node exchanges.
    pub nea_max_exchanges: usize,
    /// Largest polyline simplification of the routes, m (never above half an edge's clearance).
    pub simplify_tolerance_m: f64,
    /// Fraction of `vmax` held in reserve when timing the schedules (a vehicle behind its
    /// reference can only catch up if the reference is slower than the vehicle can fly).
    pub speed_margin: f64,
    /// Fraction of `amax` held in reserve when timing the schedules.
    pub accel_margin: f64,
    /// Precompute the loss-of-one-vehicle contingencies.
    pub contingencies: bool,
    /// Improvement moves per re-allocated contingency tour.
    pub improve_rounds: usize,
    /// The separation minimum written into the blobs for the onboard monitor, m. Default
    /// `2 · e_pos` (two vehicles' position errors).
    pub onboard_separation_m: Option<f64>,
    /// Prediction horizon of the onboard separation monitor, s.
    pub onboard_horizon_s: f64,
    /// Known mean wind, `wind = { speed = 4.0, from_deg = 270.0 }` (m/s; the direction it
    /// blows from, degrees clockwise from north). `--wind` overrides it. Default: calm.
    pub wind: Option<Wind>,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            separation_m: None,
            vertical_separation_m: 20.0,
            launch_interval_s: None,
            launch_slots: 8,
            traffic_buffer_m: 30.0,
            solver_time_s: 60.0,
            solver_iterations: 24,
            region_tsp_generations: 200,
            nea_max_exchanges: 200,
            simplify_tolerance_m: 0.5,
            speed_margin: 0.15,
            accel_margin: 0.2,
            contingencies: true,
            improve_rounds: 300,
            onboard_separation_m: None,
            onboard_horizon_s: 1.0,
            wind: None,
        }
    }
}

/// A `[plan]` value (or the TOML around it) that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    /// Not valid TOML, or a section other than `[plan]` is wrong.
    #[error("not a valid configuration")]
    Toml(#[source] Box<toml::de::Error>),
    /// `[plan]` has an unknown field or a value of the wrong type.
    #[error("[plan]")]
    Section(#[source] Box<toml::de::Error>),
    /// A value out of its range.
    #[error("[plan] {field} = {value}: {why}")]
    Range {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The range it must be in.
        why: &'static str,
    },
    /// The configuration without `[plan]` could not be written back for the other stages.
    #[error("cannot re-serialize the configuration")]
    Rewrite(#[source] toml::ser::Error),
    /// The `[plan] wind` table.
    #[error("[plan] wind")]
    Wind(#[source] crate::timing::WindError),
}

impl PlanParams {
    /// Checks every value, naming the field.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let range = |field: &'static str, value: f64, ok: bool, why: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(ParamsError::Range { field, value, why })
            }
        };
        let pos = |field: &'static str, v: f64| {
            range(
                field,
                v,
                v.is_finite() && v > 0.0,
                "must be a positive number",
            )
        };
        let non_neg =
            |field: &'static str, v: f64| range(field, v, v.is_finite() && v >= 0.0, "must be ≥ 0");
        if let Some(v) = self.separation_m {
            pos("separation_m", v)?;
        }
        pos("vertical_separation_m", self.vertical_separation_m)?;
        if let Some(v) = self.launch_interval_s {
            pos("launch_interval_s", v)?;
        }
        non_neg("traffic_buffer_m", self.traffic_buffer_m)?;
        pos("solver_time_s", self.solver_time_s)?;
        non_neg("simplify_tolerance_m", self.simplify_tolerance_m)?;
        for (name, v) in [
            ("speed_margin", self.speed_margin),
            ("accel_margin", self.accel_margin),
        ] {
            range(name, v, (0.0..0.9).contains(&v), "must be in [0, 0.9)")?;
        }
        if let Some(v) = self.onboard_separation_m {
            pos("onboard_separation_m", v)?;
        }
        pos("onboard_horizon_s", self.onboard_horizon_s)?;
        if let Some(w) = &self.wind {
            w.validate().map_err(ParamsError::Wind)?;
        }
        Ok(())
    }
}

/// Splits the `[plan]` table out of a TOML configuration so the rest can be read by the
/// stages' own `Config` (which refuses unknown sections).
pub fn split_plan_section(text: &str) -> Result<(String, PlanParams), ParamsError> {
    let toml_err = |e| ParamsError::Toml(Box::new(e));
    let mut table: toml::Table = toml::from_str(text).map_err(toml_err)?;
    let params = match table.remove("plan") {
        None => PlanParams::default(),
        Some(v) => v
            .try_into()
            .map_err(|e: toml::de::Error| ParamsError::Section(Box::new(e)))?,
    };
    params.validate()?;
    let rest = toml::to_string(&table).map_err(ParamsError::Rewrite)?;
    Ok((rest, params))
}

/// Parses a whole plan configuration from TOML text: `[plan]` for the planner, the rest for the
/// stages' own [`Config`](crate::config::Config). What `sortie plan --config FILE` reads, without
/// the file (the fuzzing entry point).
pub fn parse_config(text: &str) -> Result<(crate::config::Config, PlanParams), ParamsError> {
    let (rest, params) = split_plan_section(text)?;
    let config =
        crate::config::Config::from_toml_str(&rest).map_err(|e| ParamsError::Toml(Box::new(e)))?;
    Ok((config, params))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_config_reads_every_section_and_names_the_bad_one() {
        let (config, params) =
            parse_config("[budget]\nn_ph = 4.0\n[plan]\nvertical_separation_m = 8.0\n").unwrap();
        assert_eq!(config.budget.n_ph, 4.0);
        assert_eq!(params.vertical_separation_m, 8.0);
        assert!(matches!(
            parse_config("[roadmap]\ngrid = 1.0\n"),
            Err(ParamsError::Toml(_))
        ));
        assert!(matches!(
            parse_config("[plan]\nlaunch_slots = -1\n"),
            Err(ParamsError::Section(_))
        ));
    }

    #[test]
    fn plan_section_is_split_and_validated() {
        let (rest, p) =
            split_plan_section("[budget]\nn_ph = 3.0\n[plan]\nvertical_separation_m = 8.0\n")
                .unwrap();
        assert_eq!(p.vertical_separation_m, 8.0);
        assert!(rest.contains("n_ph") && !rest.contains("plan"));
        let chain = |e: ParamsError| crate::error_chain(&e);
        let e = chain(split_plan_section("[plan]\nvertical_separation = 8.0\n").unwrap_err());
        assert!(e.contains("vertical_separation"), "{e}");
        let e = chain(split_plan_section("[plan]\nsolver_time_s = -1.0\n").unwrap_err());
        assert!(e.contains("solver_time_s"), "{e}");
        let (_, p) =
            split_plan_section("[plan]\nwind = { speed = 4.0, from_deg = 270.0 }\n").unwrap();
        assert_eq!(
            p.wind,
            Some(Wind {
                speed: 4.0,
                from_deg: 270.0
            })
        );
        let e = chain(
            split_plan_section("[plan]\nwind = { speed = -4.0, from_deg = 270.0 }\n").unwrap_err(),
        );
        assert!(
            e.contains("[plan] wind") && e.contains("in [0, 100]"),
            "{e}"
        );
        let e = chain(
            split_plan_section("[plan]\nwind = { speed = 4.0, from = 270.0 }\n").unwrap_err(),
        );
        assert!(e.contains("from"), "{e}");
    }
}
