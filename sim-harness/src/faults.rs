//! The error and fault model of a verification flight: every error source drawn at `S` times its
//! budget value, and the faults a fleet must survive (docs/method.md, Verification).
//!
//! An [`ErrorModel`] is fixed for a campaign; [`FlightFaults::draw`] turns it and one flight's
//! seed into that flight's concrete faults, so a flight is replayed by its seed alone:
//!
//! * **map error**: every true obstacle displaced by `d` and grown by `g` with
//!   `|d| + g = S · e_map` (the whole allowance, split at random, in a random direction);
//! * **GPS**: bias and correlated noise at a CEP of `S · e_pos / 2` (the budget's `e_pos` is two
//!   CEPs), *jumps* (the bias re-drawn at once, as when the receiver changes satellites),
//!   *dropouts* (no fix for 0.1–1 s, shorter than the lost-link timeout) and *glitches* (a fix
//!   50–500 m off for 0.2–1 s, which the core's innovation gate must reject), each at `S` events
//!   per [`EVENT_MINUTES`] minutes per vehicle on average;
//! * **wind**: the plan's steady wind, the paper's gust at `S · a_w` pushing to a random side,
//!   and turbulence with MIL-F-8785C low-altitude length scales, at `S` times the budget's
//!   intensity ([`budget_turbulence`]);
//! * **vehicle**: the true velocity time constant `τ_v` jittered uniformly by `±0.2 · S`;
//! * **loss**: one vehicle (fleets of two or more) removed at a random time; the others are told
//!   [`DETECTION_DELAY_S`] later (`Command::VehicleLost`) and fly their contingency;
//! * **lost link**: one other vehicle's position input goes silent at a random time for 1.5–10
//!   lost-link timeouts, so its lost-link failsafe fires.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sortie_core::autopilot::Command;

use crate::fleet::{Fleet, SimConfig};
use crate::gps::GpsConfig;
use crate::wind::{GustConfig, GustSide, TurbulenceConfig, WindConfig};

/// Mean time between GPS events of one kind per vehicle at `S = 1`, minutes.
pub const EVENT_MINUTES: f64 = 2.0;
/// Time from a vehicle's loss to the others' `VehicleLost` command, s.
pub const DETECTION_DELAY_S: f64 = 2.0;
/// The RNG stream of a flight's fault draws (vehicle streams are their ids, below 16).
const FAULT_STREAM: u64 = 1 << 20;

/// What a campaign injects, and at which scale.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ErrorModel {
    /// `S`: every error source at `S` times its budget value.
    pub scale: f64,
    /// Map error of the budget, m.
    pub e_map: f64,
    /// Position error of the budget (two CEPs), m.
    pub e_pos: f64,
    /// GPS jumps, dropouts and glitches.
    pub gps_events: bool,
    /// Turbulence.
    pub turbulence: bool,
    /// Relative jitter of the velocity time constant at `S = 1` (0.2: ±20 %).
    pub tau_jitter: f64,
    /// Lose one vehicle per flight.
    pub lose_vehicle: bool,
    /// Silence one vehicle's position input per flight.
    pub lost_link: bool,
}

/// The turbulence the error budget covers, for a vehicle flying at `airspeed` at `altitude`:
/// MIL-F-8785C low-altitude length scales, and the horizontal intensity `σ_u` at which the
/// 1-σ change of the turbulent wind over the paper's gust duration `D` displaces the vehicle,
/// uncorrected, as far as the budget's gust does (`½ a_w D²`, 1.25 m): with the first-order
/// correlation `τ = L_u / V`, the wind changes by `σ_u √(2(1 − e^(−D/τ)))` over `D`, and a ramp
/// to that change displaces by half of it times `D`, so `σ_u = a_w D / √(2(1 − e^(−D/τ)))`
/// (≈ 0.75 m/s at 30 m and 7.5 m/s). The vertical intensity keeps the specification's ratio to
/// the horizontal.
pub fn budget_turbulence(airspeed: f64, altitude: f64) -> TurbulenceConfig {
    let shape = TurbulenceConfig::low_altitude(10.0, altitude, airspeed);
    let g = GustConfig::PAPER;
    let tau = shape.length_horizontal / shape.airspeed.max(1.0);
    let change = (2.0 * (1.0 - (-g.duration / tau).exp())).sqrt();
    let sigma_u = g.accel * g.duration / change.max(1e-9);
    let ratio = sigma_u / shape.sigma_horizontal.max(1e-9);
    TurbulenceConfig {
        sigma_horizontal: sigma_u,
        sigma_vertical: shape.sigma_vertical * ratio,
        ..shape
    }
}

