//! The FMI 3.0 C interface: all 75 functions. Those of Co-Simulation drive
//! the FMI 3.0 instance; those of the interfaces and capabilities these FMUs
//! do not declare (Model Exchange, Scheduled Execution, event mode, clocks,
//! structural parameters, derivatives) answer fmi3Error with the reason.
//! The functions here have the C signatures but Rust linkage: the crate that
//! lists the models exports them as C symbols with
//! [`export_fmi3!`](crate::export_fmi3), which checks every signature
//! against `fmi_abi::fmi3`.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use super::{
    Refuse, StateNames, c_text, guarded, input, optional_text, output, panic_text, text_in, write,
};
use crate::fmi3::{Fmu, Function};
use crate::log::Logger;
use crate::model::{Environment, Standard};
use crate::registry::{self, ModelEntry};
use fmi_abi::fmi3::*;
use fmi_abi::{Fmi2Error, Fmi2Result, LogStatus};
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::ptr;

/// The host's log callback, or standard error when the host gave none.
#[derive(Clone)]
struct HostLogger {
    callback: Option<fmi3LogMessageCallback>,
    environment: fmi3InstanceEnvironment,
    instance: String,
}

// SAFETY: the environment pointer is never dereferenced by the FMU; it is only
// handed back to the host's callback, which the standard lets the FMU call
// from whichever thread the host calls the FMU on.
unsafe impl Send for HostLogger {}

impl Logger for HostLogger {
    fn log(&self, status: LogStatus, category: &str, message: &str) {
        match self.callback {
            Some(callback) => {
                // FMI 3.0 passes no instance name: the message starts with it.
                let category = c_text(category);
                let message = c_text(&format!("{}: {message}", self.instance));
                // SAFETY: the callback is the host's fmi3LogMessageCallback;
                // both strings are NUL-terminated and outlive the call.
                unsafe {
                    callback(
                        self.environment,
                        status.code(),
                        category.as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            None => eprintln!("{} [{category}] {status:?}: {message}", self.instance),
        }
    }
}

/// What an `fmi3Instance` points to.
struct Component {
    fmu: Box<dyn Fmu>,
    /// Strings returned by the last fmi3GetString, valid until the next call.
    strings: Vec<CString>,
}

impl Refuse<Function> for dyn Fmu {
    fn refuse(&mut self, f: Function, message: &str) -> Fmi2Error {
        self.fail(f, message)
    }
}

/// Runs `body` on the component behind `c`, catching panics.
fn with_component(
    c: fmi3Instance,
    f: Function,
    body: impl FnOnce(&mut Component) -> Fmi2Result,
) -> fmi3Status {
    guarded(
        c,
        || f.name(),
        body,
        |comp: &mut Component, text| comp.fmu.panicked(f, text),
    )
}

pub fn fmi3GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

/// # Safety
/// `c` is a live instance; `categories` holds `n` C strings.
pub unsafe fn fmi3SetDebugLogging(
    c: fmi3Instance,
    loggingOn: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    let f = Function::SetDebugLogging;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let pointers = input(fmu, f, "categories", categories, n)?;
        let mut names = Vec::with_capacity(n);
        for (i, &p) in pointers.iter().enumerate() {
            names.push(text_in(fmu, f, &format!("categories[{i}]"), p)?);
        }
        fmu.set_debug_logging(loggingOn, &names)
    })
}

/// Logs why an instantiation is refused and returns NULL.
fn refuse_instance(logger: &HostLogger, function: &str, message: &str) -> fmi3Instance {
    let message = format!("{function}: {message}");
    logger.log(LogStatus::Error, "logStatusError", &message);
    ptr::null_mut()
}

/// The logger of an instantiation: the host's callback and environment.
fn host_logger(
    name: fmi3String,
    environment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> HostLogger {
    let instance = optional_text(name).ok().flatten().unwrap_or("?");
    HostLogger {
        callback: logMessage,
        environment,
        instance: instance.to_string(),
    }
}

/// # Safety
/// Strings are NULL or NUL-terminated.
pub unsafe fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    let logger = host_logger(instanceName, instanceEnvironment, logMessage);
    let why = "this FMU implements Co-Simulation only (it has no <ModelExchange> interface)";
    refuse_instance(&logger, "fmi3InstantiateModelExchange", why)
}

/// # Safety
/// Strings are NULL or NUL-terminated.
pub unsafe fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _clockUpdate: Option<fmi3ClockUpdateCallback>,
    _lockPreemption: Option<fmi3LockPreemptionCallback>,
    _unlockPreemption: Option<fmi3UnlockPreemptionCallback>,
) -> fmi3Instance {
    let logger = host_logger(instanceName, instanceEnvironment, logMessage);
    let why = "this FMU implements Co-Simulation only (it has no <ScheduledExecution> interface)";
    refuse_instance(&logger, "fmi3InstantiateScheduledExecution", why)
}

