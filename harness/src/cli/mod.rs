//! The command line: the arguments of every subcommand, one file each, and
//! what they share (the unpacking bounds, the errors, the output checks).

pub mod bundle;
#[cfg(feature = "npc")]
pub mod design;
pub mod expand;
#[cfg(feature = "npc")]
pub mod model_descriptions;
#[cfg(feature = "npc")]
pub mod moments;
#[cfg(feature = "npc")]
pub mod pack;
pub mod run;
#[cfg(feature = "npc")]
pub mod stability;
pub mod sweep;
pub mod system;

use clap::{Args, Parser, Subcommand};
use harness::fmu::ImportError;
use harness::master::RunError;
use harness::output::{self, OutputError, OutputFile};
use harness::plot::PlotError;
use harness::table::{Mismatch, TableError};
use harness::{ssp, unpack};
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt;
use std::fs::OpenOptions;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "harness",
    version,
    about = "Co-simulation harness for FMI 2.0 co-simulation FMUs"
)]
pub struct Cli {
    #[command(flatten)]
    pub unpack: UnpackArgs,
    #[command(subcommand)]
    pub command: Command,
}

/// The bounds on unpacking .fmu and .ssp archives (docs/robustness.md).
#[derive(Args)]
pub struct UnpackArgs {
    /// The most bytes the unpacked .fmu and .ssp archives may hold at once
    /// (K, M, G, T: powers of 1024).
    #[arg(long, global = true, value_name = "SIZE",
          default_value_t = Size(unpack::Limits::default().total))]
    max_unpacked: Size,
    /// The most bytes one entry of an archive may unpack to.
    #[arg(long, global = true, value_name = "SIZE",
          default_value_t = Size(unpack::Limits::default().entry))]
    max_unpacked_entry: Size,
}

impl UnpackArgs {
    /// The bounds these arguments set.
    pub fn limits(&self) -> unpack::Limits {
        unpack::Limits {
            total: self.max_unpacked.0,
            entry: self.max_unpacked_entry.0,
        }
    }
}

/// A number of bytes, written with an optional K, M, G or T (powers of 1024).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Size(u64);

const SIZE_UNITS: [(char, u32); 4] = [('T', 40), ('G', 30), ('M', 20), ('K', 10)];

impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let (digits, shift) = match SIZE_UNITS
            .iter()
            .find(|(unit, _)| text.ends_with(*unit) || text.ends_with(unit.to_ascii_lowercase()))
        {
            Some(&(_, shift)) => (&text[..text.len() - 1], shift),
            None => (text, 0),
        };
        digits
            .parse::<u64>()
            .ok()
            .and_then(|n| n.checked_mul(1 << shift))
            .map(Size)
            .ok_or_else(|| format!("'{text}' is not a size in bytes such as 4096, 512M or 8G"))
    }
}

impl fmt::Display for Size {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match SIZE_UNITS
            .iter()
            .find(|&&(_, shift)| self.0 != 0 && self.0.is_multiple_of(1 << shift))
        {
            Some(&(unit, shift)) => write!(f, "{}{unit}", self.0 >> shift),
            None => write!(f, "{}", self.0),
        }
    }
}

