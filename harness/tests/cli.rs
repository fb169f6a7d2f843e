//! The `harness` command line: regression checks, failures mid-run, and the
//! errors a user sees for systems that cannot run.

mod common;

use std::fs;
use std::path::Path;

use common::{harness, relative, text};

fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn system(name: &str) -> String {
    common::systems().join(name).to_string_lossy().into_owned()
}

fn random() -> String {
    system("example1_random25.ssd")
}

fn reference() -> String {
    system("example1_reference.csv")
}

#[test]
fn a_run_matches_its_golden_result_and_reports_a_changed_one() {
    let ok = harness(&[
        "run",
        &random(),
        "--input",
        &reference(),
        "--expect",
        "tests/golden/example1_random25.csv",
    ]);
    assert!(ok.status.success(), "{}", text(&ok));
    assert!(text(&ok).contains("matches"), "{}", text(&ok));
    assert!(text(&ok).contains("fwd: 201 packets sent"), "{}", text(&ok));

    // Change one value of the golden file: the first mismatch is named.
    let dir = scratch();
    let golden =
        fs::read_to_string(common::repo().join("tests/golden/example1_random25.csv")).unwrap();
    let mut lines: Vec<String> = golden.lines().map(str::to_string).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let column = header.iter().position(|c| *c == "plant.y").unwrap();
    let mut cells: Vec<String> = lines[120].split(',').map(str::to_string).collect();
    cells[column] = format!("{}", cells[column].parse::<f64>().unwrap() + 1e-6);
    lines[120] = cells.join(",");
    let changed = dir.path().join("changed.csv");
    fs::write(&changed, lines.join("\n") + "\n").unwrap();
    let bad = harness(&[
        "run",
        &random(),
        "--input",
        &reference(),
        "--expect",
        p(&changed),
    ]);
    assert!(!bad.status.success());
    assert!(
        text(&bad).contains("column plant.y, sample 119"),
        "{}",
        text(&bad)
    );
    // A looser tolerance accepts it.
    let loose = harness(&[
        "run",
        &random(),
        "--input",
        &reference(),
        "--expect",
        p(&changed),
        "--atol",
        "1e-5",
    ]);
    assert!(loose.status.success(), "{}", text(&loose));
}

#[test]
fn a_failing_fmu_call_mid_run_stops_cleanly_and_keeps_the_samples_before_it() {
    let dir = scratch();
    let input = dir.path().join("nan.csv");
    fs::write(&input, "time,gen.r\n0,0\n24,1\n50,NaN\n").unwrap();
    let out = dir.path().join("r.csv");
    let o = harness(&["run", &random(), "--input", p(&input), "--out", p(&out)]);
    assert!(!o.status.success());
    let message = text(&o);
    assert!(
        message.contains("sample 50")
            && message.contains("instance 'gen'")
            && message.contains("fmi2SetReal")
            && message.contains("'r' = NaN"),
        "{message}"
    );
    assert!(
        !out.exists(),
        "no file that could pass for a complete result"
    );
    let kept = fs::read_to_string(dir.path().join("r.incomplete.csv")).unwrap();
    assert_eq!(kept.lines().count(), 1 + 50, "the header and samples 0..49");
}

#[test]
fn a_non_finite_recorded_value_stops_the_run_unless_allowed() {
    // An unstable plant overflows: y(t) = 10 y(t-1) from y(0) = 1.
    let dir = scratch();
    let system = dir.path().join("overflow.ssd");
    let fmu = common::packed_fmus().join("ArxPlant.fmu");
    fs::write(
        &system,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="overflow"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="overflow">
    <ssd:Elements>
      <ssd:Component name="plant" source="{}">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
            <ssv:Parameter name="A[1]"><ssv:Real value="-10"/></ssv:Parameter>
            <ssv:Parameter name="y0[0]"><ssv:Real value="1"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="400"/>
</ssd:SystemStructureDescription>
"#,
            // A relative path: the reader rejects absolute ones.
            relative(dir.path(), &fmu)
        ),
    )
    .unwrap();
    let stopped = harness(&["run", p(&system)]);
    assert!(!stopped.status.success());
    assert!(
        text(&stopped).contains("plant.y is inf at sample 309"),
        "{}",
        text(&stopped)
    );
    let allowed = harness(&["run", p(&system), "--allow-non-finite"]);
    assert!(allowed.status.success(), "{}", text(&allowed));
}

