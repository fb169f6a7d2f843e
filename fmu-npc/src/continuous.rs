//! A continuous-time SISO plant given by a proper transfer function
//!
//! ```text
//!          num[0] + num[1] s + ... + num[8] s^8
//! G(s) = ----------------------------------------
//!          den[0] + den[1] s + ... + den[8] s^8
//! ```
//!
//! advanced exactly over steps of any length with the input held (zero-order
//! hold), and the sampling of such a plant and its inverse.
//!
//! # Realization
//!
//! The order n is the highest index of a nonzero `den` coefficient. Dividing
//! by `den[n]` gives `a_k = den[k] / den[n]`, `b_k = num[k] / den[n]` and
//!
//! ```text
//! G(s) = D + (c_0 + c_1 s + ... + c_(n-1) s^(n-1)) / (a_0 + a_1 s + ... + a_(n-1) s^(n-1) + s^n),
//! D = b_n,  c_k = b_k - D a_k,
//! ```
//!
//! realized in controllable canonical form `x' = A x + B u`, `y = C x + D u`:
//! A has ones on its superdiagonal and last row `-a_0 ... -a_(n-1)`,
//! `B = e_n`, `C = [c_0 ... c_(n-1)]` (so `x_k` is the (k-1)-th derivative of
//! w with `den(s) w = den[n] u`). It is then balanced, `A' = S^-1 A S`,
//! `B' = S^-1 B`, `C' = C S` with S diagonal of powers of two, which is exact
//! and keeps the exponential accurate when the coefficients span many orders
//! of magnitude; the state x' = S^-1 x is kept. The output depends on the
//! input at the same instant exactly when D != 0, i.e. when num has the
//! degree of den.
//!
//! # Exact zero-order-hold step
//!
//! With u held over `[t, t + h]`,
//!
//! ```text
//! x(t + h) = Φ(h) x(t) + Γ(h) u,   Φ(h) = e^(A h),   Γ(h) = ∫_0^h e^(A τ) dτ B,
//! exp([[A, B], [0, 0]] h) = [[Φ(h), Γ(h)], [0, 1]],
//! ```
//!
//! so one matrix exponential gives both, and no inverse of A is needed (an
//! integrator, A singular, is fine).
//!
//! # Sampling
//!
//! Sampling G(s) with a zero-order hold at period Ts gives
//! `A(z^-1) y(t) = B(z^-1) u(t)` ([`zoh_discretize`]); [`inverse_zoh`] finds
//! G(s) back from A and B.

use crate::generator::ParameterError;
use crate::generator::design::{COEFFICIENTS, finite_poly};
use crate::poly::Poly;
use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix, DVector, Schur};
use state_codec::{DecodeError, Decoder, Encoder, Persist};
use std::fmt;

/// The highest order of `den` (and of the sampled `A`).
pub const MAX_ORDER: usize = COEFFICIENTS - 1;

/// Every state component and the output must stay within `±SIGNAL_BOUND`.
///
/// Why 1e100: no physical signal comes near it, so reaching it means an
/// unstable plant or a runaway input; and, far below `f64::MAX` (1.8e308),
/// it stops such a plant with a clear message while its values are still
/// numbers, not yet inf or NaN (which are caught too).
pub const SIGNAL_BOUND: f64 = 1e100;

/// The continuous plant: its balanced realization, its state and the last
/// step's transition matrices.
#[derive(Clone, Debug)]
pub struct ContinuousPlant {
    system: DMatrix<f64>,
    input_map: DVector<f64>,
    output_map: DVector<f64>,
    feedthrough: f64,
    state: DVector<f64>,
    elapsed: f64,
    last_transition: Option<Transition>,
}

/// `Φ(h)` and `Γ(h)` for one step size h.
#[derive(Clone, Debug)]
struct Transition {
    step: f64,
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
}

/// Why a step or an output could not be computed. `t` in the messages is the
/// time elapsed since the plant started (the sum of its steps).
#[derive(Clone, Debug, PartialEq)]
pub enum SimulationError {
    /// The step size h is negative, NaN or infinite.
    Step { elapsed: f64, step: f64 },
    /// The input u is NaN or infinite.
    Input { elapsed: f64, input: f64 },
    /// `e^(A h)` does not fit in `f64`: the plant grows too fast for so
    /// long a step.
    Transition { elapsed: f64, step: f64 },
    /// A state component `x[i]` or the output `y` is not finite or exceeds
    /// [`SIGNAL_BOUND`]; `elapsed` is the time it would have been reached.
    OutOfRange {
        elapsed: f64,
        signal: String,
        value: f64,
    },
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulationError::Step { elapsed, step } => write!(
                f,
                "step size h = {step} at t = {elapsed}: it must be finite and >= 0"
            ),
            SimulationError::Input { elapsed, input } => {
                write!(f, "input u = {input} at t = {elapsed}: it must be finite")
            }
            SimulationError::Transition { elapsed, step } => write!(
                f,
                "step size h = {step} at t = {elapsed}: e^(A h) overflows, \
                 the plant grows too fast for so long a step"
            ),
            SimulationError::OutOfRange {
                elapsed,
                signal,
                value,
            } => write!(
                f,
                "{signal} = {value:e} at t = {elapsed} exceeds the bound {SIGNAL_BOUND:e} \
                 on the state and output: the plant is unstable or its input too large"
            ),
        }
    }
}

impl std::error::Error for SimulationError {}

