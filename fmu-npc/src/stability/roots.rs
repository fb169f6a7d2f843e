//! The largest root modulus of a polynomial, in O(n²) per polynomial.
//!
//! A polynomial `p(z^-1) = p_0 + p_1 z^-1 + ... + p_n z^-n` (`p_0 != 0`) has
//! the roots of `P(z) = p_0 z^n + p_1 z^(n-1) + ... + p_n` in z. Its largest
//! root modulus ρ* is found in three steps:
//!
//! 1. Newton's method from seeds (roots of a related polynomial, or of the
//!    previous point of a grid) gives a root r.
//! 2. The Schur-Cohn test ([`all_roots_within`]) at radius `|r| (1 + EPS)`
//!    certifies that no root lies further out, so ρ* is in
//!    `[|r|, |r| (1 + EPS)]`.
//! 3. When no seed converges, or the certificate fails (the seed was not
//!    the dominant root), ρ* is bracketed by bisection on the radius with
//!    the same test, and the root on the circle of radius ρ* is located by
//!    sampling `|P|` on it and polishing the deepest minima by Newton.
//!
//! Each Schur-Cohn test costs about 1.5 n² multiply-adds and each Newton
//! step 2n, against the ~10 n³ of the eigenvalues of the companion matrix.
//!
//! Numerical choices:
//! - The test runs on the monic `P(ρw)` with coefficients `p_i ρ^-i / p_0`,
//!   formed from logarithms, so `ρ^-i` alone never overflows at degree ~440
//!   (0.2^-440 = 10^307); a coefficient that is out of range anyway
//!   correctly fails the test (see [`all_roots_within`]).
//! - The Schur-Cohn recursion is kept monic and carries the reversed
//!   polynomial beside the polynomial, so each step is two streaming
//!   updates. Its rounding errors grow like 1/(1 - |k_j|) for the reflection
//!   coefficients k_j, which approach 1 only for roots within about 1/n of
//!   the circle (a root at relative distance δ gives 1 - |k| ≈ nδ): the
//!   certificate at `EPS` = 1e-9 beyond a simple root keeps 1 - |k| near
//!   n·1e-9, far above the rounding level.
//! - Newton's step is taken on `P(z)` for `|z| <= 1` and on the reversed
//!   polynomial in 1/z beyond, so both stay within the floating-point range.

use nalgebra::Complex;

/// Relative width of the certified bracket of the largest root modulus.
pub const EPS: f64 = 1e-9;

/// Where the largest root modulus was found to lie.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootModulus {
    /// The largest root modulus: `|root|` when a root was found, else the
    /// upper end of the bracket.
    pub value: f64,
    /// A root of largest modulus (within the bracket), when one was found.
    pub root: Option<Complex<f64>>,
    /// No root lies outside this radius (the Schur-Cohn certificate).
    pub upper: f64,
    /// Schur-Cohn tests spent (a measure of the work).
    pub tests: usize,
}

/// True when every root of `p` (coefficients in z^-1, `p[0] != 0`) lies
/// strictly inside the circle `|z| < radius`, by the Schur-Cohn test.
///
/// Schur-Cohn: a monic `Q(w) = w^n + ... + q_0` with `|q_0| < 1` has all
/// roots in the unit disk iff `(Q(w) - q_0 Q*(w)) / w` has, where
/// `Q*(w) = w^n Q(1/w)` is the reversed polynomial; `|q_0| >= 1` means the
/// product of the root moduli is at least 1.
pub fn all_roots_within(p: &[f64], radius: f64) -> bool {
    let mut work = SchurCohn::new(p);
    work.test(radius)
}

/// The largest root modulus of `p` (coefficients in z^-1, trailing zeros
/// allowed, `p[0] != 0`), with `seeds` as starting points for Newton.
///
/// # Panics
/// If `p[0]` is zero or a coefficient is not finite.
pub fn largest_root_modulus(p: &[f64], seeds: &[Complex<f64>]) -> RootModulus {
    let mut work = SchurCohn::new(p);
    work.largest(seeds)
}

