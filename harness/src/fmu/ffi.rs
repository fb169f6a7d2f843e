//! Every `unsafe` block of the harness: loading FMU binaries, the FMI 2.0 C
//! types and function table, the calls through it, the Rust half of the
//! logger callback (the C half is `callbacks.c`), and the two signal
//! primitives [`crate::cleanup`] needs: holding an aborting thread while
//! another cleans up, and ending the process by a signal's default action.
//!
//! What leaves this module is safe: [`Binary`] and [`Component`] take Rust
//! slices and strings, check their lengths, and return the raw `fmi2Status`
//! codes for the caller to interpret.
#![allow(unsafe_code)]

use super::log::LogBook;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::mem::ManuallyDrop;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::ptr::{self, NonNull};
use std::sync::Arc;

use fmi_abi::fmi2::*;

// The C half, compiled by build.rs from callbacks.c.
// SAFETY: these declarations repeat callbacks.c's definitions exactly.
unsafe extern "C" {
    fn harness_fmi2_logger(
        environment: *mut c_void,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    fn harness_fmi2_allocate(count: usize, size: usize) -> *mut c_void;
    fn harness_fmi2_free(object: *mut c_void);
}

/// What the C logger calls with each formatted message.
type Sink = extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, *const c_char, usize, c_int);

/// The componentEnvironment: the C logger reads `sink` as the first member
/// of `struct harness_environment` (callbacks.c), hence `repr(C)`.
#[repr(C)]
struct Environment {
    sink: Sink,
    book: Arc<LogBook>,
}

/// A C string the FMU passed, or `None` for NULL.
///
/// # Safety
/// `s` is NULL or NUL-terminated and valid for the call.
unsafe fn text(s: *const c_char) -> Option<String> {
    // SAFETY: as the caller promises.
    (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

/// The Rust half of fmi2CallbackLogger: routes one message to the book of
/// the instance whose environment it is. `formatted` is 0 when the C half
/// could not format the message and passes it raw (NUL-terminated).
extern "C" fn log_sink(
    environment: *mut c_void,
    instance_name: fmi2String,
    status: c_int,
    category: fmi2String,
    message: *const c_char,
    length: usize,
    formatted: c_int,
) {
    // No panic may unwind into the FMU; a message lost to one is all we lose.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the C half passes the environment it was given only when it
        // is not NULL, and every Environment outlives its instance's calls.
        let environment = unsafe { &*(environment as *const Environment) };
        // SAFETY: the FMU passes NULL or NUL-terminated strings valid during the call.
        let (instance, category) = unsafe { (text(instance_name), text(category)) };
        let message = if formatted != 0 {
            // SAFETY: the C half formatted exactly `length` bytes at `message`.
            let bytes = unsafe { std::slice::from_raw_parts(message as *const u8, length) };
            String::from_utf8_lossy(bytes).into_owned()
        } else {
            // SAFETY: the raw message is NULL or NUL-terminated.
            let raw = unsafe { text(message) };
            format!(
                "(message not formatted: invalid printf format) {}",
                raw.unwrap_or_default()
            )
        };
        environment.book.record(
            instance.as_deref(),
            status,
            category.as_deref().unwrap_or(""),
            message,
        );
    }));
}

/// The shapes the table's functions share; passing a table entry where one
/// of these is expected checks that the two spell the same signature.
type Transition = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type Get<T> =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status;
type Set<T> =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;

/// Declares the function table: the functions the harness calls, each with
/// the signature `fmi_abi::fmi2` gives it. All 34 functions are looked up,
/// so a binary without one of them is refused at load time like any other
/// incomplete binary.
macro_rules! function_table {
    ($($called:ident: $ty:ty,)*) => {
        #[allow(non_snake_case)]
        struct Functions {
            $($called: $ty,)*
        }

        impl Functions {
            /// The table, or the names of the functions `library` lacks.
            #[allow(non_snake_case)]
            fn resolve(library: &Library) -> Result<Functions, Vec<&'static str>> {
                let missing: Vec<&'static str> = FUNCTION_NAMES
                    .into_iter()
                    .filter(|name| {
                        // SAFETY: only the symbol's presence is asked; the
                        // pointer is not used.
                        unsafe { library.get::<*const c_void>(name.as_bytes()) }.is_err()
                    })
                    .collect();
                if !missing.is_empty() {
                    return Err(missing);
                }
                $(
                    // SAFETY: the symbol exists (checked above) and the FMI 2.0
                    // standard gives it this signature; the pointer is used only
                    // while the Binary that owns `library` lives.
                    let $called: $ty = *unsafe { library.get::<$ty>(stringify!($called).as_bytes()) }
                        .map_err(|_| vec![stringify!($called)])?;
                )*
                Ok(Functions { $($called,)* })
            }
        }
    };
}

