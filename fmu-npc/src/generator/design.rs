//! The design data of a control prediction generator and its validation.

use crate::packet::MAX_HORIZON;
use crate::poly::Poly;
use std::fmt;

/// Bounds on the delays, chosen to keep every buffer small and bounded.
pub const MAX_PLANT_DELAY: usize = 10_000;
pub const MAX_FEEDBACK_DELAY: usize = 10_000;
/// The number of coefficients of each polynomial (degree at most 8).
pub const COEFFICIENTS: usize = 9;

/// A parameter that breaks a rule, named as in the paper and the FMUs.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterError {
    /// The parameter, e.g. `A[0]` or `N`.
    pub parameter: String,
    /// The rule it breaks, e.g. `must be nonzero`.
    pub rule: String,
}

impl ParameterError {
    pub fn new(parameter: impl Into<String>, rule: impl Into<String>) -> Self {
        ParameterError {
            parameter: parameter.into(),
            rule: rule.into(),
        }
    }
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter {} {}", self.parameter, self.rule)
    }
}

impl std::error::Error for ParameterError {}

/// Checks that every coefficient is finite and returns the polynomial.
pub fn finite_poly(name: &str, coeffs: &[f64]) -> Result<Poly, ParameterError> {
    for (i, c) in coeffs.iter().enumerate() {
        if !c.is_finite() {
            return Err(ParameterError::new(
                format!("{name}[{i}]"),
                format!("is {c}: coefficients must be finite"),
            ));
        }
    }
    Ok(Poly::new(coeffs))
}

/// The plant model and nominal controller the generator is built from.
///
/// Plant model (1): `A(z^-1) y(t) = z^-d B(z^-1) u(t)`.
/// Nominal controller (2): `C(z^-1) u(t) = D(z^-1) e(t + d)` with
/// `e(t + d) = r(t + d) - ŷ(t + d)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    a: Poly,
    b: Poly,
    plant_delay: usize,
    c: Poly,
    d: Poly,
    horizon: usize,
    feedback_delay: usize,
}

impl Design {
    /// Validates the design: `a[0] != 0`, `delay >= 1`, `0 <= horizon <= 32`,
    /// finite coefficients, and a nonzero denominator `c0 + d0 b0 / a0` of
    /// the implicit solve for `u(t + i | t)` (the diagonal of `L + M`).
    pub fn new(
        a: &[f64],
        b: &[f64],
        plant_delay: i64,
        c: &[f64],
        d: &[f64],
        horizon: i64,
        feedback_delay: i64,
    ) -> Result<Self, ParameterError> {
        let a = finite_poly("A", a)?;
        let b = finite_poly("B", b)?;
        let c = finite_poly("C", c)?;
        let d = finite_poly("D", d)?;
        if a.coeff(0) == 0.0 {
            return Err(ParameterError::new(
                "A[0]",
                "must be nonzero (it scales y(t) in A(z^-1) y(t) = z^-d B(z^-1) u(t))",
            ));
        }
        if !(1..=MAX_PLANT_DELAY as i64).contains(&plant_delay) {
            return Err(ParameterError::new(
                "delay",
                format!("is {plant_delay}: the plant delay d must be in 1..={MAX_PLANT_DELAY}"),
            ));
        }
        if !(0..=MAX_HORIZON as i64).contains(&horizon) {
            return Err(ParameterError::new(
                "N",
                format!("is {horizon}: the horizon must be in 0..={MAX_HORIZON}"),
            ));
        }
        if !(0..=MAX_FEEDBACK_DELAY as i64).contains(&feedback_delay) {
            return Err(ParameterError::new(
                "feedbackDelay",
                format!(
                    "is {feedback_delay}: the backward delay f must be in 0..={MAX_FEEDBACK_DELAY}"
                ),
            ));
        }
        let denominator = c.coeff(0) + d.coeff(0) * b.coeff(0) / a.coeff(0);
        if denominator == 0.0 || !denominator.is_finite() {
            return Err(ParameterError::new(
                "C[0]",
                format!(
                    "gives c0 + d0*b0/a0 = {denominator}: the implicit solve for u(t+i|t) \
                     needs it nonzero (C[0]={}, D[0]={}, B[0]={}, A[0]={})",
                    c.coeff(0),
                    d.coeff(0),
                    b.coeff(0),
                    a.coeff(0)
                ),
            ));
        }
        Ok(Design {
            a,
            b,
            plant_delay: plant_delay as usize,
            c,
            d,
            horizon: horizon as usize,
            feedback_delay: feedback_delay as usize,
        })
    }

    pub fn a(&self) -> &Poly {
        &self.a
    }
    pub fn b(&self) -> &Poly {
        &self.b
    }
    /// The plant delay d of eq. (1).
    pub fn plant_delay(&self) -> usize {
        self.plant_delay
    }
    pub fn c(&self) -> &Poly {
        &self.c
    }
    pub fn d(&self) -> &Poly {
        &self.d
    }
    /// The horizon N: a packet holds u(t|t) ... u(t+N|t).
    pub fn horizon(&self) -> usize {
        self.horizon
    }
    /// The backward delay f of assumption c).
    pub fn feedback_delay(&self) -> usize {
        self.feedback_delay
    }

    /// The same design with another backward delay, for delay sweeps.
    pub fn with_feedback_delay(&self, feedback_delay: usize) -> Self {
        Design {
            feedback_delay,
            ..self.clone()
        }
    }

    /// The same design with another horizon, for stability analysis.
    pub fn with_horizon(&self, horizon: usize) -> Self {
        Design {
            horizon,
            ..self.clone()
        }
    }

    /// `c0 + d0 b0 / a0`, the diagonal of `L + M`.
    pub fn denominator(&self) -> f64 {
        self.c.coeff(0) + self.d.coeff(0) * self.b.coeff(0) / self.a.coeff(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::examples::try_dc_motor;

    #[test]
    fn accepts_the_papers_example() {
        let d = try_dc_motor(25, 25).unwrap();
        assert_eq!(d.a().degree(), 2);
        assert_eq!(d.horizon(), 25);
        assert!((d.denominator() - (1.0 + 0.5 * 0.009201)).abs() < 1e-15);
    }

    #[test]
    fn names_the_parameter_that_breaks_a_rule() {
        assert_eq!(try_dc_motor(33, 0).unwrap_err().parameter, "N");
        assert_eq!(try_dc_motor(-1, 0).unwrap_err().parameter, "N");
        assert_eq!(try_dc_motor(3, -2).unwrap_err().parameter, "feedbackDelay");
        let e = Design::new(&[0.0, 1.0], &[1.0], 1, &[1.0], &[1.0], 1, 0).unwrap_err();
        assert_eq!(e.parameter, "A[0]");
        let e = Design::new(&[1.0], &[1.0], 0, &[1.0], &[1.0], 1, 0).unwrap_err();
        assert_eq!(e.parameter, "delay");
        let e = Design::new(&[1.0], &[1.0, f64::NAN], 1, &[1.0], &[1.0], 1, 0).unwrap_err();
        assert_eq!(e.parameter, "B[1]");
        // c0 + d0 b0 / a0 = 1 - 1 * 2 / 2 = 0.
        let e = Design::new(&[2.0], &[2.0], 1, &[1.0], &[-1.0], 1, 0).unwrap_err();
        assert_eq!(e.parameter, "C[0]");
        assert!(e.to_string().contains("c0 + d0*b0/a0"), "{e}");
    }
}
