//! NetworkDelay: one network channel, used once per direction.

use crate::generator::ParameterError;
use crate::network::{Channel, DelayLaw, MAX_DELAY, Packet};
use crate::packet::{self, WIDTH};
use fmi_export::{
    Array, Dependency, Environment, Events, LayoutCell, Model, Package, TableBuilder, Values, Var,
};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

pub struct Vars {
    delay_min: Var<i32>,
    delay_max: Var<i32>,
    drop_probability: Var<f64>,
    seed: Var<i32>,
    trace: Var<String>,
    in_stamp: Var<i32>,
    in_x: Array<f64>,
    out_stamp: Var<i32>,
    out_x: Array<f64>,
    out_arrived: Var<bool>,
    sent: Var<i32>,
    delivered: Var<i32>,
    dropped: Var<i32>,
    superseded: Var<i32>,
}

#[derive(Clone, Debug)]
pub struct NetworkDelay {
    channel: Channel,
    delivered: [f64; WIDTH],
    /// Counters at the end of the previous sample, to report this sample's events.
    dropped_before: i32,
    superseded_before: i32,
}

fn input<'a>(v: &Vars, values: &'a Values) -> Option<Packet<'a>> {
    packet::offered(values.get(v.in_stamp)).map(|stamp| Packet {
        stamp,
        values: values.slice(v.in_x),
    })
}

fn saturate(x: i64) -> i32 {
    i32::try_from(x).unwrap_or(i32::MAX)
}

impl Model for NetworkDelay {
    const IDENTIFIER: &'static str = "NetworkDelay";
    const DESCRIPTION: &'static str = "Network channel for time-stamped packets: each packet is \
         delayed by a whole number of samples (uniform on delayMin..delayMax, or from a trace) or lost; \
         the newest arrival is delivered";
    const PACKAGE: Package = super::PACKAGE;
    const EVENTS: &'static str = super::EVENTS;
    const DEFAULT_STOP_TIME: f64 = super::DEFAULT_STOP_TIME;
    type Vars = Vars;
    type ConfigError = ParameterError;

    fn declare(t: &mut TableBuilder) -> Vars {
        t.sample_period(1.0);
        let delay_min = t.parameter("delayMin", 0, "Shortest delay in samples");
        let delay_max = t.parameter("delayMax", 0, "Longest delay in samples");
        t.range(&delay_min, Some(0.0), Some(MAX_DELAY as f64));
        t.range(&delay_max, Some(0.0), Some(MAX_DELAY as f64));
        let drop_probability =
            t.parameter("dropProbability", 0.0, "Probability that a packet is lost");
        t.range(&drop_probability, Some(0.0), Some(1.0));
        let seed = t.parameter("seed", 0, "Seed of the delays and losses");
        let trace = t.parameter(
            "trace",
            String::new(),
            "Delay trace file (one delay or 'drop' per line, entry s mod L for stamp s); \
             empty: uniform delays",
        );
        let in_stamp = t.input(
            "in.stamp",
            packet::NO_PACKET,
            "Stamp of the packet sent now (-1: none; a repeated stamp is not sent again)",
        );
        let in_x = t.inputs("in.x", WIDTH, 0.0, "Packet value {i}");
        let inputs: [&dyn Dependency; 2] = [&in_stamp, &in_x];
        let out_stamp = t.output(
            "out.stamp",
            "Stamp of the packet delivered last (-1: none yet)",
            &inputs,
        );
        let out_x = t.outputs("out.x", WIDTH, "Delivered packet value {i}", &inputs);
        let out_arrived = t.output(
            "out.arrived",
            "A packet was delivered at this sample",
            &inputs,
        );
        let sent = t.output("sent", "Packets sent so far", &inputs);
        let delivered = t.output("delivered", "Packets delivered so far", &inputs);
        let dropped = t.output("dropped", "Packets lost so far", &inputs);
        let superseded = t.output(
            "superseded",
            "Packets that arrived with a newer one and were not delivered",
            &inputs,
        );
        // Decoupled: what the previous sample delivered; nothing before the first.
        t.idle(&out_stamp, packet::NO_PACKET);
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
    }

    fn layout_cell() -> &'static LayoutCell<Vars> {
        static CELL: LayoutCell<Vars> = LayoutCell::new();
        &CELL
    }

    fn configure(
        v: &Vars,
        values: &Values,
        environment: &Environment,
    ) -> Result<Self, ParameterError> {
        let uniform = DelayLaw::uniform(
            i64::from(values.get(v.delay_min)),
            i64::from(values.get(v.delay_max)),
        )?;
        let trace = values.text(v.trace);
        let law = if trace.is_empty() {
            uniform
        } else {
            DelayLaw::read_trace(&environment.resolve(trace))?
        };
        let channel = Channel::new(
            law,
            values.get(v.drop_probability),
            i64::from(values.get(v.seed)),
        )?;
        Ok(NetworkDelay {
            channel,
            delivered: [0.0; WIDTH],
            dropped_before: 0,
            superseded_before: 0,
        })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        let d = self.channel.evaluate(input(v, values), &mut self.delivered);
        values.set(v.out_stamp, saturate(d.stamp));
        values.slice_mut(v.out_x).copy_from_slice(&self.delivered);
        values.set(v.out_arrived, d.arrived);
        values.set(v.sent, saturate(d.counters.sent));
        values.set(v.delivered, saturate(d.counters.delivered));
        values.set(v.dropped, saturate(d.counters.dropped));
        values.set(v.superseded, saturate(d.counters.superseded));
    }

    fn step(&mut self, v: &Vars, values: &Values, events: &mut Events) {
        let packet = input(v, values);
        let lost = values.get(v.dropped) - self.dropped_before;
        let superseded = values.get(v.superseded) - self.superseded_before;
        if lost > 0 {
            let stamp = packet.map_or(-1, |p| p.stamp);
            events.note(|| format!("packet stamped {stamp} lost"));
        }
        if superseded > 0 {
            let stamp = values.get(v.out_stamp);
            events.note(|| {
                format!(
                    "{superseded} older packet(s) arrived with packet {stamp} and were superseded"
                )
            });
        }
        self.dropped_before = values.get(v.dropped);
        self.superseded_before = values.get(v.superseded);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A relative trace name is a file of the FMU's resources folder, not of
    /// the host's working directory.
    #[test]
    fn a_relative_trace_is_read_from_the_resources_folder() {
        let folder = std::env::temp_dir().join(format!("npc-trace-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        std::fs::write(folder.join("delays.txt"), "3\ndrop\n").unwrap();
        let layout = NetworkDelay::layout();
        let mut values = layout.table.start_values();
        values.set(layout.vars.trace, "delays.txt".to_string());
        let inside = Environment {
            resources: Some(folder.clone()),
        };
        let configured = NetworkDelay::configure(&layout.vars, &values, &inside);
        let elsewhere = NetworkDelay::configure(&layout.vars, &values, &Environment::default());
        std::fs::remove_dir_all(&folder).unwrap();
        assert!(configured.is_ok(), "{:?}", configured.err());
        let error = elsewhere.expect_err("no delays.txt in the working directory");
        assert!(error.to_string().contains("delays.txt"), "{error}");
    }
}