function_table! {
    fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    fmi2GetVersion: fmi2GetVersionTYPE,
    fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    fmi2Instantiate: fmi2InstantiateTYPE,
    fmi2FreeInstance: fmi2FreeInstanceTYPE,
    fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
    fmi2GetReal: fmi2GetRealTYPE,
    fmi2GetInteger: fmi2GetIntegerTYPE,
    fmi2GetBoolean: fmi2GetBooleanTYPE,
    fmi2GetString: fmi2GetStringTYPE,
    fmi2SetReal: fmi2SetRealTYPE,
    fmi2SetInteger: fmi2SetIntegerTYPE,
    fmi2SetBoolean: fmi2SetBooleanTYPE,
    fmi2SetString: fmi2SetStringTYPE,
    fmi2GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
    fmi2DoStep: fmi2DoStepTYPE,
}

/// Why a binary cannot be used.
#[derive(Debug)]
pub enum LoadError {
    /// dlopen (LoadLibraryExW on Windows) failed; its message.
    Open(String),
    /// The FMI functions the binary does not export.
    Missing(Vec<&'static str>),
}

#[cfg(unix)]
use libloading::os::unix::Library;
#[cfg(windows)]
use libloading::os::windows::Library;

/// Loads the shared library at `path`: dlopen with RTLD_NOW (unresolved
/// symbols are reported now) and RTLD_LOCAL (two FMUs' equal names do not
/// clash), or RTLD_GLOBAL when `global`.
///
/// # Safety
/// Loading runs the library's initialisers: the caller trusts its code.
#[cfg(unix)]
unsafe fn open(path: &Path, global: bool) -> Result<Library, String> {
    use libloading::os::unix::{RTLD_GLOBAL, RTLD_LOCAL, RTLD_NOW};
    let scope = if global { RTLD_GLOBAL } else { RTLD_LOCAL };
    // SAFETY: as the caller promises.
    unsafe { Library::open(Some(path), RTLD_NOW | scope) }.map_err(|e| dl_message(&e))
}

/// libloading's error with the system's reason it carries as its source
/// (`dlerror`, or the Windows error): its own message is only "dlopen
/// failed", the reason is in the source.
fn dl_message(e: &libloading::Error) -> String {
    match std::error::Error::source(e) {
        Some(reason) => format!("{e}: {reason}"),
        None => e.to_string(),
    }
}

/// Loads the DLL at `path` (absolute) with LoadLibraryExW, searching the
/// DLL's own folder first for the DLLs it imports (an FMU may ship them
/// beside its binary), then the default folders. Windows resolves every
/// DLL's imports by name, so `global` changes nothing: a DLL loaded first
/// is found by the ones loaded later.
///
/// # Safety
/// Loading runs the library's initialisers: the caller trusts its code.
#[cfg(windows)]
unsafe fn open(path: &Path, _global: bool) -> Result<Library, String> {
    use libloading::os::windows::{
        LOAD_LIBRARY_SEARCH_DEFAULT_DIRS, LOAD_LIBRARY_SEARCH_DLL_LOAD_DIR,
    };
    let flags = LOAD_LIBRARY_SEARCH_DLL_LOAD_DIR | LOAD_LIBRARY_SEARCH_DEFAULT_DIRS;
    // SAFETY: as the caller promises.
    unsafe { Library::load_with_flags(path, flags) }.map_err(|e| dl_message(&e))
}

/// A loaded FMU binary and its function table.
pub struct Binary {
    functions: Functions,
    /// Dropped after `functions`: unloading comes last.
    _library: Library,
}

impl Binary {
    /// Loads the shared library at `path`, keeping its symbols to itself.
    pub fn load(path: &Path) -> Result<Binary, LoadError> {
        // SAFETY: the binary is the FMU the caller chose to import; trusting
        // its code is what importing an FMU means, as with every FMI importer.
        let library = unsafe { open(path, false) }.map_err(LoadError::Open)?;
        let functions = Functions::resolve(&library).map_err(LoadError::Missing)?;
        Ok(Binary {
            functions,
            _library: library,
        })
    }

