//! Turn-aware all-pairs travel times (docs/method.md, Step 8: turn-aware travel times): brute force
//! agreement, turn restrictions, wind asymmetry, and consistency with the speed profile along the
//! recovered paths.

use proptest::prelude::*;
use sortie_planner::paths::{self, Objective, synthetic};
use sortie_planner::roadmap::{Edge, Node, Roadmap};
use sortie_planner::timing::{SpeedProfile, VehicleProfile, Wind};

fn roadmap(points: &[([f64; 2], f64)], pairs: &[(u32, u32)]) -> Roadmap {
    let nodes: Vec<Node> = points
        .iter()
        .map(|&(pos, clearance)| Node { pos, clearance })
        .collect();
    let edges = pairs
        .iter()
        .map(|&(a, b)| {
            let (pa, pb) = (nodes[a as usize].pos, nodes[b as usize].pos);
            Edge {
                a,
                b,
                polyline: vec![pa, pb],
                length: (pb[0] - pa[0]).hypot(pb[1] - pa[1]),
                clearance: 10.0,
            }
        })
        .collect();
    Roadmap::new(nodes, edges)
}

fn all_targets(r: &Roadmap) -> Vec<u32> {
    (0..r.nodes.len() as u32).collect()
}

/// Clearance a turn needs, written independently of the planner: the road width (docs/method.md,
/// Road width et2) for a turn flown at vmin, the full-speed excursion for a node flown straight
/// through.
fn et2(p: &VehicleProfile, alpha: f64) -> f64 {
    if p.vmin == 0.0 {
        return 0.0;
    }
    if std::f64::consts::PI - alpha <= p.straight_tolerance_deg.to_radians() {
        return p.vmax * p.vmax / p.amax * (1.0 / (alpha / 2.0).sin() - 1.0);
    }
    let b1 = (p.vmax * p.vmax - p.vmin * p.vmin) / (2.0 * p.amax);
    let r = p.vmin * p.vmin / p.amax;
    let u = b1 + 2.0 * r;
    if (alpha / 2.0).sin() < 1e-9 {
        u
    } else {
        (b1 + r * (1.0 / (alpha / 2.0).sin() - 1.0)).min(u)
    }
}

/// Cost of a walk under the additive model: cruise at vmax, one slow-down to vmin at each leg end
/// and at every turn that is not straight through; `None` if a turn is narrower than et2.
fn walk_time(r: &Roadmap, p: &VehicleProfile, nodes: &[u32], edges: &[u32]) -> Option<f64> {
    let half = (p.vmax - p.vmin).powi(2) / (2.0 * p.amax * p.vmax);
    let mut t = 2.0 * half;
    for (k, &e) in edges.iter().enumerate() {
        t += r.edges[e as usize].length / p.vmax;
        if k + 1 < edges.len() {
            let v = nodes[k + 1];
            let alpha = r.turn_angle(e, v, edges[k + 1]);
            if r.nodes[v as usize].clearance < et2(p, alpha) {
                return None;
            }
            if !p.is_straight_through(alpha) {
                t += 2.0 * half;
            }
        }
    }
    Some(t)
}

/// Brute force: the cheapest walk from `src` to every node over walks that never repeat a
/// directed edge (an optimal walk never does: costs are positive).
fn brute_force(r: &Roadmap, p: &VehicleProfile, src: u32) -> Vec<f64> {
    let mut best = vec![f64::INFINITY; r.nodes.len()];
    best[src as usize] = 0.0;
    let mut used = vec![[false; 2]; r.edges.len()];
    fn dfs(
        r: &Roadmap,
        p: &VehicleProfile,
        nodes: &mut Vec<u32>,
        edges: &mut Vec<u32>,
        used: &mut Vec<[bool; 2]>,
        best: &mut Vec<f64>,
    ) {
        let v = *nodes.last().unwrap();
        for &(e, w) in &r.adjacency[v as usize] {
            let dir = (r.edges[e as usize].a != v) as usize;
            if used[e as usize][dir] {
                continue;
            }
            edges.push(e);
            nodes.push(w);
            if let Some(t) = walk_time(r, p, nodes, edges) {
                if t < best[w as usize] {
                    best[w as usize] = t;
                }
                used[e as usize][dir] = true;
                dfs(r, p, nodes, edges, used, best);
                used[e as usize][dir] = false;
            }
            edges.pop();
            nodes.pop();
        }
    }
    dfs(r, p, &mut vec![src], &mut Vec::new(), &mut used, &mut best);
    best
}