/// fmi3InstantiateCoSimulation of one of `models`, chosen by the token.
///
/// # Safety
/// Strings are NULL or NUL-terminated; `required` holds `n_required` value
/// references.
pub unsafe fn fmi3InstantiateCoSimulation(
    models: &[ModelEntry],
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    _eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    let logger = host_logger(instanceName, instanceEnvironment, logMessage);
    let made = catch_unwind(AssertUnwindSafe(|| {
        instantiate(
            models,
            &logger,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            nRequiredIntermediateVariables,
        )
    }));
    made.unwrap_or_else(|payload| {
        let why = format!("internal error: {}", panic_text(payload.as_ref()));
        refuse_instance(&logger, "fmi3InstantiateCoSimulation", &why)
    })
}

fn instantiate(
    models: &[ModelEntry],
    logger: &HostLogger,
    name: fmi3String,
    token: fmi3String,
    resources: fmi3String,
    logging_on: fmi3Boolean,
    n_required: usize,
) -> fmi3Instance {
    let refuse = |message: &str| refuse_instance(logger, "fmi3InstantiateCoSimulation", message);
    let name = match optional_text(name) {
        Ok(Some(n)) if !n.is_empty() => n,
        Ok(Some(_)) => return refuse("instanceName is empty"),
        Ok(None) => return refuse("instanceName is NULL"),
        Err(()) => return refuse("instanceName is not valid UTF-8"),
    };
    let token = match optional_text(token) {
        Ok(Some(t)) => t,
        Ok(None) => return refuse("instantiationToken is NULL"),
        Err(()) => return refuse("instantiationToken is not valid UTF-8"),
    };
    // FMI 3.0 passes the resources folder as a native path (FMI 2.0: a URI).
    let resources = match optional_text(resources) {
        Ok(Some("")) | Ok(None) => None,
        Ok(Some(path)) => Some(PathBuf::from(path)),
        Err(()) => return refuse("resourcePath is not valid UTF-8"),
    };
    if n_required > 0 {
        return refuse(&format!(
            "nRequiredIntermediateVariables = {n_required}: this FMU provides no intermediate \
             update (providesIntermediateUpdate is false), so it can require none"
        ));
    }
    let (model, variant) = match registry::find(models, Standard::Fmi3, token, resources.as_deref())
    {
        Ok(found) => found,
        Err(message) => return refuse(&message),
    };
    let environment = Environment { resources };
    let made = (model.instantiate_fmi3)(
        name,
        Box::new(logger.clone()),
        logging_on,
        environment,
        &variant,
    );
    match made {
        Ok(fmu) => Box::into_raw(Box::new(Component {
            fmu,
            strings: Vec::new(),
        })) as fmi3Instance,
        Err(e) => refuse(&e.to_string()),
    }
}

/// # Safety
/// `c` is NULL or a live instance, not used afterwards.
pub unsafe fn fmi3FreeInstance(c: fmi3Instance) {
    if c.is_null() {
        return;
    }
    // SAFETY: a live instance from fmi3InstantiateCoSimulation, which the
    // host gives up here.
    let mut comp = unsafe { Box::from_raw(c as *mut Component) };
    let freed = catch_unwind(AssertUnwindSafe(move || {
        comp.fmu.free_instance();
        drop(comp);
    }));
    if let Err(payload) = freed {
        let text = panic_text(payload.as_ref());
        eprintln!("fmi3FreeInstance: internal error: {text}");
    }
}

/// # Safety
/// `c` is a live instance.
pub unsafe fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    with_component(c, Function::EnterInitializationMode, |comp| {
        let stop = stopTimeDefined.then_some(stopTime);
        comp.fmu.enter_initialization_mode(startTime, stop)
    })
}

/// # Safety
/// `c` is a live instance.
pub unsafe fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    with_component(c, Function::ExitInitializationMode, |comp| {
        comp.fmu.exit_initialization_mode()
    })
}

/// # Safety
/// `c` is a live instance.
pub unsafe fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    with_component(c, Function::Terminate, |comp| comp.fmu.terminate())
}

/// # Safety
/// `c` is a live instance.
pub unsafe fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    with_component(c, Function::Reset, |comp| comp.fmu.reset())
}

