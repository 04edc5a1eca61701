//! URD and KVRD partitions, the nearest-centroid property of KVRD, and NEA's guarantees.

use std::time::Duration;

use proptest::prelude::*;
use sortie_planner::tours::{self, Matrix, NeaOptions, NeaStop, TspOptions};

fn partition_ok(regions: &[Vec<usize>], n: usize) {
    let mut seen = vec![0; n];
    regions.iter().flatten().for_each(|&v| seen[v] += 1);
    assert!(seen.iter().all(|&c| c == 1), "{regions:?}");
}

fn points(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut r = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 * 1000.0
    };
    (0..n).map(|_| [r(), r() * 0.6]).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn kvrd_regions_are_nearest_centroid_cells(n in 1usize..80, m in 1usize..9, seed: u64) {
        let pts = points(n, seed);
        let (regions, cent) = tours::kvrd(&pts, m, seed);
        prop_assert_eq!(regions.len(), m);
        partition_ok(&regions, n);
        for (k, r) in regions.iter().enumerate() {
            for &v in r {
                let d = |c: [f64; 2]| (pts[v][0] - c[0]).hypot(pts[v][1] - c[1]);
                prop_assert!(cent.iter().all(|&c| d(cent[k]) <= d(c) + 1e-9), "node {} not in its nearest cell", v);
            }
        }
        prop_assert_eq!(tours::kvrd(&pts, m, seed), (regions, cent));
    }

    #[test]
    fn urd_is_a_partition_into_equal_strips(n in 0usize..80, m in 1usize..9, seed: u64) {
        let pts = points(n, seed);
        let area = [0.0, 0.0, 1000.0, 600.0];
        let regions = tours::urd(&pts, area, m);
        prop_assert_eq!(regions.len(), m);
        partition_ok(&regions, n);
        for (k, r) in regions.iter().enumerate() {
            for &v in r {
                let (lo, hi) = (1000.0 * k as f64 / m as f64, 1000.0 * (k + 1) as f64 / m as f64);
                prop_assert!(pts[v][0] >= lo - 1e-9 && pts[v][0] <= hi + 1e-9);
            }
        }
    }
}

fn nea_opts(td: f64) -> NeaOptions {
    NeaOptions {
        td,
        tt: 50.0,
        tsp: TspOptions {
            time_limit: Duration::from_secs(5),
            stall_generations: Some(12),
            islands: 2,
            ..TspOptions::default()
        },
        ..NeaOptions::default()
    }
}

#[test]
fn nea_never_increases_the_spread_and_stops() {
    let pts = points(60, 42);
    let m = Matrix::euclidean(&pts);
    for (regions, adjacency) in [
        (
            tours::urd(&pts, [0.0, 0.0, 1000.0, 600.0], 4),
            Some(tours::strip_adjacency(4)),
        ),
        (tours::kvrd(&pts, 3, 1).0, None),
    ] {
        let opts = NeaOptions {
            adjacency,
            ..nea_opts(1.0)
        };
        let depots = vec![None; regions.len()];
        let r = tours::nea(&m, &depots, regions.clone(), &opts);
        partition_ok(&r.regions, 60);
        let mut last = f64::INFINITY;
        for x in &r.exchanges {
            assert!(x.spread_after < x.spread_before, "{x:?}");
            assert!(x.spread_before <= last + 1e-9);
            assert!(
                x.times_before.0 > x.times_before.1,
                "moves from the longer tour"
            );
            last = x.spread_after;
        }
        assert!(
            !r.exchanges.is_empty(),
            "strips of random points start unbalanced"
        );
        assert!(matches!(
            r.stop,
            NeaStop::WithinThreshold | NeaStop::NoDecrease
        ));
        if r.stop == NeaStop::WithinThreshold {
            assert!(r.spread < 1.0);
        }
        for (t, reg) in r.tours.iter().zip(&r.regions) {
            let mut a = t.order.clone();
            a.sort_unstable();
            let mut b = reg.clone();
            b.sort_unstable();
            assert_eq!(a, b);
            assert!((t.cost - m.closed_cost(&t.order)).abs() < 1e-9);
        }
        assert_eq!(r.constraint_ok, r.spread <= 50.0);
    }
}

#[test]
fn nea_with_launch_points_keeps_them_out_of_exchanges() {
    let pts = points(40, 7);
    let m = Matrix::euclidean(&pts);
    let regions: Vec<Vec<usize>> = vec![(1..30).collect(), (31..40).collect()];
    let r = tours::nea(&m, &[Some(0), Some(30)], regions, &nea_opts(5.0));
    assert_eq!(r.tours[0].order[0], 0);
    assert_eq!(r.tours[1].order[0], 30);
    assert!(r.exchanges.iter().all(|x| x.node != 0 && x.node != 30));
    assert!(
        r.exchanges
            .first()
            .is_some_and(|x| x.from == 0 && x.to == 1)
    );
    let first = r.exchanges[0].spread_before;
    assert!(r.spread < first);
}
