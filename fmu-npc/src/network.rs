//! A network channel between the two sides of the loop: each packet is held
//! back for a number of samples, or lost.
//!
//! The fate of a packet is a pure function of the seed and its stamp, so the
//! realisation does not depend on how the channel is driven.

use crate::file;
use crate::generator::ParameterError;
use crate::packet::WIDTH;
use crate::rng::{Stream, keyed_bits, uniform_int, unit_interval};
use state_codec::{DecodeError, Decoder, Encoder, Persist};
use std::path::Path;

/// The longest delay a channel holds a packet, in samples.
pub const MAX_DELAY: i64 = 10_000;

/// The largest trace file read: 64 MiB, room for millions of entries with
/// comments, and a bound on what a path such as `/dev/zero` can cost.
pub const MAX_TRACE_BYTES: u64 = 64 << 20;

/// The most entries a trace may have: 2^22, over an hour of a kilohertz
/// loop's packets before the trace repeats.
pub const MAX_TRACE_ENTRIES: usize = 1 << 22;

/// The delay of each packet, in samples, or `None` for a lost packet.
#[derive(Clone, Debug, PartialEq)]
pub enum DelayLaw {
    /// Uniform on `min..=max`.
    Uniform { min: i64, max: i64 },
    /// Packet with stamp s gets entry `s mod len`.
    Trace(Vec<Option<i64>>),
}

impl DelayLaw {
    pub fn uniform(min: i64, max: i64) -> Result<Self, ParameterError> {
        if min < 0 {
            return Err(ParameterError::new(
                "delayMin",
                format!("is {min}: delays must be >= 0"),
            ));
        }
        if max > MAX_DELAY {
            return Err(ParameterError::new(
                "delayMax",
                format!("is {max}: delays must be at most {MAX_DELAY} samples"),
            ));
        }
        if min > max {
            return Err(ParameterError::new(
                "delayMin",
                format!("is {min}, above delayMax = {max}: delayMin must not exceed delayMax"),
            ));
        }
        Ok(DelayLaw::Uniform { min, max })
    }

    /// Parses a delay trace: one entry per line, a delay in samples or the
    /// word `drop`; blank lines and text after `#` are ignored. An error
    /// names the line but does not quote it beyond a delay out of range:
    /// the file may be one that is no trace, whose text is nobody's business.
    pub fn parse_trace(text: &str, source: &str) -> Result<Self, ParameterError> {
        let mut entries = Vec::new();
        for (number, line) in text.lines().enumerate() {
            let entry = line.split('#').next().unwrap_or("").trim();
            if entry.is_empty() {
                continue;
            }
            let at = || format!("file {source}, line {}", number + 1);
            if entries.len() == MAX_TRACE_ENTRIES {
                return Err(ParameterError::new(
                    "trace",
                    format!(
                        "{}: the trace has more than {MAX_TRACE_ENTRIES} entries",
                        at()
                    ),
                ));
            }
            if entry.eq_ignore_ascii_case("drop") {
                entries.push(None);
                continue;
            }
            match entry.parse::<i64>() {
                Ok(k) if (0..=MAX_DELAY).contains(&k) => entries.push(Some(k)),
                Ok(k) => {
                    return Err(ParameterError::new(
                        "trace",
                        format!("{}: delay {k} is outside 0..={MAX_DELAY} samples", at()),
                    ));
                }
                Err(_) => {
                    return Err(ParameterError::new(
                        "trace",
                        format!(
                            "{}: neither a delay in samples (0..={MAX_DELAY}) nor 'drop'",
                            at()
                        ),
                    ));
                }
            }
        }
        if entries.is_empty() {
            return Err(ParameterError::new(
                "trace",
                format!(
                    "file {source} holds no entries: one delay (or 'drop') per line is expected"
                ),
            ));
        }
        Ok(DelayLaw::Trace(entries))
    }

    /// Reads the trace file at `path`: a regular file of UTF-8 text of at
    /// most [`MAX_TRACE_BYTES`] (a device, a pipe or a folder is refused
    /// before it is read).
    pub fn read_trace(path: &Path) -> Result<Self, ParameterError> {
        let text = file::read_text(path, MAX_TRACE_BYTES, "trace", "a trace")?;
        Self::parse_trace(&text, &path.display().to_string())
    }

    fn longest(&self) -> i64 {
        match self {
            DelayLaw::Uniform { max, .. } => *max,
            DelayLaw::Trace(e) => e.iter().flatten().copied().max().unwrap_or(0),
        }
    }

    fn delay(&self, seed: i64, stamp: i64) -> Option<i64> {
        match self {
            DelayLaw::Uniform { min, max } => {
                Some(uniform_int(seed, stamp, Stream::Delay, *min, *max))
            }
            DelayLaw::Trace(e) => e[stamp.rem_euclid(e.len() as i64) as usize],
        }
    }
}

