//! Counter-based random numbers: every draw is a pure function of a seed, a
//! sample or packet index and a stream number, so a realisation does not
//! depend on how often or in which order outputs are read, and a saved state
//! needs no generator state.
//!
//! The mixing function is SplitMix64 (Steele, Lea, Flood 2014). The exact
//! recipe is documented in `docs/semantics.md` so other tools can reproduce a
//! realisation.

/// Streams keep the draws of different purposes independent.
#[derive(Clone, Copy, Debug)]
#[repr(u64)]
pub enum Stream {
    Delay = 1,
    Drop = 2,
    NoiseRadius = 3,
    NoiseAngle = 4,
}

/// The SplitMix64 finaliser: a bijective mix of 64 bits.
pub fn mix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The 64 random bits for `(seed, index, stream)`.
pub fn keyed_bits(seed: i64, index: i64, stream: Stream) -> u64 {
    mix64(mix64(mix64(seed as u64) ^ stream as u64) ^ index as u64)
}

/// A uniform number in [0, 1) with 53 random bits.
pub fn unit_interval(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform integer in `lo..=hi` for `(seed, index, stream)`.
pub fn uniform_int(seed: i64, index: i64, stream: Stream, lo: i64, hi: i64) -> i64 {
    debug_assert!(lo <= hi);
    let span = (hi - lo) as u128 + 1;
    // Multiply-shift maps 64 bits to the span without modulo bias worth noting.
    lo + ((keyed_bits(seed, index, stream) as u128 * span) >> 64) as i64
}

/// A standard normal number for `(seed, index)` by the Box-Muller transform.
pub fn standard_normal(seed: i64, index: i64) -> f64 {
    // 1 - U lies in (0, 1], so the logarithm is finite.
    let radius = 1.0 - unit_interval(keyed_bits(seed, index, Stream::NoiseRadius));
    let angle = unit_interval(keyed_bits(seed, index, Stream::NoiseAngle));
    (-2.0 * radius.ln()).sqrt() * (std::f64::consts::TAU * angle).cos()
}

/// A sequential SplitMix64 generator, for tests and random test data.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        mix64(self.state.wrapping_sub(0x9E37_79B9_7F4A_7C15))
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        unit_interval(self.next_u64())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mix64_matches_the_published_splitmix64_sequence() {
        // First outputs of SplitMix64 seeded with 0, as published with the
        // algorithm (Vigna's reference implementation).
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn uniform_int_covers_the_range_evenly() {
        let mut counts = [0u32; 6];
        for i in 0..60_000 {
            let k = uniform_int(11, i, Stream::Delay, 2, 7);
            counts[(k - 2) as usize] += 1;
        }
        for c in counts {
            assert!((9_500..10_500).contains(&c), "bin count {c}");
        }
    }

    #[test]
    fn standard_normal_has_unit_variance() {
        let n = 50_000;
        let xs: Vec<f64> = (0..n).map(|i| standard_normal(5, i)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.02, "mean {mean}");
        assert!((var - 1.0).abs() < 0.03, "variance {var}");
    }

    #[test]
    fn draws_depend_on_seed_index_and_stream() {
        let a = keyed_bits(1, 10, Stream::Delay);
        assert_eq!(a, keyed_bits(1, 10, Stream::Delay));
        assert_ne!(a, keyed_bits(2, 10, Stream::Delay));
        assert_ne!(a, keyed_bits(1, 11, Stream::Delay));
        assert_ne!(a, keyed_bits(1, 10, Stream::Drop));
    }
}
