//! Result files that never destroy what they replace: devices and FIFOs
//! are written through, symbolic links refused, and no result (nor a failed
//! run's incomplete one) may name a file the command reads. Device nodes
//! are made in the test's own folder, never in the machine's /dev.

use crate::{Scratch, fmu, system};
use std::fs;
use std::os::unix::fs::FileTypeExt;
use std::path::PathBuf;

fn scenario() -> String {
    crate::common::systems()
        .join("example1_random25.ssd")
        .to_string_lossy()
        .into_owned()
}

/// A character device `name` in `dir` with the numbers of /dev/null (1, 3)
/// or /dev/full (1, 7).
fn device(dir: &Scratch, name: &str, minor: u32) -> PathBuf {
    let path = dir.path(name);
    let made = std::process::Command::new("mknod")
        .arg(&path)
        .args(["c", "1", &minor.to_string()])
        .status()
        .unwrap();
    assert!(made.success(), "mknod needs root, as the test command runs");
    path
}

fn is_char_device(path: &PathBuf) -> bool {
    fs::symlink_metadata(path)
        .unwrap()
        .file_type()
        .is_char_device()
}

#[test]
fn results_to_a_device_are_written_through_and_the_device_stays() {
    let dir = Scratch::new();
    let null = device(&dir, "null", 3);
    let full = device(&dir, "full", 7);
    let (null_arg, full_arg) = (null.to_str().unwrap(), full.to_str().unwrap());
    dir.harness(&["run", &scenario(), "--stop-time", "20", "--out", null_arg])
        .ran(60.0, 300.0);
    dir.harness(&["run", &scenario(), "--stop-time", "20", "--plot", null_arg])
        .ran(60.0, 300.0);
    assert!(is_char_device(&null), "a device is not replaced by a file");
    dir.harness(&["run", &scenario(), "--stop-time", "20", "--out", full_arg])
        .refused(&["writing", "full: No space left on device"], 60.0, 300.0);
    assert!(is_char_device(&full));
    // An archive is read back before it is put in place: a device cannot be one.
    let archive = device(&dir, "null.ssp", 3);
    dir.harness(&["bundle", &scenario(), "--out", archive.to_str().unwrap()])
        .refused(&["null.ssp", "is a device or a FIFO"], 60.0, 300.0);
    assert!(is_char_device(&archive));
    assert_eq!(
        dir.names(),
        ["full", "null", "null.ssp"],
        "nothing else is written"
    );
}

#[test]
fn results_to_a_fifo_reach_its_reader() {
    let dir = Scratch::new();
    let fifo = dir.path("results");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || fs::read_to_string(&fifo).unwrap())
    };
    let fifo_arg = fifo.to_str().unwrap();
    dir.harness(&["run", &scenario(), "--stop-time", "5", "--out", fifo_arg])
        .ran(60.0, 300.0);
    let received = reader.join().unwrap();
    assert!(received.starts_with("time,"), "{received}");
    assert_eq!(
        received.lines().count(),
        7,
        "a header and six samples: {received}"
    );
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_symbolic_link_at_a_result_is_refused_for_every_command() {
    let dir = Scratch::new();
    let victim = dir.write("victim.txt", "keep");
    let link = dir.path("link.csv");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let link_arg = link.to_str().unwrap();
    let message = ["is a symbolic link to", "victim.txt"];
    for args in [
        vec!["run", &scenario(), "--stop-time", "2", "--out", link_arg],
        vec!["stability", &scenario(), "--out", link_arg],
        vec!["expand", &scenario(), "--out", link_arg],
    ] {
        dir.harness(&args).refused(&message, 60.0, 300.0);
    }
    assert_eq!(fs::read_to_string(&victim).unwrap(), "keep");
    assert!(fs::symlink_metadata(&link).unwrap().is_symlink());
}