    /// fmi2GetVersion: "2.0" for an FMI 2.0 binary.
    pub fn version(&self) -> Option<String> {
        // SAFETY: takes no arguments; returns NULL or a static C string.
        unsafe { text((self.functions.fmi2GetVersion)()) }
    }

    /// fmi2GetTypesPlatform: "default" for the standard's fmi2TypesPlatform.h.
    pub fn types_platform(&self) -> Option<String> {
        // SAFETY: takes no arguments; returns NULL or a static C string.
        unsafe { text((self.functions.fmi2GetTypesPlatform)()) }
    }
}

/// Loads the shared library at `path` into the global namespace and keeps
/// it for the life of the process, so binaries loaded later resolve their
/// undefined symbols against it.
pub fn preload_global(path: &Path) -> Result<(), String> {
    // SAFETY: the caller names a library meant to be shared by the process,
    // such as libpython.
    let library = unsafe { open(path, true) }?;
    // Never closed: FMUs bind to its symbols for as long as they are loaded.
    let _handle = library.into_raw();
    Ok(())
}

/// The thread that [`hold_on_signal`] spares: the one that cleans up.
#[cfg(target_os = "linux")]
static CLEANER: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

/// Adds to `signal` an action that holds the thread it is delivered to for
/// up to `limit`: for `abort()` (an allocation that failed), the aborting
/// thread, which would otherwise end the process the moment the action
/// returns. The calling thread is spared; it is the one meant to clean up
/// and end the process meanwhile. Runs after the actions registered before.
#[cfg(target_os = "linux")]
pub fn hold_on_signal(signal: c_int, limit: std::time::Duration) -> std::io::Result<()> {
    use std::sync::atomic::Ordering::Relaxed;
    // SAFETY: gettid has no preconditions.
    CLEANER.store(unsafe { libc::gettid() }, Relaxed);
    let hold = move || {
        // SAFETY: gettid has no preconditions and is async-signal-safe.
        if unsafe { libc::gettid() } != CLEANER.load(Relaxed) {
            std::thread::sleep(limit);
        }
    };
    // SAFETY: the action is async-signal-safe: it reads an atomic, asks the
    // kernel for the thread's id and sleeps (nanosleep); it neither allocates
    // nor locks.
    unsafe { signal_hook::low_level::register(signal, hold) }.map(drop)
}

/// Ends the process as `signal` would by its default action (a core dump
/// where that action and the limits make one), whatever handler it has.
#[cfg(unix)]
pub fn die_by(signal: c_int) -> ! {
    // SAFETY: resetting a signal's disposition, unblocking it in this thread
    // and raising it have no preconditions; `set` is initialized by
    // sigemptyset before use.
    unsafe {
        libc::signal(signal, libc::SIG_DFL);
        let mut set = std::mem::zeroed::<libc::sigset_t>();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, signal);
        libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, ptr::null_mut());
        libc::raise(signal);
    }
    // A signal whose default action does not end the process.
    std::process::exit(128 + signal)
}

/// A state an instance made, as fmi2GetFMUstate or fmi2DeSerializeFMUstate
/// returned it; only the instance's [`Component`] dereferences it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateId(usize);

/// The strings fmi2Instantiate reads; kept for the instance's lifetime, as
/// an FMU may keep the pointers.
pub struct InstantiateArgs {
    pub name: CString,
    pub guid: CString,
    pub resource_location: CString,
    pub logging_on: bool,
}

/// One FMU instance (an `fmi2Component`). Each call takes `&mut self`: FMI
/// forbids concurrent calls on one instance. Dropping it frees its states and
/// then the instance, once; an abandoned instance is not freed at all.
pub struct Component {
    raw: NonNull<c_void>,
    /// The states made and not freed, freed before the instance.
    states: Vec<NonNull<c_void>>,
    /// Set after fmi2Fatal: no function may be called on the instance again.
    abandoned: bool,
    /// What the FMU may point to while the instance lives: never dropped
    /// before fmi2FreeInstance, and never at all for an abandoned instance.
    kept: ManuallyDrop<Kept>,
}

struct Kept {
    binary: Arc<Binary>,
    /// Boxed: the FMU holds pointers to them.
    _callbacks: Box<fmi2CallbackFunctions>,
    _environment: Box<Environment>,
    _args: InstantiateArgs,
}

