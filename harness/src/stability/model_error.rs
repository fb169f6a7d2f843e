//! `harness stability --model-error`: how the loop's stability changes as
//! the plant departs from the generator's model, the paper's stated future
//! work. Each grid point is a plant (the model's B times a gain, or the
//! model's A with every root scaled by 1 + δ) and a forward delay k: the
//! exact loop's largest pole modulus with the constant delay k, and its
//! mean-square radius with delays independent and uniform on 0..=k.

use super::StabilityError;
use fmu_npc::generator::Design;
use fmu_npc::poly::Poly;
use fmu_npc::stability::exact::Plant;
use fmu_npc::stability::markov::{DelayDistribution, MarkovLoop, RADIUS_TOLERANCE};
use fmu_npc::stability::switched::spectral_radius;
use fmu_npc::stability::{LoopModel, Mode};

/// At most this many error values in a grid.
pub const MAX_ERROR_VALUES: usize = 1000;

/// What departs from the generator's model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ErrorKind {
    /// The plant's B is the model's times the value.
    Gain,
    /// The plant's A has every root of the model's times 1 + the value.
    Pole,
}

/// The error values of a `--model-error` grid.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorGrid {
    pub kind: ErrorKind,
    pub values: Vec<f64>,
}

impl ErrorGrid {
    /// Parses `gain=LIST` or `pole=LIST`, LIST being `a..b:s` (inclusive,
    /// step s > 0) or comma-separated numbers: gains > 0, root shifts > -1.
    pub fn parse(text: &str) -> Result<Self, StabilityError> {
        let fail = |rule: String| StabilityError::Range {
            argument: "--model-error".into(),
            text: text.to_string(),
            rule,
        };
        let (kind, list) = match text.split_once('=') {
            Some(("gain", list)) => (ErrorKind::Gain, list),
            Some(("pole", list)) => (ErrorKind::Pole, list),
            _ => {
                return Err(fail(
                    "expected gain=LIST (the plant's B over the model's) or pole=LIST (the \
                     plant's roots of A over the model's, less 1), LIST a..b:s or a,b,c"
                        .into(),
                ));
            }
        };
        let number = |s: &str| match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(fail(format!("'{s}' is not a finite number"))),
        };
        let values = match list.split_once("..") {
            Some((lo, rest)) => {
                let (hi, step) = rest
                    .split_once(':')
                    .ok_or_else(|| fail("a range a..b needs its step: a..b:s".into()))?;
                let (lo, hi, step) = (number(lo)?, number(hi)?, number(step)?);
                if step <= 0.0 || hi < lo {
                    return Err(fail("a range a..b:s needs a <= b and s > 0".into()));
                }
                let count = ((hi - lo) / step + 1e-9).floor() + 1.0;
                if count > MAX_ERROR_VALUES as f64 {
                    return Err(fail(format!(
                        "{count} values are more than {MAX_ERROR_VALUES}"
                    )));
                }
                // Rounded to 12 digits: 0.5 + 7 · 0.1 is 1.2, not 1.2000000000000002.
                (0..count as usize)
                    .map(|i| ((lo + i as f64 * step) * 1e12).round() / 1e12)
                    .collect()
            }
            None => {
                let values = list.split(',').map(number).collect::<Result<Vec<_>, _>>()?;
                if values.len() > MAX_ERROR_VALUES {
                    return Err(fail(format!(
                        "{} values are more than {MAX_ERROR_VALUES}",
                        values.len()
                    )));
                }
                values
            }
        };
        let (lowest, rule) = match kind {
            ErrorKind::Gain => (0.0, "a gain must be above 0"),
            ErrorKind::Pole => (-1.0, "a root shift must be above -1"),
        };
        if let Some(v) = values.iter().find(|&&v| v <= lowest) {
            return Err(fail(format!("{v}: {rule}")));
        }
        if values.windows(2).any(|w| w[1] <= w[0]) {
            return Err(fail("the values must increase".into()));
        }
        Ok(ErrorGrid { kind, values })
    }

    /// The plant of error `value` against the model of `design`.
    pub fn plant(&self, design: &Design, value: f64) -> Plant {
        let model = Plant::of(design);
        match self.kind {
            ErrorKind::Gain => Plant {
                b: design.b().scaled(value),
                ..model
            },
            ErrorKind::Pole => {
                // A(z⁻¹) = Σ a_j z⁻ʲ has the roots of its z-polynomial
                // scaled by r when a_j becomes a_j rʲ.
                let a = design.a();
                let scaled: Vec<f64> = (0..=a.degree())
                    .map(|j| a.coeff(j) * (1.0 + value).powi(j as i32))
                    .collect();
                Plant {
                    a: Poly::new(&scaled),
                    ..model
                }
            }
        }
    }

    /// The column name of the error values.
    pub fn name(&self) -> &'static str {
        match self.kind {
            ErrorKind::Gain => "gain",
            ErrorKind::Pole => "root_shift",
        }
    }
}

