//! `harness expand`: a system with the connector shorthand expanded, as
//! plain SSP 1.0.

use super::{CliError, system_files};
use clap::Args;
use harness::{output, ssp};
use std::path::PathBuf;

#[derive(Args)]
pub struct ExpandArgs {
    system: PathBuf,
    #[arg(long)]
    out: PathBuf,
}

/// `harness expand`.
pub fn run(args: ExpandArgs) -> Result<(), CliError> {
    let system = ssp::load(&args.system)?;
    output::check_not_input("--out", &args.out, &system_files(&system))?;
    let text = ssp::write_plain(&system);
    Ok(output::write_file(&args.out, text.as_bytes())?)
}
