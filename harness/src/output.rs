//! Output files written so that a reader sees the old file or the complete
//! new one, never a part, and that no other file is touched.
//!
//! An [`OutputFile`] is a new file created exclusively (`O_EXCL`) under an
//! unpredictable name in the destination's folder, so that nothing planted
//! at a predictable name (a symbolic link in a shared folder) is followed
//! and two runs writing one destination never share a file; it is renamed
//! to the destination when complete. Creating it first checks that the
//! destination can be written, before any work is done for it.

use crate::cleanup;
use std::fmt;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// An output that cannot be written, or may not be.
#[derive(Debug)]
pub struct OutputError {
    pub path: PathBuf,
    pub problem: String,
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.problem)
    }
}

impl std::error::Error for OutputError {}

fn error(path: &Path, problem: impl fmt::Display) -> OutputError {
    OutputError {
        path: path.to_path_buf(),
        problem: problem.to_string(),
    }
}

/// A result file being written: its content goes to a temporary file in
/// the destination's folder until [`OutputFile::commit`] puts it in place.
/// Dropped without a commit, it is removed; so is it when a signal ends
/// the process (see [`crate::cleanup`]).
pub struct OutputFile {
    path: PathBuf,
    temporary: NamedTempFile,
    _removed_on_signal: cleanup::Registration,
}

impl OutputFile {
    /// Checks that `path` can be a result file (a file name in an existing
    /// folder, not itself a folder) and creates its temporary file, which
    /// also proves that the folder can be written.
    pub fn create(path: &Path) -> Result<OutputFile, OutputError> {
        let Some(name) = path.file_name() else {
            return Err(error(path, "names no file"));
        };
        if path.is_dir() {
            return Err(error(path, "is a folder; give a file name"));
        }
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !folder.is_dir() {
            return Err(error(
                path,
                format!("its folder {} does not exist", folder.display()),
            ));
        }
        let mut builder = tempfile::Builder::new();
        // `.<random>.<name>`: hidden, and with the destination's extension,
        // which some writers go by.
        let suffix = format!(".{}", name.to_string_lossy());
        builder.prefix(".").suffix(&suffix);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            // What an ordinary File::create gives under the usual umask, not
            // the temporary file's owner-only default.
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let temporary = builder.tempfile_in(folder).map_err(|e| {
            error(
                path,
                format!("cannot create a file in {}: {e}", folder.display()),
            )
        })?;
        let _removed_on_signal = cleanup::register(temporary.path());
        Ok(OutputFile {
            path: path.to_path_buf(),
            temporary,
            _removed_on_signal,
        })
    }

    /// The destination.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file, for writers that take a path.
    pub fn temporary_path(&self) -> &Path {
        self.temporary.path()
    }

    /// The temporary file, to write to.
    pub fn file(&mut self) -> &mut File {
        self.temporary.as_file_mut()
    }

    /// Flushes the content to disk and renames it to the destination,
    /// replacing what was there (a symbolic link is replaced, not followed).
    pub fn commit(self) -> Result<(), OutputError> {
        let destination = self.path.clone();
        self.commit_as(&destination)
    }

    /// As [`Self::commit`], to `path` instead of the destination (a
    /// different name for an incomplete result; in the same folder).
    pub fn commit_as(self, path: &Path) -> Result<(), OutputError> {
        self.temporary
            .as_file()
            .sync_all()
            .map_err(|e| error(path, format!("cannot be written: {e}")))?;
        self.temporary
            .persist(path)
            .map(|_| ())
            .map_err(|e| error(path, format!("cannot be put in place: {}", e.error)))
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.temporary.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.temporary.flush()
    }
}

/// Writes `bytes` to `path` as an [`OutputFile`].
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut file = OutputFile::create(path)?;
    file.write_all(bytes)
        .map_err(|e| error(path, format!("cannot be written: {e}")))?;
    file.commit()
}

/// Refuses `output` (given with `flag`) when it is one of `inputs`
/// (`(what, path)`, e.g. `("the input CSV", ...)`): the run would overwrite
/// what it reads. Paths that do not exist are no input.
pub fn check_not_input(
    flag: &str,
    output: &Path,
    inputs: &[(&str, &Path)],
) -> Result<(), OutputError> {
    for (what, input) in inputs {
        if same_file(output, input) {
            return Err(error(
                output,
                format!(
                    "{flag} names {what} ({}), which the run reads; give another file",
                    input.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Whether `a` and `b` are one existing file, whatever the paths say
/// (links, `..`, relative and absolute).
fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        ma.dev() == mb.dev() && ma.ino() == mb.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (ma, mb);
        matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_committed_file_replaces_the_destination_and_leaves_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        std::fs::write(&path, "old").unwrap();
        let mut out = OutputFile::create(&path).unwrap();
        out.write_all(b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        out.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn an_abandoned_file_is_removed() {
        let dir = tempfile::tempdir().unwrap();
        let out = OutputFile::create(&dir.path().join("x.png")).unwrap();
        let temporary = out.temporary_path().to_path_buf();
        assert!(temporary.exists());
        drop(out);
        assert!(!temporary.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    #[cfg(unix)]
    fn a_symbolic_link_at_the_destination_is_replaced_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "keep").unwrap();
        let path = dir.path().join("out.csv");
        std::os::unix::fs::symlink(&victim, &path).unwrap();
        write_file(&path, b"result").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "result");
        assert!(!std::fs::symlink_metadata(&path).unwrap().is_symlink());
    }

    #[test]
    fn folders_missing_folders_and_inputs_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let err = OutputFile::create(dir.path()).err().unwrap().to_string();
        assert!(err.contains("is a folder"), "{err}");
        let err = OutputFile::create(&dir.path().join("no/such/out.csv"))
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("does not exist"), "{err}");

        let input = dir.path().join("in.csv");
        std::fs::write(&input, "time\n").unwrap();
        let same = dir.path().join(".").join("in.csv");
        let err = check_not_input("--out", &same, &[("the input CSV", &input)])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--out names the input CSV"), "{err}");
        let other = dir.path().join("out.csv");
        assert!(check_not_input("--out", &other, &[("the input CSV", &input)]).is_ok());
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn an_unwritable_folder_is_reported_at_once() {
        // No one, root included, creates files in /proc.
        let err = OutputFile::create(Path::new("/proc/harness-out.csv"))
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("cannot create a file in /proc"), "{err}");
    }
}
