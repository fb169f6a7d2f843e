//! The FMI 2.0 C interface: all 34 common and co-simulation functions, the
//! C types written out by hand, and every `unsafe` block of the crate.
//!
//! Each function checks its pointers, turns them into safe slices and strings,
//! and hands over to the instance; a panic is caught here, logged, and turns
//! the instance fatal.
#![allow(non_camel_case_types, non_snake_case)]

use super::instance::{Fmu, Function, Logger, StatusKind};
use super::status::{Fmi2Error, Fmi2Res, Fmi2Result, LogStatus, status_code};
use crate::models;
use std::any::Any;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2String = *const c_char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

/// fmi2CoSimulation in the fmi2Type enumeration.
const FMI2_COSIMULATION: fmi2Type = 1;

pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    pub stepFinished: Option<fmi2StepFinished>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// The most values one call may name; more is taken for a corrupt count.
const MAX_VALUES: usize = 1 << 24;

/// A C string for the logger: no interior NUL, and `%` escaped because hosts
/// such as fmpy format the message with printf.
fn c_text(text: &str) -> CString {
    let clean = text.replace('\0', "?");
    CString::new(clean).expect("interior NULs were replaced")
}

/// The host's logger callback, or standard error when the host gave none.
struct HostLogger {
    callback: Option<fmi2CallbackLogger>,
    environment: fmi2ComponentEnvironment,
    instance: CString,
}

// SAFETY: the environment pointer is never dereferenced by the FMU; it is only
// handed back to the host's logger, which the standard lets the FMU call from
// whichever thread the host calls the FMU on.
unsafe impl Send for HostLogger {}

impl Logger for HostLogger {
    fn log(&self, status: LogStatus, category: &str, message: &str) {
        match self.callback {
            Some(callback) => {
                let category = c_text(category);
                let message = c_text(&message.replace('%', "%%"));
                // SAFETY: the callback is the host's fmi2CallbackLogger; every
                // string is NUL-terminated and outlives the call.
                unsafe {
                    callback(
                        self.environment,
                        self.instance.as_ptr(),
                        status.code(),
                        category.as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            None => eprintln!(
                "{} [{category}] {status:?}: {message}",
                self.instance.to_string_lossy()
            ),
        }
    }
}

/// What an `fmi2Component` points to.
struct Component {
    fmu: Box<dyn Fmu>,
    /// Strings returned by the last fmi2GetString, valid until the next call.
    strings: Vec<CString>,
}

/// What an `fmi2FMUstate` points to.
type StateHandle = Box<dyn Any + Send>;

fn panic_text(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// Runs `body` on the component behind `c`, catching panics.
fn with_component(
    c: fmi2Component,
    f: Function,
    body: impl FnOnce(&mut Component) -> Fmi2Result,
) -> fmi2Status {
    if c.is_null() {
        eprintln!("{}: the component is NULL", f.name());
        return status_code(Err(Fmi2Error::Error));
    }
    // SAFETY: a non-NULL component is one fmi2Instantiate returned and
    // fmi2FreeInstance has not freed; the standard makes this the host's duty,
    // and allows no concurrent calls on one instance.
    let comp = unsafe { &mut *(c as *mut Component) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *comp))) {
        Ok(result) => status_code(result),
        Err(payload) => {
            let text = panic_text(payload.as_ref());
            let fatal = catch_unwind(AssertUnwindSafe(|| comp.fmu.panicked(f, &text)));
            status_code(Err(fatal.unwrap_or(Fmi2Error::Fatal)))
        }
    }
}

/// The `n` values behind `ptr`, which the host passes as an array of `n`.
#[inline]
fn input<'a, T>(
    fmu: &mut dyn Fmu,
    f: Function,
    what: &str,
    ptr: *const T,
    n: usize,
) -> Result<&'a [T], Fmi2Error> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() || n > MAX_VALUES {
        return Err(bad_array(fmu, f, what, ptr.is_null(), n, "holds"));
    }
    // SAFETY: non-NULL, and the standard has the host pass an array of `n`
    // initialised elements that stays valid during the call.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Room for `n` values behind `ptr`.
#[inline]
fn output<'a, T>(
    fmu: &mut dyn Fmu,
    f: Function,
    what: &str,
    ptr: *mut T,
    n: usize,
) -> Result<&'a mut [T], Fmi2Error> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() || n > MAX_VALUES {
        return Err(bad_array(fmu, f, what, ptr.is_null(), n, "must hold"));
    }
    // SAFETY: non-NULL, and the standard has the host pass room for `n`
    // elements, not aliased by anything else during the call.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// The error for an array argument that is NULL or implausibly long.
