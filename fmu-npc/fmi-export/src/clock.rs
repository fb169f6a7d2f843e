//! How a sampled model's samples meet the communication points of a master
//! that steps with a constant size h: h = Ts/k, a sample at every k-th
//! point, or h = k·Ts, k samples in each step.

use std::fmt;

/// The largest whole ratio k between the step and the sample period. It
/// bounds the samples one step runs (a step of k·Ts).
pub const MAX_RATIO: u32 = 1_000_000;

/// How close, relatively, a step must be to Ts/k or k·Ts, and each later
/// step to the first: a master that takes its step as the difference of two
/// communication times (fmpy does) is off by a few units of the last place.
pub const TOLERANCE: f64 = 1e-9;

/// How the samples fall on the communication points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cadence {
    /// h = Ts/k: a sample at every k-th communication point (k = 1: at every one).
    StepsPerSample(u32),
    /// h = k·Ts, k >= 2: every point is a sample, and a step runs k samples.
    SamplesPerStep(u32),
}

/// A sampled model's communication step, which the first step fixes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedStep {
    pub size: f64,
    pub cadence: Cadence,
}

impl FixedStep {
    /// The step `size` against the sample period `ts`, or why it does not fit.
    pub fn new(size: f64, ts: f64) -> Result<Self, String> {
        whole_ratio(size, ts)
            .map(|cadence| FixedStep { size, cadence })
            .ok_or_else(|| {
                format!(
                    "communicationStepSize = {size} does not fit the sample period Ts = {ts}: \
                     the step must be Ts/k (a sample at every k-th communication point, the \
                     outputs held in between) or k·Ts (k samples per step, the inputs held), \
                     k a whole number from 1 to {MAX_RATIO}, to {TOLERANCE:e} relative; {}",
                    Nearest { size, ts }
                )
            })
    }

    /// Whether `size` is this step (to [`TOLERANCE`]).
    pub fn is(&self, size: f64) -> bool {
        (size - self.size).abs() <= TOLERANCE * self.size
    }
}

/// The cadence of step h against sample period ts, if h is Ts/k or k·Ts.
fn whole_ratio(h: f64, ts: f64) -> Option<Cadence> {
    let fits = |k: f64, error: f64, scale: f64| {
        (1.0..=f64::from(MAX_RATIO)).contains(&k) && error <= TOLERANCE * scale
    };
    let per_sample = (ts / h).round();
    if fits(per_sample, (per_sample * h - ts).abs(), ts) {
        return Some(Cadence::StepsPerSample(per_sample as u32));
    }
    let per_step = (h / ts).round();
    (per_step >= 2.0 && fits(per_step, (h - per_step * ts).abs(), h))
        .then_some(Cadence::SamplesPerStep(per_step as u32))
}

/// The accepted steps on either side of a refused one, for its message.
struct Nearest {
    size: f64,
    ts: f64,
}

impl fmt::Display for Nearest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (size, ts) = (self.size, self.ts);
        if !(size.is_finite() && size > 0.0 && ts.is_finite() && ts > 0.0) {
            return write!(f, "the step and Ts must be finite and > 0");
        }
        let max = f64::from(MAX_RATIO);
        let (below, above) = if size < ts {
            let ratio = (ts / size).clamp(1.0, max);
            (ts / ratio.ceil(), ts / ratio.floor())
        } else {
            let ratio = (size / ts).clamp(1.0, max);
            (ratio.floor() * ts, ratio.ceil() * ts)
        };
        if below == above {
            write!(f, "the nearest is {below}")
        } else {
            write!(f, "the nearest are {below} and {above}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cadence(h: f64, ts: f64) -> Option<Cadence> {
        FixedStep::new(h, ts).ok().map(|s| s.cadence)
    }

    #[test]
    fn divisors_and_multiples_of_ts_are_accepted() {
        use Cadence::{SamplesPerStep, StepsPerSample};
        assert_eq!(cadence(1.0, 1.0), Some(StepsPerSample(1)));
        assert_eq!(cadence(0.25, 1.0), Some(StepsPerSample(4)));
        assert_eq!(cadence(0.01, 0.1), Some(StepsPerSample(10)));
        assert_eq!(cadence(0.1 / 3.0, 0.1), Some(StepsPerSample(3)));
        assert_eq!(cadence(3.0, 1.0), Some(SamplesPerStep(3)));
        assert_eq!(cadence(0.2, 0.1), Some(SamplesPerStep(2)));
        // fmpy's step: the difference of two communication times.
        assert_eq!(
            cadence(0.30000000000000004 - 0.2, 0.1),
            Some(StepsPerSample(1))
        );
        assert_eq!(cadence(1e-6, 1.0), Some(StepsPerSample(MAX_RATIO)));
        assert_eq!(cadence(1e6, 1.0), Some(SamplesPerStep(MAX_RATIO)));
    }

    #[test]
    fn other_steps_are_refused_naming_ts_and_the_nearest_accepted_ones() {
        for h in [
            0.3,
            0.7,
            1.5,
            1.0 + 1e-6,
            0.5e-6,
            2e6,
            0.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
        ] {
            assert_eq!(cadence(h, 1.0), None, "{h}");
        }
        let message = FixedStep::new(0.3, 1.0).unwrap_err();
        assert!(
            message
                .starts_with("communicationStepSize = 0.3 does not fit the sample period Ts = 1"),
            "{message}"
        );
        assert!(
            message.contains("Ts/k") && message.contains("k·Ts"),
            "{message}"
        );
        assert!(
            message.ends_with("the nearest are 0.25 and 0.3333333333333333"),
            "{message}"
        );
        let message = FixedStep::new(2.5, 1.0).unwrap_err();
        assert!(message.ends_with("the nearest are 2 and 3"), "{message}");
        let message = FixedStep::new(1e-7, 1.0).unwrap_err();
        assert!(message.ends_with("the nearest is 0.000001"), "{message}");
    }

    #[test]
    fn later_steps_must_equal_the_first_to_the_tolerance() {
        let step = FixedStep::new(0.1, 1.0).unwrap();
        assert!(step.is(0.1) && step.is(0.1 * (1.0 + 1e-12)));
        assert!(!step.is(0.2) && !step.is(0.1 * (1.0 + 1e-8)));
    }
}
