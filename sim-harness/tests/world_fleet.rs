//! True obstacles and fleets: clearance to real polygons, touching is detected, separation
//! between vehicles, the skip bounds change nothing, and bad fleets are refused with the reason.

mod common;

use common::*;
use sortie_core::mission::VehicleProfile;
use sortie_sim::fleet::encode_blob;
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, timed_route};
use sortie_sim::{
    Fleet, GpsConfig, GustConfig, Obstacle, SimConfig, SimError, WindConfig, World, WorldOptions,
    run,
};

fn buildings() -> World {
    World::new(
        vec![
            // 8 m north of the square's first leg, and one straddling the third leg.
            Obstacle::rectangle(10.0, 8.0, 30.0, 20.0),
            Obstacle::rectangle(20.0, 45.0, 30.0, 55.0),
        ],
        WorldOptions::default(),
    )
    .expect("valid world")
}

#[test]
fn clearance_and_touching_are_measured_against_true_polygons() {
    let fleet = one(square_mission(fixed_wing()));
    let v = run(&fleet, &buildings(), &calm()).vehicles[0].clone();
    assert!(v.touched_obstacle, "the third leg crosses a building");
    assert!(
        v.min_clearance < -4.0,
        "penetration depth {}",
        v.min_clearance
    );

    let open = World::new(
        vec![Obstacle::rectangle(10.0, 8.0, 30.0, 20.0)],
        WorldOptions::default(),
    )
    .expect("world");
    let v = run(&fleet, &open, &calm()).vehicles[0].clone();
    assert!(!v.touched_obstacle);
    // The first leg is flown within centimetres of y = 0 (the overshoot is at the corners).
    assert!(
        (v.min_clearance - 8.0).abs() < 0.5,
        "clearance {}",
        v.min_clearance
    );
}

fn two_vehicles(z1: f32) -> Fleet {
    let p = fixed_wing();
    let z0 = p.alt_nominal;
    // Vehicle 0 flies east along y = 0, vehicle 1 north along x = 100: they cross at (100, 0).
    let a = timed_route(
        &[[0.0, 0.0, z0], [200.0, 0.0, z0]],
        &p,
        OPEN_FIELD_HALF_WIDTH,
        0.0,
    );
    let b = timed_route(
        &[[100.0, -100.0, z1], [100.0, 100.0, z1]],
        &p,
        OPEN_FIELD_HALF_WIDTH,
        0.0,
    );
    Fleet::from_missions(
        vec![
            mission(0, 2, p, &a).expect("a"),
            mission(1, 2, p, &b).expect("b"),
        ],
        50.0,
    )
    .expect("fleet")
}

#[test]
fn separation_between_vehicles() {
    let m = run(&two_vehicles(30.0), &World::empty(), &calm());
    let s = m.min_separation.expect("both flew");
    assert!(s < 2.0, "head-on crossing at one altitude: {s}");
    assert_eq!(m.min_separation_pair, Some((0, 1)));
    assert_eq!(m.vehicles[0].min_separation, m.min_separation);
    let m = run(&two_vehicles(45.0), &World::empty(), &calm());
    let s = m.min_separation.expect("both flew");
    assert!((15.0..16.0).contains(&s), "15 m apart in altitude: {s}");
}

#[test]
fn input_order_does_not_change_any_vehicle() {
    let cfg = SimConfig {
        seed: 11,
        gps: GpsConfig::default(),
        ..SimConfig::default()
    };
    let p = fixed_wing();
    let z = p.alt_nominal;
    let a = mission(
        0,
        2,
        p,
        &timed_route(
            &[[0.0, 0.0, z], [200.0, 0.0, z]],
            &p,
            OPEN_FIELD_HALF_WIDTH,
            0.0,
        ),
    )
    .expect("a");
    let b = mission(
        1,
        2,
        p,
        &timed_route(
            &[[100.0, -100.0, z], [100.0, 100.0, z]],
            &p,
            OPEN_FIELD_HALF_WIDTH,
            0.0,
        ),
    )
    .expect("b");
    let ab = run(
        &Fleet::from_missions(vec![a.clone(), b.clone()], 50.0).expect("ab"),
        &World::empty(),
        &cfg,
    );
    let ba = run(
        &Fleet::from_missions(vec![b, a], 50.0).expect("ba"),
        &World::empty(),
        &cfg,
    );
    assert_eq!(ab.vehicles[0], ba.vehicles[1]);
    assert_eq!(ab.vehicles[1], ba.vehicles[0]);
    assert_eq!(ab.min_separation, ba.min_separation);
}

#[test]
fn skip_bounds_change_no_metric() {
    let noisy = |skip| SimConfig {
        seed: 3,
        wind: WindConfig {
            gust: Some(GustConfig::PAPER),
            ..WindConfig::from_speed_direction(1.5, 300.0)
        },
        gps: GpsConfig::default(),
        skip_bounds: skip,
        ..SimConfig::default()
    };
    for fleet in [one(square_mission(fixed_wing())), two_vehicles(30.0)] {
        let world = buildings();
        assert_eq!(
            run(&fleet, &world, &noisy(true)),
            run(&fleet, &world, &noisy(false))
        );
    }
}

#[test]
fn bad_fleets_are_refused_with_the_reason() {
    let p = fixed_wing();
    let m = square_mission(p);
    assert!(matches!(
        Fleet::from_missions(vec![m.clone(), m.clone()], 50.0),
        Err(SimError::DuplicateVehicle {
            first: 0,
            second: 1,
            vehicle: 0
        })
    ));
    let mut slow = mission(1, 2, VehicleProfile { period: 0.02, ..p }, &m.route).expect("valid");
    slow.fleet_size = 2;
    let mut first = m.clone();
    first.fleet_size = 2;
    assert!(matches!(
        Fleet::from_missions(vec![first, slow], 50.0),
        Err(SimError::PeriodMismatch { index: 1, .. })
    ));
    let mut blob = encode_blob(&m).expect("encode");
    let last = blob.len() - 1;
    blob[last] ^= 0xff;
    let e = Fleet::from_blobs(vec![blob], 50.0).unwrap_err();
    assert!(matches!(e, SimError::Decode { index: 0, .. }), "{e}");
    assert!(e.to_string().starts_with("mission 0: blob rejected"), "{e}");
    assert!(matches!(
        Fleet::from_missions(vec![m.clone()], 0.0),
        Err(SimError::BadCap(_))
    ));
    assert!(matches!(
        Fleet::from_missions(vec![], 50.0),
        Err(SimError::Empty)
    ));
}

#[test]
fn blobs_fly_like_missions() {
    let m = square_mission(fixed_wing());
    let from_blob = Fleet::from_blobs(vec![encode_blob(&m).expect("encode")], 50.0).expect("fleet");
    let direct = one(m);
    assert_eq!(
        run(&from_blob, &World::empty(), &calm()),
        run(&direct, &World::empty(), &calm())
    );
}