impl ContinuousPlant {
    /// The plant `num(s) / den(s)` (ascending powers, at most 9 coefficients
    /// each, trailing zeros allowed) with zero initial state.
    ///
    /// Rules: every coefficient finite; den not all zero; proper (no nonzero
    /// `num[k]` with k above the order); dividing by the leading `den`
    /// coefficient must not overflow. Order 0 is the static gain
    /// `num[0] / den[0]`.
    pub fn new(num: &[f64], den: &[f64]) -> Result<Self, ParameterError> {
        let num = coefficients("num", num)?;
        let den = coefficients("den", den)?;
        if den.is_zero() {
            return Err(ParameterError::new(
                "den",
                "is all zero: the denominator needs a nonzero coefficient",
            ));
        }
        let order = den.degree();
        if num.degree() > order {
            let k = num.degree();
            return Err(ParameterError::new(
                format!("num[{k}]"),
                format!(
                    "is {}: G(s) must be proper, but num has degree {k} above the order {order} \
                     (the highest index of a nonzero den coefficient)",
                    num.coeff(k)
                ),
            ));
        }
        let lead = den.coeff(order);
        let a: Vec<f64> = (0..=order).map(|k| den.coeff(k) / lead).collect();
        let b: Vec<f64> = (0..=order).map(|k| num.coeff(k) / lead).collect();
        if a.iter().chain(&b).any(|v| !v.is_finite()) {
            return Err(ParameterError::new(
                format!("den[{order}]"),
                format!("is {lead}: dividing the coefficients by it (the leading one) overflows"),
            ));
        }
        let feedthrough = b[order];
        let mut system = companion(&a[..order]);
        let mut input_map = DVector::zeros(order);
        let mut output_map = DVector::from_fn(order, |k, _| b[k] - feedthrough * a[k]);
        if order > 0 {
            input_map[order - 1] = 1.0;
            // Balancing brings the companion matrix's norm near its spectral
            // radius, which keeps the exponential's scaling and rounding small.
            let scale = balance(&mut system);
            input_map.component_div_assign(&scale);
            output_map.component_mul_assign(&scale);
        }
        if system
            .iter()
            .chain(&input_map)
            .chain(&output_map)
            .any(|v| !v.is_finite())
        {
            return Err(ParameterError::new(
                "den",
                "spans too wide a range of magnitudes: its balanced realization overflows",
            ));
        }
        Ok(ContinuousPlant {
            system,
            input_map,
            output_map,
            feedthrough,
            state: DVector::zeros(order),
            elapsed: 0.0,
            last_transition: None,
        })
    }

    /// The order n (the number of states).
    pub fn order(&self) -> usize {
        self.state.len()
    }

    /// True when y(t) depends on u(t) at the same instant: D != 0, i.e. num
    /// has the degree of den (a biproper plant or a nonzero static gain).
    pub fn has_direct_feedthrough(&self) -> bool {
        self.feedthrough != 0.0
    }

    /// The time elapsed since the start: the sum of the steps taken.
    pub fn elapsed(&self) -> f64 {
        self.elapsed
    }

    /// `y = C x + D u` for the current state and the input u.
    pub fn output(&self, input: f64) -> Result<f64, SimulationError> {
        self.check_input(input)?;
        let y = self.output_map.dot(&self.state) + self.feedthrough * input;
        within_bound(self.elapsed, "y", y)?;
        Ok(y)
    }

    /// Advances the state by h with u held: `x <- Φ(h) x + Γ(h) u`.
    ///
    /// Any finite `h >= 0` works; `h = 0` leaves the state as it is. The
    /// matrices for the last h are kept, so a constant step costs one
    /// matrix-vector product. On an error the state and time stay as they
    /// were.
    pub fn advance(&mut self, input: f64, step: f64) -> Result<(), SimulationError> {
        if !(step.is_finite() && step >= 0.0) {
            return Err(SimulationError::Step {
                elapsed: self.elapsed,
                step,
            });
        }
        self.check_input(input)?;
        if step == 0.0 {
            return Ok(());
        }
        let end = self.elapsed + step;
        if self.order() > 0 {
            let transition = match self.last_transition.take() {
                Some(t) if t.step == step => t,
                _ => Transition::new(&self.system, &self.input_map, step).ok_or(
                    SimulationError::Transition {
                        elapsed: self.elapsed,
                        step,
                    },
                )?,
            };
            let next = &transition.phi * &self.state + &transition.gamma * input;
            self.last_transition = Some(transition);
            for (i, &v) in next.iter().enumerate() {
                within_bound(end, &format!("x[{i}]"), v)?;
            }
            self.state = next;
        }
        self.elapsed = end;
        Ok(())
    }

    fn check_input(&self, input: f64) -> Result<(), SimulationError> {
        if input.is_finite() {
            Ok(())
        } else {
            Err(SimulationError::Input {
                elapsed: self.elapsed,
                input,
            })
        }
    }
}

/// The elapsed time and the state vector, in the balanced coordinates (the
/// same in any plant built from the same coefficients).
impl Persist for ContinuousPlant {
    fn save(&self, e: &mut Encoder) {
        e.f64(self.elapsed);
        e.f64s(self.state.as_slice());
    }

    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        let elapsed = d.f64()?;
        let mut state = DVector::zeros(self.order());
        d.f64s_into("x", state.as_mut_slice())?;
        if !(elapsed.is_finite() && elapsed >= 0.0) {
            return Err(DecodeError(format!(
                "corrupt state: elapsed time {elapsed}"
            )));
        }
        if let Some((i, v)) = state.iter().enumerate().find(|(_, v)| !within(**v)) {
            return Err(DecodeError(format!(
                "corrupt state: x[{i}] = {v} is beyond the bound {SIGNAL_BOUND:e}"
            )));
        }
        self.elapsed = elapsed;
        self.state = state;
        Ok(())
    }
}

