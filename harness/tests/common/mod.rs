//! Shared by the harness's integration tests: the repository's paths and
//! the project's FMUs, packed once per test binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Packs the FMUs into `<repo>/out/fmus`, where the systems in
/// `tests/systems` look for them (once per test binary).
pub fn packed_fmus() -> PathBuf {
    static PACKED: OnceLock<PathBuf> = OnceLock::new();
    PACKED
        .get_or_init(|| {
            let out = repo().join("out").join("fmus");
            let binary =
                harness::pack::default_binary().expect("the FMU binary is built with the tests");
            harness::pack::pack(&out, &binary).expect("packing the FMUs");
            out
        })
        .clone()
}

pub fn updating_golden() -> bool {
    std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1")
}
