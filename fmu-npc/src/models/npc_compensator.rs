//! NpcCompensator: the network delay compensator on the plant side.

use crate::codec::{DecodeError, Decoder, Encoder, Persist};
use crate::compensator::{Compensator, ControlPacket, Fallback, PACKET_CONTROLS, REPORTED_OUTPUTS};
use crate::fmi::model::{Events, Layout, LayoutCell, LayoutRef, Model};
use crate::fmi::variables::{BoolVar, IntVar, RealArray, RealVar, Values};
use crate::generator::ParameterError;
use crate::generator::design::MAX_HORIZON;

pub struct Vars {
    horizon: IntVar,
    default_control: RealVar,
    fallback: IntVar,
    ctrl_stamp: IntVar,
    ctrl_u: RealArray,
    y: RealVar,
    u: RealVar,
    age: IntVar,
    starved: BoolVar,
    meas_stamp: IntVar,
    meas_y: RealArray,
}

#[derive(Clone, Debug)]
pub struct NpcCompensator {
    compensator: Compensator,
    /// Whether the fallback was in use at the previous sample, to report changes.
    was_starved: bool,
}

fn control_packet<'a>(v: &Vars, values: &'a Values) -> Option<ControlPacket<'a>> {
    let stamp = values.integer(v.ctrl_stamp);
    (stamp != -1).then(|| ControlPacket {
        stamp: i64::from(stamp),
        controls: values.reals(v.ctrl_u),
    })
}

const IDENTIFIER: &str = "NpcCompensator";

static LAYOUT: LayoutCell<Vars> = LayoutCell::new();

fn build() -> Layout<Vars> {
    Layout::new(IDENTIFIER, |t| {
        let horizon = t.integer_parameter(
            "N",
            25,
            "Horizon of the control packets: u[0..N] hold predictions",
        );
        t.range(&horizon, Some(0.0), Some(MAX_HORIZON as f64));
        let default_control = t.real_parameter(
            "uDefault",
            0.0,
            "Control applied by fallback 2, and before any packet",
        );
        let fallback = t.integer_parameter(
            "fallback",
            0,
            "When no prediction covers t: 0 hold the last u, 1 the packet's u[N], 2 uDefault",
        );
        t.range(&fallback, Some(0.0), Some(2.0));
        let ctrl_stamp = t.integer_input(
            "ctrl.stamp",
            -1,
            "Stamp s of the newest control packet received (-1: none)",
        );
        let ctrl_u = t.real_inputs("ctrl.u", PACKET_CONTROLS, "Control prediction u(s+{i}|s)");
        let y = t.real_input("y", 0.0, "Plant output y(t)");
        let u = t.real_output(
            "u",
            "Control applied: u(t|s) of the buffered packet, or the fallback",
            &[&ctrl_stamp, &ctrl_u],
        );
        let age = t.integer_output(
            "age",
            "t - s of the buffered packet (-1: none)",
            &[&ctrl_stamp, &ctrl_u],
        );
        let starved = t.boolean_output(
            "starved",
            "No packet yet, or the buffered one is older than N: the fallback is in use",
            &[&ctrl_stamp, &ctrl_u],
        );
        let meas_stamp = t.integer_output(
            "meas.stamp",
            "Stamp of the measurement packet: the current sample t",
            &[&y],
        );
        let meas_y = t.real_outputs(
            "meas.y",
            REPORTED_OUTPUTS,
            "Measurement y(t-{i}) (0 before the start)",
            &[&y],
        );
        Vars {
            horizon,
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
    })
}

impl Model for NpcCompensator {
    const IDENTIFIER: &'static str = IDENTIFIER;
    const DESCRIPTION: &'static str = "Network delay compensator of networked predictive control \
         (Liu et al., IFAC 2005): applies u(t|s) of the newest control packet s (eq. 23) and sends \
         the measurement packet";
    type Vars = Vars;

    fn layout() -> LayoutRef<Vars> {
        LAYOUT.get(build)
    }

    fn guid() -> &'static str {
        LAYOUT.guid(build)
    }

    fn configure(v: &Vars, values: &Values) -> Result<Self, ParameterError> {
        let horizon = values.integer(v.horizon);
        if !(0..=MAX_HORIZON as i32).contains(&horizon) {
            return Err(ParameterError::new(
                "N",
                format!("is {horizon}: the horizon must be in 0..={MAX_HORIZON}"),
            ));
        }
        let code = values.integer(v.fallback);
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
                values.real(v.default_control),
            ),
            was_starved: false,
        })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        let applied = self.compensator.apply(control_packet(v, values));
        let y = values.real(v.y);
        let stamp = i32::try_from(self.compensator.sample()).unwrap_or(i32::MAX);
        values.set_real(v.u, applied.control);
        values.set_integer(v.age, i32::try_from(applied.age).unwrap_or(i32::MAX));
        values.set_boolean(v.starved, applied.starved);
        values.set_integer(v.meas_stamp, stamp);
        self.compensator.measurement(y, values.reals_mut(v.meas_y));
    }

    fn step(&mut self, v: &Vars, values: &Values, events: &mut Events) {
        let packet = control_packet(v, values);
        if let Some(p) = &packet {
            super::note_ignored_packet(events, "control", p.stamp, self.compensator.verdict(p));
        }
        let starved = values.boolean(v.starved);
        if starved != self.was_starved {
            let age = values.integer(v.age);
            events.note(|| {
                if starved {
                    format!("fallback engaged: no prediction for now (packet age {age})")
                } else {
                    format!("fallback released: packet age {age}")
                }
            });
        }
        self.was_starved = starved;
        self.compensator.commit(packet, values.real(v.y));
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
