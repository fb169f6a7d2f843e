//! What `run` and `sweep` share: the system, how it is stepped, and the
//! files a run reads.

use super::{CliError, system_files};
use clap::Args;
use harness::fmu::preload_global;
use harness::master::{DEFAULT_MAX_SAMPLES, RunOptions};
use harness::schedule::Mode;
use harness::ssp;
use std::path::{Path, PathBuf};

/// The system and how it is stepped.
#[derive(Args)]
pub struct SystemArgs {
    /// The system: SystemStructure.ssd, another .ssd file, or a .ssp archive.
    #[arg(value_name = "SYSTEM")]
    pub path: PathBuf,
    /// Stop time (default: the system's DefaultExperiment stopTime).
    #[arg(long)]
    pub stop_time: Option<f64>,
    /// Step size (default: the components' common Ts, else their default step).
    #[arg(long)]
    pub step: Option<f64>,
    /// Values for unconnected inputs: CSV with `time` then `component.variable`
    /// columns; each sample takes the last row at or before its time.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Jacobi stepping: every output read before any input is set.
    #[arg(long)]
    pub jacobi: bool,
    /// Shared libraries to load globally first (e.g. libpython for pythonfmu FMUs).
    #[arg(long)]
    pub preload: Vec<PathBuf>,
    /// The most samples a run (a sweep: each trial) may have: communication
    /// points, or the samples of a component's own period Ts in them.
    #[arg(long, default_value_t = DEFAULT_MAX_SAMPLES)]
    pub max_samples: usize,
}

impl SystemArgs {
    /// Loads the libraries to preload, then the system.
    pub fn load(&self) -> Result<ssp::System, CliError> {
        for lib in &self.preload {
            preload_global(lib)?;
        }
        Ok(ssp::load(&self.path)?)
    }

    /// The run options these arguments set.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            stop_time: self.stop_time,
            step: self.step,
            input: self.input.clone(),
            max_samples: self.max_samples,
            mode: if self.jacobi {
                Mode::Jacobi
            } else {
                Mode::DependencyOrder
            },
            ..RunOptions::default()
        }
    }
}

/// The files a run of `system` reads, which no output may name: the
/// system, its FMUs, the `--input` CSV and the `--expect` file.
pub fn run_inputs<'a>(
    system: &'a ssp::System,
    input: Option<&'a Path>,
    expect: Option<&'a Path>,
) -> Vec<(&'static str, &'a Path)> {
    let mut inputs = system_files(system);
    inputs.extend(input.map(|p| ("the input CSV (--input)", p)));
    inputs.extend(expect.map(|p| ("the expected results (--expect)", p)));
    inputs
}
