//! The loop's maps kept by the kind of their rows, and the symmetric
//! matrices of the second-moment recursion kept flat.
//!
//! Every map `M` of [`LoopModel`](super::exact::LoopModel) shifts the
//! state's three histories by one sample and computes three new entries:
//! all its rows but three copy one entry. The congruence `M Q Mᵀ` of a
//! symmetric Q then costs `n (nnz_dense + n)`, not the `2 n³` of two dense
//! products: the copied rows only re-index Q, and the dense rows need
//! `W = M_dense Q` once.

use nalgebra::DMatrix;

/// What one row of a map computes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Row {
    /// The entry of this index, unchanged.
    Copy(usize),
    /// The functional of this index among the dense rows.
    Dense(usize),
    /// Zero.
    Zero,
}

/// A square matrix as copied entries and a few sparse functionals.
#[derive(Clone, Debug)]
pub(super) struct ShiftMap {
    rows: Vec<Row>,
    /// The nonzero entries `(column, value)` of each dense row.
    dense: Vec<Vec<(usize, f64)>>,
}

impl ShiftMap {
    /// The map of the square matrix `m`.
    pub(super) fn new(m: &DMatrix<f64>) -> Self {
        assert!(m.is_square(), "a map of the state to itself");
        let mut dense = Vec::new();
        let rows = m
            .row_iter()
            .map(|r| {
                let entries: Vec<(usize, f64)> = r
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(c, v)| (c, *v))
                    .collect();
                match entries[..] {
                    [] => Row::Zero,
                    [(c, 1.0)] => Row::Copy(c),
                    _ => {
                        dense.push(entries);
                        Row::Dense(dense.len() - 1)
                    }
                }
            })
            .collect();
        ShiftMap { rows, dense }
    }

    /// The state's dimension n.
    pub(super) fn dim(&self) -> usize {
        self.rows.len()
    }

    /// The number of rows that are not copies or zero.
    pub(super) fn dense_rows(&self) -> usize {
        self.dense.len()
    }

    /// `out = M x`.
    pub(super) fn apply(&self, x: &[f64], out: &mut [f64]) {
        for (o, row) in out.iter_mut().zip(&self.rows) {
            *o = match *row {
                Row::Copy(c) => x[c],
                Row::Dense(k) => self.dense[k].iter().map(|&(c, v)| v * x[c]).sum(),
                Row::Zero => 0.0,
            };
        }
    }

    /// `out = M Q Mᵀ` for the symmetric n x n matrix `q` (column-major),
    /// with the scratch `w` of `n` values per dense row.
    pub(super) fn congruence(&self, q: &[f64], w: &mut [f64], out: &mut [f64]) {
        let n = self.dim();
        // W_k = m_k Q, each the sum of Q's columns (Q = Qᵀ) the row names.
        for (k, entries) in self.dense.iter().enumerate() {
            let wk = &mut w[k * n..(k + 1) * n];
            wk.fill(0.0);
            for &(j, v) in entries {
                axpy(v, &q[j * n..(j + 1) * n], wk);
            }
        }
        let w = &w[..self.dense.len() * n];
        // Column c of M Q Mᵀ is M applied to Q m_cᵀ: Q's column for a
        // copied row, W_lᵀ for a dense row l. Only the upper triangle is
        // computed and mirrored: a result symmetric to the last bit keeps
        // rounding out of the antisymmetric part, which this formula
        // (written for Q = Qᵀ) would not keep small.
        for c in 0..n {
            let source = match self.rows[c] {
                Row::Copy(s) => &q[s * n..(s + 1) * n],
                Row::Dense(l) => &w[l * n..(l + 1) * n],
                Row::Zero => {
                    for r in 0..=c {
                        out[c * n + r] = 0.0;
                        out[r * n + c] = 0.0;
                    }
                    continue;
                }
            };
            for (r, row) in self.rows[..=c].iter().enumerate() {
                let v = match *row {
                    Row::Copy(k) => source[k],
                    Row::Dense(k) => match self.rows[c] {
                        // m_k Q e_s = W_k[s]: one lookup, not a sum.
                        Row::Copy(s) => w[k * n + s],
                        _ => self.dense[k].iter().map(|&(j, v)| v * source[j]).sum(),
                    },
                    Row::Zero => 0.0,
                };
                out[c * n + r] = v;
                out[r * n + c] = v;
            }
        }
    }
}

