//! Onboard Dijkstra: road width et2, the turn constraint, and exactness against a brute-force
//! search over the same directed-edge states (also when the heap overflows into scan mode).
use heapless::Vec as HVec;
use proptest::prelude::*;
use sortie_core::mission::{RoadEdge, RoadNode, Roadmap, VehicleProfile};
use sortie_core::route::{RouteError, RoutePlanner, et2};

#[test]
fn road_width_matches_the_formula() {
    let p = VehicleProfile::paper_fixed_wing();
    // b1 = (100 − 25)/20 = 3.75, rmin = 25/10 = 2.5.
    let a120 = et2(120f32.to_radians(), &p);
    assert!((a120 - (3.75 + 2.5 * (1.0 / 60f32.to_radians().sin() - 1.0))).abs() < 1e-4);
    assert!((a120 - 4.137).abs() < 1e-3, "{a120}"); // the paper prints 4.04 (b2 = 0.29)
    assert!((et2(std::f32::consts::PI, &p) - 3.75).abs() < 1e-5);
    assert!((et2(0.0, &p) - (3.75 + 5.0)).abs() < 1e-5); // U-turn: b1 + 2 rmin
    assert!((et2(0.2, &p) - 8.75).abs() < 1e-5);
    assert_eq!(et2(0.3, &VehicleProfile::paper_multirotor()), 0.0);
}

fn map(nodes: &[([f32; 2], f32)], edges: &[(u16, u16)]) -> Roadmap {
    let mut m = Roadmap::default();
    for (p, c) in nodes {
        m.nodes
            .push(RoadNode {
                pos: (*p).into(),
                clearance: *c,
            })
            .unwrap();
    }
    for &(a, b) in edges {
        m.edges
            .push(RoadEdge {
                a,
                b,
                clearance: 5.0,
            })
            .unwrap();
    }
    m
}

#[test]
fn a_tight_sharp_turn_forces_a_detour() {
    // S(0) → A(1) → G(2) is the short way (42.4 m) but turns by 90° at A, whose 4 m clearance is
    // below et2(90°) = 4.79 m; S → B(3) → G (50 m) turns by 73.7° at B (et2 5.42 m, clearance 20).
    let m = map(
        &[
            ([0.0, 0.0], 20.0),
            ([15.0, 15.0], 4.0),
            ([0.0, 30.0], 20.0),
            ([-20.0, 15.0], 20.0),
        ],
        &[(0, 1), (1, 2), (0, 3), (3, 2)],
    );
    let mut pl = RoutePlanner::new();
    pl.build(&m);
    let mut path: HVec<u16, 16> = HVec::new();
    let fw = VehicleProfile::paper_fixed_wing();
    let len = pl
        .shortest_path(&m, &fw, 0, [0.0; 2].into(), 2, &mut path)
        .unwrap();
    assert_eq!(path.as_slice(), &[0, 3, 2]);
    assert!((len - 50.0).abs() < 1e-3, "{len}");
    // A hover-capable vehicle takes the short way.
    let mr = VehicleProfile::paper_multirotor();
    let len = pl
        .shortest_path(&m, &mr, 0, [0.0; 2].into(), 2, &mut path)
        .unwrap();
    assert_eq!(path.as_slice(), &[0, 1, 2]);
    assert!((len - 2.0 * 450f32.sqrt()).abs() < 1e-3);
    // The arrival heading constrains the first turn too: arriving at S heading south, leaving
    // towards A or B turns by 45° / 53°; with 20 m of clearance that is fine, with 5 m it is not.
    assert!(
        pl.shortest_path(&m, &fw, 0, [0.0, -1.0].into(), 2, &mut path)
            .is_ok()
    );
    let mut tight = m.clone();
    tight.nodes[0].clearance = 5.0;
    pl.build(&tight);
    assert_eq!(
        pl.shortest_path(&tight, &fw, 0, [0.0, -1.0].into(), 2, &mut path),
        Err(RouteError::Unreachable)
    );
    assert_eq!(
        pl.shortest_path(&tight, &fw, 0, [0.0; 2].into(), 9, &mut path),
        Err(RouteError::BadNode(9))
    );
}

