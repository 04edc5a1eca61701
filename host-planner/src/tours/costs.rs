//! The solver's working copy of a matrix: finite costs and K-nearest neighbour lists.

use super::Matrix;

/// Finite working costs (forbidden legs become a large penalty) and neighbour lists.
#[derive(Debug, Clone)]
pub(crate) struct Costs {
    pub n: usize,
    c: Vec<f64>,
    pub symmetric: bool,
    /// `neigh[i]`: up to K other nodes sorted by `min(c(i, j), c(j, i))`, nearest first.
    pub neigh: Vec<Vec<usize>>,
    /// Improvement threshold: deltas above `-eps` count as no improvement.
    pub eps: f64,
}

impl Costs {
    /// Builds the working costs with `k` neighbours per node.
    pub fn new(m: &Matrix, k: usize) -> Self {
        let n = m.len();
        let k = k.min(n.saturating_sub(1));
        Self::build(m, |c| {
            (0..n)
                .map(|i| {
                    let key = |j: usize| c[i * n + j].min(c[j * n + i]);
                    let cmp = |a: &usize, b: &usize| key(*a).total_cmp(&key(*b)).then(a.cmp(b));
                    let mut o: Vec<usize> = (0..n).filter(|&j| j != i).collect();
                    if k < o.len() {
                        o.select_nth_unstable_by(k, cmp);
                        o.truncate(k);
                    }
                    o.sort_by(cmp);
                    o
                })
                .collect()
        })
    }

    /// Builds the working costs with neighbour lists given by the caller (each sorted nearest
    /// first, without the node itself), e.g. derived from a larger problem's lists.
    pub fn with_neighbours(m: &Matrix, neigh: Vec<Vec<usize>>) -> Self {
        Self::build(m, |_| neigh)
    }

    fn build(m: &Matrix, neigh: impl FnOnce(&[f64]) -> Vec<Vec<usize>>) -> Self {
        let n = m.len();
        let finite_max = m
            .as_slice()
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let penalty = (finite_max + 1.0) * (n as f64 + 1.0) * 1e3;
        let c: Vec<f64> = m
            .as_slice()
            .iter()
            .map(|&v| if v.is_finite() { v } else { penalty })
            .collect();
        let symmetric = m.is_symmetric();
        let (mut sum, mut count) = (0.0, 0usize);
        for &v in &c {
            if v > 0.0 && v < penalty {
                sum += v;
                count += 1;
            }
        }
        let mean = if count == 0 { 1.0 } else { sum / count as f64 };
        let neigh = neigh(&c);
        Self {
            n,
            c,
            symmetric,
            neigh,
            eps: 1e-9 * mean,
        }
    }

    /// Working cost from `i` to `j`.
    #[inline]
    pub fn d(&self, i: usize, j: usize) -> f64 {
        self.c[i * self.n + j]
    }

    /// Working cost of a closed tour.
    pub fn tour_cost(&self, t: &[usize]) -> f64 {
        let n = t.len();
        (0..n).map(|k| self.d(t[k], t[(k + 1) % n])).sum()
    }
}
