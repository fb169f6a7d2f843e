//! `harness design`: an NPC loop from a user's plant, its delay bounds and
//! a nominal controller (given, or placed), with the report a control
//! engineer checks before running it: the nominal poles, the constant-delay
//! criterion over the delays, the mean-square radius under random delays,
//! and the step response's overshoot and settling time.

use crate::fmu::VariableType;
use crate::ssp::{Component, Connection, Parameter, System, Value};
use crate::stability::ModelVerdict;
use fmu_npc::generator::Design;
use fmu_npc::generator::design::MAX_FEEDBACK_DELAY;
use fmu_npc::packet::MAX_HORIZON;
use fmu_npc::stability::exact::{LoopModel, Mode, Plant, reference_packets};
use fmu_npc::stability::switched::spectral_radius;
use fmu_npc::synthesis::{self, ArxModel, SynthesisError};
use nalgebra::Complex;
use std::fmt::{self, Write as _};
use std::path::Path;

/// The plant as the user has it.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantSpec {
    /// `G(s) = num / den`, descending powers of s, sampled with a hold.
    Continuous { num: Vec<f64>, den: Vec<f64> },
    /// `G(z) = num / den`, descending powers of z.
    Discrete { num: Vec<f64>, den: Vec<f64> },
}

/// The nominal controller: given, or placed.
#[derive(Clone, Debug, PartialEq)]
pub enum ControllerSpec {
    /// `C`, `D` in ascending powers of z^-1 (the generator's).
    Given { c: Vec<f64>, d: Vec<f64> },
    /// Closed-loop poles in z; the rest at the origin.
    Poles {
        poles: Vec<Complex<f64>>,
        integral: bool,
    },
    /// A dominant pair from a continuous bandwidth and damping.
    Bandwidth {
        bandwidth: f64,
        damping: f64,
        integral: bool,
    },
}

impl ControllerSpec {
    /// The one controller named among the options: `poles`, a
    /// `(bandwidth, damping)`, or a given `(C, D)`; an error when none or
    /// several are.
    pub fn choose(
        poles: Option<Vec<Complex<f64>>>,
        bandwidth: Option<(f64, f64)>,
        controller: Option<(Vec<f64>, Vec<f64>)>,
        integral: bool,
    ) -> Result<Self, DesignError> {
        match (poles, bandwidth, controller) {
            (Some(poles), None, None) => Ok(ControllerSpec::Poles { poles, integral }),
            (None, Some((bandwidth, damping)), None) => Ok(ControllerSpec::Bandwidth {
                bandwidth,
                damping,
                integral,
            }),
            (None, None, Some((c, d))) => Ok(ControllerSpec::Given { c, d }),
            (None, None, None) => Err(DesignError(
                "the controller: give poles, a bandwidth with a damping, or C and D".into(),
            )),
            _ => Err(DesignError(
                "the controller: poles, a bandwidth and a given C, D exclude each other".into(),
            )),
        }
    }
}

/// What to design.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSpec {
    pub plant: PlantSpec,
    /// The sample period Ts.
    pub period: f64,
    pub controller: ControllerSpec,
    /// The largest forward (controller to plant) network delay, samples.
    pub forward: usize,
    /// The largest backward (plant to controller) network delay, samples.
    pub backward: usize,
}

/// A design that cannot be made, naming the argument and the rule.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignError(pub String);

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DesignError {}

impl From<SynthesisError> for DesignError {
    fn from(e: SynthesisError) -> Self {
        DesignError(e.to_string())
    }
}

/// The designed loop and its checks.
#[derive(Clone, Debug)]
pub struct Designed {
    pub model: ArxModel,
    pub c: Vec<f64>,
    pub d: Vec<f64>,
    pub horizon: usize,
    pub feedback_delay: usize,
    pub preview: usize,
    pub period: f64,
    /// The roots of `C A + D B`, by modulus, largest first.
    pub nominal_poles: Vec<Complex<f64>>,
    /// Poles the placement put at the origin (0 when C, D were given).
    pub at_origin: usize,
    /// The exact loop's largest pole modulus for each constant forward
    /// delay `0..=N` (the backward delay f).
    pub constant_delays: Vec<f64>,
    /// The mean-square radius with forward delays uniform on `0..=N`.
    pub mean_square_radius: f64,
    /// The worst case over every sequence of forward delays in `0..=N`:
    /// bounds on the exact loop's joint spectral radius and the verdict
    /// they give (`harness stability --random N`).
    pub worst_case: ModelVerdict,
    /// The delay-free unit-step response y(t), t = 0, 1, ...
    pub step: Vec<f64>,
}

