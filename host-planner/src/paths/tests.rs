use super::*;
use crate::roadmap::{Edge, Node};

fn node(x: f64, y: f64, clearance: f64) -> Node {
    Node {
        pos: [x, y],
        clearance,
    }
}

fn edge(r: &[Node], a: u32, b: u32) -> Edge {
    let (pa, pb) = (r[a as usize].pos, r[b as usize].pos);
    Edge {
        a,
        b,
        polyline: vec![pa, pb],
        length: (pb[0] - pa[0]).hypot(pb[1] - pa[1]),
        clearance: 10.0,
    }
}

fn roadmap(nodes: Vec<Node>, pairs: &[(u32, u32)]) -> Roadmap {
    let edges = pairs.iter().map(|&(a, b)| edge(&nodes, a, b)).collect();
    Roadmap::new(nodes, edges)
}

#[test]
fn straight_line_costs_cruise_plus_one_slow_down_per_leg_end() {
    let r = roadmap(
        vec![
            node(0.0, 0.0, 20.0),
            node(50.0, 0.0, 20.0),
            node(100.0, 0.0, 20.0),
        ],
        &[(0, 1), (1, 2)],
    );
    let p = VehicleProfile::fixed_wing();
    let tt = all_pairs(&r, &[0, 1, 2], &p, &Wind::CALM, Objective::Time).unwrap();
    // 100 m at 10 m/s, plus 0.125 s to leave vmin and 0.125 s to get back to it.
    assert!((tt.time(0, 2).unwrap() - 10.25).abs() < 1e-4);
    assert_eq!(tt.time(1, 1), Some(0.0));
    assert_eq!(tt.path(0, 2).unwrap().nodes, vec![0, 1, 2]);
    assert_eq!(tt.path(2, 0).unwrap().edges, vec![1, 0]);
    assert_eq!(tt.unreachable, 0);
}

#[test]
fn disconnected_pairs_are_reported() {
    let r = roadmap(
        vec![
            node(0.0, 0.0, 20.0),
            node(50.0, 0.0, 20.0),
            node(0.0, 80.0, 20.0),
            node(50.0, 80.0, 20.0),
        ],
        &[(0, 1), (2, 3)],
    );
    let tt = all_pairs(
        &r,
        &[0, 1, 2, 3],
        &VehicleProfile::fixed_wing(),
        &Wind::CALM,
        Objective::Time,
    )
    .unwrap();
    assert_eq!(tt.unreachable, 8);
    assert!(tt.path(0, 3).is_none());
    assert!(tt.unreachable_pairs().any(|p| p == (1, 2)));
    let s = MatrixSummary::of(&tt, "fixed-wing");
    assert_eq!(s.unreachable_pairs, 8);
}

#[test]
fn a_bad_target_is_an_error() {
    let r = roadmap(vec![node(0.0, 0.0, 20.0), node(50.0, 0.0, 20.0)], &[(0, 1)]);
    let err = all_pairs(
        &r,
        &[0, 7],
        &VehicleProfile::fixed_wing(),
        &Wind::CALM,
        Objective::Time,
    )
    .unwrap_err();
    assert!(err.to_string().contains("target 1"));
}

#[test]
fn a_dead_end_needs_room_for_a_u_turn() {
    // Node 1 is a dead end narrower than the U-turn width b1 + 2·rmin = 8.75 m.
    let narrow = roadmap(
        vec![
            node(0.0, 0.0, 20.0),
            node(50.0, 0.0, 1.0),
            node(0.0, 50.0, 20.0),
        ],
        &[(0, 1), (0, 2)],
    );
    let p = VehicleProfile::fixed_wing();
    let tt = all_pairs(&narrow, &[0, 1, 2], &p, &Wind::CALM, Objective::Time).unwrap();
    // Leaving the dead end 1 is fine (a leg may start in any direction), arriving is fine too.
    assert!(tt.time(1, 2).is_some() && tt.time(2, 1).is_some());
    assert_eq!(tt.refused_turns, 1, "only the U-turn at node 1");
}
