//! NpcGenerator: the control prediction generator on the controller side.

use crate::generator::design::COEFFICIENTS;
use crate::generator::runtime::MAX_PREVIEW;
use crate::generator::{ControlPredictionGenerator, Design, Measurement, ParameterError};
use crate::packet::{self, CONTROLS, MAX_HORIZON, MEASUREMENTS};
use fmi_export::{
    Array, Environment, Events, LayoutCell, Model, Package, TableBuilder, Values, Var,
};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

pub struct Vars {
    a: Array<f64>,
    b: Array<f64>,
    delay: Var<i32>,
    c: Array<f64>,
    d: Array<f64>,
    horizon: Var<i32>,
    feedback_delay: Var<i32>,
    preview: Var<i32>,
    meas_stamp: Var<i32>,
    meas_y: Array<f64>,
    r: Var<f64>,
    ctrl_stamp: Var<i32>,
    ctrl_u: Array<f64>,
}

#[derive(Clone, Debug)]
pub struct NpcGenerator {
    generator: ControlPredictionGenerator,
    horizon: usize,
    controls: [f64; CONTROLS],
}

fn measurement<'a>(v: &Vars, values: &'a Values) -> Option<Measurement<'a>> {
    packet::received(values.get(v.meas_stamp)).map(|stamp| Measurement {
        stamp,
        outputs: values.slice(v.meas_y),
    })
}

impl Model for NpcGenerator {
    const IDENTIFIER: &'static str = "NpcGenerator";
    const DESCRIPTION: &'static str = "Control prediction generator of networked predictive control \
         (Liu et al., IFAC 2005): each sample, a packet stamped t with the controls u(t|t)..u(t+N|t) \
         of eq. (21), from a Diophantine output predictor and the nominal controller C u = D e";
    const PACKAGE: Package = super::PACKAGE;
    const EVENTS: &'static str = super::EVENTS;
    const DEFAULT_STOP_TIME: f64 = super::DEFAULT_STOP_TIME;
    type Vars = Vars;
    type ConfigError = ParameterError;

    fn declare(t: &mut TableBuilder) -> Vars {
        t.sample_period(1.0);
        let mut one = [0.0; COEFFICIENTS];
        one[0] = 1.0;
        let zero = [0.0; COEFFICIENTS];
        let a = t.parameters(
            "A",
            &one,
            "Predictor model: coefficient of z^-{i} in A(z^-1)",
        );
        let b = t.parameters(
            "B",
            &zero,
            "Predictor model: coefficient of z^-{i} in B(z^-1)",
        );
        let delay = t.parameter("delay", 1, "Predictor model: plant delay d >= 1");
        t.range(&delay, Some(1.0), None);
        let c = t.parameters(
            "C",
            &one,
            "Nominal controller C u(t) = D e(t+d): coefficient of z^-{i} in C(z^-1)",
        );
        let d = t.parameters(
            "D",
            &zero,
            "Nominal controller C u(t) = D e(t+d): coefficient of z^-{i} in D(z^-1)",
        );
        let horizon = t.parameter(
            "N",
            25,
            "Horizon: a packet holds u(t|t)..u(t+N|t); the largest forward delay compensated",
        );
        t.range(&horizon, Some(0.0), Some(MAX_HORIZON as f64));
        let feedback_delay = t.parameter(
            "feedbackDelay",
            0,
            "Backward delay f: the predictor uses y(t-f) and predicts later outputs",
        );
        t.range(&feedback_delay, Some(0.0), None);
        let preview = t.parameter(
            "preview",
            0,
            "The input r at sample t is the reference for sample t + preview",
        );
        t.range(&preview, Some(0.0), Some(MAX_PREVIEW as f64));
        let meas_stamp = t.input(
            "meas.stamp",
            packet::NO_PACKET,
            "Stamp s of the newest measurement packet received (-1: none)",
        );
        let meas_y = t.inputs("meas.y", MEASUREMENTS, 0.0, "Measurement y(s-{i})");
        let r = t.input("r", 0.0, "Reference r(t + preview)");
        let ctrl_stamp = t.output(
            "ctrl.stamp",
            "Stamp of the control packet: the current sample t",
            &[&meas_stamp, &meas_y, &r],
        );
        let ctrl_u = t.outputs(
            "ctrl.u",
            CONTROLS,
            "Control prediction u(t+{i}|t) (0 beyond N)",
            &[&meas_stamp, &meas_y, &r],
        );
        // Decoupled: the packet of the previous sample; none before the first.
        t.idle(&ctrl_stamp, packet::NO_PACKET);
        Vars {
            a,
            b,
            delay,
            c,
            d,
            horizon,
            feedback_delay,
            preview,
            meas_stamp,
            meas_y,
            r,
            ctrl_stamp,
            ctrl_u,
        }
    }

    fn layout_cell() -> &'static LayoutCell<Vars> {
        static CELL: LayoutCell<Vars> = LayoutCell::new();
        &CELL
    }

    fn configure(v: &Vars, values: &Values, _: &Environment) -> Result<Self, ParameterError> {
        let design = Design::new(
            values.slice(v.a),
            values.slice(v.b),
            i64::from(values.get(v.delay)),
            values.slice(v.c),
            values.slice(v.d),
            i64::from(values.get(v.horizon)),
            i64::from(values.get(v.feedback_delay)),
        )?;
        let preview = values.get(v.preview);
        if !(0..=MAX_PREVIEW as i32).contains(&preview) {
            return Err(ParameterError::new(
                "preview",
                format!("is {preview}: it must be in 0..={MAX_PREVIEW}"),
            ));
        }
        Ok(NpcGenerator {
            generator: ControlPredictionGenerator::new(&design, preview as usize),
            horizon: design.horizon(),
            controls: [0.0; CONTROLS],
        })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        let reference = values.get(v.r);
        self.generator
            .predict(measurement(v, values), reference, &mut self.controls);
        let stamp = i32::try_from(self.generator.sample()).unwrap_or(i32::MAX);
        values.set(v.ctrl_stamp, stamp);
        let out = values.slice_mut(v.ctrl_u);
        out[..=self.horizon].copy_from_slice(&self.controls[..=self.horizon]);
        out[self.horizon + 1..].fill(0.0);
    }

    fn step(&mut self, v: &Vars, values: &Values, events: &mut Events) {
        let packet = measurement(v, values);
        if let Some(p) = &packet {
            super::note_ignored_packet(events, "measurement", p.stamp, self.generator.verdict(p));
        }
        let control_now = values.slice(v.ctrl_u)[0];
        self.generator.commit(packet, values.get(v.r), control_now);
    }
}

impl Persist for NpcGenerator {
    fn save(&self, e: &mut Encoder) {
        self.generator.save(e);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.generator.restore(d)
    }
}
