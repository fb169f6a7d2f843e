//! Input files and what messages quote of them: CSV inputs of gigabytes,
//! of NULs, with non-finite times, repeated columns or a byte order mark;
//! attributes of 50 MB; trace files that are devices or someone's secrets.

use crate::{Scratch, bindings, fmu, plant_with_description, system};
use std::fs;
use std::path::PathBuf;

/// The random-delay scenario of Example 1, whose generator reads `gen.r`.
fn scenario() -> String {
    crate::common::systems()
        .join("example1_random25.ssd")
        .to_string_lossy()
        .into_owned()
}

/// A file of `head` and then zero bytes up to 2 GiB, sparse: it takes no
/// disk, and a reader that read it whole would read 2 GiB of NULs.
fn two_gib_after(dir: &Scratch, name: &str, head: &str) -> PathBuf {
    let path = dir.write(name, head);
    fs::OpenOptions::new()
        .write(true)
        .open(&path)
        .unwrap()
        .set_len(2 << 30)
        .unwrap();
    path
}

#[test]
fn an_input_file_is_read_only_as_far_as_the_run_goes() {
    let dir = Scratch::new();
    let rows: String = (0..20).map(|t| format!("{t},{}\n", t % 2)).collect();
    let input = two_gib_after(&dir, "long.csv", &format!("time,gen.r\n{rows}"));
    let input = input.to_str().unwrap();
    dir.harness(&["run", &scenario(), "--input", input, "--stop-time", "10"])
        .ran(60.0, 300.0);
    // Running further reaches the NULs, and that line is refused.
    dir.harness(&["run", &scenario(), "--input", input, "--stop-time", "30"])
        .refused(
            &["long.csv:22: the line is longer than 4194304 bytes"],
            60.0,
            300.0,
        );
}

#[test]
fn a_file_of_nuls_is_refused_after_one_line() {
    let dir = Scratch::new();
    let input = two_gib_after(&dir, "nuls.csv", "");
    let outcome = dir.harness(&["run", &scenario(), "--input", input.to_str().unwrap()]);
    outcome.refused(
        &["nuls.csv:1: the line is longer than 4194304 bytes"],
        30.0,
        200.0,
    );
}

#[test]
fn input_times_must_be_finite_and_columns_distinct() {
    let dir = Scratch::new();
    let cases = [
        (
            "nan.csv",
            "time,gen.r\n0,0\nNaN,1\n50,1\n",
            "nan.csv:3: time NaN is not a finite",
        ),
        (
            "inf.csv",
            "time,gen.r\n0,0\ninf,1\n",
            "inf.csv:3: time inf is not a finite",
        ),
        (
            "twice.csv",
            "time,gen.r,gen.r\n0,0,1\n",
            "twice.csv:1: column 3 'gen.r' repeats column 2",
        ),
    ];
    for (name, text, says) in cases {
        let input = dir.write(name, text);
        dir.harness(&["run", &scenario(), "--input", input.to_str().unwrap()])
            .refused(&[says], 30.0, 300.0);
    }
    // A byte order mark, as spreadsheet programs write it, is no part of
    // the first column's name.
    let input = dir.write("bom.csv", "\u{feff}time,gen.r\r\n0,0\r\n24,1\r\n");
    let expected = crate::common::repo().join("tests/golden/example1_random25.csv");
    dir.harness(&[
        "run",
        &scenario(),
        "--input",
        input.to_str().unwrap(),
        "--expect",
        expected.to_str().unwrap(),
    ])
    .ran(60.0, 300.0);
}

#[test]
fn messages_quote_at_most_a_line_of_what_a_file_says() {
    let dir = Scratch::new();
    let huge = "A".repeat(50 << 20);
    // A 50 MB value in an SSD, in a model description, in a CSV header.
    let ssd = dir.write(
        "source.ssd",
        format!(
            r#"<ssd:SystemStructureDescription version="1.0" name="s"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="s"><ssd:Elements>
    <ssd:Component name="c" source="{huge}.fmu"/>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>"#
        ),
    );
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &[
            "source `AAAA",
            "(52428804 bytes in all)` is 52428804 bytes long",
        ],
        30.0,
        600.0,
    );

    let path = plant_with_description(&dir, "huge.fmu", |md| {
        md.replacen("stepSize=\"1\"", &format!("stepSize=\"{huge}\""), 1)
    });
    let ssd = system(
        &dir,
        "huge.ssd",
        &[("plant", &path, "")],
        "",
        "stopTime=\"5\"",
    );
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &["'AAAA", "(52428800 bytes in all)' is not a real number"],
        30.0,
        800.0,
    );

    let input = dir.write("header.csv", format!("time,{}\n0,1\n", "B".repeat(3 << 20)));
    dir.harness(&["run", &scenario(), "--input", input.to_str().unwrap()])
        .refused(
            &["column 'BBBB", "(3145728 bytes in all)' names no variable"],
            30.0,
            300.0,
        );
}