/// One grid point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorPoint {
    pub forward: usize,
    pub error: f64,
    /// The largest pole modulus of the loop with the constant delay k.
    pub constant: f64,
    /// The mean-square radius with delays uniform on 0..=k.
    pub mean_square: f64,
}

/// The grid `forward` × `errors` (forward-major), on `threads` threads;
/// every delay within the design's N. Each error value's loop is built
/// once and serves every delay.
pub fn error_grid(
    design: &Design,
    errors: &ErrorGrid,
    forward: &[usize],
    threads: usize,
) -> Vec<ErrorPoint> {
    let horizon = design.horizon();
    let column = |&e: &f64| -> Vec<ErrorPoint> {
        let plant = errors.plant(design, e);
        let model = LoopModel::with_plant(design, &plant, design.feedback_delay(), horizon, true);
        forward
            .iter()
            .map(|&k| {
                let delays = DelayDistribution::uniform(0, k, 0.0).expect("a delay within N");
                let markov =
                    MarkovLoop::new(&model, horizon, &delays, 0.0, model.initial_state(0.0));
                ErrorPoint {
                    forward: k,
                    error: e,
                    constant: spectral_radius(model.matrix(Mode::Age(k))),
                    mean_square: markov.mean_square_radius(RADIUS_TOLERANCE, 20).radius,
                }
            })
            .collect()
    };
    let chunk = errors.values.len().div_ceil(threads.max(1)).max(1);
    let columns: Vec<Vec<ErrorPoint>> = std::thread::scope(|scope| {
        let handles: Vec<_> = errors
            .values
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(column).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a grid thread does not panic"))
            .collect()
    });
    (0..forward.len())
        .flat_map(|i| columns.iter().map(move |c| c[i]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_npc::generator::examples::{dc_motor, pendulum};

    #[test]
    fn grids_parse_and_bad_ones_name_the_rule() {
        let g = ErrorGrid::parse("gain=0.5..1.5:0.25").unwrap();
        assert_eq!(
            (g.kind, g.values),
            (ErrorKind::Gain, vec![0.5, 0.75, 1.0, 1.25, 1.5])
        );
        let p = ErrorGrid::parse("pole=-0.1,0,0.05").unwrap();
        assert_eq!((p.kind, p.values), (ErrorKind::Pole, vec![-0.1, 0.0, 0.05]));
        for (text, rule) in [
            ("gain=0..1:0.5", "a gain must be above 0"),
            ("pole=-1,0", "a root shift must be above -1"),
            ("gain=1..2", "needs its step"),
            ("gain=1..2:0", "s > 0"),
            ("gain=2,1", "must increase"),
            ("gain=1..1e9:0.001", "more than 1000"),
            ("zeros=1", "expected gain=LIST"),
            ("gain=x", "'x' is not a finite number"),
        ] {
            let message = ErrorGrid::parse(text).unwrap_err().to_string();
            assert!(message.contains(rule), "{text}: {message}");
        }
    }

    #[test]
    fn a_root_shift_scales_the_roots() {
        // A_δ(z⁻¹) = Σ a_j (1 + δ)ʲ z⁻ʲ takes at z (1 + δ) the value A takes
        // at z: every root moves from r to r (1 + δ).
        let design = pendulum(2, 1);
        let delta = 0.1;
        let plant = ErrorGrid::parse("pole=0.1").unwrap().plant(&design, delta);
        let at = |p: &Poly, z: f64| {
            (0..=p.degree())
                .map(|j| p.coeff(j) * z.powi(-(j as i32)))
                .sum::<f64>()
        };
        for z in [0.3, 0.9, 1.2, 2.5] {
            let (model, shifted) = (at(design.a(), z), at(&plant.a, z * (1.0 + delta)));
            assert!(
                (model - shifted).abs() < 1e-12 * model.abs().max(1.0),
                "z = {z}"
            );
        }
        assert_eq!(plant.b, Plant::of(&design).b);
    }

    #[test]
    fn without_error_the_grid_is_the_exact_loop() {
        // Gain 1: the constant-delay modulus is that of the exact model of
        // the design, and the mean-square radius of delay 0 equals it.
        let design = dc_motor(2, 1);
        let grid = ErrorGrid::parse("gain=1").unwrap();
        let points = error_grid(&design, &grid, &[0, 2], 2);
        let model = LoopModel::new(&design, 1, 2);
        for p in &points {
            let expected = spectral_radius(model.matrix(Mode::Age(p.forward)));
            assert!((p.constant - expected).abs() < 1e-12, "{p:?} {expected}");
        }
        assert!(
            (points[0].mean_square - points[0].constant).abs() < 1e-6,
            "{points:?}"
        );
        assert!(points[1].mean_square <= points[1].constant.max(points[0].constant) + 1e-6);
    }
}
