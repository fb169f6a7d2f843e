//! The communication step (docs/semantics.md, "Time"), for every model of
//! the registry: a sampled model at h = Ts/k samples at every k-th point and
//! holds its outputs in between, at h = k·Ts runs k samples per step with
//! the inputs held, and refuses any other step; a continuous-time model
//! takes any step.

mod common;

use common::{Channel, LoopConfig, NpcLoop, Unit};
use fmi_export::ModelEntry;
use fmi_export::fmi2::StatusKind;
use fmi_export::variables::{Causality, Kind};
use fmu_npc::models::MODELS;

/// The Real and Integer inputs and the Real, Integer and Boolean outputs of
/// a model.
struct Ports {
    inputs: Vec<u32>,
    integer_inputs: Vec<u32>,
    reals: Vec<u32>,
    integers: Vec<u32>,
    booleans: Vec<u32>,
}

fn ports(unit: &Unit) -> Ports {
    let of = |kind, causality| -> Vec<u32> {
        unit.table
            .variables()
            .iter()
            .filter(|v| v.kind == kind && v.causality == causality)
            .map(|v| v.value_reference)
            .collect()
    };
    Ports {
        inputs: of(Kind::Real, Causality::Input),
        integer_inputs: of(Kind::Integer, Causality::Input),
        reals: of(Kind::Real, Causality::Output),
        integers: of(Kind::Integer, Causality::Output),
        booleans: of(Kind::Boolean, Causality::Output),
    }
}

/// Every output, as numbers.
fn outputs(unit: &mut Unit, p: &Ports) -> Vec<f64> {
    let mut reals = vec![0.0; p.reals.len()];
    let mut integers = vec![0; p.integers.len()];
    let mut booleans = vec![0; p.booleans.len()];
    unit.fmu.get_real(&p.reals, &mut reals).unwrap();
    unit.fmu.get_integer(&p.integers, &mut integers).unwrap();
    unit.fmu.get_boolean(&p.booleans, &mut booleans).unwrap();
    reals
        .into_iter()
        .chain(integers.into_iter().map(f64::from))
        .chain(booleans.into_iter().map(f64::from))
        .collect()
}

/// Sets the inputs for communication point n (new values at every point:
/// the Integer ones, such as stamps, n).
fn set_inputs(unit: &mut Unit, p: &Ports, n: u32) {
    let reals: Vec<f64> = (0..p.inputs.len())
        .map(|i| (f64::from(n) * 0.37 + i as f64).sin())
        .collect();
    let integers = vec![n as i32; p.integer_inputs.len()];
    unit.fmu.set_real(&p.inputs, &reals).unwrap();
    unit.fmu.set_integer(&p.integer_inputs, &integers).unwrap();
}

fn started(model: &ModelEntry) -> Unit {
    let mut unit = Unit::of(model, model.identifier);
    unit.initialize();
    unit.start();
    unit
}

/// Outputs at every point of `points` steps of size h, the inputs of point
/// `input_point(n)` set at point n.
fn run(model: &ModelEntry, h: f64, points: u32, input_point: impl Fn(u32) -> u32) -> Vec<Vec<f64>> {
    let mut unit = started(model);
    let p = ports(&unit);
    (0..points)
        .map(|n| {
            set_inputs(&mut unit, &p, input_point(n));
            let seen = outputs(&mut unit, &p);
            unit.fmu.do_step(f64::from(n) * h, h).unwrap();
            seen
        })
        .collect()
}

fn sampled() -> impl Iterator<Item = &'static ModelEntry> {
    MODELS
        .iter()
        .filter(|m| (m.table)().sample_period().is_some())
}

#[test]
fn at_ts_over_k_every_sampled_model_samples_every_kth_point_and_holds_between() {
    for model in sampled() {
        let ts = (model.table)().default_step();
        let k = 3;
        let once = run(model, ts, 12, |n| k * n);
        let sub = run(model, ts / f64::from(k), 12 * k, |n| n);
        for (n, seen) in sub.iter().enumerate() {
            let sample = n / k as usize;
            assert_eq!(seen, &once[sample], "{} point {n}", model.identifier);
        }
        // Where an output follows the inputs, they moved it, so holding it
        // was visible. (ArxPlant's output stays 0 with its start parameters;
        // example_1_at_ts_over_k_is_example_1_at_ts covers it.)
        let follows_inputs = (model.table)()
            .variables()
            .iter()
            .any(|v| !v.depends_on.is_empty());
        assert!(
            !follows_inputs || once.windows(2).any(|w| w[0] != w[1]),
            "{}",
            model.identifier
        );
    }
}