/// The samples the step response runs: until the slowest pole has decayed
/// to 1e-6, at most this many.
pub const MAX_STEP_SAMPLES: usize = 100_000;

/// Designs the loop of `spec`: the model, the controller, the horizon
/// `N = forward`, `feedbackDelay = backward` and `preview = d + N` (the
/// README's rules for exact compensation), checked by the generator's own
/// validation, and the report's figures.
pub fn design(spec: &DesignSpec) -> Result<Designed, DesignError> {
    if !(spec.period.is_finite() && spec.period > 0.0) {
        return Err(DesignError(format!(
            "ts: {} is not a positive sample period",
            spec.period
        )));
    }
    let model = match &spec.plant {
        PlantSpec::Continuous { num, den } => synthesis::zero_order_hold(num, den, spec.period)?,
        PlantSpec::Discrete { num, den } => synthesis::discrete(num, den)?,
    };
    if spec.forward > MAX_HORIZON {
        return Err(DesignError(format!(
            "fwd: {} exceeds {MAX_HORIZON}, the longest horizon N a packet holds",
            spec.forward
        )));
    }
    if spec.backward > MAX_FEEDBACK_DELAY {
        return Err(DesignError(format!(
            "bwd: {} exceeds {MAX_FEEDBACK_DELAY}, the generator's largest feedbackDelay",
            spec.backward
        )));
    }
    let (c, d, at_origin) = match &spec.controller {
        ControllerSpec::Given { c, d } => (c.clone(), d.clone(), 0),
        ControllerSpec::Poles { poles, integral } => {
            let p = synthesis::place(&model, poles, *integral)?;
            (p.c, p.d, p.at_origin)
        }
        ControllerSpec::Bandwidth {
            bandwidth,
            damping,
            integral,
        } => {
            let pair = synthesis::dominant_pair(*bandwidth, *damping, spec.period)?;
            let p = synthesis::place(&model, &pair, *integral)?;
            (p.c, p.d, p.at_origin)
        }
    };
    let (horizon, feedback_delay) = (spec.forward, spec.backward);
    let generator = Design::new(
        &model.a,
        &model.b,
        model.delay as i64,
        &c,
        &d,
        horizon as i64,
        feedback_delay as i64,
    )
    .map_err(|e| DesignError(format!("the designed generator: {e}")))?;
    let mut nominal_poles = synthesis::roots(&synthesis::characteristic_polynomial(&model, &c, &d));
    nominal_poles.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let plant = Plant::of(&generator);
    let loop_model = LoopModel::with_plant(&generator, &plant, feedback_delay, horizon, true);
    let constant_delays = (0..=horizon)
        .map(|k| spectral_radius(loop_model.matrix(Mode::Age(k))))
        .collect();
    let mean_square_radius =
        crate::stability::mean_square_radius(&generator, &plant, horizon, (0, 0)).radius;
    // Without the SDP bounds (seconds to minutes, and not in the Python
    // extension): the cycle and the quadratic-norm bound decide most designs.
    let (worst_case, _) =
        crate::stability::exact_verdict(&generator, &plant, horizon, (0, 0), false)
            .map_err(|e| DesignError(format!("the worst-case analysis: {e}")))?;
    let preview = model.delay + horizon;
    let slowest = nominal_poles.first().map_or(0.0, |p| p.norm());
    let samples = if slowest <= 0.0 {
        preview + 20
    } else if slowest < 1.0 {
        ((1e-6f64.ln() / slowest.ln()).ceil() as usize + preview + 20).min(MAX_STEP_SAMPLES)
    } else {
        MAX_STEP_SAMPLES.min(preview + 200)
    };
    let references = reference_packets(&generator, preview, &vec![1.0; samples]);
    let step = loop_model.simulate_with_reference(
        &loop_model.initial_state(0.0),
        &vec![Mode::Age(0); samples],
        &references,
    );
    Ok(Designed {
        model,
        c,
        d,
        horizon,
        feedback_delay,
        preview,
        period: spec.period,
        nominal_poles,
        at_origin,
        constant_delays,
        mean_square_radius,
        worst_case,
        step,
    })
}

