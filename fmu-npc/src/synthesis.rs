//! Designs from a user's plant: the ARX model of a continuous `G(s)` under
//! a zero-order hold, and the nominal controller by pole placement.
//!
//! Polynomials in s and z are taken in descending powers, as python-control
//! and scipy write them; the results are in ascending powers of z^-1, as
//! the generator takes them (`A(z^-1) y(t) = z^-d B(z^-1) u(t)`, eq. (1)).
//!
//! The nominal controller `C(z^-1) u(t) = D(z^-1) e(t + d)` (eq. (2)) acts
//! on the predicted error, so the nominal loop's characteristic polynomial
//! is `C A + D B`: the plant's delay adds no closed-loop poles. With
//! integral action `C = (1 - z^-1) C'`; the minimal-degree solution of
//!
//! ```text
//! A (1 - z^-1) C' + B D = T,   deg C' = deg B - 1,   deg D = deg A
//! ```
//!
//! (without integral action `A C' + B D = T`, `deg D = deg A - 1`) places
//! `deg A + deg B` poles (one fewer without integral action); fewer given
//! poles are placed at the origin.

use crate::generator::design::COEFFICIENTS;
use crate::poly::Poly;
use crate::stability::grid::polynomial_roots;
use nalgebra::{Complex, DMatrix, DVector};
use std::fmt;

/// An argument of a design that breaks a rule.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthesisError {
    /// The argument, e.g. `den` or `poles`.
    pub argument: String,
    pub rule: String,
}

impl fmt::Display for SynthesisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.argument, self.rule)
    }
}

impl std::error::Error for SynthesisError {}

fn refuse<T>(argument: &str, rule: impl Into<String>) -> Result<T, SynthesisError> {
    Err(SynthesisError {
        argument: argument.into(),
        rule: rule.into(),
    })
}

/// The plant `A(z^-1) y(t) = z^-d B(z^-1) u(t)`, coefficients ascending.
#[derive(Clone, Debug, PartialEq)]
pub struct ArxModel {
    /// `a[0] = 1`.
    pub a: Vec<f64>,
    /// `b[0] != 0`.
    pub b: Vec<f64>,
    /// `d >= 1`.
    pub delay: usize,
}

/// The most coefficients of a transfer function's numerator or denominator.
pub const MAX_COEFFICIENTS: usize = COEFFICIENTS;

/// `coeffs` without leading zeros, checked finite and nonempty.
fn trimmed<'a>(argument: &str, coeffs: &'a [f64]) -> Result<&'a [f64], SynthesisError> {
    if let Some(bad) = coeffs.iter().find(|c| !c.is_finite()) {
        return refuse(argument, format!("{bad} is not a finite coefficient"));
    }
    let first = coeffs.iter().position(|&c| c != 0.0);
    match first {
        None => refuse(argument, "must have a nonzero coefficient"),
        Some(i) if coeffs.len() - i > MAX_COEFFICIENTS => refuse(
            argument,
            format!(
                "degree {} exceeds the generator's {} (at most {MAX_COEFFICIENTS} coefficients)",
                coeffs.len() - i - 1,
                MAX_COEFFICIENTS - 1
            ),
        ),
        Some(i) => Ok(&coeffs[i..]),
    }
}

/// The model of a discrete `G(z) = num(z) / den(z)`, descending powers of
/// z: `d = deg den - deg num`, `A = den / den_0`, `B = num / den_0`.
pub fn discrete(num: &[f64], den: &[f64]) -> Result<ArxModel, SynthesisError> {
    let (num, den) = (trimmed("num", num)?, trimmed("den", den)?);
    if num.len() >= den.len() {
        return refuse(
            "num",
            format!(
                "G(z) must be strictly proper (deg num {} < deg den {}): NPC needs the plant's \
                 delay d >= 1",
                num.len() - 1,
                den.len() - 1
            ),
        );
    }
    let scale = den[0];
    Ok(ArxModel {
        a: den.iter().map(|c| c / scale).collect(),
        b: num.iter().map(|c| c / scale).collect(),
        delay: den.len() - num.len(),
    })
}

