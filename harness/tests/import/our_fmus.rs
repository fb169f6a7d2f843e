//! This project's FMUs through the import layer, checked against
//! independent computations of what docs/semantics.md says they compute.

use crate::common::{Param, initialized, ok, open, vr};
use harness::fmu::{Fmi2Res, LogStatus};

/// The impulse response of `z^-d B(z^-1) / A(z^-1)` for
/// `A = a0 (1 - p1 z^-1)(1 - p2 z^-1)`, from the closed form of `1/A`:
/// `1/A = (1/a0) Σ_k g_k z^-k` with `g_k = (p1^(k+1) - p2^(k+1)) / (p1 - p2)`.
fn closed_form_impulse_response(a0: f64, p1: f64, p2: f64, b: &[f64], d: usize, t: usize) -> f64 {
    let g = |k: usize| (p1.powi(k as i32 + 1) - p2.powi(k as i32 + 1)) / (p1 - p2);
    b.iter()
        .enumerate()
        .filter(|&(j, _)| t >= d + j)
        .map(|(j, bj)| bj * g(t - d - j))
        .sum::<f64>()
        / a0
}

/// ArxPlant parameters for `A = a0 (1 - p1 z^-1)(1 - p2 z^-1)`.
fn plant_params(a0: f64, p1: f64, p2: f64, b: &'static [f64], d: i32) -> Vec<(String, Param)> {
    let a = [a0, -a0 * (p1 + p2), a0 * p1 * p2];
    let mut params: Vec<(String, Param)> = a
        .iter()
        .enumerate()
        .map(|(i, &ai)| (format!("A[{i}]"), Param::Real(ai)))
        .collect();
    params.extend(
        b.iter()
            .enumerate()
            .map(|(i, &bi)| (format!("B[{i}]"), Param::Real(bi))),
    );
    params.push(("delay".into(), Param::Integer(d)));
    params
}

fn borrowed(params: &[(String, Param)]) -> Vec<(&str, Param)> {
    params.iter().map(|(n, p)| (n.as_str(), *p)).collect()
}

/// Runs an ArxPlant instance with a unit impulse at sample 0 and returns
/// y(0..samples).
fn impulse_response(plant: &mut harness::fmu::Instance, samples: usize) -> Vec<f64> {
    let (u, y) = (vr(plant.description(), "u"), vr(plant.description(), "y"));
    let mut out = [0.0];
    (0..samples)
        .map(|t| {
            ok(plant.get_real(&[y], &mut out));
            ok(plant.set_real(&[u], &[if t == 0 { 1.0 } else { 0.0 }]));
            ok(plant.do_step(t as f64, 1.0));
            out[0]
        })
        .collect()
}

fn assert_close(got: &[f64], expected: &[f64]) {
    assert_eq!(got.len(), expected.len());
    for (t, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!(
            (g - e).abs() <= 1e-12 * (1.0 + e.abs()),
            "sample {t}: {g} but the closed form gives {e}"
        );
    }
}

#[test]
fn arx_plant_impulse_response_is_the_series_of_z_d_b_over_a() {
    const B: &[f64] = &[0.5, 0.3, -0.2];
    let (a0, p1, p2, d) = (2.0, 0.8, 0.5, 2);
    let fmu = open("ArxPlant");
    let params = plant_params(a0, p1, p2, B, d as i32);
    let mut plant = initialized(&fmu, "plant", &borrowed(&params));
    let samples = 40;
    let expected: Vec<f64> = (0..samples)
        .map(|t| closed_form_impulse_response(a0, p1, p2, B, d, t))
        .collect();
    assert_close(&impulse_response(&mut plant, samples), &expected);
    assert!(expected[d + 5].abs() > 0.1, "the test excites the plant");
    ok(plant.terminate());
}

#[test]
fn several_instances_of_several_fmus_run_side_by_side_on_threads() {
    const B1: &[f64] = &[1.0];
    const B2: &[f64] = &[0.2, -0.7];
    let plants = open("ArxPlant");
    let compensators = open("NpcCompensator");
    let first = plant_params(1.0, 0.9, -0.3, B1, 1);
    let second = plant_params(3.0, 0.6, 0.1, B2, 3);
    let mut one = initialized(&plants, "one", &borrowed(&first));
    let mut two = initialized(&plants, "two", &borrowed(&second));
    let mut comp = initialized(&compensators, "comp", &[]);
    let samples = 30;
    // Each plant on its own thread (instances are Send); the compensator
    // steps meanwhile on this one.
    let (got_one, got_two) = std::thread::scope(|s| {
        let a = s.spawn(|| impulse_response(&mut one, samples));
        let b = s.spawn(|| impulse_response(&mut two, samples));
        let u = vr(comp.description(), "u");
        for t in 0..samples {
            let mut out = [f64::NAN];
            ok(comp.get_real(&[u], &mut out));
            assert_eq!(out[0], 0.0, "no packet yet: uDefault");
            ok(comp.do_step(t as f64, 1.0));
        }
        (a.join().unwrap(), b.join().unwrap())
    });
    let expected = |a0, p1, p2, b: &[f64], d| -> Vec<f64> {
        (0..samples)
            .map(|t| closed_form_impulse_response(a0, p1, p2, b, d, t))
            .collect()
    };
    assert_close(&got_one, &expected(1.0, 0.9, -0.3, B1, 1));
    assert_close(&got_two, &expected(3.0, 0.6, 0.1, B2, 3));
    assert_ne!(got_one, got_two);
}

