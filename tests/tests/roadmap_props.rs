//! Property tests on random polygon sets: the roadmap invariants of `roadmap_check` hold, and no
//! input panics (random rings, self-crossing or degenerate, go through the GeoJSON reader and
//! its repairs). Failing cases are printed by proptest with their inputs so they can be replayed.
//!
//! A case whose buffered obstacles leave no free space (`NoFreeSpace`), or whose rings the
//! reader refuses, checks nothing. So each property counts the cases that actually built a
//! roadmap and asserts a minimum share of them, well below the share measured over 300 cases
//! (`PROPTEST_CASES=300`, printed by each test), so that a generator or a builder that stops
//! producing roadmaps fails the test instead of passing it vacuously.

mod roadmap_check;

use geo::{Coord, LineString, Polygon};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use sortie_planner::map::{self, MapData};
use sortie_planner::roadmap::{self, RoadmapError, RoadmapParams};
use std::cell::Cell;

/// A star-shaped (hence simple) polygon around `c` with `radii` at evenly spaced angles.
fn star(c: (f64, f64), radii: &[f64], phase: f64) -> Polygon<f64> {
    let n = radii.len();
    let mut pts: Vec<Coord<f64>> = radii
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let a = phase + std::f64::consts::TAU * i as f64 / n as f64;
            Coord {
                x: c.0 + r * a.cos(),
                y: c.1 + r * a.sin(),
            }
        })
        .collect();
    pts.push(pts[0]);
    Polygon::new(LineString::new(pts), vec![])
}

fn polygon_set() -> impl Strategy<Value = Vec<Polygon<f64>>> {
    prop::collection::vec(
        (
            (-150.0..150.0f64, -150.0..150.0f64),
            prop::collection::vec(1.0..30.0f64, 3..9),
            0.0..6.3f64,
        )
            .prop_map(|(c, r, ph)| star(c, &r, ph)),
        1..10,
    )
}

/// Axis-aligned rectangles on a coarse integer lattice: shared edges, collinear sides and exact
/// contacts, the degenerate configurations a segment Voronoi must survive.
fn lattice_rectangles() -> impl Strategy<Value = Vec<Polygon<f64>>> {
    prop::collection::vec(
        ((-10i32..10, -10i32..10), (1i32..6, 1i32..6)).prop_map(|((x, y), (w, h))| {
            let (x0, y0) = (x as f64 * 10.0, y as f64 * 10.0);
            let (x1, y1) = (x0 + w as f64 * 10.0, y0 + h as f64 * 10.0);
            Polygon::new(
                LineString::from(vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]),
                vec![],
            )
        }),
        1..14,
    )
}

/// Least shares of the cases that must build a roadmap (see the module doc).
const MIN_STARS: f64 = 0.8;
const MIN_LATTICE: f64 = 0.8;
const MIN_RINGS: f64 = 0.7;

/// Cases per property: `PROPTEST_CASES`, else 48.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(48)
}

/// Runs `property` over `cases()` inputs of `strategy` (failures shrink and persist as with
/// `proptest!`); `property` returns whether the case built a roadmap. Asserts that at least
/// `min_share` of the cases did.
fn run_counting<S: Strategy>(
    name: &str,
    strategy: S,
    min_share: f64,
    property: impl Fn(S::Value) -> Result<bool, TestCaseError>,
) {
    let config = Config {
        cases: cases(),
        source_file: Some(file!()),
        ..Config::default()
    };
    let mut runner = TestRunner::new(config.clone());
    let (ran, built) = (Cell::new(0u32), Cell::new(0u32));
    let result = runner.run(&strategy, |v| {
        let b = property(v)?;
        ran.set(ran.get() + 1);
        built.set(built.get() + u32::from(b));
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    // Shrinking re-runs cases only on failure, so `ran` is the number of cases here.
    let (ran, built) = (ran.get(), built.get());
    let share = f64::from(built) / f64::from(ran.max(1));
    eprintln!(
        "{name}: {built} of {ran} cases built a roadmap ({:.1} %)",
        100.0 * share
    );
    assert_eq!(ran, config.cases, "{name}: cases run");
    assert!(
        share >= min_share,
        "{name}: only {built} of {ran} cases built a roadmap (at least {:.0} % expected): the property was barely exercised",
        100.0 * min_share
    );
}

/// Builds the roadmap of `m` and checks it: `Ok(true)` if it was built and checked,
/// `Ok(false)` if the buffered obstacles leave no free space, an error otherwise.
fn build_and_check(m: &MapData, et1: f64) -> Result<bool, TestCaseError> {
    let params = RoadmapParams::default();
    match roadmap::build(m, et1, &params) {
        Ok(b) => {
            roadmap_check::check(m, &b, et1, &params);
            Ok(true)
        }
        Err(RoadmapError::NoFreeSpace { .. }) => Ok(false),
        Err(e) => Err(TestCaseError::fail(format!("unexpected error: {e}"))),
    }
}

#[test]
fn random_polygon_sets_keep_the_invariants() {
    // Measured: 300 of 300 cases built a roadmap.
    run_counting(
        "random polygon sets",
        (polygon_set(), 0.5..15.0f64, 5.0..60.0f64),
        MIN_STARS,
        |(polys, et1, margin)| build_and_check(&MapData::from_polygons(polys, margin, None), et1),
    );
}

#[test]
fn lattice_rectangles_keep_the_invariants() {
    // Measured: 298 of 300 cases built a roadmap.
    run_counting(
        "lattice rectangles",
        (
            lattice_rectangles(),
            prop::sample::select(vec![0.5, 2.5, 5.0, 10.0]),
            prop::sample::select(vec![5.0, 10.0, 30.0]),
        ),
        MIN_LATTICE,
        |(polys, et1, margin)| build_and_check(&MapData::from_polygons(polys, margin, None), et1),
    );
}

/// A GeoJSON feature collection of `rings` (lon/lat offsets around 10° E, 50° N), each ring
/// closed when `close` is set.
fn rings_geojson(rings: &[Vec<(f64, f64)>], close: bool) -> String {
    let features: Vec<String> = rings
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut pts: Vec<String> = r
                .iter()
                .map(|(x, y)| format!("[{},{}]", 10.0 + x, 50.0 + y))
                .collect();
            if close && !pts.is_empty() {
                pts.push(pts[0].clone());
            }
            format!(
                r#"{{"type":"Feature","id":{i},"properties":{{}},"geometry":{{"type":"Polygon","coordinates":[[{}]]}}}}"#,
                pts.join(",")
            )
        })
        .collect();
    format!(
        r#"{{"type":"FeatureCollection","features":[{}]}}"#,
        features.join(",")
    )
}

#[test]
fn random_rings_through_the_reader_never_panic() {
    // Measured: 285 of 300 cases were read and built a roadmap.
    run_counting(
        "random rings through the reader",
        (
            prop::collection::vec(
                prop::collection::vec((-0.002..0.002f64, -0.002..0.002f64), 0..12),
                1..6,
            ),
            any::<bool>(),
            0u64..1_000_000,
        ),
        MIN_RINGS,
        |(rings, close, seed)| {
            let path = std::env::temp_dir().join(format!(
                "sortie-roadmap-prop-{}-{seed}.geojson",
                std::process::id()
            ));
            std::fs::write(&path, rings_geojson(&rings, close)).unwrap();
            let loaded = map::load(&path);
            let _ = std::fs::remove_file(&path);
            match loaded {
                Ok(m) => build_and_check(&m, 5.0),
                Err(_) => Ok(false),
            }
        },
    );
}
