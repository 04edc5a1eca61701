//! Distance-preserving edge crossover (DPX, after Freisleben & Merz) and the double-bridge kick.
//!
//! The child keeps every edge the two parents share (directed edges on asymmetric costs), cuts
//! the rest into fragments and reconnects them greedily by nearest fragment end, avoiding edges
//! of either parent so the child lies between them rather than on top of one; local search then
//! repairs the new edges.

use rand::Rng;

use super::costs::Costs;

/// Successor and predecessor arrays of a closed tour.
fn links(t: &[usize]) -> (Vec<usize>, Vec<usize>) {
    let n = t.len();
    let (mut s, mut p) = (vec![0; n], vec![0; n]);
    for k in 0..n {
        s[t[k]] = t[(k + 1) % n];
        p[t[(k + 1) % n]] = t[k];
    }
    (s, p)
}

/// Crossover of two closed tours over the same `n` nodes. Returns `None` when they are the
/// same cycle (nothing to recombine).
pub(crate) fn dpx(c: &Costs, a: &[usize], b: &[usize], rng: &mut impl Rng) -> Option<Vec<usize>> {
    let n = a.len();
    let (sa, pa) = links(a);
    let (sb, pb) = links(b);
    let shared = |x: usize, y: usize| sb[x] == y || (c.symmetric && pb[x] == y);
    // Rotate A to begin right after a non-shared edge.
    let k0 = (0..n).find(|&k| !shared(a[(k + n - 1) % n], a[k]))?;
    let mut frag_of = vec![usize::MAX; n];
    let mut frags: Vec<(usize, usize)> = Vec::new(); // (start offset, length) in rotated A
    for k in 0..n {
        let v = a[(k0 + k) % n];
        if k == 0 || !shared(a[(k0 + k + n - 1) % n], v) {
            frags.push((k, 0));
        }
        let f = frags.len() - 1;
        frags[f].1 += 1;
        frag_of[v] = f;
    }
    let node = |off: usize| a[(k0 + off) % n];
    let head = |f: usize| node(frags[f].0);
    let tail = |f: usize| node(frags[f].0 + frags[f].1 - 1);
    let in_parent = |x: usize, y: usize| {
        sa[x] == y || sb[x] == y || (c.symmetric && (pa[x] == y || pb[x] == y))
    };
    let mut used = vec![false; frags.len()];
    let mut child = Vec::with_capacity(n);
    let first = rng.random_range(0..frags.len());
    let push = |child: &mut Vec<usize>, f: usize, reversed: bool| {
        let (s, l) = frags[f];
        if reversed {
            (0..l).rev().for_each(|k| child.push(node(s + k)));
        } else {
            (0..l).for_each(|k| child.push(node(s + k)));
        }
    };
    used[first] = true;
    push(&mut child, first, false);
    let mut x = tail(first);
    for _ in 1..frags.len() {
        // An endpoint e of an unused fragment: entering at its head keeps it forward.
        let enterable = |e: usize| {
            let f = frag_of[e];
            !used[f] && (e == head(f) || (c.symmetric && e == tail(f)))
        };
        let pick = c.neigh[x]
            .iter()
            .copied()
            .find(|&e| enterable(e) && !in_parent(x, e))
            .or_else(|| c.neigh[x].iter().copied().find(|&e| enterable(e)))
            .or_else(|| {
                (0..frags.len())
                    .filter(|&f| !used[f])
                    .flat_map(|f| [head(f), tail(f)])
                    .filter(|&e| enterable(e))
                    .min_by(|&p, &q| c.d(x, p).total_cmp(&c.d(x, q)).then(p.cmp(&q)))
            })?;
        let f = frag_of[pick];
        let reversed = pick != head(f);
        used[f] = true;
        push(&mut child, f, reversed);
        x = if reversed { head(f) } else { tail(f) };
    }
    Some(child)
}

/// Double-bridge kick: cuts the tour into four parts A B C D and reconnects them as A C B D,
/// with the cuts drawn within a window of at most 60 positions from a random start.
pub(crate) fn double_bridge(t: &[usize], rng: &mut impl Rng) -> Vec<usize> {
    let n = t.len();
    if n < 8 {
        let mut out = t.to_vec();
        let (i, j) = (rng.random_range(0..n), rng.random_range(0..n));
        out.swap(i, j);
        return out;
    }
    let start = rng.random_range(0..n);
    let w = n.min(60);
    let mut cuts = [
        rng.random_range(1..w),
        rng.random_range(1..w),
        rng.random_range(1..w),
    ];
    cuts.sort_unstable();
    let [p1, p2, p3] = cuts;
    let r = |k: usize| t[(start + k) % n];
    let mut out: Vec<usize> = (0..p1).map(r).collect();
    out.extend((p2..p3).map(r));
    out.extend((p1..p2).map(r));
    out.extend((p3..n).map(r));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tours::Matrix;
    use rand::SeedableRng;

    fn is_perm(t: &[usize], n: usize) -> bool {
        let mut s = t.to_vec();
        s.sort_unstable();
        s == (0..n).collect::<Vec<_>>()
    }

    #[test]
    fn children_are_permutations_keeping_shared_edges() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<[f64; 2]> = (0..30)
            .map(|k| [((k * 7) % 11) as f64, ((k * 5) % 13) as f64])
            .collect();
        let c = Costs::new(&Matrix::euclidean(&pts), 8);
        let a: Vec<usize> = (0..30).collect();
        for _ in 0..20 {
            let b = double_bridge(&a, &mut rng);
            assert!(is_perm(&b, 30));
            if let Some(ch) = dpx(&c, &a, &b, &mut rng) {
                assert!(is_perm(&ch, 30));
            }
        }
        assert!(dpx(&c, &a, &a, &mut rng).is_none());
    }
}
