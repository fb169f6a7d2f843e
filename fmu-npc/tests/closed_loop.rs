//! The paper's loop built from the four models, checked against the
//! delay-free nominal loop (Example 1) and against a direct simulation of the
//! same equations (Example 2).

mod common;

use common::{Channel, Example, LoopConfig, NpcLoop, pendulum, pendulum_loop};
use fmi_export::Variant;
use fmu_npc::generator::Design;
use fmu_npc::generator::rollout::{Histories, rollout};
use fmu_npc::poly::Poly;

const STEP_AT: i64 = 50;

/// The delay-free nominal loop of errata 9: (C A + D B) y(τ) = D B r(τ),
/// with r(τ) = 1 from `STEP_AT` on.
fn nominal_step_response(ex: &Example, steps: usize) -> Vec<f64> {
    let (a, b, c, d) = (
        Poly::new(&ex.a),
        Poly::new(&ex.b),
        Poly::new(&ex.c),
        Poly::new(&ex.d),
    );
    let char_poly = &(&c * &a) + &(&d * &b);
    let num = &d * &b;
    let mut y = vec![0.0f64; steps];
    for t in 0..steps {
        let mut acc = 0.0;
        for (k, nk) in num.coeffs().iter().enumerate() {
            if t as i64 - k as i64 >= STEP_AT {
                acc += nk;
            }
        }
        for k in 1..=char_poly.degree().min(t) {
            acc -= char_poly.coeff(k) * y[t - k];
        }
        y[t] = acc / char_poly.coeff(0);
    }
    y
}

fn assert_equal_to_delay_free(cfg: &LoopConfig, steps: usize) -> common::Trace {
    let preview = i64::from(cfg.preview);
    let trace = NpcLoop::new(cfg).run(steps, |t| if t + preview >= STEP_AT { 1.0 } else { 0.0 });
    let nominal = nominal_step_response(&cfg.plant, steps);
    for (t, (y, yn)) in trace.y.iter().zip(&nominal).enumerate() {
        assert!((y - yn).abs() <= 1e-9, "t={t}: y = {y}, delay-free {yn}");
    }
    // The step was tracked: the comparison is not between two zero signals.
    assert!(
        (trace.y[steps - 1] - 1.0).abs() < 1e-3,
        "final {}",
        trace.y[steps - 1]
    );
    trace
}

#[test]
fn example1_constant_25_step_delays_are_compensated_exactly() {
    let trace = assert_equal_to_delay_free(
        &LoopConfig::example1(Channel::constant(25), Channel::constant(25)),
        300,
    );
    assert!(trace.age[30..].iter().all(|&a| a == 25));
}

#[test]
fn example1_random_delays_up_to_25_are_compensated_exactly() {
    let forward = Channel {
        min: 0,
        max: 25,
        seed: 11,
    };
    let backward = Channel {
        min: 0,
        max: 25,
        seed: 12,
    };
    let trace = assert_equal_to_delay_free(&LoopConfig::example1(forward, backward), 300);
    let mut ages: Vec<i32> = trace.age[30..].to_vec();
    ages.sort_unstable();
    ages.dedup();
    assert!(ages.len() > 5, "the forward delays did vary: ages {ages:?}");
    assert!(trace.starved[30..].iter().all(|s| !s));
}

