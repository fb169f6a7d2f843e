//! `harness moments`: the exact mean and spread of the NPC loop of an SSP
//! system under the random delays of its channels
//! ([`fmu_npc::stability::markov`]), read from the system as it is wired:
//! the plant's own parameters, the generator's design, the compensator,
//! both channels, the plant noise, the reference input and y(0).

use crate::fmu::ImportError;
use crate::ssp;
use crate::stability::{added_samples, design::generator_design, parameter_values};
use crate::table::{InputFile, TableError};
use crate::text::number;
use fmi_export::{Model, Variant};
use fmu_npc::generator::Design;
use fmu_npc::models::{ArxPlant, NetworkDelay, NpcCompensator, NpcGenerator};
use fmu_npc::network::DelayLaw;
use fmu_npc::poly::Poly;
use fmu_npc::stability::exact::{LoopModel, Plant, reference_packets};
use fmu_npc::stability::markov::{
    DelayDistribution, KRYLOV_DIM, MarkovLoop, MeanSquareRadius, Moments, RADIUS_TOLERANCE,
};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// The most bytes the moment recursion may hold (its estimate is refused
/// beyond, with the figure).
pub const MAX_MOMENT_BYTES: u64 = 2 << 30;

/// The most samples a run of the recursion may have.
pub const MAX_SAMPLES: usize = 1_000_000;

/// The samples the recursion runs on, at most, to find the stationary
/// variance of a noisy plant.
pub const MAX_SETTLING_SAMPLES: usize = 100_000;

/// Why the loop of a system cannot be analysed.
#[derive(Debug)]
pub enum MomentsError {
    Import(ImportError),
    Input(TableError),
    /// What the system holds that the model cannot represent, and why.
    Refused {
        system: PathBuf,
        problem: String,
    },
    /// An argument that breaks its rule, or an analysis beyond the bounds.
    Argument(String),
}

impl fmt::Display for MomentsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MomentsError::Import(e) => write!(f, "{e}"),
            MomentsError::Input(e) => write!(f, "{e}"),
            MomentsError::Refused { system, problem } => {
                write!(f, "{}: {problem}", system.display())
            }
            MomentsError::Argument(problem) => f.write_str(problem),
        }
    }
}

impl std::error::Error for MomentsError {}

/// The NPC loop of a system, as the analysis needs it.
#[derive(Clone, Debug)]
pub struct LoopSetup {
    /// The components' names: generator, compensator, plant.
    pub generator: String,
    pub compensator: String,
    pub plant_name: String,
    pub design: Design,
    pub plant: Plant,
    pub preview: usize,
    pub compensate: bool,
    /// The forward channel's delays (constant 0 without a channel).
    pub forward: DelayDistribution,
    /// The backward delay the generator's predictor sees: its f when
    /// every measurement's delay lies within f, else the channel's
    /// constant delay, or the oldest age followed when `measurements` are
    /// random.
    pub backward_delay: usize,
    /// The backward channel's delays when they vary beyond f or lose
    /// measurements: the age of the newest measurement is then a second
    /// Markov chain, followed up to `backward_delay`.
    pub measurements: Option<DelayDistribution>,
    pub noise_std: f64,
    pub y0: f64,
    /// The sample period Ts.
    pub period: f64,
    /// The components that draw random numbers (those with a `seed`).
    pub seeded: Vec<String>,
}

/// One component of the loop: its name, model and parameter values.
struct Part<'a> {
    component: &'a ssp::Component,
    /// The unpacked FMU: a relative file name in a parameter is a file of
    /// its resources folder, as the FMU resolves it.
    archive: crate::unpack::Unpacked,
    identifier: String,
    values: HashMap<String, String>,
}

