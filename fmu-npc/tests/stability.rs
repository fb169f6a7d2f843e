//! The stability criteria of Section 3 against the loop of the four FMUs.
//!
//! Growth rates are measured on the simulated output y by a Prony fit
//! on a late window: `y(t) = c y(t-1)` when the criterion's dominant root is
//! real, `y(t) = c1 y(t-1) + c2 y(t-2)` (rate `sqrt(-c2)`) when it is a
//! complex pair. The window starts once the next distinct root modulus ρ2
//! has fallen by e^-30 against the dominant ρ1, `t1 = 30 / ln(ρ1/ρ2)`, so
//! the fit sees one mode; the criterion gives only where to look, the rate
//! comes from the simulation.

mod common;

use common::{Channel, LoopConfig, NpcLoop, Trace, pendulum_loop};
use fmu_npc::generator::Design;
use fmu_npc::generator::examples::{dc_motor, pendulum};
use fmu_npc::stability::exact::{LoopModel, Mode, Plant, reference_packets};
use fmu_npc::stability::grid::polynomial_roots;
use fmu_npc::stability::markov::{DelayDistribution, MarkovLoop, Moments};
use fmu_npc::stability::switched::spectral_radius;
use fmu_npc::stability::{DelayPolynomials, largest_root_modulus};
use nalgebra::Complex;

fn pendulum_design(horizon: usize, f: usize) -> Design {
    pendulum(horizon as i64, f as i64)
}

/// The dominant root and the next distinct root modulus.
fn dominant(roots: &[Complex<f64>]) -> (Complex<f64>, f64) {
    let mut sorted = roots.to_vec();
    sorted.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let first = sorted[0];
    let next = sorted
        .iter()
        .map(|z| z.norm())
        .find(|&m| m < first.norm() * (1.0 - 1e-6))
        .unwrap_or(0.0);
    (first, next)
}

/// The Prony estimate of the growth rate of `y[from..to]`.
fn prony_rate(y: &[f64], from: usize, to: usize, complex: bool) -> f64 {
    let scale = y[from..to].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let v = |t: usize| y[t] / scale;
    if complex {
        // Normal equations of min Σ (v_t - c1 v_(t-1) - c2 v_(t-2))².
        let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for t in from + 2..to {
            let (a, b, c) = (v(t - 1), v(t - 2), v(t));
            s11 += a * a;
            s12 += a * b;
            s22 += b * b;
            r1 += a * c;
            r2 += b * c;
        }
        let det = s11 * s22 - s12 * s12;
        let c2 = (s11 * r2 - s12 * r1) / det;
        let c1 = (r1 * s22 - r2 * s12) / det;
        let disc = c1 * c1 + 4.0 * c2;
        if disc < 0.0 {
            (-c2).sqrt()
        } else {
            ((c1.abs() + disc.sqrt()) / 2.0).abs()
        }
    } else {
        let (mut num, mut den) = (0.0, 0.0);
        for t in from + 1..to {
            num += v(t) * v(t - 1);
            den += v(t - 1) * v(t - 1);
        }
        (num / den).abs()
    }
}

const WINDOW: usize = 400;

/// Samples to simulate and the start of the fit window for these roots.
fn windows(rho1: f64, rho2: f64) -> (usize, usize) {
    let from = ((30.0 / (rho1 / rho2).ln()).ceil() as usize).clamp(200, 4000);
    (from + WINDOW, from)
}

