//! Small files that ask for much work: index ranges expanded millions of
//! times, runs of 10^12 samples, a model description of line feeds, and
//! the sizes at which lookups by name and the scheduler must stay linear.

use crate::common::archive::{Entry, repack};
use crate::{Scratch, bindings, fmu, plant_with_description, system};
use harness::fmu::Fmu;
use harness::master::{self, RunOptions};
use harness::ssp;
use std::fs;
use std::io::Write;
use std::path::PathBuf;

/// Two plants, `a` and `b`.
fn two_plants(dir: &Scratch, name: &str, inside: &str, a_body: &str) -> PathBuf {
    let plant = fmu("ArxPlant");
    system(
        dir,
        name,
        &[("a", &plant, a_body), ("b", &plant, "")],
        inside,
        "startTime=\"0\" stopTime=\"5\"",
    )
}

#[test]
fn index_ranges_expand_to_at_most_a_million_connections_and_connectors() {
    let dir = Scratch::new();
    // 300 connections of 100,000 pairs each: 3e7 connections from 36 KB.
    let connections: String = (0..300)
        .map(|i| {
            format!(
                "<ssd:Connection startElement=\"a\" startConnector=\"y{i}[0..99999]\" \
                 endElement=\"b\" endConnector=\"u{i}[0..99999]\"/>\n"
            )
        })
        .collect();
    let ssd = two_plants(
        &dir,
        "connections.ssd",
        &format!("<ssd:Connections>{connections}</ssd:Connections>"),
        "",
    );
    assert!(fs::metadata(&ssd).unwrap().len() < 64 << 10);
    let says = ["the system has more than 1000000 connections once index ranges are expanded"];
    let ssd = ssd.to_str().unwrap();
    dir.harness(&["run", ssd]).refused(&says, 30.0, 300.0);
    let expanded = dir.harness(&["expand", ssd, "--out", "plain.ssd"]);
    expanded.refused(&says, 30.0, 300.0);
    assert!(expanded.new_files.is_empty(), "{:?}", expanded.new_files);

    // 160 declarations of 100,000 connectors each.
    let connectors: String = (0..160)
        .map(|i| format!("<ssd:Connector name=\"c{i}[0..99999]\" kind=\"input\"/>\n"))
        .collect();
    let ssd = two_plants(
        &dir,
        "connectors.ssd",
        "",
        &format!("<ssd:Connectors>{connectors}</ssd:Connectors>"),
    );
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &["the system has more than 1000000 connectors once index ranges are expanded"],
        30.0,
        300.0,
    );
}

/// The plant alone, with `experiment` and its `Ts` bound to `ts`, in a
/// system file of its own.
fn plant_run(dir: &Scratch, experiment: &str, ts: &str) -> PathBuf {
    let body = bindings(&[("Ts".into(), format!("<ssv:Real value=\"{ts}\"/>"))]);
    system(
        dir,
        &format!("plant-{}.ssd", dir.names().len()),
        &[("plant", &fmu("ArxPlant"), &body)],
        "",
        experiment,
    )
}