// SAFETY: the FMI 2.0 standard ties an instance to no thread; it only
// forbids concurrent calls on one instance, which `&mut self` on every call
// rules out. The environment's log book is Sync, as the FMU may log from
// any thread, and the binary's function table is plain function pointers.
unsafe impl Send for Component {}

// SAFETY: every FFI call takes `&mut self`; through `&self` only the
// abandoned flag can be read, so sharing references across threads lets
// no two calls meet.
unsafe impl Sync for Component {}

impl Component {
    /// fmi2Instantiate for Co-Simulation, invisible; messages go to `book`.
    /// `None` when the FMU returns NULL (its messages are in `book`).
    pub fn instantiate(
        binary: Arc<Binary>,
        args: InstantiateArgs,
        book: Arc<LogBook>,
    ) -> Option<Component> {
        let mut environment = Box::new(Environment {
            sink: log_sink,
            book,
        });
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(harness_fmi2_logger),
            allocateMemory: Some(harness_fmi2_allocate),
            freeMemory: Some(harness_fmi2_free),
            stepFinished: None,
            componentEnvironment: &mut *environment as *mut Environment as *mut c_void,
        });
        // SAFETY: the strings are NUL-terminated, and they, the callbacks and
        // the environment stay where they are until the instance is freed
        // (they move into the Component, which frees it in Drop).
        let raw = unsafe {
            (binary.functions.fmi2Instantiate)(
                args.name.as_ptr(),
                FMI2_COSIMULATION,
                args.guid.as_ptr(),
                args.resource_location.as_ptr(),
                &*callbacks,
                0,
                fmi2Boolean::from(args.logging_on),
            )
        };
        NonNull::new(raw).map(|raw| Component {
            raw,
            states: Vec::new(),
            abandoned: false,
            kept: ManuallyDrop::new(Kept {
                binary,
                _callbacks: callbacks,
                _environment: environment,
                _args: args,
            }),
        })
    }

    fn functions(&self) -> &Functions {
        &self.kept.binary.functions
    }

    /// After fmi2Fatal the standard allows no further call, not even
    /// fmi2FreeInstance: the instance, its states, its binary and everything
    /// it may point to are left in memory for good.
    pub fn abandon(&mut self) {
        self.abandoned = true;
    }

    pub fn is_abandoned(&self) -> bool {
        self.abandoned
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&CStr]) -> c_int {
        let pointers: Vec<fmi2String> = categories.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: a live instance; `pointers` holds `len` NUL-terminated strings.
        unsafe {
            (self.functions().fmi2SetDebugLogging)(
                self.raw.as_ptr(),
                fmi2Boolean::from(logging_on),
                pointers.len(),
                pointers.as_ptr(),
            )
        }
    }

    /// fmi2SetupExperiment without a tolerance.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> c_int {
        // SAFETY: a live instance; plain values.
        unsafe {
            (self.functions().fmi2SetupExperiment)(
                self.raw.as_ptr(),
                0,
                0.0,
                start,
                fmi2Boolean::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    fn transition(&mut self, function: Transition) -> c_int {
        // SAFETY: a live instance; the function takes nothing else.
        unsafe { function(self.raw.as_ptr()) }
    }

    pub fn enter_initialization_mode(&mut self) -> c_int {
        self.transition(self.functions().fmi2EnterInitializationMode)
    }

    pub fn exit_initialization_mode(&mut self) -> c_int {
        self.transition(self.functions().fmi2ExitInitializationMode)
    }

    pub fn terminate(&mut self) -> c_int {
        self.transition(self.functions().fmi2Terminate)
    }

    pub fn reset(&mut self) -> c_int {
        self.transition(self.functions().fmi2Reset)
    }

    fn get<T>(&mut self, function: Get<T>, vrs: &[u32], values: &mut [T]) -> c_int {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: a live instance; both arrays hold `vrs.len()` elements and
        // `values` is not aliased.
        unsafe {
            function(
                self.raw.as_ptr(),
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
            )
        }
    }

    fn set<T>(&mut self, function: Set<T>, vrs: &[u32], values: &[T]) -> c_int {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: a live instance; both arrays hold `vrs.len()` elements.
        unsafe { function(self.raw.as_ptr(), vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> c_int {
        self.get(self.functions().fmi2GetReal, vrs, values)
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> c_int {
        self.get(self.functions().fmi2GetInteger, vrs, values)
    }

    /// Booleans as fmi2Boolean (0 false, anything else true).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [c_int]) -> c_int {
        self.get(self.functions().fmi2GetBoolean, vrs, values)
    }

    /// The strings, copied at once (the FMU's pointers are valid only until
    /// its next call); `None` where the FMU returned NULL.
    pub fn get_string(&mut self, vrs: &[u32]) -> (c_int, Vec<Option<String>>) {
        let mut pointers: Vec<fmi2String> = vec![ptr::null(); vrs.len()];
        let status = self.get(self.functions().fmi2GetString, vrs, &mut pointers);
        // SAFETY: each pointer is NULL (as initialised, or as the FMU set it)
        // or a NUL-terminated string the FMU keeps valid until its next call.
        let texts = pointers.iter().map(|&p| unsafe { text(p) }).collect();
        (status, texts)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> c_int {
        self.set(self.functions().fmi2SetReal, vrs, values)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> c_int {
        self.set(self.functions().fmi2SetInteger, vrs, values)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[c_int]) -> c_int {
        self.set(self.functions().fmi2SetBoolean, vrs, values)
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&CStr]) -> c_int {
        let pointers: Vec<fmi2String> = values.iter().map(|c| c.as_ptr()).collect();
        self.set(self.functions().fmi2SetString, vrs, &pointers)
    }

    /// fmi2DoStep. `noSetFMUStatePriorToCurrentPoint` is false: the harness
    /// may set an earlier state later.
    pub fn do_step(&mut self, current_time: f64, step_size: f64) -> c_int {
        // SAFETY: a live instance; plain values.
        unsafe { (self.functions().fmi2DoStep)(self.raw.as_ptr(), current_time, step_size, 0) }
    }

    /// Registers a state the FMU returned (a NULL one is none).
    fn keep(&mut self, state: fmi2FMUstate) -> Option<StateId> {
        let state = NonNull::new(state)?;
        self.states.push(state);
        Some(StateId(state.as_ptr() as usize))
    }

    /// The live state `id`, or `None` if this instance has no such state.
    fn state(&self, id: StateId) -> Option<fmi2FMUstate> {
        self.states
            .iter()
            .find(|s| s.as_ptr() as usize == id.0)
            .map(|s| s.as_ptr())
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&mut self) -> (c_int, Option<StateId>) {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: a live instance; a NULL *FMUstate asks for a new state.
        let status = unsafe { (self.functions().fmi2GetFMUstate)(self.raw.as_ptr(), &mut state) };
        (status, self.keep(state))
    }

    /// fmi2SetFMUstate; `None` if `id` is not a live state of this instance.
    pub fn set_state(&mut self, id: StateId) -> Option<c_int> {
        let state = self.state(id)?;
        // SAFETY: a live instance and a live state it made.
        Some(unsafe { (self.functions().fmi2SetFMUstate)(self.raw.as_ptr(), state) })
    }

    /// fmi2FreeFMUstate; `None` if `id` is not a live state of this instance.
    pub fn free_state(&mut self, id: StateId) -> Option<c_int> {
        if self.abandoned {
            return None;
        }
        let mut state = self.state(id)?;
        self.states.retain(|s| s.as_ptr() != state);
        // SAFETY: a live instance and a live state it made, forgotten above
        // so it is freed once.
        Some(unsafe { (self.functions().fmi2FreeFMUstate)(self.raw.as_ptr(), &mut state) })
    }

    /// fmi2SerializedFMUstateSize; `None` for an unknown `id`.
    pub fn serialized_state_size(&mut self, id: StateId) -> Option<(c_int, usize)> {
        let state = self.state(id)?;
        let mut size = 0usize;
        // SAFETY: a live instance, a live state, and room for one size_t.
        let status = unsafe {
            (self.functions().fmi2SerializedFMUstateSize)(self.raw.as_ptr(), state, &mut size)
        };
        Some((status, size))
    }

    /// fmi2SerializeFMUstate into `buffer`; `None` for an unknown `id`.
    pub fn serialize_state(&mut self, id: StateId, buffer: &mut [u8]) -> Option<c_int> {
        let state = self.state(id)?;
        // SAFETY: a live instance, a live state, and `buffer.len()` writable bytes.
        Some(unsafe {
            (self.functions().fmi2SerializeFMUstate)(
                self.raw.as_ptr(),
                state,
                buffer.as_mut_ptr() as *mut fmi2Byte,
                buffer.len(),
            )
        })
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> (c_int, Option<StateId>) {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: a live instance, `bytes.len()` readable bytes, and a NULL
        // *FMUstate for the new state.
        let status = unsafe {
            (self.functions().fmi2DeSerializeFMUstate)(
                self.raw.as_ptr(),
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut state,
            )
        };
        (status, self.keep(state))
    }
}

impl Drop for Component {
    fn drop(&mut self) {
        if self.abandoned {
            return;
        }
        let free_state = self.functions().fmi2FreeFMUstate;
        let free_instance = self.functions().fmi2FreeInstance;
        for state in std::mem::take(&mut self.states) {
            let mut state = state.as_ptr();
            // SAFETY: a live state of this live instance, freed once (taken
            // from the list). Its status cannot be acted on any more; the
            // FMU's messages reach the log book.
            unsafe { free_state(self.raw.as_ptr(), &mut state) };
        }
        // SAFETY: the live instance, freed exactly once, here; the environment
        // and callbacks it uses are dropped only after this returns.
        unsafe { free_instance(self.raw.as_ptr()) };
        // SAFETY: dropped once, here, after the instance that used them is gone.
        unsafe { ManuallyDrop::drop(&mut self.kept) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Calls the C logger as an FMU would and returns the routed message.
    fn route(call: impl FnOnce(*mut c_void)) -> String {
        let book = Arc::new(LogBook::new("probe"));
        let mut environment = Environment {
            sink: log_sink,
            book: Arc::clone(&book),
        };
        call(&mut environment as *mut Environment as *mut c_void);
        let mut records = book.take();
        assert_eq!(records.len(), 1, "one message per call");
        let record = records.remove(0);
        assert_eq!(record.instance, "probe");
        assert_eq!(record.category, "logTest");
        record.message
    }

    #[test]
    fn the_c_logger_formats_printf_arguments() {
        let (n, word, x) = (-42, "abc", std::f64::consts::PI);
        let cword = CString::new(word).unwrap();
        let message = route(|env| {
            // SAFETY: the arguments match the conversions (%d int, %s C
            // string, %.3f and %g double, %c int); the strings outlive the call.
            unsafe {
                harness_fmi2_logger(
                    env,
                    c"probe".as_ptr(),
                    0,
                    c"logTest".as_ptr(),
                    c"%d %s %.3f %g %c 100%%".as_ptr(),
                    n as c_int,
                    cword.as_ptr(),
                    x,
                    x * 1e10,
                    c_int::from(b'z'),
                )
            }
        });
        let expected = format!("{n} {word} {x:.3} {} z 100%", "3.14159e+10");
        assert_eq!(message, expected);
    }

    #[test]
    fn the_c_logger_formats_messages_of_any_length() {
        // Longer than the C half's stack buffer, so it measures and allocates.
        let long: String = (0..5000)
            .map(|i| char::from(b'a' + (i % 26) as u8))
            .collect();
        let clong = CString::new(long.as_str()).unwrap();
        let message = route(|env| {
            // SAFETY: %s and %s take C strings, which outlive the call.
            unsafe {
                harness_fmi2_logger(
                    env,
                    c"probe".as_ptr(),
                    1,
                    c"logTest".as_ptr(),
                    c"<%s|%s>".as_ptr(),
                    clong.as_ptr(),
                    clong.as_ptr(),
                )
            }
        });
        assert_eq!(message, format!("<{long}|{long}>"));
    }

    #[test]
    fn the_c_logger_passes_escaped_messages_without_arguments() {
        // What this project's FMUs send: '%' escaped as "%%", no arguments.
        let message = route(|env| {
            // SAFETY: the format has no conversion, so no argument is read.
            unsafe {
                harness_fmi2_logger(
                    env,
                    c"probe".as_ptr(),
                    3,
                    c"logTest".as_ptr(),
                    c"rate 50%% of max".as_ptr(),
                )
            }
        });
        assert_eq!(message, "rate 50% of max");
    }

    #[test]
    fn a_null_instance_name_and_invalid_utf8_arrive_readable() {
        let message = route(|env| {
            // SAFETY: the format has no conversion; a NULL instance name is
            // what a careless FMU may pass.
            unsafe {
                harness_fmi2_logger(
                    env,
                    ptr::null(),
                    0,
                    c"logTest".as_ptr(),
                    c"\xff bytes".as_ptr(),
                )
            }
        });
        assert_eq!(message, "\u{fffd} bytes");
    }
}
