//! The network delay compensator of Section 2.3 on the plant side.
//!
//! Of all control packets received, eq. (23) applies the latest prediction
//! for the current sample: `u(t) = u(t | t - min_i k_i)`. Keeping only the
//! packet with the newest stamp is enough, since a newer packet always holds
//! a prediction for t while its age is at most N.
//!
//! Without compensation (plain networked control, the baseline NPC is
//! measured against) the newest packet's first element is applied whatever
//! its age: `u(t) = u(s | s)` with s the newest stamp received.

use crate::packet::{CONTROLS, MEASUREMENTS, Verdict, classify};
use crate::ring::Ring;
use state_codec::{DecodeError, Decoder, Encoder, Persist};

/// What to apply when the buffered packet holds no prediction for now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// Hold the control applied at the previous sample.
    HoldLast,
    /// Apply the last prediction of the buffered packet, u(s+N|s).
    LastPrediction,
    /// Apply a fixed default control.
    Default,
}

impl Fallback {
    /// The FMU's integer code: 0, 1 or 2.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Fallback::HoldLast),
            1 => Some(Fallback::LastPrediction),
            2 => Some(Fallback::Default),
            _ => None,
        }
    }
}

/// A control packet: `controls[i] = u(stamp + i | stamp)`.
#[derive(Clone, Copy, Debug)]
pub struct ControlPacket<'a> {
    pub stamp: i64,
    pub controls: &'a [f64],
}

/// The compensator's decision for the current sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Applied {
    /// The control applied to the plant.
    pub control: f64,
    /// `t - stamp` of the buffered packet, -1 when there is none.
    pub age: i64,
    /// No packet yet, or the buffered one is older than N: the fallback is in use.
    pub starved: bool,
}

#[derive(Clone, Debug)]
pub struct Compensator {
    horizon: usize,
    /// Whether eq. (23) picks the prediction for now (else element 0).
    compensate: bool,
    fallback: Fallback,
    default_control: f64,
    sample: i64,
    buffered_stamp: i64,
    buffered: [f64; CONTROLS],
    last_applied: f64,
    outputs: Ring<f64>,
}

impl Compensator {
    /// `compensate`: eq. (23), else the newest packet's first element.
    ///
    /// # Panics
    /// If `horizon >= CONTROLS` (the FMU validates it first).
    pub fn new(horizon: usize, fallback: Fallback, default_control: f64, compensate: bool) -> Self {
        assert!(horizon < CONTROLS, "horizon {horizon} too long");
        Compensator {
            horizon,
            compensate,
            fallback,
            default_control,
            sample: 0,
            buffered_stamp: -1,
            buffered: [0.0; CONTROLS],
            // Before the first sample the "last applied" control is the default.
            last_applied: default_control,
            outputs: Ring::new(MEASUREMENTS),
        }
    }

    pub fn sample(&self) -> i64 {
        self.sample
    }

    /// How the compensator treats `packet` at the current sample.
    pub fn verdict(&self, packet: &ControlPacket) -> Verdict {
        let used = &packet.controls[..packet.controls.len().min(self.horizon + 1)];
        classify(packet.stamp, used, self.buffered_stamp, self.sample)
    }

    /// Eq. (23) for the current sample, with `packet` the one received now
    /// (without compensation: element 0 of the newest packet, `starved` only
    /// before the first).
    pub fn apply(&self, packet: Option<ControlPacket>) -> Applied {
        let (stamp, controls) = match packet.filter(|p| self.verdict(p) == Verdict::New) {
            Some(p) => (p.stamp, p.controls),
            None => (self.buffered_stamp, &self.buffered[..]),
        };
        if stamp < 0 {
            return Applied {
                control: self.fallback_control(None),
                age: -1,
                starved: true,
            };
        }
        let age = self.sample - stamp;
        if !self.compensate {
            return Applied {
                control: controls[0],
                age,
                starved: false,
            };
        }
        if age as usize <= self.horizon {
            Applied {
                control: controls.get(age as usize).copied().unwrap_or(0.0),
                age,
                starved: false,
            }
        } else {
            Applied {
                control: self.fallback_control(Some(controls)),
                age,
                starved: true,
            }
        }
    }

    fn fallback_control(&self, controls: Option<&[f64]>) -> f64 {
        match (self.fallback, controls) {
            (Fallback::HoldLast, _) => self.last_applied,
            (Fallback::LastPrediction, Some(c)) => c.get(self.horizon).copied().unwrap_or(0.0),
            (Fallback::LastPrediction, None) | (Fallback::Default, _) => self.default_control,
        }
    }

    /// The measurement packet for the current sample: `out[j] = y(t - j)`
    /// with `y_now = y(t)`, 0 before the start.
    pub fn measurement(&self, y_now: f64, out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            let tau = self.sample - j as i64;
            *o = if j == 0 {
                y_now
            } else if tau < 0 {
                0.0
            } else {
                self.outputs.at(tau)
            };
        }
    }

    /// Ends the current sample.
    pub fn commit(&mut self, packet: Option<ControlPacket>, y_now: f64) {
        let applied = self.apply(packet);
        if let Some(p) = packet.filter(|p| self.verdict(p) == Verdict::New) {
            let n = p.controls.len().min(CONTROLS);
            self.buffered = [0.0; CONTROLS];
            self.buffered[..n].copy_from_slice(&p.controls[..n]);
            self.buffered_stamp = p.stamp;
        }
        self.last_applied = applied.control;
        self.outputs.set(self.sample, y_now);
        self.sample += 1;
    }
}

