//! Bad input to the map reader and the roadmap: each gives a clear error or a clear empty result,
//! never a panic.

use sortie_planner::error_chain;
use sortie_planner::map::{self, MapData, MapError};
use sortie_planner::roadmap::{self, RoadmapError, RoadmapParams};
use std::path::PathBuf;

fn temp(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("sortie-roadmap-bad-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn missing_file_names_the_path() {
    let e = map::load(std::path::Path::new("/nonexistent/nowhere.geojson")).unwrap_err();
    assert!(matches!(e, MapError::Read { .. }), "{e}");
    assert!(
        e.to_string().contains("/nonexistent/nowhere.geojson"),
        "{e}"
    );
    let e = map::load(std::path::Path::new("/nonexistent/nowhere.osm.pbf")).unwrap_err();
    assert!(matches!(e, MapError::Read { .. }), "{e}");
}

#[test]
fn non_geojson_is_a_parse_error() {
    let p = temp("a.geojson", "this is not json");
    let e = map::load(&p).unwrap_err();
    assert!(
        matches!(e, MapError::Parse { .. }) && error_chain(&e).contains("not JSON"),
        "{e}"
    );
    let p = temp("b.geojson", r#"{"hello": 1}"#);
    let e = map::load(&p).unwrap_err();
    assert!(error_chain(&e).contains("not GeoJSON"), "{e}");
    let p = temp("c.osm", "<html></html>");
    let e = map::load(&p).unwrap_err();
    assert!(error_chain(&e).contains("not OSM XML"), "{e}");
    let p = temp("d.txt", "");
    assert!(matches!(
        map::load(&p).unwrap_err(),
        MapError::UnknownFormat { .. }
    ));
}

#[test]
fn geojson_without_polygons_is_refused() {
    let p = temp(
        "points.geojson",
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","id":"p1","properties":{},"geometry":{"type":"Point","coordinates":[14.4,50.1]}}]}"#,
    );
    let e = map::load(&p).unwrap_err();
    assert!(matches!(e, MapError::NoPolygons { .. }), "{e}");
    assert!(e.to_string().contains("no polygon obstacles"), "{e}");
}

#[test]
fn bad_coordinate_names_the_feature() {
    let p = temp(
        "badcoord.geojson",
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","id":"b7","properties":{},"geometry":{"type":"Polygon","coordinates":[[[14.4,50.1],[14.5,"x"],[14.5,50.2],[14.4,50.1]]]}}]}"#,
    );
    let e = error_chain(&map::load(&p).unwrap_err());
    assert!(
        e.contains("feature b7") && e.contains("ring 0 position 1"),
        "{e}"
    );
}

#[test]
fn self_crossing_polygon_is_repaired_and_reported() {
    // A bow tie, about 70 m across.
    let p = temp(
        "bowtie.geojson",
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","id":"bow","properties":{"name":"x"},"geometry":{"type":"Polygon","coordinates":[[[14.4,50.1],[14.401,50.1006],[14.401,50.1],[14.4,50.1006],[14.4,50.1]]]}}]}"#,
    );
    let m = map::load(&p).unwrap();
    assert!(
        m.warnings
            .iter()
            .any(|w| w.feature == "bow" && w.message.contains("self-crossing"))
    );
    assert_eq!(m.obstacles.len(), 2, "both lobes are kept");
    assert_eq!(m.obstacles[0].properties["name"], "x");
    let b = roadmap::build(&m, 5.0, &RoadmapParams::default()).unwrap();
    assert!(!b.roadmap.edges.is_empty());
}

#[test]
fn buffer_filling_the_area_is_a_clear_error() {
    let sq = geo::Polygon::new(
        geo::LineString::from(vec![
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (0.0, 0.0),
        ]),
        vec![],
    );
    let m = MapData::from_polygons(vec![sq], 5.0, None);
    let e = roadmap::build(&m, 20.0, &RoadmapParams::default()).unwrap_err();
    assert!(matches!(e, RoadmapError::NoFreeSpace { .. }), "{e}");
    assert!(
        e.to_string().contains("cover the whole mission area"),
        "{e}"
    );
}

#[test]
fn free_space_without_a_corridor_gives_a_clear_empty_roadmap() {
    // The buffered square crosses a thin mission strip: the free space is two dead-end pockets
    // bounded by the area and one buffer each, so every Voronoi edge is a spur or touches.
    let sq = geo::Polygon::new(
        geo::LineString::from(vec![
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (0.0, 0.0),
        ]),
        vec![],
    );
    let mut m = MapData::from_polygons(vec![sq], 0.0, None);
    m.area = [-20.0, 3.0, 30.0, 7.0];
    let b = roadmap::build(&m, 2.0, &RoadmapParams::default()).unwrap();
    assert!(b.stats.candidates > 0, "{:?}", b.stats);
    assert!(
        b.roadmap.edges.is_empty() && b.roadmap.nodes.is_empty(),
        "{:?}",
        b.stats
    );
    assert_eq!(b.stats.components, 0);
}

#[test]
fn bad_parameters_are_named() {
    let sq = geo::Polygon::new(
        geo::LineString::from(vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 0.0)]),
        vec![],
    );
    let m = MapData::from_polygons(vec![sq], 30.0, None);
    let p = RoadmapParams {
        grid_m: 0.0,
        ..RoadmapParams::default()
    };
    let e = roadmap::build(&m, 5.0, &p).unwrap_err();
    assert!(e.to_string().contains("grid_m"), "{e}");
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let p = RoadmapParams {
            max_edge_length_m: bad,
            ..RoadmapParams::default()
        };
        let e = roadmap::build(&m, 5.0, &p).unwrap_err();
        assert!(e.to_string().contains("max_edge_length_m"), "{e}");
    }
    assert!(matches!(
        roadmap::build(&m, f64::NAN, &RoadmapParams::default()),
        Err(RoadmapError::BadEt1(_))
    ));
}
