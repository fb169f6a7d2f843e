//! `harness bundle`: a system as a self-contained SSP 1.0 archive.

use super::{CliError, listed, say, system_files};
use clap::Args;
use harness::bundle::{self, BundleOptions};
use harness::{output, ssp};
use std::path::PathBuf;

#[derive(Args)]
pub struct BundleArgs {
    system: PathBuf,
    /// The archive to write (NAME.ssp).
    #[arg(long)]
    out: PathBuf,
    /// A component output to expose as an output connector of the
    /// system, `[NAME=]component.variable` (repeatable).
    #[arg(long = "output", value_name = "[NAME=]COMPONENT.VARIABLE")]
    outputs: Vec<String>,
    /// Connectors of the system as well: the inputs it declares and leaves
    /// open become its input connectors and (without --output) the Real
    /// outputs that depend on no input (a plant's) its output connectors.
    /// fmucontainer exposes only these; libcosim refuses them.
    #[arg(long)]
    system_connectors: bool,
    /// The timing of this project's FMUs in the bundle: `decoupled` (any
    /// master computes the same: the design is shifted by what the timing
    /// costs) or `same-sample` (for masters that honour ModelStructure).
    #[cfg(feature = "npc")]
    #[arg(long, default_value = "decoupled", value_parser = super::pack::parse_timing)]
    timing: fmi_export::Timing,
    /// Signals for open inputs, a CSV as `harness run --input` reads it:
    /// each column becomes a SignalTable component feeding its input.
    #[cfg(feature = "npc")]
    #[arg(long)]
    input: Option<PathBuf>,
}

/// `harness bundle`.
pub fn run(args: BundleArgs) -> Result<(), CliError> {
    let system = ssp::load(&args.system)?;
    #[cfg(feature = "npc")]
    let input = args
        .input
        .as_deref()
        .map(|p| ("the input CSV (--input)", p));
    #[cfg(not(feature = "npc"))]
    let input = None;
    let inputs: Vec<_> = system_files(&system).into_iter().chain(input).collect();
    output::check_not_input("--out", &args.out, &inputs)?;
    let options = BundleOptions {
        outputs: args.outputs,
        system_connectors: args.system_connectors,
    };
    #[cfg(feature = "npc")]
    let (system, notes) = {
        let carried = harness::variants::carry(&system, args.timing, args.input.as_deref())?;
        let notes = carried.notes.clone();
        let exposed = bundle::bundle(&carried.system, &args.out, &options)?;
        (exposed, notes)
    };
    #[cfg(not(feature = "npc"))]
    let (system, notes): (_, Vec<String>) = (bundle::bundle(&system, &args.out, &options)?, vec![]);
    for note in notes {
        say(format_args!("{note}"))?;
    }
    say(format_args!(
        "wrote {} (system inputs: {}; system outputs: {})",
        args.out.display(),
        listed(&system.inputs),
        listed(&system.outputs)
    ))?;
    Ok(())
}
