//! Studies at scale: many trials of one system, in-process on all cores.
//!
//! A [`Sweep`] is a grid of parameter values (`--vary`, their product) times
//! a range of seeds (`--seeds A..B`, innermost): trial `i` runs grid cell
//! `i / seeds` with seed `A + i % seeds`. Every trial runs the system from
//! its bindings with the cell's values and, where the [`Conventions`] name a
//! seed parameter, each component's seed derived from the trial's seed and
//! the component's name. It reports the cost of the error `e = A - B`
//! (`--error A[:B]`) over every sample of the run, the samples at which the
//! conventions' flags were set, the components' final counters, and a
//! status; see [`TrialResult`]. A trial's result depends on its parameters
//! alone, never on the thread that ran it or on what ran before: results
//! are identical for any number of threads.
//!
//! Every argument is checked before any trial runs (the components and
//! parameters named, the values against their types and declared ranges,
//! the ranges of seeds), and an error names the argument.

mod engine;
pub mod per_sample;
pub mod results;
pub mod summary;

use crate::master::{Instances, Override, Plan, Recorder, RunError, RunOptions};
use crate::ssp::{System, Value};
use std::fmt;

/// What a sweep knows of the models beyond FMI, handed to it as data (this
/// project's: `harness::npc::sweep_conventions`).
#[derive(Clone, Debug, Default)]
pub struct Conventions {
    /// The parameter that takes a component's seed, and its value.
    pub seed: Option<SeedRule>,
    /// Boolean outputs whose samples at true each trial counts, per
    /// component that has them (NPC: the compensator's `starved`).
    pub flags: Vec<String>,
}

/// Each component's seed in a trial.
#[derive(Clone, Copy, Debug)]
pub struct SeedRule {
    /// The Integer parameter that takes it (NPC: `seed`).
    pub parameter: &'static str,
    /// The value for a trial's seed and a component's name.
    pub derive: fn(i64, &str) -> i32,
}

/// A sweep's arguments as the command line writes them.
#[derive(Clone, Debug, Default)]
pub struct SweepArgs {
    /// `A..B` (inclusive) or `A`.
    pub seeds: String,
    /// `COMP.PARAM=v1,v2,...`, or `P1,P2=...` for parameters that take
    /// their values together: each value then a single value for all of
    /// them or one per parameter separated by `:` (`0.9:1.1`).
    pub vary: Vec<String>,
    /// `A[:B]`: variables `COMP.VAR`; B may also be a number, or a variable
    /// some samples earlier, `COMP.VAR@k`.
    pub error: String,
}

