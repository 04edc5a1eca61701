//! Min-max mTSP: every target in exactly one tour, launch points first, objective consistent,
//! deterministic, and the energy objective respects endurance.

use std::time::Duration;

use sortie_planner::tours::{self, Matrix, MinMaxObjective, MinMaxOptions};

fn eil51() -> Matrix {
    let text = std::fs::read_to_string(sortie_tests::data_path("tsplib/eil51.tsp")).unwrap();
    tours::tsplib::parse(&text).unwrap().euclidean_matrix()
}

fn quick(seed: u64) -> MinMaxOptions {
    MinMaxOptions {
        seed,
        max_iterations: Some(40),
        time_limit: Duration::from_secs(30),
        ..MinMaxOptions::default()
    }
}

fn check_partition(tours: &[Vec<usize>], depots: &[usize], n: usize) {
    let mut seen = vec![0usize; n];
    for (k, t) in tours.iter().enumerate() {
        assert_eq!(t[0], depots[k], "tour {k} starts at its launch point");
        for &v in &t[1..] {
            seen[v] += 1;
        }
    }
    for (v, &count) in seen.iter().enumerate() {
        let want = usize::from(!depots.contains(&v));
        assert_eq!(count, want, "node {v} visited {count} times");
    }
}

#[test]
fn every_target_in_exactly_one_tour() {
    let m = eil51();
    for v in [2, 3, 5] {
        let depots = vec![0; v];
        let s = tours::solve_minmax(&m, &depots, &quick(v as u64)).unwrap();
        check_partition(&s.tours, &depots, 51);
        let costs: Vec<f64> = s.tours.iter().map(|t| m.closed_cost(t)).collect();
        assert_eq!(costs, s.costs);
        assert_eq!(s.max_cost, costs.iter().copied().fold(0.0, f64::max));
        // The longest tour can never beat the lower bound: the farthest target and back.
        let lb = (1..51)
            .map(|t| m.get(0, t) + m.get(t, 0))
            .fold(0.0, f64::max);
        assert!(s.max_cost >= lb - 1e-9);
        // A short run is within 4 % of the best-known longest tours (issue 5).
        let best = [222.73, 159.57, 0.0, 118.13][v - 2];
        assert!(s.max_cost <= best * 1.04, "M={v}: {}", s.max_cost);
    }
}

#[test]
fn distinct_launch_points_and_asymmetric_costs() {
    let pts: Vec<[f64; 2]> = (0..30)
        .map(|i| [((i * 37) % 101) as f64, ((i * 59) % 97) as f64])
        .collect();
    let e = Matrix::euclidean(&pts);
    // Wind: legs towards +x cost 30 % more.
    let m = Matrix::from_fn(30, |i, j| {
        e.get(i, j) * if pts[j][0] > pts[i][0] { 1.3 } else { 1.0 }
    });
    let depots = [0, 7, 13];
    let s = tours::solve_minmax(&m, &depots, &quick(3)).unwrap();
    check_partition(&s.tours, &depots, 30);
    assert!(s.feasible);
}

#[test]
fn same_seed_same_solution() {
    let m = eil51();
    let a = tours::solve_minmax(&m, &[0; 3], &quick(11)).unwrap();
    let b = tours::solve_minmax(
        &m,
        &[0; 3],
        &MinMaxOptions {
            parallel: false,
            ..quick(11)
        },
    )
    .unwrap();
    assert_eq!(a, b);
}

#[test]
fn energy_objective_respects_endurance() {
    let m = eil51();
    let energy = Matrix::from_fn(51, |i, j| 2.0 * m.get(i, j));
    let limit = 2.0 * 200.0;
    let opts = MinMaxOptions {
        objective: MinMaxObjective::Energy {
            energy: energy.clone(),
            endurance: vec![limit; 3],
        },
        ..quick(5)
    };
    let s = tours::solve_minmax(&m, &[0; 3], &opts).unwrap();
    check_partition(&s.tours, &[0; 3], 51);
    let e = s.energies.clone().unwrap();
    assert!(s.feasible, "energies {e:?}");
    assert!(e.iter().all(|&x| x <= limit));
    // Total energy is no worse than a single-vehicle TSP tour split would be plus the returns.
    assert!(e.iter().sum::<f64>() < 2.0 * 3.0 * 222.73 * 1.5);
    assert!(
        tours::solve_minmax(
            &m,
            &[0; 3],
            &MinMaxOptions {
                objective: MinMaxObjective::Energy {
                    energy,
                    endurance: vec![1.0; 2]
                },
                ..quick(5)
            }
        )
        .is_err()
    );
}

#[test]
fn bad_launch_point_is_an_error() {
    let m = eil51();
    let e = tours::solve_minmax(&m, &[0, 51], &quick(0)).unwrap_err();
    assert!(e.to_string().contains("launch point 51"), "{e}");
    assert!(tours::solve_minmax(&m, &[], &quick(0)).is_err());
}
