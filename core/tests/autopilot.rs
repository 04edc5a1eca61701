//! Autopilot state machine tests with the Eq. (4) vehicle.
mod common;

use sortie_core::tracker::Eq4Vehicle;
use sortie_core::{Autopilot, FlightState, StepInput, Vec3, mission};

#[test]
fn preflight_follow_done_on_square() {
    let m = common::square_mission();
    let mut buf = vec![0u8; 4096];
    let n = mission::encode(&m, &mut buf).unwrap();
    let mut ap = Autopilot::from_blob(&buf[..n]);
    assert_eq!(ap.state(), FlightState::PreFlight);
    let mut veh = Eq4Vehicle::new(m.route[0].pos, &m.profile);
    let mut states = vec![ap.state()];
    for k in 0..4000 {
        let t = k as f32 * m.profile.period;
        let out = ap.step(&StepInput::new(t, veh.x, veh.v));
        if states.last() != Some(&out.state) {
            states.push(out.state);
        }
        veh.step(&out.velocity_setpoint);
    }
    assert_eq!(
        states,
        [
            FlightState::PreFlight,
            FlightState::Follow,
            FlightState::Done
        ]
    );
}

#[test]
fn corrupt_blob_is_rejected_at_preflight() {
    let m = common::square_mission();
    let mut buf = vec![0u8; 4096];
    let n = mission::encode(&m, &mut buf).unwrap();
    buf[n / 2] ^= 0x40;
    let mut ap = Autopilot::from_blob(&buf[..n]);
    assert_eq!(ap.state(), FlightState::Rejected);
    let out = ap.step(&StepInput::new(5.0, Vec3::zeros(), Vec3::zeros()));
    assert_eq!(out.velocity_setpoint, Vec3::zeros());
    assert!(out.alarms.blob_rejected);
}
