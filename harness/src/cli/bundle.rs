//! `harness bundle`: a system as a self-contained SSP 1.0 archive.

use super::{CliError, listed, system_files};
use clap::Args;
use harness::{bundle, output, ssp};
use std::path::PathBuf;

#[derive(Args)]
pub struct BundleArgs {
    system: PathBuf,
    /// The archive to write (NAME.ssp).
    #[arg(long)]
    out: PathBuf,
    /// A component output to expose as an output connector of the
    /// system, `[NAME=]component.variable` (repeatable; default: the
    /// Real outputs that depend on no input, such as a plant's).
    #[arg(long = "output", value_name = "[NAME=]COMPONENT.VARIABLE")]
    outputs: Vec<String>,
}

/// `harness bundle`.
pub fn run(args: BundleArgs) -> Result<(), CliError> {
    let system = ssp::load(&args.system)?;
    output::check_not_input("--out", &args.out, &system_files(&system))?;
    let exposed = bundle::bundle(&system, &args.out, &args.outputs)?;
    println!(
        "wrote {} (system inputs: {}; system outputs: {})",
        args.out.display(),
        listed(&exposed.inputs),
        listed(&exposed.outputs)
    );
    Ok(())
}
