//! Dense cost matrix: the only input the tour solvers need.

/// A dense `n × n` cost matrix, row-major, possibly asymmetric.
///
/// `get(i, j)` is the cost of travelling from `i` to `j`. `f64::INFINITY` marks a forbidden
/// leg; solvers avoid such legs when they can and report an infinite cost when they cannot.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    n: usize,
    data: Vec<f64>,
}

/// Why a matrix could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatrixError {
    /// The data does not hold `n * n` values.
    #[error("matrix data has {len} values, expected {n}×{n} = {}", n * n)]
    WrongLength {
        /// Side length asked for.
        n: usize,
        /// Number of values given.
        len: usize,
    },
    /// A row of a nested matrix has the wrong length.
    #[error("matrix row {row} has {len} values, expected {n}")]
    RaggedRow {
        /// Row index (0-based).
        row: usize,
        /// Its length.
        len: usize,
        /// Expected length.
        n: usize,
    },
    /// A value is NaN or negative.
    #[error("matrix entry ({i}, {j}) = {value} is not a non-negative number")]
    BadValue {
        /// Row.
        i: usize,
        /// Column.
        j: usize,
        /// The value.
        value: f64,
    },
}

impl Matrix {
    /// Builds a matrix from row-major data of length `n * n`. Entries must be `≥ 0` or `+∞`.
    pub fn from_row_major(n: usize, data: Vec<f64>) -> Result<Self, MatrixError> {
        if data.len() != n * n {
            return Err(MatrixError::WrongLength { n, len: data.len() });
        }
        for (k, &value) in data.iter().enumerate() {
            if value.is_nan() || value < 0.0 {
                return Err(MatrixError::BadValue {
                    i: k / n.max(1),
                    j: k % n.max(1),
                    value,
                });
            }
        }
        Ok(Self { n, data })
    }

    /// Builds a matrix from nested rows.
    pub fn from_rows(rows: &[Vec<f64>]) -> Result<Self, MatrixError> {
        let n = rows.len();
        let mut data = Vec::with_capacity(n * n);
        for (row, r) in rows.iter().enumerate() {
            if r.len() != n {
                return Err(MatrixError::RaggedRow {
                    row,
                    len: r.len(),
                    n,
                });
            }
            data.extend_from_slice(r);
        }
        Self::from_row_major(n, data)
    }

    /// Builds a matrix by calling `f(i, j)` for every pair (the diagonal is set to 0).
    pub fn from_fn(n: usize, mut f: impl FnMut(usize, usize) -> f64) -> Self {
        let mut data = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    data[i * n + j] = f(i, j);
                }
            }
        }
        Self { n, data }
    }

    /// Unrounded Euclidean distances between points.
    pub fn euclidean(points: &[[f64; 2]]) -> Self {
        Self::from_fn(points.len(), |i, j| {
            let (a, b) = (points[i], points[j]);
            (a[0] - b[0]).hypot(a[1] - b[1])
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for the empty matrix.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Cost from `i` to `j`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.n + j]
    }

    /// Row-major values.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// True when `get(i, j) == get(j, i)` for every pair (within a relative `1e-12`).
    pub fn is_symmetric(&self) -> bool {
        (0..self.n).all(|i| {
            (i + 1..self.n).all(|j| {
                let (a, b) = (self.get(i, j), self.get(j, i));
                a == b
                    || (a.is_finite()
                        && b.is_finite()
                        && (a - b).abs() <= 1e-12 * a.abs().max(b.abs()))
            })
        })
    }

    /// The sub-matrix over `nodes` (in that order).
    pub fn sub(&self, nodes: &[usize]) -> Self {
        Self::from_fn(nodes.len(), |i, j| self.get(nodes[i], nodes[j]))
    }

    /// Cost of the closed tour visiting `order` and returning to its first node.
    pub fn closed_cost(&self, order: &[usize]) -> f64 {
        match order {
            [] | [_] => 0.0,
            _ => self.path_cost(order) + self.get(order[order.len() - 1], order[0]),
        }
    }

    /// Cost of the open path visiting `order`.
    pub fn path_cost(&self, order: &[usize]) -> f64 {
        order.windows(2).map(|w| self.get(w[0], w[1])).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_input() {
        assert!(matches!(
            Matrix::from_row_major(2, vec![0.0; 3]),
            Err(MatrixError::WrongLength { .. })
        ));
        assert!(matches!(
            Matrix::from_row_major(2, vec![0.0, f64::NAN, 1.0, 0.0]),
            Err(MatrixError::BadValue { i: 0, j: 1, .. })
        ));
        assert!(Matrix::from_rows(&[vec![0.0, 1.0], vec![0.0]]).is_err());
    }

    #[test]
    fn costs_and_symmetry() {
        let m = Matrix::euclidean(&[[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]);
        assert!(m.is_symmetric());
        assert_eq!(m.closed_cost(&[0, 1, 2]), 12.0);
        assert_eq!(m.path_cost(&[0, 1, 2]), 7.0);
        let a = Matrix::from_rows(&[vec![0.0, 1.0], vec![2.0, 0.0]]).unwrap();
        assert!(!a.is_symmetric());
    }
}