/// A bad argument, or a system that cannot run.
#[derive(Debug)]
pub enum SweepError {
    Argument { argument: String, problem: String },
    Run(RunError),
}

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepError::Argument { argument, problem } => write!(f, "{argument}: {problem}"),
            SweepError::Run(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SweepError {}

fn refuse<T>(argument: &str, problem: impl Into<String>) -> Result<T, SweepError> {
    Err(SweepError::Argument {
        argument: argument.to_string(),
        problem: problem.into(),
    })
}

/// One `--vary`: parameters that take their values together.
#[derive(Clone, Debug)]
pub struct Axis {
    /// `component.parameter` of each.
    pub parameters: Vec<String>,
    /// Per value of the axis, the override of each parameter.
    values: Vec<Vec<Override>>,
}

impl Axis {
    /// How many values it takes.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether it takes no value (never: such an argument is refused).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Its `k`th value of each parameter.
    pub fn value(&self, k: usize) -> impl Iterator<Item = &Value> {
        self.values[k].iter().map(|o| &o.value)
    }

    /// Its `k`th value as a label, `p=v` of each parameter.
    pub fn label(&self, k: usize) -> String {
        self.values[k]
            .iter()
            .map(|o| format!("{}={}", o.name, value_text(&o.value)))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Its `k`th value as a number for an axis of a plot: the first
    /// parameter's (a Boolean as 0 or 1), or `k` for a String.
    pub fn coordinate(&self, k: usize) -> f64 {
        match &self.values[k][0].value {
            Value::Real(x) => *x,
            Value::Integer(x) => f64::from(*x),
            Value::Boolean(x) => f64::from(u8::from(*x)),
            Value::String(_) => k as f64,
        }
    }
}

/// A value as `--set` takes it.
pub fn value_text(v: &Value) -> String {
    match v {
        Value::Real(x) => format!("{x}"),
        Value::Integer(x) => x.to_string(),
        Value::Boolean(x) => x.to_string(),
        Value::String(x) => x.clone(),
    }
}

/// One operand of `--error`.
#[derive(Clone, Debug, PartialEq)]
enum Operand {
    /// A recorded column, `lag` samples earlier.
    Column {
        index: usize,
        lag: usize,
    },
    Constant(f64),
}

/// A study ready to run: the plan of the system and every trial's values.
pub struct Sweep {
    plan: Plan,
    first_seed: i64,
    seeds: u64,
    axes: Vec<Axis>,
    /// Components that take a derived seed, and the rule.
    seeded: Vec<usize>,
    seed_rule: Option<SeedRule>,
    error: (Operand, Operand),
    /// The flags' columns among the recorded ones, with their `component.flag` names.
    flags: Vec<(usize, String)>,
    /// Components that have every counter, and the counters' names.
    counted: Vec<String>,
    counters: Vec<String>,
    columns: Vec<results::Column>,
    /// Whether each trial keeps its error sample by sample.
    keeps_samples: bool,
}

/// What one trial gave.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialResult {
    pub trial: u64,
    pub seed: i64,
    /// The varied parameters' values, then each seeded component's seed,
    /// in the order of [`Sweep::parameter_columns`].
    pub parameters: Vec<Value>,
    /// Σ e², Σ |e|, max |e| over the samples (NaN when the trial failed).
    pub sse: f64,
    pub iae: f64,
    pub max_abs: f64,
    /// Samples at which each flag was set, then each component's final
    /// counters; empty when the trial failed.
    pub counts: Vec<i64>,
    /// `(time, e)` at every sample when [`Sweep::keep_samples`] asked for
    /// them, else empty.
    pub samples: Vec<(f64, f64)>,
    /// `Err`: why the trial stopped, the FMU's own messages included.
    pub status: Result<(), String>,
}

fn parse_range(argument: &str, text: &str) -> Result<(i64, i64), SweepError> {
    let number = |t: &str| {
        t.trim()
            .parse::<i64>()
            .map_err(|_| format!("'{}' is not an integer", t.trim()))
    };
    let (a, b) = match text.split_once("..") {
        Some((a, b)) => (number(a), number(b)),
        None => (number(text), number(text)),
    };
    let (a, b) = match (a, b) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            return refuse(argument, format!("{e}; expected A..B (inclusive) or A"));
        }
    };
    if b < a {
        return refuse(argument, format!("{a}..{b} is empty: B must be at least A"));
    }
    Ok((a, b))
}

/// The most trials a sweep takes: the trial numbers stay exact in a float.
pub const MAX_TRIALS: u64 = 1 << 40;

/// The most grid cells (`--vary` values multiplied): the summary keeps
/// seven numbers per cell and prints a row of each.
pub const MAX_CELLS: u64 = 1 << 20;

/// The most seeds per cell: the summary keeps the cost of each trial of the
/// cell being gathered (8 bytes each, 128 MiB at most) for its quantiles.
pub const MAX_SEEDS_PER_CELL: u64 = 1 << 24;

/// The most threads a sweep runs on: each holds its own instances of every
/// FMU, and 64 results per thread may wait to be handed on in order.
pub const MAX_THREADS: usize = 256;

