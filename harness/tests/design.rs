//! `harness design` from the command line: a loop designed for a plant that
//! is none of the paper's, run through the FMUs under random delays within
//! the design, follows the nominal delay-free response computed here from
//! the transfer function `B D / (C A + D B)`; bad specifications are
//! refused with the argument named.

mod common;

use common::{harness, text};
use std::collections::HashMap;
use std::fs;

/// `"name": value` pairs of the design's JSON line.
fn parameters(json: &str) -> HashMap<String, f64> {
    json.trim()
        .trim_start_matches('{')
        .trim_end_matches('}')
        .split(", ")
        .map(|field| {
            let (name, value) = field.split_once(": ").unwrap();
            (name.trim_matches('"').to_string(), value.parse().unwrap())
        })
        .collect()
}

fn coefficients(p: &HashMap<String, f64>, name: &str) -> Vec<f64> {
    (0..)
        .map_while(|i| p.get(&format!("{name}[{i}]")).copied())
        .collect()
}

fn product(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// y = B D / (C A + D B) r for `samples` samples, r(τ) = 1 from τ = preview
/// (the generator's input at s stands for r(s + preview)), from the
/// design's parameters.
fn nominal_response(p: &HashMap<String, f64>, samples: usize) -> Vec<f64> {
    let (a, b, c, d) = (
        coefficients(p, "A"),
        coefficients(p, "B"),
        coefficients(p, "C"),
        coefficients(p, "D"),
    );
    let num = product(&b, &d);
    let (ca, db) = (product(&c, &a), product(&d, &b));
    let den: Vec<f64> = (0..ca.len().max(db.len()))
        .map(|i| ca.get(i).unwrap_or(&0.0) + db.get(i).unwrap_or(&0.0))
        .collect();
    let preview = p["preview"] as usize;
    let r = |t: usize| if t >= preview { 1.0 } else { 0.0 };
    let mut y: Vec<f64> = Vec::new();
    for t in 0..samples {
        let mut acc: f64 = (0..num.len())
            .filter(|&j| j <= t)
            .map(|j| num[j] * r(t - j))
            .sum();
        for j in 1..den.len() {
            if j <= t {
                acc -= den[j] * y[t - j];
            }
        }
        y.push(acc / den[0]);
    }
    y
}

#[test]
fn a_designed_loop_follows_the_nominal_response_through_the_fmus_under_random_delays() {
    // A lightly damped oscillator 2 / (s² + 0.6 s + 1), sampled at Ts = 1,
    // a dominant pair of bandwidth 0.8 and damping 0.8 with integral
    // action; forward delays up to 5, backward up to 3.
    let out = harness(&[
        "design",
        "--continuous",
        "2/1,0.6,1",
        "--ts",
        "1",
        "--bandwidth",
        "0.8",
        "--damping",
        "0.8",
        "--fwd",
        "5",
        "--bwd",
        "3",
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let p = parameters(&String::from_utf8(out.stdout).unwrap());
    let (a, b, c, d) = (
        coefficients(&p, "A"),
        coefficients(&p, "B"),
        coefficients(&p, "C"),
        coefficients(&p, "D"),
    );
    assert_eq!((a.len(), b.len(), c.len(), d.len()), (3, 2, 2, 3));
    assert_eq!((p["N"], p["feedbackDelay"], p["preview"]), (5.0, 3.0, 6.0));

    // Example 1's system with the design bound over it: same polynomial
    // sizes, Ts = 1, delays random in 0..5 and 0..3.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("step.csv");
    fs::write(&input, "time,gen.r\n0,1\n").unwrap();
    let results = dir.path().join("run.csv");
    let mut sets = Vec::new();
    for (name, value) in &p {
        if name != "Ts" {
            sets.push(format!("gen.{name}={value}"));
        }
        if name.starts_with('A') || name.starts_with('B') || name == "delay" {
            sets.push(format!("plant.{name}={value}"));
        }
    }
    sets.extend(["comp.N=5", "fwd.delayMax=5", "bwd.delayMax=3"].map(String::from));
    let system = common::systems().join("example1_random25.ssd");
    let mut args = vec![
        "run".to_string(),
        system.display().to_string(),
        "--input".into(),
        input.display().to_string(),
        "--stop-time".into(),
        "80".into(),
        "--record".into(),
        "plant.y".into(),
        "--out".into(),
        results.display().to_string(),
    ];
    for s in &sets {
        args.push("--set".into());
        args.push(s.clone());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = harness(&args);
    assert!(out.status.success(), "{}", text(&out));
    let rows: Vec<f64> = fs::read_to_string(&results)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();

    let y = nominal_response(&p, rows.len());
    let preview = p["preview"] as usize;
    assert_eq!(rows.len(), 81);
    for (t, (fmu, nominal)) in rows.iter().zip(&y).enumerate() {
        assert!(
            (fmu - nominal).abs() <= 1e-9,
            "t = {t}: the FMUs give {fmu}, the nominal loop {nominal}"
        );
    }
    assert!((y[80] - 1.0).abs() < 1e-3 && y[preview + 2] > 0.1, "{y:?}");
}

/// `plant.y` of a run, one value per row of its CSV.
fn recorded(path: &std::path::Path) -> Vec<f64> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn the_out_archive_runs_the_users_plant_continuous_and_discrete() {
    // The oscillator as G(s) (ContinuousPlant, run at Ts/10) and as the
    // design's G(z) (ArxPlant), delays random in 0..6 and 0..3: at the
    // samples both give the nominal response from the design's own
    // parameters.
    let dir = tempfile::tempdir().unwrap();
    let fmus = common::packed_fmus().display().to_string();
    let input = dir.path().join("step.csv");
    fs::write(&input, "time,gen.r\n0,1\n").unwrap();
    let designed = |plant: &[&str], out: &std::path::Path| {
        let mut args = vec!["design"];
        args.extend(plant);
        args.extend(["--ts", "0.5", "--bandwidth", "0.5", "--damping", "0.8"]);
        args.extend(["--fwd", "6", "--bwd", "3", "--json", "--fmu-dir", &fmus]);
        let out_text = out.display().to_string();
        args.extend(["--out", &out_text]);
        let done = harness(&args);
        assert!(done.status.success(), "{}", text(&done));
        let stderr = String::from_utf8_lossy(&done.stderr).into_owned();
        assert!(stderr.contains(&format!("wrote {out_text}")), "{stderr}");
        parameters(&String::from_utf8(done.stdout).unwrap())
    };
    let run = |ssp: &std::path::Path, step: &str, name: &str| {
        let results = dir.path().join(name);
        let (ssp, input, out) = (
            ssp.display().to_string(),
            input.display().to_string(),
            results.display().to_string(),
        );
        let args = [
            "run",
            &ssp,
            "--input",
            &input,
            "--step",
            step,
            "--stop-time",
            "40",
            "--record",
            "plant.y",
            "--out",
            &out,
        ];
        let done = harness(&args);
        assert!(done.status.success(), "{}", text(&done));
        recorded(&results)
    };
    let continuous = dir.path().join("continuous.ssp");
    let p = designed(&["--continuous", "2/1,0.6,1"], &continuous);
    let fine: Vec<f64> = run(&continuous, "0.05", "continuous.csv")
        .into_iter()
        .step_by(10)
        .collect();
    let (a, b) = (coefficients(&p, "A"), coefficients(&p, "B"));
    assert_eq!((a.len(), b.len(), p["delay"]), (3, 2, 1.0));
    let fraction = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    let discrete_plant = format!("{}/{}", fraction(&b), fraction(&a));
    let discrete = dir.path().join("discrete.ssp");
    let q = designed(&["--discrete", &discrete_plant], &discrete);
    let sampled = run(&discrete, "0.5", "discrete.csv");
    let nominal = nominal_response(&p, 81);
    assert_eq!((fine.len(), sampled.len()), (81, 81));
    for t in 0..81 {
        for (what, y) in [("ContinuousPlant", fine[t]), ("ArxPlant", sampled[t])] {
            assert!(
                (y - nominal[t]).abs() <= 1e-9,
                "t = {t}: {what} gives {y}, the nominal loop {}",
                nominal[t]
            );
        }
    }
    assert!(
        (nominal[80] - 1.0).abs() < 1e-3 && nominal[12] > 0.1,
        "{nominal:?}"
    );
    assert!((q["D[0]"] - p["D[0]"]).abs() < 1e-9 * p["D[0]"].abs());
}

#[test]
fn specifications_that_cannot_be_met_are_refused_by_name() {
    for (args, message) in [
        (
            vec!["--poles", "1.2"],
            "poles: pole 1.2+0i has |z| = 1.200000 >= 1",
        ),
        (vec!["--poles", "0.5+0.1i"], "has no conjugate"),
        (
            vec!["--poles", "0.1,0.2,0.3,0.4"],
            "4 poles given: a plant with deg A = 2, deg B = 1 and integral action places 3",
        ),
        (vec!["--poles", "0.5", "--fwd", "40"], "fwd: 40 exceeds 32"),
        (vec!["--poles", "x"], "--poles: 'x' is not a number"),
    ] {
        let mut all = vec!["design", "--continuous", "2/1,0.6,1", "--ts", "1"];
        if !args.contains(&"--fwd") {
            all.extend(["--fwd", "5"]);
        }
        all.extend(["--bwd", "3"]);
        all.extend(args);
        let out = harness(&all);
        assert!(!out.status.success(), "{all:?}");
        assert!(text(&out).contains(message), "{all:?}: {}", text(&out));
    }
    let improper = harness(&[
        "design",
        "--continuous",
        "1,0/1,1",
        "--ts",
        "1",
        "--poles",
        "0.5",
        "--fwd",
        "1",
        "--bwd",
        "1",
    ]);
    assert!(
        text(&improper).contains("num: G(s) must be strictly proper"),
        "{}",
        text(&improper)
    );
}
