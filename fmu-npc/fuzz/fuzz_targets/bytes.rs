//! The fuzzer's bytes read as the numbers the targets need.

/// Reads the fuzzer's bytes as numbers.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn byte(&mut self) -> Option<u8> {
        let (&b, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(b)
    }
    pub fn u32(&mut self) -> u32 {
        let mut v = 0u32;
        for _ in 0..4 {
            v = (v << 8) | u32::from(self.byte().unwrap_or(0));
        }
        v
    }
    /// Mostly ordinary numbers, sometimes extreme or not finite.
    pub fn f64(&mut self) -> f64 {
        match self.byte().unwrap_or(0) % 16 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1e300,
            3 => f64::from_bits(u64::from(self.u32()) << 32 | u64::from(self.u32())),
            k => f64::from(self.u32() as i32) / 1000.0 + f64::from(k),
        }
    }
    /// Up to five value references: mostly of `of_kind`, sometimes anything.
    pub fn references(&mut self, of_kind: &[u32]) -> Vec<u32> {
        let n = usize::from(self.byte().unwrap_or(0) % 6);
        (0..n)
            .map(|_| match self.byte().unwrap_or(0) {
                b if b < 230 && !of_kind.is_empty() => of_kind[usize::from(b) % of_kind.len()],
                _ => self.u32() % 200,
            })
            .collect()
    }
}
