//! Hostile and broken files: each test builds its artifact when it runs
//! (small generators, nothing large in the repository) and checks the
//! bounded outcome, a clear error or a normal run, within a time and a
//! memory bound, with no file left outside the output and temporary folders.
//!
//! The command-line cases run the harness as a child in a scratch folder of
//! its own, whose `tmp/` is the child's temporary folder, under an
//! address-space limit (so a regression fails here rather than exhausting
//! the machine), its peak resident memory measured by GNU time.
//!
//! The time bounds are generous guards for a debug build on a shared
//! machine, not speed targets: the defects they catch took minutes or
//! never ended.

#[path = "../common/mod.rs"]
mod common;

mod archives;
mod arguments;
mod files;
mod messages;
mod outputs;
mod work;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The address space the child may map: far above what any case needs.
const ADDRESS_SPACE_KIB: u64 = 6 << 20;

/// A child still running after this is killed and the test fails.
const TIMEOUT: Duration = Duration::from_secs(120);

/// A scratch folder: the child's working folder, with its `tmp/`.
pub struct Scratch {
    dir: tempfile::TempDir,
}

impl Default for Scratch {
    fn default() -> Self {
        let dir = tempfile::tempdir().unwrap();
        fs::create_dir(dir.path().join("tmp")).unwrap();
        Scratch { dir }
    }
}

impl Scratch {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let path = self.path(name);
        fs::write(&path, contents).unwrap();
        path
    }

    fn tmp(&self) -> PathBuf {
        self.path("tmp")
    }

    /// The names in the folder (not in `tmp/`), sorted.
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(self.dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "tmp")
            .collect();
        names.sort();
        names
    }

    /// Runs the harness with `args` (see the module documentation).
    pub fn harness(&self, args: &[&str]) -> Outcome {
        let before = self.names();
        let peak = self.path("peak.kib");
        let started = Instant::now();
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v {ADDRESS_SPACE_KIB} && exec /usr/bin/time -f %M -o \"$0\" \"$@\""
            ))
            .arg(&peak)
            .arg(env!("CARGO_BIN_EXE_harness"))
            .args(args)
            .current_dir(self.dir.path())
            .env("TMPDIR", self.tmp())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("sh and GNU time (/usr/bin/time, Debian package `time`) run the harness");
        let status = wait(&mut child, started);
        let seconds = started.elapsed().as_secs_f64();
        let output = child.wait_with_output().unwrap();
        let peak_text = fs::read_to_string(&peak).unwrap_or_default();
        let peak_kib = peak_text
            .lines()
            .last()
            .and_then(|l| l.trim().parse::<u64>().ok())
            .unwrap_or_else(|| panic!("GNU time wrote no peak memory: {peak_text:?}"));
        fs::remove_file(&peak).unwrap();
        let after = self.names();
        let new_files = after.into_iter().filter(|n| !before.contains(n)).collect();
        Outcome {
            status,
            stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
            stderr_bytes: output.stderr.len(),
            seconds,
            peak_mib: peak_kib as f64 / 1024.0,
            left_in_tmp: fs::read_dir(self.tmp()).unwrap().count(),
            new_files,
        }
    }
}

/// Waits for `child`, killing it after [`TIMEOUT`].
fn wait(child: &mut std::process::Child, started: Instant) -> ExitStatus {
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if started.elapsed() > TIMEOUT {
            child.kill().unwrap();
            panic!("the harness ran longer than {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// What a run of the harness did.
#[derive(Debug)]
pub struct Outcome {
    pub status: ExitStatus,
    pub stdout: String,
    pub stderr: String,
    pub stderr_bytes: usize,
    pub seconds: f64,
    /// Peak resident memory.
    pub peak_mib: f64,
    /// Files and folders left in the child's temporary folder.
    pub left_in_tmp: usize,
    /// Names the run added to its working folder.
    pub new_files: Vec<String>,
}

impl Outcome {
    /// Checks that the run failed with a message holding every one of
    /// `says`, within `seconds` and `mib` of resident memory, leaving
    /// nothing behind.
    pub fn refused(&self, says: &[&str], seconds: f64, mib: f64) -> &Self {
        assert_eq!(self.status.code(), Some(1), "{self:#?}");
        for part in says {
            assert!(self.stderr.contains(part), "{part:?} in {}", self.stderr);
        }
        self.within(seconds, mib)
    }

    /// Checks that the run succeeded within `seconds` and `mib`.
    pub fn ran(&self, seconds: f64, mib: f64) -> &Self {
        assert!(self.status.success(), "{self:#?}");
        self.within(seconds, mib)
    }

    fn within(&self, seconds: f64, mib: f64) -> &Self {
        eprintln!(
            "outcome: {:.2} s, {:.0} MiB peak, {} bytes of messages: {}",
            self.seconds,
            self.peak_mib,
            self.stderr_bytes,
            self.stderr.trim_end()
        );
        assert!(self.seconds < seconds, "{:.1} s: {self:#?}", self.seconds);
        assert!(self.peak_mib < mib, "{:.0} MiB: {self:#?}", self.peak_mib);
        assert_eq!(self.left_in_tmp, 0, "temporary files left: {self:#?}");
        assert!(
            self.stderr_bytes < 20_000,
            "{} bytes of messages",
            self.stderr_bytes
        );
        self
    }
}

/// A system of `components` (name, FMU file), with `inside` in its
/// `ssd:System` after the elements and `experiment` as the attributes of
/// its default experiment, written to `dir/name`.
pub fn system(
    dir: &Scratch,
    name: &str,
    components: &[(&str, &Path, &str)],
    inside: &str,
    experiment: &str,
) -> PathBuf {
    let path = dir.path(name);
    let elements: String = components
        .iter()
        .map(|(component, fmu, body)| {
            format!(
                "<ssd:Component name=\"{component}\" source=\"{}\">{body}</ssd:Component>\n",
                common::relative(path.parent().unwrap(), fmu)
            )
        })
        .collect();
    fs::write(
        &path,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="{name}"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="{name}">
    <ssd:Elements>
{elements}    </ssd:Elements>
{inside}
  </ssd:System>
  <ssd:DefaultExperiment {experiment}/>
</ssd:SystemStructureDescription>
"#
        ),
    )
    .unwrap();
    path
}

/// Inline parameter values for an `ssd:Component`: (name, ssv value element).
pub fn bindings(values: &[(String, String)]) -> String {
    let parameters: String = values
        .iter()
        .map(|(name, value)| format!("<ssv:Parameter name=\"{name}\">{value}</ssv:Parameter>\n"))
        .collect();
    format!(
        "<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>\
         <ssv:ParameterSet version=\"1.0\" name=\"p\"><ssv:Parameters>\n{parameters}\
         </ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>\
         </ssd:ParameterBindings>"
    )
}

/// The project's FMU `model`, packed for these tests.
pub fn fmu(model: &str) -> PathBuf {
    common::packed_fmus().join(format!("{model}.fmu"))
}

/// ArxPlant.fmu copied to `dir/name` with its model description changed by
/// `edit`.
pub fn plant_with_description(dir: &Scratch, name: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let path = dir.path(name);
    common::archive::repack(&fmu("ArxPlant"), &path, |entry, bytes| {
        if entry == "modelDescription.xml" {
            common::archive::Entry::Replace(edit(std::str::from_utf8(bytes).unwrap()).into_bytes())
        } else {
            common::archive::Entry::Keep
        }
    });
    path
}