#[test]
fn example2_constant_delays_decay_or_grow_at_the_rate_of_eq_29() {
    // k, f = 0..=6 with N = 6 (Q_k, S_k do not depend on N >= k) and the
    // generator's f equal to the backward delay (assumption c).
    println!("| k | f | max modulus (29) | measured rate | |ln ratio| / |ln ρ| |");
    println!("|---|---|---|---|---|");
    for f in 0..=6usize {
        let polys = DelayPolynomials::new(&pendulum_design(6, f), 6);
        for k in 0..=6usize {
            let p = polys.fixed(k);
            let rho = largest_root_modulus(p.coeffs(), &[]).value;
            let (root, rho2) = dominant(&polynomial_roots(&p));
            assert!((root.norm() - rho).abs() < 1e-9 * rho);
            let (steps, from) = windows(rho, rho2);
            let cfg = pendulum_loop(
                6,
                f as i32,
                Channel::constant(k as i32),
                Channel::constant(f as i32),
            );
            let y = NpcLoop::new(&cfg).run(steps, |_| 0.0).y;
            let complex = root.im.abs() > 1e-9;
            let measured = prony_rate(&y, from, steps, complex);
            let error = (measured.ln() - rho.ln()).abs() / rho.ln().abs();
            println!("| {k} | {f} | {rho:.6} | {measured:.6} | {error:.1e} |");
            assert_eq!(
                measured < 1.0,
                rho < 1.0,
                "k = {k}, f = {f}: {measured} vs {rho}"
            );
            // 1 % of the exponent ln ρ, far stricter than 1 % of ρ (which
            // would not tell 0.9944 from 1.004).
            assert!(
                error < 0.01,
                "k = {k}, f = {f}: measured {measured}, eq. (29) {rho}"
            );
            // The output did decay or grow: its largest value over the
            // first and the last third of the run.
            let third = steps / 3;
            let peak = |r: &[f64]| r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let (early, late) = (peak(&y[..third]), peak(&y[steps - third..]));
            assert_eq!(
                late < early,
                rho < 1.0,
                "k = {k}, f = {f}: {early} then {late}"
            );
        }
    }
}

/// Runs the FMU loop of `cfg` for `steps` samples at reference 0 and checks
/// that its output is the exact model's ([`assert_follows_the_exact_model`]).
fn assert_fmus_follow_the_exact_model(
    cfg: &LoopConfig,
    model: &LoopModel,
    steps: usize,
    what: &str,
) -> Trace {
    let trace = NpcLoop::new(cfg).run(steps, |_| 0.0);
    assert_follows_the_exact_model(&trace, model, what);
    trace
}

/// The modes the compensator of `trace` reported at each sample.
fn modes_of(trace: &Trace) -> Vec<Mode> {
    trace
        .age
        .iter()
        .zip(&trace.starved)
        .map(|(&a, &s)| if s { Mode::Hold } else { Mode::Age(a as usize) })
        .collect()
}

/// Checks that the output of an FMU loop's `trace` is the exact model's,
/// started from y(0) = 0.1 and driven by the modes the compensator
/// reported, to 1e-9 of the largest |y|.
fn assert_follows_the_exact_model(trace: &Trace, model: &LoopModel, what: &str) {
    let exact = model.simulate(&model.initial_state(0.1), &modes_of(trace));
    let scale = trace.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (t, (a, b)) in trace.y.iter().zip(&exact).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * scale,
            "{what}, t = {t}: FMUs {a}, exact model {b}"
        );
    }
}

/// In the decoupled timing under a Jacobi master the exact model of the
/// design the timing asks for is the FMUs' loop: case c with the control
/// not held at h = Ts/6 (the same-sample loop) and held at h = Ts/5 (each
/// packet a sample older, the horizon 3), and at h = Ts (three samples
/// older, f two more).
#[test]
fn the_exact_model_is_the_loop_of_decoupled_fmus_under_a_jacobi_master() {
    for (hold, steps) in [(false, 6), (true, 5), (true, 1)] {
        let settling = fmu_npc::timing::settling_steps(hold);
        let (_, b) = fmu_npc::timing::added_samples(hold, steps, settling).unwrap();
        for seed in 1..=2 {
            let cfg = pendulum_loop(
                2,
                1,
                Channel {
                    min: 0,
                    max: 2,
                    seed,
                },
                Channel {
                    min: 0,
                    max: 1,
                    seed: seed + 100,
                },
            )
            .decoupled(hold, steps);
            let design = pendulum_design(cfg.horizon as usize, cfg.feedback_delay as usize);
            let model = LoopModel::new(&design, 1 + b as usize, cfg.horizon as usize);
            let trace = NpcLoop::new(&cfg).jacobi().run_at(0, 300, steps, |_| 0.0);
            let what = format!("h = Ts/{steps}, hold {hold}, seed {seed}");
            assert_follows_the_exact_model(&trace, &model, &what);
            assert!(
                trace.y.iter().any(|&y| y.abs() > 1e-3),
                "{what}: the loop moved"
            );
        }
    }
}

