//! `harness sweep` from the command line, and how every command writes its
//! output files: rows that `harness run --set` reproduces, results that do
//! not depend on the threads, arguments refused before any trial, and
//! output files that follow no planted link, never mix two runs and never
//! overwrite an input.

mod common;

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

use common::{harness, text};

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn system() -> String {
    common::systems()
        .join("example1_random25.ssd")
        .to_string_lossy()
        .into_owned()
}

fn reference() -> String {
    common::systems()
        .join("example1_reference.csv")
        .to_string_lossy()
        .into_owned()
}

/// A CSV as a header and rows of cells (no quoted commas in these files).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

const STUDY: [&str; 12] = [
    "--seeds",
    "3..5",
    "--vary",
    "fwd.delayMax,bwd.delayMax=5,30",
    "--vary",
    "comp.compensate=true,false",
    "--vary",
    "plant.noiseStd,plant.B[0]=0.01:0.009201,0.03:0.0085",
    "--error",
    "plant.y:gen.r@26",
    "--stop-time",
    "120",
];

fn sweep(extra: &[&str]) -> Output {
    let system = system();
    let reference = reference();
    let mut args = vec!["sweep", &system, "--input", &reference];
    args.extend(STUDY);
    args.extend(extra);
    harness(&args)
}

#[test]
fn every_row_names_the_values_that_reproduce_its_trial_with_run_set() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.csv");
    let o = sweep(&["--out", p(&out), "--threads", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("24 trials of 121 samples"),
        "{}",
        text(&o)
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(rows.len(), 24);
    let column = |name: &str| header.iter().position(|c| c == name).unwrap();
    let first_cost = column("sse");
    // The parameter columns: after trial and seed, before the costs.
    let parameters = &header[2..first_cost];
    assert_eq!(
        parameters,
        [
            "fwd.delayMax",
            "bwd.delayMax",
            "comp.compensate",
            "plant.noiseStd",
            "plant.B[0]",
            "plant.seed",
            "bwd.seed",
            "fwd.seed"
        ]
    );
    for trial in [0usize, 7, 13, 22] {
        let row = &rows[trial];
        assert_eq!(row[column("trial")], trial.to_string());
        assert_eq!(row[column("status")], "ok");
        let run_out = dir.path().join(format!("run{trial}.csv"));
        let sets: Vec<String> = parameters
            .iter()
            .zip(&row[2..first_cost])
            .flat_map(|(name, value)| ["--set".to_string(), format!("{name}={value}")])
            .collect();
        let system = system();
        let reference = reference();
        let mut args = vec![
            "run",
            &system,
            "--input",
            &reference,
            "--stop-time",
            "120",
            "--record",
            "plant.y,gen.r,comp.starved,fwd.dropped",
            "--out",
            p(&run_out),
        ];
        args.extend(sets.iter().map(String::as_str));
        let r = harness(&args);
        assert!(r.status.success(), "{}", text(&r));
        // The run's own error, computed here: e(t) = y(t) - gen.r(t - 26).
        let (_, samples) = read_csv(&run_out);
        let value = |n: usize, j: usize| samples[n][j].parse::<f64>().unwrap();
        let (mut sse, mut iae, mut max_abs, mut starved) = (0.0, 0.0, 0.0f64, 0);
        for n in 0..samples.len() {
            let e = value(n, 1) - value(n.saturating_sub(26), 2);
            let e = if n < 26 { value(n, 1) - value(0, 2) } else { e };
            sse += e * e;
            iae += e.abs();
            max_abs = max_abs.max(e.abs());
            starved += value(n, 3) as i64;
        }
        let reported = |name: &str| row[column(name)].parse::<f64>().unwrap();
        assert!(
            (reported("sse") - sse).abs() <= 1e-12 * sse,
            "trial {trial}"
        );
        assert!(
            (reported("iae") - iae).abs() <= 1e-12 * iae,
            "trial {trial}"
        );
        assert_eq!(reported("max_abs"), max_abs, "trial {trial}");
        assert_eq!(row[column("comp.starved")], starved.to_string());
        let dropped = &samples.last().unwrap()[4];
        assert_eq!(&row[column("fwd.dropped")], dropped, "trial {trial}");
    }
    // The cells differ, and so do the seeds within a cell.
    let costs: std::collections::BTreeSet<&String> = rows.iter().map(|r| &r[first_cost]).collect();
    assert_eq!(costs.len(), 24);
}

#[test]
fn results_are_the_same_for_any_number_of_threads_and_as_parquet() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one.csv");
    let two = dir.path().join("two.csv");
    let parquet = dir.path().join("two.parquet");
    let plot = dir.path().join("two.png");
    for (out, threads) in [(&one, "1"), (&two, "3")] {
        let o = sweep(&["--out", p(out), "--threads", threads]);
        assert!(o.status.success(), "{}", text(&o));
    }
    assert_eq!(fs::read(&one).unwrap(), fs::read(&two).unwrap());
    let o = sweep(&["--out", p(&parquet), "--plot", p(&plot)]);
    assert!(o.status.success(), "{}", text(&o));
    let bytes = fs::read(&parquet).unwrap();
    assert!(bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"));
    assert!(fs::read(&plot).unwrap().starts_with(b"\x89PNG"));
    // The summary has one line per cell with its quantiles.
    let summary = text(&o);
    assert!(summary.contains("q05 sse"), "{summary}");
    assert_eq!(summary.lines().count(), 1 + 8 + 1, "{summary}");
    // Nothing but the results is left in the folder.
    let mut names: Vec<String> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["one.csv", "two.csv", "two.parquet", "two.png"]);
}

