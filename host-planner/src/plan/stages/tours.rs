//! Allocation and tours: the direct min-max mTSP, or a region division (URD, KVRD) with one TSP
//! per region equalised by node exchange (NEA). Tours come out as roadmap nodes, base excluded.

use std::time::Duration;

use super::Times;
use crate::plan::inputs::Inputs;
use crate::plan::request::{Division, Objective};
use crate::roadmap::{NodeId, RoadmapBuild};
use crate::tours::{self, Matrix, MinMaxError, MinMaxObjective, MinMaxOptions};

/// Why no tours came out.
#[derive(Debug, thiserror::Error)]
pub enum ToursError {
    /// The energy objective exists only for the min-max division.
    #[error(
        "--objective energy needs --division minmax: --division {division} balances tour times \
         region by region and has no energy objective"
    )]
    EnergyNeedsMinMax {
        /// The division asked for.
        division: Division,
    },
    /// The min-max solver refused the problem.
    #[error("tours")]
    MinMax(#[from] MinMaxError),
    /// No allocation fits the endurance.
    #[error("tours: no allocation keeps every tour within the vehicle's endurance")]
    Endurance,
    /// A region of URD or KVRD holds no target.
    #[error(
        "--division {division}: region {region} holds no target; use fewer vehicles or --division minmax"
    )]
    EmptyRegion {
        /// The division.
        division: Division,
        /// The region, 1-based.
        region: usize,
    },
    /// A vehicle was given nothing to visit.
    #[error("tours: vehicle {vehicle} was given no target")]
    IdleVehicle {
        /// The vehicle, 1-based.
        vehicle: usize,
    },
}

/// Solves the tours; returns each vehicle's targets (roadmap nodes in visiting order) and appends
/// what the solver did to `notes`.
pub fn tours(
    inputs: &Inputs,
    build: &RoadmapBuild,
    times: &Times,
    notes: &mut Vec<String>,
) -> Result<Vec<Vec<NodeId>>, ToursError> {
    let req = &inputs.request;
    if req.objective == Objective::Energy && req.division != Division::MinMax {
        return Err(ToursError::EnergyNeedsMinMax {
            division: req.division,
        });
    }
    let matrix = times.time_matrix();
    let rows: Vec<Vec<usize>> = match req.division {
        Division::MinMax => minmax(inputs, times, &matrix, notes)?,
        Division::Urd | Division::Kvrd => regions(inputs, build, times, &matrix, notes)?,
    };
    let nodes: Vec<Vec<NodeId>> = rows
        .iter()
        .map(|t| t.iter().map(|&i| times.node(i)).collect())
        .collect();
    if let Some(k) = nodes.iter().position(Vec::is_empty) {
        return Err(ToursError::IdleVehicle { vehicle: k + 1 });
    }
    Ok(nodes)
}

/// The min-max mTSP over the matrix rows (0 the base), tours without the base.
fn minmax(
    inputs: &Inputs,
    times: &Times,
    matrix: &Matrix,
    notes: &mut Vec<String>,
) -> Result<Vec<Vec<usize>>, ToursError> {
    let (req, params, profile) = (&inputs.request, &inputs.params, &inputs.profile);
    let m = req.vehicles;
    let n = matrix.len();
    let energy_matrix = (req.objective == Objective::Energy).then(|| times.energy_matrix());
    let objective = match &energy_matrix {
        None => MinMaxObjective::LongestTour,
        Some(energy) => MinMaxObjective::Energy {
            energy: energy.clone(),
            endurance: vec![profile.endurance.energy_j.unwrap_or(f64::INFINITY); m],
        },
    };
    // Iterations are cheap on small problems: the budget grows as 2,000 / n (×1…×8).
    let iterations = params.solver_iterations * (2000 / n.max(1)).clamp(1, 8) as u64;
    let opts = MinMaxOptions {
        objective,
        time_limit: Duration::from_secs_f64(params.solver_time_s),
        seed: req.seed,
        runs: 2,
        parallel: true,
        max_iterations: Some(iterations),
        stall_iterations: Some(iterations / 2),
        progress: tours::silent(),
    };
    let sol = tours::solve_minmax(matrix, &vec![0; m], &opts)?;
    if !sol.feasible {
        return Err(ToursError::Endurance);
    }
    notes.push(format!(
        "min-max mTSP: longest {:.1} s, total {:.1} s, {} iterations",
        sol.max_cost, sol.total_cost, sol.iterations
    ));
    if let Some(e) = &sol.energies {
        if profile.endurance.energy_j.is_none()
            && let Some(t) = profile.endurance.time_s
        {
            notes.push(format!(
                "energy objective: the profile's endurance is a flight time ({t} s), \
                 which the energy search does not bound; it is checked on the flown schedules"
            ));
        }
        notes.push(format!(
            "energy objective: {:.1} kJ in total over the travel-time matrix (largest tour {:.1} kJ)",
            e.iter().sum::<f64>() / 1e3,
            e.iter().copied().fold(0.0, f64::max) / 1e3
        ));
    }
    let mut rows: Vec<Vec<usize>> = sol
        .tours
        .into_iter()
        .map(|t| t.into_iter().filter(|&i| i != 0).collect())
        .collect();
    let filled = fill_idle(&mut rows, energy_matrix.as_ref().unwrap_or(matrix));
    if filled > 0 {
        notes.push(format!(
            "{filled} vehicle(s) left without a target by the solver (the least-energy \
             allocation saves their trips out of and back into the base) each took the \
             target that costs least to move: every vehicle of --vehicles {m} flies"
        ));
    }
    Ok(rows)
}

