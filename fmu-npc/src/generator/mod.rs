//! The control prediction generator of Section 2.2.

pub mod closed_form;
pub mod design;
pub mod examples;
pub mod rollout;
pub mod runtime;

pub use closed_form::ClosedForm;
pub use design::{Design, ParameterError};
pub use runtime::{ControlPredictionGenerator, Measurement};

#[cfg(test)]
mod tests {
    use super::examples::dc_motor;
    use super::rollout::{Histories, rollout};
    use super::*;
    use crate::rng::SplitMix64;

    fn uniform(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * rng.next_f64()
    }

    fn random_coeffs(rng: &mut SplitMix64, lead: f64, max_degree: u64, spread: f64) -> Vec<f64> {
        let degree = rng.next_u64() % (max_degree + 1);
        let mut v = vec![lead];
        v.extend((0..degree).map(|_| uniform(rng, -spread, spread)));
        v
    }

    fn random_design(rng: &mut SplitMix64) -> Design {
        let a0 = if rng.next_f64() < 0.5 { 1.0 } else { 1.7 };
        let mut a = random_coeffs(rng, a0, 3, 0.6);
        a.push(uniform(rng, -0.3, 0.3));
        let b = random_coeffs(rng, 0.4, 2, 0.4);
        let c = random_coeffs(rng, 1.0, 2, 0.5);
        let d = random_coeffs(rng, 0.3, 3, 0.3);
        let delay = 1 + (rng.next_u64() % 4) as i64;
        let horizon = (rng.next_u64() % 12) as i64;
        let f = (rng.next_u64() % 7) as i64;
        Design::new(&a, &b, delay, &c, &d, horizon, f).expect("valid random design")
    }

    /// Evaluates eq. (21) on histories given as functions.
    fn closed_form_on(design: &Design, t: i64, h: &Histories) -> Vec<f64> {
        let form = ClosedForm::new(design);
        let (lp, lq, ls) = form.window_len();
        let d = design.plant_delay() as i64;
        let n = design.horizon() as i64;
        let f = design.feedback_delay() as i64;
        let mut w = vec![0.0; form.padded_window_len()];
        let (r, rest) = w.split_at_mut(lp);
        let (y, u) = rest.split_at_mut(lq);
        for (k, v) in r.iter_mut().enumerate() {
            *v = (h.reference)(t + d + n - (lp - 1 - k) as i64);
        }
        for (k, v) in y.iter_mut().enumerate() {
            *v = (h.output)(t - f - (lq - 1 - k) as i64);
        }
        for (k, v) in u[..ls].iter_mut().enumerate() {
            *v = (h.control)(t - (ls - k) as i64);
        }
        let mut out = vec![0.0; form.rows()];
        form.apply(&w, &mut out);
        out
    }

