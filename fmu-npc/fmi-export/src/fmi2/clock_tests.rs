//! The clock of [`crate::core`] through the FMI 2.0 instance, with the test
//! models: Counter (Ts = 1; u = 1, y = 2, echo = 3, samples = 4) and
//! Integrator (gain = 0, limit = 1, u = 2, y = 3).

use super::{Fmu, Instance, StatusKind};
use crate::log::{LogStatus, Logger};
use crate::model::{Environment, Model};
use crate::test_model::{Counter, Integrator};
use crate::variant::{Timing, Variant};
use std::sync::{Arc, Mutex};

#[derive(Clone, Default)]
struct Log(Arc<Mutex<Vec<(LogStatus, String)>>>);

impl Logger for Log {
    fn log(&self, status: LogStatus, _: &str, message: &str) {
        self.0.lock().unwrap().push((status, message.to_string()));
    }
}

impl Log {
    fn errors(&self) -> Vec<String> {
        let log = self.0.lock().unwrap();
        let errors = log.iter().filter(|(s, _)| *s == LogStatus::Error);
        errors.map(|(_, m)| m.clone()).collect()
    }
    fn events(&self) -> Vec<String> {
        let log = self.0.lock().unwrap();
        let events = log.iter().filter(|(s, _)| *s == LogStatus::Ok);
        events.map(|(_, m)| m.clone()).collect()
    }
}

