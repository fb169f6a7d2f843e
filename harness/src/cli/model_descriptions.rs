//! `harness model-descriptions`: the committed model descriptions, from the
//! variable tables.

use super::{CliError, say};
use clap::Args;
use harness::pack;
use std::path::PathBuf;

#[derive(Args)]
pub struct ModelDescriptionsArgs {
    #[arg(long, default_value = "modelDescription")]
    out: PathBuf,
}

/// `harness model-descriptions`.
pub fn run(args: ModelDescriptionsArgs) -> Result<(), CliError> {
    for path in pack::write_model_descriptions(&args.out)? {
        say(format_args!("wrote {}", path.display()))?;
    }
    Ok(())
}
