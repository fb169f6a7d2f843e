//! Unpacking a .fmu (a ZIP archive) into a temporary directory.

use super::ImportError;
use std::fs::{self, File};
use std::io;
use std::path::{Component, Path, PathBuf};
use tempfile::TempDir;
use zip::ZipArchive;

/// The archive entry every FMU has at its root.
pub const MODEL_DESCRIPTION: &str = "modelDescription.xml";

/// Where entry `name` goes below the unpack directory, or `None` when it
/// would leave it: an absolute path, a drive prefix or a `..` component.
/// Backslashes count as separators, as some Windows tools write them.
fn enclosed_path(name: &str) -> Option<PathBuf> {
    let name = name.replace('\\', "/");
    let mut path = PathBuf::new();
    for component in Path::new(&name).components() {
        match component {
            Component::Normal(part) if !part.to_string_lossy().contains(':') => path.push(part),
            Component::CurDir => {}
            _ => return None,
        }
    }
    Some(path)
}

/// Unpacks the archive at `fmu` into a new temporary directory, removed when
/// the returned [`TempDir`] is dropped. Every entry is checked before anything
/// is written: an archive with an entry that would leave the directory, a
/// symbolic link, or no `modelDescription.xml` at its root is refused whole.
pub fn unpack(fmu: &Path) -> Result<TempDir, ImportError> {
    let archive_error = |what: String| ImportError::Archive {
        fmu: fmu.to_path_buf(),
        problem: what,
    };
    let file = File::open(fmu).map_err(|e| archive_error(format!("cannot open it: {e}")))?;
    let mut zip =
        ZipArchive::new(file).map_err(|e| archive_error(format!("not a ZIP archive: {e}")))?;

    let mut entries = Vec::with_capacity(zip.len());
    let mut has_description = false;
    for index in 0..zip.len() {
        let entry = zip
            .by_index(index)
            .map_err(|e| archive_error(format!("entry {index}: {e}")))?;
        let name = entry
            .name()
            .map_err(|e| archive_error(format!("entry {index} has an unreadable name: {e}")))?
            .into_owned();
        let unsafe_entry = |rule: &str| ImportError::UnsafeEntry {
            fmu: fmu.to_path_buf(),
            entry: name.clone(),
            rule: rule.to_string(),
        };
        let Some(path) = enclosed_path(&name) else {
            return Err(unsafe_entry(
                "its path leaves the FMU's directory (absolute, a drive or '..')",
            ));
        };
        if entry.is_symlink() {
            return Err(unsafe_entry(
                "it is a symbolic link, which could point outside the FMU's directory",
            ));
        }
        has_description |= path == Path::new(MODEL_DESCRIPTION);
        entries.push((index, path, entry.is_dir()));
    }
    if !has_description {
        return Err(ImportError::MissingModelDescription {
            fmu: fmu.to_path_buf(),
        });
    }

    let stem = fmu
        .file_stem()
        .map_or_else(|| "fmu".into(), |s| s.to_string_lossy());
    let dir = tempfile::Builder::new()
        .prefix(&format!("harness-{stem}-"))
        .tempdir()
        .map_err(|e| archive_error(format!("cannot create a temporary directory: {e}")))?;
    for (index, path, is_dir) in entries {
        let target = dir.path().join(&path);
        let written = (|| -> io::Result<()> {
            if is_dir {
                return fs::create_dir_all(&target);
            }
            if let Some(parent) = target.parent() {
                fs::create_dir_all(parent)?;
            }
            let mut entry = zip.by_index(index).map_err(io::Error::other)?;
            io::copy(&mut entry, &mut File::create(&target)?)?;
            Ok(())
        })();
        written.map_err(|e| {
            archive_error(format!(
                "cannot unpack '{}' into {}: {e}",
                path.display(),
                dir.path().display()
            ))
        })?;
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enclosed_paths_stay_below_the_directory() {
        assert_eq!(
            enclosed_path("binaries/linux64/M.so"),
            Some(PathBuf::from("binaries/linux64/M.so"))
        );
        assert_eq!(
            enclosed_path("./resources\\data.txt"),
            Some(PathBuf::from("resources/data.txt"))
        );
        for escaping in [
            "../evil.so",
            "resources/../../evil",
            "/etc/passwd",
            "..\\evil",
            "C:/Windows/evil.dll",
        ] {
            assert_eq!(enclosed_path(escaping), None, "{escaping}");
        }
    }
}
