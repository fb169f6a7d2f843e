//! ArxPlant: the plant `A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t)`.

use crate::codec::{DecodeError, Decoder, Encoder, Persist};
use crate::fmi::model::{Events, Layout, LayoutCell, LayoutRef, Model};
use crate::fmi::variables::{IntVar, RealArray, RealVar, Values};
use crate::generator::ParameterError;
use crate::generator::design::COEFFICIENTS;
use crate::plant::ArxPlant as Plant;

pub struct Vars {
    a: RealArray,
    b: RealArray,
    delay: IntVar,
    y0: RealArray,
    noise_std: RealVar,
    seed: IntVar,
    u: RealVar,
    y: RealVar,
}

#[derive(Clone, Debug)]
pub struct ArxPlant {
    plant: Plant,
}

const IDENTIFIER: &str = "ArxPlant";

static LAYOUT: LayoutCell<Vars> = LayoutCell::new();

fn build() -> Layout<Vars> {
    Layout::new(IDENTIFIER, |t| {
        let mut a_start = [0.0; COEFFICIENTS];
        a_start[0] = 1.0;
        let a = t.real_parameters("A", &a_start, "Coefficient of z^-{i} in A(z^-1)");
        let b = t.real_parameters(
            "B",
            &[0.0; COEFFICIENTS],
            "Coefficient of z^-{i} in B(z^-1)",
        );
        let delay = t.integer_parameter("delay", 1, "Plant delay d >= 1 in samples");
        t.range(&delay, Some(1.0), None);
        let y0 = t.real_parameters(
            "y0",
            &[0.0; COEFFICIENTS],
            "Initial output y(-{i}) (y0[0] is y(0))",
        );
        let noise_std = t.real_parameter(
            "noiseStd",
            0.0,
            "Standard deviation of the white noise e(t)",
        );
        t.range(&noise_std, Some(0.0), None);
        let seed = t.integer_parameter("seed", 0, "Seed of the noise");
        let u = t.real_input("u", 0.0, "Control input u(t)");
        let y = t.real_output("y", "Plant output y(t); does not depend on u(t)", &[]);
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
    })
}

impl Model for ArxPlant {
    const IDENTIFIER: &'static str = IDENTIFIER;
    const DESCRIPTION: &'static str = "Discrete-time ARX plant A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t) \
         with white Gaussian noise e, eq. (30) of Liu et al. (IFAC 2005)";
    type Vars = Vars;

    fn layout() -> LayoutRef<Vars> {
        LAYOUT.get(build)
    }

    fn guid() -> &'static str {
        LAYOUT.guid(build)
    }

    fn configure(v: &Vars, values: &Values) -> Result<Self, ParameterError> {
        let plant = Plant::new(
            values.reals(v.a),
            values.reals(v.b),
            i64::from(values.integer(v.delay)),
            values.reals(v.y0),
            values.real(v.noise_std),
            i64::from(values.integer(v.seed)),
        )?;
        Ok(ArxPlant { plant })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        values.set_real(v.y, self.plant.output());
    }

    fn step(&mut self, v: &Vars, values: &Values, _events: &mut Events) {
        self.plant.commit(values.real(v.u));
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