#[test]
fn no_result_may_name_a_file_the_command_reads() {
    let dir = Scratch::new();
    // A failed run writes its samples to X.incomplete.csv: not an input.
    let reference =
        fs::read_to_string(crate::common::systems().join("example1_reference.csv")).unwrap();
    let input = dir.write("r.incomplete.csv", &reference);
    let out = dir.path("r.csv");
    dir.harness(&[
        "run",
        &scenario(),
        "--input",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .refused(
        &["whose incomplete result is", "names the input CSV"],
        60.0,
        300.0,
    );
    assert_eq!(fs::read_to_string(&input).unwrap(), reference);

    // The stability tool's results: not the system, not each other.
    let system_path = dir.write(
        "copy.ssd",
        fs::read_to_string(scenario()).unwrap().replace(
            "../../out/fmus/",
            &format!(
                "{}/",
                crate::common::relative(&dir.path("."), &crate::common::packed_fmus())
            ),
        ),
    );
    let before = fs::read_to_string(&system_path).unwrap();
    let system_arg = system_path.to_str().unwrap();
    dir.harness(&["stability", system_arg, "--out", system_arg])
        .refused(&["--out names the system"], 60.0, 300.0);
    let grid = dir.path("grid.csv");
    let grid_arg = grid.to_str().unwrap();
    dir.harness(&[
        "stability",
        system_arg,
        "--out",
        grid_arg,
        "--polys",
        grid_arg,
    ])
    .refused(&["--polys names the --out file"], 60.0, 300.0);
    assert_eq!(fs::read_to_string(&system_path).unwrap(), before);

    // A parameter file of the system, and --out and --plot naming one new file.
    let plant = fmu("ArxPlant");
    let ssv = dir.write(
        "plant.ssv",
        format!(
            "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
             version=\"1.0\" name=\"p\"><ssv:Parameters>{}</ssv:Parameters></ssv:ParameterSet>",
            "<ssv:Parameter name=\"B[0]\"><ssv:Real value=\"0.5\"/></ssv:Parameter>"
        ),
    );
    let with_file = system(
        &dir,
        "plant.ssd",
        &[(
            "plant",
            &plant,
            "<ssd:ParameterBindings><ssd:ParameterBinding source=\"plant.ssv\"/></ssd:ParameterBindings>",
        )],
        "",
        "stopTime=\"3\"",
    );
    let ssv_before = fs::read_to_string(&ssv).unwrap();
    let with_file_arg = with_file.to_str().unwrap();
    dir.harness(&["run", with_file_arg, "--out", ssv.to_str().unwrap()])
        .refused(&["--out names a parameter file of the system"], 60.0, 300.0);
    assert_eq!(fs::read_to_string(&ssv).unwrap(), ssv_before);
    let same = dir.path("same.png");
    let same_arg = same.to_str().unwrap();
    dir.harness(&["run", with_file_arg, "--out", same_arg, "--plot", same_arg])
        .refused(&["--plot names the --out file"], 60.0, 300.0);
    assert!(!same.exists());

    // A file a String parameter names (a delay trace).
    let trace = dir.write("delays.txt", "1\n2\n");
    let with_trace = system(
        &dir,
        "trace.ssd",
        &[(
            "net",
            &fmu("NetworkDelay"),
            &format!(
                "<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>\
                 <ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
                 version=\"1.0\" name=\"p\"><ssv:Parameters><ssv:Parameter name=\"trace\">\
                 <ssv:String value=\"{}\"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>\
                 </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>",
                trace.display()
            ),
        )],
        "",
        "stopTime=\"3\"",
    );
    let trace_arg = trace.to_str().unwrap();
    dir.harness(&["run", with_trace.to_str().unwrap(), "--out", trace_arg])
        .refused(
            &["--out names a file a parameter of the system names"],
            60.0,
            300.0,
        );
    assert_eq!(fs::read_to_string(&trace).unwrap(), "1\n2\n");
}

#[test]
fn names_with_commas_quotes_and_line_feeds_survive_the_csv_header() {
    let dir = Scratch::new();
    // A component name as FMI and SSP allow it; XML carries the line feed
    // as a character reference.
    let plant = fmu("ArxPlant");
    let name_in_xml = "plant &quot;1&quot;,&#10;a";
    let ssd = system(
        &dir,
        "odd.ssd",
        &[(name_in_xml, &plant, "")],
        "",
        "stopTime=\"3\"",
    );
    let ssd_arg = ssd.to_str().unwrap();
    let out = dir.path("r.csv");
    let out_arg = out.to_str().unwrap();
    dir.harness(&["run", ssd_arg, "--out", out_arg])
        .ran(60.0, 300.0);
    let text = fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("time,\"plant \"\"1\"\",\na.y\"\n"),
        "RFC 4180 quoting: {text:?}"
    );
    // The harness reads its own output back.
    let o = dir.harness(&["run", ssd_arg, "--expect", out_arg]);
    o.ran(60.0, 300.0);
    assert!(o.stdout.contains("matches"), "{}", o.stdout);
}