/// The loop of eq. (27) with constant delays k (forward) and f (backward),
/// simulated directly: the plant recursion, the generator by the rollout of
/// eqs. (3)-(8) on the measurements delivered f samples late, and the
/// compensator applying u(t | t-k).
fn direct_simulation(ex: &Example, k: usize, f: usize, horizon: usize, steps: usize) -> Vec<f64> {
    let design = Design::new(
        &ex.a,
        &ex.b,
        i64::from(ex.delay),
        &ex.c,
        &ex.d,
        horizon as i64,
        f as i64,
    )
    .unwrap();
    let d = ex.delay as usize;
    let mut y: Vec<f64> = Vec::new();
    let mut applied: Vec<f64> = Vec::new();
    let mut own: Vec<f64> = Vec::new();
    let mut packets: Vec<Vec<f64>> = Vec::new();
    let y_before = |y: &[f64], tau: i64| -> f64 {
        if tau >= 0 {
            y[tau as usize]
        } else {
            ex.y0.get((-tau) as usize).copied().unwrap_or(0.0)
        }
    };
    for t in 0..steps {
        let yt = if t == 0 {
            ex.y0[0]
        } else {
            let mut acc = 0.0;
            for (j, bj) in ex.b.iter().enumerate() {
                if t >= d + j {
                    acc += bj * applied[t - d - j];
                }
            }
            for (j, aj) in ex.a.iter().enumerate().skip(1) {
                acc -= aj * y_before(&y, t as i64 - j as i64);
            }
            acc / ex.a[0]
        };
        y.push(yt);
        let output = |tau: i64| if tau < 0 { 0.0 } else { y[tau as usize] };
        let control = |tau: i64| if tau < 0 { 0.0 } else { own[tau as usize] };
        let reference = |_: i64| 0.0;
        let packet = rollout(
            &design,
            t as i64,
            &Histories {
                output: &output,
                control: &control,
                reference: &reference,
            },
        );
        own.push(packet[0]);
        packets.push(packet);
        applied.push(if t >= k { packets[t - k][k] } else { 0.0 });
    }
    y
}

#[test]
fn example2_constant_delay_pairs_match_a_direct_simulation() {
    let steps = 120;
    for k in 0..=3usize {
        for f in 0..=3usize {
            let horizon = 4;
            let cfg = LoopConfig {
                plant: pendulum(),
                model: pendulum(),
                horizon: horizon as i32,
                feedback_delay: f as i32,
                preview: 1 + horizon as i32,
                forward: Channel::constant(k as i32),
                backward: Channel::constant(f as i32),
                compensate: true,
                variant: Variant::default(),
            };
            let trace = NpcLoop::new(&cfg).run(steps, |_| 0.0);
            let direct = direct_simulation(&pendulum(), k, f, horizon, steps);
            for (t, (a, b)) in trace.y.iter().zip(&direct).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1e-3),
                    "k={k} f={f} t={t}: FMUs {a}, direct {b}"
                );
            }
        }
    }
}

fn random(max: i32, seed: i32) -> Channel {
    Channel { min: 0, max, seed }
}

/// The decoupled twin of Example 1 gives the delay-free response, whether
/// the master reads and sets in dependency order or as a Jacobi master does:
/// at h = Ts with the control held (N = 28, f = 27, preview 29 for delays up
/// to 25 both ways) and at h = Ts/6 (the design unchanged).
#[test]
fn the_decoupled_loop_is_delay_free_under_a_jacobi_master_too() {
    for (hold, steps, design, youngest) in [(true, 1, (28, 27, 29), 3), (false, 6, (25, 25, 26), 0)]
    {
        let cfg = LoopConfig::example1(random(25, 11), random(25, 12)).decoupled(hold, steps);
        assert_eq!((cfg.horizon, cfg.feedback_delay, cfg.preview), design);
        let preview = i64::from(cfg.preview);
        let reference = |t: i64| if t + preview >= STEP_AT { 1.0 } else { 0.0 };
        let nominal = nominal_step_response(&cfg.plant, 300);
        let ordered = NpcLoop::new(&cfg).run_at(0, 300, steps, reference);
        let jacobi = NpcLoop::new(&cfg).jacobi().run_at(0, 300, steps, reference);
        for (t, (y, yn)) in ordered.y.iter().zip(&nominal).enumerate() {
            assert!(
                (y - yn).abs() <= 1e-9,
                "h = Ts/{steps}, t={t}: y = {y}, delay-free {yn}"
            );
        }
        assert!((ordered.y[299] - 1.0).abs() < 1e-3, "the step was tracked");
        assert_eq!(ordered.y, jacobi.y, "h = Ts/{steps}");
        assert_eq!(ordered.u, jacobi.u);
        assert_eq!(ordered.age, jacobi.age);
        // No packet is applied younger than the samples the timing adds.
        let applied = ordered.age.iter().filter(|&&a| a >= 0);
        assert_eq!(*applied.min().unwrap(), youngest, "h = Ts/{steps}");
    }
}

