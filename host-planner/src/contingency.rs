//! Contingencies (SPEC "Losses and changes"): for the loss of any one vehicle, the re-allocation
//! of its targets to the others, precomputed so the fleet can switch without a planner.
//!
//! The plan covers the worst case, a loss at launch: every target of the lost vehicle is still to
//! be visited. Each survivor keeps its own tour; the lost vehicle's targets are inserted one by
//! one (in the lost tour's order) at the cheapest position of the survivor tour whose resulting
//! time is smallest (min-max greedy, ties to the lower vehicle index), and each changed tour is
//! then improved by 2-opt and Or-opt moves that never make it longer. The new tours are timed and
//! deconflicted like the plan itself (in `plan.rs`).
//!
//! Tours here are sequences of stop indices of the travel-time matrix, without the depot; the
//! cost of a tour is `c(depot, t₀) + Σ c(tᵢ, tᵢ₊₁) + c(t_last, depot)`.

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
fn best_insertion<C: Fn(usize, usize) -> f64>(
    depot: usize,
    tour: &[usize],
    x: usize,
    c: &C,
) -> (usize, f64) {
    let n = tour.len();
    let mut best = (0, f64::INFINITY);
    for pos in 0..=n {
        let prev = if pos == 0 { depot } else { tour[pos - 1] };
        let next = if pos == n { depot } else { tour[pos] };
        let delta = c(prev, x) + c(x, next) - if n == 0 { 0.0 } else { c(prev, next) };
        let delta = if n == 0 {
            c(depot, x) + c(x, depot)
        } else {
            delta
        };
        if delta < best.1 {
            best = (pos, delta);
        }
    }
    best
}

/// Improves a tour by 2-opt (segment reversal; the reversed segment's cost is taken from
/// prefix sums in both directions, so it is exact for asymmetric costs) and Or-opt (moving runs
/// of 1–3 stops), first improvement, until no move helps or `max_rounds` improvements are made.
pub fn improve<C: Fn(usize, usize) -> f64>(
    depot: usize,
    tour: &mut Vec<usize>,
    c: &C,
    max_rounds: usize,
) {
    for _ in 0..max_rounds {
        if !two_opt_move(depot, tour, c) && !or_opt_move(depot, tour, c) {
            break;
        }
    }
}

/// Applies the first improving 2-opt move; `false` if there is none.
fn two_opt_move<C: Fn(usize, usize) -> f64>(depot: usize, tour: &mut [usize], c: &C) -> bool {
    let n = tour.len();
    if n < 2 {
        return false;
    }
    // full[k]: depot, tour..., depot.
    let full: Vec<usize> = std::iter::once(depot)
        .chain(tour.iter().copied())
        .chain(std::iter::once(depot))
        .collect();
    // fwd[k] = Σ_{i<k} c(full[i], full[i+1]); rev[k] = Σ_{i<k} c(full[i+1], full[i]).
    let mut fwd = vec![0.0; full.len()];
    let mut rev = vec![0.0; full.len()];
    for k in 1..full.len() {
        fwd[k] = fwd[k - 1] + c(full[k - 1], full[k]);
        rev[k] = rev[k - 1] + c(full[k], full[k - 1]);
    }
    // Reverse full[i..=j] (1 ≤ i < j ≤ n).
    for i in 1..n {
        for j in i + 1..=n {
            let old = c(full[i - 1], full[i]) + (fwd[j] - fwd[i]) + c(full[j], full[j + 1]);
            let new = c(full[i - 1], full[j]) + (rev[j] - rev[i]) + c(full[i], full[j + 1]);
            if new < old - 1e-9 {
                tour[i - 1..j].reverse();
                return true;
            }
        }
    }
    false
}