/// Defines a getter and a setter that hand the checked slices to the
/// instance's methods.
macro_rules! accessors {
    ($($get:ident = $get_f:ident / $set:ident = $set_f:ident: $value:ty => $getter:ident, $setter:ident;)*) => {$(
        /// # Safety
        /// `c` is a live instance; `vr` holds `nvr` value references and
        /// `values` `nValues` values.
        pub unsafe fn $get(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *mut $value,
            nValues: usize,
        ) -> fmi3Status {
            let f = Function::$get_f;
            with_component(c, f, |comp| {
                let fmu = comp.fmu.as_mut();
                let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
                let out = output(fmu, f, "values", values, nValues)?;
                fmu.$getter(vrs, out)
            })
        }

        /// # Safety
        /// `c` is a live instance; `vr` holds `nvr` value references and
        /// `values` `nValues` values.
        pub unsafe fn $set(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *const $value,
            nValues: usize,
        ) -> fmi3Status {
            let f = Function::$set_f;
            with_component(c, f, |comp| {
                let fmu = comp.fmu.as_mut();
                let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
                let values = input(fmu, f, "values", values, nValues)?;
                fmu.$setter(vrs, values)
            })
        }
    )*};
}

accessors! {
    fmi3GetFloat64 = GetFloat64 / fmi3SetFloat64 = SetFloat64: fmi3Float64 => get_float64, set_float64;
    fmi3GetInt32 = GetInt32 / fmi3SetInt32 = SetInt32: fmi3Int32 => get_int32, set_int32;
    fmi3GetBoolean = GetBoolean / fmi3SetBoolean = SetBoolean: fmi3Boolean => get_boolean, set_boolean;
}

/// Defines the getters and setters of a type no variable of these FMUs has:
/// their value references are checked, and any is an error naming it.
macro_rules! typeless {
    ($($get:ident = $get_f:ident / $set:ident = $set_f:ident: $value:ty, $name:literal;)*) => {$(
        /// # Safety
        /// `c` is a live instance; `vr` holds `nvr` value references.
        pub unsafe fn $get(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *mut $value,
            _nValues: usize,
        ) -> fmi3Status {
            let f = Function::$get_f;
            with_component(c, f, |comp| {
                let fmu = comp.fmu.as_mut();
                let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
                fmu.typeless(f, $name, vrs)
            })
        }

        /// # Safety
        /// `c` is a live instance; `vr` holds `nvr` value references.
        pub unsafe fn $set(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *const $value,
            _nValues: usize,
        ) -> fmi3Status {
            let f = Function::$set_f;
            with_component(c, f, |comp| {
                let fmu = comp.fmu.as_mut();
                let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
                fmu.typeless(f, $name, vrs)
            })
        }
    )*};
}

typeless! {
    fmi3GetFloat32 = GetFloat32 / fmi3SetFloat32 = SetFloat32: fmi3Float32, "Float32";
    fmi3GetInt8 = GetInt8 / fmi3SetInt8 = SetInt8: fmi3Int8, "Int8";
    fmi3GetUInt8 = GetUInt8 / fmi3SetUInt8 = SetUInt8: fmi3UInt8, "UInt8";
    fmi3GetInt16 = GetInt16 / fmi3SetInt16 = SetInt16: fmi3Int16, "Int16";
    fmi3GetUInt16 = GetUInt16 / fmi3SetUInt16 = SetUInt16: fmi3UInt16, "UInt16";
    fmi3GetUInt32 = GetUInt32 / fmi3SetUInt32 = SetUInt32: fmi3UInt32, "UInt32";
    fmi3GetInt64 = GetInt64 / fmi3SetInt64 = SetInt64: fmi3Int64, "Int64";
    fmi3GetUInt64 = GetUInt64 / fmi3SetUInt64 = SetUInt64: fmi3UInt64, "UInt64";
}

/// # Safety
/// `c` is a live instance; `vr` holds `nvr` value references and `values`
/// room for `nValues` strings.
pub unsafe fn fmi3GetString(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    let f = Function::GetString;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
        let out = output(fmu, f, "values", values, nValues)?;
        let mut texts = Vec::with_capacity(nValues);
        let status = fmu.get_string(vrs, nValues, &mut texts)?;
        comp.strings = texts.iter().map(|t| c_text(t)).collect();
        for (o, s) in out.iter_mut().zip(&comp.strings) {
            *o = s.as_ptr();
        }
        Ok(status)
    })
}

/// # Safety
/// `c` is a live instance; `vr` holds `nvr` value references and `values`
/// `nValues` C strings.
pub unsafe fn fmi3SetString(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    let f = Function::SetString;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
        let pointers = input(fmu, f, "values", values, nValues)?;
        let mut texts = Vec::with_capacity(nValues);
        for (i, &p) in pointers.iter().enumerate() {
            texts.push(text_in(fmu, f, &format!("values[{i}]"), p)?);
        }
        fmu.set_string(vrs, &texts)
    })
}

