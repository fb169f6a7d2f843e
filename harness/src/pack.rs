//! `harness pack`: writes the .fmu archives of every model from the cdylib
//! built for each shipped platform and the documents generated from each
//! model's variable table.

use crate::fmu::Platform;
use fmi_export::model::Standard;
use fmi_export::variant::VARIANT_FILE;
use fmi_export::{Documents, ModelEntry, Timing, Variant};
use fmu_npc::models::MODELS;
use std::fmt;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// A platform the FMUs ship a binary for, and where cargo puts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Target {
    pub platform: Platform,
    /// The Rust target the cdylib is cross-built for.
    pub triple: &'static str,
    /// The cdylib's file name as cargo writes it.
    pub library: &'static str,
}

/// The platforms every FMU ships, in the order they are packed. How each is
/// built (glibc 2.17 for linux64, MinGW-w64 for win64) is
/// `scripts/fmu-binaries.sh`; README.md says why darwin64 is not shipped.
pub const SHIPPED: [Target; 2] = [
    Target {
        platform: Platform::Linux64,
        triple: "x86_64-unknown-linux-gnu",
        library: "libfmu_npc.so",
    },
    Target {
        platform: Platform::Win64,
        triple: "x86_64-pc-windows-gnu",
        library: "fmu_npc.dll",
    },
];

/// The shipped target of `platform`.
pub fn shipped(platform: Platform) -> Option<&'static Target> {
    SHIPPED.iter().find(|t| t.platform == platform)
}

/// The shipped platform named by `folder` (`linux64`, `win64`).
pub fn shipped_platform(folder: &str) -> Result<Platform, PackError> {
    Platform::from_folder(folder)
        .filter(|p| shipped(*p).is_some())
        .ok_or_else(|| PackError::Platform {
            name: folder.to_string(),
        })
}

/// One platform's FMU binary.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlatformBinary {
    pub platform: Platform,
    pub path: PathBuf,
}

/// Why the FMUs could not be packed.
#[derive(Debug)]
pub enum PackError {
    /// No FMU binary was found where cargo puts it.
    NoBinary { searched: PathBuf },
    /// The cross-built binary of a platform is not where cargo puts it.
    NoPlatformBinary {
        platform: Platform,
        searched: PathBuf,
    },
    /// A platform name that is not shipped.
    Platform { name: String },
    /// The binary could not be read.
    ReadBinary { binary: PathBuf, source: io::Error },
    /// The file given for a platform is a binary of another platform, or none.
    WrongFormat {
        platform: Platform,
        binary: PathBuf,
        found: String,
    },
    /// Nothing to pack, or two binaries for one platform.
    Binaries(String),
    /// A variant that does not fit its model.
    Variant(String),
    /// A file or folder could not be written.
    Write { path: PathBuf, problem: String },
}

impl fmt::Display for PackError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PackError::NoBinary { searched } => write!(
                f,
                "no libfmu_npc.so next to {} or in its deps folder; build it with \
                 `cargo build --release -p fmu-npc`",
                searched.display()
            ),
            PackError::NoPlatformBinary { platform, searched } => write!(
                f,
                "no {platform} FMU binary: {} does not exist; build the binaries with \
                 `bash scripts/fmu-binaries.sh`, give one with --binary {platform}=PATH, or \
                 leave {platform} out with --platform",
                searched.display()
            ),
            PackError::Platform { name } => {
                let shipped: Vec<&str> = SHIPPED.iter().map(|t| t.platform.folder()).collect();
                write!(
                    f,
                    "platform '{name}': the FMUs ship {} only (README.md, \"Platforms\", says \
                     why not darwin64)",
                    shipped.join(" and ")
                )
            }
            PackError::ReadBinary { binary, source } => write!(
                f,
                "cannot read the FMU binary {}: {source}",
                binary.display()
            ),
            PackError::WrongFormat {
                platform,
                binary,
                found,
            } => write!(
                f,
                "{} is {found}, not a {platform} binary ({})",
                binary.display(),
                format_rule(*platform)
            ),
            PackError::Binaries(problem) | PackError::Variant(problem) => f.write_str(problem),
            PackError::Write { path, problem } => {
                write!(f, "writing {}: {problem}", path.display())
            }
        }
    }
}

impl std::error::Error for PackError {}

fn write_error(path: &Path) -> impl Fn(&dyn fmt::Display) -> PackError + '_ {
    move |e| PackError::Write {
        path: path.to_path_buf(),
        problem: e.to_string(),
    }
}

/// The cdylib cargo builds with the harness for the machine it runs on
/// (linked against this machine's C library, so not portable: the tests
/// pack it): next to the executable, or in its `deps` folder when cargo
/// built it as a dependency; the newer wins.
pub fn host_binary() -> Result<PlatformBinary, PackError> {
    let exe = std::env::current_exe().unwrap_or_default();
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates = [
        dir.join("libfmu_npc.so"),
        dir.join("deps").join("libfmu_npc.so"),
    ];
    candidates
        .iter()
        .filter_map(|p| Some((fs::metadata(p).ok()?.modified().ok()?, p)))
        .max()
        .map(|(_, p)| PlatformBinary {
            platform: Platform::Linux64,
            path: p.clone(),
        })
        .ok_or(PackError::NoBinary { searched: exe })
}