impl Sweep {
    /// Opens `system` with `options` and checks `args` against it.
    pub fn new(
        system: &System,
        mut options: RunOptions,
        args: &SweepArgs,
        conventions: &Conventions,
    ) -> Result<Sweep, SweepError> {
        let (first_seed, last_seed) = parse_range("--seeds", &args.seeds)?;
        // What the errors and flags need, found by name once the plan is made.
        let (a_text, b_text) = match args.error.split_once(':') {
            Some((a, b)) => (a.trim(), Some(b.trim())),
            None => (args.error.trim(), None),
        };
        if a_text.is_empty() {
            return refuse(
                "--error",
                "expected A[:B], e.g. plant.y or plant.y:gen.r@26",
            );
        }
        let b_variable = b_text.filter(|b| b.parse::<f64>().is_err()).map(|b| {
            let (name, lag) = b.rsplit_once('@').unwrap_or((b, ""));
            (name.to_string(), lag.to_string())
        });
        // Record A, B and every component's flags; the plan says which exist.
        // (Without the input, which the plan below reads: a pipe gives its
        // rows once.)
        let probe = Plan::new(
            system,
            RunOptions {
                record: Some(Vec::new()),
                counters: options.counters.clone(),
                step: options.step,
                stop_time: options.stop_time,
                step_parameter: options.step_parameter.clone(),
                mode: options.mode,
                ..RunOptions::default()
            },
        )
        .map_err(SweepError::Run)?;
        let mut record = vec![a_text.to_string()];
        if let Some((name, _)) = &b_variable {
            record.push(name.clone());
        }
        let mut flag_names = Vec::new();
        for (ci, c) in system.components.iter().enumerate() {
            for flag in &conventions.flags {
                let found = probe.description(ci).variable(flag).is_some_and(|v| {
                    matches!(v.ty, crate::fmu::VariableType::Boolean { .. })
                        && v.causality == crate::fmu::Causality::Output
                });
                if found {
                    flag_names.push(format!("{}.{flag}", c.name));
                }
            }
        }
        record.extend(flag_names.iter().cloned());
        let counted: Vec<String> = probe
            .counted_components()
            .into_iter()
            .map(|ci| system.components[ci].name.clone())
            .collect();
        drop(probe);
        options.record = Some(record);
        let plan =
            Plan::new(system, options).map_err(|e| match e.message.strip_prefix("--record: ") {
                Some(problem) => SweepError::Argument {
                    argument: format!("--error {}", args.error),
                    problem: problem.to_string(),
                },
                None => SweepError::Run(e),
            })?;

        let b = match (b_text, &b_variable) {
            (None, _) => Operand::Constant(0.0),
            (Some(_), Some((_, lag))) => {
                let lag = if lag.is_empty() {
                    0
                } else {
                    match lag.parse::<usize>() {
                        Ok(k) if k < plan.samples() => k,
                        _ => {
                            return refuse(
                                &format!("--error {}", args.error),
                                format!(
                                    "'@{lag}': the lag is a number of samples, 0..{}",
                                    plan.samples() - 1
                                ),
                            );
                        }
                    }
                };
                Operand::Column { index: 1, lag }
            }
            (Some(number), None) => Operand::Constant(number.parse().expect("checked")),
        };
        let error = (Operand::Column { index: 0, lag: 0 }, b);
        let first_flag = if b_variable.is_some() { 2 } else { 1 };
        let flags = flag_names
            .into_iter()
            .enumerate()
            .map(|(k, name)| (first_flag + k, name))
            .collect();

        // The grid.
        let seed_rule = conventions.seed;
        let mut axes: Vec<Axis> = Vec::new();
        for item in &args.vary {
            let argument = format!("--vary {item}");
            let Some((names, values)) = item.split_once('=') else {
                return refuse(&argument, "expected COMP.PARAM=v1,v2,... (or P1,P2=...)");
            };
            let parameters: Vec<String> = names.split(',').map(|n| n.trim().to_string()).collect();
            for p in &parameters {
                let (ci, name) = plan.parameter(p).or_else(|e| refuse(&argument, e))?;
                if let Some(rule) = seed_rule
                    && name == rule.parameter
                    && plan.description(ci).variable(name).is_some()
                {
                    return refuse(
                        &argument,
                        format!("{p} is a seed: its values come from --seeds"),
                    );
                }
                let twice = axes.iter().flat_map(|a| &a.parameters).any(|q| q == p)
                    || parameters.iter().filter(|q| *q == p).count() > 1;
                if twice {
                    return refuse(&argument, format!("{p} is varied twice"));
                }
            }
            let values: Vec<&str> = values.split(',').map(str::trim).collect();
            if values.iter().all(|v| v.is_empty()) {
                return refuse(&argument, "no values");
            }
            let mut axis = Axis {
                parameters: parameters.clone(),
                values: Vec::new(),
            };
            for value in values {
                let parts: Vec<&str> = value.split(':').collect();
                let each: Vec<&str> = match parts.len() {
                    1 => vec![value; parameters.len()],
                    n if n == parameters.len() => parts,
                    n => {
                        return refuse(
                            &argument,
                            format!(
                                "'{value}' has {n} parts for {} parameters",
                                parameters.len()
                            ),
                        );
                    }
                };
                let overrides = parameters
                    .iter()
                    .zip(each)
                    .map(|(p, v)| plan.parse_override(p, v))
                    .collect::<Result<Vec<_>, _>>()
                    .or_else(|e| refuse(&argument, e))?;
                axis.values.push(overrides);
            }
            axes.push(axis);
        }
        let seeded: Vec<usize> = match seed_rule {
            None => Vec::new(),
            Some(rule) => (0..system.components.len())
                .filter(|&ci| {
                    plan.override_value(ci, rule.parameter, Value::Integer(0))
                        .is_ok()
                })
                .collect(),
        };
        let cells = axes
            .iter()
            .try_fold(1u64, |n, a| n.checked_mul(a.len() as u64))
            .filter(|&c| c <= MAX_CELLS)
            .ok_or_else(|| SweepError::Argument {
                argument: "--vary".into(),
                problem: format!("the grid has more than {MAX_CELLS} cells"),
            })?;
        let seeds = last_seed
            .abs_diff(first_seed)
            .checked_add(1)
            .filter(|&n| n <= MAX_SEEDS_PER_CELL)
            .ok_or_else(|| SweepError::Argument {
                argument: format!("--seeds {}", args.seeds),
                problem: format!("more than {MAX_SEEDS_PER_CELL} seeds per cell"),
            })?;
        if cells * seeds > MAX_TRIALS {
            return refuse(
                "--vary/--seeds",
                format!("{cells} cells of {seeds} seeds are more than {MAX_TRIALS} trials"),
            );
        }
        let mut sweep = Sweep {
            counters: plan.counters().to_vec(),
            plan,
            first_seed,
            seeds,
            axes,
            seeded,
            seed_rule,
            error,
            flags,
            counted,
            columns: Vec::new(),
            keeps_samples: false,
        };
        sweep.columns = results::columns(&sweep);
        Ok(sweep)
    }

