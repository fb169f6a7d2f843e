//! The ARX plant `A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t)` of eq. (30), with
//! white Gaussian noise e.

use crate::generator::ParameterError;
use crate::generator::design::{COEFFICIENTS, MAX_PLANT_DELAY, finite_poly};
use crate::ring::Ring;
use crate::rng::standard_normal;
use state_codec::{DecodeError, Decoder, Encoder, Persist};

#[derive(Clone, Debug)]
pub struct ArxPlant {
    a: Vec<f64>,
    b: Vec<f64>,
    delay: i64,
    noise_std: f64,
    seed: i64,
    sample: i64,
    outputs: Ring<f64>,
    controls: Ring<f64>,
}

impl ArxPlant {
    /// `initial[j]` is y(-j) (so `initial[0]` = y(0)); the controls before 0 are 0.
    pub fn new(
        a: &[f64],
        b: &[f64],
        delay: i64,
        initial: &[f64],
        noise_std: f64,
        seed: i64,
    ) -> Result<Self, ParameterError> {
        let a = finite_poly("A", a)?;
        let b = finite_poly("B", b)?;
        finite_poly("y0", initial)?;
        if a.coeff(0) == 0.0 {
            return Err(ParameterError::new(
                "A[0]",
                "must be nonzero (it scales y(t) in A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t))",
            ));
        }
        if !(1..=MAX_PLANT_DELAY as i64).contains(&delay) {
            return Err(ParameterError::new(
                "delay",
                format!(
                    "is {delay}: the plant delay d must be in 1..={MAX_PLANT_DELAY} \
                     (d >= 1 means y(t) does not depend on u(t))"
                ),
            ));
        }
        if !(noise_std.is_finite() && noise_std >= 0.0) {
            return Err(ParameterError::new(
                "noiseStd",
                format!("is {noise_std}: the noise standard deviation must be finite and >= 0"),
            ));
        }
        let mut outputs = Ring::new(COEFFICIENTS + 1);
        for (j, &y) in initial.iter().enumerate() {
            outputs.set(-(j as i64), y);
        }
        Ok(ArxPlant {
            a: a.coeffs().to_vec(),
            b: b.coeffs().to_vec(),
            delay,
            noise_std,
            seed,
            sample: 0,
            outputs,
            controls: Ring::new(delay as usize + COEFFICIENTS + 1),
        })
    }

    pub fn sample(&self) -> i64 {
        self.sample
    }

    /// y(t) for the current sample.
    pub fn output(&self) -> f64 {
        self.outputs.at(self.sample)
    }

    /// Applies u(t), ends the sample and computes y(t + 1).
    pub fn commit(&mut self, control: f64) {
        self.controls.set(self.sample, control);
        self.sample += 1;
        let t = self.sample;
        let mut acc = 0.0;
        for (j, bj) in self.b.iter().enumerate() {
            let tau = t - self.delay - j as i64;
            if tau >= 0 {
                acc += bj * self.controls.at(tau);
            }
        }
        for (j, aj) in self.a.iter().enumerate().skip(1) {
            acc -= aj * self.outputs.at(t - j as i64);
        }
        if self.noise_std > 0.0 {
            acc += self.noise_std * standard_normal(self.seed, t);
        }
        self.outputs.set(t, acc / self.a[0]);
    }
}

impl Persist for ArxPlant {
    fn save(&self, e: &mut Encoder) {
        e.i64(self.sample);
        e.f64s(self.outputs.slots());
        e.f64s(self.controls.slots());
    }

    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.sample = d.i64()?;
        d.f64s_into("outputs", self.outputs.slots_mut())?;
        d.f64s_into("controls", self.controls.slots_mut())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::Poly;

    #[test]
    fn impulse_response_is_the_series_of_z_minus_d_b_over_a() {
        let a = [1.0, -1.088, 0.2369];
        let b = [0.009201, 0.005709];
        for delay in 1..4 {
            let mut p = ArxPlant::new(&a, &b, delay, &[0.0], 0.0, 0).unwrap();
            let mut y = Vec::new();
            for t in 0..40 {
                y.push(p.output());
                p.commit(if t == 0 { 1.0 } else { 0.0 });
            }
            let series = Poly::new(&a).reciprocal_series(40);
            let expect = &Poly::new(&series) * &Poly::new(&b).delayed(delay as usize);
            for (t, yt) in y.iter().enumerate() {
                assert!((yt - expect.coeff(t)).abs() < 1e-15, "d={delay} t={t}");
            }
        }
    }

    #[test]
    fn starts_from_the_initial_outputs() {
        // Pendulum of Example 2 with y(0) = 0.1, y(-1) = 0 and no control:
        // y(1) = 2.099 * 0.1, y(2) = 2.099 y(1) - y(0).
        let mut p = ArxPlant::new(
            &[1.0, -2.099, 1.0],
            &[-0.005041, -0.005041],
            1,
            &[0.1, 0.0],
            0.0,
            0,
        )
        .unwrap();
        assert_eq!(p.output(), 0.1);
        p.commit(0.0);
        assert!((p.output() - 0.2099).abs() < 1e-15);
        p.commit(0.0);
        assert!((p.output() - (2.099 * 0.2099 - 0.1)).abs() < 1e-15);
    }

    #[test]
    fn noise_is_seeded_and_scaled() {
        let run = |seed: i64, std: f64| {
            let mut p = ArxPlant::new(&[1.0], &[0.0], 1, &[0.0], std, seed).unwrap();
            (0..2000)
                .map(|_| {
                    p.commit(0.0);
                    p.output()
                })
                .collect::<Vec<f64>>()
        };
        assert_eq!(run(3, 0.5), run(3, 0.5));
        assert_ne!(run(3, 0.5), run(4, 0.5));
        let y = run(3, 0.5);
        let var = y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64;
        assert!((var.sqrt() - 0.5).abs() < 0.03, "std {}", var.sqrt());
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let err = |r: Result<ArxPlant, ParameterError>| r.unwrap_err().parameter;
        assert_eq!(
            err(ArxPlant::new(&[0.0, 1.0], &[1.0], 1, &[0.0], 0.0, 0)),
            "A[0]"
        );
        assert_eq!(
            err(ArxPlant::new(&[1.0], &[1.0], 0, &[0.0], 0.0, 0)),
            "delay"
        );
        assert_eq!(
            err(ArxPlant::new(&[1.0], &[1.0], 1, &[0.0], -1.0, 0)),
            "noiseStd"
        );
        assert_eq!(
            err(ArxPlant::new(&[1.0], &[1.0], 1, &[f64::INFINITY], 0.0, 0)),
            "y0[0]"
        );
    }
}
