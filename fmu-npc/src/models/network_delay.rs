//! NetworkDelay: one network channel, used once per direction.

use crate::codec::{DecodeError, Decoder, Encoder, Persist};
use crate::fmi::model::{Events, Layout, LayoutCell, LayoutRef, Model};
use crate::fmi::variables::{BoolVar, Dependency, IntVar, RealArray, RealVar, StringVar, Values};
use crate::generator::ParameterError;
use crate::network::{Channel, DelayLaw, MAX_DELAY, PACKET_WIDTH, Packet};
use std::path::Path;

pub struct Vars {
    delay_min: IntVar,
    delay_max: IntVar,
    drop_probability: RealVar,
    seed: IntVar,
    trace: StringVar,
    in_stamp: IntVar,
    in_x: RealArray,
    out_stamp: IntVar,
    out_x: RealArray,
    out_arrived: BoolVar,
    sent: IntVar,
    delivered: IntVar,
    dropped: IntVar,
    superseded: IntVar,
}

#[derive(Clone, Debug)]
pub struct NetworkDelay {
    channel: Channel,
    delivered: [f64; PACKET_WIDTH],
    /// Counters at the end of the previous sample, to report this sample's events.
    dropped_before: i32,
    superseded_before: i32,
}

fn input<'a>(v: &Vars, values: &'a Values) -> Option<Packet<'a>> {
    let stamp = values.integer(v.in_stamp);
    (stamp >= 0).then(|| Packet {
        stamp: i64::from(stamp),
        values: values.reals(v.in_x),
    })
}

fn saturate(x: i64) -> i32 {
    i32::try_from(x).unwrap_or(i32::MAX)
}

const IDENTIFIER: &str = "NetworkDelay";

static LAYOUT: LayoutCell<Vars> = LayoutCell::new();

fn build() -> Layout<Vars> {
    Layout::new(IDENTIFIER, |t| {
        let delay_min = t.integer_parameter("delayMin", 0, "Shortest delay in samples");
        let delay_max = t.integer_parameter("delayMax", 0, "Longest delay in samples");
        t.range(&delay_min, Some(0.0), Some(MAX_DELAY as f64));
        t.range(&delay_max, Some(0.0), Some(MAX_DELAY as f64));
        let drop_probability =
            t.real_parameter("dropProbability", 0.0, "Probability that a packet is lost");
        t.range(&drop_probability, Some(0.0), Some(1.0));
        let seed = t.integer_parameter("seed", 0, "Seed of the delays and losses");
        let trace = t.string_parameter(
            "trace",
            "",
            "Delay trace file (one delay or 'drop' per line, entry s mod L for stamp s); \
             empty: uniform delays",
        );
        let in_stamp = t.integer_input(
            "in.stamp",
            -1,
            "Stamp of the packet sent now (-1: none; a repeated stamp is not sent again)",
        );
        let in_x = t.real_inputs("in.x", PACKET_WIDTH, "Packet value {i}");
        let inputs: [&dyn Dependency; 2] = [&in_stamp, &in_x];
        let out_stamp = t.integer_output(
            "out.stamp",
            "Stamp of the packet delivered last (-1: none yet)",
            &inputs,
        );
        let out_x = t.real_outputs("out.x", PACKET_WIDTH, "Delivered packet value {i}", &inputs);
        let out_arrived = t.boolean_output(
            "out.arrived",
            "A packet was delivered at this sample",
            &inputs,
        );
        let sent = t.integer_output("sent", "Packets sent so far", &inputs);
        let delivered = t.integer_output("delivered", "Packets delivered so far", &inputs);
        let dropped = t.integer_output("dropped", "Packets lost so far", &inputs);
        let superseded = t.integer_output(
            "superseded",
            "Packets that arrived with a newer one and were not delivered",
            &inputs,
        );
        Vars {
            delay_min,
            delay_max,
            drop_probability,
            seed,
            trace,
            in_stamp,
            in_x,
            out_stamp,
            out_x,
            out_arrived,
            sent,
            delivered,
            dropped,
            superseded,
        }
    })
}

impl Model for NetworkDelay {
    const IDENTIFIER: &'static str = IDENTIFIER;
    const DESCRIPTION: &'static str = "Network channel for time-stamped packets: each packet is \
         delayed by a whole number of samples (uniform on delayMin..delayMax, or from a trace) or lost; \
         the newest arrival is delivered";
    type Vars = Vars;

    fn layout() -> LayoutRef<Vars> {
        LAYOUT.get(build)
    }

    fn guid() -> &'static str {
        LAYOUT.guid(build)
    }

    fn configure(v: &Vars, values: &Values) -> Result<Self, ParameterError> {
        let uniform = DelayLaw::uniform(
            i64::from(values.integer(v.delay_min)),
            i64::from(values.integer(v.delay_max)),
        )?;
        let trace = values.string(v.trace);
        let law = if trace.is_empty() {
            uniform
        } else {
            DelayLaw::read_trace(Path::new(trace))?
        };
        let channel = Channel::new(
            law,
            values.real(v.drop_probability),
            i64::from(values.integer(v.seed)),
        )?;
        Ok(NetworkDelay {
            channel,
            delivered: [0.0; PACKET_WIDTH],
            dropped_before: 0,
            superseded_before: 0,
        })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        let d = self.channel.evaluate(input(v, values), &mut self.delivered);
        values.set_integer(v.out_stamp, saturate(d.stamp));
        values.reals_mut(v.out_x).copy_from_slice(&self.delivered);
        values.set_boolean(v.out_arrived, d.arrived);
        values.set_integer(v.sent, saturate(d.counters.sent));
        values.set_integer(v.delivered, saturate(d.counters.delivered));
        values.set_integer(v.dropped, saturate(d.counters.dropped));
        values.set_integer(v.superseded, saturate(d.counters.superseded));
    }

    fn step(&mut self, v: &Vars, values: &Values, events: &mut Events) {
        let packet = input(v, values);
        let lost = values.integer(v.dropped) - self.dropped_before;
        let superseded = values.integer(v.superseded) - self.superseded_before;
        if lost > 0 {
            let stamp = packet.map_or(-1, |p| p.stamp);
            events.note(|| format!("packet stamped {stamp} lost"));
        }
        if superseded > 0 {
            let stamp = values.integer(v.out_stamp);
            events.note(|| {
                format!(
                    "{superseded} older packet(s) arrived with packet {stamp} and were superseded"
                )
            });
        }
        self.dropped_before = values.integer(v.dropped);
        self.superseded_before = values.integer(v.superseded);
        self.channel.commit(packet);
    }
}

impl Persist for NetworkDelay {
    fn save(&self, e: &mut Encoder) {
        self.channel.save(e);
        e.i64(i64::from(self.dropped_before));
        e.i64(i64::from(self.superseded_before));
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.channel.restore(d)?;
        let count =
            |x: i64| i32::try_from(x).map_err(|_| DecodeError(format!("corrupt counter {x}")));
        self.dropped_before = count(d.i64()?)?;
        self.superseded_before = count(d.i64()?)?;
        Ok(())
    }
}
