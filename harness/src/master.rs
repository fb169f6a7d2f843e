//! The fixed-step co-simulation master: runs an SSP system of FMI 2.0
//! co-simulation FMUs, one communication point per step.
//!
//! At every communication point it moves values between the FMUs in the
//! order of [`schedule`](crate::schedule), records the chosen variables, then
//! steps every FMU. The step size is `--step`, else the common value of the
//! components' step parameter (a name the caller gives, such as `Ts`), else
//! the common `stepSize` of their default experiments. The master knows no
//! model: what it reports beyond the recorded values, it is asked for.

use crate::fmu::{
    CallError, Causality, Dependencies, Fmi2Error, Fmu, Instance, ModelDescription, ScalarVariable,
    VariableType,
};
use crate::schedule::{self, ComponentPorts, Direction, Kind, Mode, Port, PortRef, Role, Source};
use crate::ssp::{ConnectorKind, System, Value};
use crate::table::{InputFile, Table, TableError};
use crate::text::{excerpt, number};
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What `run` is asked to do.
pub struct RunOptions {
    /// Overrides the system's stop time.
    pub stop_time: Option<f64>,
    /// Overrides the step size.
    pub step: Option<f64>,
    /// A CSV file of values for the system's input connectors, by their
    /// names, and for component inputs no connection feeds, by column
    /// `component.variable` (read as each run reaches its rows: [`Signals`]).
    pub input: Option<PathBuf>,
    /// Variables to record as `component.variable` or as the name of a
    /// system connector; `None`: every output of every component, every
    /// input fed from `input` and every output connector of the system.
    pub record: Option<Vec<String>>,
    pub mode: Mode,
    /// Lets the FMUs send their debug categories to the log.
    pub fmu_logging: bool,
    /// Records non-finite values instead of stopping at the first one.
    pub allow_non_finite: bool,
    /// A parameter whose common value over the components that have it is
    /// the step size when `step` is `None`.
    pub step_parameter: Option<String>,
    /// Integer outputs read at the end of the run from every component
    /// that has all of them ([`RunReport::counts`]).
    pub counters: Vec<String>,
    /// The most samples a run may have: communication points, or, where a
    /// component's `step_parameter` (its own sample period) is shorter than
    /// the step, the samples each point runs of it.
    pub max_samples: usize,
}

/// The default [`RunOptions::max_samples`]: ten million, hours of a
/// kilohertz loop; a stop time or step from a file cannot ask for more.
pub const DEFAULT_MAX_SAMPLES: usize = 10_000_000;

/// The most values [`record`] may keep in memory (samples times columns,
/// the times included): 2 GiB of them. A streamed run has no such limit.
pub const MAX_RECORDED_VALUES: usize = 1 << 28;

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            stop_time: None,
            step: None,
            input: None,
            record: None,
            mode: Mode::DependencyOrder,
            fmu_logging: false,
            allow_non_finite: false,
            step_parameter: None,
            counters: Vec::new(),
            max_samples: DEFAULT_MAX_SAMPLES,
        }
    }
}

/// The values of [`RunOptions::counters`] of one component at the end of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Counts {
    pub component: String,
    /// In the order of [`RunOptions::counters`].
    pub values: Vec<i64>,
}

/// What a finished run did.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The samples recorded.
    pub samples: usize,
    /// The times of the first and the last sample.
    pub first_time: f64,
    pub last_time: f64,
    pub step: f64,
    /// Opening the FMUs, instantiating and initializing them, and the run.
    pub wall_time: Duration,
    /// The run alone: from the first communication point to the last.
    pub loop_time: Duration,
    /// The part of `loop_time` spent inside FMI calls, estimated as the
    /// share of it in the samples that [`TIMING_STRIDE`] picks.
    pub fmu_time: Duration,
    pub counts: Vec<Counts>,
}

