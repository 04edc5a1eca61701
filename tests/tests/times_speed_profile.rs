//! Speed profiles (docs/method.md, Step 7: speed profiles): bounds at every sample, closed forms,
//! and `time ≥ length/vmax`.

use proptest::prelude::*;
use sortie_planner::timing::speed_profile::segment_time;
use sortie_planner::timing::{SpeedProfile, VehicleProfile, Wind};

const EPS: f64 = 1e-7;

/// Every bound the profile must respect, checked sample by sample.
fn check_bounds(p: &SpeedProfile, caps: &[f64], profile: &VehicleProfile, vmax_ground: f64) {
    let s = &p.samples;
    for w in s.windows(2) {
        let (a, b) = (w[0], w[1]);
        let dt = b.t - a.t;
        assert!(dt >= -EPS, "time goes backwards: {a:?} → {b:?}");
        assert!(b.s >= a.s - EPS, "distance goes backwards: {a:?} → {b:?}");
        assert!(
            (b.v - a.v).abs() <= profile.amax * dt + 1e-6,
            "acceleration above amax: {a:?} → {b:?}"
        );
        // Constant acceleration between samples: the distance is the mean speed times the time.
        assert!(
            ((b.s - a.s) - 0.5 * (a.v + b.v) * dt).abs() < 1e-6,
            "inconsistent phase: {a:?} → {b:?}"
        );
        assert!(b.e >= a.e - EPS, "energy decreases: {a:?} → {b:?}");
    }
    for x in s {
        assert!(x.v <= vmax_ground + EPS, "above vmax: {x:?}");
        assert!(x.v >= -EPS, "negative speed: {x:?}");
    }
    // Below vmin only on the launch ramp (a prefix) or the final ramp (a suffix).
    let below: Vec<bool> = s.iter().map(|x| x.v < profile.vmin - 1e-6).collect();
    let prefix = below.iter().take_while(|&&b| b).count();
    let suffix = below.iter().rev().take_while(|&&b| b).count();
    assert_eq!(
        below.iter().filter(|&&b| b).count(),
        (prefix + suffix).min(below.len()),
        "speed below vmin in the middle of the path"
    );
    for (x, &cap) in p.at_vertices().zip(caps) {
        assert!(x.v <= cap + EPS, "vertex cap {cap} exceeded: {x:?}");
    }
    let dense = p.sample_every(profile.period);
    for w in dense.windows(2) {
        assert!(w[1].1 <= vmax_ground + EPS);
        assert!((w[1].1 - w[0].1).abs() <= profile.amax * (w[1].2 - w[0].2) + 1e-6);
    }
}

fn polyline_length(points: &[[f64; 2]]) -> f64 {
    points
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn profiles_respect_every_bound_at_every_sample(
        steps in prop::collection::vec((0.5f64..60.0, -1.5f64..1.5, 0u8..4), 1..8),
        start_frac in 0.0f64..1.0,
        end_frac in 0.0f64..1.0,
        hover in any::<bool>(),
    ) {
        let profile = if hover { VehicleProfile::multirotor() } else { VehicleProfile::fixed_wing() };
        let (vmin, vmax) = (profile.vmin, profile.vmax);
        let mut points = vec![[0.0, 0.0]];
        let mut caps = vec![f64::INFINITY];
        let mut heading = 0.0f64;
        for &(len, turn, cap_kind) in &steps {
            heading += turn;
            let last = points[points.len() - 1];
            points.push([last[0] + len * heading.cos(), last[1] + len * heading.sin()]);
            caps.push(match cap_kind {
                0 => vmin,
                1 => vmin + 0.5 * (vmax - vmin),
                _ => f64::INFINITY,
            });
        }
        let start = start_frac * vmax;
        let end = vmin + end_frac * (vmax - vmin);
        match SpeedProfile::compute(&points, &caps, &profile, &Wind::CALM, start, end) {
            Ok(p) => {
                check_bounds(&p, &caps, &profile, vmax);
                let length = polyline_length(&points);
                prop_assert!((p.length() - length).abs() < 1e-6);
                prop_assert!(p.time() >= length / vmax - 1e-9);
                prop_assert!((p.at_vertices().next().unwrap().v - start).abs() < 1e-9);
            }
            Err(e) => {
                // Only a start speed the first stretch cannot brake from may be refused.
                prop_assert!(e.to_string().contains("start speed"), "{e}");
            }
        }
    }
}