    fn assert_close(a: &[f64], b: &[f64], rel: f64, context: &str) {
        assert_eq!(a.len(), b.len(), "{context}");
        let scale = a.iter().chain(b).fold(1.0f64, |m, x| m.max(x.abs()));
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= rel * scale,
                "{context}: u(t+{i}|t) differs: {x} vs {y} (scale {scale})"
            );
        }
    }

    #[test]
    fn closed_form_equals_the_rollout_on_random_designs_and_histories() {
        let mut rng = SplitMix64::new(2024);
        for trial in 0..300 {
            let design = random_design(&mut rng);
            let t = 40;
            let ys: Vec<f64> = (0..200).map(|_| uniform(&mut rng, -1.0, 1.0)).collect();
            let us: Vec<f64> = (0..200).map(|_| uniform(&mut rng, -1.0, 1.0)).collect();
            let rs: Vec<f64> = (0..200).map(|_| uniform(&mut rng, -1.0, 1.0)).collect();
            let at = |v: &[f64], tau: i64| v[(tau + 100) as usize];
            let output = |tau: i64| at(&ys, tau);
            let control = |tau: i64| at(&us, tau);
            let reference = |tau: i64| at(&rs, tau);
            let h = Histories {
                output: &output,
                control: &control,
                reference: &reference,
            };
            let closed = closed_form_on(&design, t, &h);
            let direct = rollout(&design, t, &h);
            assert_close(
                &closed,
                &direct,
                1e-12,
                &format!("trial {trial}: {design:?}"),
            );
        }
    }

    #[test]
    fn closed_form_equals_the_rollout_for_the_dc_motor_at_long_delays() {
        let mut rng = SplitMix64::new(9);
        for (horizon, f) in [(25, 25), (32, 200), (0, 0), (5, 0)] {
            let design = dc_motor(horizon, f);
            let ys: Vec<f64> = (0..600).map(|_| uniform(&mut rng, -1.0, 1.0)).collect();
            let us: Vec<f64> = (0..600).map(|_| uniform(&mut rng, -1.0, 1.0)).collect();
            let rs: Vec<f64> = (0..600).map(|_| uniform(&mut rng, 0.0, 2.0)).collect();
            let output = |tau: i64| ys[(tau + 300) as usize];
            let control = |tau: i64| us[(tau + 300) as usize];
            let reference = |tau: i64| rs[(tau + 300) as usize];
            let h = Histories {
                output: &output,
                control: &control,
                reference: &reference,
            };
            let closed = closed_form_on(&design, 0, &h);
            let direct = rollout(&design, 0, &h);
            assert_close(&closed, &direct, 1e-12, &format!("N={horizon}, f={f}"));
        }
    }

    #[test]
    fn first_row_is_the_nominal_controller_on_the_predicted_error() {
        // For N = 0 and f = 0, eq. (21) is C u(t) = D (r(t+d) - ŷ(t+d|t)) with
        // the predictions made at each sample, and the delay-free loop with
        // an exact model has the characteristic polynomial C A + D B
        // (errata 9). Check the closed loop's step response against the
        // nominal loop C A y = D B r simulated directly.
        let design = dc_motor(0, 0);
        let a = [1.0, -1.088, 0.2369];
        let b = [0.009201, 0.005709];
        let steps = 80;
        let mut generator = ControlPredictionGenerator::new(&design, 1);
        let mut y = vec![0.0f64; steps + 2];
        let mut u = vec![0.0f64; steps + 2];
        let at = |v: &[f64], i: i64| if i < 0 { 0.0 } else { v[i as usize] };
        let mut out = [0.0];
        for t in 0..steps as i64 {
            if t > 0 {
                let ti = t as usize;
                y[ti] = -a[1] * at(&y, t - 1) - a[2] * at(&y, t - 2)
                    + b[0] * at(&u, t - 1)
                    + b[1] * at(&u, t - 2);
            }
            let meas = [y[t as usize], at(&y, t - 1)];
            let packet = Measurement {
                stamp: t,
                outputs: &meas,
            };
            generator.predict(Some(packet), 1.0, &mut out);
            generator.commit(Some(packet), 1.0, out[0]);
            u[t as usize] = out[0];
        }
        // Nominal loop (C A + D B) y(τ) = D B r(τ), where the input r = 1 from
        // sample 0 on is r(t + 1): r(τ) = 1 for τ >= 1.
        let cp = crate::poly::Poly::new(&[1.0, -1.0]);
        let ap = crate::poly::Poly::new(&a);
        let bp = crate::poly::Poly::new(&b);
        let dp = crate::poly::Poly::new(&[0.5, 0.1, 0.16]);
        let char_poly = &(&cp * &ap) + &(&dp * &bp);
        let num = &dp * &bp;
        let mut yn = vec![0.0f64; steps];
        for t in 0..steps as i64 {
            let mut acc = 0.0;
            for (k, c) in num.coeffs().iter().enumerate() {
                if t - k as i64 >= 1 {
                    acc += c;
                }
            }
            for k in 1..=char_poly.degree() {
                acc -= char_poly.coeff(k) * at(&yn, t - k as i64);
            }
            yn[t as usize] = acc / char_poly.coeff(0);
        }
        for t in 0..steps {
            assert!((y[t] - yn[t]).abs() < 1e-12, "t={t}: {} vs {}", y[t], yn[t]);
        }
    }
}