/// # Safety
/// `c` is a live instance; `vr` holds `nvr` value references.
pub unsafe fn fmi3GetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _valueSizes: *mut usize,
    _values: *mut fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    let f = Function::GetBinary;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
        fmu.typeless(f, "Binary", vrs)
    })
}

/// # Safety
/// `c` is a live instance; `vr` holds `nvr` value references.
pub unsafe fn fmi3SetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _valueSizes: *const usize,
    _values: *const fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    let f = Function::SetBinary;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
        fmu.typeless(f, "Binary", vrs)
    })
}

/// # Safety
/// `c` is a live instance; `vr` holds `nvr` value references.
pub unsafe fn fmi3GetClock(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    let f = Function::GetClock;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
        fmu.typeless(f, "Clock", vrs)
    })
}

/// # Safety
/// `c` is a live instance; `vr` holds `nvr` value references.
pub unsafe fn fmi3SetClock(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    let f = Function::SetClock;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        let vrs = input(fmu, f, "valueReferences", vr, nvr)?;
        fmu.typeless(f, "Clock", vrs)
    })
}

/// How the FMI 3.0 FMU-state functions name their arguments.
const STATE_NAMES: StateNames = StateNames {
    state: "FMUState",
    size_function: "fmi3SerializedFMUStateSize",
};

super::states_of!(crate::fmi3::Fmu, crate::fmi3::Function);

/// # Safety
/// `c` is a live instance; `state` points to NULL or a live state.
pub unsafe fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    let f = Function::GetFMUState;
    with_component(c, f, |comp| {
        super::get_fmu_state(comp.fmu.as_mut(), f, &STATE_NAMES, state)
    })
}

/// # Safety
/// `c` is a live instance; `state` a live state.
pub unsafe fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    let f = Function::SetFMUState;
    with_component(c, f, |comp| {
        super::set_fmu_state(comp.fmu.as_mut(), f, &STATE_NAMES, state)
    })
}

/// # Safety
/// `c` is a live instance; `state` points to NULL or a live state.
pub unsafe fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    let f = Function::FreeFMUState;
    with_component(c, f, |comp| {
        super::free_fmu_state(comp.fmu.as_mut(), f, &STATE_NAMES, state)
    })
}

/// # Safety
/// `c` is a live instance; `state` a live state.
pub unsafe fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    let f = Function::SerializedFMUStateSize;
    with_component(c, f, |comp| {
        super::serialized_size(comp.fmu.as_mut(), f, &STATE_NAMES, state, size)
    })
}

/// # Safety
/// `c` is a live instance; `state` a live state; `buffer` has room for
/// `size` bytes.
pub unsafe fn fmi3SerializeFMUState(
    c: fmi3Instance,
    state: fmi3FMUState,
    buffer: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    let f = Function::SerializeFMUState;
    with_component(c, f, |comp| {
        super::serialize(comp.fmu.as_mut(), f, &STATE_NAMES, state, buffer, size)
    })
}

/// # Safety
/// `c` is a live instance; `buffer` holds `size` bytes.
pub unsafe fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    buffer: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    let f = Function::DeserializeFMUState;
    with_component(c, f, |comp| {
        super::deserialize(comp.fmu.as_mut(), f, &STATE_NAMES, buffer, size, state)
    })
}

/// # Safety
/// `c` is a live instance; the four flags point to room for one value each.
pub unsafe fn fmi3DoStep(
    c: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let f = Function::DoStep;
    with_component(c, f, |comp| {
        let fmu = comp.fmu.as_mut();
        // Checked before the step, so that a refused call changes nothing.
        output(fmu, f, "eventHandlingNeeded", eventHandlingNeeded, 1)?;
        output(fmu, f, "terminateSimulation", terminateSimulation, 1)?;
        output(fmu, f, "earlyReturn", earlyReturn, 1)?;
        output(fmu, f, "lastSuccessfulTime", lastSuccessfulTime, 1)?;
        let time = fmu.do_step(currentCommunicationPoint, communicationStepSize)?;
        write(fmu, f, "eventHandlingNeeded", eventHandlingNeeded, false)?;
        write(fmu, f, "terminateSimulation", terminateSimulation, false)?;
        write(fmu, f, "earlyReturn", earlyReturn, false)?;
        write(fmu, f, "lastSuccessfulTime", lastSuccessfulTime, time)
    })
}

/// Defines functions this FMU does not provide: each is refused with the
/// reason [`Function::unsupported`] gives; no argument but the instance is
/// read.
macro_rules! unsupported {
    ($($name:ident => $function:ident ($($arg:ident: $ty:ty),*);)*) => {$(
        /// # Safety
        /// `c` is a live instance.
        pub unsafe fn $name(c: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            $(let _ = $arg;)*
            let f = Function::$function;
            with_component(c, f, |comp| comp.fmu.unsupported(f))
        }
    )*};
}