    /// Makes every trial keep its error at each sample
    /// ([`TrialResult::samples`]), for [`per_sample`].
    pub fn keep_samples(&mut self) {
        self.keeps_samples = true;
    }

    /// How many trials: grid cells times seeds.
    pub fn trials(&self) -> u64 {
        self.cells() * self.seeds
    }

    /// How many grid cells.
    pub fn cells(&self) -> u64 {
        self.axes.iter().map(|a| a.len() as u64).product()
    }

    /// Trials per cell.
    pub fn seeds_per_cell(&self) -> u64 {
        self.seeds
    }

    /// The `--vary` axes, outermost first.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The system's plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The columns of a results row.
    pub fn columns(&self) -> &[results::Column] {
        &self.columns
    }

    /// The `component.parameter` of each value of [`TrialResult::parameters`].
    pub fn parameter_columns(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .axes
            .iter()
            .flat_map(|a| a.parameters.clone())
            .collect();
        if let Some(rule) = self.seed_rule {
            names.extend(self.seeded.iter().map(|&ci| {
                format!(
                    "{}.{}",
                    self.plan.system().components[ci].name,
                    rule.parameter
                )
            }));
        }
        names
    }

    /// The names of [`TrialResult::counts`]: `component.flag`, then
    /// `component.counter`.
    pub fn count_columns(&self) -> Vec<String> {
        let mut names: Vec<String> = self.flags.iter().map(|(_, n)| n.clone()).collect();
        for c in &self.counted {
            names.extend(self.counters.iter().map(|k| format!("{c}.{k}")));
        }
        names
    }

    /// The cell of trial `trial`, and the index of each axis's value in it.
    pub fn cell_of(&self, trial: u64) -> (u64, Vec<usize>) {
        let cell = trial / self.seeds;
        let mut rest = cell;
        let mut indices = vec![0; self.axes.len()];
        for (k, axis) in self.axes.iter().enumerate().rev() {
            indices[k] = (rest % axis.len() as u64) as usize;
            rest /= axis.len() as u64;
        }
        (cell, indices)
    }

    /// The parameter values of trial `trial` (`--set` reproduces it).
    pub fn overrides(&self, trial: u64) -> (i64, Vec<Override>) {
        let seed = self.first_seed.wrapping_add_unsigned(trial % self.seeds);
        let (_, indices) = self.cell_of(trial);
        let mut overrides: Vec<Override> = self
            .axes
            .iter()
            .zip(indices)
            .flat_map(|(axis, k)| axis.values[k].iter().cloned())
            .collect();
        if let Some(rule) = self.seed_rule {
            for &ci in &self.seeded {
                let name = &self.plan.system().components[ci].name;
                let value = Value::Integer((rule.derive)(seed, name));
                overrides.push(
                    self.plan
                        .override_value(ci, rule.parameter, value)
                        .expect("checked when the sweep was made"),
                );
            }
        }
        (seed, overrides)
    }

