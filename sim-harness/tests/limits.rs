//! Vehicle limits hold at every step: the speed band `[vmin, vmax]` (fixed-wing) or `[0, vmax]`
//! (hover), and `|a| ≤ amax`, whatever the command and the wind.

mod common;

use common::*;
use proptest::prelude::*;
use sortie_sim::math::{norm, sub};
use sortie_sim::vehicle::{VehicleLimits, VehicleState};
use sortie_sim::{GpsConfig, GustConfig, SimConfig, TurbulenceConfig, WindConfig, World, run};

const DT: f64 = 0.01;
const EPS: f64 = 1e-9;

fn check_every_step(lim: VehicleLimits, start: [f64; 3], commands: &[[f64; 3]], hold: usize) {
    let mut s = VehicleState::new([0.0; 3], start, [1.0, 0.0, 0.0], &lim);
    for (k, c) in commands.iter().enumerate() {
        for j in 0..hold {
            let before = s.air_velocity;
            s.step(*c, [c[1] * 0.3, -c[0] * 0.3, 0.0], DT, &lim);
            let speed = norm(s.air_velocity);
            let acc = norm(sub(s.air_velocity, before)) / DT;
            assert!(speed <= lim.vmax + EPS, "speed {speed} > vmax at {k}/{j}");
            assert!(
                speed >= lim.min_speed() - EPS,
                "speed {speed} < vmin at {k}/{j}"
            );
            assert!(
                acc <= lim.amax * (1.0 + 1e-9),
                "|a| {acc} > amax at {k}/{j}"
            );
        }
    }
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-30.0f64..30.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fixed_wing_limits_hold(start in vec3(), cmds in prop::collection::vec(vec3(), 1..20), hold in 1usize..60) {
        check_every_step(VehicleLimits::FIXED_WING, start, &cmds, hold);
    }

    #[test]
    fn hover_limits_hold(start in vec3(), cmds in prop::collection::vec(vec3(), 1..20), hold in 1usize..60) {
        let lim = VehicleLimits { vmin: 0.0, hover: true, ..VehicleLimits::FIXED_WING };
        check_every_step(lim, start, &cmds, hold);
    }
}

#[test]
fn limits_hold_in_closed_loop_under_every_disturbance() {
    for p in [
        fixed_wing(),
        sortie_core::mission::VehicleProfile::paper_multirotor(),
    ] {
        let fleet = one(square_mission(p));
        for seed in 0..6 {
            let cfg = SimConfig {
                seed,
                wind: WindConfig {
                    gust: Some(GustConfig::PAPER),
                    turbulence: Some(TurbulenceConfig::low_altitude(8.0, 30.0, 10.0)),
                    ..WindConfig::from_speed_direction(2.0, 45.0)
                },
                gps: GpsConfig::default(),
                ..SimConfig::default()
            };
            let v = run(&fleet, &World::empty(), &cfg).vehicles[0].clone();
            let (vmin, vmax, amax) = (f64::from(p.vmin), f64::from(p.vmax), f64::from(p.amax));
            assert!(
                v.max_airspeed <= vmax + EPS,
                "seed {seed}: {}",
                v.max_airspeed
            );
            assert!(
                v.min_airspeed >= vmin - EPS,
                "seed {seed}: {}",
                v.min_airspeed
            );
            assert!(
                v.max_acceleration <= amax * (1.0 + 1e-9),
                "seed {seed}: {}",
                v.max_acceleration
            );
            // The limits are reached: the test would see a violation.
            assert!(
                v.max_acceleration > 0.5 * amax,
                "seed {seed}: {}",
                v.max_acceleration
            );
        }
    }
}