/// The exact zero-order-hold model of a continuous `G(s) = num(s) /
/// den(s)`, descending powers of s, sampled every `ts`.
///
/// In controllable form `x' = F x + g u`, `y = h x`, one sample gives
/// `x(t+1) = Φ x(t) + Γ u(t)` with `[Φ Γ; 0 1] = exp([F g; 0 0] ts)`; then
/// `den(z) = det(zI - Φ)` and, for a strictly proper G,
/// `num(z) = det(zI - Φ + Γ h) - det(zI - Φ)` (the matrix determinant
/// lemma), whose leading zeros give the delay.
pub fn zero_order_hold(num: &[f64], den: &[f64], ts: f64) -> Result<ArxModel, SynthesisError> {
    if !(ts.is_finite() && ts > 0.0) {
        return refuse("ts", format!("{ts} is not a positive sample period"));
    }
    let (num, den) = (trimmed("num", num)?, trimmed("den", den)?);
    let n = den.len() - 1;
    if num.len() > n {
        return refuse(
            "num",
            format!(
                "G(s) must be strictly proper (deg num {} < deg den {n}): a sampled plant with \
                 direct feedthrough has no delay, and NPC needs d >= 1",
                num.len() - 1
            ),
        );
    }
    // Monic den; num padded to n coefficients of s^(n-1) .. s^0.
    let a: Vec<f64> = den[1..].iter().map(|c| c / den[0]).collect();
    let mut h = vec![0.0; n - num.len()];
    h.extend(num.iter().map(|c| c / den[0]));
    let mut augmented = DMatrix::<f64>::zeros(n + 1, n + 1);
    for (j, aj) in a.iter().enumerate() {
        augmented[(0, j)] = -aj * ts;
    }
    for i in 1..n {
        augmented[(i, i - 1)] = ts;
    }
    augmented[(0, n)] = ts;
    let e = augmented.exp();
    if e.iter().any(|v| !v.is_finite()) {
        return refuse(
            "ts",
            format!("exp(F ts) overflows at ts = {ts}: the plant grows too fast for that period"),
        );
    }
    let phi = e.view((0, 0), (n, n)).into_owned();
    let gamma = e.view((0, n), (n, 1)).into_owned();
    let h = DMatrix::from_row_slice(1, n, &h);
    let den_z = characteristic(&phi);
    let closed = characteristic(&(&phi - &gamma * &h));
    // num(z) = closed - den_z, degree n - 1 at most: drop z^n.
    let num_z: Vec<f64> = closed
        .iter()
        .zip(&den_z)
        .skip(1)
        .map(|(c, d)| c - d)
        .collect();
    let largest = num_z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // Coefficients at rounding level of the largest are exact zeros (a
    // relative degree above one gives them).
    let cleaned: Vec<f64> = num_z
        .iter()
        .map(|&v| if v.abs() <= 1e-12 * largest { 0.0 } else { v })
        .collect();
    let mut full = vec![0.0];
    full.extend(cleaned);
    discrete(&full, &den_z)
}

/// `det(zI - m)` in descending powers of z, from the eigenvalues of `m`.
fn characteristic(m: &DMatrix<f64>) -> Vec<f64> {
    let roots = m.clone().complex_eigenvalues();
    from_roots(roots.as_slice())
}

/// `Π (z - r)` in descending powers of z (real parts: the roots come in
/// conjugate pairs).
fn from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut p = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex::new(0.0, 0.0); p.len() + 1];
        for (i, c) in p.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * r;
        }
        p = next;
    }
    p.iter().map(|c| c.re).collect()
}

/// The roots in z of `p(z^-1) = p_0 + p_1 z^-1 + ...` (`p_0 != 0`), its
/// trailing zeros being roots at the origin: the grid's balanced
/// companion-matrix roots of the rest.
pub fn roots(p: &[f64]) -> Vec<Complex<f64>> {
    let trimmed = Poly::new(p);
    let mut found = polynomial_roots(&trimmed);
    found.resize(p.len().saturating_sub(1), Complex::new(0.0, 0.0));
    found
}

