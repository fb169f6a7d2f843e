//! This project's conventions, handed to the generic master as data: the
//! NPC FMUs' sample period is the step, and the network channels' packet
//! counters go into the run's summary.

use crate::master::{Counts, RunOptions};

/// The parameter every NPC FMU holds its sample period in.
pub const STEP_PARAMETER: &str = "Ts";
/// The outputs of a NetworkDelay channel that count its packets.
pub const CHANNEL_COUNTERS: [&str; 4] = ["sent", "delivered", "dropped", "superseded"];

/// `options` for a system of NPC FMUs.
pub fn with_conventions(options: RunOptions) -> RunOptions {
    RunOptions {
        step_parameter: Some(STEP_PARAMETER.to_string()),
        counters: CHANNEL_COUNTERS.iter().map(|c| c.to_string()).collect(),
        ..options
    }
}

/// The summary's sentences on each channel's packets.
pub fn channel_summary(counts: &[Counts]) -> String {
    counts
        .iter()
        .map(|c| match c.values[..] {
            [sent, delivered, dropped, superseded] => format!(
                " {}: {sent} packets sent, {delivered} delivered, {dropped} dropped, \
                 {superseded} superseded.",
                c.component
            ),
            _ => String::new(),
        })
        .collect()
}
