//! Polynomials in the backward shift operator z^-1 and the Diophantine
//! equation of the output predictor.
//!
//! A polynomial `X(z^-1) = x_0 + x_1 z^-1 + ... + x_n z^-n` is stored as its
//! coefficient vector `[x_0, ..., x_n]` with trailing zeros removed, so the
//! degree is the index of the last nonzero coefficient.

use std::ops::{Add, Mul, Sub};

/// A polynomial in z^-1 with real coefficients; `coeff(i)` multiplies z^-i.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Poly {
    coeffs: Vec<f64>,
}

impl Poly {
    /// The polynomial with the given coefficients (`coeffs[i]` multiplies z^-i).
    pub fn new(coeffs: &[f64]) -> Self {
        let len = coeffs.iter().rposition(|&c| c != 0.0).map_or(0, |i| i + 1);
        Poly {
            coeffs: coeffs[..len].to_vec(),
        }
    }

    /// The constant polynomial 1.
    pub fn one() -> Self {
        Poly { coeffs: vec![1.0] }
    }

    /// z^-k.
    pub fn shift(k: usize) -> Self {
        let mut coeffs = vec![0.0; k + 1];
        coeffs[k] = 1.0;
        Poly { coeffs }
    }

    /// The coefficients without trailing zeros; empty for the zero polynomial.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// The coefficient of z^-i (zero beyond the degree).
    pub fn coeff(&self, i: usize) -> f64 {
        self.coeffs.get(i).copied().unwrap_or(0.0)
    }

    /// The degree; the zero polynomial has degree 0 by convention.
    pub fn degree(&self) -> usize {
        self.coeffs.len().saturating_sub(1)
    }

    pub fn is_zero(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// Multiplies by z^-k.
    pub fn delayed(&self, k: usize) -> Self {
        if self.is_zero() {
            return Poly::default();
        }
        let mut coeffs = vec![0.0; k];
        coeffs.extend_from_slice(&self.coeffs);
        Poly { coeffs }
    }

    pub fn scaled(&self, s: f64) -> Self {
        let v: Vec<f64> = self.coeffs.iter().map(|c| c * s).collect();
        Poly::new(&v)
    }

    /// The first `len` coefficients, i.e. the polynomial modulo z^-len.
    pub fn truncated(&self, len: usize) -> Self {
        Poly::new(&self.coeffs[..len.min(self.coeffs.len())])
    }

    /// Evaluates the polynomial at z^-1 = `w`.
    pub fn eval(&self, w: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, &c| acc * w + c)
    }

    /// The first `len` coefficients of the power series 1 / self.
    ///
    /// # Panics
    /// If the constant coefficient is zero (the series does not exist).
    pub fn reciprocal_series(&self, len: usize) -> Vec<f64> {
        let a0 = self.coeff(0);
        assert!(a0 != 0.0, "1/A needs a nonzero constant coefficient");
        let mut s = vec![0.0; len];
        for k in 0..len {
            let mut acc = if k == 0 { 1.0 } else { 0.0 };
            for j in 1..=k.min(self.degree()) {
                acc -= self.coeff(j) * s[k - j];
            }
            s[k] = acc / a0;
        }
        s
    }
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, rhs: &Poly) -> Poly {
        let n = self.coeffs.len().max(rhs.coeffs.len());
        let v: Vec<f64> = (0..n).map(|i| self.coeff(i) + rhs.coeff(i)).collect();
        Poly::new(&v)
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, rhs: &Poly) -> Poly {
        let n = self.coeffs.len().max(rhs.coeffs.len());
        let v: Vec<f64> = (0..n).map(|i| self.coeff(i) - rhs.coeff(i)).collect();
        Poly::new(&v)
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, rhs: &Poly) -> Poly {
        if self.is_zero() || rhs.is_zero() {
            return Poly::default();
        }
        let mut v = vec![0.0; self.coeffs.len() + rhs.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            for (j, b) in rhs.coeffs.iter().enumerate() {
                v[i + j] += a * b;
            }
        }
        Poly::new(&v)
    }
}

