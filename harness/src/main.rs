//! The project's command line: runs SSP systems of FMI 2.0 co-simulation
//! FMUs; with the `npc` feature also analyses the closed-loop stability of
//! NPC designs, packs the NPC FMUs and regenerates their model descriptions.

use clap::{Args, Parser, Subcommand};
use harness::fmu::{ImportError, preload_global};
use harness::master::{
    DEFAULT_MAX_SAMPLES, Instances, Plan, Recorder, RunError, RunOptions, RunReport,
};
use harness::output::{self, OutputError, OutputFile};
use harness::plot::{Curve, PlotError, plot_curves};
use harness::record::Decimated;
use harness::schedule::Mode;
use harness::ssp;
use harness::sweep::{self, Sweep};
use harness::table::{CsvWriter, Expectation, Mismatch, Table, TableError};
use harness::{bundle, cleanup, text, unpack};
#[cfg(feature = "npc")]
use harness::{npc, pack, stability};
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "harness",
    version,
    about = "Co-simulation harness for FMI 2.0 co-simulation FMUs"
)]
struct Cli {
    #[command(flatten)]
    unpack: UnpackArgs,
    #[command(subcommand)]
    command: Command,
}

/// The bounds on unpacking .fmu and .ssp archives (docs/robustness.md).
#[derive(Args)]
struct UnpackArgs {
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
enum Command {
    /// Run an SSP system (.ssd or .ssp) with a fixed step.
    Run(RunArgs),
    /// Run many trials of an SSP system in-process on all cores: a grid of
    /// parameter values (--vary) times a range of seeds (--seeds), one
    /// results row per trial, a summary per grid cell.
    Sweep(SweepArgs),
    /// Write an SSP system with the connector shorthand expanded to plain SSP 1.0.
    Expand {
        system: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Write an SSP system as a self-contained SSP 1.0 archive: its FMUs in
    /// resources/, its parameters in resources/parameters.ssv, plain
    /// connections, its open inputs as input connectors of the system.
    Bundle {
        system: PathBuf,
        /// The archive to write (NAME.ssp).
        #[arg(long)]
        out: PathBuf,
        /// A component output to expose as an output connector of the
        /// system, `[NAME=]component.variable` (repeatable; default: the
        /// Real outputs that depend on no input, such as a plant's).
        #[arg(long = "output", value_name = "[NAME=]COMPONENT.VARIABLE")]
        outputs: Vec<String>,
    },
    /// Closed-loop stability criteria of Section 3 for a generator design:
    /// the parameter bindings of a generator component of SYSTEM, or the
    /// NpcGenerator start values, with --set on top.
    #[cfg(feature = "npc")]
    Stability(StabilityArgs),
    /// Write the .fmu file of every model, with the binaries of every
    /// shipped platform (linux64, win64).
    #[cfg(feature = "npc")]
    Pack {
        /// Folder for the .fmu files.
        #[arg(long, default_value = "out/fmus")]
        out: PathBuf,
        /// The platforms to pack, comma separated (default: linux64,win64).
        #[arg(long, value_delimiter = ',')]
        platform: Option<Vec<String>>,
        /// The binary of a platform, `PLATFORM=PATH` (repeatable; default: the
        /// cdylib cross-built for it under target/<rust target>/release/).
        #[arg(long, value_name = "PLATFORM=PATH")]
        binary: Vec<String>,
    },
    /// Regenerate the committed modelDescription/*.xml from the variable tables.
    #[cfg(feature = "npc")]
    ModelDescriptions {
        #[arg(long, default_value = "modelDescription")]
        out: PathBuf,
    },
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    system: SystemArgs,
    /// Write the recorded signals to this CSV file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw the signals into this PNG (default: each output that depends on
    /// no input, such as a plant's, and the inputs read from --input).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Signals to plot instead of the default, comma separated.
    #[arg(long, value_delimiter = ',')]
    plot_signals: Option<Vec<String>>,
    /// Variables to record, comma separated `component.variable` (default:
    /// every output and the inputs read from --input).
    #[arg(long, value_delimiter = ',')]
    record: Option<Vec<String>>,
    /// Compare with this CSV; exit non-zero at the first difference.
    #[arg(long)]
    expect: Option<PathBuf>,
    /// Relative tolerance of --expect.
    #[arg(long, default_value_t = 1e-9)]
    rtol: f64,
    /// Absolute tolerance of --expect.
    #[arg(long, default_value_t = 1e-12)]
    atol: f64,
    /// Let the FMUs log their debug categories.
    #[arg(long)]
    fmu_logging: bool,
    /// Record NaN and infinite values instead of stopping at the first.
    #[arg(long)]
    allow_non_finite: bool,
    /// A parameter value over the system's bindings, e.g. `--set fwd.seed=7`
    /// (repeatable; a sweep's row gives the values that reproduce its trial).
    #[arg(long = "set", value_name = "COMP.PARAM=VALUE")]
    set: Vec<String>,
}

#[derive(Args)]
struct SweepArgs {
    #[command(flatten)]
    system: SystemArgs,
    /// Trials per grid cell: seeds `A..B` (inclusive) or `A`; each
    /// component's `seed` parameter gets a value derived from the trial's
    /// seed and the component's name.
    #[arg(long, default_value = "0")]
    seeds: String,
    /// `COMP.PARAM=v1,v2,...` (repeatable; the grid is their product);
    /// `P1,P2=a,b:c` varies parameters together, each value one for all or
    /// one per parameter separated by `:`.
    #[arg(long, value_name = "COMP.PARAM=VALUES")]
    vary: Vec<String>,
    /// The error e = A - B whose sse, iae and max_abs each row reports:
    /// variables `COMP.VAR`; B may be a number (omitted: 0) or a variable k
    /// samples earlier, `COMP.VAR@k`.
    #[arg(long, value_name = "A[:B]")]
    error: String,
    /// Threads (default: the available cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Results, one row per trial: FILE.csv or FILE.parquet, streamed.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The cost against each varied parameter, median and 5-95 % band (PNG).
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// What `run` and `sweep` share: the system and how it is stepped.
#[derive(Args)]
struct SystemArgs {
    /// The system: SystemStructure.ssd, another .ssd file, or a .ssp archive.
    #[arg(value_name = "SYSTEM")]
    path: PathBuf,
    /// Stop time (default: the system's DefaultExperiment stopTime).
    #[arg(long)]
    stop_time: Option<f64>,
    /// Step size (default: the components' common Ts, else their default step).
    #[arg(long)]
    step: Option<f64>,
    /// Values for unconnected inputs: CSV with `time` then `component.variable`
    /// columns; each sample takes the last row at or before its time.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Jacobi stepping: every output read before any input is set.
    #[arg(long)]
    jacobi: bool,
    /// Shared libraries to load globally first (e.g. libpython for pythonfmu FMUs).
    #[arg(long)]
    preload: Vec<PathBuf>,
    /// The most communication points a run (a sweep: each trial) may have.
    #[arg(long, default_value_t = DEFAULT_MAX_SAMPLES)]
    max_samples: usize,
}

impl SystemArgs {
    /// Loads the libraries to preload, then the system.
    fn load(&self) -> Result<ssp::System, CliError> {
        for lib in &self.preload {
            preload_global(lib)?;
        }
        Ok(ssp::load(&self.path)?)
    }