/// Why a run stopped.
#[derive(Clone, Debug)]
pub struct RunError {
    pub message: String,
    /// How many samples went to the recorder before the fault; `None` when
    /// the run stopped before its first sample.
    pub recorded: Option<usize>,
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for RunError {}

fn fail<T>(message: impl Into<String>) -> Result<T, RunError> {
    Err(RunError {
        message: message.into(),
        recorded: None,
    })
}

fn kind_of(ty: &VariableType) -> Option<Kind> {
    match ty {
        VariableType::Real { .. } => Some(Kind::Real),
        VariableType::Integer { .. } | VariableType::Enumeration { .. } => Some(Kind::Integer),
        VariableType::Boolean { .. } => Some(Kind::Boolean),
        VariableType::String { .. } => None,
    }
}

/// The start value of a variable as the signal store holds it.
fn start_value(ty: &VariableType) -> f64 {
    match ty {
        VariableType::Real { start } => start.unwrap_or(0.0),
        VariableType::Integer { start } | VariableType::Enumeration { start, .. } => {
            f64::from(start.unwrap_or(0))
        }
        VariableType::Boolean { start } => f64::from(u8::from(start.unwrap_or(false))),
        VariableType::String { .. } => 0.0,
    }
}

/// The connectable and readable variables of one model, with the
/// dependencies `<ModelStructure><Outputs>` declares.
fn ports(name: &str, description: &ModelDescription) -> ComponentPorts {
    // Ports are the non-String variables; remember where each one sits.
    let mut port_of_variable: HashMap<usize, usize> = HashMap::new();
    let mut ports = Vec::new();
    for (i, v) in description.variables.iter().enumerate() {
        if let Some(kind) = kind_of(&v.ty) {
            port_of_variable.insert(i, ports.len());
            ports.push(Port {
                name: v.name.clone(),
                value_reference: v.value_reference,
                kind,
                role: match v.causality {
                    Causality::Input => Role::Input,
                    // Outputs not listed in ModelStructure may depend on anything.
                    Causality::Output => Role::Output { depends_on: None },
                    _ => Role::Other,
                },
            });
        }
    }
    for unknown in &description.outputs {
        let Some(&p) = unknown
            .index
            .checked_sub(1)
            .and_then(|i| port_of_variable.get(&i))
        else {
            continue;
        };
        let depends_on = match &unknown.dependencies {
            Dependencies::All => None,
            Dependencies::Only(list) => Some(
                list.iter()
                    .filter_map(|&d| d.checked_sub(1).and_then(|i| port_of_variable.get(&i)))
                    .copied()
                    .filter(|&q| ports[q].role == Role::Input)
                    .collect(),
            ),
        };
        if let Role::Output { .. } = ports[p].role {
            ports[p].role = Role::Output { depends_on };
        }
    }
    ComponentPorts {
        name: name.to_string(),
        ports,
    }
}

/// A system ready to run: its FMUs opened and its variables resolved.
struct Resolved {
    system: System,
    fmus: Vec<Arc<Fmu>>,
    components: Vec<ComponentPorts>,
    /// The port of each (component, variable name).
    index: HashMap<(usize, String), usize>,
    /// The index of each component name.
    by_name: HashMap<String, usize>,
    /// The lengths of the component names, longest first.
    name_lengths: Vec<usize>,
}

impl Resolved {
    fn open(system: &System) -> Result<Self, RunError> {
        let mut by_source: HashMap<PathBuf, Arc<Fmu>> = HashMap::new();
        let mut fmus = Vec::new();
        let mut components = Vec::new();
        for c in &system.components {
            let fmu = match by_source.get(&c.source) {
                Some(f) => Arc::clone(f),
                None => {
                    let opened = Fmu::open(&c.source).map_err(|e| RunError {
                        message: format!(
                            "{}:{}: component '{}': {e}",
                            system.source.display(),
                            c.line,
                            c.name
                        ),
                        recorded: None,
                    })?;
                    let f = Arc::new(opened);
                    by_source.insert(c.source.clone(), Arc::clone(&f));
                    f
                }
            };
            components.push(ports(&c.name, fmu.description()));
            fmus.push(fmu);
        }
        let mut index = HashMap::new();
        for (ci, c) in components.iter().enumerate() {
            for (pi, p) in c.ports.iter().enumerate() {
                index.insert((ci, p.name.clone()), pi);
            }
        }
        let by_name: HashMap<String, usize> = system
            .components
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.clone(), i))
            .collect();
        let mut name_lengths: Vec<usize> = by_name.keys().map(|n| n.len()).collect();
        name_lengths.sort_unstable_by(|a, b| b.cmp(a));
        name_lengths.dedup();
        Ok(Resolved {
            system: system.clone(),
            fmus,
            components,
            index,
            by_name,
            name_lengths,
        })
    }

    fn component(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// `component.variable` (the component name may itself contain dots:
    /// the longest matching component name wins).
    fn port_by_full_name(&self, full: &str) -> Option<PortRef> {
        self.name_lengths.iter().find_map(|&n| {
            let (component, variable) = (full.get(..n)?, full.get(n..)?.strip_prefix('.')?);
            let ci = self.component(component)?;
            let &p = self.index.get(&(ci, variable.to_string()))?;
            Some((ci, p))
        })
    }

    fn port(&self, component: usize, variable: &str, line: usize) -> Result<PortRef, RunError> {
        match self.index.get(&(component, variable.to_string())) {
            Some(&p) => Ok((component, p)),
            None => fail(format!(
                "{}:{line}: connection: component '{}' ({}) has no Real, Integer or Boolean \
                 variable '{}'",
                self.system.source.display(),
                self.system.components[component].name,
                self.fmus[component].description().model_name,
                excerpt(variable)
            )),
        }
    }

    fn full_name(&self, (c, p): PortRef) -> String {
        format!(
            "{}.{}",
            self.components[c].name, self.components[c].ports[p].name
        )
    }
}

/// The system's own connectors, resolved: each input with the component
/// inputs it feeds, each output with the component output that feeds it.
struct Boundary<'s> {
    inputs: Vec<(&'s str, Vec<PortRef>)>,
    outputs: Vec<(&'s str, PortRef)>,
}

impl<'s> Boundary<'s> {
    fn resolve(r: &'s Resolved) -> Result<Boundary<'s>, RunError> {
        let system = &r.system;
        let mut boundary = Boundary {
            inputs: Vec::new(),
            outputs: Vec::new(),
        };
        for connector in &system.connectors {
            let name = connector.name.as_str();
            let mut ports = Vec::new();
            for b in system
                .boundary
                .iter()
                .filter(|b| b.system_connector == name)
            {
                let Some(c) = r.component(&b.element) else {
                    return fail(format!(
                        "{}:{}: connection names an unknown component",
                        system.source.display(),
                        b.line
                    ));
                };
                let port = r.port(c, &b.connector, b.line)?;
                let role = &r.components[port.0].ports[port.1].role;
                let (wanted, fits) = match connector.kind {
                    ConnectorKind::Input => ("an input", *role == Role::Input),
                    _ => ("an output", matches!(role, Role::Output { .. })),
                };
                if !fits {
                    return fail(format!(
                        "{}:{}: the system's {} '{}' is connected to {}, which is not {wanted} \
                         of its component",
                        system.source.display(),
                        b.line,
                        connector.kind.as_str(),
                        excerpt(name),
                        r.full_name(port)
                    ));
                }
                ports.push(port);
            }
            match (connector.kind, &ports[..]) {
                (ConnectorKind::Input, _) => boundary.inputs.push((name, ports)),
                (_, [port]) => boundary.outputs.push((name, *port)),
                _ => {
                    return fail(format!(
                        "{}:{}: the system's output '{}' is fed by no connection, so it has no \
                         value to record",
                        system.source.display(),
                        connector.line,
                        excerpt(name)
                    ));
                }
            }
        }
        Ok(boundary)
    }

    /// The port whose value a system connector carries: an output's
    /// source, or the first component input an input feeds.
    fn port(&self, name: &str) -> Option<PortRef> {
        let output = self
            .outputs
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, p)| *p);
        output.or_else(|| {
            self.inputs
                .iter()
                .find(|(n, _)| *n == name)
                .and_then(|(_, targets)| targets.first().copied())
        })
    }
}