#[test]
fn the_number_of_samples_is_bounded_from_every_source() {
    let dir = Scratch::new();
    let too_many = "more than the 10000000 a run may have (--max-samples)";
    for stop in ["1e12", "1e300"] {
        let ssd = plant_run(&dir, &format!("startTime=\"0\" stopTime=\"{stop}\""), "1");
        dir.harness(&["run", ssd.to_str().unwrap()])
            .refused(&[too_many], 30.0, 200.0);
    }
    let ssd = plant_run(&dir, "startTime=\"0\" stopTime=\"10\"", "1e-300");
    dir.harness(&["run", ssd.to_str().unwrap()])
        .refused(&[too_many], 30.0, 200.0);

    let ssd = plant_run(&dir, "startTime=\"0\" stopTime=\"10\"", "1");
    let ssd = ssd.to_str().unwrap();
    for stop in ["inf", "NaN"] {
        dir.harness(&["run", ssd, "--stop-time", stop]).refused(
            &[&format!(
                "stop time {stop}: the stop time must be a finite number"
            )],
            30.0,
            200.0,
        );
    }
    dir.harness(&["run", ssd, "--stop-time", "1e12"])
        .refused(&[too_many], 30.0, 200.0);
    dir.harness(&["run", ssd, "--step", "1e-300"])
        .refused(&[too_many], 30.0, 200.0);
    dir.harness(&["run", ssd, "--step", "0"]).refused(
        &["--step 0: the step size must be finite and > 0"],
        30.0,
        200.0,
    );
    let ssd_nan = plant_run(&dir, "startTime=\"0\" stopTime=\"10\"", "NaN");
    dir.harness(&["run", ssd_nan.to_str().unwrap()]).refused(
        &["the step size NaN from the components' step parameter Ts is not finite and > 0"],
        30.0,
        200.0,
    );
    // The limit is the user's to raise.
    dir.harness(&["run", ssd, "--max-samples", "10"]).refused(
        &["makes 11 communication points, more than the 10 a run"],
        30.0,
        200.0,
    );
    dir.harness(&["run", ssd, "--max-samples", "11"])
        .ran(30.0, 300.0);
    // 21 points of a step of 10^6 over Ts = 1: each point ran a million of
    // the plant's samples, 2.1e7 in all.
    dir.harness(&["run", ssd, "--step", "1e6", "--stop-time", "2e7"])
        .refused(
            &[
                "plant.Ts = 1: steps of 1000000 run 1000000 of its samples at each of the 21 \
                 communication points, 21000000 in all, more than the 10000000",
            ],
            30.0,
            200.0,
        );
    // A sweep's trial that sets the period so: that trial fails, named.
    let system = crate::common::systems().join("example1_random25.ssd");
    let o = dir.harness(&[
        "sweep",
        system.to_str().unwrap(),
        "--error",
        "plant.y",
        "--vary",
        "plant.Ts=1,1e-6",
    ]);
    o.ran(60.0, 300.0);
    assert!(o.stdout.contains("2 trials of 201 samples"), "{}", o.stdout);
    assert!(o.stdout.contains("1 failed"), "{}", o.stdout);
    assert!(
        o.stdout
            .contains("first failure, trial 1: plant.Ts = 1e-6: steps of 1 run 1000000"),
        "{}",
        o.stdout
    );
}

#[test]
fn default_step_sizes_from_a_model_description_are_checked() {
    let dir = Scratch::new();
    for (step, says) in [
        ("NaN", "NaN is not a finite number"),
        ("inf", "inf is not a finite"),
    ] {
        let path = plant_with_description(&dir, &format!("step-{step}.fmu"), |md| {
            md.replacen("stepSize=\"1\"", &format!("stepSize=\"{step}\""), 1)
        });
        let e = Fmu::open(&path).unwrap_err().to_string();
        assert!(
            e.contains("attribute 'stepSize'") && e.contains(says),
            "{e}"
        );
    }
    // A finite step that is no step: found when the run needs it (a
    // generic master, which takes the default step, not Ts).
    let path = plant_with_description(&dir, "step-negative.fmu", |md| {
        md.replacen("stepSize=\"1\"", "stepSize=\"-1\"", 1)
    });
    let ssd = system(
        &dir,
        "negative.ssd",
        &[("plant", &path, "")],
        "",
        "stopTime=\"10\"",
    );
    let system = ssp::load(&ssd).unwrap();
    let e = master::Plan::new(&system, RunOptions::default())
        .err()
        .unwrap();
    assert!(
        e.message.contains(
            "the step size -1 from the components' default experiment stepSize in their model \
             descriptions is not finite and > 0; give --step"
        ),
        "{e}"
    );
}

/// ArxPlant.fmu at `dir/name` with its model description changed by `edit`
/// and deflated, so that a huge description makes a small archive.
fn deflated_plant(dir: &Scratch, name: &str, mut edit: impl FnMut(&str) -> String) -> PathBuf {
    let path = dir.path(name);
    let stored = dir.path("stored.fmu");
    repack(&fmu("ArxPlant"), &stored, |_, _| Entry::Keep);
    let mut source = zip::ZipArchive::new(fs::File::open(&stored).unwrap()).unwrap();
    let mut zip = zip::ZipWriter::new(fs::File::create(&path).unwrap());
    let deflated = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for i in 0..source.len() {
        let entry = source.by_index(i).unwrap();
        if entry.name().unwrap() != "modelDescription.xml" {
            zip.raw_copy_file(entry).unwrap();
            continue;
        }
        let mut text = String::new();
        std::io::Read::read_to_string(&mut { entry }, &mut text).unwrap();
        zip.start_file("modelDescription.xml", deflated).unwrap();
        zip.write_all(edit(&text).as_bytes()).unwrap();
    }
    zip.finish().unwrap();
    fs::remove_file(&stored).unwrap();
    path
}