impl Part<'_> {
    fn text(&self, name: &str) -> Option<&str> {
        self.values.get(name).map(String::as_str)
    }

    fn number(
        &self,
        name: &str,
        refuse: &dyn Fn(String) -> MomentsError,
    ) -> Result<f64, MomentsError> {
        let text = self.text(name).ok_or_else(|| {
            refuse(format!(
                "component {}: parameter {name} has no value",
                self.component.name
            ))
        })?;
        text.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                refuse(format!(
                    "component {}: parameter {name} = '{text}' is not a finite number",
                    self.component.name
                ))
            })
    }

    fn count(
        &self,
        name: &str,
        refuse: &dyn Fn(String) -> MomentsError,
    ) -> Result<usize, MomentsError> {
        let x = self.number(name, refuse)?;
        if x < 0.0 || x.fract() != 0.0 || x > 1e6 {
            return Err(refuse(format!(
                "component {}: parameter {name} = {x} is not a count of samples (0..=1000000)",
                self.component.name
            )));
        }
        Ok(x as usize)
    }

    /// The coefficients `name[0]`, `name[1]`, ... up to the last given.
    fn coefficients(&self, name: &str) -> Vec<f64> {
        let mut c: Vec<f64> = (0..)
            .map_while(|i| self.text(&format!("{name}[{i}]")))
            .map(|t| t.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        while c.len() > 1 && c.last() == Some(&0.0) {
            c.pop();
        }
        c
    }
}