/// The number of roots of `p` (coefficients in z^-1, `p[0] != 0`) inside
/// `|z| < radius`, by the argument principle: the winding number of `P(z)`
/// around 0 along the circle, sampled at `samples` points.
///
/// Independent of the Schur-Cohn recursion and of eigenvalues, for
/// validation. It is exact when the phase of P moves by less than π between
/// samples, i.e. when no root is closer to the circle than about
/// `2π radius / samples`.
pub fn count_roots_inside(p: &[f64], radius: f64, samples: usize) -> usize {
    let len = p.iter().rposition(|&c| c != 0.0).map_or(0, |i| i + 1);
    let p = &p[..len];
    let value = |j: usize| {
        let z = Complex::from_polar(radius, std::f64::consts::TAU * j as f64 / samples as f64);
        if radius <= 1.0 {
            p.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * z + c)
        } else {
            // z^-n P(z) = Σ p_i z^-i has the same winding number minus n.
            let w = z.inv();
            p.iter()
                .rev()
                .fold(Complex::new(0.0, 0.0), |acc, &c| acc * w + c)
        }
    };
    let first = value(0);
    let mut previous = first;
    let mut turns = 0.0;
    for j in 1..=samples {
        let v = if j == samples { first } else { value(j) };
        turns += (v / previous).arg();
        previous = v;
    }
    let winding = (turns / std::f64::consts::TAU).round() as i64;
    let n = len as i64 - 1;
    if radius <= 1.0 {
        winding as usize
    } else {
        (winding + n) as usize
    }
}

/// `p_i ρ^-i / p_0`, the coefficient of w^(n-i) in the monic
/// `P(ρw) / (p_0 ρ^n)`, from `log_abs[i] = ln |p_i|` and `ln_rho = ln ρ`:
/// `ρ^-i` alone may overflow. Zero for a zero coefficient.
#[inline]
pub(crate) fn monic_scaled(p: &[f64], log_abs: &[f64], i: usize, ln_rho: f64) -> f64 {
    if p[i] == 0.0 {
        return 0.0;
    }
    let magnitude = (log_abs[i] - log_abs[0] - i as f64 * ln_rho).exp();
    magnitude * (p[i].signum() * p[0].signum())
}

/// Scratch space and the polynomial's log-moduli, reused across tests.
struct SchurCohn<'a> {
    p: &'a [f64],
    log_abs: Vec<f64>,
    v: Vec<f64>,
    r: Vec<f64>,
    tests: usize,
}

impl<'a> SchurCohn<'a> {
    fn new(p: &'a [f64]) -> Self {
        let len = p.iter().rposition(|&c| c != 0.0).map_or(0, |i| i + 1);
        let p = &p[..len];
        assert!(
            !p.is_empty() && p.iter().all(|c| c.is_finite()),
            "largest_root_modulus needs p[0] != 0 and finite coefficients"
        );
        let log_abs = p.iter().map(|c| c.abs().ln()).collect();
        SchurCohn {
            p,
            log_abs,
            v: vec![0.0; len],
            r: vec![0.0; len],
            tests: 0,
        }
    }

    fn degree(&self) -> usize {
        self.p.len() - 1
    }

    /// Schur-Cohn on `P(radius w)`: v[j] is the coefficient of w^j.
    fn test(&mut self, radius: f64) -> bool {
        self.tests += 1;
        let n = self.degree();
        if n == 0 {
            return true;
        }
        let ln_r = radius.ln();
        // The monic P(radius w) / (p_0 radius^n). A coefficient beyond the
        // floating-point range (inf) makes the test fail, rightly: a
        // monic polynomial with all roots in the unit disk, and every
        // polynomial of the recursion below it, has coefficients of at most
        // C(n, j) <= 2^n.
        for i in 0..=n {
            let value = monic_scaled(self.p, &self.log_abs, i, ln_r);
            self.v[n - i] = value;
            self.r[i] = value;
        }
        let (v, r) = (&mut self.v, &mut self.r);
        for deg in (1..=n).rev() {
            // v[0..=deg] is monic (v[deg] = 1), r[j] = v[deg - j].
            let k = v[0];
            // NaN (from an overflowed coefficient) fails as well.
            if k.is_nan() || k.abs() >= 1.0 {
                return false;
            }
            let s = 1.0 / (1.0 - k * k);
            let sk = s * k;
            for j in 0..deg {
                let (vj1, rj1, rj, vj) = (v[j + 1], r[j + 1], r[j], v[j]);
                v[j] = s * vj1 - sk * rj1;
                r[j] = s * rj - sk * vj;
            }
        }
        true
    }

