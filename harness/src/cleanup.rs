//! Temporary files and folders the harness must not leave behind.
//!
//! Dropping a `TempDir` removes it on every exit path that runs destructors
//! (a return, an error, a panic), but not when a signal ends the process.
//! So each temporary path is registered while it lives, and
//! [`remove_on_signal`] installs a handler that, when SIGINT, SIGTERM or
//! SIGHUP arrives, removes every registered path and then ends the process
//! as the signal would have.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock, PoisonError};

struct Registry {
    next: u64,
    paths: BTreeMap<u64, PathBuf>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    next: 0,
    paths: BTreeMap::new(),
});

fn registry() -> MutexGuard<'static, Registry> {
    // The registry stays consistent whatever panicked while holding it.
    REGISTRY.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Keeps a path registered for removal on a signal until it is dropped.
#[derive(Debug)]
#[must_use = "the path is deregistered when this is dropped"]
pub struct Registration(u64);

/// Registers `path` (a file or a folder) for removal on a signal.
pub fn register(path: &Path) -> Registration {
    let mut registry = registry();
    let id = registry.next;
    registry.next += 1;
    registry.paths.insert(id, path.to_path_buf());
    Registration(id)
}

impl Drop for Registration {
    fn drop(&mut self) {
        registry().paths.remove(&self.0);
    }
}

/// Runs `create`, which makes a file or folder inside a registered folder,
/// so that it cannot interleave with the removal on a signal: the handler
/// holds the registry from the removal until the process ends, so nothing
/// is created behind it.
pub fn creating<T>(create: impl FnOnce() -> T) -> T {
    let _held = registry();
    create()
}

/// The paths registered now.
pub fn registered() -> Vec<PathBuf> {
    registry().paths.values().cloned().collect()
}

#[cfg(unix)]
fn remove(path: &Path) {
    let _ = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
}

/// Installs, once per process, the handler that removes every registered
/// path when SIGINT, SIGTERM or SIGHUP arrives and then ends the process by
/// the same signal. Meant for programs (the command line), not libraries. On
/// platforms without these signals it does nothing.
pub fn remove_on_signal() -> Result<(), String> {
    static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();
    INSTALLED.get_or_init(install).clone()
}

#[cfg(unix)]
fn install() -> Result<(), String> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
        .map_err(|e| format!("cannot install the signal handler: {e}"))?;
    std::thread::Builder::new()
        .name("remove-on-signal".into())
        .spawn(move || {
            let Some(signal) = signals.forever().next() else {
                return;
            };
            let registry = registry();
            for path in registry.paths.values() {
                remove(path);
            }
            // Still holding the registry, so that nothing new is created.
            let _ = signal_hook::low_level::emulate_default_handler(signal);
            std::process::exit(128 + signal);
        })
        .map(drop)
        .map_err(|e| format!("cannot start the signal handler's thread: {e}"))
}

#[cfg(not(unix))]
fn install() -> Result<(), String> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_registered_while_their_registration_lives() {
        let dir = tempfile::tempdir().unwrap();
        let registration = register(dir.path());
        assert!(registered().contains(&dir.path().to_path_buf()));
        drop(registration);
        assert!(!registered().contains(&dir.path().to_path_buf()));
    }

    #[test]
    fn removal_takes_files_and_folders() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("unpacked");
        std::fs::create_dir_all(folder.join("binaries")).unwrap();
        std::fs::write(folder.join("binaries/x.so"), b"x").unwrap();
        let file = dir.path().join("out.csv.part");
        std::fs::write(&file, b"x").unwrap();
        remove(&folder);
        remove(&file);
        assert!(!folder.exists() && !file.exists());
    }
}