impl Transition {
    /// Reads `Φ(h)` and `Γ(h)` off `exp([[A, B], [0, 0]] h)`; `None` when it
    /// overflows.
    fn new(system: &DMatrix<f64>, input_map: &DVector<f64>, step: f64) -> Option<Self> {
        let n = system.nrows();
        let mut augmented = DMatrix::zeros(n + 1, n + 1);
        augmented
            .view_mut((0, 0), (n, n))
            .copy_from(&(system * step));
        augmented
            .view_mut((0, n), (n, 1))
            .copy_from(&(input_map * step));
        let e = exp(augmented)?;
        Some(Transition {
            step,
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma: e.column(n).rows(0, n).into_owned(),
        })
    }
}

/// The companion matrix of the monic `c_0 + c_1 x + ... + c_(n-1) x^(n-1) + x^n`:
/// ones on the superdiagonal, last row `-c_0 ... -c_(n-1)`.
fn companion(c: &[f64]) -> DMatrix<f64> {
    let n = c.len();
    let mut m = DMatrix::zeros(n, n);
    for i in 1..n {
        m[(i - 1, i)] = 1.0;
    }
    for (k, ck) in c.iter().enumerate() {
        m[(n - 1, k)] = -ck;
    }
    m
}

/// Entries up to this have squares whose sums over a row of a 9×9 matrix
/// stay finite.
const SQUARABLE: f64 = 1e150;

/// The e for which `2^-e m` has its largest entry in [1, 2) when that entry
/// exceeds [`SQUARABLE`], else 0.
///
/// nalgebra's balancing loops forever, and its Householder norms overflow,
/// once a squared entry overflows. Scaling by `2^-e` changes neither the
/// balancing nor, but for the factor, the eigenvalues, and is exact but for
/// entries below 2^-1022 of the largest (far below their rounding in any
/// normwise sense); ordinary matrices are not scaled at all.
fn downscaling(m: &DMatrix<f64>) -> i32 {
    let largest = m.amax();
    if largest > SQUARABLE {
        largest.log2().floor() as i32
    } else {
        0
    }
}

/// Balances `m` in place by a diagonal similarity `S^-1 m S` of powers of
/// two and returns S's diagonal.
fn balance(m: &mut DMatrix<f64>) -> DVector<f64> {
    let e = downscaling(m);
    *m *= 2f64.powi(-e);
    let scale = balance_parlett_reinsch(m);
    *m *= 2f64.powi(e);
    scale
}

/// Bounds the QR iterations of the eigenvalue solver, which otherwise may
/// run forever on a matrix it cannot reduce.
const EIGENVALUE_ITERATIONS: usize = 10_000;

/// The eigenvalues of `m`, or `None` when the solver does not converge.
fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    if m.is_empty() {
        // nalgebra's eigenvalue extraction does not take the empty matrix.
        return Some(Vec::new());
    }
    let e = downscaling(m);
    let schur = Schur::try_new(m * 2f64.powi(-e), f64::EPSILON, EIGENVALUE_ITERATIONS)?;
    let values: Vec<Complex<f64>> = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| z * 2f64.powi(e))
        .collect();
    values
        .iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(values)
}

/// The norm up to which nalgebra's exponential is handed its argument.
const EXP_INPUT_NORM: f64 = 4.0;

/// `e^M`, or `None` when M or `e^M` is not finite.
///
/// nalgebra's Padé approximant forms powers of M up to `M^10` before it
/// scales M, which overflow for a large norm (a stiff plant and a long
/// step); scaling by `2^-s` here first (exact) keeps them in range, and `s`
/// squarings undo it, as nalgebra's own scaling would.
fn exp(m: DMatrix<f64>) -> Option<DMatrix<f64>> {
    if !m.iter().all(|v| v.is_finite()) {
        return None;
    }
    let norm = m.one_norm();
    let squarings = if norm > EXP_INPUT_NORM {
        (norm / EXP_INPUT_NORM).log2().ceil() as i32
    } else {
        0
    };
    let mut e = (m * 2f64.powi(-squarings)).exp();
    for _ in 0..squarings {
        if !e.iter().all(|v| v.is_finite()) {
            return None;
        }
        e = &e * &e;
    }
    e.iter().all(|v| v.is_finite()).then_some(e)
}

fn within(v: f64) -> bool {
    v.abs() <= SIGNAL_BOUND
}

fn within_bound(elapsed: f64, signal: &str, value: f64) -> Result<(), SimulationError> {
    if within(value) {
        Ok(())
    } else {
        Err(SimulationError::OutOfRange {
            elapsed,
            signal: signal.to_string(),
            value,
        })
    }
}

/// Checks the number of coefficients and that each is finite.
fn coefficients(name: &str, coeffs: &[f64]) -> Result<Poly, ParameterError> {
    if coeffs.len() > COEFFICIENTS {
        return Err(ParameterError::new(
            name,
            format!(
                "has {} coefficients: at most {COEFFICIENTS} (degree {MAX_ORDER})",
                coeffs.len()
            ),
        ));
    }
    finite_poly(name, coeffs)
}

/// The sampled plant `A(z^-1) y(t) = B(z^-1) u(t)`, `a[0] = 1`, `a` and `b`
/// of the same length (the order + 1). `b[0]` is the direct feedthrough D;
/// when it is 0 this is the paper's plant (1) with delay d = 1 and its B
/// equal to `b[1..]`.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteModel {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

