//! The closed-loop characteristic polynomials of Section 3: eq. (29) for
//! constant delays and eq. (34) for one tuple of forward delays.
//!
//! From eq. (24), `u(t|t) (1 + S_0 z^-1) = P_0 r - Q_0 y(t-f)`, and eq. (26)
//! gives the k-step prediction as
//!
//! ```text
//! u(t+k|t) = ... - G_k / (1 + S_0 z^-1) y(t-f),
//! G_k = Q_k (1 + S_0 z^-1) - Q_0 S_k z^-1,
//! ```
//!
//! where, as errata 10 says, z^-1 takes u(t|t) to u(t-1|t-1). With the
//! compensator applying `u(t) = u(t|t-k)` (eq. (27)) the loop
//! `A y = z^-d B u` has the characteristic polynomial (29)
//!
//! ```text
//! A (1 + S_0 z^-1) + z^-(d+f+k) B G_k,
//! ```
//!
//! and for the delay tuple `(k_0, ..., k_m)` of eq. (31) the paper's (34)
//!
//! ```text
//! A (1 + S_0 z^-1) + z^-(d+f) Σ_i b_i G_{k_i} z^-(i+k_i).
//! ```
//!
//! Both assume an exact model and a generator whose `f` equals the backward
//! delay (assumption c). `Q_i` and `S_i` do not depend on the horizon N for
//! `i <= N` (row i of the lower triangular system (20) involves rows 0..=i
//! only), so a delay k beyond the design's N is analysed with the design's
//! horizon raised to k: the loop a compensator with N >= k would run.

use crate::generator::{ClosedForm, Design};
use crate::poly::Poly;

/// `1 + S_0 z^-1` and `G_k` for `k = 0..=max_forward`, from one design.
#[derive(Clone, Debug)]
pub struct DelayPolynomials {
    a: Poly,
    b: Poly,
    /// `d + f`: the plant delay plus the backward delay.
    loop_delay: usize,
    one_plus_s0: Poly,
    q: Vec<Poly>,
    s: Vec<Poly>,
    g: Vec<Poly>,
}

impl DelayPolynomials {
    /// The polynomials of `design` (its `f` is the backward delay) for
    /// forward delays `0..=max_forward`; the horizon is raised to
    /// `max_forward` when it is shorter (see the module documentation).
    pub fn new(design: &Design, max_forward: usize) -> Self {
        let horizon = design.horizon().max(max_forward);
        let form = ClosedForm::new(&design.with_horizon(horizon));
        let q: Vec<Poly> = (0..=max_forward).map(|i| Poly::new(form.q(i))).collect();
        let s: Vec<Poly> = (0..=max_forward).map(|i| Poly::new(form.s(i))).collect();
        let one_plus_s0 = &Poly::one() + &s[0].delayed(1);
        let g = (0..=max_forward)
            .map(|k| {
                if k == 0 {
                    // G_0 = Q_0 (1 + S_0 z^-1) - Q_0 S_0 z^-1 = Q_0, exactly.
                    q[0].clone()
                } else {
                    &(&q[k] * &one_plus_s0) - &(&q[0] * &s[k]).delayed(1)
                }
            })
            .collect();
        DelayPolynomials {
            a: design.a().clone(),
            b: design.b().clone(),
            loop_delay: design.plant_delay() + design.feedback_delay(),
            one_plus_s0,
            q,
            s,
            g,
        }
    }

    /// The largest forward delay these polynomials cover.
    pub fn max_forward(&self) -> usize {
        self.g.len() - 1
    }

    /// `Q_k` of eq. (21).
    pub fn q(&self, k: usize) -> &Poly {
        &self.q[k]
    }

    /// `S_k` of eq. (21).
    pub fn s(&self, k: usize) -> &Poly {
        &self.s[k]
    }

    /// `1 + S_0 z^-1`, the denominator of eq. (25).
    pub fn one_plus_s0(&self) -> &Poly {
        &self.one_plus_s0
    }

    /// `G_k = Q_k (1 + S_0 z^-1) - Q_0 S_k z^-1`, the numerator of eq. (26).
    pub fn g(&self, k: usize) -> &Poly {
        &self.g[k]
    }

    /// The characteristic polynomial (29) for the constant forward delay k,
    /// in z^-1 (coefficient i multiplies z^-i).
    ///
    /// # Panics
    /// If `k > max_forward()`.
    pub fn fixed(&self, k: usize) -> Poly {
        self.tuple(&vec![k; self.b.degree() + 1])
    }

