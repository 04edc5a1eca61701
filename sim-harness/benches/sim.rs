//! Simulation speed: vehicle-steps per second for fleets of 1, 4 and 16 vehicles on 1 and 2
//! threads, every part switched on (core step with neighbour reports, vehicle model, the paper's
//! gust, GPS error with CEP 2 m, clearance to true obstacles, cross-track, separation, metrics).
//!
//! Run: `cargo bench -p sortie-sim --bench sim` (or `cargo xtask bench sim`).

use std::hint::black_box;
use std::time::Instant;

use sortie_core::Vec3;
use sortie_core::autopilot::{Autopilot, NeighbourReport, StepInput};
use sortie_core::mission::{Mission, VehicleProfile};
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, timed_route};
use sortie_sim::{
    Fleet, GpsConfig, GustConfig, Obstacle, SimConfig, TraceConfig, WindConfig, World,
    WorldOptions, monte_carlo, run_traced,
};

/// A lawnmower survey of `lanes` passes, `length` m long and 20 m apart, offset by `x0`.
fn lawnmower(x0: f32, lanes: usize, length: f32, z: f32) -> Vec<[f32; 3]> {
    let mut c = Vec::new();
    for i in 0..lanes {
        let y = 20.0 * i as f32;
        let (a, b) = if i % 2 == 0 {
            (0.0, length)
        } else {
            (length, 0.0)
        };
        c.push([x0 + a, y, z]);
        c.push([x0 + b, y, z]);
    }
    c
}

fn fleet_missions(n: usize) -> (Vec<Mission>, World) {
    let p = VehicleProfile::paper_fixed_wing();
    let mut missions = Vec::new();
    let mut obstacles = Vec::new();
    for k in 0..n {
        let x0 = 320.0 * k as f32;
        let route = timed_route(
            &lawnmower(x0, 10, 200.0, p.alt_nominal),
            &p,
            OPEN_FIELD_HALF_WIDTH,
            0.0,
        );
        missions.push(mission(k as u8, n as u8, p, &route).expect("valid bench mission"));
        // Buildings around the survey area, 15 m outside it.
        let x0 = f64::from(x0);
        for j in 0..10 {
            let s = 20.0 * j as f64;
            obstacles.push(Obstacle::rectangle(x0 + s, -35.0, x0 + s + 12.0, -15.0));
            obstacles.push(Obstacle::rectangle(x0 + s, 195.0, x0 + s + 12.0, 215.0));
            obstacles.push(Obstacle::rectangle(x0 - 35.0, s, x0 - 15.0, s + 12.0));
            obstacles.push(Obstacle::rectangle(x0 + 215.0, s, x0 + 235.0, s + 12.0));
        }
    }
    let world = World::new(obstacles, WorldOptions::default()).expect("valid bench world");
    (missions, world)
}

/// CPU time of the whole process (all threads), seconds, from `/proc/self/stat` (Linux; clock
/// ticks of 10 ms). The machine is shared, so wall time alone understates the speed.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
        return f64::NAN;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    // After the command name: state is field 3 overall, utime 14 and stime 15.
    let tick = |i: usize| {
        f.get(i - 3)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (tick(14) + tick(15)) / 100.0
}

fn core_only(m: &Mission, neighbours: usize) -> f64 {
    // Neighbours far away (5 km north): reported but never in conflict.
    let reports: Vec<NeighbourReport> = (0..neighbours)
        .map(|i| NeighbourReport {
            vehicle: (i + 1) as u8,
            pos: Vec3::new(0.0, 5000.0 + 100.0 * i as f32, 30.0),
            vel: Vec3::zeros(),
            t: 0.0,
        })
        .collect();
    let end = m.route.last().map_or(0.0, |w| w.t);
    let steps = (end / m.profile.period) as usize;
    let repeats = 40;
    let cpu0 = cpu_seconds();
    for _ in 0..repeats {
        let mut ap = Autopilot::new(m.clone());
        let mut x = m.route[0].pos;
        let mut v = Vec3::zeros();
        for k in 0..steps {
            let mut input = StepInput::new(k as f32 * m.profile.period, x, v);
            input.neighbours = &reports;
            let out = ap.step(&input);
            v = out.velocity_setpoint;
            x += v * m.profile.period;
        }
        black_box(x);
    }
    (repeats * steps) as f64 / (cpu_seconds() - cpu0)
}

