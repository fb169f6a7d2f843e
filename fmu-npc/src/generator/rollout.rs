//! The control prediction generator as a direct recursion, eqs. (3), (4) and
//! (8): simulate the plant model forward from the newest measurement used and
//! run the nominal controller `C u(t+i|t) = D e(t+d+i|t)` over the horizon.
//!
//! This formulation shares nothing with the closed form of eq. (21) but the
//! design data: no Diophantine equation, no matrices. It is the oracle the
//! closed form is tested against.

use super::design::Design;

/// The signals the generator knows at sample `t`.
pub struct Histories<'a> {
    /// `y(τ)` for `τ <= t - f`: measured, or predicted by the model where
    /// no measurement arrived.
    pub output: &'a dyn Fn(i64) -> f64,
    /// `u(τ|τ)` for `τ < t`, the first control of each earlier packet.
    pub control: &'a dyn Fn(i64) -> f64,
    /// The reference `r(τ)` as known at sample `t`.
    pub reference: &'a dyn Fn(i64) -> f64,
}

/// Model prediction of `y(target)` from the outputs up to `newest` and the
/// controls given by `control`, by iterating eq. (1).
fn predict(
    design: &Design,
    newest: i64,
    target: i64,
    output: &dyn Fn(i64) -> f64,
    control: &dyn Fn(i64) -> f64,
) -> f64 {
    let a = design.a();
    let b = design.b();
    let d = design.plant_delay() as i64;
    let n = a.degree() as i64;
    let mut w: Vec<f64> = (newest - n + 1..=newest).map(output).collect();
    for tau in newest + 1..=target {
        let len = w.len();
        let mut acc = 0.0;
        for j in 0..=b.degree() as i64 {
            acc += b.coeff(j as usize) * control(tau - d - j);
        }
        for j in 1..=n {
            acc -= a.coeff(j as usize) * w[len - j as usize];
        }
        w.push(acc / a.coeff(0));
    }
    *w.last().expect("the window holds at least one sample")
}

/// `u(t+i|t)` for `i = 0..=N` by the recursion of eqs. (3)-(8).
pub fn rollout(design: &Design, t: i64, h: &Histories) -> Vec<f64> {
    let horizon = design.horizon() as i64;
    let d = design.plant_delay() as i64;
    let f = design.feedback_delay() as i64;
    let (a, b, c, dd) = (design.a(), design.b(), design.c(), design.d());
    let mut packet: Vec<f64> = Vec::with_capacity(horizon as usize + 1);
    // Predictions ŷ(t+d+i|t) made in this packet.
    let mut predicted: Vec<f64> = Vec::with_capacity(horizon as usize + 1);
    for i in 0..=horizon {
        // The known part of ŷ(t+d+i|t): the prediction with u(t+i|t) = 0.
        let known = {
            let control = |tau: i64| -> f64 {
                if tau < t {
                    (h.control)(tau)
                } else if tau < t + i {
                    packet[(tau - t) as usize]
                } else {
                    0.0
                }
            };
            predict(design, t - f, t + d + i, h.output, &control)
        };
        // u(t+i|t) enters ŷ(t+d+i|t) through b0 / a0.
        let gain = b.coeff(0) / a.coeff(0);
        let error_at = |l: i64| -> f64 {
            let tau = t + d + i - l;
            let prediction = if l <= i {
                predicted[(i - l) as usize]
            } else {
                let made_at = t + i - l;
                predict(design, made_at - f, made_at + d, h.output, h.control)
            };
            (h.reference)(tau) - prediction
        };
        let control_at = |l: i64| -> f64 {
            let tau = t + i - l;
            if tau < t {
                (h.control)(tau)
            } else {
                packet[(tau - t) as usize]
            }
        };
        let mut rhs = dd.coeff(0) * ((h.reference)(t + d + i) - known);
        for l in 1..=dd.degree() as i64 {
            rhs += dd.coeff(l as usize) * error_at(l);
        }
        for l in 1..=c.degree() as i64 {
            rhs -= c.coeff(l as usize) * control_at(l);
        }
        let u = rhs / (c.coeff(0) + dd.coeff(0) * gain);
        packet.push(u);
        predicted.push(known + gain * u);
    }
    packet
}