/// The step size: `--step`, else the components' common step parameter
/// divided by the most steps per period any of them asks for (a component
/// whose default experiment's stepSize is `P/k` of its parameter's start
/// value `P` asks for `k`), else their common default-experiment step;
/// finite and positive whichever gives it.
fn step_size(
    r: &Resolved,
    step: Option<f64>,
    step_parameter: Option<&str>,
) -> Result<f64, RunError> {
    if let Some(h) = step {
        if h.is_finite() && h > 0.0 {
            return Ok(h);
        }
        return fail(format!(
            "--step {}: the step size must be finite and > 0",
            number(h)
        ));
    }
    let common = |values: Vec<(String, f64)>, what: &str| -> Result<Option<f64>, RunError> {
        let Some((_, first)) = values.first().cloned() else {
            return Ok(None);
        };
        if let Some((name, other)) = values
            .iter()
            .find(|(_, v)| (v - first).abs() > 1e-12 * first.abs())
        {
            let listed: Vec<String> = values
                .iter()
                .map(|(n, v)| format!("{n} = {}", number(*v)))
                .collect();
            return fail(format!(
                "the components disagree on the {what} ({} for {name}): {}; give --step",
                number(*other),
                listed.join(", ")
            ));
        }
        Ok(Some(first))
    };
    if let Some(name) = step_parameter {
        let mut bound_values = Vec::new();
        let mut steps_per_period = 1.0f64;
        for (ci, c) in r.system.components.iter().enumerate() {
            let description = r.fmus[ci].description();
            let Some(v) = description.variable(name) else {
                continue;
            };
            if let Some(h) = description.default_experiment.step_size {
                let k = (start_value(&v.ty) / h).round();
                if k > 1.0 && k <= 1e6 && (k * h - start_value(&v.ty)).abs() <= 1e-9 * h * k {
                    steps_per_period = steps_per_period.max(k);
                }
            }
            bound_values.push((format!("{}.{name}", c.name), bound_value(c, v)));
        }
        if let Some(h) = common(bound_values, &format!("step parameter {name}"))? {
            let source = if steps_per_period > 1.0 {
                format!("the components' step parameter {name} over {steps_per_period} steps")
            } else {
                format!("the components' step parameter {name}")
            };
            return positive_step(h / steps_per_period, &source);
        }
    }
    let defaults: Vec<(String, f64)> = r
        .system
        .components
        .iter()
        .enumerate()
        .filter_map(|(ci, c)| {
            r.fmus[ci]
                .description()
                .default_experiment
                .step_size
                .map(|h| (c.name.clone(), h))
        })
        .collect();
    match common(defaults, "default step size")? {
        Some(h) => positive_step(
            h,
            "the components' default experiment stepSize in their model descriptions",
        ),
        None => {
            let parameter =
                step_parameter.map_or(String::new(), |n| format!("a {n} parameter or "));
            fail(format!(
                "no step size: no component has {parameter}a default step; give --step"
            ))
        }
    }
}

/// The value of the numeric parameter `v` of component `c`: its last
/// binding, else its start value.
fn bound_value(c: &crate::ssp::Component, v: &ScalarVariable) -> f64 {
    let bound = c.parameters.iter().rev().find(|p| p.name == v.name);
    match bound.map(|p| &p.value) {
        Some(Value::Real(x)) => *x,
        Some(Value::Integer(x)) => f64::from(*x),
        _ => start_value(&v.ty),
    }
}

/// `h` if it can be a step size: finite and positive.
fn positive_step(h: f64, source: &str) -> Result<f64, RunError> {
    if h.is_finite() && h > 0.0 {
        Ok(h)
    } else {
        fail(format!(
            "the step size {h} from {source} is not finite and > 0; give --step"
        ))
    }
}

/// The number of communication points from `start` to `stop` with step
/// `h`, one at each multiple of `h` up to `stop` (and a billionth of a step
/// beyond, for rounding), if it is at most `max`.
fn sample_count(start: f64, stop: f64, h: f64, max: usize) -> Result<usize, String> {
    let points = ((stop - start) / h + 1e-9).floor() + 1.0;
    // A NaN or infinite count fails the comparison as well as a large one.
    if points.is_finite() && points <= max as f64 {
        Ok(points as usize)
    } else {
        Err(format!(
            "from {} to {} in steps of {} makes {} communication points, \
             more than the {max} a run may have (--max-samples)",
            number(start),
            number(stop),
            number(h),
            number(points)
        ))
    }
}

/// Per-op buffers, allocated once.
struct Buffers {
    /// The op's slots when they are one range (Real ops then use the store).
    range: Option<std::ops::Range<usize>>,
    real: Vec<f64>,
    integer: Vec<i32>,
    boolean: Vec<bool>,
}

impl Buffers {
    fn for_ops(schedule: &schedule::Schedule) -> Vec<Buffers> {
        schedule
            .ops
            .iter()
            .map(|op| {
                let n = op.slots.len();
                let range = op.slot_range();
                let gathered_real = op.kind == Kind::Real && range.is_none();
                Buffers {
                    range,
                    real: vec![0.0; if gathered_real { n } else { 0 }],
                    integer: vec![0; if op.kind == Kind::Integer { n } else { 0 }],
                    boolean: vec![false; if op.kind == Kind::Boolean { n } else { 0 }],
                }
            })
            .collect()
    }
}

/// One sample in this many has its FMI calls timed: reading the clock
/// around every call would cost a few per cent of a sample.
pub const TIMING_STRIDE: usize = 16;

/// Runs the schedule's calls and the steps, and keeps the time spent in FMUs.
struct Engine<'i> {
    instances: &'i mut [Instance],
    buffers: Vec<Buffers>,
    /// Whether the calls of the current sample are timed.
    timed: bool,
    /// The time inside FMI calls of the timed samples.
    fmu_time: Duration,
}