    fn largest(&mut self, seeds: &[Complex<f64>]) -> RootModulus {
        let n = self.degree();
        if n == 0 {
            return RootModulus {
                value: 0.0,
                root: None,
                upper: 0.0,
                tests: 0,
            };
        }
        let best = seeds
            .iter()
            .filter_map(|&s| newton(self.p, s))
            .max_by(|a, b| a.norm().total_cmp(&b.norm()));
        if let Some(root) = best {
            let upper = root.norm() * (1.0 + EPS);
            if self.test(upper) {
                return RootModulus {
                    value: root.norm(),
                    root: Some(root),
                    upper,
                    tests: self.tests,
                };
            }
        }
        // Bisection on the radius between a root's modulus (or 0) and
        // Fujiwara's bound 2 max |p_i / p_0|^(1/i).
        let mut lo = best.map_or(0.0, |r| r.norm());
        let mut hi = 2.0
            * (1..=n)
                .map(|i| (self.log_abs[i] - self.log_abs[0]) / i as f64)
                .fold(f64::NEG_INFINITY, f64::max)
                .exp();
        while !self.test(hi) {
            hi *= 2.0;
        }
        if lo >= hi {
            lo = 0.0;
        }
        while hi - lo > EPS * hi {
            let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
            if self.test(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let root = root_on_circle(self.p, hi)
            .filter(|r| r.norm() >= lo * (1.0 - EPS) && r.norm() <= hi * (1.0 + EPS));
        RootModulus {
            value: root.map_or(hi, |r| r.norm()),
            root,
            upper: hi,
            tests: self.tests,
        }
    }
}

/// `P(z)/P'(z)` for `P(z) = Σ p_i z^(n-i)`, evaluated on the reversed
/// polynomial in 1/z when `|z| > 1` so that nothing overflows.
fn newton_step(p: &[f64], z: Complex<f64>) -> Option<Complex<f64>> {
    let n = p.len() - 1;
    if z.norm() <= 1.0 {
        let (mut val, mut der) = (Complex::new(p[0], 0.0), Complex::new(0.0, 0.0));
        for &c in &p[1..] {
            der = der * z + val;
            val = val * z + c;
        }
        let step = val / der;
        step.is_finite().then_some(step)
    } else {
        // P(z) = z^n R(w), w = 1/z, R(w) = Σ p_i w^i, and
        // P / P' = z R / (n R - w R').
        let w = z.inv();
        let (mut val, mut der) = (Complex::new(p[n], 0.0), Complex::new(0.0, 0.0));
        for &c in p[..n].iter().rev() {
            der = der * w + val;
            val = val * w + c;
        }
        let step = z * val / (val * n as f64 - w * der);
        step.is_finite().then_some(step)
    }
}

/// Newton's method from `start`; the root when it converges.
fn newton(p: &[f64], start: Complex<f64>) -> Option<Complex<f64>> {
    let mut z = start;
    for _ in 0..60 {
        let step = newton_step(p, z)?;
        z -= step;
        if step.norm() <= 4.0 * f64::EPSILON * z.norm().max(f64::MIN_POSITIVE) {
            return Some(z);
        }
    }
    // A slow final approach (a multiple root, say) still counts when the
    // last step was small.
    let step = newton_step(p, z)?;
    (step.norm() <= 1e-10 * z.norm()).then_some(z - step)
}

/// A root on (or nearest to) the circle `|z| = radius`: the deepest minima
/// of `|P|` over 8n points of the circle, polished by Newton.
fn root_on_circle(p: &[f64], radius: f64) -> Option<Complex<f64>> {
    let n = p.len() - 1;
    let points = 8 * n.max(4);
    let log_abs: Vec<f64> = (0..points)
        .map(|j| {
            let z = Complex::from_polar(radius, std::f64::consts::TAU * j as f64 / points as f64);
            log_abs_value(p, z)
        })
        .collect();
    let mut minima: Vec<usize> = (0..points)
        .filter(|&j| {
            let prev = log_abs[(j + points - 1) % points];
            let next = log_abs[(j + 1) % points];
            log_abs[j] <= prev && log_abs[j] <= next
        })
        .collect();
    minima.sort_by(|&a, &b| log_abs[a].total_cmp(&log_abs[b]));
    minima
        .iter()
        .take(6)
        .filter_map(|&j| {
            let start =
                Complex::from_polar(radius, std::f64::consts::TAU * j as f64 / points as f64);
            newton(p, start)
        })
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
}

/// `ln |P(z)|`, on the reversed polynomial when `|z| > 1`.
fn log_abs_value(p: &[f64], z: Complex<f64>) -> f64 {
    let n = p.len() - 1;
    if z.norm() <= 1.0 {
        p.iter()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * z + c)
            .norm()
            .ln()
    } else {
        let w = z.inv();
        let r = p
            .iter()
            .rev()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * w + c);
        r.norm().ln() + n as f64 * z.norm().ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use nalgebra::DMatrix;

    /// The largest modulus among the eigenvalues of the companion matrix of
    /// `P(z) = Σ p_i z^(n-i)`: an independent computation.
    pub(crate) fn companion_largest_modulus(p: &[f64]) -> f64 {
        let len = p.iter().rposition(|&c| c != 0.0).map_or(0, |i| i + 1);
        let p = &p[..len];
        let n = p.len() - 1;
        if n == 0 {
            return 0.0;
        }
        let mut m = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            m[(0, i)] = -p[i + 1] / p[0];
        }
        for i in 1..n {
            m[(i, i - 1)] = 1.0;
        }
        m.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// The coefficients (in z^-1) of the monic polynomial with these roots.
    fn from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
        let mut c = vec![Complex::new(1.0, 0.0)];
        for &r in roots {
            let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
            for (i, &ci) in c.iter().enumerate() {
                next[i] += ci;
                next[i + 1] -= ci * r;
            }
            c = next;
        }
        c.iter().map(|z| z.re).collect()
    }