impl ErrorModel {
    /// Every source and fault on, at scale `scale`, for the budget `e_map`, `e_pos`.
    pub fn full(scale: f64, e_map: f64, e_pos: f64) -> Self {
        Self {
            scale,
            e_map,
            e_pos,
            gps_events: true,
            turbulence: true,
            tau_jitter: 0.2,
            lose_vehicle: true,
            lost_link: true,
        }
    }

    /// How far an obstacle moves (displacement plus growth), m.
    pub fn map_shift(&self) -> f64 {
        (self.scale * self.e_map).max(0.0)
    }

    /// The run settings of this model over `base` (its seed, steady wind and extra time kept):
    /// GPS at `S · e_pos / 2` CEP, the paper's gust at `S · a_w` to random sides, turbulence at
    /// `S` times [`budget_turbulence`] for a vehicle flying at `airspeed` at `altitude`.
    pub fn sim_config(&self, base: &SimConfig, airspeed: f64, altitude: f64) -> SimConfig {
        let s = self.scale.max(0.0);
        let turbulence = self.turbulence.then(|| {
            let t = budget_turbulence(airspeed, altitude);
            TurbulenceConfig {
                sigma_horizontal: s * t.sigma_horizontal,
                sigma_vertical: s * t.sigma_vertical,
                ..t
            }
        });
        SimConfig {
            gps: GpsConfig {
                cep: s * self.e_pos / 2.0,
                ..GpsConfig::default()
            },
            wind: WindConfig {
                steady: base.wind.steady,
                gust: Some(GustConfig {
                    accel: s * GustConfig::PAPER.accel,
                    side: GustSide::Random,
                    ..GustConfig::PAPER
                }),
                turbulence,
            },
            ..*base
        }
    }
}

/// One vehicle's faults in one flight (times are mission seconds, intervals half-open).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VehicleFaults {
    /// True velocity time constant over the mission's.
    pub tau_factor: f64,
    /// Intervals without a fresh position (dropouts and the lost link), sorted.
    pub silent: Vec<(f64, f64)>,
    /// Intervals whose fixes are off by the offset (glitches), sorted.
    pub glitches: Vec<(f64, f64, [f64; 3])>,
    /// Times the GPS bias is re-drawn (jumps), sorted.
    pub jumps: Vec<f64>,
    /// When the vehicle is lost (removed from the flight).
    pub lost_at: Option<f64>,
    /// Commands received, sorted by time.
    pub commands: Vec<(f64, Command)>,
}

/// Everything injected into one flight.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FlightFaults {
    /// Per true obstacle `[dx, dy, g]` (empty: the obstacles are where the map says).
    pub shifts: Vec<[f64; 3]>,
    /// Per vehicle, in the fleet's input order (empty: no vehicle faults).
    pub vehicles: Vec<VehicleFaults>,
    /// Input index of the lost vehicle.
    pub lost_vehicle: Option<usize>,
    /// Input index of the vehicle whose link is lost, and the interval.
    pub lost_link: Option<(usize, f64, f64)>,
}

/// Poisson event times at `rate` per second over `[t0, t1)`.
fn poisson_times(rng: &mut ChaCha8Rng, rate: f64, t0: f64, t1: f64) -> Vec<f64> {
    let mut out = Vec::new();
    if !(rate > 0.0 && t1 > t0) {
        return out;
    }
    let mut t = t0;
    loop {
        let u: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
        t += -u.ln() / rate;
        if t >= t1 || out.len() >= 10_000 {
            return out;
        }
        out.push(t);
    }
}

impl FlightFaults {
    /// No faults: the flight as `sortie_sim::run` flies it.
    pub fn none() -> Self {
        Self::default()
    }

