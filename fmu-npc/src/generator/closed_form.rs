//! The paper's closed form of the control prediction generator, eq. (21):
//!
//! ```text
//! U(t|t) = P(z^-1) r(t+d+N) - Q(z^-1) y(t-f) - S(z^-1) u(t-1|t-1)
//! ```
//!
//! with `U(t|t) = [u(t|t), ..., u(t+N|t)]^T` and, from eq. (20),
//!
//! ```text
//! P = (L+M)^-1 [z^-N, ..., z^-1, 1]^T D,  Q = (L+M)^-1 (D F),  S = (L+M)^-1 (Γ + H).
//! ```
//!
//! The products with D follow the errata's reading of the shift operations
//! (5) and (6): inside a packet z^-1 takes u(t+i|t) to u(t+i-1|t) and ŷ, e
//! likewise; before the packet it takes u(t|t) to u(t-1|t-1), and a past
//! error is `e(t+d-q | t-q) = r(t+d-q) - ŷ(t+d-q | t-q)` with the prediction
//! made at time t-q from y up to t-q-f. Everything is linear in the three
//! signals r, y and u(.|.), which is what makes eq. (21) exact.

use super::design::Design;
use crate::poly::{Poly, diophantine};
use nalgebra::DMatrix;

/// The coefficients P_i, Q_i, S_i of eq. (21), `i = 0..=N`.
#[derive(Clone, Debug)]
pub struct ClosedForm {
    rows: usize,
    p_len: usize,
    q_len: usize,
    s_len: usize,
    /// Row-major `rows x (p_len + q_len + s_len)`: `[P_i | Q_i | S_i]`,
    /// `coeffs[.., k]` multiplying z^-k.
    coeffs: Vec<f64>,
    /// The same coefficients reversed and signed for a time-ordered window
    /// (see [`ClosedForm::window_len`]), stored by blocks of `BLOCK` rows and
    /// then by column: `kernel[(b * cols + k) * BLOCK + i]` is row `b*BLOCK+i`,
    /// window entry `k`. Rows beyond N are zero.
    kernel: Vec<f64>,
}

/// Rows evaluated together. Eq. (21) is evaluated column by column, each
/// window value scaling one column of a block: the block's sums stay in
/// registers and no horizontal additions are needed.
const BLOCK: usize = 16;

