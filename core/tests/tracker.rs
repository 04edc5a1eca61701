//! Tracker tests at the paper's parameters (τx 0.25 s, τv 0.5 s, T 0.01 s), closed with the
//! vehicle line of Eq. (4).
mod common;

use sortie_core::Vec3;
use sortie_core::geometry::segment_distance;
use sortie_core::mission::VehicleProfile;
use sortie_core::reference::Reference;
use sortie_core::tracker::{Eq4Vehicle, Tracker, critical_damping};

/// Runs a step of size 1 m in x from rest; returns (max x, x at the end).
fn step_response(p: &VehicleProfile, steps: usize) -> (f32, f32) {
    let tr = Tracker::new(p, false);
    let mut v = Eq4Vehicle::new(Vec3::zeros(), p);
    let target = Vec3::new(1.0, 0.0, 0.0);
    let mut max_x = f32::MIN;
    for _ in 0..steps {
        let u = tr.command(&target, &Vec3::zeros(), &v.x, &v.v);
        v.step(&u);
        max_x = max_x.max(v.x[0]);
    }
    (max_x, v.x[0])
}

#[test]
fn unit_step_converges_without_overshoot() {
    let p = VehicleProfile::paper_fixed_wing();
    assert_eq!((p.tau_x, p.tau_v, p.period), (0.25, 0.5, 0.01));
    let (max_x, end) = step_response(&p, 1000);
    assert!(max_x <= 1.0, "overshoot: {max_x}");
    assert!((end - 1.0).abs() < 1e-3, "not converged after 10 s: {end}");
    // Monotone: every step moves towards the target.
    let tr = Tracker::new(&p, false);
    let mut v = Eq4Vehicle::new(Vec3::zeros(), &p);
    let mut last = 0.0;
    for _ in 0..1000 {
        let u = tr.command(&Vec3::new(1.0, 0.0, 0.0), &Vec3::zeros(), &v.x, &v.v);
        v.step(&u);
        assert!(v.x[0] >= last - 1e-7, "not monotone at x = {}", v.x[0]);
        last = v.x[0];
    }
}

