//! ArxPlant: the plant `A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t)`.

use crate::generator::ParameterError;
use crate::generator::design::COEFFICIENTS;
use crate::plant::ArxPlant as Plant;
use fmi_export::{
    Array, Environment, Events, LayoutCell, Model, Package, TableBuilder, Values, Var,
};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

pub struct Vars {
    a: Array<f64>,
    b: Array<f64>,
    delay: Var<i32>,
    y0: Array<f64>,
    noise_std: Var<f64>,
    seed: Var<i32>,
    u: Var<f64>,
    y: Var<f64>,
}

#[derive(Clone, Debug)]
pub struct ArxPlant {
    plant: Plant,
}

impl Model for ArxPlant {
    const IDENTIFIER: &'static str = "ArxPlant";
    const DESCRIPTION: &'static str = "Discrete-time ARX plant A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t) \
         with white Gaussian noise e, eq. (30) of Liu et al. (IFAC 2005)";
    const PACKAGE: Package = super::PACKAGE;
    const EVENTS: &'static str = super::EVENTS;
    const DEFAULT_STOP_TIME: f64 = super::DEFAULT_STOP_TIME;
    type Vars = Vars;
    type ConfigError = ParameterError;

    fn declare(t: &mut TableBuilder) -> Vars {
        t.sample_period(1.0);
        let mut a_start = [0.0; COEFFICIENTS];
        a_start[0] = 1.0;
        let a = t.parameters("A", &a_start, "Coefficient of z^-{i} in A(z^-1)");
        let b = t.parameters(
            "B",
            &[0.0; COEFFICIENTS],
            "Coefficient of z^-{i} in B(z^-1)",
        );
        let delay = t.parameter("delay", 1, "Plant delay d >= 1 in samples");
        t.range(&delay, Some(1.0), None);
        let y0 = t.parameters(
            "y0",
            &[0.0; COEFFICIENTS],
            "Initial output y(-{i}) (y0[0] is y(0))",
        );
        let noise_std = t.parameter(
            "noiseStd",
            0.0,
            "Standard deviation of the white noise e(t)",
        );
        t.range(&noise_std, Some(0.0), None);
        let seed = t.parameter("seed", 0, "Seed of the noise");
        let u = t.input("u", 0.0, "Control input u(t)");
        let y = t.output("y", "Plant output y(t); does not depend on u(t)", &[]);
        Vars {
            a,
            b,
            delay,
            y0,
            noise_std,
            seed,
            u,
            y,
        }
    }

    fn layout_cell() -> &'static LayoutCell<Vars> {
        static CELL: LayoutCell<Vars> = LayoutCell::new();
        &CELL
    }

    fn configure(v: &Vars, values: &Values, _: &Environment) -> Result<Self, ParameterError> {
        let plant = Plant::new(
            values.slice(v.a),
            values.slice(v.b),
            i64::from(values.get(v.delay)),
            values.slice(v.y0),
            values.get(v.noise_std),
            i64::from(values.get(v.seed)),
        )?;
        Ok(ArxPlant { plant })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        values.set(v.y, self.plant.output());
    }

    fn step(&mut self, v: &Vars, values: &Values, _events: &mut Events) {
        self.plant.commit(values.get(v.u));
    }
}

impl Persist for ArxPlant {
    fn save(&self, e: &mut Encoder) {
        self.plant.save(e);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.plant.restore(d)
    }
}