    /// The faults of the flight with seed `seed` under `model`, for `fleet` among `obstacles`
    /// true obstacles. Deterministic in its arguments.
    pub fn draw(model: &ErrorModel, fleet: &Fleet, obstacles: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(FAULT_STREAM);
        let s = model.scale.max(0.0);
        let m = model.map_shift();
        let shifts = if m > 0.0 {
            (0..obstacles)
                .map(|_| {
                    let u: f64 = rng.random_range(0.0..1.0);
                    let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                    let d = m * (1.0 - u);
                    [d * a.cos(), d * a.sin(), m * u]
                })
                .collect()
        } else {
            Vec::new()
        };
        let end = fleet.planned_end();
        let n = fleet.len();
        let timeouts: Vec<f64> = fleet
            .missions()
            .map(|m| f64::from(m.failsafe.lost_link_timeout).max(0.1))
            .collect();
        let rate = s / (EVENT_MINUTES * 60.0);
        let mut vehicles: Vec<VehicleFaults> = (0..n)
            .map(|i| {
                let j = model.tau_jitter * s;
                let tau_factor = if j > 0.0 {
                    rng.random_range((1.0 - j).max(0.05)..=(1.0 + j))
                } else {
                    1.0
                };
                let mut v = VehicleFaults {
                    tau_factor,
                    ..VehicleFaults::default()
                };
                if model.gps_events {
                    v.jumps = poisson_times(&mut rng, rate, 0.0, end);
                    for t in poisson_times(&mut rng, rate, 0.0, end) {
                        let d = rng.random_range(0.1..1.0f64).min(0.9 * timeouts[i]);
                        v.silent.push((t, t + d));
                    }
                    for t in poisson_times(&mut rng, rate, 0.0, end) {
                        let d = rng.random_range(0.2..1.0);
                        let r = rng.random_range(50.0..500.0);
                        let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                        v.glitches.push((t, t + d, [r * a.cos(), r * a.sin(), 0.0]));
                    }
                }
                v
            })
            .collect();
        let mut lost_vehicle = None;
        if model.lose_vehicle && n >= 2 {
            let k = rng.random_range(0..n);
            let t = rng.random_range(0.05..0.8) * end;
            vehicles[k].lost_at = Some(t);
            let id = fleet.missions().nth(k).map_or(0, |m| m.vehicle_id);
            for (i, v) in vehicles.iter_mut().enumerate() {
                if i != k {
                    v.commands
                        .push((t + DETECTION_DELAY_S, Command::VehicleLost(id)));
                }
            }
            lost_vehicle = Some(k);
        }
        let mut lost_link = None;
        if model.lost_link && n >= 1 {
            let k = match lost_vehicle {
                Some(l) if n >= 2 => (l + rng.random_range(1..n)) % n,
                _ => rng.random_range(0..n),
            };
            let t = rng.random_range(0.05..0.8) * end;
            let d = rng.random_range(1.5..10.0) * timeouts[k];
            vehicles[k].silent.push((t, t + d));
            lost_link = Some((k, t, t + d));
        }
        for v in &mut vehicles {
            v.silent.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        Self {
            shifts,
            vehicles,
            lost_vehicle,
            lost_link,
        }
    }
}

/// A vehicle's walk through its [`VehicleFaults`] during a run (cursors, no allocation).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct FaultCursor {
    silent: usize,
    glitch: usize,
    jump: usize,
    command: usize,
}

/// What the faults do to one control step.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StepFaults {
    /// No fresh position this step.
    pub silent: bool,
    /// Added to the fix.
    pub offset: [f64; 3],
    /// Re-draw the GPS bias before this step's fix.
    pub jump: bool,
    /// A command received this step.
    pub command: Option<Command>,
    /// The vehicle is lost now.
    pub lost: bool,
}

