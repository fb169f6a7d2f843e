//! `harness pack`: writes the four .fmu archives from the cdylib and the
//! documents generated from each model's variable table.

use crate::fmu::PLATFORM;
use fmi_export::Documents;
use fmu_npc::models::MODELS;
use std::fmt;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// Why the FMUs could not be packed.
#[derive(Debug)]
pub enum PackError {
    /// No FMU binary was found where cargo puts it.
    NoBinary { searched: PathBuf },
    /// The binary could not be read.
    ReadBinary { binary: PathBuf, source: io::Error },
    /// A file or folder could not be written.
    Write { path: PathBuf, problem: String },
}

impl fmt::Display for PackError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PackError::NoBinary { searched } => write!(
                f,
                "no libfmu_npc.so next to {} or in its deps folder; build it with \
                 `cargo build --release -p fmu-npc` or pass --binary",
                searched.display()
            ),
            PackError::ReadBinary { binary, source } => write!(
                f,
                "cannot read the FMU binary {}: {source} (build it with `cargo build --release \
                 -p fmu-npc`)",
                binary.display()
            ),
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

/// The cdylib cargo builds with the harness: next to the executable, or in
/// its `deps` folder when cargo built it as a dependency; the newer wins.
pub fn default_binary() -> Result<PathBuf, PackError> {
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
        .map(|(_, p)| p.clone())
        .ok_or(PackError::NoBinary { searched: exe })
}

fn options() -> SimpleFileOptions {
    // A fixed timestamp makes the archives reproducible.
    SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
}

fn write_fmu(path: &Path, model: &Documents, binary: &[u8]) -> Result<(), PackError> {
    let fail = write_error(path);
    let file = File::create(path).map_err(|e| fail(&e))?;
    let mut zip = ZipWriter::new(file);
    let entries: [(String, &[u8], u32); 3] = [
        (
            "modelDescription.xml".into(),
            model.model_description.as_bytes(),
            0o644,
        ),
        (
            format!("binaries/{PLATFORM}/{}.so", model.identifier),
            binary,
            0o755,
        ),
        (
            "documentation/index.html".into(),
            model.html.as_bytes(),
            0o644,
        ),
    ];
    for (name, bytes, mode) in entries {
        zip.start_file(name.as_str(), options().unix_permissions(mode))
            .map_err(|e| fail(&e))?;
        zip.write_all(bytes).map_err(|e| fail(&e))?;
    }
    zip.finish().map_err(|e| fail(&e))?;
    Ok(())
}

/// Writes `DIR/<modelIdentifier>.fmu` for every model; returns the paths.
pub fn pack(out: &Path, binary: &Path) -> Result<Vec<PathBuf>, PackError> {
    let library = fs::read(binary).map_err(|source| PackError::ReadBinary {
        binary: binary.to_path_buf(),
        source,
    })?;
    fs::create_dir_all(out).map_err(|e| write_error(out)(&e))?;
    let mut written = Vec::new();
    for model in MODELS.iter().map(|m| (m.documents)()) {
        let path = out.join(format!("{}.fmu", model.identifier));
        write_fmu(&path, &model, &library)?;
        written.push(path);
    }
    Ok(written)
}

/// Writes `DIR/<modelIdentifier>.xml` for every model.
pub fn write_model_descriptions(out: &Path) -> Result<Vec<PathBuf>, PackError> {
    fs::create_dir_all(out).map_err(|e| write_error(out)(&e))?;
    let mut written = Vec::new();
    for model in MODELS.iter().map(|m| (m.documents)()) {
        let path = out.join(format!("{}.xml", model.identifier));
        fs::write(&path, &model.model_description).map_err(|e| write_error(&path)(&e))?;
        written.push(path);
    }
    Ok(written)
}
