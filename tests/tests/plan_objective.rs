//! `sortie plan --objective time|energy` end to end (issue 6): the same Leeds campus plan
//! (3 multirotors, fixed seed) under both objectives. Both are valid — every target once, no
//! unresolved conflict, every blob decodes — and `report.json` names the objective.
//!
//! The energy objective is "least total energy" (each tour within the endurance; docs/method.md,
//! Energy): the min-max solver minimises the sum of the tours' energies over the energy matrix,
//! where the time objective minimises the longest tour. So what the energy plan must win is the
//! *total* energy, not the largest per-vehicle energy (moving targets onto fewer vehicles saves the
//! trips out of and back into the base, and a min-max plan balances exactly that away).
//! The solver's energies are matrix energies at `vmax` (the travel-time stage), the report's
//! the flown profiles' (timed with the speed margins).
//!
//! Measured on this plan (Leeds, 3 multirotors, seed 7): the time plan flies 165,324 J in
//! total, the energy plan 104,518 J, 36.8 % less. The test asks for half that saving
//! ([`ENERGY_SAVING`]), so an energy objective that does nothing (or little) fails it.

mod plan_common;

use plan_common::*;
use sortie_planner::plan::{self, Objective, Plan, PlanInputs};

const MAP: &str = "leeds-campus.geojson";

/// Least share of the time plan's total energy the energy plan must save: half the 36.8 %
/// measured.
const ENERGY_SAVING: f64 = 0.18;

fn leeds(objective: Objective) -> Plan {
    let dir = temp_dir(&format!("objective-{objective:?}"));
    let mut i = PlanInputs::new(sortie_tests::data_path(&format!("maps/{MAP}")), 3);
    i.profile = "multirotor".into();
    i.config = Some(config_for(MAP, &dir));
    i.seed = 7;
    i.objective = objective;
    plan::plan(&i).unwrap_or_else(|e| panic!("{objective:?}: {e}"))
}

fn check_valid(p: &Plan, what: &str) {
    check_plan_valid(p, what);
    // The report's energies are the schedules' (the flown profiles').
    for (v, s) in p.report.per_vehicle.iter().zip(&p.schedules) {
        assert!(
            (v.energy_j - s.energy_j).abs() < 1e-3 + 1e-9 * s.energy_j,
            "{what}"
        );
        assert!(v.energy_j > 0.0, "{what}");
    }
    let total: f64 = p.schedules.iter().map(|s| s.energy_j).sum();
    assert!((p.report.total_energy_j - total).abs() < 1e-2, "{what}");
}

#[test]
fn time_and_energy_objectives_give_valid_plans_and_energy_wins_on_energy() {
    let time = leeds(Objective::Time);
    let energy = leeds(Objective::Energy);
    check_valid(&time, "time");
    check_valid(&energy, "energy");
    assert_eq!(time.report.objective, Objective::Time);
    assert_eq!(energy.report.objective, Objective::Energy);
    let json = serde_json::to_value(&energy.report).unwrap();
    assert_eq!(json["objective"], "energy");
    let (te, ee) = (time.report.total_energy_j, energy.report.total_energy_j);
    eprintln!(
        "total energy: time plan {te:.0} J, energy plan {ee:.0} J ({:.2} % less)",
        100.0 * (1.0 - ee / te)
    );
    assert!(
        ee <= te * (1.0 - ENERGY_SAVING),
        "energy plan {ee:.0} J in total, time plan {te:.0} J: less than {:.0} % saved",
        100.0 * ENERGY_SAVING
    );
    // And the time plan wins on time.
    assert!(
        time.report.max_tour_time_s <= energy.report.max_tour_time_s * 1.02,
        "time plan {:.1} s, energy plan {:.1} s",
        time.report.max_tour_time_s,
        energy.report.max_tour_time_s
    );
}
