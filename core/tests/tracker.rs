//! Tracker tests at the paper's parameters.
use sortie_core::mission::VehicleProfile;
use sortie_core::tracker::{Eq4Vehicle, Tracker};

#[test]
fn unit_step_converges_without_overshoot() {
    let p = VehicleProfile::paper_fixed_wing();
    let tr = Tracker::new(&p, false);
    let mut v = Eq4Vehicle::new([0.0; 3], &p);
    let target = [1.0, 0.0, 0.0];
    let mut max_x = 0.0f32;
    for _ in 0..1000 {
        let u = tr.command(&target, &[0.0; 3], &v.x, &v.v);
        v.step(&u);
        max_x = max_x.max(v.x[0]);
    }
    assert!(max_x <= 1.0, "overshoot: {max_x}");
    assert!((v.x[0] - 1.0).abs() < 1e-3, "not converged: {}", v.x[0]);
}
