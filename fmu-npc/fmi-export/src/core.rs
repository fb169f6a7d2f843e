//! What an instance does whichever FMI version calls it: the values behind
//! the value references, the parameters checked and the model built from
//! them, the clock, and each step. A version's layer decides which call is
//! allowed when and reports the errors this returns.
//!
//! The clock (docs/semantics.md, "Time"): a sampled model samples at the
//! start time and every Ts after it, at the communication points of a
//! constant step h = Ts/k (every k-th point; the outputs hold in between) or
//! h = k·Ts (k samples per step); a continuous-time model advances by any h.

use crate::clock::{Cadence, FixedStep};
use crate::model::{Environment, Events, LayoutRef, Model};
use crate::variables::{Causality, Decoupled, Kind, Start, Table, TimeBase, Values};
use crate::variant::{Timing, Variant, VariantError};
use std::fmt;

/// The instance's data that an FMU state saves.
pub struct Data<M> {
    pub start_time: f64,
    /// The communication point reached: the start time, then the end of the
    /// last successful step.
    pub time: f64,
    /// The steps taken since initialization ended.
    pub steps: i64,
    /// A sampled model's communication step, fixed by the first step.
    pub fixed_step: Option<FixedStep>,
    pub values: Values,
    /// In the decoupled timing: the inputs taken at a sample's instant, as
    /// set at the first point of the sample's span.
    pub instant: Values,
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
            time: self.time,
            steps: self.steps,
            fixed_step: self.fixed_step,
            values: self.values.clone(),
            instant: self.instant.clone(),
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
    /// Stepping: evaluate the current sample (between samples the outputs hold).
    Evaluate,
    /// After termination or an error: keep the outputs as last computed.
    Keep,
}

/// How an FMI version names the calls the core's messages refer to.
#[derive(Debug)]
pub struct CallNames {
    pub exit_initialization_mode: &'static str,
    pub do_step: &'static str,
}

pub struct Core<M: Model> {
    pub data: Data<M>,
    /// The names of the calling version's functions, for messages.
    calls: &'static CallNames,
    /// The model's tables, shared with its other live instances.
    pub layout: LayoutRef<M::Vars>,
    pub environment: Environment,
    /// The variant's start values: what the instance begins and resets
    /// with, and in the decoupled timing the inputs of its first step.
    start: Values,
    /// What the decoupled timing needs; `None` in the same-sample timing.
    decoupled: Option<DecoupledOutputs>,
}

/// The slot of a variable in [`Values`].
type Slot = (Kind, usize);

/// How the outputs of a model move in the decoupled timing.
struct DecoupledOutputs {
    /// The outputs one communication step late, and their idle values
    /// (before the first step).
    delayed: Vec<(Slot, Start)>,
    /// The anticipated outputs, when the variant holds them for the sample.
    held: Vec<Slot>,
    /// Whether a commit evaluates again: an output depends on no input, or
    /// is held.
    recomputed: bool,
    inputs: Vec<Slot>,
    /// The inputs taken at each sample's instant.
    at_instant: Vec<Slot>,
    /// The fewest communication steps per sample the variant takes.
    steps_per_sample: Option<u32>,
    /// Where outputs (or the inputs set) wait meanwhile.
    kept: Values,
}

impl DecoupledOutputs {
    fn of(table: &Table, variant: &Variant) -> Self {
        let mut delayed = Vec::new();
        let mut held = Vec::new();
        let mut recomputed = false;
        for v in table.variables() {
            if v.causality != Causality::Output {
                continue;
            }
            let slot = (v.kind, v.slot());
            match &v.decoupled {
                Decoupled::Anticipated { .. } if variant.hold => {
                    held.push(slot);
                    recomputed = true;
                }
                Decoupled::Delayed { idle } | Decoupled::Anticipated { idle } => {
                    delayed.push((slot, idle.clone()));
                }
                Decoupled::Unchanged | Decoupled::AtInstant => recomputed = true,
            }
        }
        let at_instant = table
            .inputs()
            .filter(|v| v.decoupled == Decoupled::AtInstant)
            .map(|v| (v.kind, v.slot()))
            .collect();
        DecoupledOutputs {
            delayed,
            held,
            recomputed,
            inputs: table.inputs().map(|v| (v.kind, v.slot())).collect(),
            at_instant,
            steps_per_sample: variant.steps_per_sample,
            kept: table.start_values(),
        }
    }