fn main() {
    let config = SimConfig {
        seed: 1,
        wind: WindConfig {
            gust: Some(GustConfig::PAPER),
            ..WindConfig::default()
        },
        gps: GpsConfig::default(),
        ..SimConfig::default()
    };
    println!("sortie-sim: vehicle-steps per second (T = 0.01 s, fixed-wing, lawnmower 10 × 200 m,");
    println!(
        "paper gust every 20 s, GPS CEP 2 m, 80 buildings per vehicle, neighbour reports, all metrics)"
    );
    println!();
    println!("(wall = elapsed time; cpu = vehicle-steps per CPU-second, i.e. per busy core)");
    println!();
    println!(
        "{:>8} {:>7} {:>5} {:>13} {:>8} {:>8} {:>16} {:>16} {:>12}",
        "vehicles",
        "threads",
        "runs",
        "vehicle-steps",
        "wall s",
        "cpu s",
        "wall veh-steps/s",
        "cpu veh-steps/s",
        "cpu ns/step"
    );
    for n in [1usize, 4, 16] {
        let (missions, world) = fleet_missions(n);
        let fleet = Fleet::from_missions(missions, 50.0).expect("valid bench fleet");
        let runs = (256 / n).max(4) as u64;
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            // Warm-up, then the measured campaign.
            pool.install(|| monte_carlo(&fleet, &world, &config, 2, 99));
            let cpu0 = cpu_seconds();
            let start = Instant::now();
            let c = pool.install(|| monte_carlo(&fleet, &world, &config, runs, 7));
            let secs = start.elapsed().as_secs_f64();
            let cpu = cpu_seconds() - cpu0;
            let steps = c.vehicle_steps as f64;
            println!(
                "{:>8} {:>7} {:>5} {:>13} {:>8.3} {:>8.2} {:>16.3e} {:>16.3e} {:>12.1} {:>10}",
                n,
                threads,
                runs,
                c.vehicle_steps,
                secs,
                cpu,
                steps / secs,
                steps / cpu,
                1e9 * cpu / steps,
                c.incomplete_runs
            );
        }
    }
    // The cost of tracing (opt-in): the same 4-vehicle campaign through `run_traced` with the
    // default 1 s samples, one thread.
    let (missions, world) = fleet_missions(4);
    let fleet = Fleet::from_missions(missions, 50.0).expect("valid bench fleet");
    let tc = TraceConfig::default();
    let cpu0 = cpu_seconds();
    let mut steps = 0u64;
    let mut samples = 0usize;
    for i in 0..16u64 {
        let cfg = SimConfig {
            seed: sortie_sim::seed::run_seed(7, i),
            ..config
        };
        let (m, t) = run_traced(&fleet, &world, &cfg, &tc).expect("valid trace config");
        steps += m.vehicle_steps;
        samples += t.vehicles.iter().map(|v| v.samples.len()).sum::<usize>();
    }
    let cpu = cpu_seconds() - cpu0;
    println!(
        "traced (run_traced, 1 s samples), 4 vehicles, 16 runs: {:.1} cpu ns/step, {samples} samples",
        1e9 * cpu / steps as f64
    );
    // The verification model (`sortie verify`): the same 4-vehicle fleet with every error
    // source at its budget and one vehicle and one link lost per flight, on 2 threads.
    {
        use rayon::prelude::*;
        use sortie_sim::faults::{ErrorModel, FlightFaults};
        let (missions, world) = fleet_missions(4);
        let world = World::with_map_error(world.obstacles().to_vec(), WorldOptions::default(), 6.0)
            .expect("valid bench world");
        let fleet = Fleet::from_missions(missions, 50.0).expect("valid bench fleet");
        let model = ErrorModel::full(1.0, 6.0, 4.0);
        let cfg = model.sim_config(&config, 7.5, 30.0);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("thread pool");
        let cpu0 = cpu_seconds();
        let start = Instant::now();
        let steps: u64 = pool.install(|| {
            (0..64u64)
                .into_par_iter()
                .map(|i| {
                    let seed = sortie_sim::seed::run_seed(7, i);
                    let faults = FlightFaults::draw(&model, &fleet, world.obstacles().len(), seed);
                    let c = SimConfig { seed, ..cfg };
                    sortie_sim::run_faulted(&fleet, &world, &c, &faults).vehicle_steps
                })
                .sum()
        });
        let secs = start.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        println!(
            "verification model (faults, moved obstacles, turbulence), 4 vehicles, 64 flights, 2 threads: {:.3e} wall vehicle-steps/s, {:.1} cpu ns/step",
            steps as f64 / secs,
            1e9 * cpu / steps as f64
        );
    }
    let (missions, _) = fleet_missions(16);
    println!();
    for neighbours in [0usize, 3, 15] {
        let rate = core_only(&missions[0], neighbours);
        println!(
            "core alone (Autopilot::step, {neighbours:>2} neighbour reports): {:.3e} steps per CPU-second, {:.1} ns/step",
            rate,
            1e9 / rate
        );
    }
}