/// Reads the NPC loop of `system`: one NpcGenerator, one NpcCompensator and
/// one ArxPlant, the generator's packets reaching the compensator directly
/// or through a NetworkDelay, its measurements coming back likewise.
pub fn loop_setup(system: &ssp::System) -> Result<LoopSetup, MomentsError> {
    let refuse = |problem: String| MomentsError::Refused {
        system: system.source.clone(),
        problem,
    };
    let mut parts = Vec::new();
    for c in &system.components {
        let (archive, description) =
            crate::fmu::unpacked(&c.source).map_err(MomentsError::Import)?;
        parts.push(Part {
            component: c,
            archive,
            identifier: description.co_simulation.model_identifier.clone(),
            values: parameter_values(c, &description),
        });
    }
    let only = |identifier: &str| -> Result<&Part, MomentsError> {
        let found: Vec<&Part> = parts
            .iter()
            .filter(|p| p.identifier == identifier)
            .collect();
        match found.as_slice() {
            [one] => Ok(one),
            _ => Err(refuse(format!(
                "the system has {} {identifier} components: the loop has one",
                found.len()
            ))),
        }
    };
    let generator = only(NpcGenerator::IDENTIFIER)?;
    let compensator = only(NpcCompensator::IDENTIFIER)?;
    let variant = |p: &Part| {
        Variant::read(&p.archive.path().join("resources"))
            .map(|v| v.map(|(_, v)| v).unwrap_or_default())
            .map_err(|e| refuse(format!("component {}: {e}", p.component.name)))
    };
    let added = added_samples(
        &variant(generator)?,
        Some(variant(compensator)?.hold),
        &generator.component.name,
    )
    .map_err(refuse)?;
    if added != (0, 0) {
        return Err(refuse(
            "the generator runs the decoupled timing: harness moments models the same-sample \
             loop (docs/semantics.md)"
                .into(),
        ));
    }
    let plant = only(ArxPlant::IDENTIFIER)?;
    let design = generator_design(&|name| generator.values.get(name).cloned())
        .map_err(|e| refuse(format!("component {}: {e}", generator.component.name)))?;
    let wired = |from: &Part, output: &str, to: &Part, input: &str| {
        system.connections.iter().any(|c| {
            c.start_element == from.component.name
                && c.start_connector == output
                && c.end_element == to.component.name
                && c.end_connector == input
        })
    };
    for (from, output, to, input) in [
        (compensator, "u", plant, "u"),
        (plant, "y", compensator, "y"),
    ] {
        if !wired(from, output, to, input) {
            return Err(refuse(format!(
                "{}.{output} is not connected to {}.{input}: the loop is not the NPC loop",
                from.component.name, to.component.name
            )));
        }
    }
    // The channel between two stamp connectors: a NetworkDelay, or none.
    let channel = |from: &Part,
                   output: &str,
                   to: &Part,
                   input: &str|
     -> Result<Option<&Part>, MomentsError> {
        if wired(from, output, to, input) {
            return Ok(None);
        }
        parts
            .iter()
            .find(|p| {
                p.identifier == NetworkDelay::IDENTIFIER
                    && wired(from, output, p, "in.stamp")
                    && wired(p, "out.stamp", to, input)
            })
            .map(Some)
            .ok_or_else(|| {
                refuse(format!(
                    "{}.{output} reaches {}.{input} neither directly nor through one NetworkDelay",
                    from.component.name, to.component.name
                ))
            })
    };
    let forward_part = channel(generator, "ctrl.stamp", compensator, "ctrl.stamp")?;
    let backward_part = channel(compensator, "meas.stamp", generator, "meas.stamp")?;

    let compensate = compensator.text("compensate") != Some("false");
    let horizon = compensator.count("N", &refuse)?;
    if compensate && horizon != design.horizon() {
        return Err(refuse(format!(
            "component {} has N = {horizon}, the generator {} N = {}: the model takes one horizon",
            compensator.component.name,
            generator.component.name,
            design.horizon()
        )));
    }
    if compensator.count("fallback", &refuse)? != 0 {
        return Err(refuse(format!(
            "component {}: fallback {} is not modelled: only 0, hold the last control",
            compensator.component.name,
            compensator.text("fallback").unwrap_or_default()
        )));
    }
    let forward = channel_delays(forward_part, "forward", &refuse)?;
    if !compensate && forward.probability_lost() > 0.0 {
        return Err(refuse(format!(
            "component {} does not compensate and the forward channel drops packets: the \
             applied packet's age is then unbounded",
            compensator.component.name
        )));
    }
    let f = design.feedback_delay();
    let backward = channel_delays(backward_part, "backward", &refuse)?;
    let longest = backward.longest();
    let lost = backward.probability_lost();
    let delays_seen = (0..=longest)
        .filter(|&k| backward.probability(k) > 0.0)
        .count();
    // Delays within f leave the generator's outputs those of f; one
    // constant delay is a constant age; else the age is a second chain,
    // followed to the age B beyond which a newest measurement has a chance
    // below MEASUREMENT_TAIL a sample (every packet of B - D + 1 samples
    // lost, D the longest delay).
    let (backward_delay, measurements) = if lost > 0.0 {
        let name = backward_part.map_or("", |p| p.component.name.as_str());
        if lost >= 1.0 {
            return Err(refuse(format!(
                "component {name}: every measurement is lost: the generator never measures"
            )));
        }
        let lost_samples = (MEASUREMENT_TAIL.ln() / lost.ln()).ceil();
        if lost_samples > MAX_LOST_SAMPLES as f64 {
            return Err(refuse(format!(
                "component {name}: a measurement is lost with probability {lost}: its age would \
                 have to be followed over {lost_samples} samples (at most {MAX_LOST_SAMPLES}) to \
                 leave out less than {MEASUREMENT_TAIL:e} a sample"
            )));
        }
        (longest.max(f) + lost_samples as usize, Some(backward))
    } else if longest <= f {
        (f, None)
    } else if delays_seen == 1 {
        (longest, None)
    } else {
        (longest, Some(backward))
    };
    let arx = arx_plant(plant, &refuse)?;
    let y0 = plant.coefficients("y0");
    if y0.iter().skip(1).any(|&y| y != 0.0) {
        return Err(refuse(format!(
            "component {}: only y0[0] is modelled (the earlier outputs start at 0)",
            plant.component.name
        )));
    }
    let period = generator.number("Ts", &refuse)?;
    for p in [compensator, plant]
        .into_iter()
        .chain(forward_part)
        .chain(backward_part)
    {
        if p.number("Ts", &refuse)? != period {
            return Err(refuse(format!(
                "component {} samples at Ts = {}, the generator at {period}: the loop has one Ts",
                p.component.name,
                p.text("Ts").unwrap_or_default()
            )));
        }
    }
    Ok(LoopSetup {
        seeded: parts
            .iter()
            .filter(|p| p.values.contains_key("seed"))
            .map(|p| p.component.name.clone())
            .collect(),
        generator: generator.component.name.clone(),
        compensator: compensator.component.name.clone(),
        plant_name: plant.component.name.clone(),
        preview: generator.count("preview", &refuse)?,
        compensate,
        forward,
        backward_delay,
        measurements,
        noise_std: plant.number("noiseStd", &refuse)?,
        y0: y0.first().copied().unwrap_or(0.0),
        period,
        plant: arx,
        design,
    })
}