#[test]
fn the_per_sample_moments_add_up_to_each_cells_mean_cost() {
    // E[Σ e²] = Σ (mean² + population variance) sample by sample: the
    // moments file against the trials' own sse, cell by cell.
    let dir = tempfile::tempdir().unwrap();
    let (out, moments) = (dir.path().join("trials.csv"), dir.path().join("m.csv"));
    let o = sweep(&["--out", p(&out), "--moments", p(&moments)]);
    assert!(o.status.success(), "{}", text(&o));
    let (header, trials) = read_csv(&out);
    let sse = header.iter().position(|h| h == "sse").unwrap();
    let text = fs::read_to_string(&moments).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "\"fwd.delayMax,bwd.delayMax\",comp.compensate,\"plant.noiseStd,plant.B[0]\",time,trials,mean,std"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let (cells, seeds) = (8, 3);
    assert_eq!(rows.len() % cells, 0);
    let samples = rows.len() / cells;
    assert!(samples > 100, "{samples}");
    for (cell, rows) in rows.chunks(samples).enumerate() {
        let number = |row: &[&str], k: usize| row[k].parse::<f64>().unwrap();
        let from_moments: f64 = rows
            .iter()
            .map(|r| {
                assert_eq!(r[4], "3");
                let (mean, std) = (number(r, 5), number(r, 6));
                mean * mean + std * std * 2.0 / 3.0
            })
            .sum();
        let from_trials: f64 = trials[cell * seeds..(cell + 1) * seeds]
            .iter()
            .map(|t| t[sse].parse::<f64>().unwrap())
            .sum::<f64>()
            / 3.0;
        assert!(
            (from_moments - from_trials).abs() <= 1e-9 * from_trials,
            "cell {cell}: {from_moments} against {from_trials}"
        );
        assert_eq!(number(&rows[1], 3) - number(&rows[0], 3), 1.0);
    }
}

#[test]
fn bad_sweep_arguments_are_refused_before_any_trial_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.csv");
    let system = system();
    let reference = reference();
    let cases: [(&[&str], &str); 9] = [
        (
            &["--vary", "fwd.delayMax=1,99999"],
            "--vary fwd.delayMax=1,99999: fwd.delayMax = 99999 is outside its range [0, 10000]",
        ),
        (
            &["--vary", "net.delayMax=1"],
            "--vary net.delayMax=1: 'net.delayMax' names no component of the system",
        ),
        (
            &["--vary", "fwd.delay=1"],
            "component 'fwd' (NetworkDelay) has no parameter 'delay'",
        ),
        (
            &["--vary", "fwd.out.stamp=1"],
            "fwd.out.stamp is output, not a parameter",
        ),
        (
            &["--vary", "fwd.dropProbability=x"],
            "fwd.dropProbability = 'x': not a finite real number",
        ),
        (
            &["--vary", "fwd.seed=1"],
            "fwd.seed is a seed: its values come from --seeds",
        ),
        (&["--vary", "comp.N="], "--vary comp.N=: no values"),
        (
            &["--seeds", "9..3"],
            "--seeds: 9..3 is empty: B must be at least A",
        ),
        (
            &["--error", "plant.q"],
            "--error plant.q: 'plant.q' names no Real, Integer or Boolean variable",
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["sweep", &system, "--input", &reference, "--out", p(&out)];
        if !extra.contains(&"--error") {
            args.extend(["--error", "plant.y"]);
        }
        args.extend(extra);
        let o = harness(&args);
        assert!(!o.status.success(), "{extra:?}");
        assert!(text(&o).contains(expected), "{extra:?}: {}", text(&o));
        assert!(!text(&o).contains("trials of"), "{}", text(&o));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0, "{extra:?}");
    }
}

