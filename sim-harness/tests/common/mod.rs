//! Shared builders for the harness tests.
#![allow(dead_code)]

use sortie_core::mission::{Mission, VehicleProfile};
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, square, timed_route};
use sortie_sim::{Fleet, GpsConfig, SimConfig};

/// The paper's fixed-wing profile.
pub fn fixed_wing() -> VehicleProfile {
    VehicleProfile::paper_fixed_wing()
}

/// The square of issue 2 (four 50 m legs) as a one-vehicle mission.
pub fn square_mission(p: VehicleProfile) -> Mission {
    mission(0, 1, p, &square(50.0, &p, OPEN_FIELD_HALF_WIDTH)).expect("valid square mission")
}

/// A straight eastward leg of `length` metres at the nominal altitude.
pub fn straight_mission(p: VehicleProfile, length: f32) -> Mission {
    let z = p.alt_nominal;
    let r = timed_route(
        &[[0.0, 0.0, z], [length, 0.0, z]],
        &p,
        OPEN_FIELD_HALF_WIDTH,
        0.0,
    );
    mission(0, 1, p, &r).expect("valid straight mission")
}

/// A fleet of one.
pub fn one(m: Mission) -> Fleet {
    Fleet::from_missions(vec![m], 50.0).expect("valid fleet")
}

/// No wind, perfect GPS.
pub fn calm() -> SimConfig {
    SimConfig {
        gps: GpsConfig::PERFECT,
        ..SimConfig::default()
    }
}

/// The road width (docs/method.md, Road width et2) `et2(α) = (vmax² − vmin²)/(2 amax) +
/// (vmin²/amax)·(csc(α/2) − 1)` for a turn between edges meeting at angle `α` (radians).
pub fn et2(p: &VehicleProfile, alpha: f64) -> f64 {
    let (vmin, vmax, amax) = (f64::from(p.vmin), f64::from(p.vmax), f64::from(p.amax));
    let b1 = (vmax * vmax - vmin * vmin) / (2.0 * amax);
    let rmin = vmin * vmin / amax;
    b1 + rmin * (1.0 / (alpha / 2.0).sin() - 1.0)
}