#[test]
fn the_exact_model_is_the_loop_of_the_fmus_under_random_delays() {
    // Case c: forward delays uniform on 0..2, backward on 0..1, N = 2, f = 1;
    // the backward delay never exceeds f, so the model's constant f_b = 1
    // stands for it. And the backward delay 2 > f = 1 of case b, read with
    // one design for all cases.
    let design = pendulum_design(2, 1);
    for seed in 1..=4 {
        let cfg = pendulum_loop(
            2,
            1,
            Channel {
                min: 0,
                max: 2,
                seed,
            },
            Channel {
                min: 0,
                max: 1,
                seed: seed + 100,
            },
        );
        let model = LoopModel::new(&design, 1, 2);
        let trace = assert_fmus_follow_the_exact_model(&cfg, &model, 300, &format!("seed {seed}"));
        assert!(trace.age[10..].contains(&0) && trace.age[10..].contains(&2));
    }
    let cfg = pendulum_loop(2, 1, Channel::constant(2), Channel::constant(2));
    let model = LoopModel::new(&design, 2, 2);
    assert_fmus_follow_the_exact_model(&cfg, &model, 300, "case b, f = 1");
}

/// Example 1 with N = 6, f = 1, preview d + N and the plant's gain 10 %
/// above the generator's model; forward delays uniform on 0..=6.
fn example1_with_model_error(seed: i32) -> (LoopConfig, Design, Plant) {
    let mut cfg = LoopConfig::example1(Channel::uniform(6, seed), Channel::constant(1));
    cfg.horizon = 6;
    cfg.feedback_delay = 1;
    cfg.preview = 7;
    for b in &mut cfg.plant.b {
        *b *= 1.1;
    }
    let design = dc_motor(6, 1);
    let plant = Plant {
        b: design.b().scaled(1.1),
        ..Plant::of(&design)
    };
    (cfg, design, plant)
}

/// A unit step of the generator's input at sample 5.
fn step_input(t: i64) -> f64 {
    if t >= 5 { 1.0 } else { 0.0 }
}

#[test]
fn the_exact_model_with_a_reference_and_model_error_is_the_loop_of_the_fmus() {
    for seed in 1..=3 {
        let (cfg, design, plant) = example1_with_model_error(seed);
        let model = LoopModel::with_plant(&design, &plant, 1, 6, true);
        let steps = 120;
        let trace = NpcLoop::new(&cfg).run(steps, step_input);
        let inputs: Vec<f64> = (0..steps as i64).map(step_input).collect();
        let references = reference_packets(&design, 7, &inputs);
        let exact = model.simulate_with_reference(
            &model.initial_state(0.0),
            &modes_of(&trace),
            &references,
        );
        assert!(
            trace.age.iter().any(|&a| a >= 4),
            "seed {seed}: {:?}",
            trace.age
        );
        for (t, (a, b)) in trace.y.iter().zip(&exact).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "seed {seed}, t = {t}: FMUs {a}, exact model {b}"
            );
        }
        // The model error shows: y settles away from the delay-free
        // loop's value only through the integrator, which removes it.
        assert!(
            (exact[steps - 1] - 1.0).abs() < 0.05,
            "{}",
            exact[steps - 1]
        );
    }
}

/// The exact moments over `samples` of the loop of `design` running
/// `plant`, forward delays uniform on 0..=6, backward delay 1, the step
/// input; ages up to N, or every delay without compensation.
fn exact_step_moments(
    design: &Design,
    plant: &Plant,
    preview: usize,
    compensate: bool,
    samples: usize,
) -> Moments {
    let oldest = if compensate { design.horizon() } else { 6 };
    let model = LoopModel::with_plant(design, plant, 1, oldest, compensate);
    let inputs: Vec<f64> = (0..samples as i64).map(step_input).collect();
    let references = reference_packets(design, preview, &inputs);
    let delays = DelayDistribution::uniform(0, 6, 0.0).unwrap();
    let x0 = model.initial_state(0.0);
    MarkovLoop::new(&model, oldest, &delays, 0.0, x0).moments(samples, &references)
}

