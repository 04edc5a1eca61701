//! The per-step path allocates nothing: a run's allocation count does not depend on how many
//! steps it takes (a counting global allocator, around `run` only).
#![allow(unsafe_code)] // the counting allocator below

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::fixed_wing;
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, timed_route};
use sortie_sim::{
    Fleet, GpsConfig, GustConfig, Obstacle, SimConfig, WindConfig, World, WorldOptions, run,
};

struct Counting;

thread_local! {
    /// Allocations made by this thread (the test harness's other threads do not count).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn allocations_do_not_grow_with_steps() {
    let world = World::new(
        vec![Obstacle::rectangle(100.0, 5.0, 140.0, 25.0)],
        WorldOptions::default(),
    )
    .expect("world");
    let cfg = SimConfig {
        seed: 4,
        wind: WindConfig {
            gust: Some(GustConfig::PAPER),
            ..WindConfig::default()
        },
        gps: GpsConfig::default(),
        ..SimConfig::default()
    };
    let mut counts = Vec::new();
    for length in [400.0f32, 1600.0] {
        // Two vehicles, so neighbour reports and separation are on the path too.
        let p = fixed_wing();
        let z = p.alt_nominal;
        let legs = [
            [[0.0, 0.0, z], [length, 0.0, z]],
            [[0.0, 60.0, z], [length, 60.0, z]],
        ];
        let missions = legs
            .iter()
            .enumerate()
            .map(|(i, c)| {
                mission(
                    i as u8,
                    2,
                    p,
                    &timed_route(c, &p, OPEN_FIELD_HALF_WIDTH, 0.0),
                )
                .expect("mission")
            })
            .collect();
        let fleet = Fleet::from_missions(missions, 50.0).expect("fleet");
        let before = allocations();
        let m = run(&fleet, &world, &cfg);
        let allocations = allocations() - before;
        assert!(m.all_completed());
        assert!(m.min_separation.is_some());
        counts.push((m.vehicle_steps, allocations));
    }
    let ((short_steps, short), (long_steps, long)) = (counts[0], counts[1]);
    assert!(long_steps > 3 * short_steps, "{counts:?}");
    assert_eq!(
        short, long,
        "allocations grew with the number of steps: {counts:?}"
    );
}