#[cold]
fn bad_array(
    fmu: &mut dyn Fmu,
    f: Function,
    what: &str,
    null: bool,
    n: usize,
    holds: &str,
) -> Fmi2Error {
    if null {
        fmu.fail(f, &format!("{what} is NULL but {holds} {n} values"))
    } else {
        fmu.fail(f, &format!("{n} values is implausibly many for {what}"))
    }
}

/// A UTF-8 string the host passes.
fn text_in<'a>(
    fmu: &mut dyn Fmu,
    f: Function,
    what: &str,
    s: fmi2String,
) -> Result<&'a str, Fmi2Error> {
    if s.is_null() {
        return Err(fmu.fail(f, &format!("{what} is NULL")));
    }
    // SAFETY: non-NULL, and the standard has the host pass a NUL-terminated
    // string that stays valid during the call.
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str()
        .map_err(|_| fmu.fail(f, &format!("{what} is not valid UTF-8")))
}

fn write<T>(fmu: &mut dyn Fmu, f: Function, what: &str, ptr: *mut T, value: T) -> Fmi2Result {
    output(fmu, f, what, ptr, 1)?[0] = value;
    Ok(Fmi2Res::Ok)
}

// ---------------------------------------------------------------------------
// Inquire version numbers and set debug logging
// ---------------------------------------------------------------------------

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// `c` is a live component; `categories` holds `n` C strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let f = Function::SetDebugLogging;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let pointers = input(fmu, f, "categories", categories, n)?;
        let mut names = Vec::with_capacity(n);
        for (i, &p) in pointers.iter().enumerate() {
            names.push(text_in(fmu, f, &format!("categories[{i}]"), p)?);
        }
        fmu.set_debug_logging(loggingOn != 0, &names)
    })
}

// ---------------------------------------------------------------------------
// Creation and destruction of instances
// ---------------------------------------------------------------------------

/// # Safety
/// Strings are NULL or NUL-terminated; `functions` is NULL or a valid struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(|| {
        instantiate(
            instanceName,
            fmuType,
            fmuGUID,
            fmuResourceLocation,
            functions,
            loggingOn,
        )
    });
    made.unwrap_or_else(|payload| {
        eprintln!(
            "fmi2Instantiate: internal error: {}",
            panic_text(payload.as_ref())
        );
        ptr::null_mut()
    })
}

/// A string argument of fmi2Instantiate: `Ok(None)` for NULL.
fn optional_text<'a>(s: fmi2String) -> Result<Option<&'a str>, ()> {
    if s.is_null() {
        return Ok(None);
    }
    // SAFETY: non-NULL, and the standard has the host pass a NUL-terminated string.
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str().map(Some).map_err(|_| ())
}

fn instantiate(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resources: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: NULL or the host's callback struct, valid during the call; its
    // fields are copied out.
    let callbacks = unsafe { functions.as_ref() };
    let instance_name = optional_text(name);
    let logger = HostLogger {
        callback: callbacks.and_then(|cb| cb.logger),
        environment: callbacks.map_or(ptr::null_mut(), |cb| cb.componentEnvironment),
        instance: c_text(instance_name.ok().flatten().unwrap_or("?")),
    };
    let refuse = |logger: &HostLogger, message: &str| -> fmi2Component {
        logger.log(
            LogStatus::Error,
            "logStatusError",
            &format!("fmi2Instantiate: {message}"),
        );
        ptr::null_mut()
    };
    if callbacks.is_none() {
        return refuse(
            &logger,
            "functions is NULL: the callback functions are required",
        );
    }
    let instance_name = match instance_name {
        Ok(Some(n)) if !n.is_empty() => n,
        Ok(Some(_)) => return refuse(&logger, "instanceName is empty"),
        Ok(None) => return refuse(&logger, "instanceName is NULL"),
        Err(()) => return refuse(&logger, "instanceName is not valid UTF-8"),
    };
    if fmu_type != FMI2_COSIMULATION {
        return refuse(
            &logger,
            &format!(
                "fmuType = {fmu_type}: this FMU implements Co-Simulation only \
                 (fmi2CoSimulation = {FMI2_COSIMULATION})"
            ),
        );
    }
    let guid = match optional_text(guid) {
        Ok(Some(g)) => g,
        Ok(None) => return refuse(&logger, "fmuGUID is NULL"),
        Err(()) => return refuse(&logger, "fmuGUID is not valid UTF-8"),
    };
    match optional_text(resources) {
        Ok(Some(r)) if !r.is_empty() && !r.starts_with("file:") => {
            return refuse(
                &logger,
                &format!("fmuResourceLocation '{r}' is not a file URI (file:///...)"),
            );
        }
        Err(()) => return refuse(&logger, "fmuResourceLocation is not valid UTF-8"),
        _ => {}
    }
    match models::instantiate(guid, instance_name, Box::new(logger), logging_on != 0) {
        Ok(fmu) => Box::into_raw(Box::new(Component {
            fmu,
            strings: Vec::new(),
        })) as fmi2Component,
        Err(logger) => {
            let known: Vec<String> = models::identities()
                .iter()
                .map(|(id, g)| format!("{id} {g}"))
                .collect();
            logger.log(
                LogStatus::Error,
                "logStatusError",
                &format!(
                    "fmi2Instantiate: fmuGUID {guid} is not one of this binary's models ({}); \
                     the modelDescription.xml does not belong to this binary",
                    known.join(", ")
                ),
            );
            ptr::null_mut()
        }
    }
}