impl FaultCursor {
    /// The faults of the step at `t` (steps come in increasing `t`).
    pub(crate) fn at(&mut self, f: &VehicleFaults, t: f64) -> StepFaults {
        let mut out = StepFaults::default();
        // Intervals may overlap (a dropout inside the lost link): any covering one silences.
        while self.silent < f.silent.len() && f.silent[self.silent].1 <= t {
            self.silent += 1;
        }
        out.silent = f.silent[self.silent..]
            .iter()
            .take_while(|iv| iv.0 <= t)
            .any(|iv| t < iv.1);
        while self.glitch < f.glitches.len() && f.glitches[self.glitch].1 <= t {
            self.glitch += 1;
        }
        if let Some(g) = f.glitches.get(self.glitch)
            && g.0 <= t
        {
            out.offset = g.2;
        }
        while self.jump < f.jumps.len() && f.jumps[self.jump] <= t {
            self.jump += 1;
            out.jump = true;
        }
        if let Some(&(tc, c)) = f.commands.get(self.command)
            && tc <= t
        {
            self.command += 1;
            out.command = Some(c);
        }
        out.lost = f.lost_at.is_some_and(|tl| tl <= t);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{OPEN_FIELD_HALF_WIDTH, mission, square};
    use sortie_core::mission::VehicleProfile;

    fn fleet(n: u8) -> Fleet {
        let p = VehicleProfile::paper_fixed_wing();
        let missions = (0..n)
            .map(|k| mission(k, n, p, &square(200.0, &p, OPEN_FIELD_HALF_WIDTH)).unwrap())
            .collect();
        Fleet::from_missions(missions, 50.0).unwrap()
    }

    #[test]
    fn draws_are_deterministic_and_within_the_model() {
        let f = fleet(3);
        let model = ErrorModel::full(1.5, 6.0, 4.0);
        let a = FlightFaults::draw(&model, &f, 40, 7);
        assert_eq!(a, FlightFaults::draw(&model, &f, 40, 7));
        assert_ne!(a, FlightFaults::draw(&model, &f, 40, 8));
        assert_eq!(a.shifts.len(), 40);
        for [dx, dy, g] in &a.shifts {
            let total = (dx * dx + dy * dy).sqrt() + g;
            assert!((total - 9.0).abs() < 1e-9, "{total}");
        }
        let lost = a.lost_vehicle.unwrap();
        let (link, t0, t1) = a.lost_link.unwrap();
        assert_ne!(lost, link);
        assert!(t1 - t0 >= 1.5 * 2.0 && t1 - t0 <= 10.0 * 2.0);
        for (i, v) in a.vehicles.iter().enumerate() {
            assert!((0.7..=1.3).contains(&v.tau_factor));
            assert_eq!(v.lost_at.is_some(), i == lost);
            assert_eq!(v.commands.len(), usize::from(i != lost));
        }
    }

    #[test]
    fn budget_turbulence_displaces_like_the_budget_gust() {
        let t = budget_turbulence(7.5, 30.0);
        let tau = t.length_horizontal / 7.5;
        let d = GustConfig::PAPER.duration;
        let change = t.sigma_horizontal * (2.0 * (1.0 - (-d / tau).exp())).sqrt();
        let displacement = 0.5 * change * d;
        assert!((displacement - GustConfig::PAPER.open_loop_displacement()).abs() < 1e-9);
        assert!(
            t.sigma_horizontal > 0.5 && t.sigma_horizontal < 1.0,
            "{t:?}"
        );
        assert!(t.sigma_vertical < t.sigma_horizontal);
    }

    #[test]
    fn the_cursor_walks_the_schedule() {
        let v = VehicleFaults {
            tau_factor: 1.0,
            silent: vec![(1.0, 2.0), (1.5, 5.0)],
            glitches: vec![(3.0, 3.5, [100.0, 0.0, 0.0])],
            jumps: vec![4.0],
            lost_at: Some(6.0),
            commands: vec![(2.5, Command::VehicleLost(1))],
        };
        let mut c = FaultCursor::default();
        let mut seen = Vec::new();
        for k in 0..70 {
            let t = f64::from(k) * 0.1;
            let s = c.at(&v, t);
            seen.push((
                s.silent,
                s.offset[0] > 0.0,
                s.jump,
                s.command.is_some(),
                s.lost,
            ));
        }
        let silent: Vec<usize> = (0..70).filter(|&k| seen[k].0).collect();
        assert_eq!(silent.first(), Some(&10));
        assert_eq!(silent.last(), Some(&49));
        assert_eq!(silent.len(), 40);
        assert_eq!((0..70).filter(|&k| seen[k].1).count(), 5);
        assert_eq!((0..70).filter(|&k| seen[k].2).collect::<Vec<_>>(), [40]);
        assert_eq!((0..70).filter(|&k| seen[k].3).collect::<Vec<_>>(), [25]);
        assert_eq!((0..70).position(|k| seen[k].4), Some(60));
    }
}
