//! `npc_fmu_native`: the harness's sweep engine (`harness sweep`) and its
//! exact moments (`harness moments`) for Python. A [`Study`] opens an SSP system once and checks the sweep's
//! arguments; [`Study::run`] runs any range of its trials on threads of its
//! own, the GIL released, and returns the results as NumPy arrays, one per
//! column of `harness sweep --out`.

use harness::master::RunOptions;
use harness::ssp::{self, Value};
use harness::stability;
use harness::sweep::results::{Column, ColumnType, OK};
use harness::sweep::{self, Sweep, TrialResult};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// A sweep of one SSP system: `Study(system, error=..., seeds="A..B",
/// vary=["COMP.PARAM=v1,v2", ...], input=None, stop_time=None, step=None)`
/// with the arguments of `harness sweep`; a bad one raises ValueError
/// naming it, before any trial runs.
#[pyclass(frozen)]
struct Study {
    sweep: Sweep,
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The values of column `k` of `rows` for a NumPy array or a list.
enum Cells {
    Integer(Vec<i64>),
    Real(Vec<f64>),
    Boolean(Vec<bool>),
    Text(Vec<String>),
}

/// Column `k` of the results rows (the order of [`Sweep::columns`]); a
/// failed trial's counts are -1.
fn cells(columns: &[Column], k: usize, rows: &[TrialResult]) -> Cells {
    let parameters = rows.first().map_or(0, |r| r.parameters.len());
    let costs = 2 + parameters;
    let status = columns.len() - 1;
    match columns[k].ty {
        ColumnType::Integer => Cells::Integer(
            rows.iter()
                .map(|r| match k {
                    0 => r.trial as i64,
                    1 => r.seed,
                    _ if k < costs => match r.parameters[k - 2] {
                        Value::Integer(x) => i64::from(x),
                        _ => unreachable!("an Integer column"),
                    },
                    _ => r.counts.get(k - costs - 3).copied().unwrap_or(-1),
                })
                .collect(),
        ),
        ColumnType::Real => Cells::Real(
            rows.iter()
                .map(|r| match k {
                    _ if k == costs => r.sse,
                    _ if k == costs + 1 => r.iae,
                    _ if k == costs + 2 => r.max_abs,
                    _ => match r.parameters[k - 2] {
                        Value::Real(x) => x,
                        _ => unreachable!("a Real column"),
                    },
                })
                .collect(),
        ),
        ColumnType::Boolean => Cells::Boolean(
            rows.iter()
                .map(|r| matches!(r.parameters[k - 2], Value::Boolean(true)))
                .collect(),
        ),
        ColumnType::Text => Cells::Text(
            rows.iter()
                .map(|r| {
                    if k == status {
                        match &r.status {
                            Ok(()) => OK.to_string(),
                            Err(message) => message.clone(),
                        }
                    } else {
                        sweep::value_text(&r.parameters[k - 2])
                    }
                })
                .collect(),
        ),
    }
}

/// The most trials one [`Study::run`] returns: their arrays are built in
/// memory, about 200 bytes a trial.
const MAX_ROWS: u64 = 1 << 24;

#[pymethods]
impl Study {
    #[new]
    // One argument per keyword of the Python constructor.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (system, *, error, seeds = "0".to_string(), vary = Vec::new(), input = None, stop_time = None, step = None))]
    fn new(
        py: Python<'_>,
        system: PathBuf,
        error: String,
        seeds: String,
        vary: Vec<String>,
        input: Option<PathBuf>,
        stop_time: Option<f64>,
        step: Option<f64>,
    ) -> PyResult<Self> {
        py.detach(move || {
            let loaded = ssp::load(&system).map_err(value_error)?;
            let options = harness::npc::with_conventions(RunOptions {
                stop_time,
                step,
                input,
                ..RunOptions::default()
            });
            let args = sweep::SweepArgs { seeds, vary, error };
            let sweep = Sweep::new(&loaded, options, &args, &harness::npc::sweep_conventions())
                .map_err(value_error)?;
            Ok(Study { sweep })
        })
    }

    /// The number of trials: grid cells times seeds.
    #[getter]
    fn trials(&self) -> u64 {
        self.sweep.trials()
    }

    /// The number of grid cells; trial i belongs to cell i // seeds_per_cell.
    #[getter]
    fn cells(&self) -> u64 {
        self.sweep.cells()
    }

    #[getter]
    fn seeds_per_cell(&self) -> u64 {
        self.sweep.seeds_per_cell()
    }

    /// The samples of one trial.
    #[getter]
    fn samples(&self) -> usize {
        self.sweep.plan().samples()
    }

    /// (name, type) of each results column, type one of "integer", "real",
    /// "boolean", "text".
    #[getter]
    fn columns(&self) -> Vec<(String, &'static str)> {
        self.sweep
            .columns()
            .iter()
            .map(|c| {
                let ty = match c.ty {
                    ColumnType::Integer => "integer",
                    ColumnType::Real => "real",
                    ColumnType::Boolean => "boolean",
                    ColumnType::Text => "text",
                };
                (c.name.clone(), ty)
            })
            .collect()
    }