/// # Safety
/// `c` is NULL or a live component, not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a live component from fmi2Instantiate, which the host gives up here.
    let mut comp = unsafe { Box::from_raw(c as *mut Component) };
    let freed = catch_unwind(AssertUnwindSafe(move || {
        comp.fmu.free_instance();
        drop(comp);
    }));
    if let Err(payload) = freed {
        eprintln!(
            "fmi2FreeInstance: internal error: {}",
            panic_text(payload.as_ref())
        );
    }
}

// ---------------------------------------------------------------------------
// Initialization, termination and reset
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_component(c, Function::SetupExperiment, |comp| {
        comp.fmu
            .setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime))
    })
}

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::EnterInitializationMode, |comp| {
        comp.fmu.enter_initialization_mode()
    })
}

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::ExitInitializationMode, |comp| {
        comp.fmu.exit_initialization_mode()
    })
}

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::Terminate, |comp| comp.fmu.terminate())
}

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::Reset, |comp| comp.fmu.reset())
}

// ---------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetReal;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let out = output(fmu, f, "value", value, nvr)?;
        fmu.get_real(vrs, out)
    })
}

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let f = Function::GetInteger;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let out = output(fmu, f, "value", value, nvr)?;
        fmu.get_integer(vrs, out)
    })
}

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let f = Function::GetBoolean;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let out = output(fmu, f, "value", value, nvr)?;
        fmu.get_boolean(vrs, out)
    })
}

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements. The strings
/// returned stay valid until the next fmi2GetString on this instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let f = Function::GetString;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let out = output(fmu, f, "value", value, nvr)?;
        let mut texts = Vec::with_capacity(nvr);
        let status = fmu.get_string(vrs, &mut texts)?;
        comp.strings = texts.iter().map(|t| c_text(t)).collect();
        for (o, s) in out.iter_mut().zip(&comp.strings) {
            *o = s.as_ptr();
        }
        Ok(status)
    })
}

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    let f = Function::SetReal;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let values = input(fmu, f, "value", value, nvr)?;
        fmu.set_real(vrs, values)
    })
}

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    let f = Function::SetInteger;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let values = input(fmu, f, "value", value, nvr)?;
        fmu.set_integer(vrs, values)
    })
}

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    let f = Function::SetBoolean;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let values = input(fmu, f, "value", value, nvr)?;
        fmu.set_boolean(vrs, values)
    })
}

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let f = Function::SetString;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "vr", vr, nvr)?;
        let pointers = input(fmu, f, "value", value, nvr)?;
        let mut texts = Vec::with_capacity(nvr);
        for (i, &p) in pointers.iter().enumerate() {
            texts.push(text_in(fmu, f, &format!("value[{i}]"), p)?);
        }
        fmu.set_string(vrs, &texts)
    })
}

// ---------------------------------------------------------------------------
// FMU states
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is a live component; `state` points to NULL or to a state of this model.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let f = Function::GetFMUstate;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let slot = output(fmu, f, "FMUstate", state, 1)?;
        if slot[0].is_null() {
            let snapshot: StateHandle = fmu.get_state()?;
            slot[0] = Box::into_raw(Box::new(snapshot)) as fmi2FMUstate;
            Ok(Fmi2Res::Ok)
        } else {
            // SAFETY: a non-NULL *FMUstate is a state returned before and not
            // freed (the standard's rule for reusing it).
            let handle = unsafe { &mut *(slot[0] as *mut StateHandle) };
            fmu.update_state(handle.as_mut())
        }
    })
}

/// # Safety
/// `c` is a live component; `state` is a live state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    let f = Function::SetFMUstate;
    with_component(c, f, |comp| {
        if state.is_null() {
            return Err(comp.fmu.fail(f, "FMUstate is NULL"));
        }
        // SAFETY: a live state returned by fmi2GetFMUstate or fmi2DeSerializeFMUstate.
        let handle = unsafe { &*(state as *const StateHandle) };
        comp.fmu.set_state(handle.as_ref())
    })
}

