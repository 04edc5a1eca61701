//! Travel times on a real roadmap (Leeds campus, OSM): every recovered path is flyable, the
//! speed profile along it never exceeds the matrix entry, calm air is symmetric and wind is not.
//!
//! Map data © OpenStreetMap contributors, ODbL 1.0.

use sortie_planner::budget::ErrorBudget;
use sortie_planner::config::Config;
use sortie_planner::paths::{self, Objective, required_clearance};
use sortie_planner::timing::{SpeedProfile, VehicleProfile, Wind, targets};
use sortie_planner::{map, roadmap};

#[test]
fn leeds_campus_travel_times_are_consistent() {
    let cfg = Config::default();
    let et1 = ErrorBudget::new(&cfg.budget).unwrap().et1();
    let m = map::load(&sortie_tests::data_path("maps/leeds-campus.osm.pbf")).unwrap();
    let r = roadmap::build(&m, et1, &cfg.roadmap).unwrap().roadmap;
    assert!(r.nodes.len() > 20, "{} nodes", r.nodes.len());
    let fw = VehicleProfile::fixed_wing();
    let t = targets::all_nodes(&r);
    let calm = paths::all_pairs(&r, &t, &fw, &Wind::CALM, Objective::Time).unwrap();
    let n = t.len();
    let mut flown = 0;
    for i in 0..n {
        for j in 0..n {
            let (a, b) = (calm.time(i, j), calm.time(j, i));
            assert_eq!(a.is_some(), b.is_some(), "{i}↔{j}");
            if let (Some(a), Some(b)) = (a, b) {
                assert!((a - b).abs() < 1e-3 * a.max(1.0), "calm {i}→{j} {a} vs {b}");
            }
            let Some(path) = calm.path(i, j) else {
                assert!(a.is_none());
                continue;
            };
            if i == j {
                continue;
            }
            for k in 1..path.nodes.len() - 1 {
                let (e_in, v, e_out) = (path.edges[k - 1], path.nodes[k], path.edges[k]);
                let alpha = if e_in == e_out {
                    0.0
                } else {
                    r.turn_angle(e_in, v, e_out)
                };
                assert!(r.nodes[v as usize].clearance >= required_clearance(&fw, alpha));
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
            let m = f64::from(a.unwrap());
            assert!(
                p.time() <= m + 1e-3 * m.max(1.0),
                "{i}→{j}: profile {} > matrix {m}",
                p.time()
            );
            assert!(p.time() >= p.length() / fw.vmax - 1e-9);
            flown += 1;
        }
    }
    assert!(flown > n, "only {flown} legs flown");
    let windy = paths::all_pairs(
        &r,
        &t,
        &fw,
        &Wind {
            speed: 4.0,
            from_deg: 200.0,
        },
        Objective::Time,
    )
    .unwrap();
    assert!(paths::MatrixSummary::of(&windy, "fixed-wing").max_asymmetry_s > 1.0);
}
