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

/// A 100 m square ring 0-1-2-3 with roomy corners, target 4 halfway along 0–1 on a street too
/// narrow for a fixed-wing to reverse in, and a narrow dead-end spur 2–5.
fn ring_with_narrow_target() -> Roadmap {
    roadmap(
        vec![
            node(0.0, 0.0, 20.0),
            node(100.0, 0.0, 20.0),
            node(100.0, 100.0, 20.0),
            node(0.0, 100.0, 20.0),
            node(50.0, 0.0, 1.0),
            node(140.0, 130.0, 1.0),
        ],
        &[(0, 4), (4, 1), (1, 2), (2, 3), (3, 0), (2, 5)],
    )
}

#[test]
fn a_chained_leg_goes_on_from_the_edge_it_arrived_along() {
    let r = ring_with_narrow_target();
    let p = VehicleProfile::fixed_wing();
    let stops = [0, 4, 3];
    let tt = all_pairs_continuing(&r, &stops, &p, &Wind::CALM, Objective::Time).unwrap();
    // With a free start, 4 → 3 goes back through 0 (150 m)...
    assert_eq!(tt.path(1, 2).unwrap().nodes, vec![4, 0, 3]);
    // ...but a vehicle that came 0 → 4 cannot reverse at 4 (clearance 1 m < et2(0) = 8.75 m),
    // so it goes on round the ring.
    let after = tt.path_after(0, 1, 2).unwrap();
    assert_eq!(after.nodes, vec![4, 1, 2, 3]);
    assert_eq!(after.edges, vec![1, 2, 3]);
    // Arriving along 4–1 instead, going back through 0 is straight on: the matrix path stands.
    assert_eq!(tt.path_after(1, 1, 2).unwrap().nodes, vec![4, 0, 3]);
    // A multirotor turns on the spot.
    let mr = VehicleProfile::multirotor();
    let tm = all_pairs_continuing(&r, &stops, &mr, &Wind::CALM, Objective::Time).unwrap();
    assert_eq!(tm.path_after(0, 1, 2).unwrap().nodes, vec![4, 0, 3]);
}

#[test]
fn a_target_that_cannot_be_left_again_is_unreachable_in_tours() {
    let r = ring_with_narrow_target();
    let p = VehicleProfile::fixed_wing();
    let stops = [0, 5, 4];
    // Plain legs reach the dead end 5 (a leg may end anywhere)...
    let plain = all_pairs(&r, &stops, &p, &Wind::CALM, Objective::Time).unwrap();
    assert!(plain.time(0, 1).is_some());
    // ...but a tour could not go on from it: no U-turn fits its 1 m clearance.
    let tours = all_pairs_continuing(&r, &stops, &p, &Wind::CALM, Objective::Time).unwrap();
    assert!(tours.time(0, 1).is_none() && tours.time(2, 1).is_none());
    // The base is exempt (landing), and the ring target stays reachable both ways.
    assert!(tours.time(1, 0).is_some());
    assert!(tours.time(0, 2).is_some() && tours.time(2, 0).is_some());
}

#[test]
fn the_largest_strongly_connected_part_matches_a_brute_force_closure() {
    for seed in 0..12 {
        let r = synthetic::grid(4, 5, 40.0, 0.25, (0.5, 12.0), seed);
        let g = StateGraph::build(
            &r,
            &VehicleProfile::fixed_wing(),
            &Wind::CALM,
            Objective::Time,
        )
        .unwrap();
        let n = g.n_states();
        // reach[a][b]: b reachable from a in zero or more transitions.
        let mut reach = vec![vec![false; n]; n];
        for (a, row) in reach.iter_mut().enumerate() {
            let mut stack = vec![a];
            row[a] = true;
            while let Some(d) = stack.pop() {
                for k in g.trans_start[d] as usize..g.trans_start[d + 1] as usize {
                    let t = g.trans_to[k] as usize;
                    if !row[t] {
                        row[t] = true;
                        stack.push(t);
                    }
                }
            }
        }
        let size = |a: usize| (0..n).filter(|&b| reach[a][b] && reach[b][a]).count();
        let largest = (0..n).map(size).max().unwrap_or(0);
        let live = g.largest_scc();
        let members: Vec<usize> = (0..n).filter(|&d| live[d]).collect();
        assert_eq!(members.len(), largest, "seed {seed}");
        for &a in &members {
            for &b in &members {
                assert!(reach[a][b], "seed {seed}: {a} cannot reach {b}");
            }
        }
    }
}
