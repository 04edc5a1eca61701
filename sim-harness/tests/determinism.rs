//! Same seed, same metrics (byte for byte); different seeds, different flights; campaigns do not
//! depend on the number of threads.

mod common;

use common::*;
use sortie_sim::{
    GpsConfig, GustConfig, SimConfig, TurbulenceConfig, WindConfig, World, monte_carlo, run,
};

fn noisy(seed: u64) -> SimConfig {
    SimConfig {
        seed,
        wind: WindConfig {
            gust: Some(GustConfig {
                side: sortie_sim::GustSide::Random,
                ..GustConfig::PAPER
            }),
            turbulence: Some(TurbulenceConfig::low_altitude(5.0, 30.0, 10.0)),
            ..WindConfig::from_speed_direction(1.0, 200.0)
        },
        gps: GpsConfig::default(),
        ..SimConfig::default()
    }
}

#[test]
fn same_seed_same_metrics() {
    let fleet = one(square_mission(fixed_wing()));
    let a = run(&fleet, &World::empty(), &noisy(42));
    let b = run(&fleet, &World::empty(), &noisy(42));
    assert_eq!(a, b);
    let ja = serde_json::to_string(&a).expect("json");
    let jb = serde_json::to_string(&b).expect("json");
    assert_eq!(ja, jb);
}

#[test]
fn different_seeds_differ() {
    let fleet = one(square_mission(fixed_wing()));
    let xs: Vec<f64> = (0..8)
        .map(|s| run(&fleet, &World::empty(), &noisy(s)).vehicles[0].max_cross_track)
        .collect();
    let mut distinct = xs.clone();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    assert_eq!(
        distinct.len(),
        xs.len(),
        "seeds gave repeated results: {xs:?}"
    );
}

#[test]
fn campaign_is_independent_of_threads() {
    let fleet = one(square_mission(fixed_wing()));
    let world = World::empty();
    let cfg = noisy(0);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("pool")
    };
    let one_thread = pool(1).install(|| monte_carlo(&fleet, &world, &cfg, 12, 5));
    let two_threads = pool(2).install(|| monte_carlo(&fleet, &world, &cfg, 12, 5));
    assert_eq!(one_thread, two_threads);
    assert_eq!(one_thread.runs.len(), 12);
    let seeds: std::collections::BTreeSet<u64> = one_thread.runs.iter().map(|r| r.seed).collect();
    assert_eq!(seeds.len(), 12, "derived seeds must be distinct");
    // Replaying the worst run's seed reproduces it.
    let worst = one_thread.worst_cross_track.expect("runs");
    let replay = run(
        &fleet,
        &world,
        &SimConfig {
            seed: worst.seed,
            ..cfg
        },
    );
    assert_eq!(replay.max_cross_track(), worst.max_cross_track);
}
