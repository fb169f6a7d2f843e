//! Shared by the harness's integration tests: the repository's paths and
//! the project's FMUs, packed once per test binary.
//!
//! The tests never write into the repository's `out/`: they pack the FMUs
//! built with them (a debug build) into a mirror of the layout the systems
//! expect, `<tmp>/tests/systems/*.ssd` next to `<tmp>/out/fmus/*.fmu`, under
//! cargo's temporary folder for integration tests.
#![allow(dead_code)]

pub mod archive;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The harness command with `args`, run in the repository.
pub fn harness(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("the harness runs")
}

/// Its standard output, then its standard error.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn mirror() -> &'static Path {
    static MIRROR: OnceLock<PathBuf> = OnceLock::new();
    MIRROR.get_or_init(|| {
        // One folder per test binary, rewritten by each run.
        let name = format!("harness-{}", env!("CARGO_CRATE_NAME"));
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
        let systems = root.join("tests").join("systems");
        fs::create_dir_all(&systems).unwrap();
        for entry in fs::read_dir(repo().join("tests").join("systems")).unwrap() {
            let path = entry.unwrap().path();
            if path.is_file() {
                fs::copy(&path, systems.join(path.file_name().unwrap())).unwrap();
            }
        }
        let binary = harness::pack::host_binary().expect("the FMU binary is built with the tests");
        harness::pack::pack(
            &root.join("out").join("fmus"),
            &[binary],
            fmi_export::Timing::SameSample,
            fmi_export::model::Standard::Fmi2,
        )
        .expect("packing the FMUs");
        root
    })
}

/// `to` relative to the folder `from`: the SSP reader takes relative
/// sources only.
pub fn relative(from: &Path, to: &Path) -> String {
    let from = fs::canonicalize(from).unwrap();
    let to = fs::canonicalize(to).unwrap();
    let common = from
        .components()
        .zip(to.components())
        .take_while(|(a, b)| a == b)
        .count();
    let mut path = PathBuf::new();
    for _ in common..from.components().count() {
        path.push("..");
    }
    for c in to.components().skip(common) {
        path.push(c);
    }
    path.to_string_lossy().into_owned()
}

/// The folder with the project's FMUs, packed for these tests.
pub fn packed_fmus() -> PathBuf {
    mirror().join("out").join("fmus")
}

/// The copy of `tests/systems` whose systems use [`packed_fmus`].
pub fn systems() -> PathBuf {
    mirror().join("tests").join("systems")
}

pub fn updating_golden() -> bool {
    std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1")
}

/// `text` with every `source` of the systems in tests/systems (relative to
/// that folder) made relative to `folder` instead.
pub fn moved_system(text: &str, folder: &Path) -> String {
    let fmus = relative(folder, &packed_fmus());
    text.replace("../../out/fmus", &fmus)
}