#[test]
fn a_dependency_list_costs_no_more_than_a_set_of_variables() {
    // 64 MiB of "1 " deflate to a fraction of a megabyte; parsed whole, the
    // list took eight bytes per index (3.3 GB for 600 MB of it).
    let dir = Scratch::new();
    let path = deflated_plant(&dir, "ones.fmu", |text| {
        let ones = "1 ".repeat(32 << 20);
        text.replace(
            "<Unknown index=\"33\" dependencies=\"\"/>",
            &format!("<Unknown index=\"33\" dependencies=\"{ones}\"/>"),
        )
    });
    assert!(fs::metadata(&path).unwrap().len() < 32 << 20);
    let ssd = system(
        &dir,
        "ones.ssd",
        &[("plant", &path, "")],
        "",
        "stopTime=\"5\"",
    );
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &["<Unknown> attribute 'dependencies': 1 is listed twice: the dependencies are a set"],
        60.0,
        250.0,
    );
}

#[test]
fn a_model_description_of_tiny_elements_costs_a_small_multiple_of_its_text() {
    // 64 MiB of `<a/>` deflate to a fraction of a megabyte; their tree took
    // up to the 2 GiB bound (50 times the text).
    let dir = Scratch::new();
    let path = deflated_plant(&dir, "tiny.fmu", |text| {
        let tiny = "<a/>".repeat(16 << 20);
        text.replace(
            "<ModelVariables>",
            &format!("<VendorAnnotations>{tiny}</VendorAnnotations><ModelVariables>"),
        )
    });
    assert!(fs::metadata(&path).unwrap().len() < 32 << 20);
    let ssd = system(
        &dir,
        "tiny.ssd",
        &[("plant", &path, "")],
        "",
        "stopTime=\"5\"",
    );
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &["more than 16 times their text and 4194304 bytes"],
        60.0,
        250.0,
    );
}

#[test]
fn line_feeds_in_a_model_description_cost_no_more_than_their_bytes() {
    // 256 MiB of line feeds deflate to a quarter of a megabyte; the old
    // reader's table of line starts made 2.4 GB of them.
    let dir = Scratch::new();
    let feeds = "\n".repeat(256 << 20);
    let mut line = 0;
    let path = deflated_plant(&dir, "feeds.fmu", |text| {
        // An error after the feeds: its line counts every one of them.
        let at = text.find("<Outputs>").unwrap();
        let at = at + text[at..].find("<Unknown").unwrap();
        line = 1 + text[..at].matches('\n').count() + (256 << 20);
        format!(
            "{}{feeds}<Unknown index=\"999\"/>{}",
            &text[..at],
            &text[at..]
        )
    });
    assert!(
        fs::metadata(&path).unwrap().len() < 32 << 20,
        "the debug binary and 256 KiB"
    );
    let ssd = system(
        &dir,
        "feeds.ssd",
        &[("plant", &path, "")],
        "",
        "stopTime=\"5\"",
    );
    // The file itself is read whole: its 256 MiB and little more.
    let outcome = dir.harness(&["run", ssd.to_str().unwrap()]);
    outcome.refused(
        &[&format!(
            "modelDescription.xml:{line}: <Unknown> attribute 'index': 999 in <Outputs> is not"
        )],
        60.0,
        800.0,
    );
}

/// The value reference of ArxPlant's variable `name`.
fn value_reference(name: &str) -> u32 {
    Fmu::open(fmu("ArxPlant"))
        .unwrap()
        .description()
        .variable(name)
        .unwrap()
        .value_reference
}

/// ArxPlant's model description with `extra` after its variables.
fn with_variables(md: &str, extra: &str) -> String {
    md.replacen("</ModelVariables>", &format!("{extra}</ModelVariables>"), 1)
}

#[test]
fn outputs_without_declared_dependencies_are_scheduled_in_linear_time() {
    // 100,000 outputs that alias y and list no dependencies (the plant's
    // input u, set from a file, must be set before each is read).
    let dir = Scratch::new();
    let vr = value_reference("y");
    let aliases: String = (0..100_000)
        .map(|i| {
            format!(
                "<ScalarVariable name=\"alias{i}\" valueReference=\"{vr}\" \
                 causality=\"output\"><Real/></ScalarVariable>\n"
            )
        })
        .collect();
    let path = plant_with_description(&dir, "aliases.fmu", |md| with_variables(md, &aliases));
    let ssd = system(
        &dir,
        "aliases.ssd",
        &[("plant", &path, "")],
        "",
        "stopTime=\"0\"",
    );
    let input = dir.write("u.csv", "time,plant.u\n0,1\n");
    dir.harness(&[
        "run",
        ssd.to_str().unwrap(),
        "--input",
        input.to_str().unwrap(),
    ])
    .ran(60.0, 1500.0);
}

