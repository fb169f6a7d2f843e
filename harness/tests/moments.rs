//! `harness moments` against `harness sweep` of the same system: the exact
//! expected sum of squared errors and the per-trial costs of the FMU loop.

mod common;

use common::{harness, moved_system, text};
use std::fs;
use std::path::Path;

/// Example 1 random25 cut to N = f = 4 (delays 0..4 in both channels,
/// preview 5), with the plant's `B[0]` and noise as given, written to `dir`.
fn small_example1(dir: &Path, plant_b0: &str, noise_std: f64) -> String {
    let text = fs::read_to_string(common::repo().join("tests/systems/example1_random25.ssd"))
        .unwrap()
        .replace("value=\"25\"", "value=\"4\"")
        .replace("value=\"26\"", "value=\"5\"")
        .replacen("value=\"0.009201\"", &format!("value=\"{plant_b0}\""), 1)
        .replacen(
            "<ssv:Parameter name=\"y0[0]\">",
            &format!(
                "<ssv:Parameter name=\"noiseStd\"><ssv:Real value=\"{noise_std}\"/></ssv:Parameter>\
                 <ssv:Parameter name=\"y0[0]\">"
            ),
            1,
        );
    let path = dir.join("small.ssd");
    fs::write(&path, moved_system(&text, dir)).unwrap();
    path.display().to_string()
}

/// The figure `name` of `harness moments --json` output.
fn figure(json: &str, name: &str) -> f64 {
    let at = json.find(&format!("\"{name}\": ")).expect(name) + name.len() + 4;
    let end = json[at..].find([',', '}']).unwrap() + at;
    json[at..end].parse().unwrap_or(f64::NAN)
}

/// `harness moments SYSTEM --json` with the reference of Example 1.
fn moments(system: &str, stop: &str) -> String {
    let input = common::repo().join("tests/systems/example1_reference.csv");
    let out = harness(&[
        "moments",
        system,
        "--input",
        input.to_str().unwrap(),
        "--stop-time",
        stop,
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out));
    String::from_utf8(out.stdout).unwrap()
}