/// Overshoot of the under-damped second-order step response at damping ratio `zeta`:
/// `exp(−π·ζ/√(1−ζ²))`.
fn second_order_overshoot(zeta: f64) -> f64 {
    (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
}

/// How far the discrete run may be from the continuous loop's overshoot, as a fraction of the
/// step. The vehicle line moves `x` with the previous period's velocity (forward Euler at
/// T = 0.01 s), a small delay that lowers the damping a little. Measured: 31.99 % against the
/// analytic 30.50 %. A damping gain as small as kd = 0.1 (ζ ≈ 0.39, 26.5 %) is outside.
const EQ4_OVERSHOOT_TOLERANCE: f64 = 0.02;

#[test]
fn literal_eq4_overshoots_by_about_thirty_percent() {
    // Why the profile carries a damping gain: Eq. (4) with kd = 0 at the paper's τx, τv closes
    // the loop τv·τx·s² + τx·s + 1, of damping ratio ζ = ½·√(τx/τv) ≈ 0.354, i.e. an overshoot
    // of exp(−πζ/√(1−ζ²)) ≈ 30.5 %. The run must show that overshoot, not just "some".
    let p = VehicleProfile {
        damping: 0.0,
        ..VehicleProfile::paper_fixed_wing()
    };
    let zeta = 0.5 * (f64::from(p.tau_x) / f64::from(p.tau_v)).sqrt();
    let want = second_order_overshoot(zeta);
    assert!((want - 0.305).abs() < 0.001, "analytic overshoot {want}");
    let (max_x, end) = step_response(&p, 2000);
    let overshoot = f64::from(max_x) - 1.0;
    println!(
        "literal Eq. (4) step: overshoot {:.2} %, analytic {:.2} % (ζ = {zeta:.3})",
        100.0 * overshoot,
        100.0 * want
    );
    assert!(
        (overshoot - want).abs() < EQ4_OVERSHOOT_TOLERANCE,
        "overshoot {overshoot:.4}, analytic {want:.4} at ζ = {zeta:.3}"
    );
    assert!((end - 1.0).abs() < 1e-3);
    assert!((critical_damping(0.25, 0.5) - (2.0 * 1.02 * 2f32.sqrt() - 1.0)).abs() < 1e-6);
}

#[test]
fn zero_steady_state_error_for_constant_reference() {
    let p = VehicleProfile::paper_fixed_wing();
    for ff in [false, true] {
        let tr = Tracker::new(&p, ff);
        let target = Vec3::new(12.5, -7.0, 30.0);
        let mut v = Eq4Vehicle::new(Vec3::new(0.0, 0.0, 25.0), &p);
        for _ in 0..2000 {
            let u = tr.command(&target, &Vec3::zeros(), &v.x, &v.v);
            v.step(&u);
        }
        for (k, want) in target.iter().enumerate() {
            let (x, vel) = (v.x[k], v.v[k]);
            assert!(
                (x - want).abs() < 1e-4 && vel.abs() < 1e-4,
                "ff={ff} axis {k}: {:?}",
                v.x
            );
        }
    }
}

#[test]
fn zero_steady_state_error_for_constant_velocity_reference() {
    // With feed-forward a reference moving at constant velocity is tracked with zero lag.
    let p = VehicleProfile::paper_fixed_wing();
    let tr = Tracker::new(&p, true);
    let vel = Vec3::new(8.0, 0.0, 0.0);
    let mut v = Eq4Vehicle::new(Vec3::zeros(), &p);
    let mut err = 0.0f32;
    for k in 0..3000 {
        let t = k as f32 * p.period;
        let r = Vec3::new(vel[0] * t, 0.0, 0.0);
        let u = tr.command(&r, &vel, &v.x, &v.v);
        v.step(&u);
        if k > 2500 {
            err = err.max((v.x[0] - vel[0] * (t + p.period)).abs());
        }
    }
    assert!(err < 1e-2, "lag {err}");
}

/// Max cross-track error flying the square (four 50 m legs, 8 m/s) with the Eq. (4) vehicle.
fn square_max_cross_track(
    p: &VehicleProfile,
    route: &[sortie_core::mission::Waypoint],
    ff: bool,
) -> f32 {
    let tr = Tracker::new(p, ff);
    let mut r = Reference::new();
    let mut v = Eq4Vehicle::new(route[0].pos, p);
    let t_end = route.last().unwrap().t + 5.0;
    let mut worst = 0.0f32;
    let mut k = 0;
    loop {
        let t = k as f32 * p.period;
        if t > t_end {
            break;
        }
        let rp = r.at(route, t);
        let u = tr.command(&rp.pos, &rp.vel, &v.x, &v.v);
        v.step(&u);
        let xte = route
            .windows(2)
            .map(|w| segment_distance(&v.x, &w[0].pos, &w[1].pos))
            .fold(f32::MAX, f32::min);
        worst = worst.max(xte);
        k += 1;
    }
    worst
}

/// The stated bounds at the paper's parameters. At a 90° corner the reference velocity jumps by
/// `Δv = √2·v`; the critically damped error loop (ωn = √(1/(τx·τv)) ≈ 2.83 rad/s) answers with a
/// peak deviation of about `Δv/(e·ωn)`: 1.47 m at 8 m/s, 0.92 m at vmin = 5 m/s. Measured:
/// 1.71 m and 1.01 m (command saturation at vmax adds a little). Asserted: 2.0 m at a constant
/// 8 m/s, 1.2 m when the schedule slows to vmin at each corner as the 1D optimal control does
/// (docs/method.md, Step 7: speed profiles).
const SQUARE_BOUND_CONSTANT_SPEED_M: f32 = 2.0;
const SQUARE_BOUND_SLOW_CORNERS_M: f32 = 1.2;

#[test]
fn square_route_stays_within_stated_cross_track_bound() {
    let p = VehicleProfile::paper_fixed_wing();
    let fast = square_max_cross_track(&p, &common::square_route(8.0, 7.75), true);
    let slow = square_max_cross_track(&p, &common::square_route_slow_corners(&p, 7.75), true);
    let literal = VehicleProfile { damping: 0.0, ..p };
    let lit = square_max_cross_track(&literal, &common::square_route(8.0, 7.75), false);
    println!(
        "square, fixed-wing, no wind: max cross-track {fast:.3} m (8 m/s), {slow:.3} m (vmin at corners), literal Eq. (4) without feed-forward {lit:.3} m"
    );
    assert!(fast < SQUARE_BOUND_CONSTANT_SPEED_M, "cross-track {fast} m");
    assert!(slow < SQUARE_BOUND_SLOW_CORNERS_M, "cross-track {slow} m");
    assert!(slow > 0.05, "a 90° corner must cost some deviation: {slow}");
}
