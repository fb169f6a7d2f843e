//! A model for the layer's own tests: y(t) is the sum of the inputs u
//! committed before sample t.

use crate::model::{Environment, Events, LayoutCell, Model, Package};
use crate::registry::{ModelEntry, entry};
use crate::variables::{TableBuilder, Values, Var};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

/// The registry of the layer's own tests.
pub static MODELS: &[ModelEntry] = &[entry::<Counter>()];

pub struct Vars {
    u: Var<f64>,
    y: Var<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Counter {
    pub total: f64,
}

impl Model for Counter {
    const IDENTIFIER: &'static str = "Counter";
    const DESCRIPTION: &'static str = "Sums its input";
    const PACKAGE: Package = Package {
        name: "fmi-export",
        version: "0",
        documentation: "A test model.",
    };
    const EVENTS: &'static str = "None";
    const DEFAULT_STOP_TIME: f64 = 10.0;
    type Vars = Vars;
    type ConfigError = String;

    fn declare(t: &mut TableBuilder) -> Vars {
        t.sample_period(1.0);
        let u = t.input("u", 0.0, "Input");
        let y = t.output("y", "Sum of the inputs so far", &[]);
        Vars { u, y }
    }

    fn layout_cell() -> &'static LayoutCell<Vars> {
        static CELL: LayoutCell<Vars> = LayoutCell::new();
        &CELL
    }

    fn configure(_: &Vars, _: &Values, _: &Environment) -> Result<Self, String> {
        Ok(Counter { total: 0.0 })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        values.set(v.y, self.total);
    }

    fn step(&mut self, v: &Vars, values: &Values, _: &mut Events) {
        self.total += values.get(v.u);
    }
}

impl Persist for Counter {
    fn save(&self, e: &mut Encoder) {
        e.f64(self.total);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.total = d.f64()?;
        Ok(())
    }
}