#[test]
fn at_k_ts_one_step_runs_k_samples_with_the_inputs_held() {
    for model in sampled() {
        let ts = (model.table)().default_step();
        let k = 4;
        let once = run(model, ts, 12 * k, |n| n / k);
        let multi = run(model, f64::from(k) * ts, 12, |n| n);
        for (n, seen) in multi.iter().enumerate() {
            assert_eq!(
                seen,
                &once[n * k as usize],
                "{} point {n}",
                model.identifier
            );
        }
    }
}

#[test]
fn a_step_of_neither_kind_is_refused_naming_ts_and_the_nearest_steps() {
    for model in sampled() {
        let ts = (model.table)().default_step();
        let mut unit = started(model);
        assert!(unit.fmu.do_step(0.0, 0.3 * ts).is_err());
        let errors = unit.messages.errors();
        assert_eq!(
            errors,
            [format!(
                "fmi2DoStep: communicationStepSize = {} does not fit the sample period Ts = \
                 {ts}: the step must be Ts/k (a sample at every k-th communication point, the \
                 outputs held in between) or k·Ts (k samples per step, the inputs held), k a \
                 whole number from 1 to 1000000, to 1e-9 relative; the nearest are {} and {}",
                0.3 * ts,
                ts / 4.0,
                ts / 3.0
            )],
            "{}",
            model.identifier
        );
    }
}

#[test]
fn a_step_that_varies_is_refused_and_the_clock_reports_the_points() {
    for model in sampled() {
        let ts = (model.table)().default_step();
        let mut unit = started(model);
        for n in 0..5 {
            unit.fmu.do_step(f64::from(n) * ts / 2.0, ts / 2.0).unwrap();
        }
        let time = unit
            .fmu
            .real_status(StatusKind::LastSuccessfulTime)
            .unwrap();
        assert_eq!(time, 2.5 * ts, "{}", model.identifier);
        assert!(unit.fmu.do_step(time, ts).is_err());
        assert!(
            unit.messages.errors()[0].contains("differs from"),
            "{}: {:?}",
            model.identifier,
            unit.messages.errors()
        );
    }
}

#[test]
fn a_continuous_time_model_takes_steps_of_any_size() {
    for model in MODELS
        .iter()
        .filter(|m| (m.table)().sample_period().is_none())
    {
        let mut unit = started(model);
        let mut time = 0.0;
        for h in [0.3, 0.01, 1.7, 0.125] {
            unit.fmu.do_step(time, h).unwrap();
            time += h;
        }
        let reached = unit
            .fmu
            .real_status(StatusKind::LastSuccessfulTime)
            .unwrap();
        assert_eq!(reached, time, "{}", model.identifier);
    }
}

/// The paper's loop, with the NPC FMUs and the ARX plant at a step of Ts/k,
/// is the loop at Ts, bit for bit.
#[test]
fn example_1_at_ts_over_k_is_example_1_at_ts() {
    let config = LoopConfig::example1(Channel::uniform(25, 1), Channel::uniform(25, 2));
    let reference = |t: i64| if t >= 30 { 1.0 } else { 0.0 };
    let once = NpcLoop::new(&config).run(150, reference);
    assert!(once.y.iter().any(|&y| y > 0.5), "the loop tracked the step");
    for k in [2, 10] {
        let sub = NpcLoop::new(&config).run_at(0, 150, k, reference);
        assert_eq!(sub.y, once.y, "k = {k}");
        assert_eq!(sub.u, once.u, "k = {k}");
        assert_eq!(sub.age, once.age, "k = {k}");
        assert_eq!(sub.starved, once.starved, "k = {k}");
    }
}