/// Brute force: Bellman-Ford over directed-edge states with the same turn rule.
#[allow(clippy::needless_range_loop)]
fn brute(m: &Roadmap, p: &VehicleProfile, start: u16, heading: [f32; 2], goal: u16) -> Option<f32> {
    if start == goal {
        return Some(0.0);
    }
    let ends = |s: usize| {
        let e = m.edges[s / 2];
        if s.is_multiple_of(2) {
            (e.a, e.b)
        } else {
            (e.b, e.a)
        }
    };
    let pos = |n: u16| m.nodes[n as usize].pos;
    let len = |s: usize| {
        let (a, b) = ends(s);
        ((pos(b)[0] - pos(a)[0]).hypot(pos(b)[1] - pos(a)[1])) as f64
    };
    let angle = |back: [f32; 2], out: [f32; 2]| {
        let (nb, no) = (back[0].hypot(back[1]), out[0].hypot(out[1]));
        if nb <= 1e-6 || no <= 1e-6 {
            std::f32::consts::PI
        } else {
            ((back[0] * out[0] + back[1] * out[1]) / (nb * no))
                .clamp(-1.0, 1.0)
                .acos()
        }
    };
    let n = m.edges.len() * 2;
    let mut d = vec![f64::INFINITY; n];
    for s in 0..n {
        let (a, b) = ends(s);
        if a == start {
            let out = [pos(b)[0] - pos(a)[0], pos(b)[1] - pos(a)[1]];
            if m.nodes[a as usize].clearance >= et2(angle([-heading[0], -heading[1]], out), p) {
                d[s] = len(s);
            }
        }
    }
    for _ in 0..n {
        let mut changed = false;
        for s in 0..n {
            if !d[s].is_finite() {
                continue;
            }
            let (a, h) = ends(s);
            if h == goal {
                continue;
            }
            for o in 0..n {
                let (t, w) = ends(o);
                if t != h {
                    continue;
                }
                let back = [pos(a)[0] - pos(h)[0], pos(a)[1] - pos(h)[1]];
                let out = [pos(w)[0] - pos(h)[0], pos(w)[1] - pos(h)[1]];
                if m.nodes[h as usize].clearance >= et2(angle(back, out), p) && d[s] + len(o) < d[o]
                {
                    d[o] = d[s] + len(o);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    (0..n)
        .filter(|&s| ends(s).1 == goal)
        .map(|s| d[s])
        .fold(None, |b: Option<f64>, x| {
            if x.is_finite() {
                Some(b.map_or(x, |b| b.min(x)))
            } else {
                b
            }
        })
        .map(|x| x as f32)
}

fn arb_map() -> impl Strategy<Value = Roadmap> {
    (
        prop::collection::vec(((0i32..12, 0i32..12), 2.0f32..12.0), 3..25),
        prop::collection::vec((0usize..25, 0usize..25), 2..60),
    )
        .prop_map(|(nodes, edges)| {
            let mut m = Roadmap::default();
            for ((x, y), c) in &nodes {
                m.nodes
                    .push(RoadNode {
                        pos: [*x as f32 * 10.0, *y as f32 * 10.0].into(),
                        clearance: *c,
                    })
                    .unwrap();
            }
            let n = nodes.len();
            for (a, b) in edges {
                let (a, b) = ((a % n) as u16, (b % n) as u16);
                if a != b && m.nodes[a as usize].pos != m.nodes[b as usize].pos {
                    m.edges
                        .push(RoadEdge {
                            a,
                            b,
                            clearance: 4.0,
                        })
                        .unwrap();
                }
            }
            m
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn dijkstra_is_exact_with_and_without_heap_overflow(m in arb_map(), goal in 0u16..25, hx in -1.0f32..1.0) {
        let goal = goal % m.nodes.len() as u16;
        let p = VehicleProfile::paper_fixed_wing();
        let heading = [hx, 1.0 - hx.abs()];
        let want = brute(&m, &p, 0, heading, goal);
        let mut pl = RoutePlanner::new();
        pl.build(&m);
        let mut path: HVec<u16, 64> = HVec::new();
        for limit in [usize::MAX, 2] {
            pl.set_heap_limit(limit);
            let got = pl.shortest_path(&m, &p, 0, heading.into(), goal, &mut path);
            match (want, got) {
                (None, Err(RouteError::Unreachable)) => {}
                (Some(w), Ok(g)) => {
                    prop_assert!((w - g).abs() <= 1e-3 * (1.0 + w), "want {} got {} (limit {})", w, g, limit);
                    prop_assert_eq!(path.first().copied(), Some(0));
                    prop_assert_eq!(path.last().copied(), Some(goal));
                    // The path's length is the reported length.
                    let l: f32 = path.windows(2).map(|s| {
                        let (a, b) = (m.nodes[s[0] as usize].pos, m.nodes[s[1] as usize].pos);
                        (b[0] - a[0]).hypot(b[1] - a[1])
                    }).sum();
                    prop_assert!((l - g).abs() <= 1e-3 * (1.0 + g));
                }
                (w, g) => prop_assert!(false, "want {:?} got {:?}", w, g),
            }
        }
    }
}