    fn delayed_slots(delayed: &[(Slot, Start)]) -> impl Iterator<Item = Slot> + '_ {
        delayed.iter().map(|(slot, _)| *slot)
    }
}

/// Copies the variables at `slots` from `from` to `to`.
fn copy_slots(from: &Values, to: &mut Values, slots: impl Iterator<Item = Slot>) {
    for (kind, i) in slots {
        match kind {
            Kind::Real => to.real[i] = from.real[i],
            Kind::Integer => to.integer[i] = from.integer[i],
            Kind::Boolean => to.boolean[i] = from.boolean[i],
            Kind::String => to.string[i].clone_from(&from.string[i]),
        }
    }
}

/// Writes `value` into the variable at `slot`.
fn write_start(values: &mut Values, (kind, i): Slot, value: &Start) {
    match (kind, value) {
        (Kind::Real, Start::Real(x)) => values.real[i] = *x,
        (Kind::Integer, Start::Integer(x)) => values.integer[i] = *x,
        (Kind::Boolean, Start::Boolean(x)) => values.boolean[i] = *x,
        (Kind::String, Start::String(x)) => values.string[i].clone_from(x),
        _ => unreachable!("an idle value has its variable's kind"),
    }
}

impl<M: Model> Core<M> {
    /// An instance of the model's default variant, called as `calls` name.
    pub fn new(environment: Environment, calls: &'static CallNames) -> Self {
        Self::varied(environment, &Variant::default(), calls).expect("the default variant applies")
    }

    /// An instance of `variant`, refused when its start values do not fit
    /// the model's parameters.
    pub fn varied(
        environment: Environment,
        variant: &Variant,
        calls: &'static CallNames,
    ) -> Result<Self, VariantError> {
        let layout = M::layout();
        let table = variant.apply(&layout.table)?;
        let start = table.start_values();
        let decoupled = (variant.timing == Timing::Decoupled)
            .then(|| DecoupledOutputs::of(&layout.table, variant));
        Ok(Core {
            calls,
            data: Self::fresh(&start),
            layout,
            environment,
            start,
            decoupled,
        })
    }

    /// The instance's timing.
    pub fn timing(&self) -> Timing {
        match self.decoupled {
            Some(_) => Timing::Decoupled,
            None => Timing::SameSample,
        }
    }

    fn fresh(start: &Values) -> Data<M> {
        Data {
            start_time: 0.0,
            time: 0.0,
            steps: 0,
            fixed_step: None,
            values: start.clone(),
            instant: start.clone(),
            model: None,
            parameters_changed: true,
            outputs_fresh: false,
        }
    }

    /// Back to the start values, as instantiated.
    pub fn reset(&mut self) {
        self.data = Self::fresh(&self.start);
    }

    /// The experiment's start and (optional) stop time.
    pub fn setup(&mut self, start_time: f64, stop_time: Option<f64>) -> Result<(), String> {
        if !start_time.is_finite() {
            return Err(format!("startTime = {start_time} must be finite"));
        }
        if let Some(stop) = stop_time.filter(|&s| s.is_nan() || s < start_time) {
            return Err(format!(
                "stopTime = {stop} is before startTime = {start_time}"
            ));
        }
        self.data.start_time = start_time;
        Ok(())
    }