/// A packet entering or leaving the channel.
#[derive(Clone, Copy, Debug)]
pub struct Packet<'a> {
    pub stamp: i64,
    pub values: &'a [f64],
}

/// The packet counters, including the current sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub sent: i64,
    pub delivered: i64,
    pub dropped: i64,
    pub superseded: i64,
}

/// The channel's output at the current sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delivery {
    /// Stamp of the packet on the output, -1 before the first delivery.
    pub stamp: i64,
    /// A packet was delivered at this sample.
    pub arrived: bool,
    pub counters: Counters,
}

#[derive(Clone, Debug)]
struct Slot {
    /// The sample the slot delivers at; -1 when empty.
    due: i64,
    stamp: i64,
    arrivals: i64,
    values: [f64; WIDTH],
}

impl Default for Slot {
    fn default() -> Self {
        Slot {
            due: -1,
            stamp: -1,
            arrivals: 0,
            values: [0.0; WIDTH],
        }
    }
}

#[derive(Clone, Debug)]
pub struct Channel {
    law: DelayLaw,
    drop_probability: f64,
    seed: i64,
    sample: i64,
    previous_input: i64,
    slots: Vec<Slot>,
    output: Slot,
    counters: Counters,
}

/// A packet's fate when it enters the channel.
#[derive(Clone, Copy)]
enum Fate {
    Due(i64),
    Lost,
}

/// The current sample's outcome, before it is committed.
struct Arrival {
    delivery: Delivery,
    /// The delivered packet is the one entering now (delay 0).
    from_input: bool,
    /// The fate of the entering packet when it is a new one.
    fate: Option<Fate>,
}

/// `dst` takes `src`, cut or padded with zeros to its length.
fn fill(dst: &mut [f64], src: &[f64]) {
    let n = src.len().min(dst.len());
    dst[..n].copy_from_slice(&src[..n]);
    dst[n..].fill(0.0);
}

impl Channel {
    pub fn new(law: DelayLaw, drop_probability: f64, seed: i64) -> Result<Self, ParameterError> {
        if !(0.0..=1.0).contains(&drop_probability) {
            return Err(ParameterError::new(
                "dropProbability",
                format!("is {drop_probability}: a probability must be in [0, 1]"),
            ));
        }
        let slots = vec![Slot::default(); law.longest() as usize + 1];
        Ok(Channel {
            law,
            drop_probability,
            seed,
            sample: 0,
            previous_input: -1,
            slots,
            output: Slot::default(),
            counters: Counters::default(),
        })
    }

    pub fn sample(&self) -> i64 {
        self.sample
    }

    /// A packet is sent when the input stamp is >= 0 and differs from the
    /// previous sample's, so a sender that holds its output sends once.
    fn is_new(&self, input: &Option<Packet>) -> bool {
        input.is_some_and(|p| p.stamp >= 0 && p.stamp != self.previous_input)
    }

    /// The fate of the packet stamped `stamp`: lost, or due at a sample.
    fn fate(&self, stamp: i64) -> Fate {
        let lost_by_chance =
            unit_interval(keyed_bits(self.seed, stamp, Stream::Drop)) < self.drop_probability;
        match self.law.delay(self.seed, stamp) {
            Some(k) if !lost_by_chance => Fate::Due(self.sample + k),
            _ => Fate::Lost,
        }
    }

    fn slot_index(&self, due: i64) -> usize {
        due.rem_euclid(self.slots.len() as i64) as usize
    }

    /// The output at the current sample given the packet entering now;
    /// `values` receives the delivered packet's values. The channel is unchanged.
    pub fn evaluate(&self, input: Option<Packet>, values: &mut [f64]) -> Delivery {
        let arrival = self.arrival(input);
        let src: &[f64] = match (arrival.from_input, input) {
            (true, Some(p)) => p.values,
            _ if arrival.delivery.arrived => &self.slots[self.slot_index(self.sample)].values,
            _ => &self.output.values,
        };
        fill(values, src);
        arrival.delivery
    }

    /// What happens at the current sample given the packet entering now.
    fn arrival(&self, input: Option<Packet>) -> Arrival {
        let mut counters = self.counters;
        let slot = &self.slots[self.slot_index(self.sample)];
        let (mut stamp, mut arrivals) = if slot.due == self.sample {
            (slot.stamp, slot.arrivals)
        } else {
            (-1, 0)
        };
        let mut from_input = false;
        let mut fate = None;
        if let Some(p) = input.filter(|_| self.is_new(&input)) {
            counters.sent += 1;
            let f = self.fate(p.stamp);
            match f {
                Fate::Lost => counters.dropped += 1,
                Fate::Due(due) if due == self.sample => {
                    arrivals += 1;
                    // A tie in stamps goes to the packet sent last.
                    if p.stamp >= stamp {
                        stamp = p.stamp;
                        from_input = true;
                    }
                }
                Fate::Due(_) => {}
            }
            fate = Some(f);
        }
        let arrived = arrivals > 0;
        if arrived {
            counters.delivered += 1;
            counters.superseded += arrivals - 1;
        } else {
            stamp = self.output.stamp;
        }
        Arrival {
            delivery: Delivery {
                stamp,
                arrived,
                counters,
            },
            from_input,
            fate,
        }
    }

