//! Output files written so that a reader sees the old file or the complete
//! new one, never a part, and that no other file is touched.
//!
//! What an [`OutputFile`] does depends on what is at the destination:
//!
//! - nothing, or a regular file: a new file created exclusively (`O_EXCL`)
//!   under an unpredictable name in the destination's folder, so that
//!   nothing planted at a predictable name is followed and two runs writing
//!   one destination never share a file, renamed to the destination when
//!   complete;
//! - a character device or a FIFO (`/dev/null`, a pipe): written through,
//!   never replaced; a write that fails (`/dev/full`) is an error;
//! - a symbolic link: refused (it would be replaced, or followed to a file
//!   the run was not given), as are a folder, a block device and a socket.
//!
//! Creating it first checks that the destination can be written, before any
//! work is done for it.

use crate::cleanup;
use std::fmt;
use std::fs::{File, Metadata, OpenOptions};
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
/// the destination's folder until [`OutputFile::commit`] puts it in place
/// (or, for a device or a FIFO, straight to it). Dropped without a commit,
/// the temporary file is removed; so is it when a signal ends the process
/// (see [`crate::cleanup`]).
pub struct OutputFile {
    path: PathBuf,
    target: Target,
}

enum Target {
    /// A new file beside the destination, renamed to it when complete.
    Temporary {
        file: NamedTempFile,
        _removed_on_signal: cleanup::Registration,
    },
    /// The destination itself, a character device or a FIFO.
    Through(File),
}

/// What is at a destination, as [`OutputFile::create`] treats it.
enum Existing {
    /// Nothing, or a regular file: written beside it and renamed.
    Replaceable,
    /// A character device or a FIFO (on Windows, a device), opened as it is
    /// (`metadata`).
    Stream(Metadata),
}

/// What is at `path`, or why no result may be written there.
fn existing(path: &Path) -> Result<Existing, OutputError> {
    let metadata = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Existing::Replaceable),
        Err(e) => return Err(error(path, format!("cannot be examined: {e}"))),
        Ok(m) => m,
    };
    let kind = metadata.file_type();
    if kind.is_file() {
        return Ok(Existing::Replaceable);
    }
    if kind.is_dir() {
        return Err(error(path, "is a folder; give a file name"));
    }
    if kind.is_symlink() {
        let target = std::fs::read_link(path).map_or(String::new(), |t| {
            format!(" to {}", crate::text::excerpt(&t.display().to_string()))
        });
        return Err(error(
            path,
            format!(
                "is a symbolic link{target}: a result would replace it, not the file it names; \
                 give that file's own path, or another name"
            ),
        ));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_char_device() || kind.is_fifo() {
            return Ok(Existing::Stream(metadata));
        }
        let what = if kind.is_block_device() {
            "a block device"
        } else if kind.is_socket() {
            "a socket"
        } else {
            "neither a file nor a folder"
        };
        Err(error(
            path,
            format!("is {what}: a result goes to a file, a character device or a FIFO"),
        ))
    }
    // Windows: a device such as NUL or CON, written through.
    #[cfg(not(unix))]
    Ok(Existing::Stream(metadata))
}

