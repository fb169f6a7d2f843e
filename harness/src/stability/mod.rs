//! `harness stability`: the closed-loop stability criteria of Section 3 of
//! the paper, for a generator design given by NpcGenerator parameters.
//!
//! - Fixed delays: eq. (29) over a grid of forward delays k and backward
//!   delays f (the generator's f set to the backward delay, assumption c),
//!   its largest root modulus and verdict; a CSV
//!   `fwd,bwd,max_pole_modulus,stable`, a heat map like the paper's Fig. 5,
//!   and optionally the polynomials themselves (format below), for an
//!   independent check.
//! - Random forward delays in `0..=K` with the constant backward delay f:
//!   for the paper's switched model (35) and the exact model of the
//!   implemented loop, the spectral radii, a lower bound on the joint
//!   spectral radius from a cycle of admissible delays, and Lyapunov
//!   upper bounds by semi-definite programming ([`sdp`]).
//!
//! Polynomial file (`--polys`): little-endian, the 8 bytes `NPCPOLY1`, the
//! number of polynomials (u64), then for each grid point in CSV order
//! `fwd` (u64), `bwd` (u64), the number of coefficients (u64) and the
//! coefficients (f64) of eq. (29) in z^-1 from z^0 on: the order
//! `numpy.roots` takes for the polynomial in z.

pub mod design;
pub mod model_error;
pub mod plot;
pub mod sdp;

use crate::fmu::ImportError;
use crate::output::{self, OutputFile};
use crate::plot::PlotError;
use crate::ssp;
use fmi_export::{Model, Timing, Variant};
use fmu_npc::generator::Design;
use fmu_npc::models::{ArxPlant, NpcCompensator, NpcGenerator};
use fmu_npc::stability::exact::{LoopModel, Plant};
use fmu_npc::stability::grid::polynomial_roots;
use fmu_npc::stability::markov::{
    DelayDistribution, MarkovLoop, MeanSquareRadius, RADIUS_TOLERANCE,
};
use fmu_npc::stability::switched::{NormBound, paper_model, spectral_radius};
use fmu_npc::stability::{Cycle, DelayPolynomials, GridPoint, SwitchedSystem, fixed_delay_grid};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::Complex;
use sdp::{Bound, Lyapunov};
use std::collections::HashMap;
use std::fmt::{self, Write as _};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// What `harness stability` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    pub design: Design,
    /// The samples the loop's timing adds to the ages of the control packets
    /// and the measurements, `(forward, backward)`: nothing in the
    /// same-sample timing, what [`fmu_npc::timing::added_samples`] says in
    /// the decoupled one. The analysis takes them; the delays it reports are
    /// the networks'.
    pub added: (usize, usize),
    /// Network forward delays k of the grid (default: the largest the
    /// design compensates, N less what the timing adds).
    pub forward: Option<Vec<usize>>,
    /// Network backward delays f of the grid, the generator's f with them
    /// (plus what the timing adds; default: the design's).
    pub backward: Option<Vec<usize>>,
    pub out: Option<PathBuf>,
    pub plot: Option<PathBuf>,
    pub polys: Option<PathBuf>,
    /// Random forward delays in 0..=K.
    pub random: Option<usize>,
    /// The plant as wired, for the exact model of `random` (none: the
    /// generator's model).
    pub plant: Option<Plant>,
    /// Plants departing from the generator's model, against the forward
    /// delays of the grid.
    pub model_error: Option<model_error::ErrorGrid>,
    pub threads: usize,
}

/// Why the stability command could not give its verdicts.
#[derive(Debug)]
pub enum StabilityError {
    /// One of the system's FMUs could not be opened.
    Import(ImportError),
    /// The system has no single generator component to take the design from.
    Generator {
        system: PathBuf,
        problem: String,
    },
    /// A design parameter, given or bound, breaks a rule.
    Design(String),
    /// A delay range: the argument, its text and the rule it breaks.
    Range {
        argument: String,
        text: String,
        rule: String,
    },
    /// `--random K` beyond what the design compensates.
    Random {
        k: usize,
        horizon: usize,
    },
    /// A result could not be written.
    Write {
        path: PathBuf,
        problem: String,
    },
    Plot(PlotError),
}

impl fmt::Display for StabilityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StabilityError::Import(e) => write!(f, "{e}"),
            StabilityError::Generator { system, problem } => {
                write!(f, "{}: {problem}", system.display())
            }
            StabilityError::Design(e) => f.write_str(e),
            StabilityError::Range {
                argument,
                text,
                rule,
            } => write!(f, "{argument} '{text}': {rule}"),
            StabilityError::Random { k, horizon } => write!(
                f,
                "--random {k} exceeds {horizon}, the largest network delay the horizon \
                 compensates: older packets are not compensated (set N >= K, plus 3 in the \
                 decoupled timing)"
            ),
            StabilityError::Write { path, problem } => {
                write!(f, "writing {}: {problem}", path.display())
            }
            StabilityError::Plot(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for StabilityError {}

impl From<PlotError> for StabilityError {
    fn from(e: PlotError) -> Self {
        StabilityError::Plot(e)
    }
}

/// Draws `map` into the PNG file `path`, replaced only when complete.
fn write_heat_map(path: &Path, map: &plot::HeatMap) -> Result<(), StabilityError> {
    let mut png = OutputFile::create(path).map_err(|e| write_error(path, e.problem))?;
    plot::heat_map(&mut png, map)?;
    png.commit().map_err(|e| write_error(path, e.problem))
}

fn write_error(path: &Path, e: impl fmt::Display) -> StabilityError {
    StabilityError::Write {
        path: path.to_path_buf(),
        problem: e.to_string(),
    }
}

/// The generator component of a system: its parameter values (the FMU's
/// start values, which an FMU variant makes the component's, then the
/// system's bindings), and the samples the loop's timing adds to the ages
/// of the packets, `(forward, backward)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GeneratorSetup {
    pub values: HashMap<String, String>,
    pub added: (usize, usize),
    /// The plant of the system's only ArxPlant, as wired (none without one).
    pub plant: Option<Plant>,
}

