//! A fixed-size history indexed by sample number.

/// Holds the values of the last `capacity()` samples; sample `τ` lives in slot
/// `τ mod capacity`. Slots start at `T::default()`, which is how the signals
/// read before the start (samples below 0) while the history has not wrapped.
#[derive(Clone, Debug, PartialEq)]
pub struct Ring<T> {
    slots: Vec<T>,
    mask: usize,
}

impl<T: Copy + Default> Ring<T> {
    /// A history that keeps at least `len` samples (rounded up to a power of two).
    pub fn new(len: usize) -> Self {
        let capacity = len.max(1).next_power_of_two();
        Ring {
            slots: vec![T::default(); capacity],
            mask: capacity - 1,
        }
    }

    pub fn capacity(&self) -> usize {
        self.slots.len()
    }

    fn slot(&self, sample: i64) -> usize {
        // Two's complement keeps negative samples consistent with positive ones.
        (sample as u64 as usize) & self.mask
    }

    pub fn at(&self, sample: i64) -> T {
        self.slots[self.slot(sample)]
    }

    pub fn set(&mut self, sample: i64, value: T) {
        let s = self.slot(sample);
        self.slots[s] = value;
    }

    /// All slots in storage order, for saving a state.
    pub fn slots(&self) -> &[T] {
        &self.slots
    }

    /// Mutable slots in storage order, for restoring a state.
    pub fn slots_mut(&mut self) -> &mut [T] {
        &mut self.slots
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_last_capacity_samples() {
        let mut r = Ring::<f64>::new(5);
        assert_eq!(r.capacity(), 8);
        for t in 0..20 {
            r.set(t, t as f64);
        }
        for t in 12..20 {
            assert_eq!(r.at(t), t as f64);
        }
    }

    #[test]
    fn negative_samples_read_default_before_wrapping() {
        let mut r = Ring::<f64>::new(8);
        r.set(0, 1.0);
        r.set(1, 2.0);
        assert_eq!(r.at(-1), 0.0);
        assert_eq!(r.at(-6), 0.0);
    }
}