    /// Runs trial `trial` with `instances` (reused from the thread's last trial).
    pub fn run_trial(&self, trial: u64, instances: &mut Instances) -> TrialResult {
        let (seed, overrides) = self.overrides(trial);
        let mut cost = Cost::new(&self.error, self.flags.len());
        if self.keeps_samples {
            cost.kept = Some(Vec::with_capacity(self.plan.samples()));
        }
        let flags: Vec<usize> = self.flags.iter().map(|(j, _)| *j).collect();
        let mut recorder = TrialRecorder {
            cost: &mut cost,
            flags: &flags,
        };
        let outcome = self.plan.run(instances, &overrides, &mut recorder, None);
        let parameters = overrides.into_iter().map(|o| o.value).collect();
        match outcome {
            Ok(report) => {
                let mut counts = cost.flag_counts.clone();
                for c in &self.counted {
                    let found = report.counts.iter().find(|k| &k.component == c);
                    match found {
                        Some(k) => counts.extend(&k.values),
                        None => counts.extend(std::iter::repeat_n(-1, self.counters.len())),
                    }
                }
                TrialResult {
                    trial,
                    seed,
                    parameters,
                    sse: cost.sse,
                    iae: cost.iae,
                    max_abs: cost.max_abs,
                    counts,
                    samples: cost.kept.take().unwrap_or_default(),
                    status: Ok(()),
                }
            }
            Err(e) => TrialResult {
                trial,
                seed,
                parameters,
                sse: f64::NAN,
                iae: f64::NAN,
                max_abs: f64::NAN,
                counts: Vec::new(),
                samples: Vec::new(),
                status: Err(e.message),
            },
        }
    }

    /// The threads that run `trials` trials when `requested`: at most
    /// [`MAX_THREADS`], no more than the trials, one when the system's FMUs
    /// cannot run in parallel.
    pub fn threads(&self, trials: u64, requested: usize) -> usize {
        if self.plan.runs_in_parallel() {
            let trials = usize::try_from(trials).unwrap_or(usize::MAX);
            requested.min(MAX_THREADS).min(trials).max(1)
        } else {
            1
        }
    }

    /// Runs trials `range` on [`Sweep::threads`] threads and hands each
    /// result to `emit` in trial order, in bounded memory; `progress` is
    /// told of each trial done. An error from `emit` stops the sweep.
    pub fn run<E>(
        &self,
        range: std::ops::Range<u64>,
        threads: usize,
        emit: impl FnMut(TrialResult) -> Result<(), E>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(), E> {
        let threads = self.threads(range.end.saturating_sub(range.start), threads);
        engine::run(self, range, threads, emit, progress)
    }
}

/// The cost of one trial, accumulated sample by sample.
struct Cost {
    a: usize,
    b: Operand,
    /// B's last values, for a lag: `history[n % len]` is B at sample n.
    history: Vec<f64>,
    first_b: f64,
    samples: usize,
    sse: f64,
    iae: f64,
    max_abs: f64,
    flag_counts: Vec<i64>,
    /// `(time, e)` per sample, when kept.
    kept: Option<Vec<(f64, f64)>>,
}

impl Cost {
    fn new(error: &(Operand, Operand), flags: usize) -> Self {
        let a = match error.0 {
            Operand::Column { index, .. } => index,
            Operand::Constant(_) => unreachable!("A is a variable"),
        };
        let lag = match error.1 {
            Operand::Column { lag, .. } => lag,
            Operand::Constant(_) => 0,
        };
        Cost {
            a,
            b: error.1.clone(),
            history: vec![0.0; lag + 1],
            first_b: 0.0,
            samples: 0,
            sse: 0.0,
            iae: 0.0,
            max_abs: 0.0,
            flag_counts: vec![0; flags],
            kept: None,
        }
    }
}

struct TrialRecorder<'a> {
    cost: &'a mut Cost,
    flags: &'a [usize],
}

impl Recorder for TrialRecorder<'_> {
    fn record(&mut self, time: f64, row: &[f64]) -> Result<(), String> {
        let c = &mut *self.cost;
        let n = c.samples;
        let b = match c.b {
            Operand::Constant(x) => x,
            Operand::Column { index, lag } => {
                let len = c.history.len();
                c.history[n % len] = row[index];
                if n == 0 {
                    c.first_b = row[index];
                }
                // Before sample `lag`, B's first value.
                if n >= lag {
                    c.history[(n - lag) % len]
                } else {
                    c.first_b
                }
            }
        };
        let e = row[c.a] - b;
        c.sse += e * e;
        c.iae += e.abs();
        c.max_abs = c.max_abs.max(e.abs());
        if let Some(kept) = &mut c.kept {
            kept.push((time, e));
        }
        for (count, &j) in c.flag_counts.iter_mut().zip(self.flags) {
            *count += i64::from(row[j] != 0.0);
        }
        c.samples += 1;
        Ok(())
    }
}