unsupported! {
    fmi3EnterEventMode => EnterEventMode();
    fmi3GetNumberOfVariableDependencies => GetNumberOfVariableDependencies(vr: fmi3ValueReference, n: *mut usize);
    fmi3GetVariableDependencies => GetVariableDependencies(
        dependent: fmi3ValueReference,
        element_indices_of_dependent: *mut usize,
        independents: *mut fmi3ValueReference,
        element_indices_of_independents: *mut usize,
        kinds: *mut fmi3DependencyKind,
        n: usize
    );
    fmi3GetDirectionalDerivative => GetDirectionalDerivative(
        unknowns: *const fmi3ValueReference, n_unknowns: usize,
        knowns: *const fmi3ValueReference, n_knowns: usize,
        seed: *const fmi3Float64, n_seed: usize,
        sensitivity: *mut fmi3Float64, n_sensitivity: usize
    );
    fmi3GetAdjointDerivative => GetAdjointDerivative(
        unknowns: *const fmi3ValueReference, n_unknowns: usize,
        knowns: *const fmi3ValueReference, n_knowns: usize,
        seed: *const fmi3Float64, n_seed: usize,
        sensitivity: *mut fmi3Float64, n_sensitivity: usize
    );
    fmi3EnterConfigurationMode => EnterConfigurationMode();
    fmi3ExitConfigurationMode => ExitConfigurationMode();
    fmi3GetIntervalDecimal => GetIntervalDecimal(
        vr: *const fmi3ValueReference, n: usize,
        intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier
    );
    fmi3GetIntervalFraction => GetIntervalFraction(
        vr: *const fmi3ValueReference, n: usize,
        counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64,
        qualifiers: *mut fmi3IntervalQualifier
    );
    fmi3GetShiftDecimal => GetShiftDecimal(vr: *const fmi3ValueReference, n: usize, shifts: *mut fmi3Float64);
    fmi3GetShiftFraction => GetShiftFraction(
        vr: *const fmi3ValueReference, n: usize,
        counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64
    );
    fmi3SetIntervalDecimal => SetIntervalDecimal(vr: *const fmi3ValueReference, n: usize, intervals: *const fmi3Float64);
    fmi3SetIntervalFraction => SetIntervalFraction(
        vr: *const fmi3ValueReference, n: usize,
        counters: *const fmi3UInt64, resolutions: *const fmi3UInt64
    );
    fmi3SetShiftDecimal => SetShiftDecimal(vr: *const fmi3ValueReference, n: usize, shifts: *const fmi3Float64);
    fmi3SetShiftFraction => SetShiftFraction(
        vr: *const fmi3ValueReference, n: usize,
        counters: *const fmi3UInt64, resolutions: *const fmi3UInt64
    );
    fmi3EvaluateDiscreteStates => EvaluateDiscreteStates();
    fmi3UpdateDiscreteStates => UpdateDiscreteStates(
        discrete_states_need_update: *mut fmi3Boolean,
        terminate_simulation: *mut fmi3Boolean,
        nominals_changed: *mut fmi3Boolean,
        values_changed: *mut fmi3Boolean,
        next_event_time_defined: *mut fmi3Boolean,
        next_event_time: *mut fmi3Float64
    );
    fmi3EnterContinuousTimeMode => EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep => CompletedIntegratorStep(
        no_prior_state: fmi3Boolean,
        enter_event_mode: *mut fmi3Boolean,
        terminate_simulation: *mut fmi3Boolean
    );
    fmi3SetTime => SetTime(time: fmi3Float64);
    fmi3SetContinuousStates => SetContinuousStates(x: *const fmi3Float64, n: usize);
    fmi3GetContinuousStateDerivatives => GetContinuousStateDerivatives(dx: *mut fmi3Float64, n: usize);
    fmi3GetEventIndicators => GetEventIndicators(indicators: *mut fmi3Float64, n: usize);
    fmi3GetContinuousStates => GetContinuousStates(x: *mut fmi3Float64, n: usize);
    fmi3GetNominalsOfContinuousStates => GetNominalsOfContinuousStates(nominals: *mut fmi3Float64, n: usize);
    fmi3GetNumberOfEventIndicators => GetNumberOfEventIndicators(n: *mut usize);
    fmi3GetNumberOfContinuousStates => GetNumberOfContinuousStates(n: *mut usize);
    fmi3EnterStepMode => EnterStepMode();
    fmi3GetOutputDerivatives => GetOutputDerivatives(
        vr: *const fmi3ValueReference, n: usize,
        orders: *const fmi3Int32, values: *mut fmi3Float64, n_values: usize
    );
    fmi3ActivateModelPartition => ActivateModelPartition(clock: fmi3ValueReference, time: fmi3Float64);
}