/// The sse of each trial of a sweep over `seeds`, the error `error`.
fn swept_costs(dir: &Path, system: &str, stop: &str, seeds: &str, error: &str) -> Vec<f64> {
    let input = common::repo().join("tests/systems/example1_reference.csv");
    let results = dir.join("trials.csv");
    let out = harness(&[
        "sweep",
        system,
        "--input",
        input.to_str().unwrap(),
        "--stop-time",
        stop,
        "--seeds",
        seeds,
        "--error",
        error,
        "--out",
        results.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let table = fs::read_to_string(&results).unwrap();
    let mut lines = table.lines();
    let column = lines
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "sse")
        .expect("an sse column");
    lines
        .map(|l| l.split(',').nth(column).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn an_exact_model_has_the_delay_free_cost_in_every_trial() {
    // Delays within N and f, no noise: every trial costs the same, and the
    // expected cost is that cost.
    let dir = tempfile::tempdir().unwrap();
    let system = small_example1(dir.path(), "0.009201", 0.0);
    let json = moments(&system, "80");
    let expected = figure(&json, "expected_sse");
    let costs = swept_costs(dir.path(), &system, "80", "0..9", "plant.y:gen.r@5");
    for sse in &costs {
        assert!(
            (sse - expected).abs() <= 1e-9 * expected,
            "a trial's sse {sse}, E[sse] {expected}"
        );
    }
    assert!(expected > 1.0, "{json}");
    assert!(figure(&json, "mss_radius") < 1.0, "{json}");
}

#[test]
fn the_expected_cost_lies_in_the_confidence_interval_of_a_sweep() {
    // 10 % model error and plant noise: the costs spread. 800 trials; the
    // exact E[sse] must lie within 3.29 standard errors (99.9 %).
    let dir = tempfile::tempdir().unwrap();
    let system = small_example1(dir.path(), "0.0101211", 0.01);
    let json = moments(&system, "80");
    let expected = figure(&json, "expected_sse");
    let costs = swept_costs(dir.path(), &system, "80", "0..799", "plant.y:gen.r@5");
    let n = costs.len() as f64;
    let mean = costs.iter().sum::<f64>() / n;
    let std = (costs.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let half_width = 3.29 * std / n.sqrt();
    assert!(
        (mean - expected).abs() <= half_width,
        "E[sse] {expected}, the sweep's mean {mean} ± {half_width}"
    );
    // The interval is narrow enough to tell: under 2 % of the mean.
    assert!(half_width < 0.02 * mean, "{mean} ± {half_width}");
    assert!(figure(&json, "stationary_variance_y") > 0.0, "{json}");
}

#[test]
fn a_constant_backward_delay_above_f_is_the_loop_of_the_fmus() {
    // Case b: both delays 2 > f = 1. Constant delays make every trial the
    // same run; the exact model predicts it, and its growth.
    let dir = tempfile::tempdir().unwrap();
    let ssd = fs::read_to_string(dir_system("example2_case_b.ssd")).unwrap();
    let path = dir.path().join("case_b.ssd");
    fs::write(&path, moved_system(&ssd, dir.path())).unwrap();
    let system = path.to_str().unwrap();
    let out = harness(&[
        "moments",
        system,
        "--stop-time",
        "8",
        "--error",
        "plant.y",
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let json = String::from_utf8(out.stdout).unwrap();
    let expected = figure(&json, "expected_sse");
    for sse in swept_costs(dir.path(), system, "8", "0..2", "plant.y") {
        assert!(
            (sse - expected).abs() <= 1e-9 * expected,
            "a trial's sse {sse}, E[sse] {expected}"
        );
    }
    assert!(
        expected > 0.0 && figure(&json, "mss_radius") > 1.0,
        "{json}"
    );
}

#[test]
fn what_the_model_cannot_represent_is_refused_by_name() {
    // Case b with another fallback than the hold, and losing nearly every
    // measurement (the age would have to be followed too far).
    let dir = tempfile::tempdir().unwrap();
    let case_b = fs::read_to_string(dir_system("example2_case_b.ssd")).unwrap();
    for (component, parameter, message) in [
        (
            "comp",
            "<ssv:Parameter name=\"fallback\"><ssv:Integer value=\"1\"/></ssv:Parameter>",
            "component comp: fallback 1 is not modelled",
        ),
        (
            "bwd",
            "<ssv:Parameter name=\"dropProbability\"><ssv:Real value=\"0.99\"/></ssv:Parameter>",
            "component bwd: a measurement is lost with probability 0.99: its age would have to \
             be followed over 2750 samples (at most 1000)",
        ),
    ] {
        // The parameter goes into the named component's parameter set.
        let at = case_b.find(&format!("name=\"{component}\"")).unwrap();
        let insert = at + case_b[at..].find("<ssv:Parameter ").unwrap();
        let ssd = format!("{}{parameter}{}", &case_b[..insert], &case_b[insert..]);
        let path = dir.path().join("case_b.ssd");
        fs::write(&path, moved_system(&ssd, dir.path())).unwrap();
        let out = harness(&["moments", path.to_str().unwrap(), "--stop-time", "10"]);
        assert!(!out.status.success());
        assert!(text(&out).contains(message), "{}", text(&out));
    }
}

fn dir_system(name: &str) -> std::path::PathBuf {
    common::repo().join("tests/systems").join(name)
}

#[test]
fn a_forward_trace_counts_as_its_empirical_distribution() {
    // Delays 0, 1, 2, 3, 4 in turn are, as independent draws, the uniform
    // law on 0..4: the same moments to rounding, with the model error that
    // makes delays matter. A lost packet in the trace changes them.
    let dir = tempfile::tempdir().unwrap();
    let uniform = small_example1(dir.path(), "0.0101211", 0.0);
    let traced = |name: &str, entries: &str| {
        let trace = dir.path().join(format!("{name}.txt"));
        fs::write(&trace, entries).unwrap();
        let seed = "<ssv:Parameter name=\"seed\"><ssv:Integer value=\"1\"/>";
        let text = fs::read_to_string(&uniform).unwrap().replacen(
            seed,
            &format!(
                "<ssv:Parameter name=\"trace\"><ssv:String value=\"{}\"/></ssv:Parameter>{seed}",
                trace.display()
            ),
            1,
        );
        let path = dir.path().join(format!("{name}.ssd"));
        fs::write(&path, text).unwrap();
        figure(&moments(path.to_str().unwrap(), "60"), "expected_sse")
    };
    let expected = figure(&moments(&uniform, "60"), "expected_sse");
    let cycle = traced("cycle", "0\n1\n2\n3\n4\n");
    assert!(
        (cycle - expected).abs() <= 1e-12 * expected,
        "{cycle} vs {expected}"
    );
    let lossy = traced("lossy", "0\n1\n2\ndrop\n4\n");
    assert!(
        lossy.is_finite() && (lossy - expected).abs() > 1e-6 * expected,
        "{lossy}"
    );
}

#[test]
fn the_fan_chart_is_a_png_and_may_not_replace_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let system = small_example1(dir.path(), "0.009201", 0.02);
    let fan = dir.path().join("fan.png");
    let out = harness(&[
        "moments",
        &system,
        "--stop-time",
        "40",
        "--plot",
        fan.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(fs::read(&fan).unwrap().starts_with(b"\x89PNG\r\n\x1a\n"));
    let out = harness(&["moments", &system, "--stop-time", "40", "--plot", &system]);
    assert!(!out.status.success());
    assert!(text(&out).contains("--plot"), "{}", text(&out));
    assert!(fs::read_to_string(&system).unwrap().contains("<ssd:System"));
}

#[test]
fn stability_with_random_delays_runs_the_plant_as_wired() {
    // Case c with the plant's gain 10 % above the generator's model: the
    // paper's model (35) knows only the model and certifies it; the exact
    // model runs the plant of the system, which a constant delay of 2
    // destabilises. Its figures equal those of --model-error gain=1.1 (the
    // error applied to the model) and of harness moments (the system's
    // channels): three readings of one loop.
    let dir = tempfile::tempdir().unwrap();
    let ssd = fs::read_to_string(dir_system("example2_case_c.ssd"))
        .unwrap()
        .replacen("value=\"-0.005041\"", "value=\"-0.0055451\"", 2);
    let path = dir.path().join("case_c.ssd");
    fs::write(&path, moved_system(&ssd, dir.path())).unwrap();
    let system = path.to_str().unwrap();
    let out = harness(&["stability", system, "--random", "2"]);
    assert!(out.status.success(), "{}", text(&out));
    let report = String::from_utf8(out.stdout).unwrap();
    assert!(
        report.contains("the plant as wired departs from the generator's model"),
        "{report}"
    );
    let (paper, exact) = report.split_once("\nexact model").unwrap();
    assert!(paper.contains("verdict: STABLE"), "{report}");
    assert!(exact.contains("verdict: UNSTABLE"), "{report}");
    let last_number = |line: &str| -> f64 { line.rsplit(' ').next().unwrap().parse().unwrap() };
    let persisting = exact
        .lines()
        .find(|l| l.contains("modes that can persist"))
        .map(last_number)
        .unwrap();
    let radius: f64 = exact
        .split_once("  radius ")
        .unwrap()
        .1
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();

    let grid = dir.path().join("errors.csv");
    // The packed mirror: the repository's out/fmus may not exist yet.
    let nominal = common::systems().join("example2_case_c.ssd");
    let out = harness(&[
        "stability",
        nominal.to_str().unwrap(),
        "--model-error",
        "gain=1.1",
        "--fwd",
        "2",
        "--out",
        grid.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let row = fs::read_to_string(&grid).unwrap();
    let values: Vec<f64> = row
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(persisting > 1.0, "{report}");
    assert!(
        (persisting - values[2]).abs() < 1e-6,
        "{persisting} against {row}"
    );
    assert!((radius - values[3]).abs() < 1e-6, "{radius} against {row}");
    let out = harness(&["moments", system, "--stop-time", "10", "--json"]);
    assert!(out.status.success(), "{}", text(&out));
    let json = String::from_utf8(out.stdout).unwrap();
    assert!(
        (radius - figure(&json, "mss_radius")).abs() < 1e-6,
        "{json}"
    );
}

#[test]
fn a_backward_trace_counts_as_its_empirical_distribution() {
    // Case c's measurements delayed 0, 1, 2, 3 in turn (beyond f = 1) are,
    // as independent draws, the uniform law on 0..3: the same moments, with
    // the noise that makes the measurement's age matter.
    let dir = tempfile::tempdir().unwrap();
    let case_c = fs::read_to_string(dir_system("example2_case_c.ssd"))
        .unwrap()
        .replacen(
            "<ssv:Parameter name=\"delayMax\"><ssv:Integer value=\"1\"/>",
            "<ssv:Parameter name=\"delayMax\"><ssv:Integer value=\"3\"/>",
            1,
        )
        .replacen(
            "<ssv:Parameter name=\"y0[0]\">",
            "<ssv:Parameter name=\"noiseStd\"><ssv:Real value=\"0.01\"/></ssv:Parameter>\
             <ssv:Parameter name=\"y0[0]\">",
            1,
        );
    let trace = dir.path().join("cycle.txt");
    fs::write(&trace, "0\n1\n2\n3\n").unwrap();
    let seed = "<ssv:Parameter name=\"seed\"><ssv:Integer value=\"2\"/>";
    assert!(case_c.contains(seed));
    let traced = case_c.replacen(
        seed,
        &format!(
            "<ssv:Parameter name=\"trace\"><ssv:String value=\"{}\"/></ssv:Parameter>{seed}",
            trace.display()
        ),
        1,
    );
    let run = |name: &str, ssd: &str| {
        let path = dir.path().join(name);
        fs::write(&path, moved_system(ssd, dir.path())).unwrap();
        let out = harness(&[
            "moments",
            path.to_str().unwrap(),
            "--stop-time",
            "30",
            "--json",
        ]);
        assert!(out.status.success(), "{}", text(&out));
        String::from_utf8(out.stdout).unwrap()
    };
    let (uniform, cycle) = (run("uniform.ssd", &case_c), run("cycle.ssd", &traced));
    for name in ["expected_sse", "mss_radius"] {
        let (a, b) = (figure(&uniform, name), figure(&cycle, name));
        assert!((a - b).abs() <= 1e-9 * a.abs(), "{name}: {a} vs {b}");
    }
    // The measurement chain is there: more states than the packets' alone.
    assert!(figure(&cycle, "states") > 8.0, "{cycle}");
}

#[test]
fn the_moments_file_of_example1_is_its_one_run() {
    // An exact model makes delays within the design invisible: the mean of
    // y is the golden run's y at every sample, its deviation zero.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("moments.csv");
    let system = common::systems().join("example1_random25.ssd");
    let input = common::systems().join("example1_reference.csv");
    let out = harness(&[
        "moments",
        system.to_str().unwrap(),
        "--input",
        input.to_str().unwrap(),
        "--stop-time",
        "200",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let column = |path: &Path, name: &str| -> Vec<(f64, f64)> {
        let table = fs::read_to_string(path).unwrap();
        let mut lines = table.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let j = header.iter().position(|c| *c == name).expect(name);
        lines
            .map(|l| {
                let fields: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
                (fields[0], fields[j])
            })
            .collect()
    };
    let golden: std::collections::HashMap<u64, f64> = column(
        &common::repo().join("tests/golden/example1_random25.csv"),
        "plant.y",
    )
    .into_iter()
    .map(|(t, y)| (t.to_bits(), y))
    .collect();
    let means = column(&csv, "plant.y mean");
    assert_eq!(means.len(), 201, "one row per sample of 0..=200");
    for ((t, mean), (_, std)) in means.iter().zip(column(&csv, "plant.y std")) {
        let y = golden[&t.to_bits()];
        assert!(
            (mean - y).abs() <= 1e-9 * y.abs().max(1.0),
            "t = {t}: {mean} vs {y}"
        );
        assert!(std <= 1e-6, "t = {t}: std {std}");
    }
}
