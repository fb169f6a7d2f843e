//! `harness pack`: the .fmu file of every model of this project.

use super::{CliError, say};
use clap::Args;
use fmi_export::Timing;
use fmi_export::model::Standard;
use harness::pack;
use std::path::PathBuf;

#[derive(Args)]
pub struct PackArgs {
    /// Folder for the .fmu files.
    #[arg(long, default_value = "out/fmus")]
    out: PathBuf,
    /// The platforms to pack, comma separated (default: linux64,win64).
    #[arg(long, value_delimiter = ',')]
    platform: Option<Vec<String>>,
    /// The binary of a platform, `PLATFORM=PATH` (repeatable; default: the
    /// cdylib cross-built for it under target/<rust target>/release/).
    #[arg(long, value_name = "PLATFORM=PATH")]
    binary: Vec<String>,
    /// The timing of the FMUs: `same-sample` (outputs follow the inputs of
    /// their communication point: for masters that honour ModelStructure) or
    /// `decoupled` (no output depends on an input of its communication
    /// point: any master, Jacobi ones too; docs/semantics.md, "Timing").
    #[arg(long, default_value = "same-sample", value_parser = parse_timing)]
    timing: Timing,
    /// The FMI version of the FMUs: 2 (FMI 2.0, binaries/linux64 and win64)
    /// or 3 (FMI 3.0, binaries/x86_64-linux and x86_64-windows); the same
    /// binaries serve both.
    #[arg(long, default_value = "2", value_parser = parse_version)]
    fmi: Standard,
}

/// A `--fmi` argument.
fn parse_version(text: &str) -> Result<Standard, String> {
    match text {
        "2" => Ok(Standard::Fmi2),
        "3" => Ok(Standard::Fmi3),
        _ => Err(format!("'{text}': expected 2 (FMI 2.0) or 3 (FMI 3.0)")),
    }
}

/// A `--timing` argument.
pub fn parse_timing(text: &str) -> Result<Timing, String> {
    Timing::from_name(text).ok_or_else(|| {
        format!(
            "'{text}': expected {} or {}",
            Timing::SameSample,
            Timing::Decoupled
        )
    })
}

/// `harness pack`.
pub fn run(args: PackArgs) -> Result<(), CliError> {
    let binaries = pack_binaries(args.platform, &args.binary)?;
    for path in pack::pack(&args.out, &binaries, args.timing, args.fmi)? {
        say(format_args!("wrote {}", path.display()))?;
    }
    Ok(())
}

/// The binaries `harness pack` packs: one per platform of `--platform`
/// (default: every shipped one), from `--binary PLATFORM=PATH` or where
/// cargo cross-builds it.
fn pack_binaries(
    platforms: Option<Vec<String>>,
    binaries: &[String],
) -> Result<Vec<pack::PlatformBinary>, CliError> {
    let platforms = match platforms {
        Some(names) => names
            .iter()
            .map(|n| pack::shipped_platform(n.trim()))
            .collect::<Result<Vec<_>, _>>()?,
        None => pack::SHIPPED.iter().map(|t| t.platform).collect(),
    };
    let mut given = Vec::new();
    for item in binaries {
        let (name, path) = item.split_once('=').ok_or_else(|| {
            CliError::Usage(format!(
                "--binary '{item}': expected PLATFORM=PATH, e.g. linux64=libfmu_npc.so"
            ))
        })?;
        let platform = pack::shipped_platform(name.trim())?;
        if !platforms.contains(&platform) {
            return Err(CliError::Usage(format!(
                "--binary '{item}': {platform} is not among the platforms packed (--platform)"
            )));
        }
        given.push((platform, PathBuf::from(path)));
    }
    platforms
        .into_iter()
        .map(|platform| {
            let path = match given.iter().rev().find(|(p, _)| *p == platform) {
                Some((_, path)) => path.clone(),
                None => pack::cross_built(pack::shipped(platform).expect("a shipped platform"))?,
            };
            Ok(pack::PlatformBinary { platform, path })
        })
        .collect()
}