#[test]
fn symbolic_links_planted_at_predictable_names_are_not_followed() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    fs::write(&victim, "precious").unwrap();
    let names = [
        "r.csv.part",
        "r.part",
        "r.incomplete.csv.part",
        "r.png.part",
        "plain.ssd.part",
    ];
    for name in names {
        std::os::unix::fs::symlink(&victim, dir.path().join(name)).unwrap();
    }
    // (A link at the destination itself is refused: tests/hostile/outputs.rs.)
    let out = dir.path().join("r.csv");
    let png = dir.path().join("r.png");
    let o = harness(&[
        "run",
        &system(),
        "--input",
        &reference(),
        "--out",
        p(&out),
        "--plot",
        p(&png),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let plain = dir.path().join("plain.ssd");
    let o = harness(&["expand", &system(), "--out", p(&plain)]);
    assert!(o.status.success(), "{}", text(&o));
    // A run that fails keeps its samples under the incomplete name.
    let nan = dir.path().join("nan.csv");
    fs::write(&nan, "time,gen.r\n0,0\n24,1\n50,NaN\n").unwrap();
    let o = harness(&["run", &system(), "--input", p(&nan), "--out", p(&out)]);
    assert!(!o.status.success());
    assert_eq!(fs::read_to_string(&victim).unwrap(), "precious");
    assert!(!fs::symlink_metadata(&out).unwrap().is_symlink());
    let golden = fs::read(common::repo().join("tests/golden/example1_random25.csv")).unwrap();
    assert_eq!(
        fs::read(&out).unwrap(),
        golden,
        "the complete result is byte-identical"
    );
    let kept = fs::read_to_string(dir.path().join("r.incomplete.csv")).unwrap();
    assert_eq!(kept.lines().count(), 51);
    for name in names {
        assert!(
            fs::symlink_metadata(dir.path().join(name))
                .unwrap()
                .is_symlink()
        );
    }
}

#[test]
fn two_runs_sharing_one_out_leave_one_complete_result() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shared.csv");
    let runs: Vec<_> = ["150", "200"]
        .iter()
        .map(|stop| {
            Command::new(env!("CARGO_BIN_EXE_harness"))
                .args([
                    "run",
                    &system(),
                    "--input",
                    &reference(),
                    "--stop-time",
                    stop,
                ])
                .args(["--out", p(&out)])
                .spawn()
                .unwrap()
        })
        .collect();
    for mut r in runs {
        assert!(r.wait().unwrap().success());
    }
    let golden =
        fs::read_to_string(common::repo().join("tests/golden/example1_random25.csv")).unwrap();
    let result = fs::read_to_string(&out).unwrap();
    // All 201 rows of one run, or the first 151 of the other: never a mix.
    let short: String = golden.lines().take(152).map(|l| format!("{l}\n")).collect();
    assert!(
        result == golden || result == short,
        "{} lines",
        result.lines().count()
    );
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file left"
    );
}

