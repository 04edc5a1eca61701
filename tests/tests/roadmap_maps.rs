//! The roadmap on the real maps: every kept edge lies at least et1 from every original obstacle,
//! no edge enters a buffered obstacle, and the reported clearances match recomputed ones (checked
//! independently in `roadmap_check`). Karhula (2171 buildings) runs here too: about 3 s in the
//! dev profile. The cuts of long edges are checked in `roadmap_check::check_split`.

mod roadmap_check;

use sortie_planner::budget::ErrorBudget;
use sortie_planner::map;
use sortie_planner::roadmap::{self, RoadmapParams};
use sortie_tests::data_path;

fn check_map(name: &str) -> (usize, usize) {
    let m = map::load(&data_path(&format!("maps/{name}"))).expect("map loads");
    let et1 = ErrorBudget::default().et1();
    let params = RoadmapParams::default();
    let b = roadmap::build(&m, et1, &params).expect("roadmap builds");
    assert!(!b.roadmap.edges.is_empty(), "{name}: empty roadmap");
    let rep = roadmap_check::check(&m, &b, et1, &params);
    eprintln!(
        "{name}: {} nodes, {} edges; min distance to obstacles {:.3} m; clearance errors edge {:.2e} node {:.2e} m",
        b.roadmap.nodes.len(),
        b.roadmap.edges.len(),
        rep.min_obstacle_distance,
        rep.max_edge_clearance_error,
        rep.max_node_clearance_error
    );
    (b.roadmap.nodes.len(), b.roadmap.edges.len())
}

/// A meaningful target set: at least `min_nodes` nodes and a cycle (connected, edges ≥ nodes).
fn assert_targets(name: &str, (nodes, edges): (usize, usize), min_nodes: usize) {
    assert!(nodes >= min_nodes, "{name}: {nodes} nodes");
    assert!(
        edges >= nodes,
        "{name}: no cycle ({nodes} nodes, {edges} edges)"
    );
}

#[test]
fn prague_bubenec_keeps_et1_from_every_building() {
    // The buffers merge into one block: the roadmap is the perimeter loop, cut into targets.
    assert_targets("prague", check_map("prague-bubenec.geojson"), 20);
}