    /// Builds the model from the current parameters when they changed.
    pub fn configure(&mut self) -> Result<(), String> {
        if self.data.model.is_some() && !self.data.parameters_changed {
            return Ok(());
        }
        if let Some(ts) = self
            .layout
            .table
            .sample_period()
            .map(|v| self.data.values.get(v))
            && !(ts.is_finite() && ts > 0.0)
        {
            return Err(format!(
                "parameter Ts = {ts}: the sample period must be finite and > 0"
            ));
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
                let bound = |b: Option<f64>| b.map_or(String::new(), spelled);
                return Err(format!(
                    "parameter {} = {} is outside its range [{}, {}]",
                    v.name,
                    spelled(x),
                    bound(v.min),
                    bound(v.max)
                ));
            }
        }
        let model = M::configure(&self.layout.vars, values, &self.environment)
            .map_err(|e| e.to_string())?;
        self.data.model = Some(model);
        self.data.parameters_changed = false;
        self.data.outputs_fresh = false;
        Ok(())
    }

    /// Ends initialization: the model is built and the clock at the start
    /// (sample 0), the step not yet chosen.
    pub fn start(&mut self) -> Result<(), String> {
        self.configure()?;
        self.data.time = self.data.start_time;
        self.data.steps = 0;
        self.data.fixed_step = None;
        Ok(())
    }

    /// Whether the current communication point is a sample instant; always
    /// so in continuous time, before the first step, and for h >= Ts.
    #[inline]
    fn at_sample(&self) -> bool {
        match self.data.fixed_step.map(|s| s.cadence) {
            Some(Cadence::StepsPerSample(k)) => k == 1 || self.data.steps % i64::from(k) == 0,
            _ => true,
        }
    }

    fn evaluate(&mut self) {
        if let Some(model) = self.data.model.as_mut() {
            model.evaluate(&self.layout.vars, &mut self.data.values);
            self.data.outputs_fresh = true;
        }
    }

    /// The outputs for a get: those of the inputs as set, or in the
    /// decoupled timing (where, once a step is taken, every commit leaves
    /// the outputs up to date) those of the start: from the start inputs,
    /// the delayed outputs idle.
    fn evaluate_for_get(&mut self) {
        let Some(plan) = self.decoupled.as_mut() else {
            return self.evaluate();
        };
        let Some(model) = self.data.model.as_mut() else {
            return;
        };
        let values = &mut self.data.values;
        copy_slots(values, &mut plan.kept, plan.inputs.iter().copied());
        copy_slots(&self.start, values, plan.inputs.iter().copied());
        model.evaluate(&self.layout.vars, values);
        copy_slots(&plan.kept, values, plan.inputs.iter().copied());
        for (slot, idle) in &plan.delayed {
            write_start(values, *slot, idle);
        }
        self.data.outputs_fresh = true;
    }

    /// Brings the outputs up to date if any of `vrs` is an output. Inlined:
    /// most gets find them fresh.
    #[inline]
    fn refresh_outputs(
        &mut self,
        vrs: &[u32],
        outputs: impl FnOnce() -> Outputs,
    ) -> Result<(), String> {
        if self.data.outputs_fresh {
            Ok(())
        } else {
            self.refresh_stale_outputs(vrs, outputs)
        }
    }

    /// `outputs` says what may be done; it is asked only here, for stale outputs.
    fn refresh_stale_outputs(
        &mut self,
        vrs: &[u32],
        outputs: impl FnOnce() -> Outputs,
    ) -> Result<(), String> {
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
            Outputs::Evaluate if self.at_sample() => {}
            Outputs::Evaluate | Outputs::Keep => return Ok(()),
        }
        self.evaluate_for_get();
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
    ) -> Result<(), String> {
        self.refresh_outputs(vrs, outputs)?;
        let access = self.layout.table.access();
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            match access.get(vr as usize) {
                Some(a) if a.kind == kind => *o = read(&self.data.values, a.slot as usize),
                _ => return Err(self.bad_reference(vr, kind)),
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
    ) -> Result<(), String> {
        let access = self.layout.table.access();
        let mut sets_parameter = false;
        let accepted = vrs.iter().zip(values).all(|(&vr, &x)| {
            access.get(vr as usize).is_some_and(|a| {
                sets_parameter |= a.causality == Causality::Parameter;
                a.kind == kind && Self::settable(a.causality, parameters_open) && finite(x)
            })
        });
        if !accepted {
            return Err(self.refusal(kind, vrs, values, parameters_open, finite));
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            write(&mut self.data.values, access[vr as usize].slot as usize, x);
        }
        if sets_parameter {
            self.data.parameters_changed = true;
        }
        // In the decoupled timing no output follows an input.
        if sets_parameter || (self.decoupled.is_none() && !vrs.is_empty()) {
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
                        "parameter '{}' is fixed: it can only be set before {}",
                        v.name, self.calls.exit_initialization_mode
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
    pub fn get_strings(&self, vrs: &[u32], out: &mut Vec<String>) -> Result<(), String> {
        out.clear();
        for &vr in vrs {
            let slot = match self.layout.table.access().get(vr as usize) {
                Some(a) if a.kind == Kind::String => a.slot as usize,
                _ => return Err(self.bad_reference(vr, Kind::String)),
            };
            out.push(self.data.values.string[slot].clone());
        }
        Ok(())
    }

    /// One communication step from `current_time` to `current_time +
    /// step_size`: a sampled model commits the samples the step starts (none
    /// between samples), a continuous-time model advances. `notes` collects
    /// the model's events, each with its sample or time in front, when given.
    pub fn do_step(
        &mut self,
        current_time: f64,
        step_size: f64,
        mut notes: Option<&mut Vec<String>>,
    ) -> Result<(), String> {
        if !(step_size.is_finite() && step_size > 0.0) {
            return Err(format!(
                "communicationStepSize = {step_size}: it must be finite and > 0"
            ));
        }
        let fixed_step = match (self.layout.table.time_base(), self.data.fixed_step) {
            (TimeBase::Continuous { .. }, _) => None,
            (TimeBase::Sampled(_), Some(fixed)) if fixed.is(step_size) => Some(fixed),
            (TimeBase::Sampled(ts), _) => Some(self.new_step(step_size, self.data.values.get(ts))?),
        };
        let off = (current_time - self.data.time).abs();
        if off.is_nan() || off > 0.5 * step_size {
            return Err(format!(
                "currentCommunicationPoint = {current_time} is not the FMU's time {} (the end \
                 of its last step, after {} steps): steps must follow each other",
                self.data.time, self.data.steps
            ));
        }
        let steps = self.data.steps;
        let cadence = fixed_step.map(|s| s.cadence);
        if self.decoupled.is_some() {
            self.decoupled_step(cadence, step_size, notes)?;
        } else {
            match cadence {
                None => self.advance(step_size, notes)?,
                Some(Cadence::StepsPerSample(k)) => {
                    let k = i64::from(k);
                    if k == 1 || steps % k == 0 {
                        self.commit_sample(steps / k, notes);
                    }
                }
                Some(Cadence::SamplesPerStep(k)) => {
                    let k = i64::from(k);
                    for j in 0..k {
                        self.commit_sample(steps * k + j, notes.as_deref_mut());
                    }
                }
            }
        }
        self.data.fixed_step = fixed_step;
        self.data.steps += 1;
        self.data.time = current_time + step_size;
        // Decoupled outputs were brought up to date by the commit (and hold
        // between samples).
        self.data.outputs_fresh = self.decoupled.is_some();
        Ok(())
    }

    /// The step `step_size` of a sampled model whose fixed step, if any, is
    /// another: refused then, else checked against the sample period.
    #[cold]
    fn new_step(&self, step_size: f64, ts: f64) -> Result<FixedStep, String> {
        match self.data.fixed_step {
            Some(fixed) => Err(format!(
                "communicationStepSize = {step_size} differs from {}, the step of the first \
                 {}: with canHandleVariableCommunicationStepSize=\"false\" every step \
                 must be the same (to {:e} relative)",
                fixed.size,
                self.calls.do_step,
                crate::clock::TOLERANCE
            )),
            None => FixedStep::new(step_size, ts),
        }
    }

    /// Commits sample `sample` with the inputs as last set. Always inlined:
    /// it is most of a sample's step.
    #[inline(always)]
    fn commit_sample(&mut self, sample: i64, notes: Option<&mut Vec<String>>) {
        self.on_evaluated_model(
            notes,
            || format!("sample {sample}"),
            |model, vars, values, events| model.step(vars, values, events),
        );
        self.data.outputs_fresh = false;
    }

    /// Advances a continuous-time model by `step_size` with the inputs held.
    fn advance(&mut self, step_size: f64, notes: Option<&mut Vec<String>>) -> Result<(), String> {
        let time = self.data.time;
        self.on_evaluated_model(
            notes,
            || format!("time {time}"),
            |model, vars, values, events| model.advance(vars, values, step_size, events),
        )
    }

    /// One communication step in the decoupled timing: a sampled model
    /// commits a sample at the last point of its span (every point for
    /// h >= Ts), a continuous-time model advances; the outputs for the next
    /// point are then those of the inputs as set at this one. The first step
    /// takes the inputs' start values, whatever a master set before it.
    fn decoupled_step(
        &mut self,
        cadence: Option<Cadence>,
        step_size: f64,
        mut notes: Option<&mut Vec<String>>,
    ) -> Result<(), String> {
        let steps = self.data.steps;
        if steps == 0 && !self.data.outputs_fresh {
            // The outputs at the start, which held outputs keep over the
            // first sample, whether or not a master read them.
            self.evaluate_for_get();
        }
        let plan = self.decoupled.as_ref().expect("the decoupled timing");
        if steps == 0 {
            copy_slots(
                &self.start,
                &mut self.data.values,
                plan.inputs.iter().copied(),
            );
            let given = match cadence {
                Some(Cadence::StepsPerSample(k)) => Some((k, format!("Ts/{k}"))),
                Some(Cadence::SamplesPerStep(k)) => Some((0, format!("{k}·Ts"))),
                None => None,
            };
            if let (Some(least), Some((k, step))) = (plan.steps_per_sample, given)
                && k < least
            {
                return Err(format!(
                    "communicationStepSize = {step_size}: this FMU's decoupled timing needs at \
                     least {least} communication steps per sample (h <= Ts/{least}), so that a \
                     sample's values cross the FMUs between the plant's output and its input \
                     before the sample is committed; this step is {step}"
                ));
            }
        }
        match cadence {
            None => {
                let time = self.data.time;
                self.decoupled_point(
                    true,
                    notes,
                    || format!("time {time}"),
                    |m, v, x, e| m.advance(v, x, step_size, e),
                )
            }
            Some(Cadence::StepsPerSample(k)) => {
                let k = i64::from(k);
                let sample = steps / k;
                let last = (steps + 1) % k == 0;
                self.take_instant_inputs(steps % k == 0);
                self.decoupled_point(
                    last,
                    notes,
                    || format!("sample {sample}"),
                    |m, v, x, e| {
                        m.step(v, x, e);
                        Ok(())
                    },
                )
            }
            Some(Cadence::SamplesPerStep(k)) => {
                let k = i64::from(k);
                for j in 0..k {
                    let sample = steps * k + j;
                    self.decoupled_point(
                        true,
                        notes.as_deref_mut(),
                        || format!("sample {sample}"),
                        |m, v, x, e| {
                            m.step(v, x, e);
                            Ok(())
                        },
                    )?;
                }
                Ok(())
            }
        }
    }

    /// The inputs taken at the sample's instant: kept as set at the first
    /// point of a span, and given back at its later points.
    fn take_instant_inputs(&mut self, first_of_span: bool) {
        let plan = self.decoupled.as_ref().expect("the decoupled timing");
        let slots = plan.at_instant.iter().copied();
        let data = &mut self.data;
        if first_of_span {
            copy_slots(&data.values, &mut data.instant, slots);
        } else {
            copy_slots(&data.instant, &mut data.values, slots);
        }
    }

    /// One point of the decoupled timing: the outputs of the inputs as set
    /// now become the next point's, and when `commit`, `f` commits the
    /// sample (or advances) and the outputs that do not follow the inputs
    /// are computed anew from the new state; held outputs otherwise keep
    /// their value.
    fn decoupled_point(
        &mut self,
        commit: bool,
        notes: Option<&mut Vec<String>>,
        label: impl Fn() -> String,
        f: impl FnOnce(&mut M, &M::Vars, &Values, &mut Events) -> Result<(), String>,
    ) -> Result<(), String> {
        let plan = self.decoupled.as_mut().expect("the decoupled timing");
        let model = self
            .data
            .model
            .as_mut()
            .expect("initialization built the model before stepping");
        let (vars, values) = (&self.layout.vars, &mut self.data.values);
        copy_slots(values, &mut plan.kept, plan.held.iter().copied());
        model.evaluate(vars, values);
        if !commit {
            copy_slots(&plan.kept, values, plan.held.iter().copied());
            self.data.outputs_fresh = true;
            return Ok(());
        }
        labelled(notes, label, |events| f(model, vars, values, events))?;
        if plan.recomputed {
            let delayed = &plan.delayed;
            copy_slots(
                values,
                &mut plan.kept,
                DecoupledOutputs::delayed_slots(delayed),
            );
            model.evaluate(vars, values);
            copy_slots(&plan.kept, values, DecoupledOutputs::delayed_slots(delayed));
        }
        self.data.outputs_fresh = true;
        Ok(())
    }

    /// Runs `f` on the model once its outputs are up to date with the inputs
    /// as last set (a step starts from them), its events labelled `label`.
    #[inline(always)]
    fn on_evaluated_model<R>(
        &mut self,
        notes: Option<&mut Vec<String>>,
        label: impl Fn() -> String,
        f: impl FnOnce(&mut M, &M::Vars, &Values, &mut Events) -> R,
    ) -> R {
        if !self.data.outputs_fresh {
            self.evaluate();
        }
        let model = self
            .data
            .model
            .as_mut()
            .expect("initialization built the model before stepping");
        let (vars, values) = (&self.layout.vars, &self.data.values);
        labelled(notes, label, |events| f(model, vars, values, events))
    }

    /// The time the instance has reached.
    pub fn time(&self) -> f64 {
        self.data.time
    }
}

/// Runs `f` with an event sink into `notes` (none when `None`), then puts
/// `label` in front of each note it added.
#[inline(always)]
fn labelled<R>(
    notes: Option<&mut Vec<String>>,
    label: impl Fn() -> String,
    f: impl FnOnce(&mut Events) -> R,
) -> R {
    let Some(notes) = notes else {
        return f(&mut Events::new(None));
    };
    let first = notes.len();
    let result = f(&mut Events::new(Some(&mut *notes)));
    for note in &mut notes[first..] {
        *note = format!("{}: {note}", label());
    }
    result
}

/// `x` in a message: the shortest digits that read back as `x`, with an
/// exponent beyond 1e-5..1e16, so that no value prints hundreds of digits.
fn spelled(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn values_in_messages_read_back_in_few_digits() {
        for (x, text) in [
            (99.0, "99"),
            (0.5, "0.5"),
            (1e300, "1e300"),
            (-3e-9, "-3e-9"),
        ] {
            assert_eq!(super::spelled(x), text);
            assert_eq!(super::spelled(x).parse::<f64>().unwrap(), x);
        }
    }
}