/// The plant an ArxPlant part runs: its A, B and delay.
fn arx_plant(plant: &Part, refuse: &dyn Fn(String) -> MomentsError) -> Result<Plant, MomentsError> {
    let a = plant.coefficients("A");
    let b = plant.coefficients("B");
    let delay = plant.count("delay", refuse)?;
    if a.first().is_none_or(|&a0| a0 == 0.0 || !a0.is_finite())
        || b.is_empty()
        || a.iter().chain(&b).any(|x| !x.is_finite())
        || delay == 0
    {
        return Err(refuse(format!(
            "component {}: the plant needs finite A with A[0] != 0, B, and delay >= 1",
            plant.component.name
        )));
    }
    Ok(Plant {
        a: Poly::new(&a),
        b: Poly::new(&b),
        delay,
    })
}

/// The chance per sample of a newest measurement older than the ages the
/// analysis follows, when measurements are lost.
pub const MEASUREMENT_TAIL: f64 = 1e-12;

/// The most consecutive lost samples the measurement chain follows.
pub const MAX_LOST_SAMPLES: usize = 1000;

/// The delays of a channel part (none: a direct connection, delay 0):
/// uniform, or a trace file's empirical distribution; `which` names the
/// channel in an error.
fn channel_delays(
    part: Option<&Part>,
    which: &str,
    refuse: &dyn Fn(String) -> MomentsError,
) -> Result<DelayDistribution, MomentsError> {
    let Some(p) = part else {
        return DelayDistribution::uniform(0, 0, 0.0)
            .map_err(|e| refuse(format!("the {which} channel: {e}")));
    };
    let delays = match p.text("trace").filter(|t| !t.is_empty()) {
        Some(trace) => {
            let path = Path::new(trace);
            let path = if path.is_relative() {
                p.archive.path().join("resources").join(path)
            } else {
                path.to_path_buf()
            };
            let entries = match DelayLaw::read_trace(&path) {
                Ok(DelayLaw::Trace(entries)) => entries,
                Ok(DelayLaw::Uniform { .. }) => unreachable!("a trace reads as a trace"),
                Err(e) => return Err(refuse(format!("component {}: {e}", p.component.name))),
            };
            let delays: Vec<Option<usize>> =
                entries.iter().map(|e| e.map(|k| k as usize)).collect();
            DelayDistribution::empirical(&delays, p.number("dropProbability", refuse)?)
        }
        None => DelayDistribution::uniform(
            p.count("delayMin", refuse)?,
            p.count("delayMax", refuse)?,
            p.number("dropProbability", refuse)?,
        ),
    };
    delays.map_err(|e| refuse(format!("the {which} channel: {e}")))
}

/// The plant the ArxPlant `component` of `system` runs, from its model
/// description's start values and the system's bindings, for analyses of
/// the loop as wired.
pub fn wired_plant(
    system: &ssp::System,
    component: &ssp::Component,
) -> Result<Plant, MomentsError> {
    let (archive, description) =
        crate::fmu::unpacked(&component.source).map_err(MomentsError::Import)?;
    let part = Part {
        component,
        archive,
        identifier: description.co_simulation.model_identifier.clone(),
        values: parameter_values(component, &description),
    };
    let refuse = |problem: String| MomentsError::Refused {
        system: system.source.clone(),
        problem,
    };
    arx_plant(&part, &refuse)
}

/// The error `A - B` whose moments and expected sum of squares are
/// reported, as `harness sweep --error` defines it.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorSignal {
    /// The plant output y (true) or the applied control u (false).
    pub of_output: bool,
    pub subtrahend: Subtrahend,
}

/// B of the error: a number, or the reference input `lag` samples earlier
/// (its first value before sample `lag`).
#[derive(Clone, Debug, PartialEq)]
pub enum Subtrahend {
    Constant(f64),
    Reference { lag: usize },
}

