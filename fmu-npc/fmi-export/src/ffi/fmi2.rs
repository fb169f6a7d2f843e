//! The FMI 2.0 C interface: all 34 common and co-simulation functions, and
//! every `unsafe` block of the crate.
//!
//! Each function checks its pointers, turns them into safe slices and strings,
//! and hands over to the instance; a panic is caught here, logged, and turns
//! the instance fatal. The functions here have the C signatures but Rust
//! linkage: the crate that lists the models exports them as C symbols with
//! [`export_fmi2!`](crate::export_fmi2), which checks every signature
//! against the shared types of `fmi_abi::fmi2`.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::{
    Refuse, StateNames, c_text, guarded, input, optional_text, output, panic_text, text_in, write,
};
use crate::fmi2::instance::Fmu;
use crate::fmi2::resource_folder;
use crate::fmi2::state_machine::{Function, StatusKind};
use crate::log::Logger;
use crate::model::{Environment, Standard};
use crate::registry::{self, ModelEntry};
use fmi_abi::fmi2::*;
use fmi_abi::{Fmi2Error, Fmi2Result, LogStatus};
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

/// The host's logger callback, or standard error when the host gave none.
#[derive(Clone)]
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

/// Runs `body` on the component behind `c`, catching panics.
fn with_component(
    c: fmi2Component,
    f: Function,
    body: impl FnOnce(&mut Component) -> Fmi2Result,
) -> fmi2Status {
    guarded(
        c,
        || f.name(),
        body,
        |comp: &mut Component, text| comp.fmu.panicked(f, text),
    )
}

impl Refuse<Function> for dyn Fmu {
    fn refuse(&mut self, f: Function, message: &str) -> Fmi2Error {
        self.fail(f, message)
    }
}

// ---------------------------------------------------------------------------
// Inquire version numbers and set debug logging
// ---------------------------------------------------------------------------

pub fn fmi2GetTypesPlatform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

pub fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

/// # Safety
/// `c` is a live component; `categories` holds `n` C strings.
pub unsafe fn fmi2SetDebugLogging(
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

/// fmi2Instantiate of one of `models`, chosen by the GUID.
///
/// # Safety
/// Strings are NULL or NUL-terminated; `functions` is NULL or a valid struct.
#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi2Instantiate(
    models: &[ModelEntry],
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
            models,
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

fn instantiate(
    models: &[ModelEntry],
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
    let resources = match optional_text(resources) {
        Ok(Some(uri)) => match resource_folder(uri) {
            Ok(folder) => folder,
            Err(why) => {
                return refuse(&logger, &format!("fmuResourceLocation '{uri}' {why}"));
            }
        },
        Ok(None) => None,
        Err(()) => return refuse(&logger, "fmuResourceLocation is not valid UTF-8"),
    };
    let (model, variant) = match registry::find(models, Standard::Fmi2, guid, resources.as_deref())
    {
        Ok(found) => found,
        Err(message) => return refuse(&logger, &message),
    };
    let environment = Environment { resources };
    let made = (model.instantiate_fmi2)(
        instance_name,
        Box::new(logger.clone()),
        logging_on != 0,
        environment,
        &variant,
    );
    match made {
        Ok(fmu) => Box::into_raw(Box::new(Component {
            fmu,
            strings: Vec::new(),
        })) as fmi2Component,
        Err(e) => refuse(&logger, &e.to_string()),
    }
}

/// # Safety
/// `c` is NULL or a live component, not used afterwards.
pub unsafe fn fmi2FreeInstance(c: fmi2Component) {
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
pub unsafe fn fmi2SetupExperiment(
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
pub unsafe fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::EnterInitializationMode, |comp| {
        comp.fmu.enter_initialization_mode()
    })
}

/// # Safety
/// `c` is a live component.
pub unsafe fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::ExitInitializationMode, |comp| {
        comp.fmu.exit_initialization_mode()
    })
}

/// # Safety
/// `c` is a live component.
pub unsafe fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::Terminate, |comp| comp.fmu.terminate())
}

/// # Safety
/// `c` is a live component.
pub unsafe fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_component(c, Function::Reset, |comp| comp.fmu.reset())
}

