//! Hand-built missions for the core's tests.
#![allow(dead_code)]

use heapless::Vec;
use sortie_core::mission::{AltitudeLayers, ErrorBudget, Mission, VehicleProfile, Waypoint};

/// The paper's error budget.
pub fn paper_budget() -> ErrorBudget {
    ErrorBudget {
        e_map: 6.0,
        e_pos: 4.0,
        e_wind: 3.75,
        et1: 13.75,
    }
}

/// A square circuit of four 50 m legs at 30 m, flown at `speed` (≥ vmin), starting at t = 1 s.
pub fn square_route(speed: f32, half_width: f32) -> Vec<Waypoint, 1024> {
    let corners = [
        [0.0, 0.0],
        [50.0, 0.0],
        [50.0, 50.0],
        [0.0, 50.0],
        [0.0, 0.0],
    ];
    let mut r = Vec::new();
    for (i, c) in corners.iter().enumerate() {
        let w = Waypoint {
            pos: [c[0], c[1], 30.0],
            t: 1.0 + i as f32 * 50.0 / speed,
            speed,
            half_width,
        };
        r.push(w).unwrap();
    }
    r
}

/// The square route as a one-vehicle mission with the paper's fixed-wing profile.
pub fn square_mission() -> Mission {
    let mut layers = Vec::new();
    layers.push(30.0).unwrap();
    layers.push(40.0).unwrap();
    Mission {
        vehicle_id: 0,
        fleet_size: 1,
        profile: VehicleProfile::paper_fixed_wing(),
        budget: paper_budget(),
        route: square_route(8.0, 7.75),
        layers: AltitudeLayers {
            layers,
            nominal: 0,
            fallback: 1,
        },
        ..Default::default()
    }
}
