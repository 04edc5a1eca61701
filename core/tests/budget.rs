//! The RAM budget of the core: decoded mission at full capacity plus all core state.
use sortie_core::mission::Mission;
use sortie_core::route::RoutePlanner;
use sortie_core::{Autopilot, Vec3};

/// Target from issue 2: decoded mission + core state within 160 KiB (STM32F4-class, 192 KiB).
const BUDGET: usize = 160 * 1024;

#[test]
fn autopilot_fits_the_ram_budget() {
    let (m, a, r) = (
        size_of::<Mission>(),
        size_of::<Autopilot>(),
        size_of::<RoutePlanner>(),
    );
    println!("Mission {m} B, RoutePlanner {r} B, Autopilot {a} B (budget {BUDGET} B)");
    assert!(a <= BUDGET, "Autopilot is {a} B");
    assert!(m + r <= a);
}

/// A mutable static of the empty autopilot, as a firmware keeps it (`nm` shows it in `.bss`:
/// `Autopilot::empty()` is all-zero, so it costs no flash initialiser).
static SLOT: std::sync::Mutex<Autopilot> = std::sync::Mutex::new(Autopilot::empty());

#[test]
fn empty_autopilot_is_const_and_idle() {
    let mut guard = SLOT.lock().unwrap();
    let out = guard.step(&sortie_core::StepInput::new(
        0.5,
        Vec3::zeros(),
        Vec3::zeros(),
    ));
    assert_eq!(out.velocity_setpoint, Vec3::zeros());
    drop(guard);
    static EMPTY: Autopilot = Autopilot::empty();
    let mut ap = EMPTY.clone();
    let out = ap.step(&sortie_core::StepInput::new(
        1.0,
        Vec3::zeros(),
        Vec3::zeros(),
    ));
    assert_eq!(out.velocity_setpoint, Vec3::zeros());
}
