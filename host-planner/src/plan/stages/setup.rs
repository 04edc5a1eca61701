//! The derived values every later stage uses: the error budget, the profile the schedules are
//! timed with, and the wind to plan in.

use crate::budget::{BudgetError, ErrorBudget};
use crate::plan::fleet;
use crate::plan::inputs::Inputs;
use crate::timing::profile::VehicleProfile;
use crate::timing::wind::{Wind, WindError};

/// The budget, timing profile and wind of a plan.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The error budget (et1 is its total).
    pub budget: ErrorBudget,
    /// The profile the schedules are timed with (vmax and amax less the planning margins).
    pub timing_profile: VehicleProfile,
    /// The wind the travel times and schedules are computed in.
    pub wind: Wind,
}

/// Why the budget or the wind cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// A `[budget]` value.
    #[error(transparent)]
    Budget(#[from] BudgetError),
    /// The wind is not a wind (negative, not finite...).
    #[error("{source_desc}")]
    BadWind {
        /// `--wind` or the configuration's `[plan] wind`.
        source_desc: String,
        /// What is wrong.
        #[source]
        why: WindError,
    },
    /// The wind is at least as fast as the airspeed the schedules are timed at.
    #[error(
        "{source_desc} {speed},{from_deg}: the wind ({speed} m/s from {from_deg}°) is not slower \
         than the airspeed the schedules are timed at, {timed_vmax:.2} m/s (profile `{profile}`: \
         vmax {vmax} m/s less [plan] speed_margin {margin}); against it the vehicle makes no \
         headway, so no tour can return to the base and every target is unreachable"
    )]
    WindTooStrong {
        /// `--wind` or the configuration's `[plan] wind`.
        source_desc: String,
        /// Wind speed, m/s.
        speed: f64,
        /// Where it blows from, degrees.
        from_deg: f64,
        /// The timed airspeed, m/s.
        timed_vmax: f64,
        /// Profile name.
        profile: String,
        /// Profile vmax, m/s.
        vmax: f64,
        /// `[plan] speed_margin`.
        margin: f64,
    },
}

/// Budget, timing profile and wind from the loaded inputs.
pub fn setup(inputs: &Inputs) -> Result<Setup, SetupError> {
    let budget = ErrorBudget::new(&inputs.config.budget)?;
    let params = &inputs.params;
    let timing_profile =
        fleet::timing_profile(&inputs.profile, params.speed_margin, params.accel_margin);
    let wind = plan_wind(inputs, &timing_profile)?;
    Ok(Setup {
        budget,
        timing_profile,
        wind,
    })
}

/// The wind to plan in: `--wind`, else the configuration's `[plan] wind`, else calm. Refused
/// (naming where it came from) when it is not slower than the airspeed the schedules are timed
/// at: with a wind `W ≥ va` every ground velocity `air + wind` has a downwind component
/// `≥ W − va ≥ 0`, so no closed tour can return to the base and every target would be
/// unreachable.
fn plan_wind(inputs: &Inputs, timing: &VehicleProfile) -> Result<Wind, SetupError> {
    let request = &inputs.request;
    let (wind, source_desc) = match (request.wind, inputs.params.wind) {
        (Some(w), _) => (w, "--wind".to_string()),
        (None, Some(w)) => (
            w,
            format!(
                "[plan] wind of config {}",
                request
                    .config
                    .as_deref()
                    .map_or(String::new(), |p| p.display().to_string())
            ),
        ),
        (None, None) => return Ok(Wind::CALM),
    };
    wind.validate().map_err(|why| SetupError::BadWind {
        source_desc: source_desc.clone(),
        why,
    })?;
    if wind.speed >= timing.vmax {
        return Err(SetupError::WindTooStrong {
            source_desc,
            speed: wind.speed,
            from_deg: wind.from_deg,
            timed_vmax: timing.vmax,
            profile: inputs.profile.name.clone(),
            vmax: inputs.profile.vmax,
            margin: inputs.params.speed_margin,
        });
    }
    Ok(wind)
}