#[test]
fn a_failed_run_or_expand_leaves_the_previous_results_in_place() {
    // The CSV, the PNG and the expanded SSD reach their names only when
    // complete: a run that fails after its outputs were created, and an
    // expand whose system is refused, leave the old files as they were.
    let dir = tempfile::tempdir().unwrap();
    let (out, png, plain) = (
        dir.path().join("r.csv"),
        dir.path().join("r.png"),
        dir.path().join("plain.ssd"),
    );
    for path in [&out, &png, &plain] {
        fs::write(path, "the previous result").unwrap();
    }
    let nan = dir.path().join("nan.csv");
    fs::write(&nan, "time,gen.r\n0,0\n24,1\n50,NaN\n").unwrap();
    let o = harness(&[
        "run",
        &system(),
        "--input",
        p(&nan),
        "--out",
        p(&out),
        "--plot",
        p(&png),
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("NaN"), "{}", text(&o));
    let broken = dir.path().join("broken.ssd");
    fs::write(&broken, "<ssd:SystemStructureDescription").unwrap();
    let o = harness(&["expand", p(&broken), "--out", p(&plain)]);
    assert!(!o.status.success(), "{}", text(&o));
    for path in [&out, &png, &plain] {
        assert_eq!(
            fs::read_to_string(path).unwrap(),
            "the previous result",
            "{}",
            path.display()
        );
    }
    let mut names: Vec<String> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "broken.ssd",
            "nan.csv",
            "plain.ssd",
            "r.csv",
            "r.incomplete.csv",
            "r.png"
        ],
        "no temporary file is left"
    );
}

#[test]
fn an_output_naming_an_input_or_a_folder_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("reference.csv");
    fs::copy(reference(), &input).unwrap();
    let before = fs::read(&input).unwrap();
    let system = system();
    let fmu = common::packed_fmus().join("ArxPlant.fmu");
    let missing = dir.path().join("no/such/folder/r.csv");
    let same_input = dir.path().join(".").join("reference.csv");
    let cases: [(&str, &str, &str); 6] = [
        (
            "--out",
            p(&same_input),
            "--out names the input CSV (--input)",
        ),
        ("--out", &system, "--out names the system"),
        ("--out", p(&fmu), "--out names an FMU of the system"),
        ("--out", p(dir.path()), "is a folder"),
        ("--plot", p(&missing), "does not exist"),
        // No one, root included, creates files in /proc: found before the run.
        (
            "--out",
            "/proc/harness-r.csv",
            "cannot create a file in /proc",
        ),
    ];
    for (flag, path, expected) in cases {
        let o = harness(&["run", &system, "--input", p(&input), flag, path]);
        assert!(!o.status.success(), "{flag} {path}");
        assert!(text(&o).contains(expected), "{flag} {path}: {}", text(&o));
        assert!(
            !text(&o).contains("samples of"),
            "refused before the run: {}",
            text(&o)
        );
    }
    assert_eq!(fs::read(&input).unwrap(), before);
    let o = harness(&[
        "sweep",
        &system,
        "--input",
        p(&input),
        "--error",
        "plant.y",
        "--out",
        p(&input),
    ]);
    assert!(
        text(&o).contains("--out names the input CSV (--input)"),
        "{}",
        text(&o)
    );
    assert_eq!(fs::read(&input).unwrap(), before);
    let o = harness(&["sweep", &system, "--error", "plant.y", "--out", "x.txt"]);
    assert!(
        text(&o).contains("the results file is .csv or .parquet"),
        "{}",
        text(&o)
    );
    let o = harness(&["expand", &system, "--out", &system]);
    assert!(text(&o).contains("--out names the system"), "{}", text(&o));
}

#[test]
fn a_failing_trial_is_recorded_with_the_fmus_message_and_the_sweep_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let o = harness(&[
        "sweep",
        &system(),
        "--input",
        &reference(),
        "--seeds",
        "0..1",
        "--error",
        "plant.y",
        "--vary",
        "fwd.delayMin=0,30",
        "--out",
        p(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("2 failed"), "{}", text(&o));
    let results = fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = results.lines().collect();
    assert_eq!(lines.len(), 1 + 4);
    assert!(
        lines[1].starts_with("0,0,0,") && lines[1].ends_with(",ok"),
        "{}",
        lines[1]
    );
    // Trial 2: fwd.delayMin = 30 above delayMax = 25, refused by the FMU,
    // its message quoted in the status column, the costs NaN.
    assert!(lines[3].starts_with("2,0,30,"), "{}", lines[3]);
    assert!(lines[3].contains(",NaN,NaN,NaN,"), "{}", lines[3]);
    assert!(
        lines[3].contains("fmi2ExitInitializationMode") && lines[3].contains("delayMin"),
        "{}",
        lines[3]
    );
}