/// The same-sample loop is not the paper's loop under a Jacobi master: every
/// packet arrives one sample later per FMU, and with N = 0 (Example 1 without
/// delays) none is young enough to be applied.
#[test]
fn a_jacobi_master_breaks_the_same_sample_loop() {
    let cfg = LoopConfig {
        horizon: 0,
        feedback_delay: 0,
        ..LoopConfig::example1(Channel::constant(0), Channel::constant(0))
    };
    let ordered = assert_equal_to_delay_free(&cfg, 200);
    let jacobi = NpcLoop::new(&cfg)
        .jacobi()
        .run(200, |t| if t + 26 >= STEP_AT { 1.0 } else { 0.0 });
    assert!(ordered.y[199] > 0.99);
    assert!(jacobi.y.iter().all(|&y| y == 0.0), "{:?}", &jacobi.y[..60]);
    assert!(jacobi.starved[1..].iter().all(|&s| s));
}

/// With channel delays k forward and f backward the decoupled loop under a
/// Jacobi master is, sample for sample, the same-sample loop with the delays
/// the timing adds: none at h = Ts/6, k + 1 with the control held at
/// h = Ts/5, k + 3 and f + 2 at h = Ts. Here for Example 2 (whose loop is not
/// delay-free, and unstable with any added sample) with random and
/// constant delays.
#[test]
fn the_decoupled_loop_is_the_same_sample_loop_with_the_samples_it_adds() {
    let shifted = |c: Channel, by: i32| Channel {
        min: c.min + by,
        max: c.max + by,
        ..c
    };
    for (hold, steps) in [(false, 6), (false, 8), (true, 5), (true, 1)] {
        let settling = fmu_npc::timing::settling_steps(hold);
        let (a, b) = fmu_npc::timing::added_samples(hold, steps, settling).unwrap();
        for (forward, backward) in [
            (random(2, 3), random(1, 4)),
            (Channel::constant(2), Channel::constant(2)),
        ] {
            let cfg = pendulum_loop(2, 1, forward, backward);
            let same = LoopConfig {
                horizon: 2 + a,
                feedback_delay: 1 + b,
                preview: 3 + a,
                forward: shifted(forward, a),
                backward: shifted(backward, b),
                ..cfg.clone()
            };
            let expected = NpcLoop::new(&same).run(300, |_| 0.0);
            let got =
                NpcLoop::new(&cfg.decoupled(hold, steps))
                    .jacobi()
                    .run_at(0, 300, steps, |_| 0.0);
            assert_eq!(
                got.y, expected.y,
                "h = Ts/{steps}, hold {hold}, {forward:?} {backward:?}"
            );
            assert_eq!(got.u, expected.u);
            assert!(got.y.iter().any(|&y| y.abs() > 1e-3), "the loop moved");
        }
    }
}

/// A decoupled FMU made for k steps per sample refuses fewer.
#[test]
fn a_decoupled_fmu_refuses_fewer_steps_than_its_variant_needs() {
    let cfg = pendulum_loop(2, 1, Channel::constant(1), Channel::constant(1)).decoupled(false, 6);
    let mut l = NpcLoop::new(&cfg);
    let [plant, ..] = l.units();
    let refused = plant.fmu.do_step(0.0, 0.25);
    assert!(refused.is_err());
    let errors = plant.messages.errors();
    assert!(
        errors[0].contains("needs at least 6 communication steps per sample (h <= Ts/6)")
            && errors[0].ends_with("this step is Ts/4"),
        "{errors:?}"
    );
}

/// Held outputs keep, over the first sample, the values of the start, also
/// when no master read them before the first step (fmpy's does not).
#[test]
fn held_outputs_of_the_first_sample_are_those_of_the_start() {
    let cfg = pendulum_loop(2, 1, Channel::constant(0), Channel::constant(0)).decoupled(true, 5);
    let entry =
        fmi_export::registry::by_identifier(fmu_npc::models::MODELS, "NpcCompensator").unwrap();
    let mut read_first = common::Unit::varied(entry, "comp", &cfg.variant);
    let mut unread = common::Unit::varied(entry, "comp", &cfg.variant);
    for unit in [&mut read_first, &mut unread] {
        unit.initialize();
        unit.start();
    }
    let start = (read_first.integer("age"), read_first.boolean("starved"));
    assert_eq!(start, (-1, true));
    for unit in [&mut read_first, &mut unread] {
        unit.fmu.do_step(0.0, 0.2).unwrap();
        assert_eq!((unit.integer("age"), unit.boolean("starved")), start);
    }
}
