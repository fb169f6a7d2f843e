//! What an instance does whichever FMI version calls it: the values behind
//! the value references, the parameters checked and the model built from
//! them, the sample clock, and each step. A version's layer decides which
//! call is allowed when and reports the errors this returns.

use crate::model::{Environment, Events, LayoutRef, Model};
use crate::variables::{Causality, Kind, Values};
use std::fmt;

/// Why the core refused an operation: the message the version's layer logs.
/// A boxed string, so that a `Result<(), Refusal>` is returned in registers
/// on the hot path.
#[derive(Debug, PartialEq, Eq)]
pub struct Refusal(Box<str>);

impl Refusal {
    pub fn message(&self) -> &str {
        &self.0
    }
}

impl From<String> for Refusal {
    #[cold]
    fn from(message: String) -> Self {
        Refusal(message.into_boxed_str())
    }
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// The instance's data that an FMU state saves.
pub struct Data<M> {
    pub start_time: f64,
    /// The current sample: time is `start_time + sample * Ts`.
    pub sample: i64,
    pub values: Values,
    /// Built from the parameters when initialization ends.
    pub model: Option<M>,
    pub parameters_changed: bool,
    /// Whether the outputs in `values` are those of the current sample.
    pub outputs_fresh: bool,
}

impl<M: Clone> Clone for Data<M> {
    fn clone(&self) -> Self {
        Data {
            start_time: self.start_time,
            sample: self.sample,
            values: self.values.clone(),
            model: self.model.clone(),
            parameters_changed: self.parameters_changed,
            outputs_fresh: self.outputs_fresh,
        }
    }
}

/// What a get may do to bring outputs up to date, as the version's state says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outputs {
    /// Initialization: build the model from the parameters, then evaluate.
    Configure,
    /// Stepping: evaluate the current sample.
    Evaluate,
    /// After termination or an error: keep the outputs as last computed.
    Keep,
}

pub struct Core<M: Model> {
    pub data: Data<M>,
    /// The model's tables, shared with its other live instances.
    pub layout: LayoutRef<M::Vars>,
    pub environment: Environment,
}

impl<M: Model> Core<M> {
    pub fn new(environment: Environment) -> Self {
        let layout = M::layout();
        Core {
            data: Self::fresh(&layout.table.start_values()),
            layout,
            environment,
        }
    }

    fn fresh(start: &Values) -> Data<M> {
        Data {
            start_time: 0.0,
            sample: 0,
            values: start.clone(),
            model: None,
            parameters_changed: true,
            outputs_fresh: false,
        }
    }

    /// Back to the start values, as instantiated.
    pub fn reset(&mut self) {
        self.data = Self::fresh(&self.layout.table.start_values());
    }

    #[inline]
    fn sample_period(&self) -> f64 {
        self.data.values.get(self.layout.table.sample_period())
    }

    /// The experiment's start and (optional) stop time.
    pub fn setup(&mut self, start_time: f64, stop_time: Option<f64>) -> Result<(), Refusal> {
        if !start_time.is_finite() {
            return Err(Refusal::from(format!(
                "startTime = {start_time} must be finite"
            )));
        }
        if let Some(stop) = stop_time.filter(|&s| s.is_nan() || s < start_time) {
            return Err(Refusal::from(format!(
                "stopTime = {stop} is before startTime = {start_time}"
            )));
        }
        self.data.start_time = start_time;
        Ok(())
    }