/// A channel whose `trace` parameter is `trace`.
fn channel_with_trace(dir: &Scratch, trace: &str) -> PathBuf {
    let body = bindings(&[("trace".into(), format!("<ssv:String value=\"{trace}\"/>"))]);
    system(
        dir,
        "channel.ssd",
        &[("net", &fmu("NetworkDelay"), &body)],
        "",
        "startTime=\"0\" stopTime=\"5\"",
    )
}

#[test]
fn a_trace_is_read_within_bounds_and_not_quoted() {
    let dir = Scratch::new();
    let ssd = channel_with_trace(&dir, "/dev/zero");
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &["file /dev/zero: cannot be read: not a regular file"],
        30.0,
        200.0,
    );
    // A file that is no trace: its line is named, its text is not shown.
    let secret = dir.write("secret.txt", "hunter2 is the password\n");
    let ssd = channel_with_trace(&dir, secret.to_str().unwrap());
    let outcome = dir.harness(&["run", ssd.to_str().unwrap()]);
    outcome.refused(
        &["secret.txt, line 1: neither a delay in samples"],
        30.0,
        200.0,
    );
    assert!(!outcome.stderr.contains("hunter2"), "{}", outcome.stderr);
}

/// Runs the harness with `args` and `stdin` on its standard input:
/// (success, standard output and error).
fn with_stdin(dir: &Scratch, args: &[&str], stdin: &[u8]) -> (bool, String) {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(dir.path(""))
        .env("TMPDIR", dir.path("tmp"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut pipe = child.stdin.take().unwrap();
    let bytes = stdin.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = pipe.write_all(&bytes);
    });
    let output = child.wait_with_output().unwrap();
    writer.join().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    (output.status.success(), text)
}

#[test]
fn a_piped_input_is_read_once_for_every_run() {
    let dir = Scratch::new();
    let system = scenario();
    let reference = crate::common::systems().join("example1_reference.csv");
    let rows = fs::read(&reference).unwrap();
    // It was opened once to check its header and again for the run, which
    // found the pipe empty.
    let (ok, text) = with_stdin(
        &dir,
        &[
            "run",
            &system,
            "--input",
            "/dev/stdin",
            "--out",
            "piped.csv",
        ],
        &rows,
    );
    assert!(ok, "{text}");
    let reference_arg = reference.to_str().unwrap();
    dir.harness(&[
        "run",
        &system,
        "--input",
        reference_arg,
        "--out",
        "file.csv",
    ])
    .ran(60.0, 300.0);
    assert_eq!(
        fs::read(dir.path("piped.csv")).unwrap(),
        fs::read(dir.path("file.csv")).unwrap()
    );
    // A sweep runs every trial from the one copy.
    let sweep = |input: &str, out: &str, stdin: &[u8]| {
        let args = [
            "sweep",
            &system,
            "--input",
            input,
            "--seeds",
            "0..2",
            "--error",
            "plant.y:gen.r@26",
            "--out",
            out,
        ];
        with_stdin(&dir, &args, stdin)
    };
    let (ok, text) = sweep("/dev/stdin", "piped-sweep.csv", &rows);
    assert!(ok, "{text}");
    let (ok, text) = sweep(reference_arg, "file-sweep.csv", b"");
    assert!(ok, "{text}");
    assert_eq!(
        fs::read(dir.path("piped-sweep.csv")).unwrap(),
        fs::read(dir.path("file-sweep.csv")).unwrap()
    );
    assert_eq!(fs::read_dir(dir.path("tmp")).unwrap().count(), 0);
    // A pipe that says nothing is an empty file, named as given.
    let (ok, text) = with_stdin(&dir, &["run", &system, "--input", "/dev/stdin"], b"");
    assert!(!ok && text.contains("/dev/stdin: is empty"), "{text}");
}