/// docs/semantics.md's compensator, restated: the newest valid packet is
/// buffered, element `t - stamp` applied while `age <= N`, else fallback 0
/// holds the last control (`uDefault` before any).
struct CompensatorRule {
    n: i64,
    buffered: Option<(i64, Vec<f64>)>,
    last_u: f64,
}

impl CompensatorRule {
    /// (u, age, starved) at sample t with input packet (stamp, values).
    fn sample(&mut self, t: i64, stamp: i64, values: &[f64]) -> (f64, i32, bool) {
        let newer = self.buffered.as_ref().is_none_or(|(s, _)| stamp > *s);
        if (0..=t).contains(&stamp) && newer {
            self.buffered = Some((stamp, values.to_vec()));
        }
        let age = self.buffered.as_ref().map_or(-1, |(s, _)| t - s);
        let (u, starved) = match &self.buffered {
            Some((_, v)) if (0..=self.n).contains(&age) => (v[age as usize], false),
            _ => (self.last_u, true),
        };
        self.last_u = u;
        (u, age as i32, starved)
    }
}

#[test]
fn npc_compensator_applies_element_t_minus_stamp() {
    let fmu = open("NpcCompensator");
    let (n, u_default) = (5, -7.0);
    let mut comp = initialized(
        &fmu,
        "comp",
        &[
            ("N", Param::Integer(n)),
            ("uDefault", Param::Real(u_default)),
            ("fallback", Param::Integer(0)),
        ],
    );
    let md = comp.description().clone();
    let ctrl_u: Vec<u32> = (0..33).map(|i| vr(&md, &format!("ctrl.u[{i}]"))).collect();
    let meas_y: Vec<u32> = (0..8).map(|j| vr(&md, &format!("meas.y[{j}]"))).collect();
    let (stamp_in, y_in) = (vr(&md, "ctrl.stamp"), vr(&md, "y"));
    let (u, age, starved, meas_stamp) = (
        vr(&md, "u"),
        vr(&md, "age"),
        vr(&md, "starved"),
        vr(&md, "meas.stamp"),
    );
    // The packet received at sample t: none, an old one, a new one, then a
    // stale one that must be ignored.
    let packet = |t: i64| -> (i64, Vec<f64>) {
        let values = |base: f64| (0..33).map(|i| base + f64::from(i)).collect();
        match t {
            0..=2 => (-1, vec![0.0; 33]),
            3 | 4 => (1, values(10.0)),
            5 => (5, values(100.0)),
            _ => (4, values(50.0)),
        }
    };
    let plant_output = |t: i64| 1.5 * t as f64 + 0.25;
    let mut rule = CompensatorRule {
        n: i64::from(n),
        buffered: None,
        last_u: u_default,
    };
    let mut seen_packet_and_starved = (false, false);
    for t in 0..14 {
        let (stamp, values) = packet(t);
        ok(comp.set_integer(&[stamp_in], &[stamp as i32]));
        ok(comp.set_real(&ctrl_u, &values));
        ok(comp.set_real(&[y_in], &[plant_output(t)]));
        let (mut real, mut int, mut flag) = ([0.0], [0, 0], [false]);
        ok(comp.get_real(&[u], &mut real));
        ok(comp.get_integer(&[age, meas_stamp], &mut int));
        ok(comp.get_boolean(&[starved], &mut flag));
        let expected = rule.sample(t, stamp, &values);
        assert_eq!((real[0], int[0], flag[0]), expected, "sample {t}");
        seen_packet_and_starved.0 |= !expected.2;
        seen_packet_and_starved.1 |= expected.2 && t > 5;
        assert_eq!(int[1], t as i32, "meas.stamp is the sample");
        let mut measurements = [0.0; 8];
        ok(comp.get_real(&meas_y, &mut measurements));
        for (j, m) in measurements.iter().enumerate() {
            let expected = if t >= j as i64 {
                plant_output(t - j as i64)
            } else {
                0.0
            };
            assert_eq!(*m, expected, "meas.y[{j}] at sample {t}");
        }
        ok(comp.do_step(t as f64, 1.0));
    }
    assert_eq!(seen_packet_and_starved, (true, true), "both regimes ran");
}

