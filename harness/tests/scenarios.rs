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
    let system = harness::ssp::load(system(name)).unwrap();
    let options = RunOptions {
        input: input.map(|f| common::systems().join(f)),
        ..RunOptions::default()
    };
    master::run(&system, &options)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .table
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
