//! Tour quality at plan level, on a real map (Leeds campus, every roadmap node a target,
//! multirotors, the test configuration of `plan_common`), against bounds the planner does not
//! compute itself.
//!
//! The travel-time matrix is rebuilt here from the public stages (map → roadmap → all-pairs
//! travel times), and the plan's tours are costed on it in the solver's direction:
//!
//! * Lower bound: in the union of the `m` tours every target has one incoming and one outgoing
//!   leg and the base `m` of each, so the total is at least half the sum over those legs of the
//!   cheapest leg into and out of each node, and the longest tour at least that total over `m`.
//!   It is also at least the round trip to the farthest target. The longest tour of the plan
//!   must not beat that bound (a costing the solver and the matrix disagree on would), and must
//!   stay within `MAX_OVER_BOUND` of it (measured ratios in the test's comment).
//! * With one vehicle the min-max plan is a TSP: its tour must be within `TSP_SLACK` of the TSP
//!   solver run alone on the same matrix.
//!
//! Map data © OpenStreetMap contributors, ODbL 1.0.

mod plan_common;

use std::time::Duration;

use plan_common::*;
use sortie_planner::config::Config;
use sortie_planner::paths::{self, Objective};
use sortie_planner::plan::Plan;
use sortie_planner::roadmap::NodeId;
use sortie_planner::timing::{VehicleProfile, Wind};
use sortie_planner::tours::{self, Matrix, Shape, TspOptions};
use sortie_planner::{map, roadmap};

const MAP: &str = "leeds-campus.geojson";

/// The travel-time matrix of a plan over its base (index 0) and its visited targets, rebuilt from
/// the public stages; and each vehicle's tour as matrix indices in the solver's direction.
struct Costed {
    matrix: Matrix,
    tours: Vec<Vec<usize>>,
}

fn cost_plan(p: &Plan) -> Costed {
    let path = sortie_tests::data_path(&format!("maps/{MAP}"));
    let cfg = Config::default();
    let m = map::load(&path).unwrap();
    let r = roadmap::build(&m, budget_for(MAP).et1(), &cfg.roadmap)
        .unwrap()
        .roadmap;
    // The same roadmap as the plan's, node for node.
    let pos: Vec<[f64; 2]> = r.nodes.iter().map(|n| n.pos).collect();
    assert_eq!(
        pos, p.node_positions,
        "the rebuilt roadmap is not the plan's"
    );
    // The base: the node every tour starts from.
    let start = p.schedules[0].waypoints[0].pos;
    let base = (0..pos.len())
        .min_by(|&a, &b| {
            let d = |i: usize| (pos[i][0] - start[0]).hypot(pos[i][1] - start[1]);
            d(a).total_cmp(&d(b))
        })
        .unwrap() as NodeId;
    let mut stops: Vec<NodeId> = vec![base];
    for s in &p.schedules {
        stops.extend(&s.visits);
    }
    let tt = paths::all_pairs_continuing(
        &r,
        &stops,
        &VehicleProfile::multirotor(),
        &Wind::CALM,
        Objective::Time,
    )
    .unwrap();
    let matrix = Matrix::from_fn(stops.len(), |i, j| {
        tt.time(i, j).map_or(f64::INFINITY, f64::from)
    });
    let index = |v: NodeId| stops.iter().position(|&s| s == v).unwrap();
    let tours = p
        .schedules
        .iter()
        .map(|s| {
            let mut t: Vec<usize> = s.visits.iter().map(|&v| index(v)).collect();
            if s.reversed {
                t.reverse();
            }
            std::iter::once(0).chain(t).collect()
        })
        .collect();
    Costed { matrix, tours }
}

/// The lower bound of the module doc on the longest of `m` closed tours from node 0 covering
/// every other node of `c`.
fn longest_tour_lower_bound(c: &Matrix, m: usize) -> f64 {
    let n = c.len();
    let min_in = |v: usize| {
        (0..n)
            .filter(|&u| u != v)
            .map(|u| c.get(u, v))
            .fold(f64::INFINITY, f64::min)
    };
    let min_out = |v: usize| {
        (0..n)
            .filter(|&u| u != v)
            .map(|u| c.get(v, u))
            .fold(f64::INFINITY, f64::min)
    };
    let targets: f64 = (1..n).map(|v| min_in(v) + min_out(v)).sum();
    let total = 0.5 * (targets + m as f64 * (min_in(0) + min_out(0)));
    let farthest = (1..n)
        .map(|v| c.get(0, v) + c.get(v, 0))
        .fold(0.0, f64::max);
    (total / m as f64).max(farthest)
}

/// Longest plan tour over the lower bound allowed. Measured: 1.142 (m = 1, 725.7 s over
/// 635.5 s) and 1.196 (m = 3, 342.2 s over 286.2 s), 120 targets.
const MAX_OVER_BOUND: f64 = 1.3;
/// The one-vehicle plan's tour over the TSP solver's on the same matrix. Measured: equal
/// (725.7 s both).
const TSP_SLACK: f64 = 1.03;

#[test]
fn min_max_tours_are_within_bounds_of_the_travel_time_matrix() {
    for m in [1usize, 3] {
        let p = plan_map(MAP, m, "multirotor", 7);
        let c = cost_plan(&p);
        let n = c.matrix.len();
        assert_eq!(n - 1, p.report.targets_feasible, "m = {m}");
        let longest = c
            .tours
            .iter()
            .map(|t| c.matrix.closed_cost(t))
            .fold(0.0, f64::max);
        let lb = longest_tour_lower_bound(&c.matrix, m);
        eprintln!(
            "{MAP}, m = {m}: {} targets, longest tour {longest:.1} s, lower bound {lb:.1} s, ratio {:.3}",
            n - 1,
            longest / lb
        );
        assert!(
            longest >= lb - 1e-6,
            "m = {m}: {longest} s beats the bound {lb} s"
        );
        assert!(
            longest <= MAX_OVER_BOUND * lb,
            "m = {m}: the longest tour {longest:.1} s is over {MAX_OVER_BOUND} × the bound {lb:.1} s"
        );
        if m == 1 {
            let tsp = tours::solve_tsp(
                &c.matrix,
                &TspOptions {
                    shape: Shape::Closed { depot: 0 },
                    seed: 1,
                    time_limit: Duration::from_secs(60),
                    max_generations: Some(100),
                    stall_generations: Some(30),
                    ..TspOptions::default()
                },
            )
            .unwrap();
            eprintln!(
                "{MAP}, m = 1: plan tour {longest:.1} s, TSP solver alone {:.1} s ({:+.2} %)",
                tsp.cost,
                100.0 * (longest / tsp.cost - 1.0)
            );
            assert!(
                longest <= TSP_SLACK * tsp.cost,
                "the one-vehicle plan's tour {longest:.1} s is more than {TSP_SLACK} × the TSP solver's {:.1} s",
                tsp.cost
            );
        }
    }
}