/// The generator component of `system` (the one named `generator`, else its
/// only NpcGenerator), read from its model description and variant file,
/// and the timing of the loop from the variants of the generator and the
/// compensator: no FMU's code is loaded.
pub fn generator_setup(
    system: &ssp::System,
    generator: Option<&str>,
) -> Result<GeneratorSetup, StabilityError> {
    let no_generator = |problem: String| StabilityError::Generator {
        system: system.source.clone(),
        problem,
    };
    let mut generators = Vec::new();
    let mut compensator_hold = None;
    let mut plants = Vec::new();
    for c in &system.components {
        let (dir, description) = crate::fmu::unpacked(&c.source).map_err(StabilityError::Import)?;
        let identifier = description.co_simulation.model_identifier.as_str();
        let variant = Variant::read(&dir.path().join("resources"))
            .map_err(|e| no_generator(format!("component {}: {e}", c.name)))?
            .map(|(_, v)| v)
            .unwrap_or_default();
        if identifier == NpcCompensator::IDENTIFIER {
            compensator_hold = Some(variant.hold);
        }
        if identifier == ArxPlant::IDENTIFIER {
            plants.push(c);
        }
        let named = generator.is_some_and(|name| name == c.name);
        if named || (generator.is_none() && identifier == NpcGenerator::IDENTIFIER) {
            generators.push((c, description, variant));
        }
    }
    let (component, description, variant) = match generators.len() {
        1 => generators.pop().expect("one"),
        _ if generator.is_some() => {
            return Err(no_generator(format!(
                "no component '{}'",
                generator.unwrap_or_default()
            )));
        }
        n => {
            let names: Vec<&str> = generators.iter().map(|(c, _, _)| c.name.as_str()).collect();
            return Err(no_generator(format!(
                "{n} NpcGenerator components ({}); name one with --generator",
                names.join(", ")
            )));
        }
    };
    let added = added_samples(&variant, compensator_hold, &component.name).map_err(no_generator)?;
    let values = parameter_values(component, &description);
    let plant = match plants.as_slice() {
        [one] => Some(
            crate::moments::wired_plant(system, one).map_err(|e| no_generator(e.to_string()))?,
        ),
        _ => None,
    };
    Ok(GeneratorSetup {
        values,
        added,
        plant,
    })
}

/// The samples the timing of a generator of `variant` (named `component`)
/// adds to the packets' and the measurements' ages, `(forward, backward)`,
/// with the compensator holding its control or not (`compensator_hold`;
/// none: held); an error when the decoupled timing at its steps per sample
/// does not settle.
pub fn added_samples(
    variant: &Variant,
    compensator_hold: Option<bool>,
    component: &str,
) -> Result<(usize, usize), String> {
    match variant.timing {
        Timing::SameSample => Ok((0, 0)),
        Timing::Decoupled => {
            let hold = compensator_hold.unwrap_or(true);
            let steps = variant.steps_per_sample.unwrap_or(1);
            let settling = fmu_npc::timing::settling_steps(hold);
            let (forward, backward) = fmu_npc::timing::added_samples(hold, steps, settling)
                .ok_or_else(|| {
                    format!(
                        "component {component}: its decoupled timing at {steps} step(s) per \
                         sample does not settle within a sample (it needs 1 with the control \
                         held, or at least {settling}): no fixed delays describe the loop"
                    )
                })?;
            Ok((forward as usize, backward as usize))
        }
    }
}

/// The parameter values of `component` as text: the start values of its
/// model description (which an FMU variant makes the component's), then
/// the system's bindings over them.
pub fn parameter_values(
    component: &ssp::Component,
    description: &crate::fmu::ModelDescription,
) -> HashMap<String, String> {
    let text = |value: &ssp::Value| match value {
        ssp::Value::Real(x) => x.to_string(),
        ssp::Value::Integer(x) => x.to_string(),
        ssp::Value::Boolean(x) => x.to_string(),
        ssp::Value::String(x) => x.clone(),
    };
    let mut values: HashMap<String, String> = description
        .variables
        .iter()
        .filter(|v| v.causality == crate::fmu::Causality::Parameter)
        .filter_map(|v| {
            let start = match &v.ty {
                crate::fmu::VariableType::Real { start } => start.map(ssp::Value::Real),
                crate::fmu::VariableType::Integer { start } => start.map(ssp::Value::Integer),
                crate::fmu::VariableType::Boolean { start } => start.map(ssp::Value::Boolean),
                _ => None,
            };
            start.map(|s| (v.name.clone(), text(&s)))
        })
        .collect();
    values.extend(
        component
            .parameters
            .iter()
            .map(|p| (p.name.clone(), text(&p.value))),
    );
    values
}

/// Largest KKT dimension ([`sdp::kkt_dimension`]) an SDP is attempted
/// with: a bisection of about ten SDPs then takes a minute at most.
pub const SDP_LIMIT: usize = 1_200;

