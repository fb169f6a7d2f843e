//! The paper's loop built from the four models, checked against the
//! delay-free nominal loop (Example 1) and against a direct simulation of the
//! same equations (Example 2).

mod common;

use common::{Channel, Example, LoopConfig, NpcLoop, Trace, pendulum, pendulum_loop};
use fmi_export::Timing;
use fmu_npc::generator::Design;
use fmu_npc::generator::rollout::{Histories, rollout};
use fmu_npc::poly::Poly;
use fmu_npc::timing::{BACKWARD_SAMPLES, FORWARD_SAMPLES};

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
    assert_loop_equal_to_delay_free(NpcLoop::new(cfg), cfg, steps)
}

/// As [`assert_equal_to_delay_free`], for the loop `l` of `cfg`.
fn assert_loop_equal_to_delay_free(mut l: NpcLoop, cfg: &LoopConfig, steps: usize) -> Trace {
    let preview = i64::from(cfg.preview);
    let trace = l.run(steps, |t| if t + preview >= STEP_AT { 1.0 } else { 0.0 });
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
                timing: Timing::SameSample,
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

/// The decoupled twin of Example 1 (N = 28, f = 27, preview 29 for delays
/// up to 25 both ways) gives the delay-free response, whether the master
/// reads and sets in dependency order or as a Jacobi master does.
#[test]
fn the_decoupled_loop_is_delay_free_under_a_jacobi_master_too() {
    let cfg = LoopConfig::example1(random(25, 11), random(25, 12)).decoupled();
    assert_eq!((cfg.horizon, cfg.feedback_delay, cfg.preview), (28, 27, 29));
    let ordered = assert_loop_equal_to_delay_free(NpcLoop::new(&cfg), &cfg, 300);
    let jacobi = assert_loop_equal_to_delay_free(NpcLoop::new(&cfg).jacobi(), &cfg, 300);
    assert_eq!(ordered.y, jacobi.y);
    assert_eq!(ordered.u, jacobi.u);
    assert_eq!(ordered.age, jacobi.age);
    // The packets really are older: no packet is applied younger than the
    // three samples the decoupled timing adds.
    let youngest = ordered.age.iter().filter(|&&a| a >= 0).min().unwrap();
    assert_eq!(*youngest, FORWARD_SAMPLES);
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

/// With channel delays k forward and f backward the decoupled loop is,
/// sample for sample, the same-sample loop with delays k + 3 and f + 2: here
/// for Example 2 with random delays, whose loop is not delay-free.
#[test]
fn the_decoupled_loop_is_the_same_sample_loop_with_older_packets() {
    for (forward, backward) in [
        (random(1, 3), random(2, 4)),
        (Channel::constant(2), Channel::constant(2)),
    ] {
        let same = pendulum_loop(
            2 + FORWARD_SAMPLES,
            1 + BACKWARD_SAMPLES,
            Channel {
                min: forward.min + FORWARD_SAMPLES,
                max: forward.max + FORWARD_SAMPLES,
                ..forward
            },
            Channel {
                min: backward.min + BACKWARD_SAMPLES,
                max: backward.max + BACKWARD_SAMPLES,
                ..backward
            },
        );
        let decoupled = pendulum_loop(2, 1, forward, backward).decoupled();
        let expected = NpcLoop::new(&same).run(300, |_| 0.0);
        let got = NpcLoop::new(&decoupled).jacobi().run(300, |_| 0.0);
        assert_eq!(got.y, expected.y, "{forward:?} {backward:?}");
        assert_eq!(got.u, expected.u);
        assert!(got.y.iter().any(|&y| y.abs() > 1e-3), "the loop moved");
    }
}
