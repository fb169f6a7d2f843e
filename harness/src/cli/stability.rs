//! `harness stability`: the paper's Section 3 criteria on a generator design.

use super::{CliError, create_output, system_files, threads};
use clap::Args;
use harness::{ssp, stability};
use std::path::PathBuf;

#[derive(Args)]
pub struct StabilityArgs {
    /// An SSP system holding the generator (default: none, the start values).
    system: Option<PathBuf>,
    /// The generator component of SYSTEM (default: its only NpcGenerator).
    #[arg(long)]
    generator: Option<String>,
    /// NpcGenerator parameter, e.g. `--set A[1]=-1.088 --set N=25` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Forward delays k: `a`, `a..b` (inclusive) or `a..b:s` (default: N);
    /// at most 2000, and 100,000 grid points with --bwd.
    #[arg(long)]
    fwd: Option<String>,
    /// Backward delays f, the generator's f with them (default:
    /// feedbackDelay); at most 2000.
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
    /// Plants departing from the generator's model: `gain=a..b:s` (the
    /// plant's B over the model's) or `pole=a..b:s` (every root of A times
    /// 1 + the value), or a list `a,b,c`; against --fwd (default 0..=N).
    #[arg(long, value_name = "SPEC")]
    model_error: Option<String>,
    /// Threads for the grid, 1..=256 (default: the available cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// `harness stability`.
pub fn run(args: StabilityArgs) -> Result<(), CliError> {
    // Every result file is checked (not an input, not another result, its
    // folder writable) before any work.
    let system = args.system.as_deref().map(ssp::load).transpose()?;
    let mut taken = system.as_ref().map(system_files).unwrap_or_default();
    for (flag, path) in [
        ("--out", &args.out),
        ("--plot", &args.plot),
        ("--polys", &args.polys),
    ] {
        if let Some(path) = path {
            drop(create_output(flag, path, &taken)?);
            taken.push((flag_file(flag), path));
        }
    }
    let setup = match &system {
        Some(system) => stability::generator_setup(system, args.generator.as_deref())?,
        None if args.generator.is_some() => {
            return Err(CliError::Usage(
                "--generator names a component of a system: give the SYSTEM".into(),
            ));
        }
        None => Default::default(),
    };
    let mut values = setup.values;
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
        added: setup.added,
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
        plant: setup.plant,
        model_error: args
            .model_error
            .as_deref()
            .map(stability::model_error::ErrorGrid::parse)
            .transpose()?,
        threads: threads(args.threads)?,
    };
    Ok(stability::run(&options, &mut std::io::stdout().lock())?)
}

/// What a result file of `flag` is, for the message of another that names it.
fn flag_file(flag: &str) -> &'static str {
    match flag {
        "--out" => "the --out file",
        "--plot" => "the --plot file",
        _ => "the --polys file",
    }
}