#[test]
fn system_parameters_find_their_component_in_time_linear_in_the_name() {
    // 20,000 components, named with dots, and 120,000 system-level
    // bindings: each binding tried every component's name.
    let dir = Scratch::new();
    let plant = fmu("ArxPlant");
    let names: Vec<String> = (0..20_000).map(|i| format!("plant.{i}")).collect();
    let components: Vec<(&str, &std::path::Path, &str)> = names
        .iter()
        .map(|n| (n.as_str(), plant.as_path(), ""))
        .collect();
    let values: Vec<(String, String)> = (0..120_000)
        .map(|i| {
            (
                format!("plant.{}.B[{}]", i % 20_000, i / 20_000),
                "<ssv:Real value=\"0.5\"/>".to_string(),
            )
        })
        .collect();
    let ssd = system(
        &dir,
        "many.ssd",
        &components,
        &bindings(&values),
        "stopTime=\"2\"",
    );
    dir.harness(&["expand", ssd.to_str().unwrap(), "--out", "plain.ssd"])
        .ran(60.0, 2000.0);
    let plain = ssp::load(dir.path("plain.ssd")).unwrap();
    let last = &plain.components[19_999];
    assert_eq!(last.name, "plant.19999");
    let bound: Vec<&str> = last.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(bound, ["B[0]", "B[1]", "B[2]", "B[3]", "B[4]", "B[5]"]);
}

#[test]
fn parameter_bindings_are_looked_up_by_name() {
    // 400,000 parameters and 40,000 bindings of them: 68 s when each
    // binding searched the variables.
    let dir = Scratch::new();
    let vr = value_reference("y0[0]");
    let mut extra = String::new();
    for i in 0..400_000 {
        extra.push_str(&format!(
            "<ScalarVariable name=\"p{i}\" valueReference=\"{vr}\" causality=\"parameter\" \
             variability=\"fixed\"><Real start=\"0\"/></ScalarVariable>\n"
        ));
    }
    let path = plant_with_description(&dir, "parameters.fmu", |md| with_variables(md, &extra));
    let values: Vec<(String, String)> = (0..40_000)
        .map(|i| {
            (
                format!("p{}", i * 10),
                "<ssv:Real value=\"0\"/>".to_string(),
            )
        })
        .collect();
    let ssd = system(
        &dir,
        "parameters.ssd",
        &[("plant", &path, &bindings(&values))],
        "",
        "stopTime=\"2\"",
    );
    dir.harness(&["run", ssd.to_str().unwrap()])
        .ran(90.0, 3000.0);
}

#[test]
fn fmu_logging_streams_its_messages_and_keeps_a_bounded_log() {
    // 10,001 samples of debug logging, about 1.6 KB of messages each: every
    // message was kept for the whole run, and none was printed. The
    // messages go to a file, which the run must not wait for.
    let dir = Scratch::new();
    let system = crate::common::systems().join("example1_random25.ssd");
    let (log, peak) = (dir.path("messages.log"), dir.path("peak.kib"));
    let status = std::process::Command::new("sh")
        .arg("-c")
        .arg("exec /usr/bin/time -f %M -o \"$0\" \"$@\" 2>\"$LOG\"")
        .arg(&peak)
        .arg(env!("CARGO_BIN_EXE_harness"))
        .args([
            "run",
            system.to_str().unwrap(),
            "--fmu-logging",
            "--stop-time",
            "10000",
        ])
        .env("LOG", &log)
        .env("TMPDIR", dir.path("tmp"))
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    let messages = fs::read_to_string(&log).unwrap();
    assert!(
        status.success(),
        "{}",
        &messages[messages.len().saturating_sub(2000)..]
    );
    let lines = messages
        .lines()
        .filter(|l| l.starts_with("[fmu] instance "))
        .count();
    assert!(lines > 20 * 10_000, "{lines} messages printed");
    assert!(
        messages.contains("[fmu] instance 'plant' fmi2OK [logCalls]: fmi2DoStep"),
        "streamed as they come"
    );
    let peak_mib = fs::read_to_string(&peak)
        .unwrap()
        .trim()
        .parse::<f64>()
        .unwrap()
        / 1024.0;
    // 17 MiB without logging; all the messages kept made it 60.
    assert!(peak_mib < 40.0, "{peak_mib:.0} MiB: the log is bounded");
    assert_eq!(fs::read_dir(dir.path("tmp")).unwrap().count(), 0);
}