impl ErrorSignal {
    /// Parses `A[:B]`: A is `PLANT.y` or `COMP.u`, B a number, `GEN.r` or
    /// `GEN.r@k`; none: `PLANT.y:GEN.r@preview`, the output against the
    /// reference it should follow.
    pub fn parse(text: Option<&str>, setup: &LoopSetup) -> Result<Self, String> {
        let Some(text) = text else {
            return Ok(ErrorSignal {
                of_output: true,
                subtrahend: Subtrahend::Reference { lag: setup.preview },
            });
        };
        let (a, b) = text.split_once(':').unwrap_or((text, "0"));
        let y = format!("{}.y", setup.plant_name);
        let u = format!("{}.u", setup.compensator);
        let of_output = match a.trim() {
            a if a == y => true,
            a if a == u => false,
            a => return Err(format!("--error '{text}': A is {y} or {u}, not '{a}'")),
        };
        let r = format!("{}.r", setup.generator);
        let b = b.trim();
        let subtrahend = if let Ok(x) = b.parse::<f64>() {
            Subtrahend::Constant(x)
        } else if b == r {
            Subtrahend::Reference { lag: 0 }
        } else if let Some(lag) = b.strip_prefix(&format!("{r}@")) {
            Subtrahend::Reference {
                lag: lag
                    .parse()
                    .map_err(|_| format!("--error '{text}': '{lag}' is not a number of samples"))?,
            }
        } else {
            return Err(format!(
                "--error '{text}': B is a number, {r} or {r}@k, not '{b}'"
            ));
        };
        Ok(ErrorSignal {
            of_output,
            subtrahend,
        })
    }

    /// B at each sample for the reference inputs `inputs`.
    fn values(&self, inputs: &[f64]) -> Vec<f64> {
        match self.subtrahend {
            Subtrahend::Constant(x) => vec![x; inputs.len()],
            Subtrahend::Reference { lag } => (0..inputs.len())
                .map(|n| if n >= lag { inputs[n - lag] } else { inputs[0] })
                .collect(),
        }
    }
}

/// The figures of one analysis.
#[derive(Clone, Debug)]
pub struct Report {
    /// The sample times.
    pub times: Vec<f64>,
    pub moments: Moments,
    /// Mean and standard deviation of the error at each sample.
    pub error_mean: Vec<f64>,
    pub error_std: Vec<f64>,
    /// Σ_t E[e(t)²] over the run.
    pub expected_sse: f64,
    pub radius: MeanSquareRadius,
    /// Var y(t) as t grows with the last reference held, for a noisy plant
    /// of a mean-square stable loop.
    pub stationary_variance: Option<f64>,
    pub states: usize,
    pub dimension: usize,
}

/// The reference input at each sample `0..samples` from `input` (the
/// column of `GEN.r`, or of the system input feeding it; the start value
/// 0 until its first row).
pub fn reference_inputs(
    system: &ssp::System,
    setup: &LoopSetup,
    input: Option<&Path>,
    samples: usize,
) -> Result<Vec<f64>, MomentsError> {
    let Some(path) = input else {
        return Ok(vec![0.0; samples]);
    };
    let file = InputFile::open(path).map_err(MomentsError::Input)?;
    let mut signals = file.signals().map_err(MomentsError::Input)?;
    let target = format!("{}.r", setup.generator);
    let feeds_r = |name: &str| {
        name == target
            || system.boundary.iter().any(|b| {
                b.system_connector == name && b.element == setup.generator && b.connector == "r"
            })
    };
    let mut column = None;
    for (j, name) in signals.columns().iter().enumerate() {
        if feeds_r(name) {
            column = Some(j);
        } else {
            return Err(MomentsError::Refused {
                system: system.source.clone(),
                problem: format!(
                    "{}: column '{name}': harness moments takes the reference {target} only",
                    path.display()
                ),
            });
        }
    }
    let mut value = 0.0;
    let mut inputs = Vec::with_capacity(samples);
    for n in 0..samples {
        let time = n as f64 * setup.period;
        if let Some(row) = signals
            .at(time, 1e-9 * setup.period)
            .map_err(MomentsError::Input)?
            && let Some(j) = column
        {
            value = row[j];
        }
        inputs.push(value);
    }
    Ok(inputs)
}

impl LoopSetup {
    /// The loop's exact model: ages up to N (every delay without
    /// compensation), the backward delay f.
    fn model(&self) -> (LoopModel, usize) {
        let oldest = self.oldest();
        let model = match &self.measurements {
            None => LoopModel::with_plant(
                &self.design,
                &self.plant,
                self.backward_delay,
                oldest,
                self.compensate,
            ),
            Some(_) => LoopModel::with_measurement_ages(
                &self.design,
                &self.plant,
                &self.measured_ages(),
                oldest,
                self.compensate,
            ),
        };
        (model, oldest)
    }

