//! The FMU import layer (`harness::fmu`) against real FMUs: this project's
//! four, FMUs made by foreign exporters (pythonfmu, fmucontainer) during
//! the run, and cross-checks with the independent `fmi` crate (FMI 2.0 and
//! FMI 3.0).
//!
//! One test binary, so the FMUs are packed once (see `common::fmus`).

#[path = "../common/archive.rs"]
mod archive;
mod common;
mod descriptions;
mod errors;
mod foreign;
mod our_fmus;
mod rust_fmi;
mod rust_fmi3;