impl Engine<'_> {
    fn clock(&self) -> Option<Instant> {
        self.timed.then(Instant::now)
    }

    fn account(&mut self, started: Option<Instant>) {
        if let Some(started) = started {
            self.fmu_time += started.elapsed();
        }
    }

    fn exchange(&mut self, s: &schedule::Schedule, store: &mut [f64]) -> Result<(), CallError> {
        let started = self.clock();
        for (op, b) in s.ops.iter().zip(self.buffers.iter_mut()) {
            let fmu = &mut self.instances[op.component];
            let vrs = &op.value_references;
            match (op.direction, op.kind, b.range.clone()) {
                (Direction::Get, Kind::Real, Some(range)) => {
                    fmu.get_real(vrs, &mut store[range])?;
                }
                (Direction::Set, Kind::Real, Some(range)) => {
                    fmu.set_real(vrs, &store[range])?;
                }
                (Direction::Get, Kind::Real, None) => {
                    fmu.get_real(vrs, &mut b.real)?;
                    for (slot, v) in op.slots.iter().zip(&b.real) {
                        store[*slot] = *v;
                    }
                }
                (Direction::Get, Kind::Integer, _) => {
                    fmu.get_integer(vrs, &mut b.integer)?;
                    for (slot, v) in op.slots.iter().zip(&b.integer) {
                        store[*slot] = f64::from(*v);
                    }
                }
                (Direction::Get, Kind::Boolean, _) => {
                    fmu.get_boolean(vrs, &mut b.boolean)?;
                    for (slot, v) in op.slots.iter().zip(&b.boolean) {
                        store[*slot] = f64::from(u8::from(*v));
                    }
                }
                (Direction::Set, Kind::Real, None) => {
                    for (v, slot) in b.real.iter_mut().zip(&op.slots) {
                        *v = store[*slot];
                    }
                    fmu.set_real(vrs, &b.real)?;
                }
                (Direction::Set, Kind::Integer, _) => {
                    for (v, slot) in b.integer.iter_mut().zip(&op.slots) {
                        *v = store[*slot] as i32;
                    }
                    fmu.set_integer(vrs, &b.integer)?;
                }
                (Direction::Set, Kind::Boolean, _) => {
                    for (v, slot) in b.boolean.iter_mut().zip(&op.slots) {
                        *v = store[*slot] != 0.0;
                    }
                    fmu.set_boolean(vrs, &b.boolean)?;
                }
            }
        }
        self.account(started);
        Ok(())
    }

    fn step(&mut self, time: f64, h: f64) -> Result<(), CallError> {
        let started = self.clock();
        for fmu in self.instances.iter_mut() {
            fmu.do_step(time, h)?;
        }
        self.account(started);
        Ok(())
    }
}

/// The instances of a system's components, kept from one run of a
/// [`Plan`] to the next: a later run resets them (fmi2Reset) instead of
/// instantiating again, and instantiates afresh from the first one that
/// cannot be reset. Dropping them frees them.
#[derive(Default)]
pub struct Instances {
    /// Those of the first `live.len()` components, in component order.
    live: Vec<Instance>,
    /// How many of them (the first) left Initialization Mode in this run:
    /// FMI 2.0 allows fmi2Terminate only after it.
    initialized: usize,
}

impl Instances {
    /// None yet: the first run instantiates them.
    pub fn new() -> Self {
        Instances::default()
    }

    /// Ends a run: fmi2Terminate for each instance that was initialized in
    /// it (errors ignored: the run is over). One that failed in
    /// Initialization Mode gets none; the next run resets it, or dropping
    /// it frees it, both of which FMI 2.0 allows there.
    fn terminate(&mut self) {
        for fmu in &mut self.live[..self.initialized] {
            let _ = fmu.terminate();
        }
        self.initialized = 0;
    }
}

/// Sets the parameter bindings of component `ci` (initialization mode).
fn bind_parameters(r: &Resolved, ci: usize, fmu: &mut Instance) -> Result<(), RunError> {
    let c = &r.system.components[ci];
    let description = r.fmus[ci].description();
    for p in &c.parameters {
        let at = || {
            format!(
                "{}:{}: parameter '{}' of component '{}'",
                r.system.source.display(),
                p.line,
                excerpt(&p.name),
                c.name
            )
        };
        let Some(v) = description.variable(&p.name) else {
            return fail(format!(
                "{}: {} has no such variable",
                at(),
                description.model_name
            ));
        };
        if matches!(
            v.causality,
            Causality::Output | Causality::Local | Causality::Independent
        ) {
            return fail(format!(
                "{}: it is {}, which cannot be set",
                at(),
                v.causality.xml_name()
            ));
        }
        let vr = [v.value_reference];
        let result = match (&v.ty, &p.value) {
            (VariableType::Real { .. }, Value::Real(x)) => fmu.set_real(&vr, &[*x]),
            (VariableType::Real { .. }, Value::Integer(x)) => fmu.set_real(&vr, &[f64::from(*x)]),
            (
                VariableType::Integer { .. } | VariableType::Enumeration { .. },
                Value::Integer(x),
            ) => fmu.set_integer(&vr, &[*x]),
            (VariableType::Boolean { .. }, Value::Boolean(x)) => fmu.set_boolean(&vr, &[*x]),
            (VariableType::String { .. }, Value::String(x)) => fmu.set_string(&vr, &[x.as_str()]),
            (ty, value) => {
                return fail(format!(
                    "{}: a {} value for a variable of type {}",
                    at(),
                    value_type(value),
                    ty.name()
                ));
            }
        };
        result.map_err(|e| RunError {
            message: format!("{}: {e}", at()),
            recorded: None,
        })?;
    }
    Ok(())
}

fn value_type(v: &Value) -> &'static str {
    match v {
        Value::Real(_) => "Real",
        Value::Integer(_) => "Integer",
        Value::Boolean(_) => "Boolean",
        Value::String(_) => "String",
    }
}

/// A parameter value set after the system's bindings, for one run (`run
/// --set`, a sweep's trial): its type is the variable's.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub component: usize,
    value_reference: u32,
    pub value: Value,
    /// `component.parameter`, for messages.
    pub name: String,
}