impl Persist for Compensator {
    fn save(&self, e: &mut Encoder) {
        e.i64(self.sample);
        e.i64(self.buffered_stamp);
        e.f64s(&self.buffered);
        e.f64(self.last_applied);
        e.f64s(self.outputs.slots());
    }

    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.sample = d.i64()?;
        self.buffered_stamp = d.i64()?;
        d.f64s_into("buffered packet", &mut self.buffered)?;
        self.last_applied = d.f64()?;
        d.f64s_into("output history", self.outputs.slots_mut())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packet(stamp: i64, controls: &[f64]) -> Option<ControlPacket<'_>> {
        Some(ControlPacket { stamp, controls })
    }

    /// Steps the compensator through `arrivals` (stamp per sample, -1 none)
    /// where packet s holds u(s+i|s) = 100 s + i, and returns what it applied.
    fn run(c: &mut Compensator, arrivals: &[i64]) -> Vec<Applied> {
        arrivals
            .iter()
            .map(|&s| {
                let controls: Vec<f64> =
                    (0..CONTROLS).map(|i| 100.0 * s as f64 + i as f64).collect();
                let p = if s >= 0 { packet(s, &controls) } else { None };
                let a = c.apply(p);
                c.commit(p, 0.0);
                a
            })
            .collect()
    }

    #[test]
    fn applies_the_newest_packets_element_for_now() {
        let mut c = Compensator::new(3, Fallback::HoldLast, 0.0, true);
        // t:     0  1   2  3  4  5
        let got = run(&mut c, &[0, -1, 1, 0, 4, 4]);
        let controls: Vec<f64> = got.iter().map(|a| a.control).collect();
        // t=0: u(0|0); t=1: u(1|0); t=2: u(2|1); t=3: a stale packet is
        // ignored, u(3|1); t=4: u(4|4); t=5: duplicate, u(5|4).
        assert_eq!(controls, vec![0.0, 1.0, 101.0, 102.0, 400.0, 401.0]);
        let ages: Vec<i64> = got.iter().map(|a| a.age).collect();
        assert_eq!(ages, vec![0, 1, 1, 2, 0, 1]);
        assert!(got.iter().all(|a| !a.starved));
    }

    #[test]
    fn without_compensation_applies_the_newest_packets_first_element() {
        for fallback in [
            Fallback::HoldLast,
            Fallback::LastPrediction,
            Fallback::Default,
        ] {
            let mut c = Compensator::new(2, fallback, 7.0, false);
            // t: 0   1  2  3   4  5  6  7
            let arrivals = [-1, 0, -1, -1, -1, 5, 3, -1];
            let got = run(&mut c, &arrivals);
            // The newest stamp received up to each t, and u(s|s) = 100 s.
            let mut newest = -1;
            for (t, (a, &s)) in got.iter().zip(&arrivals).enumerate() {
                newest = newest.max(s);
                let expect = if newest < 0 {
                    7.0
                } else {
                    100.0 * newest as f64
                };
                assert_eq!(a.control, expect, "{fallback:?}, t = {t}");
                assert_eq!(a.starved, newest < 0, "{fallback:?}, t = {t}");
                let age = if newest < 0 { -1 } else { t as i64 - newest };
                assert_eq!(a.age, age, "{fallback:?}, t = {t}");
            }
        }
    }

    #[test]
    fn falls_back_when_no_prediction_covers_now() {
        for (fallback, expect) in [
            (Fallback::HoldLast, [7.0, 1.0, 2.0, 2.0, 2.0]),
            (Fallback::LastPrediction, [7.0, 1.0, 2.0, 2.0, 2.0]),
            (Fallback::Default, [7.0, 1.0, 2.0, 7.0, 7.0]),
        ] {
            let mut c = Compensator::new(2, fallback, 7.0, true);
            // Nothing at t=0, packet 0 at t=1 (age 1), then nothing: ages 2, 3, 4.
            let got = run(&mut c, &[-1, 0, -1, -1, -1]);
            let controls: Vec<f64> = got.iter().map(|a| a.control).collect();
            assert_eq!(controls, expect, "{fallback:?}");
            let starved: Vec<bool> = got.iter().map(|a| a.starved).collect();
            assert_eq!(starved, [true, false, false, true, true], "{fallback:?}");
        }
    }

    #[test]
    fn ignores_impossible_and_non_finite_packets() {
        let c = Compensator::new(4, Fallback::Default, -1.0, true);
        let bad = [f64::NAN; CONTROLS];
        assert_eq!(
            c.verdict(&ControlPacket {
                stamp: 0,
                controls: &bad
            }),
            Verdict::NotFinite
        );
        assert_eq!(c.apply(packet(0, &bad)).control, -1.0);
        let ok = [3.0; CONTROLS];
        assert_eq!(
            c.verdict(&ControlPacket {
                stamp: 5,
                controls: &ok
            }),
            Verdict::Impossible
        );
        assert!(c.apply(packet(5, &ok)).starved);
        assert!(!c.apply(packet(0, &ok)).starved);
    }

    #[test]
    fn reports_the_output_history() {
        let mut c = Compensator::new(2, Fallback::HoldLast, 0.0, true);
        let mut out = [9.0; MEASUREMENTS];
        c.measurement(1.5, &mut out);
        assert_eq!(out, [1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        for t in 0..10 {
            c.commit(None, t as f64);
        }
        c.measurement(10.0, &mut out);
        assert_eq!(out, [10.0, 9.0, 8.0, 7.0, 6.0, 5.0, 4.0, 3.0]);
    }
}