/// A transfer function `num(s) / den(s)`, ascending powers of s, den monic
/// (`den[n] = 1`), `num` and `den` of the same length n + 1.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousModel {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

/// The zero-order-hold sampling of `num(s) / den(s)` at period Ts.
///
/// With λ_i the roots of den, the sampled poles are `e^(λ_i Ts)`, so
/// `A(z^-1) = Π (1 - e^(λ_i Ts) z^-1)`. The impulse response of the sampled
/// plant is `h_0 = D`, `h_k = C Φ(Ts)^(k-1) Γ(Ts)`, and `B = A H`
/// truncated to degree n (H the series of the `h_k`), since `B/A = H`.
pub fn zoh_discretize(
    num: &[f64],
    den: &[f64],
    sample_period: f64,
) -> Result<DiscreteModel, ParameterError> {
    check_sample_period(sample_period)?;
    let plant = ContinuousPlant::new(num, den)?;
    let n = plant.order();
    let poles: Vec<Complex<f64>> = eigenvalues(&plant.system)
        .ok_or_else(|| ParameterError::new("den", "has roots the eigenvalue solver cannot find"))?
        .iter()
        .map(|l| (l * sample_period).exp())
        .collect();
    let mut a = monic_from_roots(&poles);
    a.reverse();
    let mut impulse = vec![plant.feedthrough];
    if n > 0 {
        let transition = Transition::new(&plant.system, &plant.input_map, sample_period)
            .ok_or_else(|| {
                ParameterError::new(
                    "Ts",
                    format!("is {sample_period}: e^(A Ts) overflows for this plant"),
                )
            })?;
        let mut column = transition.gamma;
        for _ in 0..n {
            impulse.push(plant.output_map.dot(&column));
            column = &transition.phi * column;
        }
    }
    let b: Vec<f64> = (0..=n)
        .map(|k| (0..=k).map(|j| a[j] * impulse[k - j]).sum())
        .collect();
    if a.iter().chain(&b).any(|v| !v.is_finite()) {
        return Err(ParameterError::new(
            "Ts",
            format!("is {sample_period}: the sampled coefficients overflow for this plant"),
        ));
    }
    Ok(DiscreteModel { a, b })
}

/// The plant G(s) whose zero-order-hold sampling at period Ts is
/// `A(z^-1) y(t) = B(z^-1) u(t)` (as [`DiscreteModel`]: `b[0]` the direct
/// feedthrough; for the paper's plant (1) with d = 1 pass `b = [0, B...]`).
///
/// Steps:
/// 1. The roots `p_i` of `z^n A(z^-1)` give the poles `λ_i = ln(p_i) / Ts`
///    (principal logarithm), so `den(s) = Π (s - λ_i)`.
/// 2. `D = b_0 / a_0`, and the rest `B - D A` is the sampling of the strictly
///    proper part, which is linear in its numerator for a fixed den: the
///    samplings of `s^k / den(s)`, k < n, form an n×n system for it.
///
/// Rules, besides finite coefficients and `a[0] != 0`: B no longer than A
/// (a sampled G(s) has no pole at z = 0), and no root of A on the negative
/// real axis (`e^(λ Ts) > 0` for real λ). Repeated and complex roots are
/// fine; the result is as accurate as the roots of A are, which costs
/// digits when they are repeated or crowd near z = 1 (a short Ts).
///
/// For Example 1 (eq. 36, Ts = 0.1) this gives
/// `G(s) ≈ (2.880 - 2.6e-6 s) / (s² + 14.40 s + 28.76)`, poles -2.396 and
/// -12.006.
pub fn inverse_zoh(
    a: &[f64],
    b: &[f64],
    sample_period: f64,
) -> Result<ContinuousModel, ParameterError> {
    let a = coefficients("a", a)?;
    let b = coefficients("b", b)?;
    check_sample_period(sample_period)?;
    let a0 = a.coeff(0);
    if a0 == 0.0 {
        return Err(ParameterError::new(
            "a[0]",
            "must be nonzero (it scales y(t) in A(z^-1) y(t) = B(z^-1) u(t))",
        ));
    }
    let n = a.degree();
    if b.degree() > n {
        let k = b.degree();
        return Err(ParameterError::new(
            format!("b[{k}]"),
            format!(
                "is {}: B has degree {k} above deg A = {n}, a pole at z = 0, \
                 which no sampled continuous plant has",
                b.coeff(k)
            ),
        ));
    }
    let feedthrough = b.coeff(0) / a0;
    let monic_a: Vec<f64> = (0..=n).map(|k| a.coeff(k) / a0).collect();
    let strict: Vec<f64> = (0..=n)
        .map(|k| b.coeff(k) / a0 - feedthrough * monic_a[k])
        .collect();
    if monic_a.iter().chain(&strict).any(|v| !v.is_finite()) {
        return Err(ParameterError::new(
            "a[0]",
            format!("is {a0}: dividing the coefficients by it overflows"),
        ));
    }
    if n == 0 {
        // A static gain; nalgebra's LU does not take the empty system.
        return Ok(ContinuousModel {
            num: vec![feedthrough],
            den: vec![1.0],
        });
    }
    // The roots of z^n + a_1 z^(n-1) + ... + a_n.
    let mut sampled = companion(&monic_a[1..].iter().rev().copied().collect::<Vec<f64>>());
    balance(&mut sampled);
    let sampled_poles = eigenvalues(&sampled)
        .ok_or_else(|| ParameterError::new("a", "has roots the eigenvalue solver cannot find"))?;
    let mut poles = Vec::with_capacity(n);
    for p in sampled_poles {
        if p.im == 0.0 && p.re <= 0.0 {
            return Err(ParameterError::new(
                "a",
                format!(
                    "has the real root z = {}: e^(λ Ts) > 0 for every real λ, \
                     so no continuous pole samples to it",
                    p.re
                ),
            ));
        }
        poles.push(p.ln() / sample_period);
    }
    let den = monic_from_roots(&poles);
    let overflow = || {
        ParameterError::new(
            "a",
            "gives continuous coefficients that overflow (a root too close to z = 0)",
        )
    };
    if den.iter().any(|v| !v.is_finite()) {
        return Err(overflow());
    }
    let mut sampling = DMatrix::zeros(n, n);
    for k in 0..n {
        let mut basis = vec![0.0; k + 1];
        basis[k] = 1.0;
        let sampled = zoh_discretize(&basis, &den, sample_period)?;
        for i in 0..n {
            sampling[(i, k)] = sampled.b[i + 1];
        }
    }
    let rhs = DVector::from_fn(n, |i, _| strict[i + 1]);
    let strict_num = sampling.lu().solve(&rhs).ok_or_else(|| {
        ParameterError::new("a", "gives a singular sampling map for the numerator")
    })?;
    let num: Vec<f64> = (0..=n)
        .map(|k| strict_num.get(k).copied().unwrap_or(0.0) + feedthrough * den[k])
        .collect();
    if num.iter().any(|v| !v.is_finite()) {
        return Err(overflow());
    }
    Ok(ContinuousModel { num, den })
}