impl Override {
    fn set(&self, fmu: &mut Instance) -> Result<(), CallError> {
        let vr = [self.value_reference];
        match &self.value {
            Value::Real(x) => fmu.set_real(&vr, &[*x]),
            Value::Integer(x) => fmu.set_integer(&vr, &[*x]),
            Value::Boolean(x) => fmu.set_boolean(&vr, &[*x]),
            Value::String(x) => fmu.set_string(&vr, &[x.as_str()]),
        }
        .map(|_| ())
    }
}

/// Receives the recorded values of each sample as the run produces them.
pub trait Recorder {
    /// The values of [`Plan::columns`] at `time`; an error stops the run
    /// with its message.
    fn record(&mut self, time: f64, values: &[f64]) -> Result<(), String>;
}

/// A system ready to run, as many times as asked: its FMUs opened, its
/// variables resolved, its schedule, step and samples fixed. It is `Sync`:
/// threads may run it at once, each with its own [`Instances`].
pub struct Plan {
    r: Resolved,
    /// The input file, whose header was checked when planning.
    input: Option<InputFile>,
    /// Per external signal: its column in the input file and its input.
    external_columns: Vec<(usize, PortRef)>,
    recorded: Vec<PortRef>,
    columns: Vec<String>,
    record_slots: Vec<usize>,
    schedule: schedule::Schedule,
    step: f64,
    start: f64,
    stop: f64,
    /// The index of the last sample: samples 0..=last.
    last: usize,
    fmu_logging: bool,
    allow_non_finite: bool,
    counters: Vec<String>,
    /// The components' own sample period, and the most samples of it a run
    /// may have ([`RunOptions::max_samples`]).
    step_parameter: Option<String>,
    max_samples: usize,
}

/// The integer outputs a component's counters are read from.
fn counter_references(description: &ModelDescription, names: &[String]) -> Option<Vec<u32>> {
    names
        .iter()
        .map(|n| {
            description
                .variable(n)
                .filter(|v| {
                    v.causality == Causality::Output && kind_of(&v.ty) == Some(Kind::Integer)
                })
                .map(|v| v.value_reference)
        })
        .collect()
}

impl Plan {
    /// Opens the FMUs of `system` and prepares runs as `options` say.
    pub fn new(system: &System, options: RunOptions) -> Result<Plan, RunError> {
        // The input's header is checked before the FMUs are opened; each run
        // reads its rows again from the start (a pipe's, from a copy).
        let table_error = |e: TableError| RunError {
            message: e.to_string(),
            recorded: None,
        };
        let input = options
            .input
            .as_deref()
            .map(InputFile::open)
            .transpose()
            .map_err(table_error)?;
        let signals = input
            .as_ref()
            .map(InputFile::signals)
            .transpose()
            .map_err(table_error)?;
        let r = Resolved::open(system)?;
        let system = &r.system;

        // Inputs fed by connections, then by the input file.
        let mut inputs: Vec<(PortRef, Source)> = Vec::new();
        for c in &system.connections {
            let (Some(from_c), Some(to_c)) =
                (r.component(&c.start_element), r.component(&c.end_element))
            else {
                return fail(format!(
                    "{}:{}: connection names an unknown component",
                    system.source.display(),
                    c.line
                ));
            };
            let from = r.port(from_c, &c.start_connector, c.line)?;
            let to = r.port(to_c, &c.end_connector, c.line)?;
            inputs.push((to, Source::Port(from)));
        }
        let boundary = Boundary::resolve(&r)?;
        let mut external_columns: Vec<(usize, PortRef)> = Vec::new();
        if let Some(signals) = &signals {
            let mut connected: HashSet<PortRef> = inputs.iter().map(|(t, _)| *t).collect();
            connected.extend(boundary.inputs.iter().flat_map(|(_, targets)| targets));
            let path = signals.file();
            for (column, name) in signals.columns().iter().enumerate() {
                let name = excerpt(name);
                if let Some((_, targets)) = boundary.inputs.iter().find(|(n, _)| *n == name) {
                    for &port in targets {
                        inputs.push((port, Source::External(external_columns.len())));
                        external_columns.push((column, port));
                    }
                    continue;
                }
                if boundary.outputs.iter().any(|(n, _)| *n == name) {
                    return fail(format!(
                        "{}: column '{name}' is an output connector of the system, not an input",
                        path.display()
                    ));
                }
                let Some(port) = r.port_by_full_name(&name) else {
                    return fail(format!(
                        "{}: column '{name}' names no variable of the system",
                        path.display()
                    ));
                };
                if connected.contains(&port) {
                    return fail(format!(
                        "{}: column '{name}': the input is already fed by a connection",
                        path.display()
                    ));
                }
                if r.components[port.0].ports[port.1].role != Role::Input {
                    return fail(format!(
                        "{}: column '{name}' is not an input",
                        path.display()
                    ));
                }
                inputs.push((port, Source::External(external_columns.len())));
                external_columns.push((column, port));
            }
        }

        // What to record, and the column names.
        let (recorded, columns): (Vec<PortRef>, Vec<String>) = match &options.record {
            Some(names) => {
                let mut refs = Vec::new();
                for name in names {
                    match boundary.port(name).or_else(|| r.port_by_full_name(name)) {
                        Some(p) => refs.push((p, name.clone())),
                        None => {
                            return fail(format!(
                                "--record: '{name}' names no Real, Integer or Boolean variable of the system"
                            ));
                        }
                    }
                }
                refs.into_iter().unzip()
            }
            None => {
                let mut refs: Vec<PortRef> = Vec::new();
                for (ci, c) in r.components.iter().enumerate() {
                    for (pi, p) in c.ports.iter().enumerate() {
                        if matches!(p.role, Role::Output { .. }) {
                            refs.push((ci, pi));
                        }
                    }
                }
                refs.extend(external_columns.iter().map(|(_, p)| *p));
                let named = refs.iter().map(|p| (*p, r.full_name(*p)));
                let outputs = boundary.outputs.iter().map(|(n, p)| (*p, n.to_string()));
                named.chain(outputs).unzip()
            }
        };
        let mut seen = HashSet::new();
        if let Some(twice) = columns.iter().find(|c| !seen.insert(c.as_str())) {
            return fail(format!(
                "{}: '{}' would be recorded twice: a system connector has the name of a \
                 component's variable, or --record names it twice",
                system.source.display(),
                excerpt(twice)
            ));
        }

        let schedule =
            schedule::build(&r.components, &inputs, &recorded, options.mode).map_err(|e| {
                RunError {
                    message: format!("{}: {e}", system.source.display()),
                    recorded: None,
                }
            })?;

        let h = step_size(&r, options.step, options.step_parameter.as_deref())?;
        let start = system.start_time.unwrap_or(0.0);
        let Some(stop) = options.stop_time.or(system.stop_time) else {
            return fail(format!(
                "{}: no stop time: the system has no ssd:DefaultExperiment stopTime; give --stop-time",
                system.source.display()
            ));
        };
        if !stop.is_finite() {
            return fail(format!(
                "stop time {stop}: the stop time must be a finite number"
            ));
        }
        if stop < start {
            return fail(format!(
                "stop time {} is before the start time {}",
                number(stop),
                number(start)
            ));
        }
        let samples =
            sample_count(start, stop, h, options.max_samples).map_err(|message| RunError {
                message: format!("{}: {message}", system.source.display()),
                recorded: None,
            })?;
        let last = samples - 1;
        let record_slots = recorded.iter().map(|p| schedule.slot_of_port[p]).collect();
        Ok(Plan {
            input,
            external_columns,
            recorded,
            columns,
            record_slots,
            schedule,
            step: h,
            start,
            stop,
            last,
            fmu_logging: options.fmu_logging,
            allow_non_finite: options.allow_non_finite,
            counters: options.counters,
            step_parameter: options.step_parameter,
            max_samples: options.max_samples,
            r,
        })
        .and_then(|plan| plan.check_work(&[]).map(|()| plan))
    }