    /// Ends the current sample.
    pub fn commit(&mut self, input: Option<Packet>) {
        let arrival = self.arrival(input);
        let now = self.slot_index(self.sample);
        if arrival.delivery.arrived {
            self.output.stamp = arrival.delivery.stamp;
            match input.filter(|_| arrival.from_input) {
                Some(p) => fill(&mut self.output.values, p.values),
                // Not the input: the slot due now holds the delivered packet.
                None => self.output.values = self.slots[now].values,
            }
        }
        if let (Some(p), Some(Fate::Due(due))) = (input, arrival.fate)
            && due > self.sample
        {
            let index = self.slot_index(due);
            let slot = &mut self.slots[index];
            if slot.due != due {
                *slot = Slot {
                    due,
                    ..Slot::default()
                };
            }
            slot.arrivals += 1;
            if p.stamp >= slot.stamp {
                slot.stamp = p.stamp;
                fill(&mut slot.values, p.values);
            }
        }
        self.slots[now] = Slot::default();
        self.counters = arrival.delivery.counters;
        self.previous_input = input.map_or(-1, |p| p.stamp);
        self.sample += 1;
    }
}

impl Persist for Channel {
    fn save(&self, e: &mut Encoder) {
        e.i64(self.sample);
        e.i64(self.previous_input);
        for s in self.slots.iter().chain(std::iter::once(&self.output)) {
            e.i64(s.due);
            e.i64(s.stamp);
            e.i64(s.arrivals);
            e.f64s(&s.values);
        }
        let c = self.counters;
        e.i64s(&[c.sent, c.delivered, c.dropped, c.superseded]);
    }

    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.sample = d.i64()?;
        self.previous_input = d.i64()?;
        for s in self
            .slots
            .iter_mut()
            .chain(std::iter::once(&mut self.output))
        {
            s.due = d.i64()?;
            s.stamp = d.i64()?;
            s.arrivals = d.i64()?;
            d.f64s_into("packet values", &mut s.values)?;
        }
        let mut c = [0i64; 4];
        d.i64s_into("counters", &mut c)?;
        self.counters = Counters {
            sent: c[0],
            delivered: c[1],
            dropped: c[2],
            superseded: c[3],
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sends stamp t with value t at every sample and records what comes out.
    fn drive(ch: &mut Channel, samples: i64) -> Vec<(i64, bool, f64)> {
        (0..samples)
            .map(|t| {
                let v = [t as f64];
                let p = Some(Packet {
                    stamp: t,
                    values: &v,
                });
                let mut out = [0.0; WIDTH];
                let d = ch.evaluate(p, &mut out);
                ch.commit(p);
                (d.stamp, d.arrived, out[0])
            })
            .collect()
    }

    #[test]
    fn constant_delay_delivers_each_packet_exactly_k_samples_later() {
        for k in [0, 1, 5] {
            let mut ch = Channel::new(DelayLaw::uniform(k, k).unwrap(), 0.0, 1).unwrap();
            let out = drive(&mut ch, 30);
            for (t, (stamp, arrived, value)) in out.iter().enumerate() {
                let t = t as i64;
                if t < k {
                    assert_eq!((*stamp, *arrived), (-1, false), "k={k} t={t}");
                } else {
                    assert_eq!((*stamp, *arrived, *value), (t - k, true, (t - k) as f64));
                }
            }
        }
    }

    #[test]
    fn random_delays_deliver_the_newest_arrival_and_count_the_rest() {
        let mut ch = Channel::new(DelayLaw::uniform(0, 6).unwrap(), 0.2, 42).unwrap();
        let samples = 2000;
        let out = drive(&mut ch, samples);
        // Replay the fates from the documented law, independently of the channel.
        let mut arrivals: std::collections::BTreeMap<i64, Vec<i64>> = Default::default();
        let mut dropped = 0;
        for s in 0..samples {
            let lost = unit_interval(keyed_bits(42, s, Stream::Drop)) < 0.2;
            let k = uniform_int(42, s, Stream::Delay, 0, 6);
            if lost {
                dropped += 1;
            } else {
                arrivals.entry(s + k).or_default().push(s);
            }
        }
        let mut held = -1;
        let mut superseded = 0;
        for (t, (stamp, arrived, value)) in out.iter().enumerate() {
            let t = t as i64;
            match arrivals.get(&t) {
                Some(stamps) => {
                    held = *stamps.iter().max().unwrap();
                    superseded += stamps.len() as i64 - 1;
                    assert!(arrived);
                }
                None => assert!(!arrived),
            }
            assert_eq!(*stamp, held, "t={t}");
            if held >= 0 {
                assert_eq!(*value, held as f64);
            }
        }
        let c = ch.counters;
        assert_eq!(c.sent, samples);
        assert_eq!(c.dropped, dropped);
        assert_eq!(c.superseded, superseded);
        let in_flight: i64 = arrivals.range(samples..).map(|(_, v)| v.len() as i64).sum();
        assert_eq!(c.delivered + c.superseded + c.dropped + in_flight, samples);
    }

    #[test]
    fn a_held_input_is_sent_once() {
        let mut ch = Channel::new(DelayLaw::uniform(2, 2).unwrap(), 0.0, 0).unwrap();
        let v = [1.0];
        for _ in 0..5 {
            ch.commit(Some(Packet {
                stamp: 0,
                values: &v,
            }));
        }
        assert_eq!(ch.counters.sent, 1);
        assert_eq!(ch.counters.delivered, 1);
    }

    #[test]
    fn trace_entries_set_delays_and_drops() {
        let law = DelayLaw::parse_trace("# delays\n2\n\ndrop # lost\n0\n", "t.txt").unwrap();
        assert_eq!(law, DelayLaw::Trace(vec![Some(2), None, Some(0)]));
        let mut ch = Channel::new(law, 0.0, 0).unwrap();
        let out = drive(&mut ch, 6);
        // Stamps 0..5 get delays 2, lost, 0, 2, lost, 0 → due 2, -, 2, 5, -, 5.
        let stamps: Vec<i64> = out.iter().map(|o| o.0).collect();
        assert_eq!(stamps, vec![-1, -1, 2, 2, 2, 5]);
        assert_eq!(ch.counters.superseded, 2);
        assert_eq!(ch.counters.dropped, 2);
    }

    #[test]
    fn trace_errors_name_file_and_line() {
        let e = DelayLaw::parse_trace("1\n2\nfast\n", "d.txt").unwrap_err();
        assert!(
            !e.to_string().contains("fast"),
            "the line is not quoted: {e}"
        );
        assert_eq!(e.parameter, "trace");
        assert!(
            e.rule.contains("d.txt, line 3") && e.rule.contains("neither a delay"),
            "{e}"
        );
        assert!(DelayLaw::parse_trace("# nothing\n", "e.txt").is_err());
        let e = DelayLaw::parse_trace("-1\n", "n.txt").unwrap_err();
        assert!(e.rule.contains("line 1: delay -1 is outside"), "{e}");
        let longest = "0\n".repeat(MAX_TRACE_ENTRIES);
        assert!(DelayLaw::parse_trace(&longest, "l.txt").is_ok());
        let e = DelayLaw::parse_trace(&(longest + "drop\n"), "l.txt").unwrap_err();
        assert!(e.rule.contains("more than 4194304 entries"), "{e}");
    }

    #[test]
    fn trace_files_are_read_within_bounds() {
        let dir = std::env::temp_dir().join(format!("npc-bounds-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rule = |path: &Path| DelayLaw::read_trace(path).unwrap_err().rule;
        // A device, a folder: refused before a byte is read.
        for endless in [Path::new("/dev/zero"), dir.as_path()] {
            assert!(
                rule(endless).contains("not a regular file"),
                "{}",
                rule(endless)
            );
        }
        // One byte too many, in a sparse file that costs no disk.
        let big = dir.join("big.txt");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(MAX_TRACE_BYTES + 1)
            .unwrap();
        assert!(
            rule(&big).contains("larger than 67108864 bytes"),
            "{}",
            rule(&big)
        );
        let latin1 = dir.join("latin1.txt");
        std::fs::write(&latin1, b"1\n2\n\xe9t\xe9\n").unwrap();
        assert!(
            rule(&latin1).ends_with("line 3 is not UTF-8 text"),
            "{}",
            rule(&latin1)
        );
        let long = dir.join("x".repeat(5000));
        assert!(
            rule(&long).contains("longer than any path"),
            "{}",
            rule(&long)
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        assert_eq!(DelayLaw::uniform(3, 2).unwrap_err().parameter, "delayMin");
        assert_eq!(DelayLaw::uniform(-1, 2).unwrap_err().parameter, "delayMin");
        assert_eq!(
            DelayLaw::uniform(0, MAX_DELAY + 1).unwrap_err().parameter,
            "delayMax"
        );
        let law = DelayLaw::uniform(0, 0).unwrap();
        assert_eq!(
            Channel::new(law, 1.5, 0).unwrap_err().parameter,
            "dropProbability"
        );
    }
}