/// The pair of poles of a continuous second-order loop of natural
/// frequency `bandwidth` (rad per unit time) and damping `damping`, mapped
/// by `z = exp(s ts)`.
pub fn dominant_pair(
    bandwidth: f64,
    damping: f64,
    ts: f64,
) -> Result<Vec<Complex<f64>>, SynthesisError> {
    if !(bandwidth.is_finite() && bandwidth > 0.0) {
        return refuse(
            "bandwidth",
            format!("{bandwidth} is not a positive frequency"),
        );
    }
    if !(damping.is_finite() && damping > 0.0) {
        return refuse(
            "damping",
            format!("{damping} is not a positive damping ratio"),
        );
    }
    if !(ts.is_finite() && ts > 0.0) {
        return refuse("ts", format!("{ts} is not a positive sample period"));
    }
    let real = -damping * bandwidth;
    let s = if damping < 1.0 {
        let imag = bandwidth * (1.0 - damping * damping).sqrt();
        [Complex::new(real, imag), Complex::new(real, -imag)]
    } else {
        let spread = bandwidth * (damping * damping - 1.0).sqrt();
        [
            Complex::new(real + spread, 0.0),
            Complex::new(real - spread, 0.0),
        ]
    };
    Ok(s.iter().map(|s| (s * ts).exp()).collect())
}

/// A nominal controller placed by [`place`].
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// `C(z^-1)`, `c[0] = 1`.
    pub c: Vec<f64>,
    pub d: Vec<f64>,
    /// Every closed-loop pole: the requested ones, then those placed at
    /// the origin.
    pub poles: Vec<Complex<f64>>,
    /// How many of `poles` were placed at the origin.
    pub at_origin: usize,
}

/// The poles the minimal controller places for `model`'s A and B:
/// `deg A + deg B` with integral action, one fewer without (a constant B
/// counts as degree 1: C' keeps one coefficient).
pub fn pole_count(model: &ArxModel, integral: bool) -> usize {
    model.a.len() - 1 + (model.b.len() - 1).max(1) - 1 + usize::from(integral)
}

/// Checks that `poles` lie inside the unit disk and come in conjugate
/// pairs (to 1e-9).
fn check_poles(poles: &[Complex<f64>]) -> Result<(), SynthesisError> {
    for (i, p) in poles.iter().enumerate() {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return refuse("poles", format!("pole {i} is {p}: not a finite number"));
        }
        if p.norm() >= 1.0 {
            return refuse(
                "poles",
                format!(
                    "pole {p} has |z| = {:.6} >= 1: the loop would not be stable",
                    p.norm()
                ),
            );
        }
    }
    let mut unmatched: Vec<Complex<f64>> = poles
        .iter()
        .copied()
        .filter(|p| p.im.abs() > 1e-12)
        .collect();
    while let Some(p) = unmatched.pop() {
        let partner = unmatched
            .iter()
            .position(|q| (q - p.conj()).norm() <= 1e-9 * p.norm().max(1e-3));
        match partner {
            Some(k) => {
                unmatched.swap_remove(k);
            }
            None => {
                return refuse(
                    "poles",
                    format!("pole {p} has no conjugate: a real controller needs both"),
                );
            }
        }
    }
    Ok(())
}