/// Checks the exact mean and second moment of y and u at every sample
/// but the first against FMU runs of `config(seed)`, seeds `1..=trials`,
/// within `z` standard errors.
fn assert_fmu_runs_have_the_moments(
    exact: &Moments,
    trials: i32,
    z: f64,
    config: impl Fn(i32) -> LoopConfig,
) {
    let samples = exact.y_mean.len();
    // Per sample and signal: Σv, Σv², Σv⁴.
    let mut sums = vec![[[0.0; 3]; 2]; samples];
    for seed in 1..=trials {
        let trace = NpcLoop::new(&config(seed)).run(samples, step_input);
        for (t, sum) in sums.iter_mut().enumerate() {
            for (s, v) in sum.iter_mut().zip([trace.y[t], trace.u[t]]) {
                *s = [s[0] + v, s[1] + v * v, s[2] + v.powi(4)];
            }
        }
    }
    let n = f64::from(trials);
    for (t, sum) in sums.iter().enumerate().skip(1) {
        let expected = [
            ("y", exact.y_mean[t], exact.y_square[t]),
            ("u", exact.u_mean[t], exact.u_square[t]),
        ];
        for (s, (name, mean_exact, square_exact)) in sum.iter().zip(expected) {
            let [mean, square, fourth] = s.map(|v| v / n);
            let mean_error = ((square - mean * mean).max(0.0) / n).sqrt();
            let square_error = ((fourth - square * square).max(0.0) / n).sqrt();
            assert!(
                (mean - mean_exact).abs() <= z * mean_error + 1e-12,
                "t = {t}: E[{name}] {mean} over the FMU runs, {mean_exact} exact"
            );
            assert!(
                (square - square_exact).abs() <= z * square_error + 1e-12,
                "t = {t}: E[{name}²] {square} over the FMU runs, {square_exact} exact"
            );
        }
    }
}

#[test]
fn the_exact_moments_are_the_averages_of_the_fmu_loop() {
    // 400 runs of the FMUs, each with its own delays: 2 x 2 x 59
    // comparisons at 4.6 standard errors, a false alarm below 1e-3
    // (Bonferroni).
    let (_, design, plant) = example1_with_model_error(0);
    let exact = exact_step_moments(&design, &plant, 7, true, 60);
    assert_fmu_runs_have_the_moments(&exact, 400, 4.6, |seed| example1_with_model_error(seed).0);
    // With the model error the delays spread the loop: 1.4e-3 at the end.
    assert!(exact.y_std()[59] > 1e-3, "{:?}", exact.y_std());

    // With an exact model and delays within the horizon the spread is
    // rounding and the mean is the delay-free response (the paper's claim).
    let moments = exact_step_moments(&design, &Plant::of(&design), 7, true, 60);
    let model = LoopModel::new(&design, 1, 6);
    let inputs: Vec<f64> = (0..60).map(step_input).collect();
    let delay_free = model.simulate_with_reference(
        &model.initial_state(0.0),
        &[Mode::Age(0); 60],
        &reference_packets(&design, 7, &inputs),
    );
    let spread = moments.y_std();
    for (t, (mean, free)) in moments.y_mean.iter().zip(&delay_free).enumerate() {
        assert!(spread[t] < 1e-6, "t = {t}: {spread:?}");
        assert!(
            (mean - free).abs() < 1e-9,
            "t = {t}: mean {mean} against the delay-free {free}"
        );
    }
    assert!((delay_free[59] - 1.0).abs() < 0.1, "{delay_free:?}");
}

#[test]
fn the_baseline_moments_are_the_averages_of_the_fmu_loop() {
    // compensate = false: the newest packet's u(s|s) at any age. Ages
    // beyond N are applied too, so the model holds every delay (0..=6
    // against N = 2). 300 FMU runs: 2 x 2 x 39 comparisons at 4.6
    // standard errors (Bonferroni: below 1e-3).
    let design = dc_motor(2, 1);
    let exact = exact_step_moments(&design, &Plant::of(&design), 3, false, 40);
    assert_fmu_runs_have_the_moments(&exact, 300, 4.6, |seed| {
        let mut cfg = LoopConfig::example1(Channel::uniform(6, seed), Channel::constant(1));
        (cfg.horizon, cfg.feedback_delay, cfg.preview, cfg.compensate) = (2, 1, 3, false);
        cfg
    });
    // Without compensation the delays do spread the loop.
    assert!(exact.y_std()[20] > 1e-3, "{:?}", exact.y_std());
}