/// Whether `a` and `b` describe one file.
#[cfg(unix)]
fn same_inode(a: &Metadata, b: &Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

impl OutputFile {
    /// Checks that `path` can be a result file (see the module's
    /// documentation) and creates its temporary file, which also proves
    /// that the folder can be written, or opens the device or FIFO.
    pub fn create(path: &Path) -> Result<OutputFile, OutputError> {
        Self::open(path, true)
    }

    /// As [`Self::create`] for a result that must be a regular file, such
    /// as an archive that is read back before it is put in place: a device
    /// or a FIFO is refused.
    pub fn create_regular(path: &Path) -> Result<OutputFile, OutputError> {
        Self::open(path, false)
    }

    fn open(path: &Path, streams: bool) -> Result<OutputFile, OutputError> {
        let Some(name) = path.file_name() else {
            return Err(error(path, "names no file"));
        };
        match existing(path)? {
            Existing::Replaceable => {}
            Existing::Stream(_) if !streams => {
                return Err(error(
                    path,
                    "is a device or a FIFO: this result is a file that is read back before it \
                     is put in place; give a file name",
                ));
            }
            Existing::Stream(before) => return Self::through(path, &before),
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
        let file = builder.tempfile_in(folder).map_err(|e| {
            error(
                path,
                format!("cannot create a file in {}: {e}", folder.display()),
            )
        })?;
        let _removed_on_signal = cleanup::register(file.path());
        Ok(OutputFile {
            path: path.to_path_buf(),
            target: Target::Temporary {
                file,
                _removed_on_signal,
            },
        })
    }

    /// Opens the device or FIFO at `path` for writing (a FIFO waits for its
    /// reader), without creating or truncating anything, and checks that
    /// what was opened is what `before` described, so that nothing swapped
    /// in meanwhile is written.
    fn through(path: &Path, before: &Metadata) -> Result<OutputFile, OutputError> {
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| error(path, format!("cannot be opened for writing: {e}")))?;
        let opened = file
            .metadata()
            .map_err(|e| error(path, format!("cannot be examined: {e}")))?;
        #[cfg(unix)]
        if !same_inode(before, &opened) {
            return Err(error(path, "was replaced while it was opened"));
        }
        #[cfg(not(unix))]
        let _ = (before, opened);
        Ok(OutputFile {
            path: path.to_path_buf(),
            target: Target::Through(file),
        })
    }

    /// The destination.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the content goes until the commit, for writers that take a
    /// path: the temporary file, or the device or FIFO itself.
    pub fn temporary_path(&self) -> &Path {
        match &self.target {
            Target::Temporary { file, .. } => file.path(),
            Target::Through(_) => &self.path,
        }
    }

    /// The file to write to.
    pub fn file(&mut self) -> &mut File {
        match &mut self.target {
            Target::Temporary { file, .. } => file.as_file_mut(),
            Target::Through(file) => file,
        }
    }

    /// Flushes the content to disk and renames it to the destination,
    /// replacing the file there (a symbolic link put there meanwhile is
    /// refused, not replaced); a device or a FIFO has had it already.
    pub fn commit(self) -> Result<(), OutputError> {
        let destination = self.path.clone();
        self.commit_as(&destination).map(|_| ())
    }

    /// As [`Self::commit`], to `path` instead of the destination (a
    /// different name for an incomplete result; in the same folder).
    /// Returns where the content is: `path`, or the device or FIFO it went
    /// to already.
    pub fn commit_as(self, path: &Path) -> Result<PathBuf, OutputError> {
        let file = match self.target {
            Target::Through(mut file) => {
                file.flush()
                    .map_err(|e| error(&self.path, format!("cannot be written: {e}")))?;
                return Ok(self.path);
            }
            Target::Temporary { file, .. } => file,
        };
        file.as_file()
            .sync_all()
            .map_err(|e| error(path, format!("cannot be written: {e}")))?;
        match existing(path)? {
            Existing::Replaceable => {}
            Existing::Stream(_) => {
                return Err(error(path, "is a device or a FIFO now: it is not replaced"));
            }
        }
        file.persist(path)
            .map(|_| path.to_path_buf())
            .map_err(|e| error(path, format!("cannot be put in place: {}", e.error)))
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file().write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file().flush()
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

/// Whether `a` and `b` are one file, whatever the paths say (links, `..`,
/// relative and absolute): one existing file, or the same name in the same
/// folder for one that does not exist yet.
fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) else {
        let named = |p: &Path| {
            let folder = match p.parent() {
                Some(f) if !f.as_os_str().is_empty() => f,
                _ => Path::new("."),
            };
            Some((folder.canonicalize().ok()?, p.file_name()?.to_owned()))
        };
        return named(a).is_some_and(|x| Some(x) == named(b));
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
    fn a_symbolic_link_at_the_destination_is_refused_and_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "keep").unwrap();
        let path = dir.path().join("out.csv");
        std::os::unix::fs::symlink(&victim, &path).unwrap();
        let err = write_file(&path, b"result").unwrap_err().to_string();
        assert!(err.contains("is a symbolic link to"), "{err}");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        assert!(std::fs::symlink_metadata(&path).unwrap().is_symlink());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            2,
            "nothing else"
        );
    }

    /// A character device made in the test's own folder (the machine's
    /// /dev is never touched): `/dev/null`'s (1, 3) or `/dev/full`'s (1, 7).
    #[cfg(target_os = "linux")]
    fn device(dir: &Path, name: &str, minor: u32) -> PathBuf {
        let path = dir.join(name);
        let made = std::process::Command::new("mknod")
            .arg(&path)
            .args(["c", "1", &minor.to_string()])
            .status()
            .unwrap();
        assert!(made.success(), "mknod needs root, as the test command runs");
        path
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn a_device_is_written_through_and_stays_a_device() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let null = device(dir.path(), "null", 3);
        write_file(&null, b"result").unwrap();
        assert!(
            std::fs::symlink_metadata(&null)
                .unwrap()
                .file_type()
                .is_char_device()
        );
        let full = device(dir.path(), "full", 7);
        let err = write_file(&full, b"result").unwrap_err().to_string();
        assert!(
            err.contains("cannot be written") && err.contains("No space left"),
            "{err}"
        );
        assert!(
            std::fs::symlink_metadata(&full)
                .unwrap()
                .file_type()
                .is_char_device()
        );
        let err = OutputFile::create_regular(&null).err().unwrap().to_string();
        assert!(err.contains("is a device or a FIFO"), "{err}");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            2,
            "nothing else"
        );
    }

    #[test]
    #[cfg(unix)]
    fn a_fifo_is_written_through_to_its_reader() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(&fifo).unwrap())
        };
        write_file(&fifo, b"result").unwrap();
        assert_eq!(reader.join().unwrap(), b"result");
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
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
        // Two names of one file that does not exist yet.
        let again = dir.path().join("sub").join("..").join("out.csv");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let err = check_not_input("--plot", &again, &[("the --out file", &other)])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--plot names the --out file"), "{err}");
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