    /// The measurement ages with maps of their own: f up to the longest
    /// backward delay (an age within f maps like f).
    fn measured_ages(&self) -> Vec<usize> {
        (self.design.feedback_delay()..=self.backward_delay).collect()
    }

    /// The oldest age the compensator applies: N, or every delay without
    /// compensation.
    fn oldest(&self) -> usize {
        if self.compensate {
            self.design.horizon()
        } else {
            self.forward.longest()
        }
    }

    /// The chain's states, the state dimension and the bytes the analysis
    /// holds at once: the dense maps of each age (twice), and per state
    /// the larger of the recursion's two n x n matrices and the radius's
    /// packed iterates and Krylov space.
    pub fn footprint(&self) -> (usize, usize, u64) {
        let oldest = self.oldest();
        let packet_states = oldest.max(self.forward.longest()) + 2 + oldest;
        let (dim, measurement_states, maps) = match &self.measurements {
            None => (
                LoopModel::dimension(&self.design, &self.plant, self.backward_delay, oldest),
                1,
                1,
            ),
            Some(backward) => (
                LoopModel::dimension_with_windows(
                    &self.design,
                    &self.plant,
                    self.backward_delay,
                    oldest,
                ),
                2 * self.backward_delay.max(backward.longest()) + 2,
                self.measured_ages().len() as u64,
            ),
        };
        let states = packet_states * measurement_states;
        let square = (dim * dim * 8) as u64;
        let per_state = (KRYLOV_DIM as u64 + 5).div_ceil(2).max(2);
        let matrices = 2 * (oldest as u64 + 2) * maps + per_state * states as u64;
        (states, dim, square * matrices)
    }

    /// The exact moments over `inputs.len()` samples, the error `error`.
    pub fn analyse(&self, inputs: &[f64], error: &ErrorSignal) -> Report {
        let (model, oldest) = self.model();
        let noise_variance = (self.noise_std / self.plant.a.coeff(0)).powi(2);
        let x0 = model.initial_state(self.y0);
        let markov = match &self.measurements {
            None => MarkovLoop::new(&model, oldest, &self.forward, noise_variance, x0),
            Some(backward) => MarkovLoop::with_measurements(
                &model,
                oldest,
                &self.forward,
                backward,
                noise_variance,
                x0,
            ),
        };
        // One pass of the recursion: the run, then for a noisy plant of a
        // mean-square stable loop the reference held until the slowest
        // mode has decayed by 1e-12, where the variance is stationary.
        let radius = markov.mean_square_radius(RADIUS_TOLERANCE, 20);
        let settle = (12.0 * std::f64::consts::LN_10 / (-2.0 * radius.radius.ln())).ceil();
        let settles =
            self.noise_std > 0.0 && radius.radius < 1.0 && settle <= MAX_SETTLING_SAMPLES as f64;
        let mut held = inputs.to_vec();
        if settles {
            let last = held.last().copied().unwrap_or(0.0);
            held.resize(inputs.len() + settle as usize, last);
        }
        let references = reference_packets(&self.design, self.preview, &held);
        let mut moments = markov.moments(held.len(), &references);
        let stationary_variance = settles.then(|| moments.y_std().last().map_or(0.0, |s| s * s));
        moments.truncate(inputs.len());
        let (mean, square) = if error.of_output {
            (&moments.y_mean, &moments.y_square)
        } else {
            (&moments.u_mean, &moments.u_square)
        };
        let b = error.values(inputs);
        let error_mean: Vec<f64> = mean.iter().zip(&b).map(|(m, b)| m - b).collect();
        let expected_sse = square
            .iter()
            .zip(mean)
            .zip(&b)
            .map(|((s, m), b)| s - 2.0 * b * m + b * b)
            .sum();
        let error_std = if error.of_output {
            moments.y_std()
        } else {
            moments.u_std()
        };
        Report {
            times: (0..inputs.len()).map(|n| n as f64 * self.period).collect(),
            error_mean,
            error_std,
            expected_sse,
            radius,
            stationary_variance,
            states: markov.states(),
            dimension: model.dim(),
            moments,
        }
    }
}