impl ClosedForm {
    pub fn new(design: &Design) -> Self {
        let horizon = design.horizon();
        let rows = horizon + 1;
        let d = design.plant_delay();
        let f = design.feedback_delay();
        let (a, b, c, dd) = (design.a(), design.b(), design.c(), design.d());
        let n = a.degree().max(1);
        let nd = dd.degree();
        let nc = c.degree();
        let m = b.degree();

        // Row i of eq. (9): ŷ(t+d+i|t) = F_i y(t-f) + g_i u(t+i), g_i = E_i B,
        // from the Diophantine equation with j = d + i + f.
        let (g, fpoly): (Vec<Poly>, Vec<Poly>) = (0..rows)
            .map(|i| {
                let (e, fj) = diophantine(a, d + i + f);
                (&e * b, fj)
            })
            .unzip();

        let p_len = horizon + nd + 1;
        let q_len = n + nd;
        let s_len = (nc).max(d + f + m - 1 + nd).max(1);

        // L + M of eq. (20): L from C (eq. 17), M = T_D M1 (eq. 19) with M1
        // the within-packet part of the predictions (eq. 10).
        let m1 = |i: usize, k: usize| if k <= i { g[i].coeff(i - k) } else { 0.0 };
        let mut lm = DMatrix::<f64>::zeros(rows, rows);
        for i in 0..rows {
            for k in 0..=i {
                let mut v = c.coeff(i - k);
                for l in 0..=(i - k).min(nd) {
                    v += dd.coeff(l) * m1(i - l, k);
                }
                lm[(i, k)] = v;
            }
        }

        // Right-hand sides: [R | D F | H + Γ], so that
        // (L+M) U = R r - (D F) y - (H + Γ) u.
        let cols = p_len + q_len + s_len;
        let mut rhs = DMatrix::<f64>::zeros(rows, cols);
        for i in 0..rows {
            for l in 0..=nd {
                let dl = dd.coeff(l);
                // r part: d_l r(t+d+i-l) is the coefficient of z^-(N-i+l).
                rhs[(i, horizon - i + l)] += dl;
                if l <= i {
                    // Within the packet: d_l ŷ(t+d+i-l | t).
                    for (k, fk) in fpoly[i - l].coeffs().iter().enumerate() {
                        rhs[(i, p_len + k)] += dl * fk;
                    }
                    let gi = &g[i - l];
                    for j in 0..s_len {
                        rhs[(i, p_len + q_len + j)] += dl * gi.coeff(i - l + 1 + j);
                    }
                } else {
                    // Past error: d_l ŷ(t+d-q | t-q), q = l - i, all of it known.
                    let q = l - i;
                    for (k, fk) in fpoly[0].coeffs().iter().enumerate() {
                        rhs[(i, p_len + k + q)] += dl * fk;
                    }
                    for j in (q - 1)..s_len {
                        rhs[(i, p_len + q_len + j)] += dl * g[0].coeff(j + 1 - q);
                    }
                }
            }
            // H of eq. (17): c_l u(t+i-l) with l > i is a past control.
            for j in 0..s_len {
                rhs[(i, p_len + q_len + j)] += c.coeff(i + 1 + j);
            }
        }

        // L + M is lower triangular with the nonzero diagonal c0 + d0 b0 / a0.
        let sol = lm
            .solve_lower_triangular(&rhs)
            .expect("Design::new checked that the diagonal of L + M is nonzero");

        let mut coeffs = vec![0.0; rows * cols];
        for i in 0..rows {
            for k in 0..cols {
                coeffs[i * cols + k] = sol[(i, k)];
            }
        }
        let blocks = rows.div_ceil(BLOCK);
        let mut kernel = vec![0.0; blocks * cols * BLOCK];
        for i in 0..rows {
            let row = &coeffs[i * cols..(i + 1) * cols];
            let signed_reversed = (0..p_len)
                .map(|k| row[p_len - 1 - k])
                .chain((0..q_len).map(|k| -row[p_len + q_len - 1 - k]))
                .chain((0..s_len).map(|k| -row[cols - 1 - k]));
            let (b, r) = (i / BLOCK, i % BLOCK);
            for (k, c) in signed_reversed.enumerate() {
                kernel[(b * cols + k) * BLOCK + r] = c;
            }
        }
        ClosedForm {
            rows,
            p_len,
            q_len,
            s_len,
            coeffs,
            kernel,
        }
    }

    /// N + 1, the number of controls in a packet.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Coefficients of `P_i(z^-1)` (index k multiplies z^-k).
    pub fn p(&self, i: usize) -> &[f64] {
        let s = i * self.cols();
        &self.coeffs[s..s + self.p_len]
    }

    /// Coefficients of `Q_i(z^-1)`.
    pub fn q(&self, i: usize) -> &[f64] {
        let s = i * self.cols() + self.p_len;
        &self.coeffs[s..s + self.q_len]
    }

    /// Coefficients of `S_i(z^-1)`.
    pub fn s(&self, i: usize) -> &[f64] {
        let s = i * self.cols() + self.p_len + self.q_len;
        &self.coeffs[s..s + self.s_len]
    }

    fn cols(&self) -> usize {
        self.p_len + self.q_len + self.s_len
    }

    /// The lengths `(lp, lq, ls)` of the three parts of the input window of
    /// [`ClosedForm::apply`], oldest sample first:
    /// `r(t+d+N-lp+1) .. r(t+d+N)`, then `y(t-f-lq+1) .. y(t-f)`, then
    /// `u(t-ls|t-ls) .. u(t-1|t-1)`.
    pub fn window_len(&self) -> (usize, usize, usize) {
        (self.p_len, self.q_len, self.s_len)
    }

    /// The window length [`ClosedForm::apply`] reads.
    pub fn padded_window_len(&self) -> usize {
        self.cols()
    }

    /// Eq. (21): writes `u(t+i|t)` to `out[i]` for `i = 0..=N`.
    ///
    /// `window` is laid out as described in [`ClosedForm::window_len`].
    pub fn apply(&self, window: &[f64], out: &mut [f64]) {
        let cols = self.cols();
        let window = &window[..cols];
        for (b, block) in self.kernel.chunks_exact(cols * BLOCK).enumerate() {
            let mut acc = [0.0; BLOCK];
            for (column, &w) in block.chunks_exact(BLOCK).zip(window) {
                for i in 0..BLOCK {
                    acc[i] += column[i] * w;
                }
            }
            let first = b * BLOCK;
            let n = (self.rows - first).min(BLOCK);
            out[first..first + n].copy_from_slice(&acc[..n]);
        }
    }
}