    /// Builds the model from the current parameters when they changed.
    pub fn configure(&mut self) -> Result<(), Refusal> {
        if self.data.model.is_some() && !self.data.parameters_changed {
            return Ok(());
        }
        let ts = self.sample_period();
        if !(ts.is_finite() && ts > 0.0) {
            return Err(Refusal::from(format!(
                "parameter Ts = {ts}: the sample period must be finite and > 0"
            )));
        }
        let values = &self.data.values;
        for v in self.layout.table.variables() {
            if v.causality != Causality::Parameter {
                continue;
            }
            let x = match v.kind {
                Kind::Real => values.real[v.slot()],
                Kind::Integer => f64::from(values.integer[v.slot()]),
                _ => continue,
            };
            let below = v.min.is_some_and(|m| x < m);
            let above = v.max.is_some_and(|m| x > m);
            if below || above {
                let bound = |b: Option<f64>| b.map_or(String::new(), |b| b.to_string());
                return Err(Refusal::from(format!(
                    "parameter {} = {x} is outside its range [{}, {}]",
                    v.name,
                    bound(v.min),
                    bound(v.max)
                )));
            }
        }
        let model = M::configure(&self.layout.vars, values, &self.environment)
            .map_err(|e| Refusal::from(e.to_string()))?;
        self.data.model = Some(model);
        self.data.parameters_changed = false;
        self.data.outputs_fresh = false;
        Ok(())
    }

    /// Ends initialization: the model is built and the clock at sample 0.
    pub fn start(&mut self) -> Result<(), Refusal> {
        self.configure()?;
        self.data.sample = 0;
        Ok(())
    }

    #[inline]
    fn evaluate(&mut self) {
        if let Some(model) = self.data.model.as_mut() {
            model.evaluate(&self.layout.vars, &mut self.data.values);
            self.data.outputs_fresh = true;
        }
    }

    /// Brings the outputs up to date if any of `vrs` is an output; `outputs`
    /// says what may be done, and is asked only when they are stale.
    #[inline]
    fn refresh_outputs(
        &mut self,
        vrs: &[u32],
        outputs: impl FnOnce() -> Outputs,
    ) -> Result<(), Refusal> {
        if self.data.outputs_fresh {
            return Ok(());
        }
        let access = self.layout.table.access();
        let wants_output = vrs.iter().any(|&vr| {
            access
                .get(vr as usize)
                .is_some_and(|a| a.causality == Causality::Output)
        });
        if !wants_output {
            return Ok(());
        }
        match outputs() {
            Outputs::Configure => self.configure()?,
            Outputs::Evaluate => {}
            Outputs::Keep => return Ok(()),
        }
        self.evaluate();
        Ok(())
    }

    /// The message for a value reference that is unknown or of another kind.
    #[cold]
    pub fn bad_reference(&self, vr: u32, kind: Kind) -> String {
        let table = &self.layout.table;
        match table.get(vr) {
            Some(v) => format!(
                "value reference {vr} is {} '{}', not {}",
                v.kind.xml_name(),
                v.name,
                kind.xml_name()
            ),
            None => format!(
                "unknown value reference {vr}: {} has value references 0..{}",
                M::IDENTIFIER,
                table.variables().len() - 1
            ),
        }
    }