/// Region division over the target positions (matrix rows 1..n), one TSP per region from the
/// base, then NEA (node exchange) to equalise the tour times.
fn regions(
    inputs: &Inputs,
    build: &RoadmapBuild,
    times: &Times,
    matrix: &Matrix,
    notes: &mut Vec<String>,
) -> Result<Vec<Vec<usize>>, ToursError> {
    let (req, params) = (&inputs.request, &inputs.params);
    let (m, n, division) = (req.vehicles, matrix.len(), req.division);
    let pos: Vec<[f64; 2]> = (1..n)
        .map(|i| build.roadmap.nodes[times.node(i) as usize].pos)
        .collect();
    let (regions, adjacency) = if division == Division::Urd {
        (
            tours::urd(&pos, inputs.map.area, m),
            Some(tours::strip_adjacency(m)),
        )
    } else {
        (tours::kvrd(&pos, m, req.seed).0, None)
    };
    let regions: Vec<Vec<usize>> = regions
        .into_iter()
        .map(|r| r.into_iter().map(|i| i + 1).collect())
        .collect();
    if let Some(k) = regions.iter().position(Vec::is_empty) {
        return Err(ToursError::EmptyRegion {
            division,
            region: k + 1,
        });
    }
    let opts = tours::NeaOptions {
        adjacency,
        tsp: tours::TspOptions {
            time_limit: Duration::from_secs_f64(params.solver_time_s),
            seed: req.seed,
            max_generations: Some(params.region_tsp_generations),
            stall_generations: Some(40),
            ..tours::TspOptions::default()
        },
        max_exchanges: params.nea_max_exchanges,
        ..tours::NeaOptions::default()
    };
    let res = tours::nea(matrix, &vec![Some(0); m], regions, &opts);
    notes.push(format!(
        "{} + NEA: {} exchange(s), spread {:.1} s, stop {:?}",
        division,
        res.exchanges.len(),
        res.spread,
        res.stop
    ));
    Ok(res
        .tours
        .into_iter()
        .map(|t| t.order.into_iter().filter(|&i| i != 0).collect())
        .collect())
}

/// Gives every vehicle without a target (matrix indices, the base `0` not listed) the target
/// whose move to it costs least under `cost` (its out-and-back trip minus what its removal
/// saves), taken from a tour that keeps at least one. Ties go to the lowest tour, then position.
/// Returns how many vehicles were filled.
pub fn fill_idle(tours: &mut [Vec<usize>], cost: &Matrix) -> usize {
    let mut filled = 0;
    for k in 0..tours.len() {
        if !tours[k].is_empty() {
            continue;
        }
        let mut best: Option<(f64, usize, usize)> = None;
        for (r, t) in tours.iter().enumerate() {
            if t.len() < 2 {
                continue;
            }
            for (i, &v) in t.iter().enumerate() {
                let prev = if i == 0 { 0 } else { t[i - 1] };
                let next = t.get(i + 1).copied().unwrap_or(0);
                let saved = cost.get(prev, v) + cost.get(v, next) - cost.get(prev, next);
                let delta = cost.get(0, v) + cost.get(v, 0) - saved;
                if best.is_none_or(|b| delta < b.0) {
                    best = Some((delta, r, i));
                }
            }
        }
        let Some((_, r, i)) = best else { break };
        let v = tours[r].remove(i);
        tours[k].push(v);
        filled += 1;
    }
    filled
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idle_vehicles_take_the_cheapest_target_to_move() {
        // Base 0 and targets 1..=4 on a line at x = 0, 10, 20, 30, 40: one tour visits them all.
        let d = Matrix::from_fn(5, |i, j| (10.0 * (i as f64 - j as f64)).abs());
        let mut tours = vec![vec![1, 2, 3, 4], vec![], vec![]];
        assert_eq!(fill_idle(&mut tours, &d), 2);
        // On a line removing a target saves nothing, so the cheapest to move is the one nearest
        // the base (out and back 20 m for 1, then 40 m for 2; 3 and 4 would cost 60 m).
        assert_eq!(tours, vec![vec![3, 4], vec![1], vec![2]]);
        let mut one = vec![vec![1], vec![]];
        assert_eq!(fill_idle(&mut one, &d), 0, "nothing to spare");
        assert_eq!(one, vec![vec![1], vec![]]);
    }
}