    /// Checks that no component runs more than `max_samples` samples of its
    /// own period (the step parameter as bound, then as `overrides` set it)
    /// in a run: a communication step h over a period Ts runs h / Ts of them
    /// at each point.
    fn check_work(&self, overrides: &[Override]) -> Result<(), RunError> {
        let Some(name) = &self.step_parameter else {
            return Ok(());
        };
        let points = (self.last + 1) as f64;
        for (ci, c) in self.r.system.components.iter().enumerate() {
            let Some(v) = self.r.fmus[ci].description().variable(name) else {
                continue;
            };
            let overridden = overrides
                .iter()
                .rev()
                .find(|o| o.component == ci && o.value_reference == v.value_reference);
            let period = match overridden.map(|o| &o.value) {
                Some(Value::Real(x)) => *x,
                Some(Value::Integer(x)) => f64::from(*x),
                _ => bound_value(c, v),
            };
            if !(period.is_finite() && period > 0.0) {
                continue; // the FMU refuses such a period itself
            }
            let per_point = (self.step / period).max(1.0);
            let samples = points * per_point;
            if samples > self.max_samples as f64 {
                return fail(format!(
                    "{}.{name} = {}: steps of {} run {} of its samples at each of the {} \
                     communication points, {} in all, more than the {} a run may have \
                     (--max-samples)",
                    c.name,
                    number(period),
                    number(self.step),
                    number(per_point.round()),
                    self.last + 1,
                    number(samples.round()),
                    self.max_samples
                ));
            }
        }
        Ok(())
    }

    /// The system it runs.
    pub fn system(&self) -> &System {
        &self.r.system
    }

    /// The model description of component `ci`.
    pub fn description(&self, ci: usize) -> &ModelDescription {
        self.r.fmus[ci].description()
    }

    /// The index of the component called `name`.
    pub fn component(&self, name: &str) -> Option<usize> {
        self.r.component(name)
    }

    /// The recorded variables, `component.variable`, in the order
    /// [`Recorder::record`] receives them.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The step size.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The number of samples of a run: start to stop time inclusive.
    pub fn samples(&self) -> usize {
        self.last + 1
    }

    /// Whether the same parameter values give the same results whatever
    /// other threads run meanwhile: false when a component's FMU allows
    /// only one instance per process.
    pub fn runs_in_parallel(&self) -> bool {
        self.r.fmus.iter().all(|f| {
            !f.description()
                .co_simulation
                .can_be_instantiated_only_once_per_process
        })
    }

    /// Columns worth plotting by default: outputs that depend on no input
    /// (a plant's outputs) and inputs fed from the input file.
    pub fn default_plot(&self) -> Vec<String> {
        let r = &self.r;
        self.recorded
            .iter()
            .filter(|p| {
                let port = &r.components[p.0].ports[p.1];
                port.kind == Kind::Real
                    && (port.role == Role::Input
                        || port.role
                            == (Role::Output {
                                depends_on: Some(vec![]),
                            }))
            })
            .map(|p| r.full_name(*p))
            .collect()
    }

