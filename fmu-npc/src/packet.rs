//! The time-stamped packets of the loop: their widths, how a stamp says
//! "no packet", and what a receiver does with one (assumption d). Every
//! other module takes the packet format from here.

/// The longest horizon N a control packet can carry.
pub const MAX_HORIZON: usize = 32;
/// Controls per control packet: u(t|t) ... u(t+MAX_HORIZON|t).
pub const CONTROLS: usize = MAX_HORIZON + 1;
/// Outputs per measurement packet: y(t), y(t-1), ..., y(t-7).
pub const MEASUREMENTS: usize = 8;
/// Values a network channel carries per packet: room for either kind.
pub const WIDTH: usize = if CONTROLS > MEASUREMENTS {
    CONTROLS
} else {
    MEASUREMENTS
};
const _: () = assert!(WIDTH >= CONTROLS && WIDTH >= MEASUREMENTS);

/// The stamp input that means "no packet has been received".
pub const NO_PACKET: i32 = -1;

/// The stamp of the packet a receiver's stamp input announces, or `None`
/// for [`NO_PACKET`]. Any other negative stamp is a packet, and an
/// impossible one ([`classify`]).
pub fn received(stamp: i32) -> Option<i64> {
    (stamp != NO_PACKET).then_some(i64::from(stamp))
}

/// The stamp of the packet a sender offers a network channel now: only
/// stamps >= 0 are packets; [`NO_PACKET`] and other negative values send
/// nothing.
pub fn offered(stamp: i32) -> Option<i64> {
    (stamp >= 0).then_some(i64::from(stamp))
}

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
    fn only_the_no_packet_stamp_means_nothing_received() {
        assert_eq!(received(NO_PACKET), None);
        assert_eq!(received(-2), Some(-2));
        assert_eq!(received(0), Some(0));
        assert_eq!(offered(NO_PACKET), None);
        assert_eq!(offered(-2), None);
        assert_eq!(offered(7), Some(7));
    }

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
