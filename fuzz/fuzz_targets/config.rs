//! Any text given as a plan configuration (`sortie plan --config FILE`: `[plan]`, `[budget]`,
//! `[roadmap]`) or as a vehicle profile (`--profile FILE`) is read or refused with a typed error;
//! never a panic. What is accepted must pass its own validation again, so the readers cannot
//! hand the stages a value their checks refuse.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sortie_planner::plan::parse_config;
use sortie_planner::timing::profile::VehicleProfile;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok((_config, params)) = parse_config(text) {
        assert!(params.validate().is_ok(), "accepted [plan] fails validate");
    }
    if let Ok(profile) = VehicleProfile::from_toml(text, "<fuzz>") {
        assert!(profile.validate("<fuzz>").is_ok());
        assert!(profile.rmin().is_finite(), "rmin {}", profile.rmin());
        assert!(profile.braking_distance().is_finite());
    }
});