#[test]
fn the_worst_case_and_the_mean_square_verdicts_part_ways() {
    // Example 1 with N = 6, f = 1, delays uniform on 0..=6 and the plant's
    // gain six times the model's: a constant delay of 5 or 6 samples (an
    // admissible sequence) makes the loop unstable, so no worst-case
    // certificate exists, yet with independent delays E|x|² decays.
    let design = dc_motor(6, 1);
    let plant = Plant {
        b: design.b().scaled(6.0),
        ..Plant::of(&design)
    };
    let model = LoopModel::with_plant(&design, &plant, 1, 6, true);
    let constant_six = spectral_radius(model.matrix(Mode::Age(6)));
    assert!(constant_six > 1.01, "{constant_six}");
    let delays = DelayDistribution::uniform(0, 6, 0.0).unwrap();
    let markov = MarkovLoop::new(&model, 6, &delays, 0.0, model.initial_state(1.0));
    let radius = markov.mean_square_radius(1e-7, 20);
    assert!(radius.radius < 0.98, "{radius:?}");
    let samples = 400;
    let exact = markov.moments(samples, &[]);

    let config = |forward| {
        let mut cfg = LoopConfig::example1(forward, Channel::constant(1));
        (cfg.horizon, cfg.feedback_delay, cfg.preview) = (6, 1, 7);
        cfg.plant.b = cfg.plant.b.iter().map(|b| b * 6.0).collect();
        cfg.plant.y0 = vec![1.0];
        cfg
    };
    // The FMU loop under the constant delay 6 grows ...
    let y = NpcLoop::new(&config(Channel::constant(6)))
        .run(samples, |_| 0.0)
        .y;
    let peak = |r: &[f64]| r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        peak(&y[300..]) > 2.0 * peak(&y[100..200]),
        "{:?}",
        &y[300..]
    );
    // ... and 300 runs with independent delays have the exact mean of y²,
    // which decays: within 4 standard errors at four samples.
    let trials = 300;
    let mut sums = vec![[0.0; 2]; samples];
    for seed in 1..=trials {
        let y = NpcLoop::new(&config(Channel::uniform(6, seed)))
            .run(samples, |_| 0.0)
            .y;
        for (sum, v) in sums.iter_mut().zip(&y) {
            *sum = [sum[0] + v * v, sum[1] + v.powi(4)];
        }
    }
    let n = f64::from(trials);
    for t in [50, 100, 200, 399] {
        let [square, fourth] = sums[t].map(|s| s / n);
        let error = ((fourth - square * square).max(0.0) / n).sqrt();
        assert!(
            (square - exact.y_square[t]).abs() <= 4.0 * error + 1e-15,
            "t = {t}: E[y²] {square} over the FMU runs, {} exact",
            exact.y_square[t]
        );
    }
    assert!(
        exact.y_square[399] < 1e-6 * exact.y_square[50],
        "{:?}",
        exact.y_square
    );
}

#[test]
fn the_exact_model_is_the_loop_of_the_fmus_for_example_1() {
    // DC motor, N = f = 25, forward delays uniform on 0..25, dimension ~110.
    let design = dc_motor(25, 25);
    let mut cfg = pendulum_loop(
        25,
        25,
        Channel {
            min: 0,
            max: 25,
            seed: 5,
        },
        Channel::constant(25),
    );
    cfg.plant = common::dc_motor();
    cfg.plant.y0 = vec![0.1];
    cfg.model = common::dc_motor();
    let model = LoopModel::new(&design, 25, 25);
    assert_fmus_follow_the_exact_model(&cfg, &model, 250, "Example 1");
}

