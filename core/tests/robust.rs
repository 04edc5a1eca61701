//! No input wedges the core (docs/method.md, Onboard estimate): arbitrary sequences of step
//! inputs (non-finite and jumping fixes, silent links, clocks running backwards or leaping,
//! garbage neighbour reports, every command at any moment) followed by 5 s of nominal inputs.
mod common;

use proptest::prelude::*;
use sortie_core::mission::{Mission, VehicleProfile};
use sortie_core::tracker::Eq4Vehicle;
use sortie_core::{Autopilot, Command, FlightState, NeighbourReport, StepInput, Vec3};

/// What is wrong with the inputs during one segment.
#[derive(Clone, Copy, Debug)]
enum Fault {
    None,
    /// The reported position is this value (any f32, NaN and ∞ included).
    Position([f32; 3]),
    /// The true position shifted by this offset.
    Jump([f32; 3]),
    /// The reported velocity is this value.
    Velocity([f32; 3]),
    /// No fresh fix.
    Silent,
    /// The mission time is shifted by this (backwards or forwards).
    ClockShift(f32),
    /// The mission time is this value.
    Clock(f32),
}

/// A neighbour report relative to the vehicle: (id, position offset, velocity, age).
type Garbage = (u8, [f32; 3], [f32; 3], f32);

#[derive(Clone, Debug)]
struct Segment {
    steps: u16,
    fault: Fault,
    command: Option<Command>,
    neighbours: Vec<Garbage>,
}

fn wild() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => -50.0f32..50.0,
        2 => -1.0e4f32..1.0e4,
        1 => any::<f32>(),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(f32::MAX),
    ]
}

fn vec3() -> impl Strategy<Value = [f32; 3]> {
    [wild(), wild(), wild()]
}

fn fault() -> impl Strategy<Value = Fault> {
    prop_oneof![
        3 => Just(Fault::None),
        2 => vec3().prop_map(Fault::Position),
        2 => vec3().prop_map(Fault::Jump),
        1 => vec3().prop_map(Fault::Velocity),
        2 => Just(Fault::Silent),
        2 => wild().prop_map(Fault::ClockShift),
        1 => wild().prop_map(Fault::Clock),
    ]
}

fn command() -> impl Strategy<Value = Option<Command>> {
    prop_oneof![
        4 => Just(None),
        1 => Just(Some(Command::ReverseLaunch)),
        1 => any::<u8>().prop_map(|k| Some(Command::VehicleLost(k))),
        1 => (0u8..3).prop_map(|k| Some(Command::VehicleLost(k))),
        1 => Just(Some(Command::Hold)),
        1 => Just(Some(Command::Resume)),
        1 => Just(Some(Command::ReturnToBase)),
    ]
}

fn segment() -> impl Strategy<Value = Segment> {
    (
        1u16..400,
        fault(),
        command(),
        prop::collection::vec((any::<u8>(), vec3(), vec3(), wild()), 0..4),
    )
        .prop_map(|(steps, fault, command, neighbours)| Segment {
            steps,
            fault,
            command,
            neighbours,
        })
}

/// The rich mission (roadmap, neighbours, three layers) with `profile`, and contingencies for
/// the loss of vehicles 0 and 2.
fn mission(profile: VehicleProfile) -> Vec<u8> {
    let mut m: Mission = common::rich_mission();
    m.profile = profile;
    for w in m.route.iter_mut() {
        w.speed = w.speed.clamp(profile.vmin, profile.vmax);
    }
    common::encode(
        &m,
        &[common::contingency_for(0), common::contingency_for(2)],
    )
}

/// Flies `segments` then 5 s of nominal inputs; checks every output, and returns the final
/// state and the distance the vehicle covered in the last second.
fn fly(blob: &[u8], segments: &[Segment]) -> Result<(FlightState, f32), TestCaseError> {
    let mut ap = Autopilot::from_blob(blob);
    prop_assert!(ap.rejection().is_none());
    let m = ap.mission().clone();
    let p = m.profile;
    let mut veh = Eq4Vehicle::new(m.route[0].pos, &p);
    let mut t = 0.0f32;
    let nominal = Segment {
        steps: (5.0 / p.period).round() as u16,
        fault: Fault::None,
        command: None,
        neighbours: Vec::new(),
    };
    let mut track = Vec::new();
    let mut state = ap.state();
    for seg in segments.iter().chain(std::iter::once(&nominal)) {
        for k in 0..seg.steps {
            let (mut position, mut velocity, mut time, mut fresh) = (veh.x, veh.v, t, true);
            match seg.fault {
                Fault::None => {}
                Fault::Position(x) => position = x.into(),
                Fault::Jump(d) => position += Vec3::from(d),
                Fault::Velocity(v) => velocity = v.into(),
                Fault::Silent => fresh = false,
                Fault::ClockShift(s) => time += s,
                Fault::Clock(c) => time = c,
            }
            let reports: Vec<NeighbourReport> = seg
                .neighbours
                .iter()
                .map(|&(vehicle, d, vel, age)| NeighbourReport {
                    vehicle,
                    pos: veh.x + Vec3::from(d),
                    vel: vel.into(),
                    t: time - age,
                })
                .collect();
            let input = StepInput {
                t: time,
                position,
                velocity,
                fresh,
                command: if k == 0 { seg.command } else { None },
                neighbours: &reports,
                blob,
            };
            let out = ap.step(&input);
            let u = out.velocity_setpoint;
            prop_assert!(
                u.iter().all(|c| c.is_finite()) && u.norm() <= p.vmax * 1.001,
                "setpoint {u:?} at t = {t} in {:?}",
                out.state
            );
            state = out.state;
            veh.step(&u);
            track.push(veh.x);
            t += p.period;
        }
    }
    let last_second = (1.0 / p.period) as usize;
    let moved = track[track.len() - last_second..]
        .windows(2)
        .map(|w| (w[1] - w[0]).norm())
        .sum();
    Ok((state, moved))
}

fn check(profile: VehicleProfile, segments: &[Segment]) -> Result<(), TestCaseError> {
    use FlightState::*;
    let (state, moved) = fly(&mission(profile), segments)?;
    prop_assert!(
        matches!(state, Follow | Fallback | Hold | Return | Done),
        "wedged in {state:?}"
    );
    if profile.vmin > 0.0 && state != Done {
        // A fixed-wing is flying: following, loitering or returning, never frozen.
        prop_assert!(
            moved >= 0.5 * profile.vmin,
            "{state:?}: {moved} m in the last second"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    #[test]
    fn fixed_wing_is_never_wedged(segments in prop::collection::vec(segment(), 1..8)) {
        check(VehicleProfile::paper_fixed_wing(), &segments)?;
    }

    #[test]
    fn multirotor_is_never_wedged(segments in prop::collection::vec(segment(), 1..8)) {
        check(VehicleProfile::paper_multirotor(), &segments)?;
    }
}
