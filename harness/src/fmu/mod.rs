//! Importing FMI 2.0 Co-Simulation FMUs from any exporter: unpack the
//! archive, parse `modelDescription.xml`, load the binary of the platform
//! the harness runs on (`binaries/linux64/<id>.so`, `binaries/win64/<id>.dll`,
//! see [`Platform`]) and drive its instances through a safe, typed API.
//!
//! ```no_run
//! use harness::fmu::Fmu;
//!
//! let fmu = Fmu::open("out/fmus/ArxPlant.fmu")?;
//! let vr = |name: &str| fmu.description().variable(name).map(|v| v.value_reference);
//! let (u, y) = (vr("u").unwrap(), vr("y").unwrap());
//! let mut plant = fmu.instantiate("plant", false)?;
//! plant.setup_experiment(0.0, None)?;
//! plant.enter_initialization_mode()?;
//! plant.exit_initialization_mode()?;
//! let mut out = [0.0];
//! for t in 0..10 {
//!     plant.get_real(&[y], &mut out)?;
//!     plant.set_real(&[u], &[1.0])?;
//!     plant.do_step(f64::from(t), 1.0)?;
//! }
//! plant.terminate()?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Every failure names what failed: [`ImportError`] the file (and line and
//! element in the model description), [`CallError`] the instance, the FMI
//! function, the status and the messages the FMU logged during the call.
//! An FMU's messages are also kept per instance ([`Instance::take_log`]) and
//! echoed on standard error as [`set_echo`] says.

mod description;
#[cfg(target_os = "linux")]
mod elf;
mod ffi;
mod instance;
mod log;
mod platform;

pub use description::{
    Causality, CoSimulation, DefaultExperiment, Dependencies, DescriptionError, Initial,
    ModelDescription, NamingConvention, Range, ScalarVariable, Unknown, Variability, VariableType,
};
pub use fmi_abi::{Fmi2Error, Fmi2Res, LogStatus};
pub use instance::{CallError, Failure, Instance, State};
pub use log::{Echo, LogRecord, MAX_KEPT_BYTES, set_echo};
pub use platform::{HOST, Platform};

use crate::unpack::{self, UnpackError, Unpacked as UnpackedArchive};
#[cfg(unix)]
pub(crate) use ffi::die_by;
#[cfg(target_os = "linux")]
pub(crate) use ffi::hold_on_signal;
use ffi::{Binary, LoadError};
use fmi_abi::fmi2;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

/// The FMI platform folder of binaries this build can load: `linux64` for
/// the Linux build, `win64` for the Windows build ([`HOST`]).
pub const PLATFORM: &str = HOST.folder();

/// The archive entry every FMU has at its root.
pub const MODEL_DESCRIPTION: &str = "modelDescription.xml";

/// An opened FMU: its unpacked files, model description and loaded binary.
/// Instances keep what they need alive, so an `Fmu` may be dropped before
/// its instances; the unpacked directory is removed when the last of them
/// is gone.
pub struct Fmu {
    unpacked: Arc<Unpacked>,
}

/// What an [`Fmu`] and its instances share.
struct Unpacked {
    /// The .fmu file, for messages.
    path: PathBuf,
    description: ModelDescription,
    /// `file:` URI of the `resources` folder, for fmi2Instantiate.
    resource_location: String,
    /// Instances not yet dropped, for canBeInstantiatedOnlyOncePerProcess.
    live_instances: AtomicUsize,
    binary: Arc<Binary>,
    /// Declared last: removed after the binary is unloaded.
    dir: UnpackedArchive,
}

impl Fmu {
    /// Unpacks the .fmu at `path`, parses its model description and loads
    /// its binary for this platform, checking that it is FMI 2.0 and exports
    /// all 34 functions of FMI 2.0 for Co-Simulation.
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu, ImportError> {
        let path = path.as_ref();
        let fmu = path.to_path_buf();
        let (dir, description) = unpacked(path)?;

        let binary = PathBuf::from(HOST.binary_entry(&description.co_simulation.model_identifier));
        if !dir.path().join(&binary).is_file() {
            let (platforms, found) = binaries(dir.path());
            return Err(ImportError::MissingBinary {
                platforms,
                found,
                fmu,
                binary,
            });
        }
        // dlopen maps a truncated file and crashes with SIGBUS when it reads
        // past its end: the binary is checked first.
        #[cfg(target_os = "linux")]
        elf::check_shared_object(&dir.path().join(&binary)).map_err(|problem| {
            ImportError::Binary {
                fmu: fmu.clone(),
                binary: binary.clone(),
                problem,
            }
        })?;
        let loaded = Binary::load(&dir.path().join(&binary)).map_err(|e| match e {
            LoadError::Open(problem) => {
                let hint = load_hint(&problem);
                ImportError::Binary {
                    fmu: fmu.clone(),
                    binary: binary.clone(),
                    problem: format!("cannot load it: {problem}{hint}"),
                }
            }
            LoadError::Missing(names) => ImportError::MissingFunctions {
                fmu: fmu.clone(),
                binary: binary.clone(),
                names,
            },
        })?;
        let reported = [
            ("fmi2GetVersion", loaded.version(), fmi2::VERSION),
            (
                "fmi2GetTypesPlatform",
                loaded.types_platform(),
                fmi2::TYPES_PLATFORM,
            ),
        ];
        for (function, found, expected) in reported {
            let expected = expected.to_str().expect("the standard's strings are ASCII");
            if found.as_deref() != Some(expected) {
                return Err(ImportError::Binary {
                    fmu,
                    binary,
                    problem: format!(
                        "{function} returns {}, not \"{expected}\"",
                        found.map_or("NULL".into(), |f| format!("\"{f}\""))
                    ),
                });
            }
        }
        let resources = std::path::absolute(dir.path().join("resources")).map_err(|e| {
            ImportError::Archive {
                fmu: fmu.clone(),
                problem: format!("cannot make the resources path absolute: {e}"),
            }
        })?;
        Ok(Fmu {
            unpacked: Arc::new(Unpacked {
                path: fmu,
                description,
                resource_location: file_uri(&resources),
                live_instances: AtomicUsize::new(0),
                binary: Arc::new(loaded),
                dir,
            }),
        })
    }

