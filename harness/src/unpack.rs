//! Unpacking ZIP archives from anyone (.fmu files, .ssp archives) into
//! temporary folders, checked and bounded.
//!
//! Every entry is checked before anything is written: the archive is
//! refused whole if an entry's path would leave the folder (absolute, a
//! drive, `..`), is a symbolic link, or names the same file as another
//! entry once `.` segments, backslashes and letter case are set aside
//! (`./modelDescription.xml` beside `modelDescription.xml`: two tools would
//! read two different files), if a file is also used as a folder, if two
//! entries share their compressed data or the local headers disagree with
//! the central directory, or if it lacks the entry its kind requires.
//!
//! The unpacked bytes are bounded by [`Limits`]: no entry may unpack to more
//! than `entry` bytes, and the unpacked folders of the process may hold at
//! most `total` bytes at once. The sizes the archive declares are checked
//! against both before anything is written, and each entry is counted while
//! it is copied and refused as soon as it exceeds its declared size, so a
//! size that lies is caught within one entry's bytes.

use crate::cleanup::{self, Registration};
use crate::text::excerpt;
use std::collections::HashMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use tempfile::TempDir;
use zip::ZipArchive;

/// The most entries an archive may have: far beyond any FMU, and a bound
/// on the files and folders one archive can make.
pub const MAX_ENTRIES: usize = 100_000;

/// The bounds on unpacked bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The most bytes all unpacked folders of the process hold at once.
    pub total: u64,
    /// The most bytes one entry unpacks to.
    pub entry: u64,
}

/// The default [`Limits::total`], 8 GiB, and [`Limits::entry`], 2 GiB:
/// many times the largest FMUs in use, whose biggest entries (binaries,
/// data tables) are some hundred MB.
const DEFAULT_TOTAL: u64 = 8 << 30;
const DEFAULT_ENTRY: u64 = 2 << 30;

impl Default for Limits {
    fn default() -> Self {
        Limits {
            total: DEFAULT_TOTAL,
            entry: DEFAULT_ENTRY,
        }
    }
}

static LIMIT_TOTAL: AtomicU64 = AtomicU64::new(DEFAULT_TOTAL);
static LIMIT_ENTRY: AtomicU64 = AtomicU64::new(DEFAULT_ENTRY);
/// The declared bytes of the archives unpacked now.
static IN_USE: AtomicU64 = AtomicU64::new(0);

/// Sets the limits of all later unpacking in this process.
pub fn set_limits(limits: Limits) {
    LIMIT_TOTAL.store(limits.total, Ordering::Relaxed);
    LIMIT_ENTRY.store(limits.entry, Ordering::Relaxed);
}

/// The limits in force.
pub fn limits() -> Limits {
    Limits {
        total: LIMIT_TOTAL.load(Ordering::Relaxed),
        entry: LIMIT_ENTRY.load(Ordering::Relaxed),
    }
}

/// Adds `bytes` to `in_use` if the sum stays within `limit`; else the
/// bytes in use.
fn reserve(in_use: &AtomicU64, bytes: u64, limit: u64) -> Result<(), u64> {
    in_use
        .fetch_update(Ordering::AcqRel, Ordering::Acquire, |used| {
            used.checked_add(bytes).filter(|&sum| sum <= limit)
        })
        .map(drop)
}

/// An unpacked archive. Its folder is removed, and its bytes given back to
/// the total, when this is dropped; it is also removed when a signal ends
/// the process (see [`cleanup`]).
#[derive(Debug)]
pub struct Unpacked {
    dir: TempDir,
    _registration: Registration,
    reserved: u64,
}

impl Unpacked {
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        IN_USE.fetch_sub(self.reserved, Ordering::AcqRel);
    }
}

/// Why an archive was not unpacked.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum UnpackError {
    /// It cannot be opened, or read as a ZIP archive, or as a whole it
    /// breaks a rule (too many entries, too large, inconsistent headers).
    Archive(String),
    /// An entry breaks a rule; `entry` is its name as written (shortened).
    Entry { entry: String, rule: String },
    /// The archive has no entry named `required` at its root.
    Missing { required: String },
}

impl std::fmt::Display for UnpackError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            UnpackError::Archive(problem) => f.write_str(problem),
            UnpackError::Entry { entry, rule } => write!(f, "entry '{entry}': {rule}"),
            UnpackError::Missing { required } => write!(
                f,
                "the archive has no {required} at its root, which it must have"
            ),
        }
    }
}

impl std::error::Error for UnpackError {}

/// Where entry `name` goes below the unpack folder, or `None` when it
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

