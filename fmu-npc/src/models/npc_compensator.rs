//! NpcCompensator: the network delay compensator on the plant side.

use crate::compensator::{Compensator, ControlPacket, Fallback};
use crate::generator::ParameterError;
use crate::packet::{self, CONTROLS, MAX_HORIZON, MEASUREMENTS};
use fmi_export::{
    Array, Environment, Events, LayoutCell, Model, Package, TableBuilder, Values, Var,
};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

pub struct Vars {
    horizon: Var<i32>,
    compensate: Var<bool>,
    default_control: Var<f64>,
    fallback: Var<i32>,
    ctrl_stamp: Var<i32>,
    ctrl_u: Array<f64>,
    y: Var<f64>,
    u: Var<f64>,
    age: Var<i32>,
    starved: Var<bool>,
    meas_stamp: Var<i32>,
    meas_y: Array<f64>,
}

#[derive(Clone, Debug)]
pub struct NpcCompensator {
    compensator: Compensator,
    /// Whether the fallback was in use at the previous sample, to report changes.
    was_starved: bool,
}

fn control_packet<'a>(v: &Vars, values: &'a Values) -> Option<ControlPacket<'a>> {
    packet::received(values.get(v.ctrl_stamp)).map(|stamp| ControlPacket {
        stamp,
        controls: values.slice(v.ctrl_u),
    })
}

impl Model for NpcCompensator {
    const IDENTIFIER: &'static str = "NpcCompensator";
    const DESCRIPTION: &'static str = "Network delay compensator of networked predictive control \
         (Liu et al., IFAC 2005): applies u(t|s) of the newest control packet s (eq. 23) and sends \
         the measurement packet";
    const PACKAGE: Package = super::PACKAGE;
    const EVENTS: &'static str = super::EVENTS;
    const DEFAULT_STOP_TIME: f64 = super::DEFAULT_STOP_TIME;
    type Vars = Vars;
    type ConfigError = ParameterError;

    fn declare(t: &mut TableBuilder) -> Vars {
        t.sample_period(1.0);
        let horizon = t.parameter(
            "N",
            25,
            "Horizon of the control packets: u[0..N] hold predictions",
        );
        t.range(&horizon, Some(0.0), Some(MAX_HORIZON as f64));
        let default_control = t.parameter(
            "uDefault",
            0.0,
            "Control applied by fallback 2, and before any packet",
        );
        let fallback = t.parameter(
            "fallback",
            0,
            "When no prediction covers t: 0 hold the last u, 1 the packet's u[N], 2 uDefault",
        );
        t.range(&fallback, Some(0.0), Some(2.0));
        let ctrl_stamp = t.input(
            "ctrl.stamp",
            packet::NO_PACKET,
            "Stamp s of the newest control packet received (-1: none)",
        );
        let ctrl_u = t.inputs("ctrl.u", CONTROLS, 0.0, "Control prediction u(s+{i}|s)");
        let y = t.input("y", 0.0, "Plant output y(t)");
        let u = t.output(
            "u",
            "Control applied: u(t|s) of the buffered packet, or the fallback",
            &[&ctrl_stamp, &ctrl_u],
        );
        let age = t.output(
            "age",
            "t - s of the buffered packet (-1: none)",
            &[&ctrl_stamp, &ctrl_u],
        );
        let starved = t.output(
            "starved",
            "No packet yet, or the buffered one is older than N: the fallback is in use",
            &[&ctrl_stamp, &ctrl_u],
        );
        let meas_stamp = t.output(
            "meas.stamp",
            "Stamp of the measurement packet: the current sample t",
            &[&y],
        );
        let meas_y = t.outputs(
            "meas.y",
            MEASUREMENTS,
            "Measurement y(t-{i}) (0 before the start)",
            &[&y],
        );
        // Decoupled: the measurement packet (none before the first step);
        // held, the control for the coming sample from the packets received
        // so far (a packet buffered already changes nothing), else the
        // control as any output, one step late (none before the first).
        t.idle(&meas_stamp, packet::NO_PACKET);
        t.anticipated(&[&u, &age, &starved]);
        t.idle(&age, -1);
        t.idle(&starved, true);
        // The plant's output is measured at the sample's instant.
        t.at_instant(&y);
        // Declared last, so that the other variables keep their value references.
        let compensate = t.parameter(
            "compensate",
            true,
            "true: apply the prediction u(t|s) for now (eq. 23); false: the newest packet's \
             u(s|s) whatever its age (plain networked control)",
        );
        Vars {
            horizon,
            compensate,
            default_control,
            fallback,
            ctrl_stamp,
            ctrl_u,
            y,
            u,
            age,
            starved,
            meas_stamp,
            meas_y,
        }
    }

    fn layout_cell() -> &'static LayoutCell<Vars> {
        static CELL: LayoutCell<Vars> = LayoutCell::new();
        &CELL
    }

    fn configure(v: &Vars, values: &Values, _: &Environment) -> Result<Self, ParameterError> {
        let horizon = values.get(v.horizon);
        if !(0..=MAX_HORIZON as i32).contains(&horizon) {
            return Err(ParameterError::new(
                "N",
                format!("is {horizon}: the horizon must be in 0..={MAX_HORIZON}"),
            ));
        }
        let code = values.get(v.fallback);
        let fallback = Fallback::from_code(code).ok_or_else(|| {
            ParameterError::new(
                "fallback",
                format!("is {code}: it must be 0 (hold), 1 (last prediction) or 2 (uDefault)"),
            )
        })?;
        Ok(NpcCompensator {
            compensator: Compensator::new(
                horizon as usize,
                fallback,
                values.get(v.default_control),
                values.get(v.compensate),
            ),
            was_starved: false,
        })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        let applied = self.compensator.apply(control_packet(v, values));
        let y = values.get(v.y);
        let stamp = i32::try_from(self.compensator.sample()).unwrap_or(i32::MAX);
        values.set(v.u, applied.control);
        values.set(v.age, i32::try_from(applied.age).unwrap_or(i32::MAX));
        values.set(v.starved, applied.starved);
        values.set(v.meas_stamp, stamp);
        self.compensator.measurement(y, values.slice_mut(v.meas_y));
    }

    fn step(&mut self, v: &Vars, values: &Values, events: &mut Events) {
        let packet = control_packet(v, values);
        if let Some(p) = &packet {
            super::note_ignored_packet(events, "control", p.stamp, self.compensator.verdict(p));
        }
        let starved = values.get(v.starved);
        if starved != self.was_starved {
            let age = values.get(v.age);
            events.note(|| {
                if starved {
                    format!("fallback engaged: no prediction for now (packet age {age})")
                } else {
                    format!("fallback released: packet age {age}")
                }
            });
        }
        self.was_starved = starved;
        self.compensator.commit(packet, values.get(v.y));
    }
}

impl Persist for NpcCompensator {
    fn save(&self, e: &mut Encoder) {
        self.compensator.save(e);
        e.bool(self.was_starved);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.compensator.restore(d)?;
        self.was_starved = d.bool()?;
        Ok(())
    }
}
