//! The project's command line: runs SSP systems of FMI 2.0 co-simulation
//! FMUs; with the `npc` feature also analyses the closed-loop stability of
//! NPC designs, packs the NPC FMUs and regenerates their model descriptions.
//! Each subcommand is a module of [`cli`]; this file only dispatches.

mod cli;

use clap::Parser;
use cli::{Cli, CliError, Command};
use harness::{cleanup, text, unpack};
use std::process::ExitCode;

fn execute(cli: Cli) -> Result<(), CliError> {
    unpack::set_limits(cli.unpack.limits());
    match cli.command {
        Command::Run(args) => cli::run::run(args),
        Command::Sweep(args) => cli::sweep::run(args),
        Command::Expand(args) => cli::expand::run(args),
        Command::Bundle(args) => cli::bundle::run(args),
        #[cfg(feature = "npc")]
        Command::Stability(args) => cli::stability::run(args),
        #[cfg(feature = "npc")]
        Command::Moments(args) => cli::moments::run(args),
        #[cfg(feature = "npc")]
        Command::Design(args) => cli::design::run(args),
        #[cfg(feature = "npc")]
        Command::Pack(args) => cli::pack::run(args),
        #[cfg(feature = "npc")]
        Command::ModelDescriptions(args) => cli::model_descriptions::run(args),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli::record_invocation();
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