    /// The run options these arguments set.
    fn options(&self) -> RunOptions {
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

#[cfg(feature = "npc")]
#[derive(Args)]
struct StabilityArgs {
    /// An SSP system holding the generator (default: none, the start values).
    system: Option<PathBuf>,
    /// The generator component of SYSTEM (default: its only NpcGenerator).
    #[arg(long)]
    generator: Option<String>,
    /// NpcGenerator parameter, e.g. `--set A[1]=-1.088 --set N=25` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Forward delays k: `a`, `a..b` (inclusive) or `a..b:s` (default: N).
    #[arg(long)]
    fwd: Option<String>,
    /// Backward delays f, the generator's f with them (default: feedbackDelay).
    #[arg(long)]
    bwd: Option<String>,
    /// CSV of the grid: fwd,bwd,max_pole_modulus,stable.
    #[arg(long)]
    out: Option<PathBuf>,
    /// PNG heat map of the largest pole modulus over the grid.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Binary file of the grid's polynomials (format: harness::stability).
    #[arg(long)]
    polys: Option<PathBuf>,
    /// Verdicts for forward delays random in 0..=K (constant backward delay feedbackDelay).
    #[arg(long, value_name = "K")]
    random: Option<usize>,
    /// Threads for the grid (default: the available cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// Why a command failed; `main` prints it after `harness: `.
#[derive(Debug)]
enum CliError {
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
    Bundle(bundle::BundleError),
    #[cfg(feature = "npc")]
    Pack(pack::PackError),
    #[cfg(feature = "npc")]
    Stability(stability::StabilityError),
    Sweep(sweep::SweepError),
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
            CliError::Bundle(e) => write!(f, "{e}"),
            #[cfg(feature = "npc")]
            CliError::Pack(e) => write!(f, "{e}"),
            #[cfg(feature = "npc")]
            CliError::Stability(e) => write!(f, "{e}"),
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
    Sweep(sweep::SweepError),
    Bundle(bundle::BundleError),
);

/// `a, b` or `none`.
fn listed(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}
#[cfg(feature = "npc")]
cli_error_from!(Pack(pack::PackError), Stability(stability::StabilityError));

#[cfg(feature = "npc")]
fn stability(args: StabilityArgs) -> Result<(), CliError> {
    let mut values = match &args.system {
        Some(system) => stability::generator_bindings(system, args.generator.as_deref())?,
        None if args.generator.is_some() => {
            return Err(CliError::Usage(
                "--generator names a component of a system: give the SYSTEM".into(),
            ));
        }
        None => Default::default(),
    };
    let mut set = std::collections::HashMap::new();
    for item in &args.set {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| CliError::Usage(format!("--set '{item}': expected NAME=VALUE")))?;
        set.insert(name.trim().to_string(), value.to_string());
    }
    stability::design::check_parameter_names(set.keys().map(String::as_str))
        .map_err(|e| CliError::Usage(format!("--set: {e}")))?;
    values.extend(set);
    let design = stability::design::generator_design(&|name| values.get(name).cloned())?;
    let options = stability::Options {
        design,
        forward: args
            .fwd
            .map(|t| stability::design::parse_range("--fwd", &t))
            .transpose()?,
        backward: args
            .bwd
            .map(|t| stability::design::parse_range("--bwd", &t))
            .transpose()?,
        out: args.out,
        plot: args.plot,
        polys: args.polys,
        random: args.random,
        threads: args
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
    };
    Ok(stability::run(&options, &mut std::io::stdout().lock())?)
}

/// Where the samples of a run that failed are written: next to --out, under
/// a name that cannot pass for a complete result.
fn incomplete_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map_or("results".into(), |s| s.to_string_lossy().into_owned());
    out.with_file_name(format!("{stem}.incomplete.csv"))
}

fn summary(system: &ssp::System, report: &RunReport) -> String {
    let samples = report.samples;
    let looped = report.loop_time.as_secs_f64().max(1e-12);
    let share = 100.0 * report.fmu_time.as_secs_f64() / looped;
    format!(
        "{}: {samples} samples of {} s from {} to {} in {:.3} s ({:.3} s of them stepping: \
         {:.0} samples/s, {share:.0} % inside FMI calls).{}",
        system.document_name,
        report.step,
        report.first_time,
        report.last_time,
        report.wall_time.as_secs_f64(),
        looped,
        samples as f64 / looped,
        counts_summary(report),
    )
}

/// What the summary says of [`RunReport::counts`].
#[cfg(feature = "npc")]
fn counts_summary(report: &RunReport) -> String {
    npc::channel_summary(&report.counts)
}

#[cfg(not(feature = "npc"))]
fn counts_summary(_: &RunReport) -> String {
    String::new()
}

/// The --set items as (component.parameter, value).
fn parse_sets(items: &[String]) -> Result<Vec<(String, String)>, CliError> {
    items
        .iter()
        .map(|item| match item.split_once('=') {
            Some((name, value)) => Ok((name.trim().to_string(), value.to_string())),
            None => Err(CliError::Usage(format!(
                "--set '{item}': expected COMPONENT.PARAMETER=VALUE"
            ))),
        })
        .collect()
}

/// A progress bar on standard error when it is a terminal.
fn progress_bar(message: &str, template: &str) -> Option<ProgressBar> {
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

/// What `run` does with each sample: streamed to the CSV, kept (decimated)
/// for the plot, compared with the expected file; nothing else is kept.
struct RunRecorder {
    csv: Option<CsvWriter<OutputFile>>,
    plot: Option<Decimated>,
    expect: Option<Expectation>,
}

impl Recorder for RunRecorder {
    fn record(&mut self, time: f64, values: &[f64]) -> Result<(), String> {
        if let Some(csv) = &mut self.csv {
            csv.row(time, values)
                .map_err(|e| format!("writing the results: {e}"))?;
        }
        if let Some(plot) = &mut self.plot {
            plot.record(time, values)?;
        }
        if let Some(expect) = &mut self.expect {
            expect.row(time, values);
        }
        Ok(())
    }
}

/// An output file of a run: not one of its inputs, and its folder writable.
fn create_output(
    flag: &str,
    path: &Path,
    inputs: &[(&str, &Path)],
) -> Result<OutputFile, CliError> {
    output::check_not_input(flag, path, inputs)?;
    Ok(OutputFile::create(path)?)
}

/// The files a run of `system` reads, which no output may name: the
/// system, its FMUs, the `--input` CSV and the `--expect` file.
fn run_inputs<'a>(
    system: &'a ssp::System,
    input: Option<&'a Path>,
    expect: Option<&'a Path>,
) -> Vec<(&'static str, &'a Path)> {
    let mut inputs: Vec<(&str, &Path)> = vec![("the system", system.source.as_path())];
    inputs.extend(
        system
            .components
            .iter()
            .map(|c| ("an FMU of the system", c.source.as_path())),
    );
    inputs.extend(input.map(|p| ("the input CSV (--input)", p)));
    inputs.extend(expect.map(|p| ("the expected results (--expect)", p)));
    inputs
}

fn run(args: RunArgs) -> Result<(), CliError> {
    let system = args.system.load()?;
    let sets = parse_sets(&args.set)?;
    // Every output is checked, and its file created, before anything runs.
    let inputs = run_inputs(
        &system,
        args.system.input.as_deref(),
        args.expect.as_deref(),
    );
    let out = args
        .out
        .as_deref()
        .map(|path| create_output("--out", path, &inputs))
        .transpose()?;
    let mut plot_inputs = inputs.clone();
    if let Some(out) = &args.out {
        plot_inputs.push(("the --out file", out));
    }
    let png = args
        .plot
        .as_deref()
        .map(|path| create_output("--plot", path, &plot_inputs))
        .transpose()?;
    let golden = args.expect.as_deref().map(Table::read).transpose()?;
    let options = RunOptions {
        record: args.record.clone(),
        fmu_logging: args.fmu_logging,
        allow_non_finite: args.allow_non_finite,
        ..args.system.options()
    };
    #[cfg(feature = "npc")]
    let options = npc::with_conventions(options);
    let wall = std::time::Instant::now();
    let plan = Plan::new(&system, options).map_err(|error| CliError::Run {
        error,
        note: String::new(),
    })?;
    let overrides = sets
        .iter()
        .map(|(name, value)| plan.parse_override(name, value))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::Usage(format!("--set {e}")))?;
    let plot_names = args
        .plot_signals
        .clone()
        .unwrap_or_else(|| plan.default_plot());
    let plot_columns = match &png {
        None => None,
        Some(_) => Some(
            plot_names
                .iter()
                .map(|n| {
                    plan.columns().iter().position(|c| c == n).ok_or_else(|| {
                        CliError::Usage(format!("--plot-signals: '{n}' was not recorded"))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
    };
    let csv = match out {
        Some(file) => {
            let path = file.path().to_path_buf();
            Some(
                CsvWriter::new(file, plan.columns())
                    .map_err(|source| CliError::Write { path, source })?,
            )
        }
        None => None,
    };
    let mut recorder = RunRecorder {
        csv,
        plot: plot_columns.map(|columns| Decimated::new(columns, plan.samples())),
        expect: golden.map(|g| Expectation::new(g, plan.columns(), args.rtol, args.atol)),
    };
    let bar = progress_bar(
        &system.document_name,
        "{msg} [{bar:40}] {pos}/{len} samples, {eta} left",
    );
    let progress = bar.clone().map(|b| {
        move |done: usize, total: usize| {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    });
    let result = plan.run(
        &mut Instances::new(),
        &overrides,
        &mut recorder,
        progress.as_ref().map(|p| p as &dyn Fn(usize, usize)),
    );
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let finished_csv = |csv: CsvWriter<OutputFile>| {
        csv.finish().map_err(|source| CliError::Write {
            path: args.out.clone().unwrap_or_default(),
            source,
        })
    };
    let mut report = match result {
        Ok(report) => report,
        Err(error) => {
            let mut note = String::new();
            if let (Some(csv), Some(samples)) = (recorder.csv, error.recorded) {
                let out = args.out.as_deref().expect("a CSV is written for --out");
                let path = incomplete_path(out);
                let kept = finished_csv(csv)
                    .map_err(|e| e.to_string())
                    .and_then(|file| file.commit_as(&path).map_err(|e| e.to_string()));
                note = match kept {
                    Ok(()) => format!(
                        "\nthe {samples} samples recorded before the fault are in {} (not in {})",
                        path.display(),
                        out.display()
                    ),
                    Err(e) => format!("\nand writing the recorded samples failed: {e}"),
                };
            }
            return Err(CliError::Run { error, note });
        }
    };
    report.wall_time = wall.elapsed();
    if let Some(csv) = recorder.csv {
        finished_csv(csv)?.commit()?;
    }
    if let (Some(png), Some(plot)) = (png, &mut recorder.plot) {
        let values = plot.values().to_vec();
        let curves: Vec<Curve> = plot_names
            .iter()
            .zip(&values)
            .map(|(name, values)| Curve { name, values })
            .collect();
        plot_curves(
            png.temporary_path(),
            &system.document_name,
            plot.times(),
            Some(report.step),
            &curves,
        )
        .map_err(|e| PlotError::at(png.path(), e.problem))?;
        png.commit()?;
    }
    println!("{}", summary(&system, &report));
    if let (Some(expected), Some(expect)) = (&args.expect, recorder.expect) {
        if let Some(mismatch) = expect.finish() {
            return Err(CliError::Mismatch {
                expected: expected.clone(),
                rtol: args.rtol,
                atol: args.atol,
                mismatch,
            });
        }
        println!(
            "matches {} (rtol {}, atol {})",
            expected.display(),
            args.rtol,
            args.atol
        );
    }
    Ok(())
}

/// The sweep's conventions: this project's with the `npc` feature.
#[cfg(feature = "npc")]
fn sweep_conventions(options: RunOptions) -> (RunOptions, sweep::Conventions) {
    (npc::with_conventions(options), npc::sweep_conventions())
}

#[cfg(not(feature = "npc"))]
fn sweep_conventions(options: RunOptions) -> (RunOptions, sweep::Conventions) {
    (options, sweep::Conventions::default())
}

fn run_sweep(args: SweepArgs) -> Result<(), CliError> {
    let system = args.system.load()?;
    let threads = match args.threads {
        Some(0) => return Err(CliError::Usage("--threads 0: at least one thread".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let mut inputs = run_inputs(&system, args.system.input.as_deref(), None);
    if let Some(out) = &args.out {
        sweep::results::check_results_path(out)
            .map_err(|e| CliError::Usage(format!("--out {}: {e}", out.display())))?;
    }
    let out = args
        .out
        .as_deref()
        .map(|path| create_output("--out", path, &inputs))
        .transpose()?;
    if let Some(out) = &args.out {
        inputs.push(("the --out file", out));
    }
    let png = args
        .plot
        .as_deref()
        .map(|path| create_output("--plot", path, &inputs))
        .transpose()?;
    let (options, conventions) = sweep_conventions(args.system.options());
    let spec = sweep::SweepArgs {
        seeds: args.seeds.clone(),
        vary: args.vary.clone(),
        error: args.error.clone(),
    };
    let started = std::time::Instant::now();
    let study = Sweep::new(&system, options, &spec, &conventions)?;
    let trials = study.trials();
    let mut writer = match out {
        Some(file) => Some(sweep::results::writer(file, study.columns()).map_err(CliError::Usage)?),
        None => None,
    };
    let bar = progress_bar(
        &system.document_name,
        "{msg} [{bar:40}] {pos}/{len} trials, {per_sec}, {eta} left",
    );
    if let Some(b) = &bar {
        b.set_length(trials);
    }
    let mut gathered = sweep::summary::Gathered::new(&study);
    let mut failures = 0u64;
    let mut first_failure = None;
    let outcome = study.run(
        0..trials,
        threads,
        |result| {
            gathered.add(&result);
            if let Err(message) = &result.status {
                failures += 1;
                first_failure.get_or_insert_with(|| (result.trial, message.clone()));
            }
            match &mut writer {
                Some(w) => w.write(&result),
                None => Ok(()),
            }
        },
        &|done| {
            if let Some(b) = &bar {
                b.inc(done);
            }
        },
    );
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let path = args.out.clone().unwrap_or_default();
    outcome.map_err(|e| CliError::Usage(format!("writing {}: {e}", path.display())))?;
    if let Some(w) = writer {
        w.finish()
            .map_err(|e| CliError::Usage(format!("writing {}: {e}", path.display())))?
            .commit()?;
    }
    let statistics = gathered.statistics();
    if let Some(png) = png {
        sweep::summary::plot(
            png.temporary_path(),
            &system.document_name,
            &study,
            &statistics,
        )
        .map_err(|e| PlotError::at(png.path(), e.problem))?;
        png.commit()?;
    }
    print!("{}", sweep::summary::table(&study, &statistics));
    let wall = started.elapsed().as_secs_f64();
    println!(
        "{}: {trials} trials of {} samples in {wall:.2} s on {threads} thread(s) \
         ({:.0} trials/s); {failures} failed.",
        system.document_name,
        study.plan().samples(),
        trials as f64 / wall.max(1e-9),
    );
    if let Some((trial, message)) = first_failure {
        println!("first failure, trial {trial}: {message}");
    }
    Ok(())
}

/// The binaries `harness pack` packs: one per platform of `--platform`
/// (default: every shipped one), from `--binary PLATFORM=PATH` or where
/// cargo cross-builds it.
#[cfg(feature = "npc")]
fn pack_binaries(
    platforms: Option<Vec<String>>,
    binaries: &[String],
) -> Result<Vec<pack::PlatformBinary>, CliError> {
    let platforms = match platforms {
        Some(names) => names
            .iter()
            .map(|n| pack::shipped_platform(n.trim()))
            .collect::<Result<Vec<_>, _>>()?,
        None => pack::SHIPPED.iter().map(|t| t.platform).collect(),
    };
    let mut given = Vec::new();
    for item in binaries {
        let (name, path) = item.split_once('=').ok_or_else(|| {
            CliError::Usage(format!(
                "--binary '{item}': expected PLATFORM=PATH, e.g. linux64=libfmu_npc.so"
            ))
        })?;
        let platform = pack::shipped_platform(name.trim())?;
        if !platforms.contains(&platform) {
            return Err(CliError::Usage(format!(
                "--binary '{item}': {platform} is not among the platforms packed (--platform)"
            )));
        }
        given.push((platform, PathBuf::from(path)));
    }
    platforms
        .into_iter()
        .map(|platform| {
            let path = match given.iter().rev().find(|(p, _)| *p == platform) {
                Some((_, path)) => path.clone(),
                None => pack::cross_built(pack::shipped(platform).expect("a shipped platform"))?,
            };
            Ok(pack::PlatformBinary { platform, path })
        })
        .collect()
}

/// The files a command reads from `system`: its SSD and its FMUs.
fn system_files(system: &ssp::System) -> Vec<(&'static str, &Path)> {
    let mut files = vec![("the system", system.source.as_path())];
    files.extend(
        system
            .components
            .iter()
            .map(|c| ("an FMU", c.source.as_path())),
    );
    files
}

fn execute(cli: Cli) -> Result<(), CliError> {
    unpack::set_limits(unpack::Limits {
        total: cli.unpack.max_unpacked.0,
        entry: cli.unpack.max_unpacked_entry.0,
    });
    match cli.command {
        Command::Run(args) => run(args),
        Command::Sweep(args) => run_sweep(args),
        #[cfg(feature = "npc")]
        Command::Stability(args) => stability(args),
        Command::Bundle {
            system,
            out,
            outputs,
        } => {
            let system = ssp::load(&system)?;
            output::check_not_input("--out", &out, &system_files(&system))?;
            let exposed = bundle::bundle(&system, &out, &outputs)?;
            println!(
                "wrote {} (system inputs: {}; system outputs: {})",
                out.display(),
                listed(&exposed.inputs),
                listed(&exposed.outputs)
            );
            Ok(())
        }
        Command::Expand { system, out } => {
            let system = ssp::load(&system)?;
            output::check_not_input("--out", &out, &system_files(&system))?;
            let text = ssp::write_plain(&system);
            Ok(output::write_file(&out, text.as_bytes())?)
        }
        #[cfg(feature = "npc")]
        Command::Pack {
            out,
            platform,
            binary,
        } => {
            let binaries = pack_binaries(platform, &binary)?;
            for path in pack::pack(&out, &binaries)? {
                println!("wrote {}", path.display());
            }
            Ok(())
        }
        #[cfg(feature = "npc")]
        Command::ModelDescriptions { out } => {
            for path in pack::write_model_descriptions(&out)? {
                println!("wrote {}", path.display());
            }
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(problem) = cleanup::remove_on_signal() {
        eprintln!("harness: warning: {problem}; an interrupted run may leave its files behind");
    }
    match execute(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("harness: {}", text::bounded(&error.to_string()));
            ExitCode::FAILURE
        }
    }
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
