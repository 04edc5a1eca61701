//! The fleet stage's schedules in a known wind: legs timed with the ground speeds the wind
//! triangle allows at the timing profile's airspeed cap.

use super::fleet::tests::{LengthRouter, grid, setup};
use super::fleet::time_tour;
use crate::schedule::Schedule;
use crate::timing::profile::VehicleProfile;
use crate::timing::speed_profile::segment_time;
use crate::timing::wind::Wind;

/// The time the schedule reaches `node` the first time after launch, s.
fn first_arrival(s: &Schedule, node: u32) -> f64 {
    s.waypoints
        .iter()
        .skip(1)
        .find(|w| w.node == Some(node))
        .map(|w| w.t)
        .expect("the tour reaches the node")
}

/// Out and back along a 200 m east–west line (base at the west end): the multirotor stops at
/// the far end (a U-turn), so each way is one leg.
fn out_and_back(wind: Wind) -> (Schedule, VehicleProfile, f64) {
    let r = grid(3, 1, 100.0);
    let p = VehicleProfile::multirotor();
    let mut s = setup(&r, &p, 0);
    s.wind = wind;
    let router = LengthRouter(&r);
    let sc = time_tour(&s, &router, 0, &[2], false).unwrap();
    (sc, s.timing_profile, p.vmax)
}

#[test]
fn a_leg_flown_upwind_takes_longer_than_downwind() {
    let west = Wind {
        speed: 4.0,
        from_deg: 270.0,
    };
    let (sc, tp, vmax) = out_and_back(west);
    let out = first_arrival(&sc, 2) - sc.launch_t;
    let back = sc.tour_time_s - out;
    // Downwind (east) the ground speed cap is va + 4 but at most the vehicle's vmax (the
    // core's route limit), upwind va − 4 (va = the timing vmax, 8.5 m/s).
    let (va, a) = (tp.vmax, tp.amax);
    assert!(va + 4.0 > vmax);
    assert!(
        (out - segment_time(200.0, 0.0, 0.0, vmax, a)).abs() < 1e-6,
        "{out}"
    );
    assert!(
        (back - segment_time(200.0, 0.0, 0.0, va - 4.0, a)).abs() < 1e-6,
        "{back}"
    );
    assert!(back > out, "upwind {back} s, downwind {out} s");
    // Every leg is flyable: the airspeed the ground-frame reference needs never exceeds the
    // timing airspeed cap.
    for w in sc.waypoints.windows(2) {
        let (dx, dy) = (w[1].pos[0] - w[0].pos[0], w[1].pos[1] - w[0].pos[1]);
        let l = dx.hypot(dy);
        if l < 1e-9 {
            continue;
        }
        let dir = [dx / l, dy / l];
        for v in [w[0].speed, w[1].speed] {
            assert!(v <= vmax, "ground speed {v} above vmax {vmax}");
            let air = west.airspeed_for(v, dir);
            assert!(
                air <= va + 1e-9,
                "airspeed {air} > {va} at ground speed {v}"
            );
        }
    }
    // Calm air: both ways take the same time, between the two windy ones.
    let (calm, _, _) = out_and_back(Wind::CALM);
    let c_out = first_arrival(&calm, 2) - calm.launch_t;
    assert!((calm.tour_time_s - 2.0 * c_out).abs() < 1e-9);
    assert!(out < c_out && c_out < back);
    assert!(
        sc.tour_time_s > calm.tour_time_s,
        "a head- and tailwind cost time overall"
    );
}

#[test]
fn a_crosswind_slows_both_ways_alike() {
    let north = Wind {
        speed: 4.0,
        from_deg: 0.0,
    };
    let (sc, tp, _) = out_and_back(north);
    let out = first_arrival(&sc, 2) - sc.launch_t;
    let back = sc.tour_time_s - out;
    let vg = (tp.vmax * tp.vmax - 16.0).sqrt();
    for t in [out, back] {
        assert!(
            (t - segment_time(200.0, 0.0, 0.0, vg, tp.amax)).abs() < 1e-6,
            "{t}"
        );
    }
}