    pub fn description(&self) -> &ModelDescription {
        &self.unpacked.description
    }

    /// The .fmu file it was opened from.
    pub fn path(&self) -> &Path {
        &self.unpacked.path
    }

    /// Where the archive is unpacked (removed when the `Fmu` and all its
    /// instances are dropped).
    pub fn directory(&self) -> &Path {
        self.unpacked.dir.path()
    }

    /// A new Co-Simulation instance (fmi2Instantiate, not visible).
    /// `logging_on` lets the FMU send its debug categories to the logger.
    pub fn instantiate(
        &self,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Instance, CallError> {
        Instance::new(Arc::clone(&self.unpacked), instance_name, logging_on)
    }
}

impl fmt::Debug for Fmu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.unpacked.path)
            .field("model", &self.unpacked.description.model_name)
            .finish_non_exhaustive()
    }
}

/// The model description of the FMU at `path`, without loading its binary
/// (the archive is unpacked, checked and bounded as [`Fmu::open`] does).
pub fn read_description(path: impl AsRef<Path>) -> Result<ModelDescription, ImportError> {
    unpacked(path.as_ref()).map(|(_, description)| description)
}

/// Unpacks the FMU at `path` (checked and bounded as [`Fmu::open`] does)
/// and parses its model description, without loading its binary; the
/// folder is removed when the first of the two is dropped.
pub fn unpacked(path: &Path) -> Result<(UnpackedArchive, ModelDescription), ImportError> {
    let fmu = path.to_path_buf();
    let dir = unpack::unpack(path, MODEL_DESCRIPTION).map_err(|e| match e {
        UnpackError::Archive(problem) => ImportError::Archive {
            fmu: fmu.clone(),
            problem,
        },
        UnpackError::Entry { entry, rule } => ImportError::UnsafeEntry {
            fmu: fmu.clone(),
            entry,
            rule,
        },
        UnpackError::Missing { .. } => ImportError::MissingModelDescription { fmu: fmu.clone() },
    })?;
    let file = format!("{}:{MODEL_DESCRIPTION}", path.display());
    let bytes =
        std::fs::read(dir.path().join(MODEL_DESCRIPTION)).map_err(|e| ImportError::Archive {
            fmu: fmu.clone(),
            problem: format!("cannot read the unpacked {MODEL_DESCRIPTION}: {e}"),
        })?;
    let description = ModelDescription::parse_bytes(&bytes, &file)?;
    Ok((dir, description))
}

/// What a failed load's message suggests, if anything.
fn load_hint(problem: &str) -> &'static str {
    if cfg!(unix) && problem.contains("undefined symbol") {
        " (it expects a library in the process that is not loaded: load it first with \
         harness::fmu::preload_global, e.g. libpython for pythonfmu FMUs)"
    } else if cfg!(windows) && problem.contains("(os error 126)") {
        " (a DLL it imports is missing: put it next to the binary, next to the harness or \
         on PATH)"
    } else {
        ""
    }
}

/// At most this many files of `binaries/` are named in an error.
const LISTED_BINARIES: usize = 12;

/// The platform folders under `binaries/`, and the first
/// [`LISTED_BINARIES`] files in them as `binaries/<folder>/<file>`.
fn binaries(dir: &Path) -> (Vec<String>, Vec<String>) {
    let names = |path: &Path, want_dirs: bool| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(path)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.path().is_dir() == want_dirs)
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    let root = dir.join("binaries");
    let platforms = names(&root, true);
    let files = platforms
        .iter()
        .flat_map(|p| {
            names(&root.join(p), false)
                .into_iter()
                .map(move |f| format!("binaries/{p}/{f}"))
        })
        .take(LISTED_BINARIES)
        .collect();
    (platforms, files)
}

/// `file:///...` for an absolute path, with every byte outside the URI's
/// unreserved characters and `/` percent-encoded (RFC 3986, RFC 8089).
fn file_uri(path: &Path) -> String {
    file_uri_of(path.as_os_str().as_encoded_bytes(), cfg!(windows))
}