#[test]
fn an_algebraic_loop_is_reported_with_its_variables() {
    // A zero-delay channel fed its own output: out.* depends on in.* now.
    let dir = scratch();
    let system = dir.path().join("loop.ssd");
    let fmu = relative(dir.path(), &common::packed_fmus().join("NetworkDelay.fmu"));
    fs::write(
        &system,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="loop"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="loop">
    <ssd:Elements><ssd:Component name="net" source="{fmu}"/></ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="net" startConnector="out.stamp" endElement="net" endConnector="in.stamp"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="10"/>
</ssd:SystemStructureDescription>
"#
        ),
    )
    .unwrap();
    let o = harness(&["run", p(&system)]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("algebraic loop")
            && text(&o).contains("net.in.stamp")
            && text(&o).contains("net.out.stamp"),
        "{}",
        text(&o)
    );
    // Jacobi stepping has no same-sample paths and runs.
    let jacobi = harness(&["run", p(&system), "--jacobi"]);
    assert!(jacobi.status.success(), "{}", text(&jacobi));
}

#[test]
fn jacobi_stepping_delays_the_same_sample_paths() {
    let dir = scratch();
    let out = dir.path().join("jacobi.csv");
    let o = harness(&[
        "run",
        &system("example1_delay_free.ssd"),
        "--input",
        &reference(),
        "--jacobi",
        "--out",
        p(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let expect = harness(&[
        "run",
        &system("example1_delay_free.ssd"),
        "--input",
        &reference(),
        "--jacobi",
        "--expect",
        "tests/golden/example1_delay_free.csv",
    ]);
    assert!(
        !expect.status.success(),
        "Jacobi must differ from dependency order here"
    );
}

#[test]
fn expand_writes_plain_ssp_that_runs_the_same() {
    let dir = scratch();
    let plain = common::systems().join("expanded-for-test.ssd");
    let o = harness(&["expand", &random(), "--out", p(&plain)]);
    assert!(o.status.success(), "{}", text(&o));
    let written = fs::read_to_string(&plain).unwrap();
    assert!(!written.contains("[0.."), "no index ranges are left");
    assert_eq!(written.matches("<ssd:Connection ").count(), 88);
    let out = dir.path().join("plain.csv");
    let run = harness(&[
        "run",
        p(&plain),
        "--input",
        &reference(),
        "--expect",
        "tests/golden/example1_random25.csv",
        "--out",
        p(&out),
    ]);
    fs::remove_file(&plain).unwrap();
    assert!(run.status.success(), "{}", text(&run));
}

#[test]
fn a_missing_input_column_variable_is_named() {
    let dir = scratch();
    let input = dir.path().join("in.csv");
    fs::write(&input, "time,gen.reference\n0,1\n").unwrap();
    let o = harness(&["run", &random(), "--input", p(&input)]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("column 'gen.reference' names no variable"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_ssp_archive_with_its_fmus_inside_runs_like_the_ssd() {
    // The archive holds SystemStructure.ssd and the FMUs under resources/.
    let dir = scratch();
    let ssd = fs::read_to_string(common::systems().join("example1_random25.ssd"))
        .unwrap()
        .replace("../../out/fmus/", "resources/");
    let archive = dir.path().join("example1_random25.ssp");
    let mut zip = zip::ZipWriter::new(fs::File::create(&archive).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("SystemStructure.ssd", options).unwrap();
    std::io::Write::write_all(&mut zip, ssd.as_bytes()).unwrap();
    for name in ["ArxPlant", "NpcCompensator", "NetworkDelay", "NpcGenerator"] {
        zip.start_file(format!("resources/{name}.fmu"), options)
            .unwrap();
        let bytes = fs::read(common::packed_fmus().join(format!("{name}.fmu"))).unwrap();
        std::io::Write::write_all(&mut zip, &bytes).unwrap();
    }
    zip.finish().unwrap();
    let o = harness(&[
        "run",
        p(&archive),
        "--input",
        &reference(),
        "--expect",
        common::repo()
            .join("tests/golden/example1_random25.csv")
            .to_str()
            .unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn stability_reads_the_design_from_the_generator_of_a_system() {
    // Example 2's generator (N = 2, f = 1) at its design point: eq. (29)
    // gives the delay-free loop's poles, C A + D B, largest |z| = 0.994435.
    let o = harness(&[
        "stability",
        &system("example2_case_a.ssd"),
        "--fwd",
        "2",
        "--bwd",
        "1",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("0.994435"), "{}", text(&o));
    // --set overrides a binding: without the controller the pendulum is unstable.
    let open = harness(&[
        "stability",
        &system("example2_case_a.ssd"),
        "--generator",
        "gen",
        "--set",
        "D[0]=0",
        "--set",
        "D[1]=0",
        "--set",
        "D[2]=0",
        "--fwd",
        "0",
        "--bwd",
        "0",
    ]);
    assert!(
        text(&open).to_lowercase().contains("unstable"),
        "{}",
        text(&open)
    );
    let unknown = harness(&[
        "stability",
        &system("example2_case_a.ssd"),
        "--generator",
        "plantx",
    ]);
    assert!(!unknown.status.success());
    assert!(
        text(&unknown).contains("no component 'plantx'"),
        "{}",
        text(&unknown)
    );
}

#[test]
fn stability_lists_the_roots_of_a_polynomial_spanning_64_decades() {
    // At k = 30, f = 200 the coefficients of (29) fall from 1 to 1e-64; the
    // scaled companion matrix still gives the certified largest modulus
    // 0.891815 of the nominal loop first, and the next ones near 0.80, where
    // the Newton polygon of the coefficients puts them.
    let far = harness(&[
        "stability",
        &system("example1_random25.ssd"),
        "--fwd",
        "30",
        "--bwd",
        "200",
    ]);
    assert!(far.status.success(), "{}", text(&far));
    let out = text(&far);
    assert!(out.contains("largest pole modulus 0.891814"), "{out}");
    assert!(!out.contains("beyond the certified bound"), "{out}");
    let moduli: Vec<f64> = out
        .lines()
        .filter_map(|l| l.split("|z| = ").nth(1))
        .map(|m| m.trim().parse().unwrap())
        .collect();
    assert_eq!(moduli.len(), 12, "{out}");
    assert!((moduli[0] - 0.891814541).abs() < 1e-9 && (moduli[1] - moduli[0]).abs() < 1e-9);
    assert!(
        moduli[2..].iter().all(|m| (0.79..0.81).contains(m)),
        "{out}"
    );
}

/// The column `name` of a run's CSV.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let j = header.iter().position(|c| *c == name).unwrap();
    lines
        .map(|l| l.split(',').nth(j).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_same_sample_bundle_with_system_connectors_runs_like_its_system() {
    let dir = scratch();
    let ssp = dir.path().join("example1.ssp");
    let o = harness(&[
        "bundle",
        &random(),
        "--timing",
        "same-sample",
        "--system-connectors",
        "--out",
        p(&ssp),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("(system inputs: r; system outputs: y)"),
        "{}",
        text(&o)
    );
    // The reference goes to the system input r, not to gen.r.
    let input = dir.path().join("r.csv");
    let reference = fs::read_to_string(reference()).unwrap();
    fs::write(&input, reference.replacen("time,gen.r", "time,r", 1)).unwrap();
    let out = dir.path().join("bundle.csv");
    let run = harness(&["run", p(&ssp), "--input", p(&input), "--out", p(&out)]);
    assert!(run.status.success(), "{}", text(&run));
    // The system output y is recorded last and is plant.y; without it the
    // result is the golden one, byte for byte.
    let written = fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = written.lines().next().unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"y"));
    let plant = header.iter().position(|c| *c == "plant.y").unwrap();
    let mut without_y = String::new();
    for line in written.lines() {
        let (rest, y) = line.rsplit_once(',').unwrap();
        if y != "y" {
            assert_eq!(rest.split(',').nth(plant), Some(y), "{line}");
        }
        without_y.push_str(rest);
        without_y.push('\n');
    }
    let golden =
        fs::read_to_string(common::repo().join("tests/golden/example1_random25.csv")).unwrap();
    assert!(
        without_y == golden,
        "the bundle's run differs from the golden file"
    );

    for (column, message) in [
        (
            "gen.r",
            "column 'gen.r': the input is already fed by a connection",
        ),
        (
            "y",
            "column 'y' is an output connector of the system, not an input",
        ),
    ] {
        fs::write(&input, format!("time,{column}\n0,1\n")).unwrap();
        let o = harness(&["run", p(&ssp), "--input", p(&input), "--stop-time", "2"]);
        assert!(!o.status.success());
        assert!(text(&o).contains(message), "{}", text(&o));
    }
}

/// The default bundle: the FMUs carry their parameters in the decoupled
/// timing, the reference is a SignalTable, and the system has no connector
/// of its own. Run in dependency order or Jacobi-style it gives the same
/// bytes, at h = Ts/6 (the step its FMUs ask for), and plant.y is the
/// golden one at the sample instants; its stability analysis is the
/// system's.
#[test]
fn a_decoupled_bundle_gives_one_result_whatever_the_order() {
    let dir = scratch();
    let ssp = dir.path().join("example1.ssp");
    let o = harness(&[
        "bundle",
        &random(),
        "--input",
        &reference(),
        "--out",
        p(&ssp),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for expected in [
        "decoupled timing at 6 or more communication steps per sample",
        "(system inputs: none; system outputs: none)",
    ] {
        assert!(text(&o).contains(expected), "{}", text(&o));
    }
    let run = |jacobi: bool| {
        let out = dir.path().join(format!("run-{jacobi}.csv"));
        let mut args = vec!["run", p(&ssp), "--out", p(&out)];
        if jacobi {
            args.push("--jacobi");
        }
        let o = harness(&args);
        assert!(o.status.success(), "{}", text(&o));
        assert!(
            text(&o).contains("1201 samples of 0.16666666666666666 s"),
            "{}",
            text(&o)
        );
        fs::read_to_string(&out).unwrap()
    };
    let ordered = run(false);
    assert!(ordered == run(true), "Jacobi stepping changed the result");
    let golden =
        fs::read_to_string(common::repo().join("tests/golden/example1_random25.csv")).unwrap();
    let (y, expected) = (column(&ordered, "plant.y"), column(&golden, "plant.y"));
    let sampled: Vec<f64> = y.iter().step_by(6).copied().collect();
    assert_eq!(sampled, expected, "plant.y at the sample instants");
    assert!(
        (expected[expected.len() - 1] - 1.0).abs() < 1e-3,
        "the step was tracked"
    );

    let analysis = |system: &str| {
        let o = harness(&["stability", system]);
        assert!(o.status.success(), "{}", text(&o));
        text(&o)
    };
    let last = |t: String| t.lines().last().unwrap().to_string();
    assert_eq!(last(analysis(p(&ssp))), last(analysis(&random())));
}

/// With a continuous plant the compensator holds its control for the
/// whole sample, which ages every control packet by a sample: the bundle
/// shifts the design, and the stability tool analyses the older packets.
#[test]
fn a_decoupled_bundle_of_a_continuous_plant_holds_the_control() {
    let dir = scratch();
    let ssp = dir.path().join("continuous.ssp");
    let system = p(&common::systems().join("example1_continuous.ssd")).to_owned();
    let input = p(&common::systems().join("example1_continuous_reference.csv")).to_owned();
    let o = harness(&["bundle", &system, "--input", &input, "--out", p(&ssp)]);
    assert!(o.status.success(), "{}", text(&o));
    for expected in [
        "decoupled timing at 5 or more communication steps per sample (h <= Ts/5)",
        "the control is held for the whole sample",
        "comp: N 25 -> 26",
        "gen: N 25 -> 26, preview 26 -> 27",
    ] {
        assert!(text(&o).contains(expected), "{}", text(&o));
    }
    let report = harness(&["stability", p(&ssp), "--fwd", "3"]);
    assert!(report.status.success(), "{}", text(&report));
    let bundled = text(&report);
    assert!(
        bundled.contains("a network delay k is a packet age of k + 1")
            && bundled.contains("forward delay k = 4, backward delay f = 25"),
        "{bundled}"
    );
    let same = text(&harness(&[
        "stability",
        &system,
        "--fwd",
        "4",
        "--set",
        "N=26",
    ]));
    let last = |t: &str| t.lines().last().unwrap().to_string();
    assert_eq!(last(&bundled), last(&same), "the age k + 1 is analysed");
}

/// What a decoupled bundle cannot carry is refused with the reason, and
/// nothing is written.
#[test]
fn decoupled_bundles_refuse_what_would_depend_on_the_master() {
    let dir = scratch();
    let continuous = fs::read_to_string(common::systems().join("example1_continuous.ssd")).unwrap();
    let random25 = fs::read_to_string(common::systems().join("example1_random25.ssd")).unwrap();
    let n = r#"<ssv:Parameter name="N"><ssv:Integer value="25"/></ssv:Parameter>"#;
    let longest = r#"<ssv:Parameter name="N"><ssv:Integer value="32"/></ssv:Parameter>"#;
    // FMUs the project did not write (another tool's name in them), and one
    // of another build (another GUID).
    let fmus = common::packed_fmus();
    let plant = dir.path().join("OtherPlant.fmu");
    common::archive::repack(&fmus.join("ArxPlant.fmu"), &plant, |name, bytes| {
        if name == "modelDescription.xml" {
            let text = String::from_utf8(bytes.to_vec()).unwrap();
            let generator = text
                .split("generationTool=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            common::archive::Entry::Replace(
                text.replace(generator, "another tool 1.0").into_bytes(),
            )
        } else {
            common::archive::Entry::Keep
        }
    });
    let generator = dir.path().join("OldGenerator.fmu");
    common::archive::repack(&fmus.join("NpcGenerator.fmu"), &generator, |name, bytes| {
        if name == "modelDescription.xml" {
            let text = String::from_utf8(bytes.to_vec()).unwrap();
            let guid = text
                .split("guid=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            common::archive::Entry::Replace(
                text.replace(guid, "{00000000-0000-0000-0000-000000000000}")
                    .into_bytes(),
            )
        } else {
            common::archive::Entry::Keep
        }
    });
    let sources = common::moved_system(&random25, dir.path());
    let fmu_uri = relative(dir.path(), &common::packed_fmus());
    for (name, system, message) in [
        (
            "long.ssd",
            common::moved_system(&continuous, dir.path()).replace(n, longest),
            "component comp: NpcCompensator parameter N = 32: the decoupled timing needs N + 1 \
             = 33, beyond 32",
        ),
        (
            "foreign.ssd",
            sources.replace(&format!("{fmu_uri}/ArxPlant.fmu"), "OtherPlant.fmu"),
            "component plant (",
        ),
        (
            "old.ssd",
            sources.replace(&format!("{fmu_uri}/NpcGenerator.fmu"), "OldGenerator.fmu"),
            "OldGenerator.fmu is a NpcGenerator FMU of another build",
        ),
    ] {
        let path = dir.path().join(name);
        fs::write(&path, system).unwrap();
        let out = dir.path().join("x.ssp");
        let o = harness(&["bundle", p(&path), "--out", p(&out)]);
        assert!(!o.status.success(), "{name}: {}", text(&o));
        assert!(text(&o).contains(message), "{name}: {}", text(&o));
        if name == "foreign.ssd" {
            assert!(
                text(&o).contains("is not an FMU of this project, and it has parameter values"),
                "{}",
                text(&o)
            );
        }
        assert!(!out.exists(), "{name}: nothing is written");
    }
}

#[test]
fn bundle_arguments_that_cannot_work_are_named() {
    let dir = scratch();
    for (args, message) in [
        (
            vec!["--out", "x.zip"],
            "x.zip: an SSP archive's name ends in .ssp",
        ),
        (
            vec!["--out", "x.ssp", "--output", "plant.u"],
            "--output 'plant.u': component 'plant' has no Real, Integer or Boolean output 'u'",
        ),
        (
            vec!["--out", "x.ssp", "--output", "pump.y"],
            "--output 'pump.y': expected [NAME=]component.variable naming a component",
        ),
        (
            vec![
                "--out",
                "x.ssp",
                "--output",
                "u=comp.u",
                "--output",
                "u=comp.age",
            ],
            "the system has a connector named 'u' already",
        ),
    ] {
        let args: Vec<String> = args
            .into_iter()
            .map(|a| match a {
                "x.zip" | "x.ssp" => p(&dir.path().join(a)).to_owned(),
                other => other.to_owned(),
            })
            .collect();
        let mut all = vec!["bundle".to_owned(), random()];
        all.extend(args);
        let all: Vec<&str> = all.iter().map(String::as_str).collect();
        let o = harness(&all);
        assert!(!o.status.success(), "{all:?}");
        assert!(text(&o).contains(message), "{}", text(&o));
        assert!(!dir.path().join("x.ssp").exists(), "nothing is left behind");
        let left: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "no temporary file is left: {left:?}");
    }
}

/// A bundle is a result file like any other: it may not overwrite what it
/// is made from, nor a folder, and its folder must exist.
#[test]
fn a_bundle_never_replaces_its_own_system_or_a_folder() {
    let dir = scratch();
    let ssp = dir.path().join("a.ssp");
    assert!(
        harness(&["bundle", &random(), "--out", p(&ssp)])
            .status
            .success()
    );
    let before = fs::read(&ssp).unwrap();
    let folder = dir.path().join("d.ssp");
    fs::create_dir(&folder).unwrap();
    let missing = dir.path().join("nope").join("x.ssp");
    for (out, message) in [
        (&ssp, "--out names the system"),
        (&folder, "is a folder; give a file name"),
        (&missing, "its folder"),
    ] {
        let o = harness(&["bundle", p(&ssp), "--out", p(out)]);
        assert!(!o.status.success(), "{}", out.display());
        assert!(text(&o).contains(message), "{}", text(&o));
    }
    assert_eq!(fs::read(&ssp).unwrap(), before, "the bundle is untouched");
    let mut left: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    left.sort();
    assert_eq!(left, ["a.ssp", "d.ssp"], "no temporary file is left");
}

#[test]
fn pack_writes_the_platforms_chosen_and_checks_each_binary() {
    let dir = scratch();
    let so = harness::pack::host_binary().unwrap().path;
    let linux = format!("linux64={}", p(&so));
    let out = dir.path().join("fmus");
    let o = harness(&[
        "pack",
        "--out",
        p(&out),
        "--platform",
        "linux64",
        "--binary",
        &linux,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let library = fs::read(&so).unwrap();
    let fmu = fs::File::open(out.join("ArxPlant.fmu")).unwrap();
    let mut archive = zip::ZipArchive::new(fmu).unwrap();
    let binaries: Vec<String> = (0..archive.len())
        .map(|i| archive.by_index(i).unwrap().name().unwrap().into_owned())
        .filter(|n| n.starts_with("binaries/"))
        .collect();
    assert_eq!(binaries, ["binaries/linux64/ArxPlant.so"]);
    let packed = archived(&out.join("ArxPlant.fmu"), "binaries/linux64/ArxPlant.so");
    assert!(packed == library, "the .so is packed as given");

    let win = format!("win64={}", p(&so));
    for (args, message) in [
        (
            vec!["--platform", "darwin64"],
            "platform 'darwin64': the FMUs ship linux64 and win64 only",
        ),
        (
            vec!["--platform", "win64", "--binary", &win],
            "is a linux64 binary (an x86-64 ELF shared library), not a win64 binary (an x86-64 PE32+ DLL)",
        ),
        (
            vec!["--platform", "win64", "--binary", &linux],
            "linux64 is not among the platforms packed (--platform)",
        ),
        (vec!["--binary", "linux64"], "expected PLATFORM=PATH"),
    ] {
        let other = dir.path().join("other");
        let mut all = vec!["pack", "--out", p(&other)];
        all.extend(args);
        let o = harness(&all);
        assert!(!o.status.success(), "{all:?}");
        assert!(text(&o).contains(message), "{}", text(&o));
        assert!(!other.exists(), "nothing is written");
    }
}

/// The rows of a CSV file as maps from its header's names.
fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, f64>> {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(|v| match v {
                    "true" => 1.0,
                    "false" => 0.0,
                    v => v.parse().unwrap(),
                }))
                .collect()
        })
        .collect()
}

#[test]
fn the_model_error_grid_has_the_polynomial_roots_without_error() {
    // Example 2 case c: gains 0.9, 1, 1.1 against delays 0..2. At gain 1
    // the exact loop's modulus is the largest root modulus of (29), found
    // from the polynomial by the ordinary grid; a 10 % error either way
    // makes some delay unstable, and the heat map is written.
    let dir = scratch();
    let (errors, grid, png) = (
        dir.path().join("errors.csv"),
        dir.path().join("grid.csv"),
        dir.path().join("map.png"),
    );
    let case_c = system("example2_case_c.ssd");
    let out = harness(&[
        "stability",
        &case_c,
        "--model-error",
        "gain=0.9..1.1:0.1",
        "--fwd",
        "0..2",
        "--out",
        p(&errors),
        "--plot",
        p(&png),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(
        text(&out).contains("gain 1: constant delays stable at every k; random delays stable"),
        "{}",
        text(&out)
    );
    let polynomial = harness(&["stability", &case_c, "--fwd", "0..2", "--out", p(&grid)]);
    assert!(polynomial.status.success(), "{}", text(&polynomial));
    let roots = csv_rows(&grid);
    let rows = csv_rows(&errors);
    assert_eq!(rows.len(), 9);
    for row in rows.iter().filter(|r| r["gain"] == 1.0) {
        let k = row["fwd"];
        let root = roots.iter().find(|r| r["fwd"] == k).unwrap()["max_pole_modulus"];
        assert!(
            (row["constant_modulus"] - root).abs() < 1e-6 * root,
            "k = {k}: {row:?}, eq. (29) {root}"
        );
        assert!(row["mss_radius"] < 1.0, "{row:?}");
    }
    for gain in [0.9, 1.1] {
        assert!(
            rows.iter()
                .any(|r| r["gain"] == gain && r["constant_modulus"] > 1.0),
            "gain {gain}: {rows:?}"
        );
    }
    assert!(fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let refused = harness(&[
        "stability",
        &case_c,
        "--model-error",
        "gain=1",
        "--fwd",
        "3",
    ]);
    assert!(!refused.status.success());
    assert!(
        text(&refused)
            .contains("--fwd '3': with --model-error a delay is at most the design's N = 2"),
        "{}",
        text(&refused)
    );
}

/// The bytes of the entry `name` of the zip archive `archive`.
fn archived(archive: &Path, name: &str) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(fs::File::open(archive).unwrap()).unwrap();
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut zip.by_name(name).unwrap(), &mut bytes).unwrap();
    bytes
}

#[test]
fn model_descriptions_writes_the_committed_ones() {
    let dir = scratch();
    let o = harness(&["model-descriptions", "--out", p(dir.path())]);
    assert!(o.status.success(), "{}", text(&o));
    let committed = common::repo().join("modelDescription");
    let mut compared = 0;
    for folder in ["", "decoupled"] {
        for entry in fs::read_dir(committed.join(folder)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "xml") {
                let written = dir.path().join(folder).join(path.file_name().unwrap());
                assert!(
                    fs::read(&written).unwrap() == fs::read(&path).unwrap(),
                    "{} differs from the committed one",
                    written.display()
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 12, "six models in two timings");
}

#[test]
fn pack_with_the_decoupled_timing_writes_the_decoupled_descriptions() {
    let dir = scratch();
    let so = harness::pack::host_binary().unwrap().path;
    let linux = format!("linux64={}", p(&so));
    let out = dir.path().join("fmus");
    let o = harness(&[
        "pack",
        "--out",
        p(&out),
        "--platform",
        "linux64",
        "--binary",
        &linux,
        "--timing",
        "decoupled",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let committed = common::repo().join("modelDescription/decoupled");
    for entry in fs::read_dir(&committed).unwrap() {
        let path = entry.unwrap().path();
        let model = path.file_stem().unwrap().to_str().unwrap();
        let fmu = out.join(format!("{model}.fmu"));
        assert!(
            archived(&fmu, "modelDescription.xml") == fs::read(&path).unwrap(),
            "{model}.fmu does not carry {}",
            path.display()
        );
    }
}