fn check_sample_period(sample_period: f64) -> Result<(), ParameterError> {
    if sample_period.is_finite() && sample_period > 0.0 {
        Ok(())
    } else {
        Err(ParameterError::new(
            "Ts",
            format!("is {sample_period}: the sample period must be finite and > 0"),
        ))
    }
}

/// The coefficients (ascending powers) of the monic `Π (x - r_i)`; the
/// imaginary parts, zero up to rounding for roots closed under
/// conjugation, are dropped.
fn monic_from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        // c <- (x - r) c: shift up, then c_k -= r c_(k+1) in increasing k.
        c.insert(0, Complex::new(0.0, 0.0));
        for k in 0..c.len() - 1 {
            let next = c[k + 1];
            c[k] -= r * next;
        }
    }
    c.iter().map(|z| z.re).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::standard_normal;

    /// Example 1, eq. (36): A(z^-1) and the paper's B(z^-1) (delay d = 1).
    const MOTOR_A: [f64; 3] = [1.0, -1.088, 0.2369];
    const MOTOR_B: [f64; 2] = [0.009201, 0.005709];
    const MOTOR_TS: f64 = 0.1;

    fn motor() -> ContinuousModel {
        let b = [0.0, MOTOR_B[0], MOTOR_B[1]];
        inverse_zoh(&MOTOR_A, &b, MOTOR_TS).unwrap()
    }

    fn plant(model: &ContinuousModel) -> ContinuousPlant {
        ContinuousPlant::new(&model.num, &model.den).unwrap()
    }

    /// y(0), y(h), ..., y(k h) under a step of size u.
    fn step_response(p: &mut ContinuousPlant, u: f64, h: f64, steps: usize) -> Vec<f64> {
        let mut y = vec![p.output(u).unwrap()];
        for _ in 0..steps {
            p.advance(u, h).unwrap();
            y.push(p.output(u).unwrap());
        }
        y
    }

    fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
        assert_eq!(got.len(), want.len(), "{what}: lengths");
        let scale = want.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= tol * scale,
                "{what}[{k}]: {g:e} vs {w:e} (relative {:e})",
                (g - w).abs() / scale
            );
        }
    }

    /// The product of polynomials in ascending powers.
    fn multiply(p: &[f64], q: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; p.len() + q.len() - 1];
        for (i, pi) in p.iter().enumerate() {
            for (j, qj) in q.iter().enumerate() {
                r[i + j] += pi * qj;
            }
        }
        r
    }

    #[test]
    fn example_1_samples_back_to_the_papers_arx_model() {
        let m = motor();
        assert_eq!(m.den.len(), 3);
        assert_eq!(m.num[2], 0.0, "strictly proper");
        let sampled = zoh_discretize(&m.num, &m.den, MOTOR_TS).unwrap();
        assert_close(&sampled.a, &MOTOR_A, 1e-12, "a");
        assert_close(&sampled.b, &[0.0, MOTOR_B[0], MOTOR_B[1]], 1e-12, "b");
    }

    #[test]
    fn example_1_inverse_agrees_with_partial_fractions() {
        // H(z) = (b0 z + b1) / ((z - p0)(z - p1)) = Σ r_i / (z - p_i), and
        // c / (s - λ) samples to c (p - 1) / λ / (z - p) with p = e^(λ Ts).
        let (a1, a2) = (MOTOR_A[1], MOTOR_A[2]);
        let root = (a1 * a1 - 4.0 * a2).sqrt();
        let p = [(-a1 + root) / 2.0, (-a1 - root) / 2.0];
        let residue = |i: usize| (MOTOR_B[0] * p[i] + MOTOR_B[1]) / (p[i] - p[1 - i]);
        let lambda = p.map(|pi| pi.ln() / MOTOR_TS);
        let c: Vec<f64> = (0..2)
            .map(|i| residue(i) * lambda[i] / (p[i] - 1.0))
            .collect();
        let m = motor();
        let num = [-(c[0] * lambda[1] + c[1] * lambda[0]), c[0] + c[1], 0.0];
        let den = [lambda[0] * lambda[1], -(lambda[0] + lambda[1]), 1.0];
        assert_close(&m.num, &num, 1e-13, "num");
        assert_close(&m.den, &den, 1e-13, "den");
    }

    #[test]
    fn example_1_stepped_at_ts_follows_the_arx_difference_equation() {
        let mut p = plant(&motor());
        let u: Vec<f64> = (0..300).map(|t| standard_normal(11, t)).collect();
        let (mut y_arx, mut y_plant) = (vec![0.0; u.len()], Vec::new());
        for t in 0..u.len() {
            // y(t) = 1.088 y(t-1) - 0.2369 y(t-2) + b0 u(t-1) + b1 u(t-2)
            let past = |v: &[f64], j: usize| if t >= j { v[t - j] } else { 0.0 };
            y_arx[t] = -MOTOR_A[1] * past(&y_arx, 1) - MOTOR_A[2] * past(&y_arx, 2)
                + MOTOR_B[0] * past(&u, 1)
                + MOTOR_B[1] * past(&u, 2);
            y_plant.push(p.output(u[t]).unwrap());
            p.advance(u[t], MOTOR_TS).unwrap();
        }
        assert_close(&y_plant, &y_arx, 1e-10, "y");
    }

    #[test]
    fn steps_of_any_size_compose() {
        let high = ContinuousModel {
            num: vec![2.0, 3.0, -0.5, 0.1],
            den: multiply(&multiply(&[1.0, 1.0], &[9.0, 0.6, 1.0]), &[20.0, 4.0, 1.0]),
        };
        for model in [motor(), high] {
            let mut warm = plant(&model);
            for t in 0..15 {
                warm.advance(standard_normal(5, t), 0.07).unwrap();
            }
            let u = 0.8;
            let mut one = warm.clone();
            one.advance(u, MOTOR_TS).unwrap();
            let mut tenths = warm.clone();
            for _ in 0..10 {
                tenths.advance(u, MOTOR_TS / 10.0).unwrap();
            }
            let mut uneven = warm.clone();
            let parts = [0.013, 0.002, 0.031, 0.0005, 0.0195, 0.024, 0.01];
            for h in parts {
                uneven.advance(u, h).unwrap();
            }
            let want = one.output(u).unwrap();
            for (what, p) in [("10 x Ts/10", &tenths), ("7 uneven", &uneven)] {
                let got = p.output(u).unwrap();
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs(),
                    "{what}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn low_order_step_responses_match_closed_forms() {
        let exact = |num: &[f64], den: &[f64], h: f64, steps: usize, f: &dyn Fn(f64) -> f64| {
            let mut p = ContinuousPlant::new(num, den).unwrap();
            let got = step_response(&mut p, 1.0, h, steps);
            let want: Vec<f64> = (0..=steps).map(|k| f(k as f64 * h)).collect();
            assert_close(&got, &want, 1e-13, &format!("{num:?}/{den:?}"));
        };
        // 1/(s + a): y = (1 - e^(-a t)) / a, also stiff with a long step.
        exact(&[1.0], &[3.0, 1.0], 0.25, 20, &|t| {
            (1.0 - (-3.0 * t).exp()) / 3.0
        });
        exact(&[1.0], &[1e6, 1.0], 1e3, 3, &|t| {
            (1.0 - (-1e6 * t).exp()) / 1e6
        });
        // 1/s and 1/s²: y = t and t²/2.
        exact(&[1.0], &[0.0, 1.0], 0.3, 10, &|t| t);
        exact(&[1.0], &[0.0, 0.0, 1.0], 0.3, 10, &|t| t * t / 2.0);
        // ω² / (s² + 2ζω s + ω²), underdamped.
        let (zeta, w) = (0.3_f64, 2.0_f64);
        let wd = w * (1.0 - zeta * zeta).sqrt();
        exact(&[w * w], &[w * w, 2.0 * zeta * w, 1.0], 0.37, 30, &|t| {
            1.0 - (-zeta * w * t).exp()
                * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
        });
    }

    #[test]
    fn sixth_order_response_matches_rk4() {
        let den = multiply(
            &multiply(&[1.0, 1.0], &[0.5, 1.0]),
            &multiply(&[9.0, 0.6, 1.0], &[20.0, 4.0, 1.0]),
        );
        let num = [2.0, 3.0, -0.5, 0.1];
        let n = den.len() - 1;
        let (hold, substeps, holds) = (0.05, 50, 160);
        let input = |j: usize| (0.7 * j as f64).sin();
        // w = (w, w', ..., w^(n-1)) with den(s) w = u, y = num(s) w.
        let derivative = |w: &[f64], u: f64| -> Vec<f64> {
            let mut dw: Vec<f64> = w[1..].to_vec();
            let top = (u - (0..n).map(|k| den[k] * w[k]).sum::<f64>()) / den[n];
            dw.push(top);
            dw
        };
        let axpy = |w: &[f64], k: &[f64], c: f64| -> Vec<f64> {
            w.iter().zip(k).map(|(a, b)| a + c * b).collect()
        };
        let mut w = vec![0.0; n];
        let mut want = Vec::new();
        let dt = hold / substeps as f64;
        for j in 0..holds {
            want.push(num.iter().zip(&w).map(|(c, x)| c * x).sum::<f64>());
            let u = input(j);
            for _ in 0..substeps {
                let k1 = derivative(&w, u);
                let k2 = derivative(&axpy(&w, &k1, dt / 2.0), u);
                let k3 = derivative(&axpy(&w, &k2, dt / 2.0), u);
                let k4 = derivative(&axpy(&w, &k3, dt), u);
                for i in 0..n {
                    w[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
        }
        let mut p = ContinuousPlant::new(&num, &den).unwrap();
        let mut got = Vec::new();
        for j in 0..holds {
            got.push(p.output(input(j)).unwrap());
            p.advance(input(j), hold).unwrap();
        }
        assert_close(&got, &want, 1e-9, "y");
    }

    #[test]
    fn zoh_discretize_matches_closed_forms() {
        let ts: f64 = 0.2;
        let e = (-3.0 * ts).exp();
        // 1/(s + 3) -> ((1 - e^(-3 Ts)) / 3) z^-1 / (1 - e^(-3 Ts) z^-1).
        let d = zoh_discretize(&[1.0], &[3.0, 1.0], ts).unwrap();
        assert_close(&d.a, &[1.0, -e], 1e-15, "a");
        assert_close(&d.b, &[0.0, (1.0 - e) / 3.0], 1e-15, "b");
        // (s + 3)/(s + 1) = 1 + 2/(s + 1) -> B = (1 - q z^-1) + 2 (1 - q) z^-1.
        let q = (-ts).exp();
        let d = zoh_discretize(&[3.0, 1.0], &[1.0, 1.0], ts).unwrap();
        assert_close(&d.a, &[1.0, -q], 1e-15, "a");
        assert_close(&d.b, &[1.0, 2.0 - 3.0 * q], 1e-15, "b");
        // 1/s² -> (Ts²/2) (z^-1 + z^-2) / (1 - z^-1)².
        let d = zoh_discretize(&[1.0], &[0.0, 0.0, 1.0], ts).unwrap();
        assert_close(&d.a, &[1.0, -2.0, 1.0], 1e-15, "a");
        assert_close(&d.b, &[0.0, ts * ts / 2.0, ts * ts / 2.0], 1e-15, "b");
    }

    #[test]
    fn inverse_zoh_recovers_complex_repeated_and_biproper_plants() {
        let cases = [
            (vec![1.5], vec![1.0], 0.1),
            (vec![2.0, 0.5, 1.0], vec![4.0, 0.4, 1.0], 0.2),
            (
                vec![3.0, 1.0],
                multiply(&multiply(&[0.0, 1.0], &[1.0, 2.0, 1.0]), &[5.0, 2.0, 1.0]),
                0.1,
            ),
        ];
        // The inverse problem loses digits as the sampled poles crowd near
        // z = 1 (here s = 0, -1, -1 at Ts = 0.1), hence 1e-9.
        for (num, den, ts) in cases {
            let d = zoh_discretize(&num, &den, ts).unwrap();
            let m = inverse_zoh(&d.a, &d.b, ts).unwrap();
            let mut padded = num.clone();
            padded.resize(den.len(), 0.0);
            assert_close(&m.den, &den, 1e-9, "den");
            assert_close(&m.num, &padded, 1e-9, "num");
        }
    }

    #[test]
    fn biproper_plant_feeds_through() {
        // (s + 3)/(s + 1): y = u at once, step response 3 - 2 e^(-t).
        let mut p = ContinuousPlant::new(&[3.0, 1.0], &[1.0, 1.0]).unwrap();
        assert!(p.has_direct_feedthrough());
        assert_eq!(p.output(2.0).unwrap(), 2.0);
        let got = step_response(&mut p, 1.0, 0.5, 8);
        let want: Vec<f64> = (0..=8)
            .map(|k| 3.0 - 2.0 * (-0.5 * k as f64).exp())
            .collect();
        assert_close(&got, &want, 1e-14, "y");
        assert!(!plant(&motor()).has_direct_feedthrough());
    }

    #[test]
    fn order_zero_is_a_static_gain() {
        let mut p = ContinuousPlant::new(&[3.0, 0.0], &[2.0, 0.0, 0.0]).unwrap();
        assert_eq!(p.order(), 0);
        assert!(p.has_direct_feedthrough());
        p.advance(4.0, 0.3).unwrap();
        assert_eq!(p.output(-2.0).unwrap(), -3.0);
        assert_eq!(p.elapsed(), 0.3);
        let zero = ContinuousPlant::new(&[], &[2.0]).unwrap();
        assert!(!zero.has_direct_feedthrough());
        assert_eq!(zero.output(5.0).unwrap(), 0.0);
    }

    #[test]
    fn scaling_num_and_den_together_changes_nothing() {
        let (num, den) = ([1.0, 0.5, 2.0], [4.0, 0.4, 3.0]);
        let response = |k: f64| {
            let num: Vec<f64> = num.iter().map(|v| v * k).collect();
            let den: Vec<f64> = den.iter().map(|v| v * k).collect();
            let mut p = ContinuousPlant::new(&num, &den).unwrap();
            step_response(&mut p, 1.0, 0.3, 20)
        };
        let base = response(1.0);
        for k in [1e-3, 7.5, -2.0, 1e120] {
            assert_close(&response(k), &base, 1e-13, &format!("scaled by {k}"));
        }
    }

    #[test]
    fn rejects_bad_coefficients_by_name_and_rule() {
        let err = |num: &[f64], den: &[f64]| ContinuousPlant::new(num, den).unwrap_err();
        let e = err(&[1.0, 0.0, 0.0, f64::NAN], &[1.0, 1.0, 1.0, 1.0]);
        assert_eq!(e.parameter, "num[3]");
        assert_eq!(
            e.to_string(),
            "parameter num[3] is NaN: coefficients must be finite"
        );
        assert_eq!(err(&[1.0], &[f64::INFINITY, 1.0]).parameter, "den[0]");
        let e = err(&[1.0], &[0.0, 0.0]);
        assert_eq!(e.parameter, "den");
        assert!(e.rule.contains("all zero"), "{e}");
        assert_eq!(err(&[1.0], &[]).parameter, "den");
        let e = err(&[1.0, 0.0, 2.0], &[1.0, 1.0]);
        assert_eq!(e.parameter, "num[2]");
        assert!(
            e.rule.contains("proper") && e.rule.contains("order 1"),
            "{e}"
        );
        let e = err(&[1.0], &[1.0; 10]);
        assert_eq!(e.parameter, "den");
        assert!(e.rule.contains("at most 9"), "{e}");
        assert_eq!(err(&[1e300], &[1.0, 1e-300]).parameter, "den[1]");
        let ts = zoh_discretize(&[1.0], &[1.0, 1.0], 0.0).unwrap_err();
        assert_eq!(ts.parameter, "Ts");
    }

    #[test]
    fn inverse_zoh_rejects_what_no_sampled_plant_gives() {
        let e = inverse_zoh(&[1.0, 0.5], &[0.0, 1.0], 0.1).unwrap_err();
        assert_eq!(e.parameter, "a");
        assert!(e.rule.contains("real root z = -0.5"), "{e}");
        let e = inverse_zoh(&[1.0, -0.5], &[0.0, 1.0, 1.0], 0.1).unwrap_err();
        assert_eq!(e.parameter, "b[2]");
        assert_eq!(
            inverse_zoh(&[0.0, 1.0], &[1.0], 0.1).unwrap_err().parameter,
            "a[0]"
        );
        assert_eq!(
            inverse_zoh(&[1.0, -0.5], &[0.0, 1.0], f64::NAN)
                .unwrap_err()
                .parameter,
            "Ts"
        );
        assert_eq!(
            inverse_zoh(&[1.0, f64::NAN], &[0.0, 1.0], 0.1)
                .unwrap_err()
                .parameter,
            "a[1]"
        );
    }

    #[test]
    fn unstable_plant_stops_at_the_bound_and_keeps_its_state() {
        // 1/(s - 1) from rest under u = 1: x(t) = e^t - 1 passes 1e100
        // between t = 230 (7.7e99) and t = 231 (2.1e100).
        let mut p = ContinuousPlant::new(&[1.0], &[-1.0, 1.0]).unwrap();
        let error = loop {
            if let Err(e) = p.advance(1.0, 1.0) {
                break e;
            }
            assert!(p.elapsed() < 1000.0, "never left the bound");
        };
        match &error {
            SimulationError::OutOfRange {
                elapsed, signal, ..
            } => {
                assert_eq!(*elapsed, 231.0);
                assert_eq!(signal, "x[0]");
            }
            other => panic!("unexpected {other:?}"),
        }
        let message = error.to_string();
        assert!(
            message.starts_with("x[0] = 2.") && message.contains("t = 231 "),
            "{message}"
        );
        assert!(message.contains("exceeds the bound 1e100"), "{message}");
        assert_eq!(p.elapsed(), 230.0);
        let y = p.output(1.0).unwrap();
        assert!((y / (230f64.exp() - 1.0) - 1.0).abs() < 1e-12, "{y}");
    }

    #[test]
    fn rejects_bad_steps_and_inputs() {
        let mut p = ContinuousPlant::new(&[1.0], &[-1.0, 1.0]).unwrap();
        for h in [-0.1, f64::NAN, f64::INFINITY] {
            let e = p.advance(1.0, h).unwrap_err();
            assert!(matches!(e, SimulationError::Step { .. }), "{e}");
        }
        let e = p.advance(f64::NAN, 0.1).unwrap_err();
        assert_eq!(e.to_string(), "input u = NaN at t = 0: it must be finite");
        assert!(p.output(f64::INFINITY).is_err());
        // e^800 overflows.
        let e = p.advance(1.0, 800.0).unwrap_err();
        assert!(matches!(e, SimulationError::Transition { .. }), "{e}");
        p.advance(1.0, 0.5).unwrap();
        let y = p.output(0.0).unwrap();
        p.advance(1.0, 0.0).unwrap();
        assert_eq!(p.output(0.0).unwrap(), y, "h = 0 changes nothing");
        assert_eq!(p.elapsed(), 0.5);
    }

    #[test]
    fn persist_round_trip_restores_identical_behaviour() {
        let model = ContinuousModel {
            num: vec![2.0, 3.0, -0.5, 0.1],
            den: multiply(&[1.0, 1.0], &multiply(&[9.0, 0.6, 1.0], &[20.0, 4.0, 1.0])),
        };
        let mut p = plant(&model);
        for t in 0..20 {
            p.advance(standard_normal(3, t), 0.1).unwrap();
        }
        let mut e = Encoder::new();
        p.save(&mut e);
        let saved = e.into_bytes();
        let saved_elapsed = p.elapsed();
        let run = |p: &mut ContinuousPlant| -> Vec<f64> {
            (20..50)
                .map(|t| {
                    let u = standard_normal(3, t);
                    p.advance(u, 0.1 + 0.01 * (t % 3) as f64).unwrap();
                    p.output(u).unwrap()
                })
                .collect()
        };
        let want = run(&mut p);
        let mut q = plant(&model);
        q.restore(&mut Decoder::new(&saved)).unwrap();
        assert_eq!(q.elapsed(), saved_elapsed);
        assert_eq!(run(&mut q), want);
        let mut other = plant(&motor());
        assert!(other.restore(&mut Decoder::new(&saved)).is_err());
    }
}