    /// `component.parameter`: the component (the longest name that fits,
    /// as names may hold dots) and the parameter's name.
    pub fn parameter<'a>(&self, full: &'a str) -> Result<(usize, &'a str), String> {
        match crate::ssp::component_variable(&self.r.system.components, full) {
            Some((ci, name)) => Ok((ci, name)),
            None => {
                let names: Vec<&str> = self
                    .r
                    .system
                    .components
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect();
                Err(format!(
                    "'{full}' names no component of the system (expected COMPONENT.PARAMETER; \
                     the components: {})",
                    names.join(", ")
                ))
            }
        }
    }

    /// `value` for parameter `name` of component `ci`, checked to be a
    /// parameter that takes a value of its type within its declared range.
    pub fn override_value(&self, ci: usize, name: &str, value: Value) -> Result<Override, String> {
        let v = self.parameter_variable(ci, name)?;
        let component = &self.r.system.components[ci].name;
        let value = match (&v.ty, value) {
            (VariableType::Real { .. }, Value::Integer(x)) => Value::Real(f64::from(x)),
            (VariableType::Real { .. }, x @ Value::Real(_))
            | (
                VariableType::Integer { .. } | VariableType::Enumeration { .. },
                x @ Value::Integer(_),
            )
            | (VariableType::Boolean { .. }, x @ Value::Boolean(_))
            | (VariableType::String { .. }, x @ Value::String(_)) => x,
            (ty, x) => {
                return Err(format!(
                    "{component}.{name} is {}, not {}",
                    ty.name(),
                    value_type(&x)
                ));
            }
        };
        let number = match &value {
            Value::Real(x) => Some(*x),
            Value::Integer(x) => Some(f64::from(*x)),
            _ => None,
        };
        if let Some(x) = number
            && !v.range.contains(x)
        {
            return Err(format!(
                "{component}.{name} = {} is outside its range {} ({})",
                crate::text::number(x),
                v.range,
                self.description(ci).model_name
            ));
        }
        Ok(Override {
            component: ci,
            value_reference: v.value_reference,
            value,
            name: format!("{component}.{name}"),
        })
    }

    /// `COMPONENT.PARAMETER` set to `text`, read as the parameter's type.
    pub fn parse_override(&self, full: &str, text: &str) -> Result<Override, String> {
        let (ci, name) = self.parameter(full)?;
        let v = self.parameter_variable(ci, name)?;
        let text = text.trim();
        let wrong = |what: &str| format!("{full} = '{text}': not {what}");
        let value = match v.ty {
            VariableType::Real { .. } => match text.parse::<f64>() {
                Ok(x) if x.is_finite() => Value::Real(x),
                _ => return Err(wrong("a finite real number")),
            },
            VariableType::Integer { .. } | VariableType::Enumeration { .. } => {
                Value::Integer(text.parse::<i32>().map_err(|_| wrong("a 32-bit integer"))?)
            }
            VariableType::Boolean { .. } => Value::Boolean(match text {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(wrong("a Boolean (true, false, 1 or 0)")),
            }),
            VariableType::String { .. } => Value::String(text.to_string()),
        };
        self.override_value(ci, name, value)
    }

    /// Parameter `name` of component `ci`.
    fn parameter_variable(&self, ci: usize, name: &str) -> Result<&ScalarVariable, String> {
        let description = self.description(ci);
        let component = &self.r.system.components[ci].name;
        let Some(v) = description.variable(name) else {
            let parameters: Vec<&str> = description
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Parameter)
                .map(|v| v.name.as_str())
                .collect();
            return Err(format!(
                "component '{component}' ({}) has no parameter '{name}' (its parameters: {})",
                description.model_name,
                parameters.join(", ")
            ));
        };
        if v.causality != Causality::Parameter {
            return Err(format!(
                "{component}.{name} is {}, not a parameter",
                v.causality.xml_name()
            ));
        }
        Ok(v)
    }

    /// Brings every instance to the first sample: reset or instantiated,
    /// set up, the bindings and `overrides` set, initialized.
    fn initialize(
        &self,
        instances: &mut Instances,
        overrides: &[Override],
    ) -> Result<(), RunError> {
        let r = &self.r;
        let call = |e: CallError| RunError {
            message: e.to_string(),
            recorded: None,
        };
        instances.initialized = 0;
        for (ci, c) in r.system.components.iter().enumerate() {
            if ci < instances.live.len() && instances.live[ci].reset().is_err() {
                instances.live.truncate(ci);
            }
            if ci == instances.live.len() {
                let fmu = r.fmus[ci]
                    .instantiate(&c.name, self.fmu_logging)
                    .map_err(call)?;
                instances.live.push(fmu);
            }
            let fmu = &mut instances.live[ci];
            fmu.setup_experiment(self.start, Some(self.stop))
                .map_err(call)?;
            fmu.enter_initialization_mode().map_err(call)?;
            bind_parameters(r, ci, fmu)?;
            for o in overrides.iter().filter(|o| o.component == ci) {
                o.set(fmu).map_err(|e| RunError {
                    message: format!("{}: {e}", o.name),
                    recorded: None,
                })?;
            }
            fmu.exit_initialization_mode().map_err(call)?;
            instances.initialized = ci + 1;
        }
        Ok(())
    }

    /// One run with `overrides` on top of the system's bindings, each
    /// sample's recorded values handed to `recorder`; `progress` is called
    /// after each communication point with (done, total). The instances are
    /// terminated at the end, ready for the next run.
    pub fn run(
        &self,
        instances: &mut Instances,
        overrides: &[Override],
        recorder: &mut dyn Recorder,
        progress: Option<&dyn Fn(usize, usize)>,
    ) -> Result<RunReport, RunError> {
        let wall = Instant::now();
        self.check_work(overrides)?;
        let initialized = self.initialize(instances, overrides);
        let result = initialized.and_then(|()| self.step_through(instances, recorder, progress));
        instances.terminate();
        result.map(|mut report| {
            report.wall_time = wall.elapsed();
            report
        })
    }

    /// The loop over the samples, from initialized instances.
    fn step_through(
        &self,
        instances: &mut Instances,
        recorder: &mut dyn Recorder,
        progress: Option<&dyn Fn(usize, usize)>,
    ) -> Result<RunReport, RunError> {
        let (schedule, h, last) = (&self.schedule, self.step, self.last);
        let mut engine = Engine {
            instances: &mut instances.live,
            buffers: Buffers::for_ops(schedule),
            timed: false,
            fmu_time: Duration::ZERO,
        };

        // The signal store starts at the inputs' start values, which external
        // inputs keep until the first row of the input file.
        let mut store = vec![0.0; schedule.slot_kinds.len()];
        for (e, (_, port)) in self.external_columns.iter().enumerate() {
            let name = &self.r.components[port.0].ports[port.1].name;
            if let Some(var) = self.r.fmus[port.0].description().variable(name) {
                store[schedule.slot_of_external[e]] = start_value(&var.ty);
            }
        }

        let mut signals = match &self.input {
            Some(input) => Some(input.signals().map_err(|e| RunError {
                message: e.to_string(),
                recorded: None,
            })?),
            None => None,
        };
        let mut row = vec![0.0; self.record_slots.len()];
        let tolerance = 1e-9 * h;
        let loop_started = Instant::now();
        let mut timed_samples_time = Duration::ZERO;
        for n in 0..=last {
            let time = self.start + n as f64 * h;
            engine.timed = n % TIMING_STRIDE == 0;
            let sample_started = engine.clock();
            let stopped = |message: String| {
                Err(RunError {
                    message,
                    recorded: Some(n),
                })
            };
            if let Some(signals) = &mut signals {
                match signals.at(time, tolerance) {
                    Ok(Some(row)) => {
                        for (e, (column, _)) in self.external_columns.iter().enumerate() {
                            store[schedule.slot_of_external[e]] = row[*column];
                        }
                    }
                    Ok(None) => {}
                    Err(e) => return stopped(format!("at time {}: {e}", number(time))),
                }
            }
            let failed = |e: &CallError| {
                let mut message = format!("at time {} (sample {n}): {e}", number(time));
                if e.status() == Fmi2Error::Fatal {
                    message.push_str(&format!(
                        "\ninstance '{}' is left unfreed: FMI 2.0 allows no call after fmi2Fatal",
                        e.instance
                    ));
                }
                message
            };
            if let Err(e) = engine.exchange(schedule, &mut store) {
                return stopped(failed(&e));
            }
            for (v, &slot) in row.iter_mut().zip(&self.record_slots) {
                *v = store[slot];
            }
            if !self.allow_non_finite
                && let Some(j) = row.iter().position(|v| !v.is_finite())
            {
                let name = &self.columns[j];
                let v = row[j];
                return stopped(format!(
                    "{name} is {v} at sample {n} (time {time}); the run stops at the first \
                     non-finite value (--allow-non-finite records them instead)"
                ));
            }
            if let Err(message) = recorder.record(time, &row) {
                return stopped(message);
            }
            if n < last
                && let Err(e) = engine.step(time, h)
            {
                return Err(RunError {
                    message: failed(&e),
                    recorded: Some(n + 1),
                });
            }
            if let Some(started) = sample_started {
                timed_samples_time += started.elapsed();
            }
            if let Some(progress) = progress {
                progress(n + 1, last + 1);
            }
        }

        let loop_time = loop_started.elapsed();
        let counts = self.final_counts(engine.instances);
        // The timed samples' share inside FMI calls, applied to the whole loop.
        let share = engine.fmu_time.as_secs_f64() / timed_samples_time.as_secs_f64().max(1e-12);
        Ok(RunReport {
            samples: last + 1,
            first_time: self.start,
            last_time: self.start + last as f64 * h,
            step: h,
            wall_time: Duration::ZERO,
            loop_time,
            fmu_time: loop_time.mul_f64(share),
            counts,
        })
    }

    /// The integer outputs [`RunOptions::counters`] of every component
    /// that has all of them.
    fn final_counts(&self, instances: &mut [Instance]) -> Vec<Counts> {
        let mut found = Vec::new();
        if self.counters.is_empty() {
            return found;
        }
        for (ci, c) in self.r.system.components.iter().enumerate() {
            let Some(vrs) = counter_references(self.r.fmus[ci].description(), &self.counters)
            else {
                continue;
            };
            let mut values = vec![0i32; vrs.len()];
            if instances[ci].get_integer(&vrs, &mut values).is_ok() {
                found.push(Counts {
                    component: c.name.clone(),
                    values: values.into_iter().map(i64::from).collect(),
                });
            }
        }
        found
    }

    /// [`RunOptions::counters`].
    pub fn counters(&self) -> &[String] {
        &self.counters
    }

    /// The components that have every counter of [`RunOptions::counters`].
    pub fn counted_components(&self) -> Vec<usize> {
        if self.counters.is_empty() {
            return Vec::new();
        }
        (0..self.r.system.components.len())
            .filter(|&ci| counter_references(self.description(ci), &self.counters).is_some())
            .collect()
    }
}

