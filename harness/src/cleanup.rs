//! Temporary files and folders the harness must not leave behind.
//!
//! Dropping a `TempDir` removes it on every exit path that runs destructors
//! (a return, an error, a panic), but not when a signal ends the process.
//! So each temporary path is registered while it lives, and
//! [`remove_on_signal`] installs a handler that, when a signal that would
//! end the process arrives ([`ENDING`]: SIGINT, SIGTERM, SIGHUP, SIGQUIT,
//! SIGABRT from an allocation that failed, SIGXCPU from a CPU limit, SIGALRM,
//! SIGUSR1, ... and the real-time signals), removes every registered path
//! and then ends the process as the signal would have.
//!
//! Not covered: SIGKILL (and a kernel OOM kill, which sends it), which no
//! process can catch; the faults SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGTRAP
//! and SIGSYS, whose handler would return into the faulting code (a crash,
//! inside an FMU's code or not, leaves its folders). SIGPIPE is ignored, as
//! Rust programs ignore it, so that a closed pipe is an error of the write.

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

/// The signals whose default action ends the process and that a handler can
/// catch without returning into a fault.
#[cfg(target_os = "linux")]
pub fn ending() -> Vec<i32> {
    use libc::*;
    let mut signals = vec![
        SIGHUP, SIGINT, SIGQUIT, SIGABRT, SIGUSR1, SIGUSR2, SIGALRM, SIGTERM, SIGSTKFLT, SIGXCPU,
        SIGXFSZ, SIGVTALRM, SIGPROF, SIGIO, SIGPWR,
    ];
    signals.extend(SIGRTMIN()..=SIGRTMAX());
    signals
}

#[cfg(all(unix, not(target_os = "linux")))]
pub fn ending() -> Vec<i32> {
    use signal_hook::consts::*;
    vec![
        SIGHUP, SIGINT, SIGQUIT, SIGABRT, SIGUSR1, SIGUSR2, SIGALRM, SIGTERM,
    ]
}

/// How long an aborting thread is held while the paths are removed.
#[cfg(unix)]
const ABORT_HOLD: std::time::Duration = std::time::Duration::from_secs(5);

/// Installs, once per process, the handler that removes every registered
/// path when one of the [`ending`] signals arrives and then ends the process
/// by the same signal. Meant for programs (the command line), not
/// libraries. On platforms without these signals it does nothing.
pub fn remove_on_signal() -> Result<(), String> {
    static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();
    INSTALLED.get_or_init(install).clone()
}

#[cfg(unix)]
fn install() -> Result<(), String> {
    let mut signals = signal_hook::iterator::Signals::new(ending())
        .map_err(|e| format!("cannot install the signal handler: {e}"))?;
    let (ready, started) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("remove-on-signal".into())
        .spawn(move || {
            // abort() ends the process when its handler returns: the
            // aborting thread waits in it while this one cleans up.
            #[cfg(target_os = "linux")]
            let held = crate::fmu::hold_on_signal(signal_hook::consts::SIGABRT, ABORT_HOLD);
            #[cfg(not(target_os = "linux"))]
            let held: std::io::Result<()> = Ok(());
            let _ = ready.send(held.map_err(|e| format!("cannot hold an aborting thread: {e}")));
            let Some(signal) = signals.forever().next() else {
                return;
            };
            let registry = registry();
            for path in registry.paths.values() {
                remove(path);
            }
            // Still holding the registry, so that nothing new is created.
            crate::fmu::die_by(signal);
        })
        .map_err(|e| format!("cannot start the signal handler's thread: {e}"))?;
    started
        .recv()
        .map_err(|_| "the signal handler's thread ended at once".to_string())?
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