/// Runs the command; the report goes to `report`.
pub fn run(options: &Options, report: &mut dyn Write) -> Result<(), StabilityError> {
    let design = &options.design;
    let write_fail = |e: std::io::Error| write_error(Path::new("the report"), e);
    let want_grid = options.forward.is_some()
        || options.backward.is_some()
        || options.out.is_some()
        || options.plot.is_some()
        || options.polys.is_some()
        || options.random.is_none();
    let (added_forward, added_backward) = options.added;
    if options.added != (0, 0) {
        let note = format!(
            "the timing of the loop's FMUs adds samples: a network delay k is a packet age of \
             k + {added_forward} at the compensator, a backward delay f a measurement age of \
             f + {added_backward} at the generator; the delays below are the networks'\n"
        );
        report.write_all(note.as_bytes()).map_err(write_fail)?;
    }
    if let Some(errors) = &options.model_error {
        let text = model_errors(options, errors)?;
        return report.write_all(text.as_bytes()).map_err(write_fail);
    }
    if want_grid {
        let forward = options
            .forward
            .clone()
            .unwrap_or(vec![design.horizon().saturating_sub(added_forward)]);
        let backward = options
            .backward
            .clone()
            .unwrap_or(vec![design.feedback_delay().saturating_sub(added_backward)]);
        check_grid(&forward, &backward)?;
        if options
            .plant
            .as_ref()
            .is_some_and(|p| *p != Plant::of(design))
        {
            let note = "the plant as wired departs from the generator's model: the grid below is \
                        eq. (29) of the model; --model-error maps a plant's departure\n";
            report.write_all(note.as_bytes()).map_err(write_fail)?;
        }
        let text = fixed_delays(options, &forward, &backward)?;
        report.write_all(text.as_bytes()).map_err(write_fail)?;
    }
    if let Some(k) = options.random {
        let text = random_delays(design, options.plant.as_ref(), k, options.added)?;
        report.write_all(text.as_bytes()).map_err(write_fail)?;
    }
    Ok(())
}