/// # Safety
/// `c` is a live component; `state` points to NULL or a live state, which is freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Function::FreeFMUstate;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let slot = output(fmu, f, "FMUstate", state, 1)?;
        if slot[0].is_null() {
            return Ok(Fmi2Res::Ok);
        }
        // SAFETY: a live state made by this library, given up by the host here.
        drop(unsafe { Box::from_raw(slot[0] as *mut StateHandle) });
        slot[0] = ptr::null_mut();
        fmu.free_state()
    })
}

/// The serialized bytes of the state behind `state`.
fn serialized(fmu: &mut dyn Fmu, f: Function, state: fmi2FMUstate) -> Result<Vec<u8>, Fmi2Error> {
    if state.is_null() {
        return Err(fmu.fail(f, "FMUstate is NULL"));
    }
    // SAFETY: a live state returned by fmi2GetFMUstate or fmi2DeSerializeFMUstate.
    let handle = unsafe { &*(state as *const StateHandle) };
    fmu.serialize_state(f, handle.as_ref())
}

/// # Safety
/// `c` is a live component; `state` is a live state; `size` points to a `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let f = Function::SerializedFMUstateSize;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let bytes = serialized(fmu, f, state)?;
        write(fmu, f, "size", size, bytes.len())
    })
}

/// # Safety
/// `c` is a live component; `state` is a live state; `buffer` holds `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let f = Function::SerializeFMUstate;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let bytes = serialized(fmu, f, state)?;
        if size < bytes.len() {
            return Err(fmu.fail(
                f,
                &format!(
                    "size = {size} is less than the {} bytes of the state \
                     (fmi2SerializedFMUstateSize gives it)",
                    bytes.len()
                ),
            ));
        }
        let out = output(fmu, f, "serializedState", buffer, bytes.len())?;
        for (o, &b) in out.iter_mut().zip(&bytes) {
            *o = b as fmi2Byte;
        }
        Ok(Fmi2Res::Ok)
    })
}

/// # Safety
/// `c` is a live component; `buffer` holds `size` bytes; `state` points to a
/// writable `fmi2FMUstate`, which receives a new state (its old value is not read).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Function::DeSerializeFMUstate;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let bytes: Vec<u8> = input(fmu, f, "serializedState", buffer, size)?
            .iter()
            .map(|&b| b as u8)
            .collect();
        let slot = output(fmu, f, "FMUstate", state, 1)?;
        let snapshot: StateHandle = fmu.deserialize_state(&bytes)?;
        slot[0] = Box::into_raw(Box::new(snapshot)) as fmi2FMUstate;
        Ok(Fmi2Res::Ok)
    })
}

// ---------------------------------------------------------------------------
// Functions this FMU does not provide
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetDirectionalDerivative;
    with_component(c, f, |comp| {
        comp.fmu
            .unsupported(f, "providesDirectionalDerivative is false")
    })
}

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    let f = Function::SetRealInputDerivatives;
    with_component(c, f, |comp| {
        comp.fmu.unsupported(f, "canInterpolateInputs is false")
    })
}

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetRealOutputDerivatives;
    with_component(c, f, |comp| {
        comp.fmu.unsupported(f, "maxOutputDerivativeOrder is 0")
    })
}

// ---------------------------------------------------------------------------
// Simulating the slave
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_component(c, Function::DoStep, |comp| {
        comp.fmu
            .do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    let f = Function::CancelStep;
    with_component(c, f, |comp| {
        comp.fmu.unsupported(f, "canRunAsynchronuously is false")
    })
}

/// # Safety
/// `c` is a live component; `value` points to writable storage.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    let f = Function::GetStatus;
    with_component(c, f, |comp| {
        comp.fmu.unavailable_status(f, StatusKind::from_code(s))
    })
}

/// # Safety
/// `c` is a live component; `value` points to writable storage.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetRealStatus;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let Some(kind) = StatusKind::from_code(s) else {
            return fmu.unavailable_status(f, None);
        };
        let time = fmu.real_status(kind)?;
        write(fmu, f, "value", value, time)
    })
}

/// # Safety
/// `c` is a live component; `value` points to writable storage.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    let f = Function::GetIntegerStatus;
    with_component(c, f, |comp| {
        comp.fmu.unavailable_status(f, StatusKind::from_code(s))
    })
}

/// # Safety
/// `c` is a live component; `value` points to writable storage.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let f = Function::GetBooleanStatus;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let Some(kind) = StatusKind::from_code(s) else {
            return fmu.unavailable_status(f, None);
        };
        let terminated = fmu.boolean_status(kind)?;
        write(fmu, f, "value", value, fmi2Boolean::from(terminated))
    })
}

/// # Safety
/// `c` is a live component; `value` points to writable storage.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    let f = Function::GetStringStatus;
    with_component(c, f, |comp| {
        comp.fmu.unavailable_status(f, StatusKind::from_code(s))
    })
}
