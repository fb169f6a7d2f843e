//! The paper's scenarios in tests/systems, run by the master and compared
//! with their golden results in tests/golden (`UPDATE_GOLDEN=1` rewrites
//! them), plus the properties the golden files must have, checked afresh.

mod common;

use harness::master::{self, RunOptions};
use harness::table::Table;
use std::path::PathBuf;

fn system(name: &str) -> PathBuf {
    common::systems().join(format!("{name}.ssd"))
}

fn run(name: &str, input: Option<&str>) -> Table {
    run_at(name, input, None)
}

/// The run of system `name` with the step `step` (default: the master's choice).
fn run_at(name: &str, input: Option<&str>, step: Option<f64>) -> Table {
    let system = harness::ssp::load(system(name)).unwrap();
    let options = RunOptions {
        input: input.map(|f| common::systems().join(f)),
        step,
        ..RunOptions::default()
    };
    master::record(&system, options)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .0
}

fn column<'a>(t: &'a Table, name: &str) -> impl Iterator<Item = f64> + 'a {
    let j = t
        .columns
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    t.rows().map(move |r| r[j])
}

fn check_golden(name: &str, t: &Table) {
    let path = common::repo()
        .join("tests/golden")
        .join(format!("{name}.csv"));
    if common::updating_golden() {
        t.write(&path).unwrap();
        return;
    }
    let golden = Table::read(&path).unwrap_or_else(|e| panic!("{e}; UPDATE_GOLDEN=1 creates it"));
    if let Some(m) = t.first_mismatch(&golden, 1e-12, 1e-14) {
        panic!("{name}: {m} (regenerate with UPDATE_GOLDEN=1 after checking why)");
    }
}

const EXAMPLE1: [&str; 3] = [
    "example1_delay_free",
    "example1_constant25",
    "example1_random25",
];
const EXAMPLE2: [&str; 3] = ["example2_case_a", "example2_case_b", "example2_case_c"];

#[test]
fn example1_scenarios_match_their_golden_results_and_the_delay_free_response() {
    let runs: Vec<Table> = EXAMPLE1
        .iter()
        .map(|n| run(n, Some("example1_reference.csv")))
        .collect();
    for (name, t) in EXAMPLE1.iter().zip(&runs) {
        check_golden(name, t);
    }
    // Figs. 3 and 4 equal Fig. 2: the delays are compensated exactly.
    let delay_free: Vec<f64> = column(&runs[0], "plant.y").collect();
    assert!(delay_free.iter().any(|&y| y > 0.9), "the step was tracked");
    for (name, t) in EXAMPLE1.iter().zip(&runs).skip(1) {
        for (n, (y, y0)) in column(t, "plant.y").zip(&delay_free).enumerate() {
            assert!(
                (y - y0).abs() < 1e-9,
                "{name}, sample {n}: {y} vs delay-free {y0}"
            );
        }
    }
    // The random scenario really had random delays.
    let ages: std::collections::BTreeSet<i64> =
        column(&runs[2], "comp.age").map(|a| a as i64).collect();
    assert!(ages.len() > 5, "ages {ages:?}");
}

#[test]
fn example2_scenarios_match_their_golden_results() {
    let runs: Vec<Table> = EXAMPLE2.iter().map(|n| run(n, None)).collect();
    for (name, t) in EXAMPLE2.iter().zip(&runs) {
        check_golden(name, t);
    }
    // With one generator designed for f = 1, cases a and c settle and case
    // b, whose backward delay is 2, grows (see docs/stability.md).
    let last = |t: &Table| column(t, "plant.y").last().unwrap().abs();
    let early = |t: &Table| {
        column(t, "plant.y")
            .take(50)
            .fold(0.0f64, |m, y| m.max(y.abs()))
    };
    assert!(last(&runs[0]) < early(&runs[0]), "case a decays");
    assert!(last(&runs[2]) < early(&runs[2]), "case c decays");
    assert!(last(&runs[1]) > 10.0 * early(&runs[1]), "case b grows");
}

/// Example 1's ARX model (36) at Ts = 0.1 s: A(z^-1), and B(z^-1) z^-1.
const MOTOR_A: [f64; 3] = [1.0, -1.088, 0.2369];
const MOTOR_B: [f64; 3] = [0.0, 0.009201, 0.005709];

/// The Real parameters `name[0..3]` that component `component` of `system` binds.
fn bound(system: &harness::ssp::System, component: &str, name: &str) -> Vec<f64> {
    let c = system
        .components
        .iter()
        .find(|c| c.name == component)
        .unwrap();
    (0..3)
        .map(|i| {
            let p = c
                .parameters
                .iter()
                .find(|p| p.name == format!("{name}[{i}]"));
            match p.map(|p| &p.value) {
                Some(harness::ssp::Value::Real(v)) => *v,
                other => panic!("{component}.{name}[{i}]: {other:?}"),
            }
        })
        .collect()
}

#[test]
fn example1_continuous_plant_is_the_arx_model_sampled() {
    let system = harness::ssp::load(system("example1_continuous")).unwrap();
    let motor = fmu_npc::continuous::inverse_zoh(&MOTOR_A, &MOTOR_B, 0.1).unwrap();
    for (name, computed) in [("num", &motor.num), ("den", &motor.den)] {
        let literal = bound(&system, "plant", name);
        let scale = computed.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (l, c)) in literal.iter().zip(computed.iter()).enumerate() {
            assert!(
                (l - c).abs() <= 1e-14 * scale,
                "{name}[{i}] = {l:e} in the scenario, {c:e} from inverse_zoh"
            );
        }
    }
}

#[test]
fn example1_continuous_at_ts_over_10_is_the_discrete_loop_at_the_sample_instants() {
    let discrete = run("example1_random25", Some("example1_reference.csv"));
    let continuous = run_at(
        "example1_continuous",
        Some("example1_continuous_reference.csv"),
        Some(0.01),
    );
    assert_eq!(
        continuous.times().len(),
        10 * (discrete.times().len() - 1) + 1
    );
    let y: Vec<f64> = column(&discrete, "plant.y").collect();
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.9, "the step was tracked");
    let y_continuous: Vec<f64> = column(&continuous, "plant.y").collect();
    let u_continuous: Vec<f64> = column(&continuous, "comp.u").collect();
    let ages: Vec<f64> = column(&discrete, "comp.age").collect();
    let ages_continuous: Vec<f64> = column(&continuous, "comp.age").collect();
    for (t, (y, age)) in y.iter().zip(&ages).enumerate() {
        let n = 10 * t;
        assert!((continuous.times()[n] - 0.1 * t as f64).abs() < 1e-12);
        assert!(
            (y_continuous[n] - y).abs() <= 1e-8 * scale,
            "sample {t}: {} vs the discrete loop's {y}",
            y_continuous[n]
        );
        assert_eq!(ages_continuous[n], *age, "sample {t}");
        // Between the samples the compensator holds u and the plant moves.
        if n + 10 <= u_continuous.len() {
            let held = &u_continuous[n..n + 10];
            assert!(held.iter().all(|u| u == &held[0]), "sample {t}: {held:?}");
        }
    }
    let between_moved = (0..y.len() - 1).any(|t| y_continuous[10 * t + 5] != y_continuous[10 * t]);
    assert!(between_moved, "the plant moves between the samples");
}