// Parsed once per process: the size of the largest variant costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
pub enum Command {
    /// Run an SSP system (.ssd or .ssp) with a fixed step.
    Run(run::RunArgs),
    /// Run many trials of an SSP system in-process on all cores: a grid of
    /// parameter values (--vary) times a range of seeds (--seeds), one
    /// results row per trial, a summary per grid cell.
    Sweep(sweep::SweepArgs),
    /// Write an SSP system with the connector shorthand expanded to plain SSP 1.0.
    Expand(expand::ExpandArgs),
    /// Write an SSP system as a self-contained SSP 1.0 archive: its FMUs in
    /// resources/, its parameters in resources/parameters.ssv, plain
    /// connections, its open inputs as input connectors of the system.
    Bundle(bundle::BundleArgs),
    /// Closed-loop stability criteria of Section 3 for a generator design:
    /// the parameter bindings of a generator component of SYSTEM, or the
    /// NpcGenerator start values, with --set on top.
    #[cfg(feature = "npc")]
    Stability(stability::StabilityArgs),
    /// The exact per-sample mean and standard deviation of the NPC loop of
    /// SYSTEM under its channels' random delays (a Markov jump linear
    /// system), the expected sum of squared errors and the mean-square
    /// stability radius: what a Monte Carlo sweep estimates, without its
    /// sampling error.
    #[cfg(feature = "npc")]
    Moments(moments::MomentsArgs),
    /// An NPC loop from a plant (continuous G(s) with a hold, or discrete),
    /// its delay bounds and a nominal controller (given, or by pole
    /// placement): the generator's parameters and a report of the nominal
    /// poles, the delay criteria and the step response.
    #[cfg(feature = "npc")]
    Design(design::DesignArgs),
    /// Write the .fmu file of every model, with the binaries of every
    /// shipped platform (linux64, win64).
    #[cfg(feature = "npc")]
    Pack(pack::PackArgs),
    /// Regenerate the committed modelDescription/*.xml from the variable tables.
    #[cfg(feature = "npc")]
    ModelDescriptions(model_descriptions::ModelDescriptionsArgs),
}

/// Why a command failed; `main` prints it after `harness: `.
#[derive(Debug)]
pub enum CliError {
    /// Arguments that do not go together, or one that breaks its rule.
    Usage(String),
    Ssp(ssp::SspError),
    Import(ImportError),
    Table(TableError),
    /// A run that stopped; `note` says where its samples went.
    Run {
        error: RunError,
        note: String,
    },
    Plot(PlotError),
    Output(OutputError),
    /// `--expect`: the first difference from the golden file.
    Mismatch {
        expected: PathBuf,
        rtol: f64,
        atol: f64,
        mismatch: Mismatch,
    },
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The standard output refused a line (a closed pipe: `| head`).
    Stdout(std::io::Error),
    Bundle(harness::bundle::BundleError),
    #[cfg(feature = "npc")]
    Pack(harness::pack::PackError),
    #[cfg(feature = "npc")]
    Stability(harness::stability::StabilityError),
    #[cfg(feature = "npc")]
    Moments(harness::moments::MomentsError),
    Sweep(harness::sweep::SweepError),
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(message) => f.write_str(message),
            CliError::Ssp(e) => write!(f, "{e}"),
            CliError::Import(e) => write!(f, "{e}"),
            CliError::Table(e) => write!(f, "{e}"),
            CliError::Run { error, note } => write!(f, "{error}{note}"),
            CliError::Plot(e) => write!(f, "{e}"),
            CliError::Output(e) => write!(f, "{e}"),
            CliError::Mismatch {
                expected,
                rtol,
                atol,
                mismatch,
            } => write!(
                f,
                "the result differs from {} (rtol {rtol}, atol {atol}): {mismatch}",
                expected.display()
            ),
            CliError::Write { path, source } => write!(f, "writing {}: {source}", path.display()),
            CliError::Stdout(e) => write!(f, "writing the standard output: {e}"),
            CliError::Bundle(e) => write!(f, "{e}"),
            #[cfg(feature = "npc")]
            CliError::Pack(e) => write!(f, "{e}"),
            #[cfg(feature = "npc")]
            CliError::Stability(e) => write!(f, "{e}"),
            #[cfg(feature = "npc")]
            CliError::Moments(e) => write!(f, "{e}"),
            CliError::Sweep(e) => write!(f, "{e}"),
        }
    }
}

/// `?` on each module's error.
macro_rules! cli_error_from {
    ($($variant:ident($ty:ty)),* $(,)?) => {
        $(impl From<$ty> for CliError {
            fn from(e: $ty) -> Self {
                CliError::$variant(e)
            }
        })*
    };
}

cli_error_from!(
    Ssp(ssp::SspError),
    Import(ImportError),
    Table(TableError),
    Plot(PlotError),
    Output(OutputError),
    Sweep(harness::sweep::SweepError),
    Bundle(harness::bundle::BundleError),
);
#[cfg(feature = "npc")]
cli_error_from!(
    Pack(harness::pack::PackError),
    Stability(harness::stability::StabilityError),
    Moments(harness::moments::MomentsError),
);