/// [`file_uri`] of a path's bytes; on `windows`, backslashes are separators
/// and a drive path `C:\a\b` becomes `file:///C:/a/b`.
fn file_uri_of(path: &[u8], windows: bool) -> String {
    let drive = windows && path.len() >= 2 && path[0].is_ascii_alphabetic() && path[1] == b':';
    let mut uri = String::from(if drive { "file:///" } else { "file://" });
    for (i, &b) in path.iter().enumerate() {
        let b = if windows && b == b'\\' { b'/' } else { b };
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) || (drive && i == 1) {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// Loads the shared library at `path` into the process's global namespace
/// (dlopen RTLD_NOW | RTLD_GLOBAL) for good, so FMU binaries opened later
/// find its symbols. pythonfmu FMUs need this: their binary uses libpython's
/// symbols without linking it. Loading the same library again is harmless.
pub fn preload_global(path: impl AsRef<Path>) -> Result<(), ImportError> {
    let path = path.as_ref();
    ffi::preload_global(path).map_err(|problem| ImportError::Preload {
        library: path.to_path_buf(),
        problem,
    })
}

/// Why an FMU cannot be opened.
#[derive(Debug)]
pub enum ImportError {
    /// The file cannot be read as a ZIP archive or unpacked, or as a whole
    /// it breaks a rule of [`crate::unpack`] (inconsistent headers, too large).
    Archive {
        fmu: PathBuf,
        problem: String,
    },
    /// An archive entry that [`crate::unpack`] refuses: one that would be
    /// written outside the unpack directory, a symbolic link, an alias of
    /// another entry, one too large.
    UnsafeEntry {
        fmu: PathBuf,
        entry: String,
        rule: String,
    },
    MissingModelDescription {
        fmu: PathBuf,
    },
    Description(DescriptionError),
    /// No binary for this platform ([`PLATFORM`]); `platforms` are the
    /// folders the FMU has, `found` the first files in them.
    MissingBinary {
        fmu: PathBuf,
        binary: PathBuf,
        platforms: Vec<String>,
        found: Vec<String>,
    },
    /// The binary cannot be loaded or is not FMI 2.0.
    Binary {
        fmu: PathBuf,
        binary: PathBuf,
        problem: String,
    },
    /// The binary lacks these FMI 2.0 functions.
    MissingFunctions {
        fmu: PathBuf,
        binary: PathBuf,
        names: Vec<&'static str>,
    },
    Preload {
        library: PathBuf,
        problem: String,
    },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Archive { fmu, problem } => write!(f, "{}: {problem}", fmu.display()),
            ImportError::UnsafeEntry { fmu, entry, rule } => write!(
                f,
                "{}: refusing the archive: entry '{entry}': {rule}",
                fmu.display()
            ),
            ImportError::MissingModelDescription { fmu } => write!(
                f,
                "{}: the archive has no {MODEL_DESCRIPTION} at its root, which every FMU must have",
                fmu.display()
            ),
            ImportError::Description(e) => write!(f, "{e}"),
            ImportError::MissingBinary {
                fmu,
                binary,
                platforms,
                found,
            } => {
                let has = match (platforms.is_empty(), found.is_empty()) {
                    (true, _) => "no binaries at all".to_string(),
                    (false, true) => format!("empty folders binaries/{{{}}}", platforms.join(",")),
                    (false, false) => format!(
                        "binaries for {} only ({})",
                        platforms.join(", "),
                        found.join(", ")
                    ),
                };
                write!(
                    f,
                    "{}: no {} for this platform ({PLATFORM}); the FMU has {has}",
                    fmu.display(),
                    binary.display()
                )
            }
            ImportError::Binary {
                fmu,
                binary,
                problem,
            } => write!(f, "{}: {}: {problem}", fmu.display(), binary.display()),
            ImportError::MissingFunctions { fmu, binary, names } => write!(
                f,
                "{}: {} does not export {}, which FMI 2.0 for Co-Simulation requires",
                fmu.display(),
                binary.display(),
                names.join(", ")
            ),
            ImportError::Preload { library, problem } => {
                write!(f, "cannot preload {}: {problem}", library.display())
            }
        }
    }
}

impl std::error::Error for ImportError {}

impl From<DescriptionError> for ImportError {
    fn from(e: DescriptionError) -> Self {
        ImportError::Description(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_percent_encode_what_is_not_unreserved() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/r%s/ü")),
            "file:///tmp/a%20b/r%25s/%C3%BC"
        );
        assert_eq!(
            file_uri_of(br"C:\users\a b\Temp\resources", true),
            "file:///C:/users/a%20b/Temp/resources"
        );
        assert_eq!(file_uri_of(br"C:\x", false), "file://C%3A%5Cx");
    }

    #[test]
    fn instances_and_states_may_move_between_threads() {
        fn send_and_sync<T: Send + Sync>() {}
        send_and_sync::<Fmu>();
        send_and_sync::<Instance>();
        send_and_sync::<State>();
    }
}