impl Designed {
    /// The step response's final value, its overshoot above it (a
    /// fraction of it) and the time from the step after which it stays
    /// within 2 % of it. The generator's input at sample s stands for
    /// r(s + preview), so the reference steps at sample `preview`, where y
    /// starts to move.
    pub fn step_figures(&self) -> (f64, f64, f64) {
        let last = *self.step.last().unwrap_or(&0.0);
        let peak = self.step.iter().fold(f64::NEG_INFINITY, |m, &y| m.max(y));
        let overshoot = if last != 0.0 {
            ((peak - last) / last.abs()).max(0.0)
        } else {
            0.0
        };
        let outside = self
            .step
            .iter()
            .rposition(|y| (y - last).abs() > 0.02 * last.abs());
        let settled = outside.map_or(0, |k| k + 1).max(self.preview);
        let settling = (settled - self.preview) as f64 * self.period;
        (last, overshoot, settling)
    }

    /// The generator's parameters as `name = value` pairs.
    pub fn parameters(&self) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        for (name, values) in [
            ("A", &self.model.a),
            ("B", &self.model.b),
            ("C", &self.c),
            ("D", &self.d),
        ] {
            for (i, v) in values.iter().enumerate() {
                out.push((format!("{name}[{i}]"), *v));
            }
        }
        for (name, v) in [
            ("delay", self.model.delay),
            ("N", self.horizon),
            ("feedbackDelay", self.feedback_delay),
            ("preview", self.preview),
        ] {
            out.push((name.to_string(), v as f64));
        }
        out.push(("Ts".to_string(), self.period));
        out
    }

    /// The report, in words.
    pub fn report(&self) -> String {
        let mut text = String::new();
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.10}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            text,
            "plant model: A = [{}], B = [{}], delay d = {} (Ts = {})",
            list(&self.model.a),
            list(&self.model.b),
            self.model.delay,
            self.period
        );
        let _ = writeln!(
            text,
            "nominal controller C u(t) = D e(t + d): C = [{}], D = [{}]",
            list(&self.c),
            list(&self.d)
        );
        let _ = writeln!(
            text,
            "generator: N = {}, feedbackDelay = {}, preview = d + N = {}",
            self.horizon, self.feedback_delay, self.preview
        );
        let poles: Vec<String> = self
            .nominal_poles
            .iter()
            .map(|p| format!("{:.6}{:+.6}i (|z| = {:.6})", p.re, p.im, p.norm()))
            .collect();
        let _ = writeln!(
            text,
            "nominal closed-loop poles, the roots of C A + D B: {}",
            poles.join(", ")
        );
        if self.at_origin > 0 {
            let _ = writeln!(
                text,
                "  {} of them placed at the origin (fewer poles given than the controller places)",
                self.at_origin
            );
        }
        let worst = self
            .constant_delays
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, &m)| (k, m))
            .unwrap_or((0, 0.0));
        let _ = writeln!(
            text,
            "constant forward delays 0..={} (backward {}): largest pole modulus {:.6} at k = {}: {}",
            self.horizon,
            self.feedback_delay,
            worst.1,
            worst.0,
            if worst.1 < 1.0 { "stable" } else { "UNSTABLE" }
        );
        let _ = writeln!(
            text,
            "forward delays independent and uniform on 0..={}: mean-square radius {:.6}: {}",
            self.horizon,
            self.mean_square_radius,
            if self.mean_square_radius < 1.0 {
                "mean-square stable"
            } else {
                "not mean-square stable"
            }
        );
        let _ = writeln!(
            text,
            "any sequence of forward delays in 0..={} (the exact loop's joint spectral radius, \
             at least {:.6}; without the SDP bounds of harness stability --random): {}",
            self.horizon,
            self.worst_case.lower(),
            self.worst_case.verdict()
        );
        let (last, overshoot, settling) = self.step_figures();
        let _ = writeln!(
            text,
            "unit step (the delay-free loop, which NPC reproduces for delays within the design): \
             final value {last:.6}, overshoot {:.2} %, settling time (2 %) {settling:.4}",
            overshoot * 100.0
        );
        text
    }
}

