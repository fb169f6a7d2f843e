//! The project's command line: packs the FMUs and regenerates their model
//! descriptions.

use clap::{Parser, Subcommand};
use harness::pack;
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