fn started<M: Model>(start_time: f64) -> (Instance<M>, Log) {
    let log = Log::default();
    let mut i = Instance::<M>::new("i", Box::new(log.clone()), false, Environment::default());
    i.setup_experiment(start_time, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    (i, log)
}

/// (y, echo, samples) of the Counter.
fn counter_outputs(i: &mut Instance<Counter>) -> (f64, f64, i32) {
    let mut reals = [0.0; 2];
    let mut samples = [0];
    i.get_real(&[2, 3], &mut reals).unwrap();
    i.get_integer(&[4], &mut samples).unwrap();
    (reals[0], reals[1], samples[0])
}

fn last_time<M: Model>(i: &mut Instance<M>) -> f64 {
    i.real_status(StatusKind::LastSuccessfulTime).unwrap()
}

#[test]
fn a_step_of_ts_over_k_samples_at_every_kth_point_and_holds_between() {
    let (mut i, _) = started::<Counter>(0.0);
    let h = 0.25;
    // The inputs at the sample points 0, 4, 8, ...
    let mut sampled = Vec::new();
    for n in 0..12 {
        // A new input at every point: only those at sample points count.
        let u = f64::from(n) + 1.0;
        i.set_real(&[1], &[u]).unwrap();
        if n % 4 == 0 {
            sampled.push(u);
        }
        // At sample s = n / 4 the outputs are those of that sample, from
        // its input (echo) and the inputs of the samples before (y).
        let s = sampled.len() - 1;
        let (y, echo, samples) = counter_outputs(&mut i);
        assert_eq!(samples as usize, s, "point {n}");
        assert_eq!(echo, sampled[s], "point {n}: held since the sample");
        assert_eq!(y, sampled[..s].iter().sum::<f64>(), "point {n}");
        i.do_step(f64::from(n) * h, h).unwrap();
        assert_eq!(last_time(&mut i), f64::from(n + 1) * h);
    }
    // Point 12 is sample 3: its input is the one last set, at point 11.
    assert_eq!(counter_outputs(&mut i), (1.0 + 5.0 + 9.0, 12.0, 3));
}

#[test]
fn the_inputs_last_set_before_a_sample_point_are_its_inputs() {
    let (mut i, _) = started::<Counter>(0.0);
    i.do_step(0.0, 0.5).unwrap();
    // Set between samples, not again at the next sample point.
    i.set_real(&[1], &[7.0]).unwrap();
    assert_eq!(counter_outputs(&mut i), (0.0, 0.0, 0), "sample 0's, held");
    i.do_step(0.5, 0.5).unwrap();
    assert_eq!(counter_outputs(&mut i), (0.0, 7.0, 1));
    i.do_step(1.0, 0.5).unwrap();
    i.do_step(1.5, 0.5).unwrap();
    assert_eq!(counter_outputs(&mut i), (7.0, 7.0, 2));
}

#[test]
fn a_step_of_k_ts_runs_k_samples_with_the_inputs_held() {
    let (mut i, log) = started::<Counter>(0.0);
    i.set_debug_logging(true, &["logEvents"]).unwrap();
    i.set_real(&[1], &[-2.0]).unwrap();
    assert_eq!(counter_outputs(&mut i), (0.0, -2.0, 0));
    i.do_step(0.0, 3.0).unwrap();
    assert_eq!(counter_outputs(&mut i), (-6.0, -2.0, 3));
    i.set_real(&[1], &[1.0]).unwrap();
    i.do_step(3.0, 3.0).unwrap();
    assert_eq!(counter_outputs(&mut i), (-3.0, 1.0, 6));
    assert_eq!(last_time(&mut i), 6.0);
    let events: Vec<String> = log
        .events()
        .into_iter()
        .filter(|e| e.contains("negative"))
        .collect();
    assert_eq!(
        events,
        [
            "sample 0: negative input -2",
            "sample 1: negative input -2",
            "sample 2: negative input -2"
        ]
    );
}

#[test]
fn a_step_that_fits_no_ratio_fails_at_the_first_step_naming_ts() {
    for h in [0.3, 1.5, 0.0, -1.0, f64::NAN] {
        let (mut i, log) = started::<Counter>(0.0);
        assert!(i.do_step(0.0, h).is_err(), "{h}");
        let errors = log.errors();
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(
            errors[0].starts_with(&format!("fmi2DoStep: communicationStepSize = {h}")),
            "{errors:?}"
        );
        if h > 0.0 {
            assert!(errors[0].contains("sample period Ts = 1"), "{errors:?}");
            assert!(
                errors[0].contains("Ts/k") && errors[0].contains("nearest"),
                "{errors:?}"
            );
        }
        // Nothing happened: after fmi2Reset the instance starts afresh.
        i.reset().unwrap();
    }
}

#[test]
fn a_varying_step_is_refused() {
    let (mut i, log) = started::<Counter>(0.0);
    i.do_step(0.0, 0.5).unwrap();
    assert!(i.do_step(0.5, 0.25).is_err());
    let errors = log.errors();
    assert!(
        errors[0].starts_with(
            "fmi2DoStep: communicationStepSize = 0.25 differs from 0.5, the step of the \
             first fmi2DoStep"
        ),
        "{errors:?}"
    );
    // A step that differs only by rounding is the same step.
    let (mut i, _) = started::<Counter>(0.0);
    let times = [0.0, 0.1, 0.2, 0.30000000000000004, 0.4];
    for w in times.windows(2) {
        i.do_step(w[0], w[1] - w[0]).unwrap();
    }
    assert_eq!(last_time(&mut i), 0.4);
}

#[test]
fn the_communication_point_must_be_the_fmus_time() {
    let (mut i, log) = started::<Counter>(0.0);
    i.do_step(0.0, 0.25).unwrap();
    assert!(i.do_step(0.5, 0.25).is_err());
    assert!(
        log.errors()[0]
            .starts_with("fmi2DoStep: currentCommunicationPoint = 0.5 is not the FMU's time 0.25"),
        "{:?}",
        log.errors()
    );
}

#[test]
fn samples_are_counted_from_a_start_time_off_the_ts_grid() {
    let (mut i, _) = started::<Counter>(0.3);
    assert_eq!(last_time(&mut i), 0.3);
    for n in 0..4 {
        i.set_real(&[1], &[1.0]).unwrap();
        i.do_step(0.3 + f64::from(n) * 0.5, 0.5).unwrap();
    }
    // Samples at 0.3 and 1.3; the FMU is at 2.3, sample 2.
    assert_eq!(counter_outputs(&mut i), (2.0, 1.0, 2));
    assert!((last_time(&mut i) - 2.3).abs() < 1e-15);
    assert!(i.do_step(2.0, 0.5).is_err(), "not the FMU's time");
}

/// The Counter's outputs at points `from..to` of step h, with inputs n + 1.
fn run(i: &mut Instance<Counter>, h: f64, from: i32, to: i32) -> Vec<(f64, f64, i32)> {
    (from..to)
        .map(|n| {
            i.set_real(&[1], &[f64::from(n) + 1.0]).unwrap();
            let outputs = counter_outputs(i);
            i.do_step(f64::from(n) * h, h).unwrap();
            outputs
        })
        .collect()
}

#[test]
fn a_state_taken_between_samples_continues_between_samples() {
    let h = 0.25;
    let (mut i, _) = started::<Counter>(0.0);
    run(&mut i, h, 0, 6);
    let state = i.get_state().unwrap();
    let bytes = i
        .serialize_state(crate::fmi2::Function::SerializeFMUstate, state.as_ref())
        .unwrap();
    let first = run(&mut i, h, 6, 14);
    i.set_state(state.as_ref()).unwrap();
    assert_eq!(run(&mut i, h, 6, 14), first);
    assert_eq!(last_time(&mut i), 14.0 * h);

    let (mut copy, log) = started::<Counter>(0.0);
    let restored = copy.deserialize_state(&bytes).unwrap();
    copy.set_state(restored.as_ref()).unwrap();
    assert_eq!(run(&mut copy, h, 6, 14), first);
    // The restored state kept the first step's size.
    assert!(copy.do_step(14.0 * h, 2.0 * h).is_err());
    assert!(
        log.errors()[0].contains("differs from 0.25"),
        "{:?}",
        log.errors()
    );
}

fn decoupled<M: Model>() -> (Instance<M>, Log) {
    let log = Log::default();
    let variant = Variant::with_timing(Timing::Decoupled);
    let mut i = Instance::<M>::varied(
        "i",
        Box::new(log.clone()),
        false,
        Environment::default(),
        &variant,
    )
    .unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    (i, log)
}

#[test]
fn decoupled_outputs_follow_no_input_of_their_communication_point() {
    let (mut i, _) = decoupled::<Counter>();
    // Initialization: the echo is idle, whatever the input.
    i.set_real(&[1], &[5.0]).unwrap();
    assert_eq!(counter_outputs(&mut i), (0.0, 0.0, 0));
    i.exit_initialization_mode().unwrap();
    let mut inputs = Vec::new();
    for n in 0..6 {
        let u = f64::from(n) + 1.0;
        let before = counter_outputs(&mut i);
        i.set_real(&[1], &[u]).unwrap();
        assert_eq!(
            counter_outputs(&mut i),
            before,
            "point {n}: the set changed nothing"
        );
        // The first step takes the input's start value, 0.
        inputs.push(if n == 0 { 0.0 } else { u });
        let (y, echo, samples) = before;
        let committed = &inputs[..n as usize];
        assert_eq!(samples as usize, committed.len(), "point {n}");
        assert_eq!(y, committed.iter().sum::<f64>(), "point {n}");
        assert_eq!(
            echo,
            committed.last().copied().unwrap_or(0.0),
            "point {n}: delayed"
        );
        i.do_step(f64::from(n), 1.0).unwrap();
    }
}

/// Two Counters in a loop (a.echo -> b.u, b.y -> a.u): in the decoupled
/// timing a Jacobi master and one that reads and sets in turn agree.
#[test]
fn decoupled_counters_give_one_answer_whatever_the_order() {
    let run = |jacobi: bool| {
        let (mut a, _) = decoupled::<Counter>();
        let (mut b, _) = decoupled::<Counter>();
        a.exit_initialization_mode().unwrap();
        b.exit_initialization_mode().unwrap();
        let mut trace = Vec::new();
        for n in 0..8 {
            let (_, echo, _) = counter_outputs(&mut a);
            if jacobi {
                let (y, _, _) = counter_outputs(&mut b);
                b.set_real(&[1], &[echo + 1.0]).unwrap();
                a.set_real(&[1], &[y]).unwrap();
            } else {
                b.set_real(&[1], &[echo + 1.0]).unwrap();
                let (y, _, _) = counter_outputs(&mut b);
                a.set_real(&[1], &[y]).unwrap();
            }
            trace.push((counter_outputs(&mut a), counter_outputs(&mut b)));
            a.do_step(f64::from(n), 1.0).unwrap();
            b.do_step(f64::from(n), 1.0).unwrap();
        }
        trace
    };
    let jacobi = run(true);
    assert_eq!(jacobi, run(false));
    assert!(
        jacobi.last().unwrap().1.0 > 0.0,
        "the loop moved: {jacobi:?}"
    );
}

#[test]
fn decoupled_samples_are_committed_at_the_last_point_of_their_span() {
    let (mut i, _) = decoupled::<Counter>();
    i.exit_initialization_mode().unwrap();
    let h = 0.5;
    let mut seen = Vec::new();
    for n in 0..6 {
        seen.push(counter_outputs(&mut i));
        i.set_real(&[1], &[10.0 + f64::from(n)]).unwrap();
        i.do_step(f64::from(n) * h, h).unwrap();
    }
    // Points 0, 1 are sample 0, committed from point 1 with u = 11 (the
    // value set at point 0 gives way to the start value, 0); the echo is
    // the input of the point before.
    assert_eq!(
        seen,
        [
            (0.0, 0.0, 0),
            (0.0, 0.0, 0),
            (11.0, 11.0, 1),
            (11.0, 12.0, 1),
            (24.0, 13.0, 2),
            (24.0, 14.0, 2)
        ]
    );
    // h = 3 Ts: the first step's three samples all take the start input,
    // which replaces the value set.
    let (mut i, _) = decoupled::<Counter>();
    i.exit_initialization_mode().unwrap();
    i.set_real(&[1], &[7.0]).unwrap();
    i.do_step(0.0, 3.0).unwrap();
    assert_eq!(counter_outputs(&mut i), (0.0, 0.0, 3));
    let mut u = [f64::NAN];
    i.get_real(&[1], &mut u).unwrap();
    assert_eq!(u, [0.0]);
    i.set_real(&[1], &[7.0]).unwrap();
    i.do_step(3.0, 3.0).unwrap();
    assert_eq!(counter_outputs(&mut i), (21.0, 7.0, 6));
}

#[test]
fn a_decoupled_state_restores_its_frozen_outputs() {
    let (mut i, _) = decoupled::<Counter>();
    i.exit_initialization_mode().unwrap();
    run(&mut i, 1.0, 0, 3);
    let state = i.get_state().unwrap();
    let first = run(&mut i, 1.0, 3, 7);
    i.set_state(state.as_ref()).unwrap();
    assert_eq!(run(&mut i, 1.0, 3, 7), first);
    i.reset().unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    assert_eq!(counter_outputs(&mut i), (0.0, 0.0, 0));
}

#[test]
fn continuous_time_takes_any_step_and_reports_what_advance_refuses() {
    let (mut i, log) = started::<Integrator>(1.0);
    i.set_debug_logging(true, &["logEvents"]).unwrap();
    let mut y = [0.0];
    let mut time = 1.0;
    let mut long_step_at = 0.0;
    for (u, h) in [(2.0, 0.1), (-1.0, 0.25), (4.0, 0.05), (1.0, 2.0)] {
        i.set_real(&[2], &[u]).unwrap();
        i.do_step(time, h).unwrap();
        long_step_at = time;
        time += h;
    }
    i.get_real(&[3], &mut y).unwrap();
    assert!((y[0] - (0.2 - 0.25 + 0.2 + 2.0)).abs() < 1e-15, "{y:?}");
    assert_eq!(last_time(&mut i), time);
    assert_eq!(
        log.events(),
        [format!("time {long_step_at}: a long step of 2 s")]
    );
    i.set_real(&[2], &[1e3]).unwrap();
    assert!(i.do_step(time, 1.0).is_err());
    assert_eq!(
        log.errors(),
        ["fmi2DoStep: y = 1002.15 would exceed the limit 100"]
    );
    let mut after = [0.0];
    i.get_real(&[3], &mut after).unwrap();
    assert_eq!(after, y, "the refused step changed nothing");
}