/// The nominal controller that gives the loop `C A + D B` the roots
/// `poles` (the rest at the origin), with integral action `C = (1 -
/// z^-1) C'` when `integral`; C normalized to `c[0] = 1`.
pub fn place(
    model: &ArxModel,
    poles: &[Complex<f64>],
    integral: bool,
) -> Result<Placement, SynthesisError> {
    let count = pole_count(model, integral);
    if poles.len() > count {
        return refuse(
            "poles",
            format!(
                "{} poles given: a plant with deg A = {}, deg B = {} {} places {count}",
                poles.len(),
                model.a.len() - 1,
                model.b.len() - 1,
                if integral {
                    "and integral action"
                } else {
                    "without integral action"
                }
            ),
        );
    }
    check_poles(poles)?;
    let mut all = poles.to_vec();
    all.resize(count, Complex::new(0.0, 0.0));
    // T(z^-1) = Π (1 - p z^-1): the same coefficients as Π (z - p).
    let t = from_roots(&all);
    const INTEGRATOR: [f64; 2] = [1.0, -1.0];
    let a0 = if integral {
        product(&model.a, &INTEGRATOR)
    } else {
        model.a.clone()
    };
    // Unknowns: C' (max(deg B, 1) coefficients) and D (deg A0); the
    // equations: the count + 1 coefficients of T.
    let (nc, nd) = ((model.b.len() - 1).max(1), a0.len() - 1);
    let size = nc + nd;
    debug_assert_eq!(size, count + 1);
    let mut sylvester = DMatrix::<f64>::zeros(size, size);
    for j in 0..nc {
        for (i, &ai) in a0.iter().enumerate() {
            if i + j < size {
                sylvester[(i + j, j)] = ai;
            }
        }
    }
    for j in 0..nd {
        for (i, &bi) in model.b.iter().enumerate() {
            if i + j < size {
                sylvester[(i + j, nc + j)] = bi;
            }
        }
    }
    let svd = sylvester.clone().svd(false, false);
    let (largest, smallest) = svd
        .singular_values
        .iter()
        .fold((0.0f64, f64::INFINITY), |(l, s), &v| (l.max(v), s.min(v)));
    if smallest <= 1e-10 * largest {
        return refuse(
            "plant",
            if integral {
                "A (1 - z^-1) and B have a common factor (or B(1) = 0, no integral action is \
                 possible): the poles cannot be placed"
            } else {
                "A and B have a common factor: the poles cannot be placed"
            },
        );
    }
    let rhs = DVector::from_iterator(size, (0..size).map(|k| t.get(k).copied().unwrap_or(0.0)));
    let x = sylvester
        .lu()
        .solve(&rhs)
        .expect("a nonsingular Sylvester matrix");
    let c_prime = &x.as_slice()[..nc];
    let d = &x.as_slice()[nc..];
    let c = if integral {
        product(c_prime, &INTEGRATOR)
    } else {
        c_prime.to_vec()
    };
    let scale = c[0];
    if scale.abs() <= 1e-12 * x.amax() {
        return refuse(
            "poles",
            "these poles need C[0] = 0, a controller that does not determine u(t)",
        );
    }
    let trim = |v: Vec<f64>| -> Vec<f64> {
        let mut v: Vec<f64> = v.iter().map(|c| c / scale).collect();
        while v.len() > 1 && v.last() == Some(&0.0) {
            v.pop();
        }
        v
    };
    let (c, d) = (trim(c), trim(d.to_vec()));
    if c.len().max(d.len()) > COEFFICIENTS {
        return refuse(
            "plant",
            format!(
                "the controller needs {} coefficients, the generator takes {COEFFICIENTS}",
                c.len().max(d.len())
            ),
        );
    }
    Ok(Placement {
        c,
        d,
        at_origin: count - poles.len(),
        poles: all,
    })
}

