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

#[test]
fn leeds_campus_geojson_and_pbf_give_the_same_roadmap() {
    let a = check_map("leeds-campus.geojson");
    let b = check_map("leeds-campus.osm.pbf");
    assert_eq!(a, b);
    assert_targets("leeds", a, 50);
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
    assert!(has("way/514007867", "tiny"), "{:#?}", m.warnings);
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