// ---------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` elements.
pub unsafe fn fmi2GetReal(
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
pub unsafe fn fmi2GetInteger(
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
pub unsafe fn fmi2GetBoolean(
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
pub unsafe fn fmi2GetString(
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
pub unsafe fn fmi2SetReal(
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
pub unsafe fn fmi2SetInteger(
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
pub unsafe fn fmi2SetBoolean(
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
pub unsafe fn fmi2SetString(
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

/// How the FMI 2.0 FMU-state functions name their arguments.
const STATE_NAMES: StateNames = StateNames {
    state: "FMUstate",
    size_function: "fmi2SerializedFMUstateSize",
};

super::states_of!(
    crate::fmi2::instance::Fmu,
    crate::fmi2::state_machine::Function
);

/// # Safety
/// `c` is a live component; `state` points to NULL or to a state of this model.
pub unsafe fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let f = Function::GetFMUstate;
    with_component(c, f, |comp| {
        super::get_fmu_state(comp.fmu.as_mut(), f, &STATE_NAMES, state)
    })
}

/// # Safety
/// `c` is a live component; `state` is a live state.
pub unsafe fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    let f = Function::SetFMUstate;
    with_component(c, f, |comp| {
        super::set_fmu_state(comp.fmu.as_mut(), f, &STATE_NAMES, state)
    })
}

/// # Safety
/// `c` is a live component; `state` points to NULL or to a live state.
pub unsafe fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let f = Function::FreeFMUstate;
    with_component(c, f, |comp| {
        super::free_fmu_state(comp.fmu.as_mut(), f, &STATE_NAMES, state)
    })
}

/// # Safety
/// `c` is a live component; `state` is a live state.
pub unsafe fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let f = Function::SerializedFMUstateSize;
    with_component(c, f, |comp| {
        super::serialized_size(comp.fmu.as_mut(), f, &STATE_NAMES, state, size)
    })
}

/// # Safety
/// `c` is a live component; `state` is a live state; `buffer` has room for
/// `size` bytes.
pub unsafe fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let f = Function::SerializeFMUstate;
    // fmi2Byte is a C char: the bytes are the same.
    let buffer = buffer as *mut u8;
    with_component(c, f, |comp| {
        super::serialize(comp.fmu.as_mut(), f, &STATE_NAMES, state, buffer, size)
    })
}

/// # Safety
/// `c` is a live component; `buffer` holds `size` bytes.
pub unsafe fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Function::DeSerializeFMUstate;
    let buffer = buffer as *const u8;
    with_component(c, f, |comp| {
        super::deserialize(comp.fmu.as_mut(), f, &STATE_NAMES, buffer, size, state)
    })
}

// ---------------------------------------------------------------------------
// Functions this FMU does not provide
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is a live component.
pub unsafe fn fmi2GetDirectionalDerivative(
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
pub unsafe fn fmi2SetRealInputDerivatives(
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
pub unsafe fn fmi2GetRealOutputDerivatives(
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
pub unsafe fn fmi2DoStep(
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
pub unsafe fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    let f = Function::CancelStep;
    with_component(c, f, |comp| {
        comp.fmu.unsupported(f, "canRunAsynchronuously is false")
    })
}

/// # Safety
/// `c` is a live component; `value` points to writable storage.
pub unsafe fn fmi2GetStatus(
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
pub unsafe fn fmi2GetRealStatus(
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
pub unsafe fn fmi2GetIntegerStatus(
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
pub unsafe fn fmi2GetBooleanStatus(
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
pub unsafe fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    let f = Function::GetStringStatus;
    with_component(c, f, |comp| {
        comp.fmu.unavailable_status(f, StatusKind::from_code(s))
    })
}

/// Exports the 34 functions of FMI 2.0 for Co-Simulation as C symbols of the
/// calling crate, instantiating from `$models` (a `[ModelEntry]`). Invoke it
/// once, in the crate's FFI module, which allows `unsafe_code`:
///
/// ```ignore
/// fmi_export::export_fmi2!(crate::MODELS);
/// ```
///
/// Each symbol forwards to the function of the same name in
/// [`fmi_export::ffi::fmi2`](self) and is checked at compile time against
/// the signature `fmi_abi::fmi2` gives it, which the importer uses too.
#[macro_export]
macro_rules! export_fmi2 {
    ($models:expr) => {
        $crate::export_fmi2! {@forward $models;
            fmi2SetDebugLogging / fmi2SetDebugLoggingTYPE (c: fmi2Component, on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status;
            fmi2FreeInstance / fmi2FreeInstanceTYPE (c: fmi2Component);
            fmi2SetupExperiment / fmi2SetupExperimentTYPE (c: fmi2Component, has_tolerance: fmi2Boolean, tolerance: fmi2Real, start: fmi2Real, has_stop: fmi2Boolean, stop: fmi2Real) -> fmi2Status;
            fmi2EnterInitializationMode / fmi2EnterInitializationModeTYPE (c: fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode / fmi2ExitInitializationModeTYPE (c: fmi2Component) -> fmi2Status;
            fmi2Terminate / fmi2TerminateTYPE (c: fmi2Component) -> fmi2Status;
            fmi2Reset / fmi2ResetTYPE (c: fmi2Component) -> fmi2Status;
            fmi2GetReal / fmi2GetRealTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetInteger / fmi2GetIntegerTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBoolean / fmi2GetBooleanTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetString / fmi2GetStringTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2String) -> fmi2Status;
            fmi2SetReal / fmi2SetRealTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Real) -> fmi2Status;
            fmi2SetInteger / fmi2SetIntegerTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Integer) -> fmi2Status;
            fmi2SetBoolean / fmi2SetBooleanTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Boolean) -> fmi2Status;
            fmi2SetString / fmi2SetStringTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2String) -> fmi2Status;
            fmi2GetFMUstate / fmi2GetFMUstateTYPE (c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate / fmi2SetFMUstateTYPE (c: fmi2Component, state: fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate / fmi2FreeFMUstateTYPE (c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize / fmi2SerializedFMUstateSizeTYPE (c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status;
            fmi2SerializeFMUstate / fmi2SerializeFMUstateTYPE (c: fmi2Component, state: fmi2FMUstate, buffer: *mut fmi2Byte, size: usize) -> fmi2Status;
            fmi2DeSerializeFMUstate / fmi2DeSerializeFMUstateTYPE (c: fmi2Component, buffer: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2GetDirectionalDerivative / fmi2GetDirectionalDerivativeTYPE (c: fmi2Component, unknowns: *const fmi2ValueReference, n_unknowns: usize, knowns: *const fmi2ValueReference, n_knowns: usize, dv_known: *const fmi2Real, dv_unknown: *mut fmi2Real) -> fmi2Status;
            fmi2SetRealInputDerivatives / fmi2SetRealInputDerivativesTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status;
            fmi2GetRealOutputDerivatives / fmi2GetRealOutputDerivativesTYPE (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, value: *mut fmi2Real) -> fmi2Status;
            fmi2DoStep / fmi2DoStepTYPE (c: fmi2Component, time: fmi2Real, h: fmi2Real, no_prior_state: fmi2Boolean) -> fmi2Status;
            fmi2CancelStep / fmi2CancelStepTYPE (c: fmi2Component) -> fmi2Status;
            fmi2GetStatus / fmi2GetStatusTYPE (c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus / fmi2GetRealStatusTYPE (c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus / fmi2GetIntegerStatusTYPE (c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBooleanStatus / fmi2GetBooleanStatusTYPE (c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetStringStatus / fmi2GetStringStatusTYPE (c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status;
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            $crate::ffi::fmi2::fmi2GetTypesPlatform()
        }
        const _: $crate::abi::fmi2GetTypesPlatformTYPE = fmi2GetTypesPlatform;

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            $crate::ffi::fmi2::fmi2GetVersion()
        }
        const _: $crate::abi::fmi2GetVersionTYPE = fmi2GetVersion;

        /// # Safety
        /// As `fmi2Instantiate` in the FMI 2.0 standard.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Instantiate(
            name: $crate::abi::fmi2String,
            fmu_type: $crate::abi::fmi2Type,
            guid: $crate::abi::fmi2String,
            resources: $crate::abi::fmi2String,
            functions: *const $crate::abi::fmi2CallbackFunctions,
            visible: $crate::abi::fmi2Boolean,
            logging_on: $crate::abi::fmi2Boolean,
        ) -> $crate::abi::fmi2Component {
            let models: &[$crate::ModelEntry] = &$models;
            // SAFETY: the arguments are passed on unchanged; the host's duties
            // for them are those of fmi2Instantiate.
            unsafe {
                $crate::ffi::fmi2::fmi2Instantiate(
                    models, name, fmu_type, guid, resources, functions, visible, logging_on,
                )
            }
        }
        const _: $crate::abi::fmi2InstantiateTYPE = fmi2Instantiate;
    };
    (@forward $models:expr; $($name:ident / $signature:ident ($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        use $crate::abi::*;
        $(
            /// # Safety
            #[doc = concat!("As `", stringify!($name), "` in the FMI 2.0 standard.")]
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                // SAFETY: the arguments are passed on unchanged; the host's
                // duties for them are those of the function in the standard.
                unsafe { $crate::ffi::fmi2::$name($($arg),*) }
            }
            const _: $signature = $name;
        )*
    };
}