/// The file two entry paths name alike on every platform: the same path up
/// to letter case (Windows and macOS do not tell `A` from `a`).
fn alias_key(path: &Path) -> String {
    path.to_string_lossy().to_lowercase()
}

/// The first entry that lies inside a path another entry makes a file, and
/// that path (compared as [`alias_key`] does). The paths go into a tree of
/// their components, so the check takes time in proportion to the names'
/// length, however deep they are.
fn inside_a_file(planned: &[Planned]) -> Option<(usize, PathBuf)> {
    let mut children: HashMap<(usize, String), usize> = HashMap::new();
    let mut is_file = vec![false];
    for p in planned {
        let mut node = 0;
        for part in p.path.iter() {
            let key = (node, part.to_string_lossy().to_lowercase());
            let next = is_file.len();
            node = *children.entry(key).or_insert(next);
            if node == next {
                is_file.push(false);
            }
        }
        is_file[node] |= !p.is_dir;
    }
    for (i, p) in planned.iter().enumerate() {
        let mut node = 0;
        let mut folder = PathBuf::new();
        let parts: Vec<_> = p.path.iter().collect();
        for part in &parts[..parts.len().saturating_sub(1)] {
            node = children[&(node, part.to_string_lossy().to_lowercase())];
            folder.push(part);
            if is_file[node] {
                return Some((i, folder));
            }
        }
    }
    None
}

/// One entry to unpack.
struct Planned {
    index: usize,
    name: String,
    path: PathBuf,
    is_dir: bool,
    declared: u64,
}

/// Unpacks the archive at `archive` into a new temporary folder named
/// `harness-<stem>-...`, which must then hold the file `required` at its root.
pub fn unpack(archive: &Path, required: &str) -> Result<Unpacked, UnpackError> {
    let whole = |problem: String| UnpackError::Archive(problem);
    let file = File::open(archive).map_err(|e| whole(format!("cannot open it: {e}")))?;
    let mut zip = ZipArchive::new(file).map_err(|e| whole(format!("not a ZIP archive: {e}")))?;
    let limits = limits();
    let planned = plan(&mut zip, required, limits)?;
    let declared: u64 = planned.iter().map(|p| p.declared).sum();
    reserve(&IN_USE, declared, limits.total).map_err(|in_use| {
        let beyond = if in_use == 0 {
            "more than".to_string()
        } else {
            format!("which with the {in_use} bytes of the archives unpacked before exceeds")
        };
        whole(format!(
            "it unpacks to {declared} bytes, {beyond} the limit of {} bytes of unpacked archives \
             (--max-unpacked)",
            limits.total
        ))
    })?;
    let stem: String = archive
        .file_stem()
        .map_or_else(|| "archive".into(), |s| s.to_string_lossy())
        .chars()
        .take(40)
        .collect();
    let created = tempfile::Builder::new()
        .prefix(&format!("harness-{stem}-"))
        .tempdir();
    let dir = match created {
        Ok(dir) => dir,
        Err(e) => {
            IN_USE.fetch_sub(declared, Ordering::AcqRel);
            return Err(whole(format!("cannot create a temporary folder: {e}")));
        }
    };
    let unpacked = Unpacked {
        _registration: cleanup::register(dir.path()),
        dir,
        reserved: declared,
    };
    for entry in &planned {
        write_entry(&mut zip, entry, unpacked.path())?;
    }
    Ok(unpacked)
}