/// Exports the FMI 3.0 functions as C symbols from the crate that lists the
/// models, each checked against its `fmi_abi::fmi3` signature:
/// `fmi_export::export_fmi3!(MODELS);`
#[macro_export]
macro_rules! export_fmi3 {
    ($models:expr) => {
        $crate::export_fmi3! {@forward
            fmi3SetDebugLogging / fmi3SetDebugLoggingTYPE (a0: fmi3Instance, a1: fmi3Boolean, a2: usize, a3: *const fmi3String) -> fmi3Status;
            fmi3InstantiateModelExchange / fmi3InstantiateModelExchangeTYPE (a0: fmi3String, a1: fmi3String, a2: fmi3String, a3: fmi3Boolean, a4: fmi3Boolean, a5: fmi3InstanceEnvironment, a6: Option<fmi3LogMessageCallback>) -> fmi3Instance;
            fmi3InstantiateScheduledExecution / fmi3InstantiateScheduledExecutionTYPE (a0: fmi3String, a1: fmi3String, a2: fmi3String, a3: fmi3Boolean, a4: fmi3Boolean, a5: fmi3InstanceEnvironment, a6: Option<fmi3LogMessageCallback>, a7: Option<fmi3ClockUpdateCallback>, a8: Option<fmi3LockPreemptionCallback>, a9: Option<fmi3UnlockPreemptionCallback>) -> fmi3Instance;
            fmi3FreeInstance / fmi3FreeInstanceTYPE (a0: fmi3Instance);
            fmi3EnterInitializationMode / fmi3EnterInitializationModeTYPE (a0: fmi3Instance, a1: fmi3Boolean, a2: fmi3Float64, a3: fmi3Float64, a4: fmi3Boolean, a5: fmi3Float64) -> fmi3Status;
            fmi3ExitInitializationMode / fmi3ExitInitializationModeTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3EnterEventMode / fmi3EnterEventModeTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3Terminate / fmi3TerminateTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3Reset / fmi3ResetTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3GetFloat32 / fmi3GetFloat32TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Float32, a4: usize) -> fmi3Status;
            fmi3GetFloat64 / fmi3GetFloat64TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Float64, a4: usize) -> fmi3Status;
            fmi3GetInt8 / fmi3GetInt8TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Int8, a4: usize) -> fmi3Status;
            fmi3GetUInt8 / fmi3GetUInt8TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3UInt8, a4: usize) -> fmi3Status;
            fmi3GetInt16 / fmi3GetInt16TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Int16, a4: usize) -> fmi3Status;
            fmi3GetUInt16 / fmi3GetUInt16TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3UInt16, a4: usize) -> fmi3Status;
            fmi3GetInt32 / fmi3GetInt32TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Int32, a4: usize) -> fmi3Status;
            fmi3GetUInt32 / fmi3GetUInt32TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3UInt32, a4: usize) -> fmi3Status;
            fmi3GetInt64 / fmi3GetInt64TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Int64, a4: usize) -> fmi3Status;
            fmi3GetUInt64 / fmi3GetUInt64TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3UInt64, a4: usize) -> fmi3Status;
            fmi3GetBoolean / fmi3GetBooleanTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Boolean, a4: usize) -> fmi3Status;
            fmi3GetString / fmi3GetStringTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3String, a4: usize) -> fmi3Status;
            fmi3GetBinary / fmi3GetBinaryTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut usize, a4: *mut fmi3Binary, a5: usize) -> fmi3Status;
            fmi3GetClock / fmi3GetClockTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Clock) -> fmi3Status;
            fmi3SetFloat32 / fmi3SetFloat32TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Float32, a4: usize) -> fmi3Status;
            fmi3SetFloat64 / fmi3SetFloat64TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Float64, a4: usize) -> fmi3Status;
            fmi3SetInt8 / fmi3SetInt8TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Int8, a4: usize) -> fmi3Status;
            fmi3SetUInt8 / fmi3SetUInt8TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3UInt8, a4: usize) -> fmi3Status;
            fmi3SetInt16 / fmi3SetInt16TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Int16, a4: usize) -> fmi3Status;
            fmi3SetUInt16 / fmi3SetUInt16TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3UInt16, a4: usize) -> fmi3Status;
            fmi3SetInt32 / fmi3SetInt32TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Int32, a4: usize) -> fmi3Status;
            fmi3SetUInt32 / fmi3SetUInt32TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3UInt32, a4: usize) -> fmi3Status;
            fmi3SetInt64 / fmi3SetInt64TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Int64, a4: usize) -> fmi3Status;
            fmi3SetUInt64 / fmi3SetUInt64TYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3UInt64, a4: usize) -> fmi3Status;
            fmi3SetBoolean / fmi3SetBooleanTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Boolean, a4: usize) -> fmi3Status;
            fmi3SetString / fmi3SetStringTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3String, a4: usize) -> fmi3Status;
            fmi3SetBinary / fmi3SetBinaryTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const usize, a4: *const fmi3Binary, a5: usize) -> fmi3Status;
            fmi3SetClock / fmi3SetClockTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Clock) -> fmi3Status;
            fmi3GetNumberOfVariableDependencies / fmi3GetNumberOfVariableDependenciesTYPE (a0: fmi3Instance, a1: fmi3ValueReference, a2: *mut usize) -> fmi3Status;
            fmi3GetVariableDependencies / fmi3GetVariableDependenciesTYPE (a0: fmi3Instance, a1: fmi3ValueReference, a2: *mut usize, a3: *mut fmi3ValueReference, a4: *mut usize, a5: *mut fmi3DependencyKind, a6: usize) -> fmi3Status;
            fmi3GetFMUState / fmi3GetFMUStateTYPE (a0: fmi3Instance, a1: *mut fmi3FMUState) -> fmi3Status;
            fmi3SetFMUState / fmi3SetFMUStateTYPE (a0: fmi3Instance, a1: fmi3FMUState) -> fmi3Status;
            fmi3FreeFMUState / fmi3FreeFMUStateTYPE (a0: fmi3Instance, a1: *mut fmi3FMUState) -> fmi3Status;
            fmi3SerializedFMUStateSize / fmi3SerializedFMUStateSizeTYPE (a0: fmi3Instance, a1: fmi3FMUState, a2: *mut usize) -> fmi3Status;
            fmi3SerializeFMUState / fmi3SerializeFMUStateTYPE (a0: fmi3Instance, a1: fmi3FMUState, a2: *mut fmi3Byte, a3: usize) -> fmi3Status;
            fmi3DeserializeFMUState / fmi3DeserializeFMUStateTYPE (a0: fmi3Instance, a1: *const fmi3Byte, a2: usize, a3: *mut fmi3FMUState) -> fmi3Status;
            fmi3GetDirectionalDerivative / fmi3GetDirectionalDerivativeTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3ValueReference, a4: usize, a5: *const fmi3Float64, a6: usize, a7: *mut fmi3Float64, a8: usize) -> fmi3Status;
            fmi3GetAdjointDerivative / fmi3GetAdjointDerivativeTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3ValueReference, a4: usize, a5: *const fmi3Float64, a6: usize, a7: *mut fmi3Float64, a8: usize) -> fmi3Status;
            fmi3EnterConfigurationMode / fmi3EnterConfigurationModeTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3ExitConfigurationMode / fmi3ExitConfigurationModeTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3GetIntervalDecimal / fmi3GetIntervalDecimalTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Float64, a4: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetIntervalFraction / fmi3GetIntervalFractionTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3UInt64, a4: *mut fmi3UInt64, a5: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetShiftDecimal / fmi3GetShiftDecimalTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3Float64) -> fmi3Status;
            fmi3GetShiftFraction / fmi3GetShiftFractionTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *mut fmi3UInt64, a4: *mut fmi3UInt64) -> fmi3Status;
            fmi3SetIntervalDecimal / fmi3SetIntervalDecimalTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Float64) -> fmi3Status;
            fmi3SetIntervalFraction / fmi3SetIntervalFractionTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3UInt64, a4: *const fmi3UInt64) -> fmi3Status;
            fmi3SetShiftDecimal / fmi3SetShiftDecimalTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Float64) -> fmi3Status;
            fmi3SetShiftFraction / fmi3SetShiftFractionTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3UInt64, a4: *const fmi3UInt64) -> fmi3Status;
            fmi3EvaluateDiscreteStates / fmi3EvaluateDiscreteStatesTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3UpdateDiscreteStates / fmi3UpdateDiscreteStatesTYPE (a0: fmi3Instance, a1: *mut fmi3Boolean, a2: *mut fmi3Boolean, a3: *mut fmi3Boolean, a4: *mut fmi3Boolean, a5: *mut fmi3Boolean, a6: *mut fmi3Float64) -> fmi3Status;
            fmi3EnterContinuousTimeMode / fmi3EnterContinuousTimeModeTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3CompletedIntegratorStep / fmi3CompletedIntegratorStepTYPE (a0: fmi3Instance, a1: fmi3Boolean, a2: *mut fmi3Boolean, a3: *mut fmi3Boolean) -> fmi3Status;
            fmi3SetTime / fmi3SetTimeTYPE (a0: fmi3Instance, a1: fmi3Float64) -> fmi3Status;
            fmi3SetContinuousStates / fmi3SetContinuousStatesTYPE (a0: fmi3Instance, a1: *const fmi3Float64, a2: usize) -> fmi3Status;
            fmi3GetContinuousStateDerivatives / fmi3GetContinuousStateDerivativesTYPE (a0: fmi3Instance, a1: *mut fmi3Float64, a2: usize) -> fmi3Status;
            fmi3GetEventIndicators / fmi3GetEventIndicatorsTYPE (a0: fmi3Instance, a1: *mut fmi3Float64, a2: usize) -> fmi3Status;
            fmi3GetContinuousStates / fmi3GetContinuousStatesTYPE (a0: fmi3Instance, a1: *mut fmi3Float64, a2: usize) -> fmi3Status;
            fmi3GetNominalsOfContinuousStates / fmi3GetNominalsOfContinuousStatesTYPE (a0: fmi3Instance, a1: *mut fmi3Float64, a2: usize) -> fmi3Status;
            fmi3GetNumberOfEventIndicators / fmi3GetNumberOfEventIndicatorsTYPE (a0: fmi3Instance, a1: *mut usize) -> fmi3Status;
            fmi3GetNumberOfContinuousStates / fmi3GetNumberOfContinuousStatesTYPE (a0: fmi3Instance, a1: *mut usize) -> fmi3Status;
            fmi3EnterStepMode / fmi3EnterStepModeTYPE (a0: fmi3Instance) -> fmi3Status;
            fmi3GetOutputDerivatives / fmi3GetOutputDerivativesTYPE (a0: fmi3Instance, a1: *const fmi3ValueReference, a2: usize, a3: *const fmi3Int32, a4: *mut fmi3Float64, a5: usize) -> fmi3Status;
            fmi3DoStep / fmi3DoStepTYPE (a0: fmi3Instance, a1: fmi3Float64, a2: fmi3Float64, a3: fmi3Boolean, a4: *mut fmi3Boolean, a5: *mut fmi3Boolean, a6: *mut fmi3Boolean, a7: *mut fmi3Float64) -> fmi3Status;
            fmi3ActivateModelPartition / fmi3ActivateModelPartitionTYPE (a0: fmi3Instance, a1: fmi3ValueReference, a2: fmi3Float64) -> fmi3Status;
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
            $crate::ffi::fmi3::fmi3GetVersion()
        }
        const _: $crate::abi3::fmi3GetVersionTYPE = fmi3GetVersion;

        /// # Safety
        /// As `fmi3InstantiateCoSimulation` in the FMI 3.0 standard.
        #[unsafe(no_mangle)]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            name: $crate::abi3::fmi3String,
            token: $crate::abi3::fmi3String,
            resources: $crate::abi3::fmi3String,
            visible: $crate::abi3::fmi3Boolean,
            logging_on: $crate::abi3::fmi3Boolean,
            event_mode_used: $crate::abi3::fmi3Boolean,
            early_return_allowed: $crate::abi3::fmi3Boolean,
            required: *const $crate::abi3::fmi3ValueReference,
            n_required: usize,
            environment: $crate::abi3::fmi3InstanceEnvironment,
            log_message: Option<$crate::abi3::fmi3LogMessageCallback>,
            intermediate_update: Option<$crate::abi3::fmi3IntermediateUpdateCallback>,
        ) -> $crate::abi3::fmi3Instance {
            let models: &[$crate::ModelEntry] = &$models;
            // SAFETY: the arguments are passed on unchanged; the host's duties
            // for them are those of fmi3InstantiateCoSimulation.
            unsafe {
                $crate::ffi::fmi3::fmi3InstantiateCoSimulation(
                    models, name, token, resources, visible, logging_on, event_mode_used,
                    early_return_allowed, required, n_required, environment, log_message,
                    intermediate_update,
                )
            }
        }
        const _: $crate::abi3::fmi3InstantiateCoSimulationTYPE = fmi3InstantiateCoSimulation;
    };
    (@forward $($name:ident / $signature:ident ($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        use $crate::abi3::*;
        $(
            /// # Safety
            #[doc = concat!("As `", stringify!($name), "` in the FMI 3.0 standard.")]
            #[unsafe(no_mangle)]
            #[allow(clippy::too_many_arguments)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                // SAFETY: the arguments are passed on unchanged; the host's
                // duties for them are those of the function in the standard.
                unsafe { $crate::ffi::fmi3::$name($($arg),*) }
            }
            const _: $signature = $name;
        )*
    };
}