/// `y += a x`.
pub(super) fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    y.iter_mut().zip(x).for_each(|(y, x)| *y += a * x);
}

/// The values a packed symmetric n x n matrix takes.
pub(super) fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Packs the upper triangle of the symmetric n x n `full` (column-major),
/// column by column, the entries off the diagonal times √2: the Euclidean
/// inner product of two packed matrices is then their Frobenius inner
/// product, so the operator keeps its spectrum on half as many values.
pub(super) fn pack(n: usize, full: &[f64], packed: &mut [f64]) {
    let mut k = 0;
    for c in 0..n {
        for r in 0..c {
            packed[k] = full[c * n + r] * std::f64::consts::SQRT_2;
            k += 1;
        }
        packed[k] = full[c * n + c];
        k += 1;
    }
}

/// The symmetric matrix of [`pack`]'s values, into `full`.
pub(super) fn unpack(n: usize, packed: &[f64], full: &mut [f64]) {
    let mut k = 0;
    for c in 0..n {
        for r in 0..c {
            let v = packed[k] / std::f64::consts::SQRT_2;
            full[c * n + r] = v;
            full[r * n + c] = v;
            k += 1;
        }
        full[c * n + c] = packed[k];
        k += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map with copied, dense, scaled single-entry and zero rows.
    fn mixed_map() -> DMatrix<f64> {
        DMatrix::from_row_slice(
            5,
            5,
            &[
                0.5, 0.0, -1.0, 0.0, 2.0, // dense
                1.0, 0.0, 0.0, 0.0, 0.0, // copy of 0
                0.0, 0.0, 0.0, 0.0, 0.0, // zero
                0.0, 0.0, 3.0, 0.0, 0.0, // one scaled entry: dense
                0.0, 0.0, 0.0, 1.0, 0.0, // copy of 3
            ],
        )
    }

    fn symmetric(n: usize) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |r, c| ((3 * r + 7 * c) % 11) as f64 - 4.5);
        &a * a.transpose()
    }

    #[test]
    fn the_rows_are_classified() {
        let map = ShiftMap::new(&mixed_map());
        assert_eq!(map.dense_rows(), 2);
        assert_eq!(
            map.rows,
            [
                Row::Dense(0),
                Row::Copy(0),
                Row::Zero,
                Row::Dense(1),
                Row::Copy(3)
            ]
        );
    }

    #[test]
    fn products_are_those_of_the_dense_matrix() {
        let m = mixed_map();
        let map = ShiftMap::new(&m);
        let q = symmetric(5);
        let x: Vec<f64> = (0..5).map(|i| i as f64 - 1.5).collect();
        let mut mx = vec![0.0; 5];
        map.apply(&x, &mut mx);
        let expected = &m * nalgebra::DVector::from_column_slice(&x);
        assert_eq!(mx, expected.as_slice());
        let mut w = vec![0.0; 5 * map.dense_rows()];
        let mut out = vec![f64::NAN; 25];
        map.congruence(q.as_slice(), &mut w, &mut out);
        let expected = &m * &q * m.transpose();
        for (got, want) in out.iter().zip(expected.iter()) {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{got} {want}"
            );
        }
        let transposed = DMatrix::from_column_slice(5, 5, &out).transpose();
        assert_eq!(transposed.as_slice(), &out[..], "symmetric to the last bit");
    }

    #[test]
    fn packing_keeps_the_frobenius_product() {
        let (a, b) = (symmetric(4), symmetric(4) * 0.5 + DMatrix::identity(4, 4));
        let (mut pa, mut pb) = (vec![0.0; packed_len(4)], vec![0.0; packed_len(4)]);
        pack(4, a.as_slice(), &mut pa);
        pack(4, b.as_slice(), &mut pb);
        let packed: f64 = pa.iter().zip(&pb).map(|(x, y)| x * y).sum();
        assert!((packed - a.dot(&b)).abs() < 1e-9 * a.dot(&b).abs());
        let mut back = vec![0.0; 16];
        unpack(4, &pa, &mut back);
        for (got, want) in back.iter().zip(a.iter()) {
            assert!((got - want).abs() < 1e-12 * want.abs().max(1.0));
        }
    }
}