/// Checks every entry and the archive as a whole; what to write, in order.
fn plan(
    zip: &mut ZipArchive<File>,
    required: &str,
    limits: Limits,
) -> Result<Vec<Planned>, UnpackError> {
    let whole = |problem: String| UnpackError::Archive(problem);
    if zip.len() > MAX_ENTRIES {
        return Err(whole(format!(
            "it has {} entries, more than the {MAX_ENTRIES} an archive may have",
            zip.len()
        )));
    }
    if zip.has_duplicate_names() {
        return Err(whole(
            "two entries have the same name; tools would disagree on which one is meant".into(),
        ));
    }
    zip.validate_header_consistency()
        .map_err(|e| whole(format!("its entries are inconsistent: {e}")))?;
    let mut planned = Vec::with_capacity(zip.len());
    let mut first_of: HashMap<String, usize> = HashMap::new();
    for index in 0..zip.len() {
        let entry = zip
            .by_index_raw(index)
            .map_err(|e| whole(format!("entry {index}: {e}")))?;
        let name = entry
            .name()
            .map_err(|e| whole(format!("entry {index} has an unreadable name: {e}")))?
            .into_owned();
        let refuse = |rule: String| UnpackError::Entry {
            entry: excerpt(&name).into_owned(),
            rule,
        };
        let Some(path) = enclosed_path(&name) else {
            return Err(refuse(
                "its path leaves the archive's folder (absolute, a drive or '..')".into(),
            ));
        };
        if entry.is_symlink() {
            return Err(refuse(
                "it is a symbolic link, which could point outside the archive's folder".into(),
            ));
        }
        let is_dir = entry.is_dir();
        if path.as_os_str().is_empty() {
            if is_dir {
                continue;
            }
            return Err(refuse("it is a file without a name".into()));
        }
        let declared = if is_dir { 0 } else { entry.size() };
        if declared > limits.entry {
            return Err(refuse(format!(
                "it unpacks to {declared} bytes, more than the limit of {} bytes per entry \
                 (--max-unpacked-entry)",
                limits.entry
            )));
        }
        if let Some(&first) = first_of.get(&alias_key(&path)) {
            let first: &Planned = &planned[first];
            return Err(refuse(format!(
                "it names the same file as entry '{}' (alike but for '.' segments, \
                 backslashes or letter case); tools would disagree on which one is meant",
                excerpt(&first.name)
            )));
        }
        first_of.insert(alias_key(&path), planned.len());
        planned.push(Planned {
            index,
            name,
            path,
            is_dir,
            declared,
        });
    }
    if let Some((inside, folder)) = inside_a_file(&planned) {
        return Err(UnpackError::Entry {
            entry: excerpt(&planned[inside].name).into_owned(),
            rule: format!(
                "it lies inside '{}', which another entry makes a file",
                excerpt(&folder.to_string_lossy())
            ),
        });
    }
    if !planned
        .iter()
        .any(|p| !p.is_dir && p.path == Path::new(required))
    {
        return Err(UnpackError::Missing {
            required: required.to_string(),
        });
    }
    Ok(planned)
}

/// Writes one planned entry below `root`, counting its bytes.
fn write_entry(zip: &mut ZipArchive<File>, p: &Planned, root: &Path) -> Result<(), UnpackError> {
    let target = root.join(&p.path);
    let failed = |problem: String| UnpackError::Entry {
        entry: excerpt(&p.name).into_owned(),
        rule: problem,
    };
    let cannot = |e: io::Error| failed(format!("cannot unpack it into {}: {e}", root.display()));
    if p.is_dir {
        return cleanup::creating(|| fs::create_dir_all(&target)).map_err(cannot);
    }
    let mut out = cleanup::creating(|| {
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent)?;
        }
        OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&target)
    })
    .map_err(cannot)?;
    let mut entry = zip
        .by_index(p.index)
        .map_err(|e| failed(format!("cannot read it: {e}")))?;
    let written = copy_at_most(&mut entry, &mut out, p.declared).map_err(cannot)?;
    if written > p.declared {
        return Err(failed(format!(
            "it unpacks to more than the {} bytes it declares",
            p.declared
        )));
    }
    Ok(())
}

/// Copies `from` into `to` until it ends or one byte more than `limit` has
/// been copied; the number of bytes copied.
fn copy_at_most(from: &mut impl Read, to: &mut impl Write, limit: u64) -> io::Result<u64> {
    io::copy(&mut from.take(limit.saturating_add(1)), to)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enclosed_paths_stay_below_the_folder() {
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

    #[test]
    fn aliases_are_alike_but_for_dots_backslashes_and_case() {
        let key = |name: &str| alias_key(&enclosed_path(name).unwrap());
        assert_eq!(key("./modelDescription.xml"), key("modelDescription.xml"));
        assert_eq!(key("resources\\A.txt"), key("resources/a.txt"));
        assert_eq!(key("resources//./x"), key("resources/x"));
        assert_ne!(key("resources/x"), key("resources/y"));
    }

    #[test]
    fn copies_stop_one_byte_past_the_limit() {
        let mut endless = io::repeat(0);
        let mut sink = io::sink();
        assert_eq!(copy_at_most(&mut endless, &mut sink, 1000).unwrap(), 1001);
        assert_eq!(copy_at_most(&mut &b"abc"[..], &mut sink, 1000).unwrap(), 3);
    }

    #[test]
    fn reservations_stay_within_the_limit() {
        let in_use = AtomicU64::new(0);
        assert_eq!(reserve(&in_use, 60, 100), Ok(()));
        assert_eq!(reserve(&in_use, 60, 100), Err(60), "60 + 60 exceeds 100");
        assert_eq!(reserve(&in_use, 40, 100), Ok(()));
        assert_eq!(
            reserve(&in_use, u64::MAX, u64::MAX),
            Err(100),
            "no overflow"
        );
    }
}