/// Steps a noisy ArxPlant over samples `from..to` with input sin(t) and
/// returns its outputs.
fn noisy_run(plant: &mut harness::fmu::Instance, from: usize, to: usize) -> Vec<f64> {
    let (u, y) = (vr(plant.description(), "u"), vr(plant.description(), "y"));
    (from..to)
        .map(|t| {
            let mut out = [0.0];
            ok(plant.set_real(&[u], &[(t as f64).sin()]));
            ok(plant.get_real(&[y], &mut out));
            ok(plant.do_step(t as f64, 1.0));
            out[0]
        })
        .collect()
}

#[test]
fn saved_and_serialized_states_continue_identically() {
    let fmu = open("ArxPlant");
    let params = [
        ("A[1]", Param::Real(-0.9)),
        ("B[0]", Param::Real(1.0)),
        ("noiseStd", Param::Real(0.5)),
        ("seed", Param::Integer(11)),
    ];
    let mut plant = initialized(&fmu, "plant", &params);
    noisy_run(&mut plant, 0, 7);
    let saved = ok(plant.get_state());
    let bytes = ok(plant.serialize_state(&saved));
    assert!(!bytes.is_empty());
    let reference = noisy_run(&mut plant, 7, 20);

    assert_eq!(ok(plant.set_state(&saved)), Fmi2Res::Ok);
    assert_eq!(
        noisy_run(&mut plant, 7, 20),
        reference,
        "after fmi2SetFMUstate"
    );

    // The bytes restore the state in another instance, and the original's
    // state is refused there.
    let mut other = initialized(&fmu, "other", &params);
    let refused = other.set_state(&saved).unwrap_err();
    assert!(
        refused.to_string().contains("belongs to instance 'plant'"),
        "{refused}"
    );
    let restored = ok(other.deserialize_state(&bytes));
    ok(other.set_state(&restored));
    assert_eq!(
        noisy_run(&mut other, 7, 20),
        reference,
        "after fmi2DeSerializeFMUstate"
    );

    // A state may outlive its instance (the instance freed it).
    drop(plant);
    drop(saved);
    drop(restored);
}

#[test]
fn a_dropped_state_is_freed_at_the_next_call_even_from_another_thread() {
    let fmu = open("ArxPlant");
    let mut plant = initialized(&fmu, "plant", &[]);
    ok(plant.set_debug_logging(true, &["logCalls"]));
    let y = vr(plant.description(), "y");
    let calls = |plant: &mut harness::fmu::Instance| -> Vec<String> {
        let mut out = [0.0];
        ok(plant.get_real(&[y], &mut out));
        plant
            .take_log()
            .into_iter()
            .filter(|r| r.category == "logCalls")
            .map(|r| r.message)
            .collect()
    };
    let here = ok(plant.get_state());
    let there = ok(plant.get_state());
    calls(&mut plant);
    drop(here);
    std::thread::spawn(move || drop(there)).join().unwrap();
    assert_eq!(
        calls(&mut plant),
        ["fmi2FreeFMUstate", "fmi2FreeFMUstate", "fmi2GetReal"]
    );
    // Nothing is freed twice: the next call is the call alone.
    assert_eq!(calls(&mut plant), ["fmi2GetReal"]);
}

#[test]
fn debug_logging_reaches_the_instance_log() {
    let fmu = open("ArxPlant");
    let mut plant = ok(fmu.instantiate("logged", true));
    ok(plant.set_debug_logging(true, &["logCalls"]));
    ok(plant.setup_experiment(0.0, Some(10.0)));
    let log = plant.take_log();
    let call = log
        .iter()
        .find(|r| r.category == "logCalls" && r.message.contains("fmi2SetupExperiment"))
        .unwrap_or_else(|| panic!("no logCalls record in {log:?}"));
    assert_eq!(call.status, LogStatus::Ok);
    assert_eq!(call.instance, "logged");

    ok(plant.set_debug_logging(false, &[]));
    plant.take_log();
    ok(plant.enter_initialization_mode());
    assert!(
        plant.take_log().iter().all(|r| r.category != "logCalls"),
        "logCalls is off"
    );
}

#[test]
fn the_unpacked_directory_lives_as_long_as_the_fmu_or_an_instance() {
    let fmu = open("ArxPlant");
    let dir = fmu.directory().to_path_buf();
    assert!(dir.join("modelDescription.xml").is_file());
    let instance = ok(fmu.instantiate("keeps", false));
    drop(fmu);
    assert!(dir.is_dir(), "an instance keeps the files");
    drop(instance);
    assert!(!dir.exists(), "removed with the last instance");

    // Also when a test fails: unwinding drops the Fmu.
    let payload = std::panic::catch_unwind(|| {
        let fmu = open("NpcGenerator");
        std::panic::panic_any(fmu.directory().to_path_buf());
    })
    .expect_err("the closure panics");
    let dir = payload
        .downcast_ref::<std::path::PathBuf>()
        .expect("the closure panicked with its directory");
    assert!(!dir.exists(), "{} left behind", dir.display());
}