/// Applies the first improving Or-opt move (a run of 1–3 stops moved elsewhere, same
/// orientation); `false` if there is none.
fn or_opt_move<C: Fn(usize, usize) -> f64>(depot: usize, tour: &mut Vec<usize>, c: &C) -> bool {
    let n = tour.len();
    let at = |k: isize, t: &[usize]| -> usize {
        if k < 0 || k as usize >= t.len() {
            depot
        } else {
            t[k as usize]
        }
    };
    for len in 1..=3.min(n) {
        for i in 0..=n - len {
            let (s0, s1) = (tour[i], tour[i + len - 1]);
            let p = at(i as isize - 1, tour);
            let q = at((i + len) as isize, tour);
            let gain = c(p, s0) + c(s1, q) - c(p, q);
            // Insert between tour[j-1] and tour[j] for j outside [i, i+len].
            for j in 0..=n {
                if j >= i && j <= i + len {
                    continue;
                }
                let a = at(j as isize - 1, tour);
                let b = at(j as isize, tour);
                let cost = c(a, s0) + c(s1, b) - c(a, b);
                if cost < gain - 1e-9 {
                    let seg: Vec<usize> = tour.drain(i..i + len).collect();
                    let pos = if j > i { j - len } else { j };
                    for (k, x) in seg.into_iter().enumerate() {
                        tour.insert(pos + k, x);
                    }
                    return true;
                }
            }
        }
    }
    false
}

/// The survivors' tours after the loss of vehicle `lost`: `(vehicle index, tour)` for every
/// other vehicle, in index order.
pub fn reallocate<C: Fn(usize, usize) -> f64>(
    depot: usize,
    tours: &[Vec<usize>],
    lost: usize,
    c: &C,
    max_rounds: usize,
) -> Vec<(usize, Vec<usize>)> {
    let mut out: Vec<(usize, Vec<usize>)> = tours
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != lost)
        .map(|(k, t)| (k, t.clone()))
        .collect();
    if out.is_empty() {
        return out;
    }
    let mut costs: Vec<f64> = out.iter().map(|(_, t)| tour_cost(depot, t, c)).collect();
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
            improve(depot, t, c, max_rounds);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn euclid(pts: &[[f64; 2]]) -> impl Fn(usize, usize) -> f64 + '_ {
        move |a, b| (pts[a][0] - pts[b][0]).hypot(pts[a][1] - pts[b][1])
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
    fn asymmetric_two_opt_delta_is_exact() {
        // Costs that differ by direction: moves must be judged on the true reversed cost.
        let c = |a: usize, b: usize| ((a * 7 + b * 3) % 11) as f64 + if a < b { 0.0 } else { 4.0 };
        let mut t: Vec<usize> = (1..8).collect();
        let mut costs = vec![tour_cost(0, &t, &c)];
        while two_opt_move(0, &mut t, &c) || or_opt_move(0, &mut t, &c) {
            costs.push(tour_cost(0, &t, &c));
        }
        assert!(costs.windows(2).all(|w| w[1] < w[0]), "{costs:?}");
    }

    #[test]
    fn improvement_never_lengthens_a_tour() {
        let pts: Vec<[f64; 2]> = (0..9)
            .map(|i| [((i * 37) % 11) as f64 * 10.0, ((i * 53) % 7) as f64 * 10.0])
            .collect();
        let c = euclid(&pts);
        let mut t: Vec<usize> = (1..9).collect();
        let before = tour_cost(0, &t, &c);
        improve(0, &mut t, &c, 100);
        let after = tour_cost(0, &t, &c);
        assert!(after <= before);
        // Brute force over all permutations of 8 stops is 40320: the local optimum must be
        // within a few per cent of the optimum on this small instance.
        let mut best = f64::INFINITY;
        let mut perm: Vec<usize> = (1..9).collect();
        permute(&mut perm, 0, &mut |p| best = best.min(tour_cost(0, p, &c)));
        assert!(after <= best * 1.1, "{after} vs optimum {best}");
        let mut s = t.clone();
        s.sort_unstable();
        assert_eq!(s, (1..9).collect::<Vec<_>>());
    }
}
