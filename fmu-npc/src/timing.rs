//! What the decoupled timing (docs/semantics.md, "Timing") costs the loop
//! of eq. (27), and the design that pays for it.
//!
//! In the decoupled timing each FMU whose outputs follow its inputs shows
//! them one communication step later, and a sample is committed at the
//! last step of its span. A measurement crosses two such FMUs on its way to
//! the generator (the compensator's measurement packet, the backward
//! channel), a control three on its way to the plant (the generator, the
//! forward channel, the compensator); the plant's output depends on no
//! input and adds none. With k communication steps per sample (h = Ts/k):
//!
//! - k >= 6: every value of a sample crosses all five within the sample,
//!   and the committed loop is the same-sample loop, sample for sample;
//! - k >= 5 with the compensator holding its control for the whole sample
//!   (needed when the plant integrates it, as a continuous-time plant
//!   does): the control applied over sample t comes from the packets
//!   received by the end of sample t - 1, so each packet is one sample
//!   older when applied;
//! - k = 1 (h = Ts), the compensator holding: each of the five costs a
//!   sample, three forward and two backward.
//!
//! The added samples are stamped, so they only age the packets: a design
//! with horizon `N + a`, backward delay `f + b` and preview `p + a`
//! compensates exactly the channel delays that `(N, f, p)` compensates in
//! the same-sample timing, and with an exact model the plant output is the
//! same-sample one `a` samples later.

use crate::generator::design::MAX_FEEDBACK_DELAY;
use crate::generator::runtime::MAX_PREVIEW;
use crate::models::{NpcCompensator, NpcGenerator};
use crate::packet::MAX_HORIZON;
use fmi_export::Model;

/// FMUs a measurement crosses from the plant to the generator.
pub const BACKWARD_HOPS: u32 = 2;
/// FMUs a control crosses from the generator to the plant.
pub const FORWARD_HOPS: u32 = 3;

/// The fewest steps per sample at which the decoupled loop settles within
/// each sample: the plant reads the control of a sample once it has
/// crossed all five FMUs, or, with the control held, the compensator
/// commits the sample once the packet has crossed the first four.
pub fn settling_steps(hold: bool) -> u32 {
    BACKWARD_HOPS + FORWARD_HOPS + u32::from(!hold)
}

/// The samples the decoupled timing adds to the ages of the control
/// packets and of the measurements, `(forward, backward)`, with `steps`
/// communication steps per sample and the compensator holding its control
/// or not, in a loop that settles in `settling` steps ([`settling_steps`]
/// for eq. (27)); `None` for a step at which the loop's values do not
/// settle within a sample (1 < steps < settling), or an unheld control at
/// h = Ts.
pub fn added_samples(hold: bool, steps: u32, settling: u32) -> Option<(i32, i32)> {
    match (hold, steps) {
        (true, 1) => Some((FORWARD_HOPS as i32, BACKWARD_HOPS as i32)),
        (_, k) if k >= settling => Some((i32::from(hold), 0)),
        _ => None,
    }
}

/// A parameter that the decoupled timing shifts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shift {
    /// The model (its identifier) and its Integer parameter.
    pub model: &'static str,
    pub parameter: &'static str,
    /// Shifted by the samples added forward (else backward).
    pub forward: bool,
    /// The largest value the parameter may take, and why.
    pub limit: i32,
    pub why: &'static str,
}

/// How a same-sample design becomes its decoupled twin.
pub const SHIFTS: [Shift; 4] = [
    Shift {
        model: NpcGenerator::IDENTIFIER,
        parameter: "N",
        forward: true,
        limit: MAX_HORIZON as i32,
        why: "the longest horizon a packet holds",
    },
    Shift {
        model: NpcGenerator::IDENTIFIER,
        parameter: "feedbackDelay",
        forward: false,
        limit: MAX_FEEDBACK_DELAY as i32,
        why: "the generator's largest backward delay",
    },
    Shift {
        model: NpcGenerator::IDENTIFIER,
        parameter: "preview",
        forward: true,
        limit: MAX_PREVIEW as i32,
        why: "the generator's largest preview",
    },
    Shift {
        model: NpcCompensator::IDENTIFIER,
        parameter: "N",
        forward: true,
        limit: MAX_HORIZON as i32,
        why: "the longest horizon a packet holds",
    },
];

/// The parameters of a component of `model` in the decoupled twin of a
/// same-sample design, when the timing adds `added` samples (forward,
/// backward): `value(parameter)` gives each shifted parameter's value, and
/// the result its new value, for the parameters that change. A value the
/// shift takes beyond its limit is refused with the parameter, the limit
/// and the reason.
pub fn decoupled_design(
    model: &str,
    added: (i32, i32),
    value: impl Fn(&str) -> i32,
) -> Result<Vec<(&'static str, i32)>, String> {
    SHIFTS
        .iter()
        .filter(|s| s.model == model)
        .map(|s| (s, if s.forward { added.0 } else { added.1 }))
        .filter(|&(_, samples)| samples != 0)
        .map(|(s, samples)| {
            let old = value(s.parameter);
            match old.checked_add(samples) {
                Some(new) if new <= s.limit => Ok((s.parameter, new)),
                _ => Err(format!(
                    "{model} parameter {} = {old}: the decoupled timing needs {} + {samples} = {}, \
                     beyond {}, {}; the delays this design covers cannot all be covered in the \
                     decoupled timing",
                    s.parameter,
                    s.parameter,
                    i64::from(old) + i64::from(samples),
                    s.limit,
                    s.why
                )),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_added_samples_follow_the_step_and_the_hold() {
        assert_eq!(settling_steps(false), 6);
        assert_eq!(settling_steps(true), 5);
        let added = |hold, steps| added_samples(hold, steps, settling_steps(hold));
        assert_eq!(added(true, 1), Some((3, 2)));
        assert_eq!(added(false, 1), None, "an unheld control at h = Ts");
        assert_eq!(added(false, 5), None);
        assert_eq!(added(false, 6), Some((0, 0)));
        assert_eq!(added(true, 4), None);
        assert_eq!(added(true, 5), Some((1, 0)));
        assert_eq!(added(true, 100), Some((1, 0)));
    }

    #[test]
    fn a_design_is_shifted_within_the_limits() {
        let example1 = |p: &str| match p {
            "N" => 25,
            "feedbackDelay" => 25,
            "preview" => 26,
            _ => unreachable!("{p}"),
        };
        assert_eq!(
            decoupled_design("NpcGenerator", (3, 2), example1).unwrap(),
            [("N", 28), ("feedbackDelay", 27), ("preview", 29)]
        );
        assert_eq!(
            decoupled_design("NpcGenerator", (1, 0), example1).unwrap(),
            [("N", 26), ("preview", 27)]
        );
        assert_eq!(
            decoupled_design("NpcCompensator", (3, 2), example1).unwrap(),
            [("N", 28)]
        );
        assert_eq!(
            decoupled_design("NpcGenerator", (0, 0), example1).unwrap(),
            []
        );
        assert_eq!(decoupled_design("ArxPlant", (3, 2), example1).unwrap(), []);
        let error = decoupled_design("NpcCompensator", (3, 2), |_| 30).unwrap_err();
        assert!(
            error.contains("N = 30: the decoupled timing needs N + 3 = 33, beyond 32"),
            "{error}"
        );
        assert!(decoupled_design("NpcGenerator", (1, 0), |_| i32::MAX).is_err());
    }
}
