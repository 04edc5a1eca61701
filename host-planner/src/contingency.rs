//! Contingencies (docs/method.md, Contingencies): for the loss of any one vehicle, the
//! re-allocation of its targets to the others, precomputed so the fleet can switch without a
//! planner.
//!
//! The plan covers the worst case, a loss at launch: every target of the lost vehicle is still to
//! be visited. Each survivor keeps its own tour; the lost vehicle's targets are inserted one by
//! one (in the lost tour's order) at the cheapest position of the survivor tour whose resulting
//! time is smallest (min-max greedy, ties to the lower vehicle index), and each changed tour is
//! then improved by the tours module's 2-opt + Or-opt local search (K-nearest neighbour lists,
//! don't-look bits, exact on asymmetric costs; at most `max_moves` improving moves, and a tour
//! is only replaced by a shorter one). The new tours are timed and deconflicted like the plan
//! itself (in `plan/fleet.rs`).
//!
//! Tours here are sequences of stop indices of the cost matrix, without the depot; the cost of a
//! tour is `c(depot, t₀) + Σ c(tᵢ, tᵢ₊₁) + c(t_last, depot)`.

use crate::tours::{self, Matrix};

/// A closed tour's cost from the depot through `tour` back to the depot.
pub fn tour_cost<C: Fn(usize, usize) -> f64>(depot: usize, tour: &[usize], c: &C) -> f64 {
    let Some((&first, _)) = tour.split_first() else {
        return 0.0;
    };
    let mut sum = c(depot, first);
    for w in tour.windows(2) {
        sum += c(w[0], w[1]);
    }
    sum + c(tour[tour.len() - 1], depot)
}

/// Cheapest insertion position of `x` into `tour` (position = index it will occupy) and the
/// added cost.
fn best_insertion(depot: usize, tour: &[usize], x: usize, c: &Matrix) -> (usize, f64) {
    let n = tour.len();
    if n == 0 {
        return (0, c.get(depot, x) + c.get(x, depot));
    }
    let mut best = (0, f64::INFINITY);
    for pos in 0..=n {
        let prev = if pos == 0 { depot } else { tour[pos - 1] };
        let next = if pos == n { depot } else { tour[pos] };
        let delta = c.get(prev, x) + c.get(x, next) - c.get(prev, next);
        if delta < best.1 {
            best = (pos, delta);
        }
    }
    best
}

/// The survivors' tours after the loss of vehicle `lost`: `(vehicle index, tour)` for every
/// other vehicle, in index order.
pub fn reallocate(
    depot: usize,
    tours: &[Vec<usize>],
    lost: usize,
    c: &Matrix,
    max_moves: usize,
) -> Vec<(usize, Vec<usize>)> {
    let cost = |a: usize, b: usize| c.get(a, b);
    let mut out: Vec<(usize, Vec<usize>)> = tours
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != lost)
        .map(|(k, t)| (k, t.clone()))
        .collect();
    if out.is_empty() {
        return out;
    }
    let mut costs: Vec<f64> = out
        .iter()
        .map(|(_, t)| tour_cost(depot, t, &cost))
        .collect();
    let mut changed = vec![false; out.len()];
    for &x in tours.get(lost).map(Vec::as_slice).unwrap_or(&[]) {
        let mut best: Option<(usize, usize, f64)> = None;
        for (i, (_, t)) in out.iter().enumerate() {
            let (pos, delta) = best_insertion(depot, t, x, c);
            let total = costs[i] + delta;
            if best.is_none_or(|(_, _, b)| total < b) {
                best = Some((i, pos, total));
            }
        }
        if let Some((i, pos, total)) = best {
            out[i].1.insert(pos, x);
            costs[i] = total;
            changed[i] = true;
        }
    }
    for (i, (_, t)) in out.iter_mut().enumerate() {
        if changed[i] {
            tours::improve_route(c, depot, t, max_moves);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn euclid(pts: &[[f64; 2]]) -> Matrix {
        Matrix::from_fn(pts.len(), |a, b| {
            (pts[a][0] - pts[b][0]).hypot(pts[a][1] - pts[b][1])
        })
    }

    #[test]
    fn every_target_of_the_lost_vehicle_goes_to_exactly_one_survivor() {
        // Depot 0 at the centre, four clusters around it.
        let mut pts = vec![[0.0, 0.0]];
        for (cx, cy) in [(100.0, 0.0), (0.0, 100.0), (-100.0, 0.0), (0.0, -100.0)] {
            for k in 0..4 {
                pts.push([cx + 5.0 * k as f64, cy + 3.0 * k as f64]);
            }
        }
        let c = euclid(&pts);
        let tours: Vec<Vec<usize>> = (0..4).map(|v| (1 + 4 * v..5 + 4 * v).collect()).collect();
        for lost in 0..4 {
            let r = reallocate(0, &tours, lost, &c, 50);
            assert_eq!(r.len(), 3);
            assert!(r.iter().all(|(k, _)| *k != lost));
            let mut all: Vec<usize> = r.iter().flat_map(|(_, t)| t.iter().copied()).collect();
            all.sort_unstable();
            assert_eq!(all, (1..17).collect::<Vec<_>>(), "lost {lost}");
        }
    }

    fn permute(p: &mut Vec<usize>, k: usize, f: &mut dyn FnMut(&[usize])) {
        if k == p.len() {
            f(p);
            return;
        }
        for i in k..p.len() {
            p.swap(k, i);
            permute(p, k + 1, f);
            p.swap(k, i);
        }
    }

    #[test]
    fn asymmetric_improvement_is_judged_on_the_true_costs() {
        // Costs that differ by direction: the improved tour must be cheaper under them.
        let c = Matrix::from_fn(9, |a, b| {
            if a == b {
                0.0
            } else {
                ((a * 7 + b * 3) % 11) as f64 + if a < b { 0.0 } else { 4.0 }
            }
        });
        let cost = |a: usize, b: usize| c.get(a, b);
        let mut t: Vec<usize> = (1..9).collect();
        let before = tour_cost(0, &t, &cost);
        tours::improve_route(&c, 0, &mut t, 1000);
        assert!(tour_cost(0, &t, &cost) < before);
        let mut s = t.clone();
        s.sort_unstable();
        assert_eq!(s, (1..9).collect::<Vec<_>>());
    }

    #[test]
    fn improvement_never_lengthens_a_tour() {
        let pts: Vec<[f64; 2]> = (0..9)
            .map(|i| [((i * 37) % 11) as f64 * 10.0, ((i * 53) % 7) as f64 * 10.0])
            .collect();
        let c = euclid(&pts);
        let cost = |a: usize, b: usize| c.get(a, b);
        let mut t: Vec<usize> = (1..9).collect();
        let before = tour_cost(0, &t, &cost);
        tours::improve_route(&c, 0, &mut t, 100);
        let after = tour_cost(0, &t, &cost);
        assert!(after <= before);
        // Brute force over all permutations of 8 stops is 40320: the local optimum must be
        // within a few per cent of the optimum on this small instance.
        let mut best = f64::INFINITY;
        let mut perm: Vec<usize> = (1..9).collect();
        permute(&mut perm, 0, &mut |p| {
            best = best.min(tour_cost(0, p, &cost))
        });
        assert!(after <= best * 1.1, "{after} vs optimum {best}");
        let mut s = t.clone();
        s.sort_unstable();
        assert_eq!(s, (1..9).collect::<Vec<_>>());
    }
}