    #[test]
    fn schur_cohn_agrees_with_known_roots() {
        // Roots 0.5 and -0.9 ± 0.3i: moduli 0.5 and 0.9487.
        let conj = Complex::new(-0.9, 0.3);
        let p = from_roots(&[Complex::new(0.5, 0.0), conj, conj.conj()]);
        let m = conj.norm();
        assert!(all_roots_within(&p, m * 1.0001));
        assert!(!all_roots_within(&p, m * 0.9999));
        assert!(!all_roots_within(&p, 0.3));
        // Scaling the radius far from 1 does not overflow.
        assert!(all_roots_within(&p, 1e6));
        let r = largest_root_modulus(&p, &[]);
        assert!((r.value - m).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn random_polynomials_agree_with_companion_eigenvalues() {
        let mut rng = SplitMix64::new(77);
        for trial in 0..120 {
            let n = 1 + (rng.next_u64() % 40) as usize;
            let spread = [0.1, 1.0, 10.0][trial % 3];
            let mut p: Vec<f64> = (0..=n)
                .map(|_| spread * (2.0 * rng.next_f64() - 1.0))
                .collect();
            p[0] = 1.0;
            let expected = companion_largest_modulus(&p);
            let found = largest_root_modulus(&p, &[]);
            assert!(
                (found.value - expected).abs() <= 1e-7 * expected,
                "trial {trial}: degree {n}: {} vs eigenvalues {expected}",
                found.value
            );
            assert!(found.upper >= found.value);
        }
    }

    #[test]
    fn seeds_near_a_lesser_root_still_give_the_largest() {
        // Roots at modulus 0.95 (a pair) and 0.6; seed near 0.6.
        let pair = Complex::from_polar(0.95, 2.0);
        let p = from_roots(&[pair, pair.conj(), Complex::new(0.6, 0.0)]);
        let r = largest_root_modulus(&p, &[Complex::new(0.61, 0.0)]);
        assert!((r.value - 0.95).abs() < 1e-12, "{r:?}");
        // A seed near the dominant pair certifies at once.
        let r = largest_root_modulus(&p, &[Complex::from_polar(0.94, 2.01)]);
        assert!((r.value - 0.95).abs() < 1e-12 && r.tests == 1, "{r:?}");
    }

    #[test]
    fn the_argument_principle_counts_known_roots() {
        let p = from_roots(&[
            Complex::new(0.5, 0.0),
            Complex::new(-0.9, 0.3),
            Complex::new(-0.9, -0.3),
            Complex::new(2.0, 0.0),
        ]);
        assert_eq!(count_roots_inside(&p, 0.4, 4096), 0);
        assert_eq!(count_roots_inside(&p, 0.6, 4096), 1);
        assert_eq!(count_roots_inside(&p, 0.96, 4096), 3);
        assert_eq!(count_roots_inside(&p, 3.0, 4096), 4);
    }

    #[test]
    fn many_roots_near_one_circle() {
        // z^n - c has n roots on one circle: the worst case for the
        // separation of moduli, with a dominant root just outside it.
        for n in [50usize, 200, 440] {
            let mut p = vec![0.0; n + 1];
            p[0] = 1.0;
            p[n] = -0.9f64.powi(n as i32);
            let expected = 0.9;
            let r = largest_root_modulus(&p, &[]);
            assert!((r.value - expected).abs() < 1e-8, "n = {n}: {r:?}");
        }
    }
}