/// The cdylib cross-built for `target`: `<dir>/../<triple>/release/<library>`
/// where `<dir>` is the folder of this executable (cargo's `target/release`),
/// so `target/<triple>/release/<library>`.
pub fn cross_built(target: &Target) -> Result<PathBuf, PackError> {
    let exe = std::env::current_exe().unwrap_or_default();
    let target_dir = exe
        .parent()
        .and_then(Path::parent)
        .unwrap_or(Path::new("."));
    let path = target_dir
        .join(target.triple)
        .join("release")
        .join(target.library);
    if path.is_file() {
        Ok(path)
    } else {
        Err(PackError::NoPlatformBinary {
            platform: target.platform,
            searched: path,
        })
    }
}

/// What the first bytes of a binary say it is: `Some(platform)` for a
/// 64-bit x86 shared library of an FMI platform (ELF, PE32+, Mach-O),
/// else `None`.
fn binary_format(bytes: &[u8]) -> Option<Platform> {
    let u16_le = |at: usize| Some(u16::from_le_bytes(bytes.get(at..at + 2)?.try_into().ok()?));
    let u32_le = |at: usize| Some(u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?));
    const ELF_X86_64: u16 = 62;
    const PE_AMD64: u16 = 0x8664;
    const MACHO_64: u32 = 0xfeed_facf;
    const MACHO_X86_64: u32 = 0x0100_0007;
    if bytes.starts_with(b"\x7fELF") {
        // ELFCLASS64, little-endian, e_machine x86-64.
        return (bytes.get(4..6) == Some(&[2, 1]) && u16_le(18)? == ELF_X86_64)
            .then_some(Platform::Linux64);
    }
    if bytes.starts_with(b"MZ") {
        let pe = usize::try_from(u32_le(0x3c)?).ok()?;
        return (bytes.get(pe..pe + 4) == Some(b"PE\0\0") && u16_le(pe + 4)? == PE_AMD64)
            .then_some(Platform::Win64);
    }
    (u32_le(0)? == MACHO_64 && u32_le(4)? == MACHO_X86_64).then_some(Platform::Darwin64)
}

/// What a binary of `platform` must be, for messages.
fn format_rule(platform: Platform) -> &'static str {
    match platform {
        Platform::Linux64 => "an x86-64 ELF shared library",
        Platform::Win64 => "an x86-64 PE32+ DLL",
        Platform::Darwin64 => "an x86-64 Mach-O library",
    }
}

/// The documents of `variant` of `model`.
pub fn documents(model: &ModelEntry, variant: &Variant) -> Result<Documents, PackError> {
    (model.documents)(variant).map_err(|e| PackError::Variant(format!("{}: {e}", model.identifier)))
}

/// The entries of an FMU of `standard` that the variant gives (besides the
/// binaries): name, bytes and Unix permissions.
pub fn generated_entries(
    documents: &Documents,
    variant: &Variant,
    standard: Standard,
) -> Result<Vec<(String, Vec<u8>, u32)>, PackError> {
    let description = match standard {
        Standard::Fmi2 => &documents.model_description,
        Standard::Fmi3 => &documents.fmi3_model_description,
    };
    let mut entries = vec![
        (
            "modelDescription.xml".to_string(),
            description.clone().into_bytes(),
            0o644,
        ),
        (
            "documentation/index.html".to_string(),
            documents.html.clone().into_bytes(),
            0o644,
        ),
    ];
    if !variant.is_default() {
        let text = variant
            .to_file(documents.identifier)
            .map_err(|e| PackError::Variant(format!("{}: {e}", documents.identifier)))?;
        entries.push((
            format!("resources/{VARIANT_FILE}"),
            text.into_bytes(),
            0o644,
        ));
    }
    Ok(entries)
}

/// The zip options of an FMU entry with Unix permissions `mode`.
pub fn entry_options(mode: u32) -> SimpleFileOptions {
    // A fixed timestamp makes the archives reproducible.
    SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(mode)
}

fn write_fmu(
    path: &Path,
    model: &Documents,
    variant: &Variant,
    libraries: &[(Platform, Vec<u8>)],
    standard: Standard,
) -> Result<(), PackError> {
    let fail = write_error(path);
    let file = File::create(path).map_err(|e| fail(&e))?;
    let mut zip = ZipWriter::new(file);
    let generated = generated_entries(model, variant, standard)?;
    let (description, rest) = generated.split_first().expect("a model description");
    let entry = |platform: &Platform| match standard {
        Standard::Fmi2 => platform.binary_entry(model.identifier),
        Standard::Fmi3 => platform.fmi3_binary_entry(model.identifier),
    };
    let binaries = libraries
        .iter()
        .map(|(platform, library)| (entry(platform), library, 0o755));
    let entries = std::iter::once((description.0.clone(), &description.1, description.2))
        .chain(binaries)
        .chain(
            rest.iter()
                .map(|(name, bytes, mode)| (name.clone(), bytes, *mode)),
        );
    for (name, bytes, mode) in entries {
        zip.start_file(name.as_str(), entry_options(mode))
            .map_err(|e| fail(&e))?;
        zip.write_all(bytes).map_err(|e| fail(&e))?;
    }
    zip.finish().map_err(|e| fail(&e))?;
    Ok(())
}