    /// The varied parameters of each --vary, outermost first.
    #[getter]
    fn axes(&self) -> Vec<Vec<String>> {
        self.sweep
            .axes()
            .iter()
            .map(|a| a.parameters.clone())
            .collect()
    }

    /// Trials `first .. first + count` (default: to the last; at most
    /// 2^24 in one call) on `threads` threads (1..=256), the GIL released
    /// meanwhile: a dict of column name -> NumPy
    /// array (a list of str for text columns), rows in trial order. A
    /// failed trial has NaN costs, counts of -1 and its message as status.
    #[pyo3(signature = (first = 0, count = None, threads = 1))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        first: u64,
        count: Option<u64>,
        threads: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let trials = self.sweep.trials();
        let count = count.unwrap_or(trials.saturating_sub(first));
        let end = first
            .checked_add(count)
            .filter(|&end| end <= trials)
            .ok_or_else(|| {
                value_error(format!(
                    "trials {first}..{first}+{count} are beyond the study's {trials}"
                ))
            })?;
        if !(1..=sweep::MAX_THREADS).contains(&threads) {
            return Err(value_error(format!(
                "threads = {threads}: the threads are 1..={}",
                sweep::MAX_THREADS
            )));
        }
        if count > MAX_ROWS {
            return Err(value_error(format!(
                "count = {count}: a call returns at most {MAX_ROWS} trials; run the study \
                 in parts with first and count"
            )));
        }
        let sweep = &self.sweep;
        let rows = py.detach(|| {
            let mut rows = Vec::with_capacity(count.min(1 << 16) as usize);
            let done: Result<(), std::convert::Infallible> = sweep.run(
                first..end,
                threads,
                |r| {
                    rows.push(r);
                    Ok(())
                },
                &|_| {},
            );
            done.map(|()| rows)
        });
        let rows = match rows {
            Ok(rows) => rows,
            Err(never) => match never {},
        };
        let result = PyDict::new(py);
        let columns = sweep.columns();
        for (k, column) in columns.iter().enumerate() {
            match cells(columns, k, &rows) {
                Cells::Integer(v) => result.set_item(&column.name, PyArray1::from_vec(py, v))?,
                Cells::Real(v) => result.set_item(&column.name, PyArray1::from_vec(py, v))?,
                Cells::Boolean(v) => result.set_item(&column.name, PyArray1::from_vec(py, v))?,
                Cells::Text(v) => result.set_item(&column.name, PyList::new(py, v)?)?,
            }
        }
        Ok(result)
    }
}

/// `derive_seed(trial_seed, component)`: the seed a sweep gives the `seed`
/// parameter of `component` in a trial with seed `trial_seed` (the formula
/// is harness::npc::derive_seed's).
#[pyfunction]
fn derive_seed(trial_seed: i64, component: &str) -> i32 {
    harness::npc::derive_seed(trial_seed, component)
}

/// `moments(system, *, input=None, stop_time=None, error=None)`: what
/// `harness moments` computes, as a dict: the arrays `time`, `y_mean`,
/// `y_std`, `u_mean`, `u_std`, `error_mean`, `error_std` and the figures
/// `expected_sse`, `mss_radius`, `stationary_variance_y` (None for a
/// noise-free plant), `states`, `dimension`. ValueError names what the
/// model cannot represent.
#[pyfunction]
#[pyo3(signature = (system, *, input = None, stop_time = None, error = None))]
fn moments<'py>(
    py: Python<'py>,
    system: PathBuf,
    input: Option<PathBuf>,
    stop_time: Option<f64>,
    error: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let report = py.detach(move || {
        let loaded = ssp::load(&system).map_err(value_error)?;
        harness::moments::analyse_system(&loaded, input.as_deref(), stop_time, error.as_deref())
            .map(|(_, report)| report)
            .map_err(value_error)
    })?;
    let m = &report.moments;
    let out = PyDict::new(py);
    for (name, values) in [
        ("time", report.times.clone()),
        ("y_mean", m.y_mean.clone()),
        ("y_std", m.y_std()),
        ("u_mean", m.u_mean.clone()),
        ("u_std", m.u_std()),
        ("error_mean", report.error_mean.clone()),
        ("error_std", report.error_std.clone()),
    ] {
        out.set_item(name, PyArray1::from_vec(py, values))?;
    }
    out.set_item("expected_sse", report.expected_sse)?;
    out.set_item("mss_radius", report.radius.radius)?;
    out.set_item("stationary_variance_y", report.stationary_variance)?;
    out.set_item("states", report.states)?;
    out.set_item("dimension", report.dimension)?;
    Ok(out)
}