/// The analysis of `system` as `harness moments` runs it: its loop, the
/// samples from 0 to the stop time (`stop_time`, else the system's) in
/// steps of Ts, the reference of `input`, the error `error` (`A[:B]`);
/// every bound checked before any work.
pub fn analyse_system(
    system: &ssp::System,
    input: Option<&Path>,
    stop_time: Option<f64>,
    error: Option<&str>,
) -> Result<(LoopSetup, Report), MomentsError> {
    let setup = loop_setup(system)?;
    let stop = match stop_time.or(system.stop_time) {
        Some(t) if t.is_finite() && t >= 0.0 => t,
        Some(t) => {
            return Err(MomentsError::Argument(format!(
                "stop time {}: the stop time must be a finite number >= 0",
                number(t)
            )));
        }
        None => {
            return Err(MomentsError::Argument(
                "the system has no stopTime: give a stop time".into(),
            ));
        }
    };
    let samples = (stop / setup.period + 1e-9).floor() + 1.0;
    if samples > MAX_SAMPLES as f64 {
        return Err(MomentsError::Argument(format!(
            "from 0 to {} in samples of Ts = {} makes {} samples, more than the {MAX_SAMPLES} \
             the analysis takes",
            number(stop),
            number(setup.period),
            number(samples),
        )));
    }
    let samples = samples as usize;
    let (states, dim, bytes) = setup.footprint();
    if bytes > MAX_MOMENT_BYTES {
        // Each sample maps every state's n x n moment through a shift map
        // (about 3 n² operations each, 1e9 a second).
        let seconds = 3.0 * (samples * states) as f64 * (dim * dim) as f64 / 1e9;
        return Err(MomentsError::Argument(format!(
            "the loop's model has {states} states of dimension {dim}: the analysis would hold \
             {} MiB (more than the {} MiB allowed) and take about {} s",
            bytes >> 20,
            MAX_MOMENT_BYTES >> 20,
            number(seconds.ceil())
        )));
    }
    let inputs = reference_inputs(system, &setup, input, samples)?;
    let error = ErrorSignal::parse(error, &setup).map_err(MomentsError::Argument)?;
    let report = setup.analyse(&inputs, &error);
    Ok((setup, report))
}

/// The plant output of `trials` runs of `system` from 0 to the report's
/// last sample, the reference of `input`, each run's random parameters
/// seeded as `harness sweep` seeds trial k (k = 0..trials).
pub fn monte_carlo_outputs(
    system: &ssp::System,
    setup: &LoopSetup,
    report: &Report,
    input: Option<&Path>,
    trials: usize,
) -> Result<Vec<Vec<f64>>, MomentsError> {
    let stop = report.times.last().copied().unwrap_or(0.0);
    let output = format!("{}.y", setup.plant_name);
    let seed = crate::npc::sweep_conventions()
        .seed
        .expect("the NPC FMUs are seeded");
    let options = crate::npc::with_conventions(crate::master::RunOptions {
        stop_time: Some(stop),
        step: Some(setup.period),
        input: input.map(Path::to_path_buf),
        record: Some(vec![output]),
        ..Default::default()
    });
    let failed = |trial: i64, e: &dyn fmt::Display| {
        MomentsError::Argument(format!("Monte Carlo run {trial} of the fan chart: {e}"))
    };
    // One plan, its FMUs opened once; each run overrides the seeds.
    let plan = crate::master::Plan::new(system, options).map_err(|e| failed(0, &e))?;
    let mut instances = crate::master::Instances::new();
    (0..trials as i64)
        .map(|trial| {
            let overrides = system
                .components
                .iter()
                .enumerate()
                .filter(|(_, c)| setup.seeded.contains(&c.name))
                .map(|(ci, c)| {
                    let value = ssp::Value::Integer((seed.derive)(trial, &c.name));
                    plan.override_value(ci, seed.parameter, value)
                })
                .collect::<Result<Vec<_>, String>>()
                .map_err(|e| failed(trial, &e))?;
            let mut table = crate::table::Table::new(plan.columns().to_vec());
            plan.run(&mut instances, &overrides, &mut table, None)
                .map_err(|e| failed(trial, &e))?;
            Ok(table.column(0))
        })
        .collect()
}
