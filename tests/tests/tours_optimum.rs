//! The GA TSP solver against exact optima (Held–Karp, n ≤ 12), symmetric and asymmetric,
//! closed tours and open paths; determinism with parallel islands; TSPLIB files parse.

use std::time::Duration;

use proptest::prelude::*;
use sortie_planner::tours::{self, Matrix, Shape, TspOptions};

/// Held–Karp: optimal closed tour cost through every node, or optimal path `start → end`
/// through every node when `end` is given.
fn held_karp(m: &Matrix, start: usize, end: Option<usize>) -> f64 {
    let n = m.len();
    let others: Vec<usize> = (0..n).filter(|&v| v != start).collect();
    let k = others.len();
    let full = (1usize << k) - 1;
    let mut dp = vec![f64::INFINITY; (1 << k) * k];
    for (i, &v) in others.iter().enumerate() {
        dp[(1 << i) * k + i] = m.get(start, v);
    }
    for mask in 1..=full {
        for i in 0..k {
            let cur = dp[mask * k + i];
            if mask & (1 << i) == 0 || !cur.is_finite() {
                continue;
            }
            for j in 0..k {
                if mask & (1 << j) == 0 {
                    let nm = mask | (1 << j);
                    let c = cur + m.get(others[i], others[j]);
                    if c < dp[nm * k + j] {
                        dp[nm * k + j] = c;
                    }
                }
            }
        }
    }
    match end {
        None => (0..k)
            .map(|i| dp[full * k + i] + m.get(others[i], start))
            .fold(f64::INFINITY, f64::min),
        Some(e) => {
            let i = others
                .iter()
                .position(|&v| v == e)
                .expect("end differs from start");
            dp[full * k + i]
        }
    }
}

fn opts(seed: u64, shape: Shape) -> TspOptions {
    TspOptions {
        shape,
        seed,
        time_limit: Duration::from_secs(5),
        stall_generations: Some(60),
        ..TspOptions::default()
    }
}

fn assert_perm(order: &[usize], n: usize) {
    let mut s = order.to_vec();
    s.sort_unstable();
    assert_eq!(
        s,
        (0..n).collect::<Vec<_>>(),
        "not a permutation: {order:?}"
    );
}

fn matrix(n: usize, sym: bool, vals: &[f64]) -> Matrix {
    let mut k = 0;
    let mut next = || {
        k += 1;
        vals[k % vals.len()]
    };
    let mut data = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            if i != j && (!sym || i < j) {
                let v = next();
                data[i * n + j] = v;
                if sym {
                    data[j * n + i] = v;
                }
            }
        }
    }
    Matrix::from_row_major(n, data).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    #[test]
    fn closed_tour_is_optimal(n in 5usize..=12, sym: bool, seed: u64, vals in prop::collection::vec(1.0f64..100.0, 64..200)) {
        let m = matrix(n, sym, &vals);
        let depot = (seed % n as u64) as usize;
        let t = tours::solve_tsp(&m, &opts(seed, Shape::Closed { depot })).unwrap();
        assert_perm(&t.order, n);
        prop_assert_eq!(t.order[0], depot);
        prop_assert!((t.cost - m.closed_cost(&t.order)).abs() < 1e-9);
        let best = held_karp(&m, 0, None);
        prop_assert!((t.cost - best).abs() < 1e-6, "seed {seed}: GA {} vs optimum {best} (sym {sym}, n {n})", t.cost);
    }

    #[test]
    fn open_path_with_fixed_ends_is_optimal(n in 5usize..=12, sym: bool, seed: u64, vals in prop::collection::vec(1.0f64..100.0, 64..200)) {
        let m = matrix(n, sym, &vals);
        let (s, e) = (0, n - 1);
        let t = tours::solve_tsp(&m, &opts(seed, Shape::Path { start: s, end: Some(e) })).unwrap();
        assert_perm(&t.order, n);
        prop_assert_eq!((t.order[0], t.order[n - 1]), (s, e));
        let best = held_karp(&m, s, Some(e));
        prop_assert!((t.cost - best).abs() < 1e-6, "seed {seed}: GA {} vs optimum {best}", t.cost);
    }
}

#[test]
fn open_path_with_free_end_is_optimal() {
    let m = matrix(
        9,
        false,
        &[3.0, 17.0, 5.5, 40.0, 12.0, 8.0, 23.0, 1.0, 30.0, 9.5, 14.0],
    );
    let t = tours::solve_tsp(
        &m,
        &opts(
            1,
            Shape::Path {
                start: 2,
                end: None,
            },
        ),
    )
    .unwrap();
    assert_perm(&t.order, 9);
    assert_eq!(t.order[0], 2);
    let best = (0..9)
        .filter(|&e| e != 2)
        .map(|e| held_karp(&m, 2, Some(e)))
        .fold(f64::INFINITY, f64::min);
    assert!((t.cost - best).abs() < 1e-6, "{} vs {best}", t.cost);
}

#[test]
fn forbidden_legs_are_avoided() {
    // A ring 0→1→…→7→0 is the only finite tour.
    let n = 8;
    let m = Matrix::from_fn(n, |i, j| if j == (i + 1) % n { 1.0 } else { f64::INFINITY });
    let t = tours::solve_tsp(&m, &opts(4, Shape::Closed { depot: 3 })).unwrap();
    assert_eq!(t.order, vec![3, 4, 5, 6, 7, 0, 1, 2]);
    assert_eq!(t.cost, 8.0);
}

fn load(name: &str) -> tours::tsplib::Instance {
    let path = sortie_tests::data_path(&format!("tsplib/{name}.tsp"));
    let text = std::fs::read_to_string(&path).unwrap();
    tours::tsplib::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn same_seed_same_tour_parallel_or_not() {
    let m = load("eil51").tsplib_matrix();
    let base = TspOptions {
        max_generations: Some(8),
        stall_generations: None,
        time_limit: Duration::from_secs(60),
        seed: 9,
        ..TspOptions::default()
    };
    let a = tours::solve_tsp(&m, &base).unwrap();
    let b = tours::solve_tsp(&m, &base).unwrap();
    let c = tours::solve_tsp(
        &m,
        &TspOptions {
            parallel: false,
            ..base.clone()
        },
    )
    .unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_perm(&a.order, 51);
    // A short run is already within 3 % of the optimum 426.
    assert!(a.cost <= 426.0 * 1.03, "{}", a.cost);
}

#[test]
fn tsplib_instances_parse_with_their_optimal_tours() {
    // The optimal tour files give the optimum under our TSPLIB distance.
    for (name, opt) in [
        ("eil51", 426.0),
        ("berlin52", 7542.0),
        ("st70", 675.0),
        ("eil76", 538.0),
    ] {
        let inst = load(name);
        let m = inst.tsplib_matrix();
        let text =
            std::fs::read_to_string(sortie_tests::data_path(&format!("tsplib/{name}.opt.tour")))
                .unwrap();
        let order: Vec<usize> = text
            .lines()
            .skip_while(|l| !l.starts_with("TOUR_SECTION"))
            .skip(1)
            .flat_map(|l| l.split_whitespace().map(str::to_owned).collect::<Vec<_>>())
            .filter_map(|t| t.parse::<i64>().ok())
            .take_while(|&v| v > 0)
            .map(|v| v as usize - 1)
            .collect();
        assert_perm(&order, m.len());
        assert_eq!(m.closed_cost(&order), opt, "{name}");
    }
}