#[test]
fn straight_segment_time_matches_the_closed_forms() {
    let fw = VehicleProfile::fixed_wing();
    let line = |l: f64| vec![[0.0, 0.0], [l, 0.0]];
    // Trapezoid: accelerate 5 → 10 (0.5 s, 3.75 m), cruise 42.5 m (4.25 s), brake (0.5 s).
    let p = SpeedProfile::compute(&line(50.0), &[5.0, 5.0], &fw, &Wind::CALM, 5.0, 5.0).unwrap();
    assert!((p.time() - 5.25).abs() < 1e-12);
    // Triangle: 6 m is shorter than 2·b1 = 7.5 m, peak sqrt(25 + 60).
    let p = SpeedProfile::compute(&line(6.0), &[5.0, 5.0], &fw, &Wind::CALM, 5.0, 5.0).unwrap();
    assert!((p.time() - 2.0 * (85f64.sqrt() - 5.0) / 10.0).abs() < 1e-12);
    // From rest (the paper's v0 = 0) to a cruise and a stop at vmin.
    let p = SpeedProfile::compute(&line(200.0), &[0.0, 5.0], &fw, &Wind::CALM, 0.0, 5.0).unwrap();
    assert!((p.time() - (1.0 + (200.0 - 5.0 - 3.75) / 10.0 + 0.5)).abs() < 1e-12);
    for l in [0.1, 1.0, 7.5, 8.0, 1000.0] {
        let p = SpeedProfile::compute(&line(l), &[5.0, 5.0], &fw, &Wind::CALM, 5.0, 5.0).unwrap();
        assert!(
            (p.time() - segment_time(l, 5.0, 5.0, 10.0, 10.0)).abs() < 1e-9,
            "l = {l}"
        );
    }
}

#[test]
fn a_hover_vehicle_stops_at_a_capped_turn() {
    let mr = VehicleProfile::multirotor();
    let pts = vec![[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]];
    let caps = [0.0, mr.vmin, 0.0];
    let p = SpeedProfile::compute(&pts, &caps, &mr, &Wind::CALM, 0.0, 0.0).unwrap();
    let corner = p.at_vertices().nth(1).unwrap();
    assert_eq!(corner.v, 0.0);
    // Each 100 m leg from rest to rest: 2.5 s ramps over 12.5 m each, 75 m cruise.
    assert!((p.time() - 2.0 * (2.5 + 7.5 + 2.5)).abs() < 1e-9);
}

#[test]
fn headwind_slows_the_cruise_and_a_too_strong_wind_is_refused() {
    let fw = VehicleProfile::fixed_wing();
    let pts = vec![[0.0, 0.0], [100.0, 0.0]];
    let caps = [5.0, 5.0];
    let calm = SpeedProfile::compute(&pts, &caps, &fw, &Wind::CALM, 5.0, 5.0).unwrap();
    let east_wind = Wind {
        speed: 3.0,
        from_deg: 90.0,
    };
    let head = SpeedProfile::compute(&pts, &caps, &fw, &east_wind, 5.0, 5.0).unwrap();
    assert!(head.time() > calm.time() + 2.0);
    check_bounds(&head, &caps, &fw, 7.0);
    let gale = Wind {
        speed: 15.0,
        from_deg: 90.0,
    };
    assert!(SpeedProfile::compute(&pts, &caps, &fw, &gale, 5.0, 5.0).is_err());
}
