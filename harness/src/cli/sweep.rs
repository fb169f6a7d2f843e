//! `harness sweep`: many trials of a system in-process, one results row per
//! trial, a summary per grid cell.

use super::system::{SystemArgs, run_inputs};
use super::{CliError, create_output, progress_bar, say, threads};
use clap::Args;
use harness::master::RunOptions;
#[cfg(feature = "npc")]
use harness::npc;
use harness::plot::PlotError;
use harness::sweep::{self, Sweep};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct SweepArgs {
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
    /// Threads, 1..=256 (default: the available cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Results, one row per trial: FILE.csv or FILE.parquet, streamed.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The cost against each varied parameter, median and 5-95 % band (PNG).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// CSV of the error's mean and standard deviation at each sample over
    /// each cell's trials: the varied values, time, trials, mean, std.
    #[arg(long)]
    moments: Option<PathBuf>,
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

/// `harness sweep`.
pub fn run(args: SweepArgs) -> Result<(), CliError> {
    let system = args.system.load()?;
    let threads = threads(args.threads)?;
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
    if let Some(plot) = &args.plot {
        inputs.push(("the --plot file", plot));
    }
    let moments_file = args
        .moments
        .as_deref()
        .map(|path| create_output("--moments", path, &inputs))
        .transpose()?;
    let (options, conventions) = sweep_conventions(args.system.options());
    let spec = sweep::SweepArgs {
        seeds: args.seeds.clone(),
        vary: args.vary.clone(),
        error: args.error.clone(),
    };
    let started = std::time::Instant::now();
    let mut study = Sweep::new(&system, options, &spec, &conventions)?;
    if moments_file.is_some() {
        study.keep_samples();
    }
    let moments_error = |e: &dyn std::fmt::Display| CliError::Usage(writing(&args.moments, e));
    let mut per_sample = match moments_file {
        Some(file) => Some(
            sweep::per_sample::PerSample::new(&study, std::io::BufWriter::new(file))
                .map_err(|e| moments_error(&e))?,
        ),
        None => None,
    };
    let trials = study.trials();
    let threads = study.threads(trials, threads);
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
            if let Some(p) = &mut per_sample {
                p.add(&result).map_err(|e| writing(&args.moments, &e))?;
            }
            match &mut writer {
                Some(w) => w.write(&result).map_err(|e| writing(&args.out, &e)),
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
    outcome.map_err(CliError::Usage)?;
    if let Some(w) = writer {
        w.finish()
            .map_err(|e| CliError::Usage(writing(&args.out, &e)))?
            .commit()?;
    }
    if let Some(p) = per_sample {
        p.finish()
            .and_then(|w| w.into_inner().map_err(|e| e.into_error()))
            .map_err(|e| moments_error(&e))?
            .commit()?;
    }
    let statistics = gathered.statistics();
    if let Some(mut png) = png {
        sweep::summary::plot(&mut png, &system.document_name, &study, &statistics)
            .map_err(|e| PlotError::at(png.path(), e.problem))?;
        png.commit()?;
    }
    sweep::summary::table(&mut std::io::stdout().lock(), &study, &statistics)
        .map_err(CliError::Stdout)?;
    let wall = started.elapsed().as_secs_f64();
    say(format_args!(
        "{}: {trials} trials of {} samples in {wall:.2} s on {threads} thread(s) \
         ({:.0} trials/s); {failures} failed.",
        system.document_name,
        study.plan().samples(),
        trials as f64 / wall.max(1e-9),
    ))?;
    if let Some((trial, message)) = first_failure {
        say(format_args!("first failure, trial {trial}: {message}"))?;
    }
    Ok(())
}

/// "writing FILE: problem", for an output file being streamed.
fn writing(path: &Option<PathBuf>, problem: &dyn std::fmt::Display) -> String {
    let path = path.as_deref().unwrap_or(Path::new(""));
    format!("writing {}: {problem}", path.display())
}
