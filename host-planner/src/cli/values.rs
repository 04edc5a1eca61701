//! Parsers of the command-line values that are not a library type's `FromStr`, with one typed
//! error. clap prints only an error's message, so each message carries its whole reason.

use std::num::ParseFloatError;

use sortie_planner::coords::LonLat;

/// The longest `--time-limit`, s (a day: the solvers' budgets are iteration counts; the wall
/// clock is only a safety net).
pub const MAX_TIME_LIMIT_S: f64 = 86_400.0;

/// A command-line value that is not what its option takes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// `--time-limit`.
    #[error("`{0}` is not a number of seconds in [0, {MAX_TIME_LIMIT_S}]")]
    TimeLimit(String),
    /// `--area` with a field that is not a number.
    #[error("expected W,S,E,N numbers: {0}")]
    AreaNumber(ParseFloatError),
    /// `--area` with other than four numbers.
    #[error("expected 4 numbers W,S,E,N, got {0}")]
    AreaCount(usize),
    /// `--runs 0`.
    #[error("0 runs: fly at least one")]
    NoRuns,
    /// `--runs` that is not a whole number.
    #[error("`{0}` is not a whole number of runs")]
    Runs(String),
    /// `--max-extent-km`.
    #[error("`{0}` is not a positive number of km")]
    ExtentKm(String),
    /// `--base` with two fields that are not a longitude and a latitude.
    #[error("`{0}` is not LON,LAT in degrees")]
    LonLatRange(String),
    /// `--base` without two fields.
    #[error("`{0}` is not LON,LAT")]
    LonLatShape(String),
}

/// Parses `--time-limit`: seconds in [0, [`MAX_TIME_LIMIT_S`]].
pub fn time_limit(s: &str) -> Result<f64, ValueError> {
    match s.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && (0.0..=MAX_TIME_LIMIT_S).contains(&t) => Ok(t),
        _ => Err(ValueError::TimeLimit(s.to_string())),
    }
}

/// Parses `--area W,S,E,N` (degrees; the map checks the ranges).
pub fn area(s: &str) -> Result<[f64; 4], ValueError> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(ValueError::AreaNumber)?;
    <[f64; 4]>::try_from(v).map_err(|v| ValueError::AreaCount(v.len()))
}

/// Parses `--runs`: a whole number, at least one.
pub fn runs(s: &str) -> Result<u64, ValueError> {
    match s.trim().parse::<u64>() {
        Ok(0) => Err(ValueError::NoRuns),
        Ok(n) => Ok(n),
        Err(_) => Err(ValueError::Runs(s.to_string())),
    }
}

/// Parses `--max-extent-km`: a positive number of kilometres.
pub fn extent_km(s: &str) -> Result<f64, ValueError> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(ValueError::ExtentKm(s.to_string())),
    }
}

/// Parses `LON,LAT` in degrees.
pub fn lonlat(s: &str) -> Result<LonLat, ValueError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [a, b] => match (a.parse::<f64>(), b.parse::<f64>()) {
            (Ok(lon), Ok(lat))
                if lon.is_finite()
                    && lat.is_finite()
                    && lon.abs() <= 180.0
                    && lat.abs() <= 90.0 =>
            {
                Ok(LonLat::new(lon, lat))
            }
            _ => Err(ValueError::LonLatRange(s.to_string())),
        },
        _ => Err(ValueError::LonLatShape(s.to_string())),
    }
}