/// Solution `(E_j, F_j)` of the Diophantine equation (7), with the errata's
/// reading `A E_j + z^-j F_j = 1` where `j` counts the samples from the newest
/// measurement to the predicted one (`j = d + i + f` in eq. (8)).
///
/// `E_j` is the series 1/A truncated to degree `j - 1`; `F_j` (degree at most
/// `deg A - 1`) is what remains of `(1 - A E_j)`, shifted back by `j`. Then the
/// `j`-step prediction of `A y(t) = z^-d B u(t)` is
/// `ŷ(t + j) = F_j y(t) + E_j B u(t + j - d)`.
pub fn diophantine(a: &Poly, j: usize) -> (Poly, Poly) {
    let e = Poly::new(&a.reciprocal_series(j));
    let residual = &Poly::one() - &(a * &e);
    let f: Vec<f64> = (0..a.degree().max(1))
        .map(|k| residual.coeff(j + k))
        .collect();
    (e, Poly::new(&f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn random_monic(rng: &mut SplitMix64, degree: usize) -> Poly {
        let mut c = vec![1.0];
        c.extend((0..degree).map(|_| rng.next_f64() * 4.0 - 2.0));
        Poly::new(&c)
    }

    #[test]
    fn new_trims_trailing_zeros() {
        let p = Poly::new(&[1.0, 2.0, 0.0, 0.0]);
        assert_eq!(p.coeffs(), &[1.0, 2.0]);
        assert_eq!(p.degree(), 1);
        assert!(Poly::new(&[0.0, 0.0]).is_zero());
    }

    #[test]
    fn product_evaluates_as_product_of_values() {
        let a = Poly::new(&[1.0, -1.088, 0.2369]);
        let b = Poly::new(&[0.009201, 0.005709]);
        for w in [-1.3, 0.0, 0.4, 2.0] {
            let lhs = (&a * &b).eval(w);
            assert!((lhs - a.eval(w) * b.eval(w)).abs() < 1e-14);
        }
    }

    #[test]
    fn reciprocal_series_inverts() {
        let a = Poly::new(&[2.0, -1.0, 0.5]);
        let s = Poly::new(&a.reciprocal_series(12));
        let prod = &a * &s;
        assert!((prod.coeff(0) - 1.0).abs() < 1e-15);
        for k in 1..12 {
            assert!(prod.coeff(k).abs() < 1e-14, "coefficient {k}");
        }
    }

    #[test]
    fn diophantine_identity_on_random_monic_polynomials() {
        let mut rng = SplitMix64::new(7);
        for trial in 0..200 {
            let n = 1 + trial % 8;
            let a = random_monic(&mut rng, n);
            let j = 1 + (trial * 7) % 40;
            let (e, f) = diophantine(&a, j);
            assert!(
                e.degree() < j,
                "deg E_j = {} must be below j = {j}",
                e.degree()
            );
            assert!(f.degree() < n, "deg F_j must be below deg A");
            let lhs = &(&a * &e) + &f.delayed(j);
            let scale = e.coeffs().iter().fold(1.0f64, |m, c| m.max(c.abs()));
            assert!((lhs.coeff(0) - 1.0).abs() < 1e-12 * scale);
            for k in 1..=lhs.degree() {
                assert!(
                    lhs.coeff(k).abs() < 1e-12 * scale,
                    "trial {trial}: coefficient {k} of A E + z^-j F is {}",
                    lhs.coeff(k)
                );
            }
        }
    }

    #[test]
    fn diophantine_predicts_a_simulated_arx_trajectory() {
        // y(t) = 1.088 y(t-1) - 0.2369 y(t-2) + B u(t-1), predicted j steps ahead.
        let a = Poly::new(&[1.0, -1.088, 0.2369]);
        let b = Poly::new(&[0.009201, 0.005709]);
        let d = 1;
        let mut rng = SplitMix64::new(3);
        let u: Vec<f64> = (0..60).map(|_| rng.next_f64() - 0.5).collect();
        let mut y = vec![0.0; 60];
        for t in 0..60 {
            let mut acc = 0.0;
            for k in 1..=2 {
                if t >= k {
                    acc -= a.coeff(k) * y[t - k];
                }
            }
            for k in 0..=1 {
                if t >= d + k {
                    acc += b.coeff(k) * u[t - d - k];
                }
            }
            y[t] = acc;
        }
        let t0 = 30;
        for j in 1..10 {
            let (e, f) = diophantine(&a, j);
            let eb = &e * &b;
            let fy: f64 = (0..f.coeffs().len()).map(|k| f.coeff(k) * y[t0 - k]).sum();
            let ebu: f64 = (0..eb.coeffs().len())
                .map(|k| eb.coeff(k) * u[t0 + j - d - k])
                .sum();
            assert!((fy + ebu - y[t0 + j]).abs() < 1e-13, "j = {j}");
        }
    }
}
