//! Models for the layer's own tests: a sampled one, y(t) the sum of the
//! inputs u committed before sample t, and a continuous-time integrator.

use crate::model::{Environment, Events, LayoutCell, Model, Package};
use crate::registry::{ModelEntry, entry};
use crate::variables::{TableBuilder, Values, Var};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

/// The registry of the layer's own tests.
pub static MODELS: &[ModelEntry] = &[entry::<Counter>(), entry::<Integrator>()];

const PACKAGE: Package = Package {
    name: "fmi-export",
    version: "0",
    documentation: "A test model.",
    conventions: "",
};

pub struct CounterVars {
    u: Var<f64>,
    y: Var<f64>,
    echo: Var<f64>,
    samples: Var<i32>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Counter {
    pub total: f64,
    pub samples: i32,
}

impl Model for Counter {
    const IDENTIFIER: &'static str = "Counter";
    const DESCRIPTION: &'static str = "Sums its input";
    const PACKAGE: Package = PACKAGE;
    const EVENTS: &'static str = "Negative inputs";
    const DEFAULT_STOP_TIME: f64 = 10.0;
    type Vars = CounterVars;
    type ConfigError = String;

    fn declare(t: &mut TableBuilder) -> CounterVars {
        t.sample_period(1.0);
        let u = t.input("u", 0.0, "Input");
        let y = t.output("y", "Sum of the inputs so far", &[]);
        let echo = t.output("echo", "The input at this sample", &[&u]);
        let samples = t.output("samples", "Samples committed", &[]);
        CounterVars {
            u,
            y,
            echo,
            samples,
        }
    }

    fn layout_cell() -> &'static LayoutCell<CounterVars> {
        static CELL: LayoutCell<CounterVars> = LayoutCell::new();
        &CELL
    }

    fn configure(_: &CounterVars, _: &Values, _: &Environment) -> Result<Self, String> {
        Ok(Counter {
            total: 0.0,
            samples: 0,
        })
    }

    fn evaluate(&mut self, v: &CounterVars, values: &mut Values) {
        values.set(v.y, self.total);
        values.set(v.echo, values.get(v.u));
        values.set(v.samples, self.samples);
    }

    fn step(&mut self, v: &CounterVars, values: &Values, events: &mut Events) {
        let u = values.get(v.u);
        if u < 0.0 {
            events.note(|| format!("negative input {u}"));
        }
        self.total += u;
        self.samples += 1;
    }
}

impl Persist for Counter {
    fn save(&self, e: &mut Encoder) {
        e.f64(self.total);
        e.i64(i64::from(self.samples));
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.total = d.f64()?;
        self.samples =
            i32::try_from(d.i64()?).map_err(|_| DecodeError("samples out of range".into()))?;
        Ok(())
    }
}

pub struct IntegratorVars {
    gain: Var<f64>,
    limit: Var<f64>,
    u: Var<f64>,
    y: Var<f64>,
}

/// `y' = gain · u`, from y = 0; refuses a step that takes |y| past `limit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Integrator {
    pub y: f64,
    gain: f64,
    limit: f64,
}

impl Model for Integrator {
    const IDENTIFIER: &'static str = "Integrator";
    const DESCRIPTION: &'static str = "Integrates its input";
    const PACKAGE: Package = PACKAGE;
    const EVENTS: &'static str = "Steps of more than a second";
    const DEFAULT_STOP_TIME: f64 = 5.0;
    type Vars = IntegratorVars;
    type ConfigError = String;

    fn declare(t: &mut TableBuilder) -> IntegratorVars {
        t.continuous_time(0.05);
        let gain = t.parameter("gain", 1.0, "Gain");
        let limit = t.parameter("limit", 100.0, "Largest |y|");
        let u = t.input("u", 0.0, "Input");
        let y = t.output("y", "Integral of gain · u", &[]);
        IntegratorVars { gain, limit, u, y }
    }

    fn layout_cell() -> &'static LayoutCell<IntegratorVars> {
        static CELL: LayoutCell<IntegratorVars> = LayoutCell::new();
        &CELL
    }

    fn configure(v: &IntegratorVars, values: &Values, _: &Environment) -> Result<Self, String> {
        Ok(Integrator {
            y: 0.0,
            gain: values.get(v.gain),
            limit: values.get(v.limit),
        })
    }

    fn evaluate(&mut self, v: &IntegratorVars, values: &mut Values) {
        values.set(v.y, self.y);
    }

    fn advance(
        &mut self,
        v: &IntegratorVars,
        values: &Values,
        step_size: f64,
        events: &mut Events,
    ) -> Result<(), String> {
        if step_size > 1.0 {
            events.note(|| format!("a long step of {step_size} s"));
        }
        let y = self.y + self.gain * values.get(v.u) * step_size;
        if y.abs() > self.limit {
            return Err(format!("y = {y} would exceed the limit {}", self.limit));
        }
        self.y = y;
        Ok(())
    }
}

impl Persist for Integrator {
    fn save(&self, e: &mut Encoder) {
        e.f64(self.y);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.y = d.f64()?;
        Ok(())
    }
}