fn small_graph() -> impl Strategy<Value = Roadmap> {
    (3usize..7)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(((0.0f64..100.0, 0.0f64..100.0), 0.0f64..12.0), n),
                prop::collection::vec((0..n as u32, 0..n as u32), 1..9),
            )
        })
        .prop_map(|(pts, pairs)| {
            let points: Vec<([f64; 2], f64)> =
                pts.into_iter().map(|((x, y), c)| ([x, y], c)).collect();
            let mut seen = std::collections::BTreeSet::new();
            let pairs: Vec<(u32, u32)> = pairs
                .into_iter()
                .filter(|&(a, b)| a != b && seen.insert((a.min(b), a.max(b))))
                .collect();
            roadmap(&points, &pairs)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn dijkstra_equals_brute_force_on_small_graphs(r in small_graph(), hover in any::<bool>()) {
        let p = if hover { VehicleProfile::multirotor() } else { VehicleProfile::fixed_wing() };
        let targets = all_targets(&r);
        let tt = paths::all_pairs(&r, &targets, &p, &Wind::CALM, Objective::Time).unwrap();
        for i in 0..targets.len() {
            let bf = brute_force(&r, &p, i as u32);
            for j in 0..targets.len() {
                let got = tt.time(i, j).map(f64::from);
                if i == j {
                    prop_assert_eq!(got, Some(0.0));
                    continue;
                }
                match got {
                    None => prop_assert!(bf[j].is_infinite(), "{i}→{j}: brute force found {}", bf[j]),
                    Some(t) => {
                        prop_assert!((t - bf[j]).abs() < 1e-3 * (1.0 + bf[j]), "{i}→{j}: {t} vs {}", bf[j]);
                        let path = tt.path(i, j).unwrap();
                        prop_assert_eq!(path.nodes[0], i as u32);
                        prop_assert_eq!(*path.nodes.last().unwrap(), j as u32);
                        let walked = walk_time(&r, &p, &path.nodes, &path.edges);
                        prop_assert!(walked.is_some(), "recovered path takes a refused turn");
                        prop_assert!((walked.unwrap() - t).abs() < 1e-3 * (1.0 + t));
                    }
                }
            }
        }
    }
}

/// A → B → C needs a 14° turn at B; A → D → C goes the long way round with room to turn.
fn detour_graph(clearance_b: f64) -> Roadmap {
    roadmap(
        &[
            ([0.0, 0.0], 20.0),
            ([100.0, 0.0], clearance_b),
            ([20.0, 20.0], 20.0),
            ([0.0, 200.0], 20.0),
        ],
        &[(0, 1), (1, 2), (0, 3), (3, 2)],
    )
}

#[test]
fn an_infeasible_turn_forces_the_long_path() {
    let fw = VehicleProfile::fixed_wing();
    let wide = paths::all_pairs(
        &detour_graph(20.0),
        &[0, 2],
        &fw,
        &Wind::CALM,
        Objective::Time,
    )
    .unwrap();
    assert_eq!(wide.path(0, 1).unwrap().nodes, vec![0, 1, 2]);
    let narrow_map = detour_graph(5.0);
    let narrow = paths::all_pairs(&narrow_map, &[0, 2], &fw, &Wind::CALM, Objective::Time).unwrap();
    assert_eq!(narrow.path(0, 1).unwrap().nodes, vec![0, 3, 2]);
    assert!(narrow.time(0, 1).unwrap() > wide.time(0, 1).unwrap() + 15.0);
    // A hover-capable vehicle needs no road width and keeps the short path.
    let mr = VehicleProfile::multirotor();
    let hover = paths::all_pairs(&narrow_map, &[0, 2], &mr, &Wind::CALM, Objective::Time).unwrap();
    assert_eq!(hover.path(0, 1).unwrap().nodes, vec![0, 1, 2]);
}

#[test]
fn distance_and_energy_objectives_pick_their_own_paths() {
    let fw = VehicleProfile::fixed_wing();
    let r = synthetic::grid(6, 6, 40.0, 0.2, (6.0, 20.0), 7);
    let t = all_targets(&r);
    let by_time = paths::all_pairs(&r, &t, &fw, &Wind::CALM, Objective::Time).unwrap();
    let by_dist = paths::all_pairs(&r, &t, &fw, &Wind::CALM, Objective::Distance).unwrap();
    let by_energy = paths::all_pairs(&r, &t, &fw, &Wind::CALM, Objective::Energy).unwrap();
    let length = |tt: &paths::TravelTimes, i, j| -> f64 {
        tt.path(i, j)
            .unwrap()
            .edges
            .iter()
            .map(|&e| r.edges[e as usize].length)
            .sum()
    };
    let n = t.len();
    for i in 0..n {
        for j in 0..n {
            if let Some(tt) = by_time.time(i, j) {
                assert!(tt <= by_dist.time(i, j).unwrap() + 1e-3);
                assert!(length(&by_dist, i, j) <= length(&by_time, i, j) + 1e-6);
                assert!(by_energy.energy(i, j).unwrap() <= by_time.energy(i, j).unwrap() + 1e-2);
            }
        }
    }
}

#[test]
fn matrix_times_bound_the_speed_profile_along_each_recovered_path() {
    let fw = VehicleProfile::fixed_wing();
    let r = synthetic::grid(7, 7, 35.0, 0.15, (6.0, 20.0), 3);
    let t = all_targets(&r);
    let tt = paths::all_pairs(&r, &t, &fw, &Wind::CALM, Objective::Time).unwrap();
    let mut checked = 0;
    for i in (0..t.len()).step_by(5) {
        for j in 0..t.len() {
            let (Some(m), Some(path)) = (tt.time(i, j), tt.path(i, j)) else {
                continue;
            };
            if i == j {
                continue;
            }
            let p = SpeedProfile::along_path(
                &r,
                &path.nodes,
                &path.edges,
                &fw,
                &Wind::CALM,
                fw.vmin,
                fw.vmin,
            )
            .unwrap();
            let m = f64::from(m);
            assert!(
                p.time() <= m + 1e-3,
                "{i}→{j}: profile {} > matrix {m}",
                p.time()
            );
            assert!(p.time() >= p.length() / fw.vmax - 1e-9);
            // Edges here are ≥ 20 m, so every stretch reaches vmax and the model is exact.
            assert!(
                (p.time() - m).abs() < 1e-3 * m,
                "{i}→{j}: profile {} vs matrix {m}",
                p.time()
            );
            let e = f64::from(tt.energy(i, j).unwrap());
            assert!(
                (p.energy() - e).abs() < 1e-3 * e,
                "{i}→{j}: energy {} vs {e}",
                p.energy()
            );
            checked += 1;
        }
    }
    assert!(checked > 100);
}

#[test]
fn zero_wind_is_symmetric_wind_is_not_and_a_crosswind_leg_is_slower_both_ways() {
    let fw = VehicleProfile::fixed_wing();
    let r = synthetic::grid(6, 6, 40.0, 0.1, (9.0, 20.0), 11);
    let t = all_targets(&r);
    let n = t.len();
    let calm = paths::all_pairs(&r, &t, &fw, &Wind::CALM, Objective::Time).unwrap();
    for i in 0..n {
        for j in 0..n {
            assert_eq!(calm.time(i, j).is_some(), calm.time(j, i).is_some());
            if let (Some(a), Some(b)) = (calm.time(i, j), calm.time(j, i)) {
                assert!((a - b).abs() < 1e-3, "calm {i}→{j} {a} vs {b}");
            }
        }
    }
    let west = Wind {
        speed: 3.0,
        from_deg: 270.0,
    };
    let windy = paths::all_pairs(&r, &t, &fw, &west, Objective::Time).unwrap();
    let summary = paths::MatrixSummary::of(&windy, "fixed-wing");
    assert!(summary.max_asymmetry_s > 1.0, "{summary:?}");

    // A north-south leg flown in a west wind: both directions are slower than in calm air.
    let leg = roadmap(&[([0.0, 0.0], 20.0), ([0.0, 100.0], 20.0)], &[(0, 1)]);
    let c = paths::all_pairs(&leg, &[0, 1], &fw, &Wind::CALM, Objective::Time).unwrap();
    let w = paths::all_pairs(&leg, &[0, 1], &fw, &west, Objective::Time).unwrap();
    assert!(w.time(0, 1).unwrap() > c.time(0, 1).unwrap());
    assert!(w.time(1, 0).unwrap() > c.time(1, 0).unwrap());
    assert!((w.time(0, 1).unwrap() - w.time(1, 0).unwrap()).abs() < 1e-4);
    // An east-west leg: downwind faster, upwind slower.
    let ew = roadmap(&[([0.0, 0.0], 20.0), ([100.0, 0.0], 20.0)], &[(0, 1)]);
    let w = paths::all_pairs(&ew, &[0, 1], &fw, &west, Objective::Time).unwrap();
    assert!(w.time(0, 1).unwrap() < c.time(0, 1).unwrap());
    assert!(w.time(1, 0).unwrap() > c.time(1, 0).unwrap());
    // A wind stronger than the vehicle: the leg cannot be flown upwind at all.
    let gale = Wind {
        speed: 12.0,
        from_deg: 270.0,
    };
    let g = paths::all_pairs(&ew, &[0, 1], &fw, &gale, Objective::Time).unwrap();
    assert!(g.time(0, 1).is_some() && g.time(1, 0).is_none());
    assert_eq!(g.unreachable, 1);
    assert_eq!(g.unflyable_edges, 1);
}
