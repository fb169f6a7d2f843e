//! What a receiver does with a time-stamped packet (assumption d).

/// The verdict on a packet, by its stamp and values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Newer than every packet so far: it is used.
    New,
    /// Not newer than the newest packet so far (a duplicate or reordered one):
    /// ignored, as eq. (23) keeps the latest prediction.
    Stale,
    /// Stamped after the current sample, or below 0: it cannot be genuine
    /// and is ignored.
    Impossible,
    /// Carries a value that is not finite: ignored.
    NotFinite,
}

/// Classifies a packet stamped `stamp` received at sample `now`, when the
/// newest packet used so far is stamped `newest` (-1 for none).
pub fn classify(stamp: i64, values: &[f64], newest: i64, now: i64) -> Verdict {
    if stamp < 0 || stamp > now {
        Verdict::Impossible
    } else if stamp <= newest {
        Verdict::Stale
    } else if values.iter().any(|v| !v.is_finite()) {
        Verdict::NotFinite
    } else {
        Verdict::New
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorts_packets_by_stamp_and_values() {
        assert_eq!(classify(5, &[1.0], 4, 6), Verdict::New);
        assert_eq!(classify(4, &[1.0], 4, 6), Verdict::Stale);
        assert_eq!(classify(2, &[1.0], 4, 6), Verdict::Stale);
        assert_eq!(classify(7, &[1.0], 4, 6), Verdict::Impossible);
        assert_eq!(classify(-3, &[1.0], -1, 6), Verdict::Impossible);
        assert_eq!(classify(5, &[f64::NAN], 4, 6), Verdict::NotFinite);
    }
}
