//! `harness run`: one run of a system, streamed to a CSV, drawn, compared
//! with a golden file.

use super::system::{SystemArgs, run_inputs};
use super::{CliError, create_output, progress_bar, say};
use clap::Args;
use harness::master::{Instances, Plan, Recorder, RunOptions, RunReport};
#[cfg(feature = "npc")]
use harness::npc;
use harness::output::{self, OutputFile};
use harness::plot::{Curve, PlotError, plot_curves};
use harness::record::Decimated;
use harness::ssp;
use harness::table::{CsvWriter, Expectation, Table};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub system: SystemArgs,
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
    /// Let the FMUs log their debug categories, each message printed on
    /// standard error as it comes.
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

/// `harness run`.
pub fn run(args: RunArgs) -> Result<(), CliError> {
    let system = args.system.load()?;
    let sets = parse_sets(&args.set)?;
    // Every output is checked, and its file created, before anything runs.
    let inputs = run_inputs(
        &system,
        args.system.input.as_deref(),
        args.expect.as_deref(),
    );
    if let Some(out) = &args.out {
        // Where a failed run's samples go must not be an input either.
        let incomplete = incomplete_path(out);
        output::check_not_input(
            &format!(
                "--out (whose incomplete result is {})",
                incomplete.display()
            ),
            &incomplete,
            &inputs,
        )?;
    }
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
    if args.fmu_logging {
        harness::fmu::set_echo(harness::fmu::Echo::Everything);
    }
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
                    Ok(written) if written == out => format!(
                        "\nthe {samples} samples recorded before the fault went to {}",
                        out.display()
                    ),
                    Ok(written) => format!(
                        "\nthe {samples} samples recorded before the fault are in {} (not in {})",
                        written.display(),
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
    if let (Some(mut png), Some(plot)) = (png, &mut recorder.plot) {
        let values = plot.values().to_vec();
        let curves: Vec<Curve> = plot_names
            .iter()
            .zip(&values)
            .map(|(name, values)| Curve { name, values })
            .collect();
        plot_curves(
            &mut png,
            &system.document_name,
            plot.times(),
            Some(report.step),
            &curves,
        )
        .map_err(|e| PlotError::at(png.path(), e.problem))?;
        png.commit()?;
    }
    say(format_args!("{}", summary(&system, &report)))?;
    if let (Some(expected), Some(expect)) = (&args.expect, recorder.expect) {
        if let Some(mismatch) = expect.finish() {
            return Err(CliError::Mismatch {
                expected: expected.clone(),
                rtol: args.rtol,
                atol: args.atol,
                mismatch,
            });
        }
        say(format_args!(
            "matches {} (rtol {}, atol {})",
            expected.display(),
            args.rtol,
            args.atol
        ))?;
    }
    Ok(())
}
