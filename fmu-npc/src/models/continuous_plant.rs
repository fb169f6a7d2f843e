//! ContinuousPlant: the continuous-time plant `G(s) = num(s) / den(s)`.

use crate::continuous::ContinuousPlant as Plant;
use crate::generator::ParameterError;
use crate::generator::design::COEFFICIENTS;
use fmi_export::{
    Array, Environment, Events, LayoutCell, Model, Package, TableBuilder, Values, Var,
};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

/// The default experiment's output interval: a hundredth of the default
/// plant's time constant (any step is exact; this only sets the grid).
const DEFAULT_STEP: f64 = 0.01;

pub struct Vars {
    num: Array<f64>,
    den: Array<f64>,
    u: Var<f64>,
    y: Var<f64>,
}

#[derive(Clone, Debug)]
pub struct ContinuousPlant {
    plant: Plant,
    /// `y = C x` at the current state: without feedthrough it does not
    /// depend on the input.
    output: f64,
}

impl Model for ContinuousPlant {
    const IDENTIFIER: &'static str = "ContinuousPlant";
    const DESCRIPTION: &'static str = "Continuous-time SISO plant G(s) = num(s) / den(s), strictly \
         proper, of order up to 8, starting at rest; the input is held between communication points \
         and the state advances exactly (zero-order hold, matrix exponential)";
    const PACKAGE: Package = super::PACKAGE;
    const EVENTS: &'static str = "None: the plant reports no events";
    /// Ten time constants of the default plant 1 / (s + 1).
    const DEFAULT_STOP_TIME: f64 = 10.0;
    type Vars = Vars;
    type ConfigError = ParameterError;

    fn declare(t: &mut TableBuilder) -> Vars {
        t.continuous_time(DEFAULT_STEP);
        let mut num_start = [0.0; COEFFICIENTS];
        num_start[0] = 1.0;
        let mut den_start = [0.0; COEFFICIENTS];
        den_start[..2].copy_from_slice(&[1.0, 1.0]);
        let num = t.parameters(
            "num",
            &num_start,
            "Coefficient of s^{i} in the numerator num(s)",
        );
        let den = t.parameters(
            "den",
            &den_start,
            "Coefficient of s^{i} in the denominator den(s); the order is the highest i with \
             den[i] != 0",
        );
        let u = t.input(
            "u",
            0.0,
            "Input u(t), held from one communication point to the next",
        );
        let y = t.output(
            "y",
            "Output y(t); does not depend on u(t) (G is strictly proper)",
            &[],
        );
        Vars { num, den, u, y }
    }

    fn layout_cell() -> &'static LayoutCell<Vars> {
        static CELL: LayoutCell<Vars> = LayoutCell::new();
        &CELL
    }

    /// The plant at rest; refuses a G(s) with direct feedthrough, since the
    /// model description declares y independent of u.
    fn configure(v: &Vars, values: &Values, _: &Environment) -> Result<Self, ParameterError> {
        let num = values.slice(v.num);
        let plant = Plant::new(num, values.slice(v.den))?;
        if plant.has_direct_feedthrough() {
            let n = plant.order();
            return Err(ParameterError::new(
                format!("num[{n}]"),
                format!(
                    "is {}: G(s) must be strictly proper (num of degree below the order {n} of \
                     den), because this FMU declares y independent of u at the same instant, \
                     which lets it close a loop without an algebraic loop; model the \
                     feedthrough num[{n}]/den[{n}] outside it",
                    num[n]
                ),
            ));
        }
        Ok(ContinuousPlant { plant, output: 0.0 })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        values.set(v.y, self.output);
    }

    fn advance(
        &mut self,
        v: &Vars,
        values: &Values,
        step_size: f64,
        _: &mut Events,
    ) -> Result<(), String> {
        let u = values.get(v.u);
        let advanced = self.plant.advance(u, step_size);
        self.output = advanced
            .and_then(|()| self.plant.output(u))
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}

impl Persist for ContinuousPlant {
    fn save(&self, e: &mut Encoder) {
        self.plant.save(e);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.plant.restore(d)?;
        self.output = self
            .plant
            .output(0.0)
            .map_err(|e| DecodeError(format!("corrupt state: {e}")))?;
        Ok(())
    }
}
