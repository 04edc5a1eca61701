//! Property tests on random polygon sets: the roadmap invariants of `roadmap_check` hold, and no
//! input panics (random rings, self-crossing or degenerate, go through the GeoJSON reader and
//! its repairs). Failing cases are printed by proptest with their inputs so they can be replayed.

mod roadmap_check;

use geo::{Coord, LineString, Polygon};
use proptest::prelude::*;
use sortie_planner::map::{self, MapData};
use sortie_planner::roadmap::{self, RoadmapError, RoadmapParams};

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

proptest! {
    // 48 cases by default; `PROPTEST_CASES=N` runs more.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(48),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_polygon_sets_keep_the_invariants(
        polys in polygon_set(),
        et1 in 0.5..15.0f64,
        margin in 5.0..60.0f64,
    ) {
        let m = MapData::from_polygons(polys, margin, None);
        let params = RoadmapParams::default();
        match roadmap::build(&m, et1, &params) {
            Ok(b) => {
                roadmap_check::check(&m, &b, et1, &params);
            }
            Err(RoadmapError::NoFreeSpace { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error: {e}"),
        }
    }

    #[test]
    fn lattice_rectangles_keep_the_invariants(
        polys in lattice_rectangles(),
        et1 in prop::sample::select(vec![0.5, 2.5, 5.0, 10.0]),
        margin in prop::sample::select(vec![5.0, 10.0, 30.0]),
    ) {
        let m = MapData::from_polygons(polys, margin, None);
        let params = RoadmapParams::default();
        match roadmap::build(&m, et1, &params) {
            Ok(b) => {
                roadmap_check::check(&m, &b, et1, &params);
            }
            Err(RoadmapError::NoFreeSpace { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error: {e}"),
        }
    }

    #[test]
    fn random_rings_through_the_reader_never_panic(
        rings in prop::collection::vec(
            prop::collection::vec((-0.002..0.002f64, -0.002..0.002f64), 0..12),
            1..6,
        ),
        close in any::<bool>(),
        seed in 0u64..1_000_000,
    ) {
        let features: Vec<String> = rings
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let mut pts: Vec<String> =
                    r.iter().map(|(x, y)| format!("[{},{}]", 10.0 + x, 50.0 + y)).collect();
                if close && !pts.is_empty() {
                    pts.push(pts[0].clone());
                }
                format!(
                    r#"{{"type":"Feature","id":{i},"properties":{{}},"geometry":{{"type":"Polygon","coordinates":[[{}]]}}}}"#,
                    pts.join(",")
                )
            })
            .collect();
        let text = format!(r#"{{"type":"FeatureCollection","features":[{}]}}"#, features.join(","));
        let path = std::env::temp_dir().join(format!("sortie-roadmap-prop-{}-{seed}.geojson", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let loaded = map::load(&path);
        let _ = std::fs::remove_file(&path);
        if let Ok(m) = loaded {
            let params = RoadmapParams::default();
            match roadmap::build(&m, 5.0, &params) {
                Ok(b) => {
                    roadmap_check::check(&m, &b, 5.0, &params);
                }
                Err(RoadmapError::NoFreeSpace { .. }) => {}
                Err(e) => prop_assert!(false, "unexpected error: {e}"),
            }
        }
    }
}
