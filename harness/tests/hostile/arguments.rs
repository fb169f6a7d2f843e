//! Arguments that crashed the tools: every count is checked against its
//! documented limit with checked arithmetic, and the refusal names the
//! argument; a closed standard output is an error, never a panic.

use crate::Scratch;
use std::process::{Command, Stdio};

fn scenario() -> String {
    crate::common::systems()
        .join("example1_random25.ssd")
        .to_string_lossy()
        .into_owned()
}

/// `n` values of a Real parameter: `0,1,...`.
fn values(n: usize) -> String {
    (0..n)
        .map(|v| format!("0.{v}"))
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn sweep_counts_are_checked_before_anything_runs() {
    let dir = Scratch::new();
    let system = scenario();
    let sweep = |extra: &[&str]| {
        let mut args = vec!["sweep", &system, "--error", "plant.y", "--stop-time", "5"];
        args.extend(extra);
        dir.harness(&args)
    };
    // The full range of i64: its count wrapped to 0 and divided by it.
    let full = format!("{}..{}", i64::MIN, i64::MAX);
    sweep(&[&format!("--seeds={full}")]).refused(
        &[
            &format!("--seeds {full}"),
            "more than 16777216 seeds per cell",
        ],
        60.0,
        300.0,
    );
    // A channel of 64 results per thread was allocated up front.
    sweep(&["--threads", "1000000"]).refused(
        &["--threads 1000000: the threads are 1..=256"],
        60.0,
        300.0,
    );
    // 128^3 cells: a vector per cell was allocated before the first trial.
    let axis = values(128);
    let (a, b, c) = (
        format!("plant.noiseStd={axis}"),
        format!("plant.B[0]={axis}"),
        format!("plant.B[1]={axis}"),
    );
    sweep(&["--vary", &a, "--vary", &b, "--vary", &c]).refused(
        &["--vary: the grid has more than 1048576 cells"],
        60.0,
        300.0,
    );
    // More threads than trials start no idle threads, and the run is whole.
    let o = sweep(&["--seeds", "0..2", "--threads", "256"]);
    o.ran(120.0, 600.0);
    assert!(o.stdout.contains("3 trials of 6 samples"), "{}", o.stdout);
    assert!(o.stdout.contains("on 3 thread(s)"), "{}", o.stdout);
    assert!(dir.names().is_empty(), "{:?}", dir.names());
}

#[test]
fn stability_grids_are_bounded_before_any_point_is_computed() {
    let dir = Scratch::new();
    let system = scenario();
    let stability = |extra: &[&str]| {
        let mut args = vec!["stability", &system];
        args.extend(extra);
        dir.harness(&args)
    };
    stability(&["--fwd", "0..18446744073709551615"]).refused(
        &["--fwd '0..18446744073709551615': a delay of the grid is at most 2000 samples"],
        60.0,
        300.0,
    );
    stability(&["--fwd", "0..100", "--bwd", "0..2000"]).refused(
        &["--fwd/--bwd '101 x 2001': 202101 grid points are more than 100000"],
        60.0,
        300.0,
    );
    // Without --bwd the grid takes the design's backward delay.
    stability(&["--set", "feedbackDelay=5000"]).refused(
        &["--bwd '5000': a delay of the grid is at most 2000 samples (without --bwd"],
        60.0,
        300.0,
    );
    stability(&["--threads", "100000"]).refused(
        &["--threads 100000: the threads are 1..=256"],
        60.0,
        300.0,
    );
}

/// Runs the harness with its standard output a pipe closed before it
/// writes: (exit code, standard error).
fn with_stdout_closed(dir: &Scratch, args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(dir.path(""))
        .env("TMPDIR", dir.path("tmp"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn a_closed_standard_output_is_an_error_not_a_panic() {
    let dir = Scratch::new();
    let system = scenario();
    let out = dir.path("r.csv");
    let out_arg = out.to_str().unwrap();
    for args in [
        vec!["run", &system, "--stop-time", "5", "--out", out_arg],
        vec!["sweep", &system, "--error", "plant.y", "--stop-time", "5"],
        vec!["stability", &system],
    ] {
        let (code, stderr) = with_stdout_closed(&dir, &args);
        assert_eq!(code, Some(1), "{args:?}: {stderr}");
        // (`writing the standard output: ...`; stability: `writing the report: ...`)
        assert!(
            stderr.contains("writing the ") && stderr.contains(": Broken pipe"),
            "{args:?}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    // The results were written before the summary was refused.
    let lines = std::fs::read_to_string(&out).unwrap().lines().count();
    assert_eq!(lines, 7, "a header and 6 samples");
    assert_eq!(std::fs::read_dir(dir.path("tmp")).unwrap().count(), 0);
}