#[test]
fn example2_case_b_with_the_case_a_design_is_unstable() {
    // One design for all three cases (N = 2, f = 1): in case b the backward
    // delay 2 exceeds f, the generator predicts y(t-1) from y(t-2) with its
    // own controls, and the loop is no longer the one of eq. (29).
    let design = pendulum_design(2, 1);
    let model = LoopModel::new(&design, 2, 2);
    let rho = spectral_radius(model.matrix(Mode::Age(2)));
    let eigen = model.matrix(Mode::Age(2)).complex_eigenvalues();
    let (root, rho2) = dominant(eigen.as_slice());
    assert!(
        rho > 1.0,
        "the implemented loop of case b is unstable: {rho}"
    );
    // Eq. (29) for this design at k = 2 (f = 1) says stable: it assumes
    // the backward delay is f.
    let criterion =
        largest_root_modulus(DelayPolynomials::new(&design, 2).fixed(2).coeffs(), &[]).value;
    assert!(criterion < 1.0);
    let (steps, from) = windows(rho, rho2);
    let cfg = pendulum_loop(2, 1, Channel::constant(2), Channel::constant(2));
    let y = NpcLoop::new(&cfg).run(steps, |_| 0.0).y;
    let measured = prony_rate(&y, from, steps, root.im.abs() > 1e-9);
    println!(
        "case b, N = 2, f = 1, backward 2: exact model {rho:.6}, measured {measured:.6}, eq. (29) for f = 1: {criterion:.6}"
    );
    assert!(
        (measured.ln() - rho.ln()).abs() < 0.01 * rho.ln().abs(),
        "{measured} vs {rho}"
    );
}

/// The Prony rate of the last `WINDOW` samples of a run, as the asymptotic
/// growth rate of |y|: 2 000 samples of transient first.
fn asymptotic_rate(y: &[f64]) -> f64 {
    prony_rate(y, y.len() - WINDOW, y.len(), true)
}

