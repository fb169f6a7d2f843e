//! NpcGenerator: the control prediction generator on the controller side.

use crate::codec::{DecodeError, Decoder, Encoder, Persist};
use crate::compensator::PACKET_CONTROLS;
use crate::fmi::model::{Events, Layout, LayoutCell, LayoutRef, Model};
use crate::fmi::variables::{IntVar, RealArray, RealVar, Values};
use crate::generator::design::{COEFFICIENTS, MAX_HORIZON};
use crate::generator::runtime::MAX_PREVIEW;
use crate::generator::{
    ControlPredictionGenerator, Design, MEASUREMENT_LEN, Measurement, ParameterError,
};

pub struct Vars {
    a: RealArray,
    b: RealArray,
    delay: IntVar,
    c: RealArray,
    d: RealArray,
    horizon: IntVar,
    feedback_delay: IntVar,
    preview: IntVar,
    meas_stamp: IntVar,
    meas_y: RealArray,
    r: RealVar,
    ctrl_stamp: IntVar,
    ctrl_u: RealArray,
}

#[derive(Clone, Debug)]
pub struct NpcGenerator {
    generator: ControlPredictionGenerator,
    horizon: usize,
    controls: [f64; PACKET_CONTROLS],
}

fn measurement<'a>(v: &Vars, values: &'a Values) -> Option<Measurement<'a>> {
    let stamp = values.integer(v.meas_stamp);
    (stamp != -1).then(|| Measurement {
        stamp: i64::from(stamp),
        outputs: values.reals(v.meas_y),
    })
}

const IDENTIFIER: &str = "NpcGenerator";

static LAYOUT: LayoutCell<Vars> = LayoutCell::new();

fn build() -> Layout<Vars> {
    Layout::new(IDENTIFIER, |t| {
        let mut one = [0.0; COEFFICIENTS];
        one[0] = 1.0;
        let zero = [0.0; COEFFICIENTS];
        let a = t.real_parameters(
            "A",
            &one,
            "Predictor model: coefficient of z^-{i} in A(z^-1)",
        );
        let b = t.real_parameters(
            "B",
            &zero,
            "Predictor model: coefficient of z^-{i} in B(z^-1)",
        );
        let delay = t.integer_parameter("delay", 1, "Predictor model: plant delay d >= 1");
        t.range(&delay, Some(1.0), None);
        let c = t.real_parameters(
            "C",
            &one,
            "Nominal controller C u(t) = D e(t+d): coefficient of z^-{i} in C(z^-1)",
        );
        let d = t.real_parameters(
            "D",
            &zero,
            "Nominal controller C u(t) = D e(t+d): coefficient of z^-{i} in D(z^-1)",
        );
        let horizon = t.integer_parameter(
            "N",
            25,
            "Horizon: a packet holds u(t|t)..u(t+N|t); the largest forward delay compensated",
        );
        t.range(&horizon, Some(0.0), Some(MAX_HORIZON as f64));
        let feedback_delay = t.integer_parameter(
            "feedbackDelay",
            0,
            "Backward delay f: the predictor uses y(t-f) and predicts later outputs",
        );
        t.range(&feedback_delay, Some(0.0), None);
        let preview = t.integer_parameter(
            "preview",
            0,
            "The input r at sample t is the reference for sample t + preview",
        );
        t.range(&preview, Some(0.0), Some(MAX_PREVIEW as f64));
        let meas_stamp = t.integer_input(
            "meas.stamp",
            -1,
            "Stamp s of the newest measurement packet received (-1: none)",
        );
        let meas_y = t.real_inputs("meas.y", MEASUREMENT_LEN, "Measurement y(s-{i})");
        let r = t.real_input("r", 0.0, "Reference r(t + preview)");
        let ctrl_stamp = t.integer_output(
            "ctrl.stamp",
            "Stamp of the control packet: the current sample t",
            &[&meas_stamp, &meas_y, &r],
        );
        let ctrl_u = t.real_outputs(
            "ctrl.u",
            PACKET_CONTROLS,
            "Control prediction u(t+{i}|t) (0 beyond N)",
            &[&meas_stamp, &meas_y, &r],
        );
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
    })
}

impl Model for NpcGenerator {
    const IDENTIFIER: &'static str = IDENTIFIER;
    const DESCRIPTION: &'static str = "Control prediction generator of networked predictive control \
         (Liu et al., IFAC 2005): each sample, a packet stamped t with the controls u(t|t)..u(t+N|t) \
         of eq. (21), from a Diophantine output predictor and the nominal controller C u = D e";
    type Vars = Vars;

    fn layout() -> LayoutRef<Vars> {
        LAYOUT.get(build)
    }

    fn guid() -> &'static str {
        LAYOUT.guid(build)
    }

    fn configure(v: &Vars, values: &Values) -> Result<Self, ParameterError> {
        let design = Design::new(
            values.reals(v.a),
            values.reals(v.b),
            i64::from(values.integer(v.delay)),
            values.reals(v.c),
            values.reals(v.d),
            i64::from(values.integer(v.horizon)),
            i64::from(values.integer(v.feedback_delay)),
        )?;
        let preview = values.integer(v.preview);
        if !(0..=MAX_PREVIEW as i32).contains(&preview) {
            return Err(ParameterError::new(
                "preview",
                format!("is {preview}: it must be in 0..={MAX_PREVIEW}"),
            ));
        }
        Ok(NpcGenerator {
            generator: ControlPredictionGenerator::new(&design, preview as usize),
            horizon: design.horizon(),
            controls: [0.0; PACKET_CONTROLS],
        })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        let reference = values.real(v.r);
        self.generator
            .predict(measurement(v, values), reference, &mut self.controls);
        let stamp = i32::try_from(self.generator.sample()).unwrap_or(i32::MAX);
        values.set_integer(v.ctrl_stamp, stamp);
        let out = values.reals_mut(v.ctrl_u);
        out[..=self.horizon].copy_from_slice(&self.controls[..=self.horizon]);
        out[self.horizon + 1..].fill(0.0);
    }

    fn step(&mut self, v: &Vars, values: &Values, events: &mut Events) {
        let packet = measurement(v, values);
        if let Some(p) = &packet {
            super::note_ignored_packet(events, "measurement", p.stamp, self.generator.verdict(p));
        }
        let control_now = values.reals(v.ctrl_u)[0];
        self.generator.commit(packet, values.real(v.r), control_now);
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