    /// Reads the variables `vrs` of `kind` into `out` with `read`.
    #[inline]
    pub fn get<T>(
        &mut self,
        kind: Kind,
        vrs: &[u32],
        out: &mut [T],
        outputs: impl FnOnce() -> Outputs,
        read: impl Fn(&Values, usize) -> T,
    ) -> Result<(), Refusal> {
        self.refresh_outputs(vrs, outputs)?;
        let access = self.layout.table.access();
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            match access.get(vr as usize) {
                Some(a) if a.kind == kind => *o = read(&self.data.values, a.slot as usize),
                _ => return Err(Refusal::from(self.bad_reference(vr, kind))),
            }
        }
        Ok(())
    }

    /// Whether a variable of this causality may be set now: inputs always,
    /// parameters while `parameters_open`, outputs never.
    fn settable(causality: Causality, parameters_open: bool) -> bool {
        match causality {
            Causality::Input => true,
            Causality::Parameter => parameters_open,
            Causality::Output => false,
        }
    }

    /// Sets the variables `vrs` of `kind` to `values` with `write`. Every
    /// value is checked first, so that a refused call changes nothing.
    #[inline]
    pub fn set<T: Copy + fmt::Display>(
        &mut self,
        kind: Kind,
        vrs: &[u32],
        values: &[T],
        parameters_open: bool,
        finite: impl Fn(T) -> bool,
        write: impl Fn(&mut Values, usize, T),
    ) -> Result<(), Refusal> {
        let access = self.layout.table.access();
        let mut sets_parameter = false;
        let accepted = vrs.iter().zip(values).all(|(&vr, &x)| {
            access.get(vr as usize).is_some_and(|a| {
                sets_parameter |= a.causality == Causality::Parameter;
                a.kind == kind && Self::settable(a.causality, parameters_open) && finite(x)
            })
        });
        if !accepted {
            return Err(Refusal::from(self.refusal(
                kind,
                vrs,
                values,
                parameters_open,
                finite,
            )));
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            write(&mut self.data.values, access[vr as usize].slot as usize, x);
        }
        if sets_parameter {
            self.data.parameters_changed = true;
        }
        if !vrs.is_empty() {
            self.data.outputs_fresh = false;
        }
        Ok(())
    }

    /// Why [`Self::set`] refused: the first value it could not take.
    #[cold]
    fn refusal<T: Copy + fmt::Display>(
        &self,
        kind: Kind,
        vrs: &[u32],
        values: &[T],
        parameters_open: bool,
        finite: impl Fn(T) -> bool,
    ) -> String {
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = match self.layout.table.get(vr) {
                Some(v) if v.kind == kind => v,
                _ => return self.bad_reference(vr, kind),
            };
            match v.causality {
                Causality::Output => return format!("'{}' is an output: it cannot be set", v.name),
                Causality::Parameter if !parameters_open => {
                    return format!(
                        "parameter '{}' is fixed: it can only be set before \
                         fmi2ExitInitializationMode",
                        v.name
                    );
                }
                _ if !finite(x) => {
                    return format!(
                        "'{}' = {x}: values must be finite; the value was not set",
                        v.name
                    );
                }
                _ => {}
            }
        }
        "a value was refused".into()
    }

    /// Reads string variables.
    pub fn get_strings(&self, vrs: &[u32], out: &mut Vec<String>) -> Result<(), Refusal> {
        out.clear();
        for &vr in vrs {
            let slot = match self.layout.table.access().get(vr as usize) {
                Some(a) if a.kind == Kind::String => a.slot as usize,
                _ => return Err(Refusal::from(self.bad_reference(vr, Kind::String))),
            };
            out.push(self.data.values.string[slot].clone());
        }
        Ok(())
    }

    /// Commits the current sample and moves to the next one. `notes`
    /// collects the model's events when given.
    #[inline]
    pub fn do_step(
        &mut self,
        current_time: f64,
        step_size: f64,
        notes: Option<&mut Vec<String>>,
    ) -> Result<(), Refusal> {
        let ts = self.sample_period();
        if !(step_size.is_finite() && (step_size - ts).abs() <= 1e-9 * ts) {
            return Err(Refusal::from(format!(
                "communicationStepSize = {step_size} is not the sample period Ts = {ts}: \
                 each step advances exactly one sample"
            )));
        }
        let position = (current_time - self.data.start_time) / ts;
        if !(position.is_finite() && position.round() == self.data.sample as f64) {
            let expected = self.data.start_time + self.data.sample as f64 * ts;
            return Err(Refusal::from(format!(
                "currentCommunicationPoint = {current_time} is not the FMU's current \
                 sample {} (time {expected}): steps must follow each other",
                self.data.sample
            )));
        }
        if !self.data.outputs_fresh {
            self.evaluate();
        }
        let mut events = Events::new(notes);
        let model = self
            .data
            .model
            .as_mut()
            .expect("initialization built the model before stepping");
        model.step(&self.layout.vars, &self.data.values, &mut events);
        self.data.sample += 1;
        self.data.outputs_fresh = false;
        Ok(())
    }

    /// The time the instance has reached.
    pub fn time(&self) -> f64 {
        self.data.start_time + self.data.sample as f64 * self.sample_period()
    }
}
