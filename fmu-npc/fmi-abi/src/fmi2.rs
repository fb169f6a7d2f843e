//! FMI 2.0 for Co-Simulation: the types of `fmi2TypesPlatform.h` ("default"
//! platform), the callback structure and one function-pointer type per
//! function of `fmi2FunctionTypes.h`, named as there (`fmi2DoStepTYPE`).
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{CStr, c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

/// `fmi2GetTypesPlatform` of these types.
pub const TYPES_PLATFORM: &CStr = c"default";
/// `fmi2GetVersion` of FMI 2.0.
pub const VERSION: &CStr = c"2.0";

/// fmi2ModelExchange in the fmi2Type enumeration.
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
/// fmi2CoSimulation in the fmi2Type enumeration.
pub const FMI2_COSIMULATION: fmi2Type = 1;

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

/// `fmi2CallbackFunctions`, field for field.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    pub stepFinished: Option<fmi2StepFinished>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// Declares the `TYPE` alias of each function and the list of all names.
macro_rules! function_types {
    ($($function:ident => $alias:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        $(
            #[doc = concat!("The signature of `", stringify!($function), "`.")]
            pub type $alias = unsafe extern "C" fn($($arg),*) $(-> $ret)?;
        )*
        /// The names of all 34 functions of FMI 2.0 for Co-Simulation, in
        /// the order of the standard's header.
        pub const FUNCTION_NAMES: [&str; 34] = [$(stringify!($function),)*];
    };
}

function_types! {
    fmi2GetTypesPlatform => fmi2GetTypesPlatformTYPE: fn() -> *const c_char;
    fmi2GetVersion => fmi2GetVersionTYPE: fn() -> *const c_char;
    fmi2SetDebugLogging => fmi2SetDebugLoggingTYPE: fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2Instantiate => fmi2InstantiateTYPE: fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean
    ) -> fmi2Component;
    fmi2FreeInstance => fmi2FreeInstanceTYPE: fn(fmi2Component);
    fmi2SetupExperiment => fmi2SetupExperimentTYPE: fn(
        fmi2Component,
        fmi2Boolean,
        fmi2Real,
        fmi2Real,
        fmi2Boolean,
        fmi2Real
    ) -> fmi2Status;
    fmi2EnterInitializationMode => fmi2EnterInitializationModeTYPE: fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationMode => fmi2ExitInitializationModeTYPE: fn(fmi2Component) -> fmi2Status;
    fmi2Terminate => fmi2TerminateTYPE: fn(fmi2Component) -> fmi2Status;
    fmi2Reset => fmi2ResetTYPE: fn(fmi2Component) -> fmi2Status;
    fmi2GetReal => fmi2GetRealTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
    fmi2GetInteger => fmi2GetIntegerTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBoolean => fmi2GetBooleanTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetString => fmi2GetStringTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
    fmi2SetReal => fmi2SetRealTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
    fmi2SetInteger => fmi2SetIntegerTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
    fmi2SetBoolean => fmi2SetBooleanTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2SetString => fmi2SetStringTYPE: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstate => fmi2GetFMUstateTYPE: fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstate => fmi2SetFMUstateTYPE: fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstate => fmi2FreeFMUstateTYPE: fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSize => fmi2SerializedFMUstateSizeTYPE: fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate => fmi2SerializeFMUstateTYPE: fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate => fmi2DeSerializeFMUstateTYPE: fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    fmi2GetDirectionalDerivative => fmi2GetDirectionalDerivativeTYPE: fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2ValueReference,
        usize,
        *const fmi2Real,
        *mut fmi2Real
    ) -> fmi2Status;
    fmi2SetRealInputDerivatives => fmi2SetRealInputDerivativesTYPE: fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2Integer,
        *const fmi2Real
    ) -> fmi2Status;
    fmi2GetRealOutputDerivatives => fmi2GetRealOutputDerivativesTYPE: fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2Integer,
        *mut fmi2Real
    ) -> fmi2Status;
    fmi2DoStep => fmi2DoStepTYPE: fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    fmi2CancelStep => fmi2CancelStepTYPE: fn(fmi2Component) -> fmi2Status;
    fmi2GetStatus => fmi2GetStatusTYPE: fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus => fmi2GetRealStatusTYPE: fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatus => fmi2GetIntegerStatusTYPE: fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatus => fmi2GetBooleanStatusTYPE: fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatus => fmi2GetStringStatusTYPE: fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_34_functions_are_named_once_each() {
        let mut names = FUNCTION_NAMES.to_vec();
        assert!(names.iter().all(|n| n.starts_with("fmi2")));
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 34);
    }
}