/// Largest distance from a point of `a`'s edge polylines (vertices and segment midpoints) to
/// the nearest segment of `b`'s: the directed Hausdorff distance of the two drawings, metres.
fn directed_hausdorff(a: &[Vec<[f64; 2]>], b: &[Vec<[f64; 2]>]) -> f64 {
    let segs: Vec<([f64; 2], [f64; 2])> = b
        .iter()
        .flat_map(|l| l.windows(2).map(|w| (w[0], w[1])))
        .collect();
    let mut worst = 0.0f64;
    for line in a {
        let mids = line
            .windows(2)
            .map(|w| [0.5 * (w[0][0] + w[1][0]), 0.5 * (w[0][1] + w[1][1])]);
        for p in line.iter().copied().chain(mids) {
            let d = segs
                .iter()
                .map(|&(s, e)| roadmap_check::point_segment_distance(p, s, e))
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    worst
}

/// Largest distance from a node of `a` to the nearest node of `b`, metres.
fn directed_node_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .map(|p| {
            b.iter()
                .map(|q| (p[0] - q[0]).hypot(p[1] - q[1]))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// The Leeds campus roadmap from GeoJSON and from PBF (both OSM exports of the same buildings,
/// the PBF's coordinates on its 100-nanodegree grid) is the same drawing, not just the same
/// counts: compared in the GeoJSON map's frame, every node of each lies within
/// `LEEDS_NODE_TOLERANCE_M` of a node of the other, the symmetric Hausdorff distance of the
/// edge polylines is below `LEEDS_HAUSDORFF_M`, and the total edge lengths agree within
/// `LEEDS_LENGTH_TOLERANCE`. Measured: 0.0000 m, 0.0000 m and 3,857.91 m for both (the two
/// files hold the same coordinates to far below a millimetre).
const LEEDS_NODE_TOLERANCE_M: f64 = 0.05;
const LEEDS_HAUSDORFF_M: f64 = 0.05;
const LEEDS_LENGTH_TOLERANCE: f64 = 1e-4;

#[test]
fn leeds_campus_geojson_and_pbf_give_the_same_roadmap() {
    let a = check_map("leeds-campus.geojson");
    let b = check_map("leeds-campus.osm.pbf");
    assert_eq!(a, b);
    assert_targets("leeds", a, 50);
    let et1 = ErrorBudget::default().et1();
    let params = RoadmapParams::default();
    let load = |name: &str| map::load(&data_path(&format!("maps/{name}"))).expect("map loads");
    let (ga, pa) = (load("leeds-campus.geojson"), load("leeds-campus.osm.pbf"));
    let rg = roadmap::build(&ga, et1, &params).unwrap().roadmap;
    let rp = roadmap::build(&pa, et1, &params).unwrap().roadmap;
    // Both in the GeoJSON map's frame.
    let to_g = |p: [f64; 2]| {
        let (lon, lat) = pa.frame.to_lonlat(p);
        ga.frame.to_enu(lon, lat)
    };
    let nodes_g: Vec<[f64; 2]> = rg.nodes.iter().map(|n| n.pos).collect();
    let nodes_p: Vec<[f64; 2]> = rp.nodes.iter().map(|n| to_g(n.pos)).collect();
    let lines_g: Vec<Vec<[f64; 2]>> = rg.edges.iter().map(|e| e.polyline.clone()).collect();
    let lines_p: Vec<Vec<[f64; 2]>> = rp
        .edges
        .iter()
        .map(|e| e.polyline.iter().map(|&p| to_g(p)).collect())
        .collect();
    let node_d =
        directed_node_distance(&nodes_g, &nodes_p).max(directed_node_distance(&nodes_p, &nodes_g));
    let hausdorff =
        directed_hausdorff(&lines_g, &lines_p).max(directed_hausdorff(&lines_p, &lines_g));
    let length = |r: &roadmap::Roadmap| r.edges.iter().map(|e| e.length).sum::<f64>();
    let (lg, lp) = (length(&rg), length(&rp));
    eprintln!(
        "leeds GeoJSON vs PBF: node distance {node_d:.4} m, Hausdorff {hausdorff:.4} m, total length {lg:.2} m vs {lp:.2} m"
    );
    assert!(
        node_d <= LEEDS_NODE_TOLERANCE_M,
        "a node of one roadmap is {node_d:.3} m from every node of the other"
    );
    assert!(
        hausdorff <= LEEDS_HAUSDORFF_M,
        "the edge polylines are {hausdorff:.3} m apart (Hausdorff)"
    );
    assert!(
        (lg - lp).abs() <= LEEDS_LENGTH_TOLERANCE * lg,
        "total length {lg:.2} m (GeoJSON) vs {lp:.2} m (PBF)"
    );
}

#[test]
fn kirchberg_repairs_and_refuses_the_bad_features() {
    let m = map::load(&data_path("maps/kirchberg.osm")).unwrap();
    let has = |id: &str, what: &str| {
        m.warnings
            .iter()
            .any(|w| w.feature == id && w.message.contains(what))
    };
    assert!(has("relation/318560", "missing"), "{:#?}", m.warnings);
    assert!(has("way/275490779", "refused"), "{:#?}", m.warnings);
    assert!(has("way/275490781", "self-crossing"), "{:#?}", m.warnings);
    assert!(has("way/514007867", "spike"), "{:#?}", m.warnings);
    assert_targets("kirchberg", check_map("kirchberg.osm"), 10);
}

#[test]
fn karhula_keeps_et1_from_every_building() {
    assert_targets("karhula", check_map("karhula.osm.pbf"), 1000);
}

#[test]
fn same_input_gives_the_same_roadmap() {
    let m = map::load(&data_path("maps/leeds-campus.geojson")).unwrap();
    let p = RoadmapParams::default();
    let a = roadmap::build(&m, 13.75, &p).unwrap();
    let b = roadmap::build(&m, 13.75, &p).unwrap();
    assert_eq!(a.roadmap, b.roadmap);
    assert_eq!(a.stats, b.stats);
}