    /// The characteristic polynomial (34) of the delay tuple
    /// `ages = (k_0, ..., k_m)`, `m = deg B`: `k_i` is the age of the
    /// prediction applied at `t - i`.
    ///
    /// # Panics
    /// If `ages.len() != deg B + 1` or an age exceeds `max_forward()`.
    pub fn tuple(&self, ages: &[usize]) -> Poly {
        assert_eq!(
            ages.len(),
            self.b.degree() + 1,
            "one age per coefficient of B"
        );
        let mut feedback = Poly::default();
        for (i, &k) in ages.iter().enumerate() {
            let term = self.g[k].scaled(self.b.coeff(i)).delayed(i + k);
            feedback = &feedback + &term;
        }
        &(&self.a * &self.one_plus_s0) + &feedback.delayed(self.loop_delay)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::examples::{dc_motor, pendulum};

    fn assert_same(a: &Poly, b: &Poly, tol: f64, what: &str) {
        let n = a.coeffs().len().max(b.coeffs().len());
        for i in 0..n {
            assert!(
                (a.coeff(i) - b.coeff(i)).abs() <= tol,
                "{what}: coefficient {i}: {} vs {}",
                a.coeff(i),
                b.coeff(i)
            );
        }
    }

    #[test]
    fn q_and_s_do_not_depend_on_the_horizon() {
        for f in [0, 3, 40] {
            let short = ClosedForm::new(&dc_motor(4, f));
            let long = ClosedForm::new(&dc_motor(30, f));
            for i in 0..=4 {
                assert_eq!(short.q(i), long.q(i), "Q_{i}, f = {f}");
                assert_eq!(short.s(i), long.s(i), "S_{i}, f = {f}");
            }
        }
    }

    #[test]
    fn zero_delays_give_the_nominal_loop_c_a_plus_d_b() {
        // Errata 9: with N = 0, f = 0 and k = 0 the loop is C A + D B (up to
        // the normalisation of u(t|t) by c0 + d0 b0 / a0).
        for design in [pendulum(0, 0), dc_motor(0, 0)] {
            let p = DelayPolynomials::new(&design, 0).fixed(0);
            let nominal = &(design.c() * design.a()) + &(design.d() * design.b());
            assert_same(
                &p.scaled(design.denominator()),
                &nominal,
                1e-12,
                "C A + D B",
            );
        }
    }

    #[test]
    fn exact_compensation_keeps_the_nominal_loop_as_a_factor() {
        // With an exact model and f equal to the backward delay, a packet
        // predicts what the plant will do, so the nominal loop C A + D B is a
        // factor of (29): its roots are roots of (29).
        let design = pendulum(6, 3);
        let polys = DelayPolynomials::new(&design, 6);
        let nominal = &(design.c() * design.a()) + &(design.d() * design.b());
        for k in 0..=6 {
            let p = polys.fixed(k);
            // Remainder of p / nominal by long division from the top power of z.
            let mut rem: Vec<f64> = p.coeffs().to_vec();
            let nd = nominal.degree();
            let lead = nominal.coeff(nd);
            for top in (nd..rem.len()).rev() {
                let factor = rem[top] / lead;
                for j in 0..=nd {
                    rem[top - nd + j] -= factor * nominal.coeff(j);
                }
            }
            let scale = p.coeffs().iter().fold(0.0f64, |m, c| m.max(c.abs()));
            for (i, r) in rem[..nd].iter().enumerate() {
                assert!(r.abs() < 1e-9 * scale, "k = {k}: remainder {i} is {r}");
            }
        }
    }

    #[test]
    fn the_tuple_polynomial_of_equal_ages_is_the_fixed_delay_polynomial() {
        let polys = DelayPolynomials::new(&dc_motor(5, 7), 5);
        for k in 0..=5 {
            assert_same(&polys.tuple(&[k, k]), &polys.fixed(k), 0.0, "k");
        }
        // Ages (0, 1): b0 sees G_0 with no extra shift, b1 sees G_1 two
        // samples late, written out term by term.
        let d = 1 + 7;
        let expected = &(&(polys.a.clone()) * polys.one_plus_s0())
            + &(&polys.g(0).scaled(0.009201).delayed(d)
                + &polys.g(1).scaled(0.005709).delayed(d + 2));
        assert_same(&polys.tuple(&[0, 1]), &expected, 1e-15, "(0, 1)");
    }
}
