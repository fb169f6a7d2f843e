//! `harness pack`: writes the four .fmu archives from the cdylib and the
//! documents generated from each model's variable table.

use crate::fmu::PLATFORM;
use fmi_export::Documents;
use fmu_npc::models::MODELS;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// The cdylib cargo builds with the harness: next to the executable, or in
/// its `deps` folder when cargo built it as a dependency; the newer wins.
pub fn default_binary() -> Result<PathBuf, String> {
    let exe = std::env::current_exe()
        .map_err(|e| format!("cannot locate the harness executable: {e}"))?;
    let dir = exe
        .parent()
        .ok_or_else(|| format!("{} has no parent folder", exe.display()))?;
    let candidates = [
        dir.join("libfmu_npc.so"),
        dir.join("deps").join("libfmu_npc.so"),
    ];
    candidates
        .iter()
        .filter_map(|p| Some((fs::metadata(p).ok()?.modified().ok()?, p)))
        .max()
        .map(|(_, p)| p.clone())
        .ok_or_else(|| {
            format!(
                "no libfmu_npc.so next to {} or in its deps folder; build it with \
                 `cargo build --release -p fmu-npc` or pass --binary",
                exe.display()
            )
        })
}

fn options() -> SimpleFileOptions {
    // A fixed timestamp makes the archives reproducible.
    SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
}

fn write_fmu(path: &Path, model: &Documents, binary: &[u8]) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("writing {}: {e}", path.display());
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
pub fn pack(out: &Path, binary: &Path) -> Result<Vec<PathBuf>, String> {
    let library = fs::read(binary).map_err(|e| {
        format!(
            "cannot read the FMU binary {}: {e} (build it with `cargo build --release -p fmu-npc`)",
            binary.display()
        )
    })?;
    fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut written = Vec::new();
    for model in MODELS.iter().map(|m| (m.documents)()) {
        let path = out.join(format!("{}.fmu", model.identifier));
        write_fmu(&path, &model, &library)?;
        written.push(path);
    }
    Ok(written)
}

/// Writes `DIR/<modelIdentifier>.xml` for every model.
pub fn write_model_descriptions(out: &Path) -> Result<Vec<PathBuf>, String> {
    fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut written = Vec::new();
    for model in MODELS.iter().map(|m| (m.documents)()) {
        let path = out.join(format!("{}.xml", model.identifier));
        fs::write(&path, &model.model_description)
            .map_err(|e| format!("writing {}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}
