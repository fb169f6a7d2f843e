//! This project's conventions, handed to the generic master and sweep as
//! data: the NPC FMUs' sample period is the step, the network channels'
//! packet counters go into the run's summary and a sweep's rows, a sweep
//! counts the compensator's starved samples and gives every `seed`
//! parameter a value of its own.

use crate::master::{Counts, RunOptions};
use crate::sweep::{Conventions, SeedRule};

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

/// The Boolean output a sweep counts: the compensator's fallback in use.
pub const STARVED: &str = "starved";
/// The parameter of every NPC FMU that draws random numbers.
pub const SEED_PARAMETER: &str = "seed";

/// SplitMix64's finaliser, as docs/semantics.md defines `mix` for the FMUs'
/// random numbers.
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of component `name` in a trial with seed `trial_seed`:
/// `mix(mix(trial_seed) ^ fnv1a(name)) >> 33`, a number in 0..2^31 that
/// differs between components and between trials (`fnv1a`: the 64-bit
/// FNV-1a hash of the name's UTF-8 bytes, offset 0xcbf29ce484222325, prime
/// 0x100000001b3; the trial's seed as 64-bit two's complement).
pub fn derive_seed(trial_seed: i64, name: &str) -> i32 {
    let hash = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    (mix(mix(trial_seed as u64) ^ hash) >> 33) as i32
}

/// What a sweep of NPC FMUs counts and seeds; the channel counters come
/// with [`with_conventions`].
pub fn sweep_conventions() -> Conventions {
    Conventions {
        seed: Some(SeedRule {
            parameter: SEED_PARAMETER,
            derive: derive_seed,
        }),
        flags: vec![STARVED.to_string()],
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_seeds_follow_the_documented_formula() {
        // FNV-1a of "fwd", by hand: three rounds of xor and multiply.
        let mut h: u64 = 0xcbf29ce484222325;
        for b in *b"fwd" {
            h = (h ^ u64::from(b)).wrapping_mul(0x100000001b3);
        }
        // mix(0) is SplitMix64's first output for seed 0.
        assert_eq!(mix(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(derive_seed(0, "fwd"), (mix(mix(0) ^ h) >> 33) as i32);
        let seeds: std::collections::BTreeSet<i32> = (0..100)
            .flat_map(|s| ["fwd", "bwd", "plant"].map(|c| derive_seed(s, c)))
            .collect();
        assert_eq!(seeds.len(), 300, "distinct per component and trial");
        assert!(seeds.iter().all(|&s| s >= 0));
    }
}