/// `constant_delays(system, forward, backward)`: eq. (29)'s largest pole
/// modulus at every pair of constant network delays (k in `forward`, f in
/// `backward`) for the generator of the SSP `system`, as an array of shape
/// (len(forward), len(backward)): what `harness stability SYSTEM --fwd
/// --bwd` computes. ValueError names a grid beyond its bounds.
#[pyfunction]
fn constant_delays<'py>(
    py: Python<'py>,
    system: PathBuf,
    forward: Vec<usize>,
    backward: Vec<usize>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let columns = backward.len();
    let moduli = py.detach(move || {
        let loaded = ssp::load(&system).map_err(value_error)?;
        let setup = stability::generator_setup(&loaded, None).map_err(value_error)?;
        let design = stability::design::generator_design(&|name| setup.values.get(name).cloned())
            .map_err(value_error)?;
        let threads = std::thread::available_parallelism().map_or(1, usize::from);
        stability::network_delay_grid(&design, setup.added, &forward, &backward, threads, &|_| {})
            .map(|points| points.iter().map(|p| p.max_modulus).collect::<Vec<f64>>())
            .map_err(value_error)
    })?;
    let rows: Vec<Vec<f64>> = moduli.chunks(columns.max(1)).map(<[f64]>::to_vec).collect();
    PyArray2::from_vec2(py, &rows).map_err(value_error)
}

/// `design(continuous, num, den, ts, fwd, bwd, *, poles=None,
/// bandwidth=None, damping=None, controller=None, integral=True)`: what
/// `harness design` computes, as a dict: `parameters` (the generator's, by
/// FMU name), `report` (its text), `nominal_poles` as (re, im)
/// pairs, `at_origin`, `constant_delays` and `step` (arrays),
/// `mss_radius`, `jsr_lower` and `worst_case` (the verdict for any delay
/// sequence), `overshoot`, `settling_time`. num and den in descending
/// powers of s (continuous) or z;
/// poles as (re, im) pairs; controller as (C, D) in ascending powers of
/// z^-1. ValueError names the argument and the rule.
#[pyfunction]
#[pyo3(signature = (continuous, num, den, ts, fwd, bwd, *, poles = None, bandwidth = None,
                    damping = None, controller = None, integral = true))]
#[allow(clippy::too_many_arguments)]
fn design<'py>(
    py: Python<'py>,
    continuous: bool,
    num: Vec<f64>,
    den: Vec<f64>,
    ts: f64,
    fwd: usize,
    bwd: usize,
    poles: Option<Vec<(f64, f64)>>,
    bandwidth: Option<f64>,
    damping: Option<f64>,
    controller: Option<(Vec<f64>, Vec<f64>)>,
    integral: bool,
) -> PyResult<Bound<'py, PyDict>> {
    use harness::design::{ControllerSpec, DesignSpec, PlantSpec};
    if bandwidth.is_some() != damping.is_some() {
        return Err(value_error("bandwidth and damping go together"));
    }
    let poles = poles.map(|p| {
        p.into_iter()
            .map(|(re, im)| nalgebra::Complex::new(re, im))
            .collect()
    });
    let controller = ControllerSpec::choose(poles, bandwidth.zip(damping), controller, integral)
        .map_err(value_error)?;
    let plant = if continuous {
        PlantSpec::Continuous { num, den }
    } else {
        PlantSpec::Discrete { num, den }
    };
    let spec = DesignSpec {
        plant,
        period: ts,
        controller,
        forward: fwd,
        backward: bwd,
    };
    let designed = py
        .detach(move || harness::design::design(&spec))
        .map_err(value_error)?;
    let out = PyDict::new(py);
    let parameters = PyDict::new(py);
    for (name, value) in designed.parameters() {
        parameters.set_item(name, value)?;
    }
    out.set_item("parameters", parameters)?;
    out.set_item("report", designed.report())?;
    let pairs = |p: &[nalgebra::Complex<f64>]| -> Vec<(f64, f64)> {
        p.iter().map(|z| (z.re, z.im)).collect()
    };
    out.set_item("nominal_poles", pairs(&designed.nominal_poles))?;
    out.set_item("at_origin", designed.at_origin)?;
    out.set_item(
        "constant_delays",
        PyArray1::from_vec(py, designed.constant_delays.clone()),
    )?;
    out.set_item("mss_radius", designed.mean_square_radius)?;
    out.set_item("jsr_lower", designed.worst_case.lower())?;
    out.set_item("worst_case", designed.worst_case.verdict())?;
    let (_, overshoot, settling) = designed.step_figures();
    out.set_item("overshoot", overshoot)?;
    out.set_item("settling_time", settling)?;
    out.set_item("step", PyArray1::from_vec(py, designed.step.clone()))?;
    Ok(out)
}

#[pymodule]
#[pyo3(name = "_native")]
fn npc_fmu_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Study>()?;
    m.add_function(wrap_pyfunction!(moments, m)?)?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(constant_delays, m)?)?;
    m.add_function(wrap_pyfunction!(derive_seed, m)?)?;
    Ok(())
}
