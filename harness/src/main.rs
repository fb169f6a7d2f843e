//! The project's command line: packs the FMUs, regenerates their model
//! descriptions and analyses closed-loop stability.

use clap::{Parser, Subcommand};
use harness::pack;
use harness::stability::{self, design};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "harness",
    version,
    about = "Co-simulation harness for the NPC FMUs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write NpcGenerator, NpcCompensator, NetworkDelay and ArxPlant .fmu files.
    Pack {
        /// Folder for the .fmu files.
        #[arg(long, default_value = "out/fmus")]
        out: PathBuf,
        /// The FMU binary (default: libfmu_npc.so next to this executable).
        #[arg(long)]
        binary: Option<PathBuf>,
    },
    /// Regenerate the committed modelDescription/*.xml from the variable tables.
    ModelDescriptions {
        #[arg(long, default_value = "modelDescription")]
        out: PathBuf,
    },
    /// Closed-loop stability criteria of Section 3 for a generator design
    /// (NpcGenerator parameters over their start values).
    Stability {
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
    },
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Pack { out, binary } => {
            let binary = match binary {
                Some(b) => b,
                None => pack::default_binary()?,
            };
            for path in pack::pack(&out, &binary)? {
                println!("wrote {}", path.display());
            }
        }
        Command::ModelDescriptions { out } => {
            for path in pack::write_model_descriptions(&out)? {
                println!("wrote {}", path.display());
            }
        }
        Command::Stability {
            set,
            fwd,
            bwd,
            out,
            plot,
            polys,
            random,
            threads,
        } => {
            let mut values = std::collections::HashMap::new();
            for item in &set {
                let (name, value) = item
                    .split_once('=')
                    .ok_or_else(|| format!("--set '{item}': expected NAME=VALUE"))?;
                values.insert(name.trim().to_string(), value.to_string());
            }
            design::check_parameter_names(values.keys().map(String::as_str))
                .map_err(|e| format!("--set: {e}"))?;
            let design = design::generator_design(&|name| values.get(name).cloned())?;
            let options = stability::Options {
                design,
                forward: fwd.map(|t| design::parse_range("--fwd", &t)).transpose()?,
                backward: bwd.map(|t| design::parse_range("--bwd", &t)).transpose()?,
                out,
                plot,
                polys,
                random,
                threads: threads
                    .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
            };
            stability::run(&options, &mut std::io::stdout().lock())?;
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("harness: {message}");
            ExitCode::FAILURE
        }
    }
}