/// `p * q` of ascending coefficient lists, of length `len p + len q - 1`
/// (trailing zeros kept: they count roots at the origin, which
/// [`Poly`]'s product drops).
pub fn product(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// The nominal loop's characteristic polynomial `C A + D B` (ascending).
pub fn characteristic_polynomial(model: &ArxModel, c: &[f64], d: &[f64]) -> Vec<f64> {
    let (ca, db) = (product(c, &model.a), product(d, &model.b));
    let mut out = vec![0.0; ca.len().max(db.len())];
    for (o, v) in out.iter_mut().zip(&ca) {
        *o += v;
    }
    for (o, v) in out.iter_mut().zip(&db) {
        *o += v;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn a_first_order_lag_samples_to_its_closed_form() {
        // G(s) = k / (s + a): A = 1 - e^{-a T} z^-1, B = k (1 - e^{-a T}) / a, d = 1.
        let (k, a, t) = (2.0, 0.7, 0.3);
        let m = zero_order_hold(&[k], &[1.0, a], t).unwrap();
        let e = (-a * t).exp();
        assert_eq!(m.delay, 1);
        assert!(close(&m.a, &[1.0, -e], 1e-14), "{m:?}");
        assert!(close(&m.b, &[k * (1.0 - e) / a], 1e-14), "{m:?}");
    }

    #[test]
    fn a_motor_samples_to_its_closed_form() {
        // G(s) = 1 / (s (s + 1)): B = [T - 1 + e, 1 - e - T e], A = [1, -(1 + e), e], e = e^{-T}.
        let t = 0.1;
        let m = zero_order_hold(&[1.0], &[1.0, 1.0, 0.0], t).unwrap();
        let e = (-t).exp();
        assert_eq!(m.delay, 1);
        assert!(close(&m.a, &[1.0, -(1.0 + e), e], 1e-13), "{m:?}");
        assert!(close(&m.b, &[t - 1.0 + e, 1.0 - e - t * e], 1e-13), "{m:?}");
    }

    #[test]
    fn a_discrete_transfer_function_reads_in_descending_powers() {
        // (0.5 z + 0.2) / (z^3 - 0.9 z^2): d = 2, A = 1 - 0.9 z^-1, B = 0.5 + 0.2 z^-1.
        let m = discrete(&[0.5, 0.2], &[2.0, -1.8, 0.0, 0.0]).unwrap();
        assert_eq!(m.delay, 2);
        assert_eq!(m.a, [1.0, -0.9, 0.0, 0.0]);
        assert_eq!(m.b, [0.25, 0.1]);
        for (num, den, rule) in [
            (vec![1.0, 0.0], vec![1.0, 0.5], "strictly proper"),
            (vec![0.0], vec![1.0, 0.5], "nonzero coefficient"),
            (vec![1.0], vec![f64::NAN, 1.0], "finite"),
            (vec![1.0], vec![1.0; 10], "degree 9 exceeds"),
        ] {
            let e = discrete(&num, &den).unwrap_err();
            assert!(e.to_string().contains(rule), "{e}");
        }
        let e = zero_order_hold(&[1.0], &[1.0, 1.0], 0.0).unwrap_err();
        assert!(e.to_string().contains("ts: 0 is not a positive"), "{e}");
    }

    #[test]
    fn placed_poles_are_the_roots_of_the_nominal_loop() {
        // Example 1's motor with integral action: three poles, of which two
        // given; and the pendulum of Example 2 without integral action.
        let motor = ArxModel {
            a: vec![1.0, -1.088, 0.2369],
            b: vec![0.009201, 0.005709],
            delay: 1,
        };
        let pair = [Complex::new(0.8, 0.2), Complex::new(0.8, -0.2)];
        let p = place(&motor, &pair, true).unwrap();
        assert_eq!((p.poles.len(), p.at_origin), (3, 1));
        assert_eq!(p.c[0], 1.0);
        let c_sum: f64 = p.c.iter().sum();
        assert!(c_sum.abs() < 1e-12, "integral action: C(1) = 0, {:?}", p.c);
        let mut found = roots(&characteristic_polynomial(&motor, &p.c, &p.d));
        found.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
        assert!(found[0].norm() < 1e-6, "{found:?}");
        for want in pair {
            assert!(found.iter().any(|z| (z - want).norm() < 1e-9), "{found:?}");
        }
        let pendulum = ArxModel {
            a: vec![1.0, -2.099, 1.0],
            b: vec![-0.005041, -0.005041],
            delay: 1,
        };
        let poles = [
            Complex::new(0.9, 0.0),
            Complex::new(0.5, 0.1),
            Complex::new(0.5, -0.1),
        ];
        let p = place(&pendulum, &poles, false).unwrap_err();
        assert!(p.to_string().contains("3 poles given"), "{p}");
        let p = place(&pendulum, &poles[..2], false).unwrap_err();
        assert!(p.to_string().contains("no conjugate"), "{p}");
        let p = place(
            &pendulum,
            &[Complex::new(0.9, 0.0), Complex::new(0.7, 0.0)],
            false,
        )
        .unwrap();
        let found = roots(&characteristic_polynomial(&pendulum, &p.c, &p.d));
        for want in [0.9, 0.7] {
            assert!(
                found
                    .iter()
                    .any(|z| (z - Complex::new(want, 0.0)).norm() < 1e-9),
                "{found:?}"
            );
        }
    }

    #[test]
    fn the_poles_of_the_papers_controllers_give_back_those_controllers() {
        // The minimal-degree solution is unique: placing the roots of
        // Example 1's C A + D B (C = 1 - z^-1, integral action) returns its
        // C and D; likewise a proportional controller of the motor (C = 1,
        // deg D = deg A - 1). (Example 2's controller is not of minimal
        // degree: four poles where two are free.)
        let motor = (vec![1.0, -1.088, 0.2369], vec![0.009201, 0.005709]);
        for (a, b, c, d, integral) in [
            (
                motor.0.clone(),
                motor.1.clone(),
                vec![1.0, -1.0],
                vec![0.5, 0.1, 0.16],
                true,
            ),
            (
                motor.0.clone(),
                motor.1.clone(),
                vec![1.0],
                vec![3.0, -2.0],
                false,
            ),
        ] {
            let model = ArxModel { a, b, delay: 1 };
            let poles = roots(&characteristic_polynomial(&model, &c, &d));
            assert!(poles.iter().all(|p| p.norm() < 1.0), "{poles:?}");
            let nonzero: Vec<Complex<f64>> =
                poles.iter().copied().filter(|p| p.norm() > 1e-9).collect();
            let placed = place(&model, &nonzero, integral).unwrap();
            assert!(close(&placed.c, &c, 1e-9), "{:?} against {c:?}", placed.c);
            assert!(close(&placed.d, &d, 1e-9), "{:?} against {d:?}", placed.d);
        }
    }

    #[test]
    fn unreachable_specifications_are_refused_with_the_reason() {
        // A common factor (1 - 0.5 z^-1) of A and B; B(1) = 0 against
        // integral action; a pole outside the unit disk.
        let common = ArxModel {
            a: vec![1.0, -1.5, 0.5],
            b: vec![1.0, -0.5],
            delay: 1,
        };
        let e = place(&common, &[Complex::new(0.3, 0.0)], false).unwrap_err();
        assert!(e.to_string().contains("common factor"), "{e}");
        let zero_gain = ArxModel {
            a: vec![1.0, -0.5],
            b: vec![1.0, -1.0],
            delay: 1,
        };
        let e = place(&zero_gain, &[], true).unwrap_err();
        assert!(e.to_string().contains("B(1) = 0"), "{e}");
        let e = place(&zero_gain, &[Complex::new(1.2, 0.0)], false).unwrap_err();
        assert!(e.to_string().contains("|z| = 1.200000 >= 1"), "{e}");
    }

    #[test]
    fn a_bandwidth_and_damping_map_to_the_sampled_pair() {
        let pair = dominant_pair(2.0, 0.5, 0.1).unwrap();
        // |z| = exp(-ζ ω T), arg z = ω sqrt(1 - ζ²) T.
        assert!((pair[0].norm() - (-0.1f64).exp()).abs() < 1e-15);
        assert!((pair[0].arg() - 2.0 * 0.75f64.sqrt() * 0.1).abs() < 1e-15);
        assert_eq!(pair[1], pair[0].conj());
        assert!(dominant_pair(-1.0, 0.5, 0.1).is_err());
    }
}
