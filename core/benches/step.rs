//! Cost of the onboard core: one control step, decoding a full-capacity blob, and the
//! return-to-base Dijkstra at capacity; plus the RAM the core holds. Prints a table.
//!
//! `cargo bench -p sortie-core --bench step` (or `cargo xtask bench step`).
//! `step --callgrind N` runs only N nominal steps, for
//! `valgrind --tool=callgrind --toggle-collect='*Autopilot*step*'`.

mod capacity;

use std::hint::black_box;
use std::time::Instant;

use heapless::Vec as HVec;
use sortie_core::mission::{self, Mission};
use sortie_core::route::RoutePlanner;
use sortie_core::tracker::Eq4Vehicle;
use sortie_core::{Autopilot, NeighbourReport, StepInput};

fn encode(m: &Mission, cs: &[mission::Contingency]) -> Vec<u8> {
    let mut buf = vec![0u8; sortie_core::config::MAX_BLOB_BYTES];
    let n = mission::encode_with_contingencies(m, cs, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

fn reports(t: f32) -> Vec<NeighbourReport> {
    (1..16u8)
        .map(|v| NeighbourReport {
            vehicle: v,
            pos: [v as f32 * 20.0, 200.0, 30.0].into(),
            vel: [0.0, -8.0, 0.0].into(),
            t,
        })
        .collect()
}

/// Runs `n` steps of the full mission with 15 neighbour reports per step; returns ns/step.
fn steps(ap: &mut Autopilot, blob: &[u8], n: usize, with_reports: bool) -> f64 {
    let p = ap.mission().profile;
    let mut veh = Eq4Vehicle::new(ap.mission().route[0].pos, &p);
    let reps = reports(0.0);
    let start = Instant::now();
    for k in 0..n {
        let t = k as f32 * p.period;
        let input = StepInput {
            t,
            position: veh.x,
            velocity: veh.v,
            fresh: true,
            command: None,
            neighbours: if with_reports { &reps } else { &[] },
            blob,
        };
        let out = ap.step(black_box(&input));
        veh.step(&out.velocity_setpoint);
    }
    start.elapsed().as_nanos() as f64 / n as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (m, cs) = capacity::full();
    let blob = encode(&m, &cs);
    if let Some(i) = args.iter().position(|a| a == "--callgrind") {
        let n: usize = args
            .get(i + 1)
            .and_then(|s| s.parse().ok())
            .unwrap_or(10_000);
        let mut ap = Autopilot::from_blob(&blob);
        steps(&mut ap, &blob, n, true);
        println!("ran {n} steps");
        return;
    }

    println!(
        "sortie-core benchmark (host, {} build)",
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        }
    );
    println!();
    println!("| what | value |");
    println!("|---|---|");
    println!(
        "| size_of::<Mission>() at any fill (fixed capacity) | {} B ({:.1} KiB) |",
        size_of::<Mission>(),
        size_of::<Mission>() as f64 / 1024.0
    );
    println!(
        "| size_of::<RoutePlanner>() | {} B ({:.1} KiB) |",
        size_of::<RoutePlanner>(),
        size_of::<RoutePlanner>() as f64 / 1024.0
    );
    println!(
        "| size_of::<Autopilot>() (mission + all core state) | {} B ({:.1} KiB) |",
        size_of::<Autopilot>(),
        size_of::<Autopilot>() as f64 / 1024.0
    );
    println!(
        "| full-capacity blob (1024 wp, 2048 nodes, 3072 edges, 15 neighbours, 15 contingencies) | {} B ({:.1} KiB) |",
        blob.len(),
        blob.len() as f64 / 1024.0
    );

    // Decode (CRC + validation of everything, streaming through the contingencies).
    let mut target = Mission::default();
    let reps = 20;
    let t0 = Instant::now();
    for _ in 0..reps {
        mission::decode_into(black_box(&blob), &mut target).unwrap();
    }
    println!(
        "| decode + validate full blob | {:.2} ms |",
        t0.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    let mut out = HVec::new();
    let t0 = Instant::now();
    for _ in 0..reps {
        mission::contingency(&blob, &target, 15, &mut out).unwrap();
    }
    println!(
        "| read last contingency from blob bytes | {:.3} ms |",
        t0.elapsed().as_secs_f64() * 1e3 / reps as f64
    );

    // Control step.
    let mut ap = Autopilot::from_blob(&blob);
    steps(&mut ap, &blob, 20_000, true); // warm up
    let mut ap = Autopilot::from_blob(&blob);
    let ns = steps(&mut ap, &blob, 200_000, true);
    println!("| onboard step, 15 neighbour reports | {ns:.0} ns |");
    let mut ap = Autopilot::from_blob(&blob);
    let ns = steps(&mut ap, &blob, 200_000, false);
    println!("| onboard step, no reports (15 schedules predicted from the blob) | {ns:.0} ns |");

    // Dijkstra at capacity: unreachable goal (explores every directed edge), far corner.
    let mut mm = m.clone();
    capacity::lattice(&mut mm, true);
    let mut pl = RoutePlanner::new();
    pl.build(&mm.roadmap);
    let mut path: HVec<u16, 2048> = HVec::new();
    let goal_far = (mm.roadmap.nodes.len() - 2) as u16;
    let goal_none = (mm.roadmap.nodes.len() - 1) as u16;
    let t0 = Instant::now();
    pl.build(&mm.roadmap);
    println!(
        "| roadmap adjacency build (2048 nodes, {} edges) | {:.1} µs |",
        mm.roadmap.edges.len(),
        t0.elapsed().as_secs_f64() * 1e6
    );
    for (name, goal, limit) in [
        ("Dijkstra to far corner", goal_far, usize::MAX),
        (
            "Dijkstra, goal unreachable (worst case)",
            goal_none,
            usize::MAX,
        ),
        (
            "Dijkstra, goal unreachable, scan mode (heap overflow)",
            goal_none,
            0,
        ),
    ] {
        pl.set_heap_limit(limit);
        let reps = if limit == 0 { 3 } else { 50 };
        let t0 = Instant::now();
        let mut r = Ok(0.0);
        for _ in 0..reps {
            r = pl.shortest_path(
                &mm.roadmap,
                &mm.profile,
                0,
                [0.0; 2].into(),
                black_box(goal),
                &mut path,
            );
        }
        let st = pl.stats();
        println!(
            "| {name} | {:.3} ms ({} states settled, {} pushes, {}) |",
            t0.elapsed().as_secs_f64() * 1e3 / reps as f64,
            st.settled,
            st.pushes,
            match r {
                Ok(l) => format!("length {l:.0} m"),
                Err(e) => format!("{e}"),
            }
        );
    }
}