/// The designed loop of eq. (27) as an SSP system over the FMUs in `fmus`
/// (`harness design --out`): the user's plant (`ContinuousPlant` with its
/// G(s) for a continuous plant, run it at a step Ts/k; `ArxPlant` with the
/// model for a discrete one), the compensator, both channels (delays
/// uniform on 0..=fwd, seed 1, and 0..=bwd, seed 2) and the generator, each
/// with its parameters; `gen.r` is left open for r(t + preview). The
/// default experiment runs the step response's samples.
pub fn loop_system(
    spec: &DesignSpec,
    designed: &Designed,
    fmus: &Path,
) -> Result<System, DesignError> {
    let indexed = |name: &str, coefficients: &[f64]| -> Vec<(String, f64)> {
        coefficients
            .iter()
            .enumerate()
            .map(|(i, &c)| (format!("{name}[{i}]"), c))
            .collect()
    };
    let named = |pairs: &[(&str, f64)]| -> Vec<(String, f64)> {
        pairs.iter().map(|&(n, v)| (n.to_string(), v)).collect()
    };
    let ts = spec.period;
    let plant = match &spec.plant {
        // The FMU takes ascending powers of s.
        PlantSpec::Continuous { num, den } => {
            let ascending = |p: &[f64]| p.iter().rev().copied().collect::<Vec<_>>();
            let mut p = indexed("num", &ascending(num));
            p.extend(indexed("den", &ascending(den)));
            ("ContinuousPlant", p)
        }
        PlantSpec::Discrete { .. } => {
            let mut p = indexed("A", &designed.model.a);
            p.extend(indexed("B", &designed.model.b));
            p.extend(named(&[("delay", designed.model.delay as f64), ("Ts", ts)]));
            ("ArxPlant", p)
        }
    };
    let channel = |delay_max: usize, seed: f64| {
        named(&[("Ts", ts), ("delayMax", delay_max as f64), ("seed", seed)])
    };
    let parts = [
        ("plant", plant.0, plant.1),
        (
            "comp",
            "NpcCompensator",
            named(&[("Ts", ts), ("N", designed.horizon as f64)]),
        ),
        ("bwd", "NetworkDelay", channel(designed.feedback_delay, 2.0)),
        ("fwd", "NetworkDelay", channel(designed.horizon, 1.0)),
        ("gen", "NpcGenerator", designed.parameters()),
    ];
    let mut components = Vec::new();
    let mut widths = (0, 0);
    for (name, model, given) in parts {
        let source = fmus.join(format!("{model}.fmu"));
        let description = crate::fmu::read_description(&source)
            .map_err(|e| DesignError(format!("--out: the {model} FMU: {e}")))?;
        let mut parameters = Vec::new();
        for (variable, x) in given {
            let Some(v) = description.variables.iter().find(|v| v.name == variable) else {
                return Err(DesignError(format!(
                    "--out: {} has no parameter {variable}: the design needs more than the \
                     model holds",
                    source.display()
                )));
            };
            let value = match v.ty {
                VariableType::Integer { .. } => Value::Integer(x as i32),
                _ => Value::Real(x),
            };
            parameters.push(Parameter {
                name: variable,
                value,
                line: 0,
            });
        }
        if model == "NpcCompensator" {
            let count = |prefix: &str| {
                description
                    .variables
                    .iter()
                    .filter(|v| v.name.starts_with(prefix))
                    .count()
            };
            widths = (count("ctrl.u["), count("meas.y["));
        }
        components.push(Component {
            name: name.into(),
            source_uri: format!("{model}.fmu"),
            source,
            connectors: Vec::new(),
            parameters,
            line: 0,
        });
    }
    let wire = |from: &str, output: String, to: &str, input: String| Connection {
        start_element: from.into(),
        start_connector: output,
        end_element: to.into(),
        end_connector: input,
        line: 0,
    };
    let mut connections = vec![
        wire("plant", "y".into(), "comp", "y".into()),
        wire("comp", "meas.stamp".into(), "bwd", "in.stamp".into()),
        wire("bwd", "out.stamp".into(), "gen", "meas.stamp".into()),
        wire("gen", "ctrl.stamp".into(), "fwd", "in.stamp".into()),
        wire("fwd", "out.stamp".into(), "comp", "ctrl.stamp".into()),
        wire("comp", "u".into(), "plant", "u".into()),
    ];
    for j in 0..widths.1 {
        connections.push(wire(
            "comp",
            format!("meas.y[{j}]"),
            "bwd",
            format!("in.x[{j}]"),
        ));
        connections.push(wire(
            "bwd",
            format!("out.x[{j}]"),
            "gen",
            format!("meas.y[{j}]"),
        ));
    }
    for i in 0..widths.0 {
        connections.push(wire(
            "gen",
            format!("ctrl.u[{i}]"),
            "fwd",
            format!("in.x[{i}]"),
        ));
        connections.push(wire(
            "fwd",
            format!("out.x[{i}]"),
            "comp",
            format!("ctrl.u[{i}]"),
        ));
    }
    Ok(System {
        name: "npc_loop".into(),
        document_name: "designed_loop".into(),
        source: fmus.join("designed_loop.ssd"),
        parameter_files: Vec::new(),
        components,
        connections,
        connectors: Vec::new(),
        boundary: Vec::new(),
        start_time: Some(0.0),
        stop_time: Some((designed.step.len().saturating_sub(1)) as f64 * spec.period),
        archive: None,
    })
}