/// Keeps every sample.
impl Recorder for Table {
    fn record(&mut self, time: f64, values: &[f64]) -> Result<(), String> {
        self.push(time, values);
        Ok(())
    }
}

/// Runs `system` once with `options` and keeps every recorded sample in a
/// table (for long runs, give [`Plan::run`] a recorder that streams).
pub fn record(system: &System, options: RunOptions) -> Result<(Table, RunReport), RunError> {
    let wall = Instant::now();
    let plan = Plan::new(system, options)?;
    let samples = plan.samples();
    let columns = plan.columns().len();
    if samples
        .checked_mul(columns + 1)
        .is_none_or(|v| v > MAX_RECORDED_VALUES)
    {
        return fail(format!(
            "recording {columns} variables at {samples} communication points takes more than the \
             {MAX_RECORDED_VALUES} values a run may hold in memory: record fewer (--record) or \
             shorten the run"
        ));
    }
    let mut table = Table::new(plan.columns().to_vec());
    let mut report = plan.run(&mut Instances::new(), &[], &mut table, None)?;
    report.wall_time = wall.elapsed();
    Ok((table, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_counts_include_both_ends_and_stop_at_the_limit() {
        assert_eq!(sample_count(0.0, 10.0, 1.0, 100), Ok(11));
        assert_eq!(sample_count(5.0, 5.0, 1.0, 100), Ok(1));
        // 0.3 / 0.1 is 2.9999999999999996: the rounding margin keeps time 0.3.
        assert_eq!(sample_count(0.0, 0.3, 0.1, 100), Ok(4));
        assert_eq!(sample_count(0.0, 0.35, 0.1, 100), Ok(4));
        assert_eq!(sample_count(0.0, 99.0, 1.0, 100), Ok(100));
        let over = sample_count(0.0, 100.0, 1.0, 100).unwrap_err();
        assert!(
            over.contains("makes 101 communication points, more than the 100"),
            "{over}"
        );
        for (stop, h) in [(1e300, 1.0), (10.0, 1e-300), (f64::MAX, f64::MIN_POSITIVE)] {
            assert!(
                sample_count(-f64::MAX, stop, h, usize::MAX).is_err(),
                "{stop} {h}"
            );
        }
    }
}
