//! What the decoupled timing (docs/semantics.md, "Timing") costs the loop
//! of eq. (27), and the design that pays for it.
//!
//! In the decoupled timing an FMU whose outputs follow its inputs shows
//! them one sample later, and the compensator applies at sample t the
//! packets it received up to t - 1. On the forward path that is three
//! samples: the generator's packet, the forward channel's delivery and the
//! compensator; on the backward path two: the compensator's measurement
//! packet and the backward channel (the plant's output depends on no input
//! and adds none). The samples are stamped, so they only age the packets:
//! a design with horizon `N + 3`, backward delay `f + 2` and preview
//! `p + 3` compensates in the decoupled timing exactly the channel delays
//! that `(N, f, p)` compensates in the same-sample timing, and the plant
//! output is the same-sample one three samples later (with an exact model,
//! no noise, and the plant at rest before the reference moves).

use crate::generator::design::MAX_FEEDBACK_DELAY;
use crate::generator::runtime::MAX_PREVIEW;
use crate::models::{NpcCompensator, NpcGenerator};
use crate::packet::MAX_HORIZON;
use fmi_export::Model;

/// The samples the decoupled timing adds to the age of a control packet.
pub const FORWARD_SAMPLES: i32 = 3;
/// The samples it adds to the age of a measurement packet.
pub const BACKWARD_SAMPLES: i32 = 2;

/// A parameter that the decoupled timing shifts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shift {
    /// The model (its identifier) and its Integer parameter.
    pub model: &'static str,
    pub parameter: &'static str,
    pub samples: i32,
    /// The largest value the parameter may take, and why.
    pub limit: i32,
    pub why: &'static str,
}

/// How a same-sample design becomes its decoupled twin.
pub const SHIFTS: [Shift; 4] = [
    Shift {
        model: NpcGenerator::IDENTIFIER,
        parameter: "N",
        samples: FORWARD_SAMPLES,
        limit: MAX_HORIZON as i32,
        why: "the longest horizon a packet holds",
    },
    Shift {
        model: NpcGenerator::IDENTIFIER,
        parameter: "feedbackDelay",
        samples: BACKWARD_SAMPLES,
        limit: MAX_FEEDBACK_DELAY as i32,
        why: "the generator's largest backward delay",
    },
    Shift {
        model: NpcGenerator::IDENTIFIER,
        parameter: "preview",
        samples: FORWARD_SAMPLES,
        limit: MAX_PREVIEW as i32,
        why: "the generator's largest preview",
    },
    Shift {
        model: NpcCompensator::IDENTIFIER,
        parameter: "N",
        samples: FORWARD_SAMPLES,
        limit: MAX_HORIZON as i32,
        why: "the longest horizon a packet holds",
    },
];

/// The parameters of a component of `model` in the decoupled twin of a
/// same-sample design: `value(parameter)` gives each shifted parameter's
/// value, and the result its new value. A value the shift takes beyond its
/// limit is refused with the parameter, the limit and the reason.
pub fn decoupled_design(
    model: &str,
    value: impl Fn(&str) -> i32,
) -> Result<Vec<(&'static str, i32)>, String> {
    SHIFTS
        .iter()
        .filter(|s| s.model == model)
        .map(|s| {
            let old = value(s.parameter);
            match old.checked_add(s.samples) {
                Some(new) if new <= s.limit => Ok((s.parameter, new)),
                _ => Err(format!(
                    "{model} parameter {} = {old}: the decoupled timing needs {} + {} = {}, \
                     beyond {}, {}; the delays this design covers cannot all be covered in the \
                     decoupled timing",
                    s.parameter,
                    s.parameter,
                    s.samples,
                    i64::from(old) + i64::from(s.samples),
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
    fn a_design_gains_three_samples_forward_and_two_backward_within_the_limits() {
        let example1 = |p: &str| match p {
            "N" => 25,
            "feedbackDelay" => 25,
            "preview" => 26,
            _ => unreachable!("{p}"),
        };
        assert_eq!(
            decoupled_design("NpcGenerator", example1).unwrap(),
            [("N", 28), ("feedbackDelay", 27), ("preview", 29)]
        );
        assert_eq!(
            decoupled_design("NpcCompensator", example1).unwrap(),
            [("N", 28)]
        );
        assert_eq!(decoupled_design("ArxPlant", example1).unwrap(), []);
        let error = decoupled_design("NpcCompensator", |_| 30).unwrap_err();
        assert!(
            error.contains("N = 30: the decoupled timing needs N + 3 = 33, beyond 32"),
            "{error}"
        );
        assert!(decoupled_design("NpcGenerator", |_| i32::MAX).is_err());
    }
}