#[test]
fn example2_case_c_random_delays_decay_at_the_rate_the_switched_model_bounds() {
    // Forward delays random on 0..2 (N = 2), backward on 0..1 (f = 1):
    // i.i.d. uniform for several seeds, and bursts from trace files. Every
    // admissible age sequence keeps the nominal loop's invariant part, so
    // the JSR lower bound from cycles is its rate 0.994435; the measured
    // rate must not exceed the joint spectral radius, and here it equals
    // that bound: no delay law makes the loop grow.
    let design = pendulum_design(2, 1);
    let exact = LoopModel::new(&design, 1, 2).switched_system();
    let lower = exact.jsr_lower_bound(8, 5_000, 100, 3).rate;
    let steps = 2_000 + WINDOW;
    let mut rates = Vec::new();
    for seed in 1..=6 {
        let cfg = pendulum_loop(
            2,
            1,
            Channel {
                min: 0,
                max: 2,
                seed,
            },
            Channel {
                min: 0,
                max: 1,
                seed: seed + 50,
            },
        );
        let y = NpcLoop::new(&cfg).run(steps, |_| 0.0).y;
        rates.push((format!("uniform, seed {seed}"), asymptotic_rate(&y)));
    }
    let dir = std::env::temp_dir().join(format!("npc-stability-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, pattern) in [
        ("bursts of 2", "2\n2\n2\n2\n2\n2\n2\n2\n0\n0\n"),
        ("alternating 2, 0", "2\n0\n"),
        ("ramp 2, 1, 0", "2\n1\n0\n"),
        (
            "rare bursts",
            "0\n0\n0\n0\n0\n0\n0\n0\n0\n0\n0\n0\n2\n2\n2\n1\n",
        ),
    ] {
        let path = dir.join(format!("{}.txt", name.replace([' ', ','], "_")));
        std::fs::write(&path, pattern).unwrap();
        let cfg = pendulum_loop(
            2,
            1,
            Channel::constant(0),
            Channel {
                min: 0,
                max: 1,
                seed: 9,
            },
        );
        let run = NpcLoop::with_forward_trace(&cfg, path.to_str().unwrap()).run(steps, |_| 0.0);
        assert!(
            run.age[10..].iter().all(|&a| (0..=2).contains(&a)),
            "{name}: ages {:?}",
            &run.age[..20]
        );
        rates.push((name.to_string(), asymptotic_rate(&run.y)));
    }
    std::fs::remove_dir_all(&dir).unwrap();
    for (name, rate) in &rates {
        println!("case c, {name}: measured rate {rate:.6} (JSR lower bound {lower:.6})");
        assert!(*rate < 1.0, "{name}: {rate}");
        assert!(
            (rate - lower).abs() < 1e-4,
            "{name}: {rate} vs the bound {lower}"
        );
    }
}

#[test]
fn example1_random_delays_up_to_25_decay_at_the_nominal_rate() {
    let design = dc_motor(25, 25);
    let nominal = fmu_npc::stability::grid::nominal_roots(&design)
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    for seed in [3, 4] {
        let mut cfg = pendulum_loop(
            25,
            25,
            Channel {
                min: 0,
                max: 25,
                seed,
            },
            Channel {
                min: 0,
                max: 25,
                seed: seed + 10,
            },
        );
        cfg.plant = common::dc_motor();
        cfg.plant.y0 = vec![0.1];
        cfg.model = common::dc_motor();
        let y = NpcLoop::new(&cfg).run(600, |_| 0.0).y;
        let rate = prony_rate(&y, 200, 600, true);
        println!(
            "Example 1, uniform 0..25, seed {seed}: measured rate {rate:.6} (nominal {nominal:.6})"
        );
        assert!((rate - nominal).abs() < 1e-4, "{rate} vs {nominal}");
    }
}

/// Every admissible periodic age sequence of `len` samples (a(t+1) <= a(t) + 1,
/// cyclically), ages in 0..=k_max.
fn periodic_ages(k_max: usize, len: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut seq = vec![0usize; len];
    loop {
        let admissible = (0..len).all(|t| seq[(t + 1) % len] <= seq[t] + 1);
        if admissible {
            out.push(seq.clone());
        }
        let mut i = 0;
        loop {
            if i == len {
                return out;
            }
            seq[i] += 1;
            if seq[i] <= k_max {
                break;
            }
            seq[i] = 0;
            i += 1;
        }
    }
}

#[test]
fn the_paper_model_and_the_exact_model_on_periodic_delay_sequences() {
    // The growth rate of each periodic age sequence in both models, on
    // the quotients (the shared nominal part is the same in both): the
    // paper's tuple at t is (a(t), a(t-1)).
    use fmu_npc::stability::switched::paper_model;
    for (f, k_max) in [(1usize, 2usize), (0, 3)] {
        let design = pendulum_design(k_max, f);
        let exact = LoopModel::new(&design, f, k_max)
            .switched_system()
            .common_split()
            .quotient;
        let polys = DelayPolynomials::new(&design, k_max);
        let paper_full = paper_model(&polys, &(0..=k_max), 2);
        let index: std::collections::HashMap<String, usize> = paper_full
            .labels()
            .iter()
            .enumerate()
            .map(|(i, l)| (l.clone(), i))
            .collect();
        let paper = paper_full.common_split().quotient;
        let mut worst = (0.0f64, Vec::new(), 0.0, 0.0);
        for len in 1..=6 {
            for seq in periodic_ages(k_max, len) {
                let mut pe = nalgebra::DMatrix::<f64>::identity(exact.dim(), exact.dim());
                let mut pp = nalgebra::DMatrix::<f64>::identity(paper.dim(), paper.dim());
                for t in 0..len {
                    pe = &exact.modes()[seq[t]] * pe;
                    let tuple = format!("{:?}", [seq[t], seq[(t + len - 1) % len]]);
                    pp = &paper.modes()[index[&tuple]] * pp;
                }
                let re = spectral_radius(&pe).powf(1.0 / len as f64);
                let rp = spectral_radius(&pp).powf(1.0 / len as f64);
                // Rates near 0 come from defective zero eigenvalues and are
                // rounding noise to the power 1/multiplicity.
                let significant = re.max(rp) > 0.05;
                if seq.iter().all(|&a| a == seq[0]) && significant {
                    assert!((re - rp).abs() < 1e-7, "constant {seq:?}: {re} vs {rp}");
                }
                if significant && (re - rp).abs() > worst.0 {
                    worst = ((re - rp).abs(), seq.clone(), re, rp);
                }
            }
        }
        println!(
            "f = {f}, K = {k_max}: largest difference of quotient rates {:.2e} at ages {:?}: exact {:.6}, paper {:.6}",
            worst.0, worst.1, worst.2, worst.3
        );
    }
}