/// `--model-error`: the constant-delay modulus and the mean-square radius
/// over the forward delays × the error values, with `--out` and `--plot`.
fn model_errors(
    options: &Options,
    errors: &model_error::ErrorGrid,
) -> Result<String, StabilityError> {
    let design = &options.design;
    let refuse = |argument: &str, rule: &str| StabilityError::Range {
        argument: argument.into(),
        text: "given with --model-error".into(),
        rule: rule.into(),
    };
    if options.backward.is_some() || options.polys.is_some() {
        return Err(refuse(
            "--bwd/--polys",
            "the model-error grid takes the design's f and writes no polynomials",
        ));
    }
    if options.random.is_some() || options.added != (0, 0) {
        return Err(refuse(
            "--random/the decoupled timing",
            "the model-error grid reports random delays uniform on 0..=k itself, in the \
             same-sample timing",
        ));
    }
    let forward = options
        .forward
        .clone()
        .unwrap_or_else(|| (0..=design.horizon()).collect());
    if let Some(k) = forward.iter().find(|&&k| k > design.horizon()) {
        return Err(StabilityError::Range {
            argument: "--fwd".into(),
            text: k.to_string(),
            rule: format!(
                "with --model-error a delay is at most the design's N = {}",
                design.horizon()
            ),
        });
    }
    check_grid(&forward, &[0])?;
    if forward.len() * errors.values.len() > design::MAX_GRID_POINTS / 10 {
        return Err(StabilityError::Range {
            argument: "--fwd/--model-error".into(),
            text: format!("{} x {}", forward.len(), errors.values.len()),
            rule: format!(
                "each point solves a mean-square radius: at most {} points",
                design::MAX_GRID_POINTS / 10
            ),
        });
    }
    let points = model_error::error_grid(design, errors, &forward, options.threads);
    let name = errors.name();
    let mut text = format!(
        "plants departing from the generator's model ({name}), forward delays k = {}..{}, \
         backward delay f = {}:\n  the largest pole modulus with the constant delay k, the \
         mean-square radius with delays independent and uniform on 0..=k\n",
        forward[0],
        forward[forward.len() - 1],
        design.feedback_delay()
    );
    for (j, &e) in errors.values.iter().enumerate() {
        let column: Vec<&model_error::ErrorPoint> =
            points.iter().skip(j).step_by(errors.values.len()).collect();
        let first = |rate: fn(&model_error::ErrorPoint) -> f64| {
            column
                .iter()
                .find(|p| rate(p) >= 1.0)
                .map_or("stable at every k".to_string(), |p| {
                    format!("unstable from k = {} ({:.6})", p.forward, rate(p))
                })
        };
        let _ = writeln!(
            text,
            "  {name} {e}: constant delays {}; random delays {}",
            first(|p| p.constant),
            first(|p| p.mean_square)
        );
    }
    if let Some(path) = &options.out {
        let mut csv = format!("fwd,{name},constant_modulus,mss_radius\n");
        for p in &points {
            let _ = writeln!(
                csv,
                "{},{},{},{}",
                p.forward, p.error, p.constant, p.mean_square
            );
        }
        output::write_file(path, csv.as_bytes()).map_err(|e| write_error(path, e.problem))?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &options.plot {
        let (label, decimals) = match errors.kind {
            model_error::ErrorKind::Gain => ("plant gain / model gain", 2),
            model_error::ErrorKind::Pole => ("root shift of A, plant / model - 1", 3),
        };
        let map = plot::HeatMap {
            title: "Largest pole modulus, constant delay k (red: 1; white: mean square, 0..=k)",
            x: plot::Axis {
                values: forward.iter().map(|&k| k as f64).collect(),
                label: "forward delay k (samples)",
                decimals: 0,
            },
            y: plot::Axis {
                values: errors.values.clone(),
                label,
                decimals,
            },
            values: points.iter().map(|p| p.constant).collect(),
            bar_label: "max |pole|",
            second: Some(points.iter().map(|p| p.mean_square).collect()),
        };
        write_heat_map(path, &map)?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    Ok(text)
}

/// A grid within [`design::MAX_GRID_DELAY`] and [`design::MAX_GRID_POINTS`].
fn check_grid(forward: &[usize], backward: &[usize]) -> Result<(), StabilityError> {
    let too_long = |argument: &str, delays: &[usize]| {
        let longest = delays.iter().copied().max().unwrap_or(0);
        (longest > design::MAX_GRID_DELAY).then(|| StabilityError::Range {
            argument: argument.to_string(),
            text: longest.to_string(),
            rule: format!(
                "a delay of the grid is at most {} samples (without {argument}, the grid \
                 takes the design's)",
                design::MAX_GRID_DELAY
            ),
        })
    };
    if let Some(e) = too_long("--fwd", forward).or_else(|| too_long("--bwd", backward)) {
        return Err(e);
    }
    let points = forward.len() * backward.len();
    if points > design::MAX_GRID_POINTS {
        return Err(StabilityError::Range {
            argument: "--fwd/--bwd".into(),
            text: format!("{} x {}", forward.len(), backward.len()),
            rule: format!(
                "{points} grid points are more than {}",
                design::MAX_GRID_POINTS
            ),
        });
    }
    Ok(())
}

/// Eq. (29) at every constant network delay pair `(k, f)` of `forward x
/// backward` (forward outer), the points in the networks' delays: the
/// timing of the loop's FMUs adds `added` samples to the ages the criterion
/// sees. The grid's bounds are checked first.
pub fn network_delay_grid(
    design: &Design,
    added: (usize, usize),
    forward: &[usize],
    backward: &[usize],
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<GridPoint>, StabilityError> {
    check_grid(forward, backward)?;
    let ages = |delays: &[usize], added: usize| -> Vec<usize> {
        delays.iter().map(|k| k + added).collect()
    };
    let mut points = fixed_delay_grid(
        design,
        &ages(forward, added.0),
        &ages(backward, added.1),
        threads,
        progress,
    );
    for p in &mut points {
        p.forward -= added.0;
        p.backward -= added.1;
    }
    Ok(points)
}

fn fixed_delays(
    options: &Options,
    forward: &[usize],
    backward: &[usize],
) -> Result<String, StabilityError> {
    let design = &options.design;
    let total = forward.len() * backward.len();
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(total as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} grid points, {eta} left")
                .expect("the template is valid"),
        );
        bar
    });
    let progress = |n: usize| {
        if let Some(bar) = &bar {
            bar.set_position(n as u64);
        }
    };
    let (added_forward, added_backward) = options.added;
    let points = network_delay_grid(
        design,
        options.added,
        forward,
        backward,
        options.threads,
        &progress,
    )?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let mut text = String::new();
    if total == 1 {
        text += &point_details(
            design,
            forward[0] + added_forward,
            backward[0] + added_backward,
            &points[0],
        );
    } else {
        let stable = points.iter().filter(|p| p.stable()).count();
        let worst = points
            .iter()
            .max_by(|a, b| a.max_modulus.total_cmp(&b.max_modulus))
            .expect("the grid is not empty");
        let best = points
            .iter()
            .min_by(|a, b| a.max_modulus.total_cmp(&b.max_modulus))
            .expect("the grid is not empty");
        let _ = writeln!(
            text,
            "eq. (29) on {total} grid points (k = {}..{}, f = {}..{}): {stable} stable, {} unstable",
            forward[0],
            forward[forward.len() - 1],
            backward[0],
            backward[backward.len() - 1],
            total - stable
        );
        let _ = writeln!(
            text,
            "largest pole modulus {:.9} at k = {}, f = {}; smallest {:.9} at k = {}, f = {}",
            worst.max_modulus,
            worst.forward,
            worst.backward,
            best.max_modulus,
            best.forward,
            best.backward
        );
    }
    if let Some(path) = &options.out {
        write_csv(path, &points)?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &options.plot {
        let delays = |values: &[usize], label| plot::Axis {
            values: values.iter().map(|&v| v as f64).collect(),
            label,
            decimals: 0,
        };
        let map = plot::HeatMap {
            title: "Largest closed-loop pole modulus, eq. (29) (red: modulus 1)",
            x: delays(forward, "forward delay k (samples)"),
            y: delays(backward, "backward delay f (samples)"),
            values: points.iter().map(|p| p.max_modulus).collect(),
            bar_label: "max |pole|",
            second: None,
        };
        write_heat_map(path, &map)?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &options.polys {
        write_polynomials(path, design, forward, backward, options.added)?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    Ok(text)
}

/// log10 of the ratio of the largest to the smallest nonzero coefficient.
fn coefficient_decades(c: &[f64]) -> f64 {
    let magnitudes = c.iter().map(|x| x.abs()).filter(|&m| m > 0.0);
    let largest = magnitudes.clone().fold(0.0, f64::max);
    let smallest = magnitudes.fold(f64::INFINITY, f64::min);
    (largest / smallest).log10()
}

/// Q_k, S_k, the polynomial (29), its roots and the verdict at one point.
fn point_details(design: &Design, k: usize, f: usize, point: &GridPoint) -> String {
    let polys = DelayPolynomials::new(&design.with_feedback_delay(f), k);
    let p = polys.fixed(k);
    let mut text = String::new();
    let list = |c: &[f64]| {
        c.iter()
            .map(|v| format!("{v:.9e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        text,
        "forward delay k = {k}, backward delay f = {f} (generator f = {f}, N = {})",
        design.horizon().max(k)
    );
    let _ = writeln!(text, "Q_{k} (on y(t-f-i)): [{}]", list(polys.q(k).coeffs()));
    let _ = writeln!(
        text,
        "S_{k} (on u(t-1-i|t-1-i)): [{}]",
        list(polys.s(k).coeffs())
    );
    let _ = writeln!(text, "S_0: [{}]", list(polys.s(0).coeffs()));
    let _ = writeln!(
        text,
        "characteristic polynomial (29), degree {}, coefficients of z^-i: [{}]",
        p.degree(),
        list(p.coeffs())
    );
    let mut roots = polynomial_roots(&p);
    write_roots(
        &mut text,
        &mut roots,
        point.upper,
        coefficient_decades(p.coeffs()),
    );
    let _ = writeln!(
        text,
        "largest pole modulus {:.12} (certified: no root beyond {:.12}): {}",
        point.max_modulus,
        point.upper,
        if point.stable() { "stable" } else { "unstable" }
    );
    text
}

/// The largest `roots` by modulus, each marked when it lies beyond the
/// certified bound `upper`, which the eigenvalues then contradict.
fn write_roots(text: &mut String, roots: &mut [Complex<f64>], upper: f64, decades: f64) {
    roots.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    // Sorted by modulus, so the roots beyond the certified bound come first.
    let beyond = roots.partition_point(|z| z.norm() > upper);
    let shown = roots.len().min(12);
    let _ = writeln!(
        text,
        "roots by modulus, eigenvalues of the scaled companion matrix ({shown} of {}):",
        roots.len()
    );
    for (i, z) in roots[..shown].iter().enumerate() {
        let mark = if i < beyond {
            "  (beyond the certified bound: not a root)"
        } else {
            ""
        };
        let _ = writeln!(
            text,
            "  {:+.9} {:+.9}i  |z| = {:.9}{mark}",
            z.re,
            z.im,
            z.norm()
        );
    }
    if beyond > 0 {
        let _ = writeln!(
            text,
            "  {beyond} eigenvalue(s) lie beyond the certified bound: eigenvalues are backward \
             stable only normwise and the coefficients span {decades:.0} decades; the Schur-Cohn \
             count on the coefficients themselves decides"
        );
    }
}

fn write_csv(path: &Path, points: &[GridPoint]) -> Result<(), StabilityError> {
    let mut csv = String::from("fwd,bwd,max_pole_modulus,stable\n");
    for p in points {
        let _ = writeln!(
            csv,
            "{},{},{},{}",
            p.forward,
            p.backward,
            p.max_modulus,
            p.stable()
        );
    }
    output::write_file(path, csv.as_bytes()).map_err(|e| write_error(path, e.problem))
}

/// The polynomials of the grid, labelled with the networks' delays,
/// streamed to `path` in CSV order: each point's polynomial is built on its
/// own, so that the memory is one point's whatever the grid.
fn write_polynomials(
    path: &Path,
    design: &Design,
    forward: &[usize],
    backward: &[usize],
    (added_forward, added_backward): (usize, usize),
) -> Result<(), StabilityError> {
    let fail = |e: &dyn fmt::Display| write_error(path, e);
    let mut file = OutputFile::create(path).map_err(|e| fail(&e.problem))?;
    let mut out = std::io::BufWriter::new(&mut file);
    let mut put = |value: [u8; 8]| out.write_all(&value).map_err(|e| fail(&e));
    for byte in [
        *b"NPCPOLY1",
        (forward.len() as u64 * backward.len() as u64).to_le_bytes(),
    ] {
        put(byte)?;
    }
    for &k in forward {
        for &f in backward {
            let age = k + added_forward;
            let polys = DelayPolynomials::new(&design.with_feedback_delay(f + added_backward), age);
            let p = polys.fixed(age);
            for v in [k as u64, f as u64, p.coeffs().len() as u64] {
                put(v.to_le_bytes())?;
            }
            for c in p.coeffs() {
                put(c.to_le_bytes())?;
            }
        }
    }
    out.flush().map_err(|e| fail(&e))?;
    drop(out);
    file.commit().map_err(|e| fail(&e.problem))
}

/// Why an SDP was not attempted: its KKT system would exceed [`SDP_LIMIT`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    pub modes: usize,
    pub dim: usize,
    pub kkt_dimension: usize,
}

impl fmt::Display for Skipped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "not attempted: {} modes of dimension {} give a KKT system of dimension {} (limit \
             {SDP_LIMIT}; the factorisation grows as its cube)",
            self.modes, self.dim, self.kkt_dimension
        )
    }
}

/// The verdicts for one switched model.
#[derive(Clone, Debug)]
pub struct ModelVerdict {
    pub name: String,
    pub dim: usize,
    pub modes: usize,
    pub edges: usize,
    /// Largest spectral radius over all modes.
    pub max_radius: f64,
    /// Largest spectral radius over the modes that can repeat (constant delays).
    pub max_radius_repeatable: f64,
    /// Dimension and spectral radius of the part all modes share
    /// ([`SwitchedSystem::common_split`]), and how exactly it is invariant.
    pub common_dim: usize,
    pub common_radius: f64,
    pub split_residual: f64,
    /// The quotient system's dimension.
    pub quotient_dim: usize,
    /// The best cycle of the quotient system.
    pub cycle: Cycle,
    /// Lyapunov bounds on the quotient's JSR.
    pub common: Result<Bound, Skipped>,
    pub graph: Result<Bound, Skipped>,
    /// The quadratic-norm bound of the quotient without SDP: the discount γ
    /// of its mean-square Lyapunov matrix and the bound.
    pub norm: Option<(f64, NormBound)>,
}

impl ModelVerdict {
    /// The lower bound on the joint spectral radius: the shared part's
    /// radius (every sequence shows it) or the quotient's best cycle.
    pub fn lower(&self) -> f64 {
        self.common_radius.max(self.cycle.rate)
    }

    /// The best proven upper bound, `max(ρ(A_V), Lyapunov bound of the
    /// quotient)`, and which Lyapunov function gave it.
    pub fn upper(&self) -> Option<(&'static str, f64)> {
        let norm = self.norm.as_ref().map(|(_, b)| {
            (
                "quadratic-norm (mean-square P, admissible products)",
                b.rate,
            )
        });
        [
            ("common quadratic", &self.common),
            ("graph-dependent", &self.graph),
        ]
        .into_iter()
        .filter_map(|(name, b)| b.as_ref().ok().and_then(|b| b.rate).map(|r| (name, r)))
        .chain(norm)
        .map(|(name, r)| (name, r.max(self.common_radius)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The stability verdict and the certificate behind it.
    pub fn verdict(&self) -> String {
        if self.lower() > 1.0 {
            if self.cycle.rate > 1.0 {
                format!(
                    "UNSTABLE: a periodic admissible delay sequence of {} samples grows at rate {:.6} > 1 (instability certificate)",
                    self.cycle.modes.len(),
                    self.cycle.rate
                )
            } else {
                format!(
                    "UNSTABLE: the part every mode shares has spectral radius {:.6} > 1",
                    self.common_radius
                )
            }
        } else if let Some((name, rate)) = self.upper().filter(|&(_, r)| r < 1.0) {
            format!(
                "STABLE for every admissible delay sequence: JSR <= {rate:.6} < 1, by the {name} Lyapunov function of the quotient and the shared part's radius {:.6} (stability certificate)",
                self.common_radius
            )
        } else {
            format!(
                "UNDECIDED: lower bound {:.6} <= 1 and no Lyapunov certificate below 1",
                self.lower()
            )
        }
    }
}

/// Analyses one switched model: radii, the split off of the part all modes
/// share, a cycle, the quadratic-norm bound and, if `semidefinite`, both SDP
/// bounds of the quotient (the costly part: seconds to minutes).
pub fn analyse(name: &str, system: &SwitchedSystem, semidefinite: bool) -> ModelVerdict {
    let radii = system.spectral_radii();
    let max_radius = radii.iter().copied().fold(0.0, f64::max);
    let max_radius_repeatable = radii
        .iter()
        .enumerate()
        .filter(|(i, _)| system.successors()[*i].contains(i))
        .map(|(_, r)| *r)
        .fold(0.0, f64::max);
    let split = system.common_split();
    let quotient = &split.quotient;
    let common_radius = spectral_radius(&split.common);
    let n = quotient.dim().max(1) as f64;
    let budget = ((2e9 / (n * n * n)) as usize).clamp(200, 20_000);
    let cycle = quotient.jsr_lower_bound(12, budget, budget / 48, 1);
    let norm = quotient
        .modes()
        .iter()
        .map(|m| {
            if m.nrows() == 0 {
                0.0
            } else {
                m.singular_values().max()
            }
        })
        .fold(0.0, f64::max);
    let bound = |kind: Lyapunov| -> Result<Bound, Skipped> {
        if !semidefinite {
            return Ok(Bound {
                rate: None,
                solves: 0,
                note: Some("not attempted (harness stability --random attempts it)".into()),
            });
        }
        if quotient.dim() == 0 {
            return Ok(Bound {
                rate: Some(0.0),
                solves: 0,
                note: None,
            });
        }
        let size = sdp::kkt_dimension(quotient, kind);
        if size > SDP_LIMIT {
            return Err(Skipped {
                modes: quotient.modes().len(),
                dim: quotient.dim(),
                kkt_dimension: size,
            });
        }
        Ok(sdp::smallest_rate(
            quotient,
            kind,
            cycle.rate * (1.0 - 1e-9),
            norm * 1.0001 + 1e-9,
            1e-3,
        ))
    };
    // Without SDP: a quadratic norm from the discounted mean-square
    // Lyapunov equation, checked on every admissible product of up to two
    // samples (within a budget of products).
    let products = ((4e9 / (n * n * n)) as usize).clamp(100, 20_000);
    let norm = [1.0, 0.98, 0.95, 0.92, 0.9]
        .iter()
        .filter_map(|&gamma| {
            let p = quotient.mean_square_lyapunov(gamma)?;
            quotient.norm_bound(&p, 2, products).map(|b| (gamma, b))
        })
        .min_by(|a, b| a.1.rate.total_cmp(&b.1.rate));
    ModelVerdict {
        norm,
        name: name.to_string(),
        dim: system.dim(),
        modes: system.modes().len(),
        edges: system.edges(),
        max_radius,
        max_radius_repeatable,
        common_dim: split.common.nrows(),
        common_radius,
        split_residual: split.residual,
        quotient_dim: quotient.dim(),
        common: bound(Lyapunov::Common),
        graph: bound(Lyapunov::Graph),
        cycle,
    }
}

/// Both switched models of network forward delays random in `0..=k_max`,
/// with the design's f as the constant backward delay (the measurements'
/// age; in the decoupled timing the packets' ages are those delays + 3):
/// the paper's from the design alone, then the exact one with `plant`.
pub fn random_verdicts(
    design: &Design,
    plant: &Plant,
    k_max: usize,
    added: (usize, usize),
    semidefinite: bool,
) -> Result<Vec<(ModelVerdict, SwitchedSystem)>, StabilityError> {
    let exact = exact_verdict(design, plant, k_max, added, semidefinite)?;
    let ages = added.0..=k_max + added.0;
    let polys = DelayPolynomials::new(design, *ages.end());
    let paper = paper_model(&polys, &ages, design.b().degree() + 1);
    let name = "paper's model (35): companion forms of eq. (34) per delay tuple";
    Ok(vec![(analyse(name, &paper, semidefinite), paper), exact])
}

/// The exact switched model of the implemented loop (plant, generator,
/// compensator buffer) under forward delays random in `0..=k_max`, and its
/// verdict: the second of [`random_verdicts`].
pub fn exact_verdict(
    design: &Design,
    plant: &Plant,
    k_max: usize,
    (added, _): (usize, usize),
    semidefinite: bool,
) -> Result<(ModelVerdict, SwitchedSystem), StabilityError> {
    if k_max + added > design.horizon() {
        return Err(StabilityError::Random {
            k: k_max,
            horizon: design.horizon().saturating_sub(added),
        });
    }
    let exact = LoopModel::with_plant(design, plant, design.feedback_delay(), k_max + added, true)
        .switched_system_from(added);
    let name = "exact model of the implemented loop (plant, generator, compensator buffer)";
    Ok((analyse(name, &exact, semidefinite), exact))
}

/// The mean-square radius of the implemented loop when each packet's
/// network delay is independent and uniform on `0..=k_max` (the ages those
/// delays plus the timing's added samples), backward delay f, the loop
/// running `plant`.
pub fn mean_square_radius(
    design: &Design,
    plant: &Plant,
    k_max: usize,
    (added, _): (usize, usize),
) -> MeanSquareRadius {
    let model = LoopModel::with_plant(
        design,
        plant,
        design.feedback_delay(),
        design.horizon(),
        true,
    );
    let delays = DelayDistribution::uniform(added, k_max + added, 0.0)
        .expect("a uniform range within the horizon");
    MarkovLoop::new(
        &model,
        design.horizon(),
        &delays,
        0.0,
        model.initial_state(0.0),
    )
    .mean_square_radius(RADIUS_TOLERANCE, 20)
}

fn random_delays(
    design: &Design,
    wired: Option<&Plant>,
    k_max: usize,
    added: (usize, usize),
) -> Result<String, StabilityError> {
    let model = Plant::of(design);
    let plant = wired.unwrap_or(&model);
    let mut text = String::new();
    let _ = writeln!(
        text,
        "random forward delays in 0..={k_max}, constant backward delay f = {}, N = {}",
        design.feedback_delay().saturating_sub(added.1),
        design.horizon()
    );
    if *plant != model {
        let _ = writeln!(
            text,
            "the plant as wired departs from the generator's model (A {:?}, B {:?}, delay {} \
             against A {:?}, B {:?}, delay {}): the paper's model (35) is built from the \
             generator's model alone, the exact model and the mean-square radius run the plant \
             as wired",
            plant.a.coeffs(),
            plant.b.coeffs(),
            plant.delay,
            model.a.coeffs(),
            model.b.coeffs(),
            model.delay
        );
    }
    for (v, system) in random_verdicts(design, plant, k_max, added, true)? {
        let _ = writeln!(text, "\n{}", v.name);
        let _ = writeln!(
            text,
            "  dimension {}, {} modes, {} admissible transitions",
            v.dim, v.modes, v.edges
        );
        let _ = writeln!(
            text,
            "  largest spectral radius over all modes: {:.6}",
            v.max_radius
        );
        let _ = writeln!(
            text,
            "  largest over the modes that can persist (constant delays; necessary): {:.6}",
            v.max_radius_repeatable
        );
        let _ = writeln!(
            text,
            "  shared by every mode: dimension {}, spectral radius {:.6} (invariance residual {:.1e}); quotient dimension {}",
            v.common_dim, v.common_radius, v.split_residual, v.quotient_dim
        );
        let cycle: Vec<&str> = v
            .cycle
            .modes
            .iter()
            .map(|&m| system.labels()[m].as_str())
            .collect();
        let _ = writeln!(
            text,
            "  quotient: best cycle rate {:.6} ({})",
            v.cycle.rate,
            cycle.join(" -> ")
        );
        let _ = writeln!(text, "  JSR >= {:.6}", v.lower());
        for (name, bound) in [
            ("common quadratic", &v.common),
            ("graph-dependent", &v.graph),
        ] {
            let line = match bound {
                Ok(Bound {
                    rate: Some(r),
                    solves,
                    ..
                }) => format!("JSR <= {r:.6} ({solves} SDPs)"),
                Ok(Bound {
                    rate: None,
                    note,
                    solves,
                }) => {
                    format!(
                        "no certificate ({solves} SDPs{})",
                        note.as_ref().map_or(String::new(), |n| format!("; {n}"))
                    )
                }
                Err(skipped) => skipped.to_string(),
            };
            let _ = writeln!(text, "  {name} Lyapunov function of the quotient: {line}");
        }
        let line = match &v.norm {
            Some((gamma, b)) => format!(
                "JSR <= {:.6} (P from γ = {gamma}, admissible products of {} samples, {} of them)",
                b.rate, b.len, b.products
            ),
            None => "no mean-square Lyapunov matrix (the iteration does not settle)".to_string(),
        };
        let _ = writeln!(text, "  quadratic norm of the quotient without SDP: {line}");
        let _ = writeln!(text, "  verdict: {}", v.verdict());
    }
    let ms = mean_square_radius(design, plant, k_max, added);
    let _ = writeln!(
        text,
        "\nmean square, each packet's delay independent and uniform on 0..={k_max}:\n  \
         radius {:.6} (the square root of the second-moment operator's spectral radius; \
         {} iterations, residual {:.1e}): {}",
        ms.radius,
        ms.iterations,
        ms.residual,
        if ms.radius < 1.0 {
            "mean-square stable, E|x(t)|² decays to 0"
        } else {
            "not mean-square stable"
        }
    );
    let _ = writeln!(
        text,
        "  The JSR bounds above hold for every sequence of delays in 0..={k_max}, however \
         unlikely; the mean-square radius holds for these probabilities, and never exceeds the JSR."
    );
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_npc::generator::examples::{dc_motor, pendulum};
    use fmu_npc::stability::count_roots_inside;

    fn options(design: Design) -> Options {
        Options {
            design,
            added: (0, 0),
            forward: None,
            backward: None,
            out: None,
            plot: None,
            polys: None,
            random: None,
            plant: None,
            model_error: None,
            threads: 2,
        }
    }

    fn temp(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("harness-stability-{}-{name}", std::process::id()))
    }

    /// Reads the `--polys` file: (fwd, bwd, coefficients) per point.
    fn read_polys(path: &PathBuf) -> Vec<(u64, u64, Vec<f64>)> {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"NPCPOLY1");
        let word = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
        let count = word(8) as usize;
        let mut at = 16;
        let mut out = Vec::new();
        for _ in 0..count {
            let (k, f, len) = (word(at), word(at + 8), word(at + 16) as usize);
            at += 24;
            let c = (0..len).map(|i| f64::from_bits(word(at + 8 * i))).collect();
            at += 8 * len;
            out.push((k, f, c));
        }
        assert_eq!(at, bytes.len(), "nothing after the last polynomial");
        out
    }

    #[test]
    fn the_grid_files_agree_with_each_other_and_with_the_argument_principle() {
        let (csv, polys, png) = (temp("grid.csv"), temp("grid.polys"), temp("grid.png"));
        let mut o = options(dc_motor(25, 25));
        o.forward = Some(vec![0, 10, 30]);
        o.backward = Some(vec![0, 3, 60]);
        o.out = Some(csv.clone());
        o.polys = Some(polys.clone());
        o.plot = Some(png.clone());
        let mut report = Vec::new();
        run(&o, &mut report).unwrap();
        let report = String::from_utf8(report).unwrap();
        assert!(
            report.contains("9 grid points") && report.contains("9 stable"),
            "{report}"
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("fwd,bwd,max_pole_modulus,stable"));
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        let file = read_polys(&polys);
        assert_eq!(rows.len(), 9);
        assert_eq!(file.len(), 9);
        for (row, (k, f, c)) in rows.iter().zip(&file) {
            assert_eq!(
                (
                    row[0].parse::<u64>().unwrap(),
                    row[1].parse::<u64>().unwrap()
                ),
                (*k, *f)
            );
            // The CSV's modulus bounds every root of the file's polynomial,
            // and some root lies beyond 1 - 3e-3 of it, by the argument
            // principle: a count that uses neither the Schur-Cohn recursion
            // nor eigenvalues.
            let value: f64 = row[2].parse().unwrap();
            let n = c.iter().rposition(|&x| x != 0.0).unwrap();
            let samples = 8_000;
            assert_eq!(
                count_roots_inside(c, value * (1.0 + 3e-3), samples),
                n,
                "k = {k}, f = {f}"
            );
            assert!(
                count_roots_inside(c, value * (1.0 - 3e-3), samples) < n,
                "k = {k}, f = {f}"
            );
            assert_eq!(row[3], (value < 1.0).to_string());
        }
        assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
        for p in [csv, polys, png] {
            std::fs::remove_file(p).unwrap();
        }
    }

    #[test]
    fn one_point_reports_the_polynomials_roots_and_verdict() {
        // Example 2, case b with f equal to the backward delay.
        let mut o = options(pendulum(2, 2));
        o.forward = Some(vec![2]);
        let mut report = Vec::new();
        run(&o, &mut report).unwrap();
        let report = String::from_utf8(report).unwrap();
        for part in [
            "Q_2",
            "S_2",
            "characteristic polynomial (29)",
            "|z| = 0.994435",
            "stable",
        ] {
            assert!(report.contains(part), "{part} missing from:\n{report}");
        }
    }

    #[test]
    fn eigenvalues_beyond_the_certified_bound_are_marked() {
        let mut roots = [0.5, 0.95, -0.93].map(|re| Complex::new(re, 0.0));
        let mut text = String::new();
        write_roots(&mut text, &mut roots, 0.94, 60.0);
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].contains("(3 of 3)"), "{text}");
        assert!(lines[1].contains("|z| = 0.950000000  (beyond the certified bound"));
        assert!(lines[2].ends_with("|z| = 0.930000000") && lines[3].ends_with("0.500000000"));
        assert!(lines[4].contains("1 eigenvalue(s) lie beyond") && lines[4].contains("60 decades"));
        let mut inside = String::new();
        write_roots(&mut inside, &mut roots, 0.96, 60.0);
        assert!(!inside.contains("beyond"), "{inside}");
    }

    #[test]
    fn the_mean_square_radius_lies_below_the_worst_case_bounds() {
        for (design, k) in [(pendulum(2, 1), 2)] {
            let plant = Plant::of(&design);
            let ms = mean_square_radius(&design, &plant, k, (0, 0));
            assert!(ms.residual < RADIUS_TOLERANCE, "{ms:?}");
            // The exact model's switched system has the Markov chain's
            // ages and transitions; the paper's model is another system.
            let verdicts = random_verdicts(&design, &plant, k, (0, 0), true).unwrap();
            let exact = verdicts
                .iter()
                .map(|(v, _)| v)
                .filter(|v| v.name.starts_with("exact"));
            for v in exact {
                let upper = v.upper().map(|(_, u)| u).unwrap_or(f64::INFINITY);
                assert!(
                    ms.radius <= upper * (1.0 + 1e-9),
                    "{}: mean square {} above the JSR bound {upper}",
                    v.name,
                    ms.radius
                );
            }
        }
    }

    #[test]
    fn random_delays_of_example_2_case_c_are_certified_stable() {
        let design = pendulum(2, 1);
        let verdicts = random_verdicts(&design, &Plant::of(&design), 2, (0, 0), true).unwrap();
        for (v, _) in &verdicts {
            // The joint spectral radius is the nominal loop's 0.994435:
            // the lower bound meets the upper one.
            assert!((v.lower() - 0.994435).abs() < 1e-6, "{v:?}");
            let (_, upper) = v.upper().expect("a certificate");
            assert!(upper < 1.0 && upper >= v.lower() - 1e-9, "{v:?}");
            assert!(v.verdict().starts_with("STABLE"), "{}", v.verdict());
        }
        let e = random_verdicts(&design, &Plant::of(&design), 3, (0, 0), true).unwrap_err();
        assert!(
            matches!(e, StabilityError::Random { k: 3, horizon: 2 }),
            "{e}"
        );
        assert!(
            e.to_string().contains(
                "--random 3 exceeds 2, the largest network delay the horizon compensates"
            ),
            "{e}"
        );
    }
}