/// Writes `DIR/<modelIdentifier>.fmu` for every model in `timing`, as FMUs
/// of `standard` (FMI 2.0 or 3.0: one binary serves both), holding the
/// binary of each of `binaries` (at least one, one per platform); returns
/// the paths.
pub fn pack(
    out: &Path,
    binaries: &[PlatformBinary],
    timing: Timing,
    standard: Standard,
) -> Result<Vec<PathBuf>, PackError> {
    if binaries.is_empty() {
        return Err(PackError::Binaries(
            "no platform to pack: give at least one".into(),
        ));
    }
    let mut libraries = Vec::new();
    for (i, binary) in binaries.iter().enumerate() {
        if binaries[..i].iter().any(|b| b.platform == binary.platform) {
            return Err(PackError::Binaries(format!(
                "two binaries for {}: an FMU holds one per platform",
                binary.platform
            )));
        }
        let library = fs::read(&binary.path).map_err(|source| PackError::ReadBinary {
            binary: binary.path.clone(),
            source,
        })?;
        let format = binary_format(&library);
        if format != Some(binary.platform) {
            return Err(PackError::WrongFormat {
                platform: binary.platform,
                binary: binary.path.clone(),
                found: format.map_or("no x86-64 shared library".into(), |p| {
                    format!("a {p} binary ({})", format_rule(p))
                }),
            });
        }
        libraries.push((binary.platform, library));
    }
    fs::create_dir_all(out).map_err(|e| write_error(out)(&e))?;
    let mut written = Vec::new();
    for model in MODELS {
        let variant = Variant::any_step(timing, &(model.table)());
        let documents = documents(model, &variant)?;
        let path = out.join(format!("{}.fmu", model.identifier));
        write_fmu(&path, &documents, &variant, &libraries, standard)?;
        written.push(path);
    }
    Ok(written)
}

/// The folder under the model descriptions' folder that holds those of
/// `timing` (the same-sample ones are at its root).
pub fn timing_folder(timing: Timing) -> &'static str {
    match timing {
        Timing::SameSample => "",
        Timing::Decoupled => "decoupled",
    }
}

/// Writes `DIR/<modelIdentifier>.xml` for every model, and those of the
/// decoupled timing under `DIR/decoupled/`.
pub fn write_model_descriptions(out: &Path) -> Result<Vec<PathBuf>, PackError> {
    let mut written = Vec::new();
    for timing in Timing::ALL {
        let folder = out.join(timing_folder(timing));
        fs::create_dir_all(&folder).map_err(|e| write_error(&folder)(&e))?;
        for model in MODELS {
            let documents = documents(model, &Variant::any_step(timing, &(model.table)()))?;
            let path = folder.join(format!("{}.xml", model.identifier));
            fs::write(&path, &documents.model_description).map_err(|e| write_error(&path)(&e))?;
            written.push(path);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_formats_are_told_by_their_headers() {
        let mut elf = b"\x7fELF\x02\x01\x01".to_vec();
        elf.resize(20, 0);
        elf[18] = 62;
        assert_eq!(binary_format(&elf), Some(Platform::Linux64));
        elf[18] = 183; // aarch64
        assert_eq!(binary_format(&elf), None);
        elf[4] = 1; // 32-bit
        elf[18] = 62;
        assert_eq!(binary_format(&elf), None);

        let mut pe = b"MZ".to_vec();
        pe.resize(0x80, 0);
        pe[0x3c] = 0x40;
        pe[0x40..0x44].copy_from_slice(b"PE\0\0");
        pe[0x44..0x46].copy_from_slice(&0x8664u16.to_le_bytes());
        assert_eq!(binary_format(&pe), Some(Platform::Win64));
        pe[0x44..0x46].copy_from_slice(&0x014cu16.to_le_bytes()); // i386
        assert_eq!(binary_format(&pe), None);
        pe[0x3c] = 0xff; // header beyond the file
        assert_eq!(binary_format(&pe), None);

        let mut macho = 0xfeed_facfu32.to_le_bytes().to_vec();
        macho.extend(0x0100_0007u32.to_le_bytes());
        assert_eq!(binary_format(&macho), Some(Platform::Darwin64));
        assert_eq!(binary_format(b"not a library"), None);
        assert_eq!(binary_format(b""), None);
    }

    #[test]
    fn only_shipped_platforms_are_named() {
        assert_eq!(shipped_platform("win64").unwrap(), Platform::Win64);
        assert_eq!(shipped_platform("linux64").unwrap(), Platform::Linux64);
        for name in ["darwin64", "linux32", "x86_64-linux"] {
            let e = shipped_platform(name).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains("linux64 and win64"), "{e}");
        }
    }
}