/// The variable that names the file [`record_invocation`] appends to.
pub const INVOCATION_LOG: &str = "NPC_INVOCATION_LOG";

/// Appends this invocation's arguments, tab-separated on one line, to the
/// file `$NPC_INVOCATION_LOG` names, if it is set: the test command's check
/// that every documented command was run (python/tests/docs_exercised.py).
/// One `write` per line, so that parallel tests do not interleave.
pub fn record_invocation() {
    let Some(log) = std::env::var_os(INVOCATION_LOG) else {
        return;
    };
    let arguments = std::env::args_os().skip(1);
    let words = std::iter::once("harness".to_string())
        .chain(arguments.map(|word| word.to_string_lossy().replace(['\t', '\n'], " ")));
    let line = words.collect::<Vec<_>>().join("\t") + "\n";
    let appended = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log)
        .and_then(|mut file| file.write_all(line.as_bytes()));
    if let Err(error) = appended {
        let log = Path::new(&log).display();
        eprintln!("harness: warning: cannot append to {log} (${INVOCATION_LOG}): {error}");
    }
}

/// The threads of `--threads` (default: the available cores), within
/// 1..=[`harness::sweep::MAX_THREADS`].
pub fn threads(argument: Option<usize>) -> Result<usize, CliError> {
    let limit = harness::sweep::MAX_THREADS;
    match argument {
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get().min(limit))),
        Some(n) if (1..=limit).contains(&n) => Ok(n),
        Some(n) => Err(CliError::Usage(format!(
            "--threads {n}: the threads are 1..={limit}"
        ))),
    }
}

/// Prints `text` and a line feed on the standard output; a closed pipe is
/// an error, not a panic.
pub fn say(text: impl fmt::Display) -> Result<(), CliError> {
    use std::io::Write;
    writeln!(std::io::stdout().lock(), "{text}").map_err(CliError::Stdout)
}

/// `a, b` or `none`.
pub fn listed(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// A progress bar on standard error when it is a terminal.
pub fn progress_bar(message: &str, template: &str) -> Option<ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(0);
        bar.set_style(
            ProgressStyle::with_template(template)
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_message(message.to_string());
        bar
    })
}

/// An output file of a command: not one of its inputs, and its folder writable.
pub fn create_output(
    flag: &str,
    path: &Path,
    inputs: &[(&str, &Path)],
) -> Result<OutputFile, CliError> {
    output::check_not_input(flag, path, inputs)?;
    Ok(OutputFile::create(path)?)
}

/// The files a command reads from `system`, which no output may name: its
/// SSD or SSP, its FMUs, its parameter files, and the existing files its
/// String parameters name (a channel's trace, say).
pub fn system_files(system: &ssp::System) -> Vec<(&'static str, &Path)> {
    let mut files = vec![("the system", system.source.as_path())];
    files.extend(
        system
            .components
            .iter()
            .map(|c| ("an FMU of the system", c.source.as_path())),
    );
    files.extend(
        system
            .parameter_files
            .iter()
            .map(|p| ("a parameter file of the system", p.as_path())),
    );
    files.extend(
        system
            .components
            .iter()
            .flat_map(|c| &c.parameters)
            .filter_map(|p| match &p.value {
                ssp::Value::String(name) if Path::new(name).is_file() => Some(Path::new(name)),
                _ => None,
            })
            .map(|p| ("a file a parameter of the system names", p)),
    );
    files
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_and_write_with_binary_units() {
        for (text, bytes) in [
            ("4096", 4096),
            ("512M", 512 << 20),
            ("8g", 8 << 30),
            ("1T", 1 << 40),
        ] {
            assert_eq!(text.parse::<Size>(), Ok(Size(bytes)), "{text}");
        }
        assert_eq!(Size(8 << 30).to_string(), "8G");
        assert_eq!(Size(1536 << 20).to_string(), "1536M");
        assert_eq!(Size(1000).to_string(), "1000");
        assert_eq!(Size(0).to_string(), "0");
        for bad in ["", "G", "1.5G", "-1", "99999999999T", "8GiB"] {
            assert!(bad.parse::<Size>().is_err(), "{bad}");
        }
    }
}
