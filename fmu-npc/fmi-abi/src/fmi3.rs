//! FMI 3.0: the types of `fmi3PlatformTypes.h`, the callbacks and one
//! function-pointer type per function of `fmi3FunctionTypes.h`, named as
//! there (`fmi3DoStepTYPE`), for all three interface types: an FMU exports
//! every function, those of the interfaces it does not offer included.
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{CStr, c_char, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C99 `bool`: one byte, 0 or 1.
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = bool;
/// The `fmi3Status` enumeration: fmi3OK = 0 ... fmi3Fatal = 4.
pub type fmi3Status = i32;
pub type fmi3DependencyKind = i32;
pub type fmi3IntervalQualifier = i32;

/// `fmi3GetVersion` of FMI 3.0.
pub const VERSION: &CStr = c"3.0";

pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
pub type fmi3ClockUpdateCallback = unsafe extern "C" fn(fmi3InstanceEnvironment);
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    fmi3InstanceEnvironment,
    fmi3Float64,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
);
pub type fmi3LockPreemptionCallback = unsafe extern "C" fn();
pub type fmi3UnlockPreemptionCallback = unsafe extern "C" fn();

/// Declares the `TYPE` alias of each function and the list of all names.
macro_rules! function_types {
    ($($function:ident => $alias:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        $(
            #[doc = concat!("The signature of `", stringify!($function), "`.")]
            pub type $alias = unsafe extern "C" fn($($arg),*) $(-> $ret)?;
        )*
        /// The names of all functions of FMI 3.0, in the order of the
        /// standard's header.
        pub const FUNCTION_NAMES: &[&str] = &[$(stringify!($function),)*];
    };
}

function_types! {
    fmi3GetVersion => fmi3GetVersionTYPE: fn() -> *const c_char;
    fmi3SetDebugLogging => fmi3SetDebugLoggingTYPE: fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status;
    fmi3InstantiateModelExchange => fmi3InstantiateModelExchangeTYPE: fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3InstanceEnvironment,
        Option<fmi3LogMessageCallback>
    ) -> fmi3Instance;
    fmi3InstantiateCoSimulation => fmi3InstantiateCoSimulationTYPE: fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *const fmi3ValueReference,
        usize,
        fmi3InstanceEnvironment,
        Option<fmi3LogMessageCallback>,
        Option<fmi3IntermediateUpdateCallback>
    ) -> fmi3Instance;
    fmi3InstantiateScheduledExecution => fmi3InstantiateScheduledExecutionTYPE: fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3InstanceEnvironment,
        Option<fmi3LogMessageCallback>,
        Option<fmi3ClockUpdateCallback>,
        Option<fmi3LockPreemptionCallback>,
        Option<fmi3UnlockPreemptionCallback>
    ) -> fmi3Instance;
    fmi3FreeInstance => fmi3FreeInstanceTYPE: fn(fmi3Instance);
    fmi3EnterInitializationMode => fmi3EnterInitializationModeTYPE: fn(
        fmi3Instance,
        fmi3Boolean,
        fmi3Float64,
        fmi3Float64,
        fmi3Boolean,
        fmi3Float64
    ) -> fmi3Status;
    fmi3ExitInitializationMode => fmi3ExitInitializationModeTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3EnterEventMode => fmi3EnterEventModeTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3Terminate => fmi3TerminateTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3Reset => fmi3ResetTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3GetFloat32 => fmi3GetFloat32TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Float32, usize) -> fmi3Status;
    fmi3GetFloat64 => fmi3GetFloat64TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Float64, usize) -> fmi3Status;
    fmi3GetInt8 => fmi3GetInt8TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Int8, usize) -> fmi3Status;
    fmi3GetUInt8 => fmi3GetUInt8TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3UInt8, usize) -> fmi3Status;
    fmi3GetInt16 => fmi3GetInt16TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Int16, usize) -> fmi3Status;
    fmi3GetUInt16 => fmi3GetUInt16TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3UInt16, usize) -> fmi3Status;
    fmi3GetInt32 => fmi3GetInt32TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Int32, usize) -> fmi3Status;
    fmi3GetUInt32 => fmi3GetUInt32TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3UInt32, usize) -> fmi3Status;
    fmi3GetInt64 => fmi3GetInt64TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Int64, usize) -> fmi3Status;
    fmi3GetUInt64 => fmi3GetUInt64TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3UInt64, usize) -> fmi3Status;
    fmi3GetBoolean => fmi3GetBooleanTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Boolean, usize) -> fmi3Status;
    fmi3GetString => fmi3GetStringTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3String, usize) -> fmi3Status;
    fmi3GetBinary => fmi3GetBinaryTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut usize, *mut fmi3Binary, usize) -> fmi3Status;
    fmi3GetClock => fmi3GetClockTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Clock) -> fmi3Status;
    fmi3SetFloat32 => fmi3SetFloat32TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Float32, usize) -> fmi3Status;
    fmi3SetFloat64 => fmi3SetFloat64TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Float64, usize) -> fmi3Status;
    fmi3SetInt8 => fmi3SetInt8TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Int8, usize) -> fmi3Status;
    fmi3SetUInt8 => fmi3SetUInt8TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3UInt8, usize) -> fmi3Status;
    fmi3SetInt16 => fmi3SetInt16TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Int16, usize) -> fmi3Status;
    fmi3SetUInt16 => fmi3SetUInt16TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3UInt16, usize) -> fmi3Status;
    fmi3SetInt32 => fmi3SetInt32TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Int32, usize) -> fmi3Status;
    fmi3SetUInt32 => fmi3SetUInt32TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3UInt32, usize) -> fmi3Status;
    fmi3SetInt64 => fmi3SetInt64TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Int64, usize) -> fmi3Status;
    fmi3SetUInt64 => fmi3SetUInt64TYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3UInt64, usize) -> fmi3Status;
    fmi3SetBoolean => fmi3SetBooleanTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Boolean, usize) -> fmi3Status;
    fmi3SetString => fmi3SetStringTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3String, usize) -> fmi3Status;
    fmi3SetBinary => fmi3SetBinaryTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const usize, *const fmi3Binary, usize) -> fmi3Status;
    fmi3SetClock => fmi3SetClockTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Clock) -> fmi3Status;
    fmi3GetNumberOfVariableDependencies => fmi3GetNumberOfVariableDependenciesTYPE: fn(fmi3Instance, fmi3ValueReference, *mut usize) -> fmi3Status;
    fmi3GetVariableDependencies => fmi3GetVariableDependenciesTYPE: fn(
        fmi3Instance,
        fmi3ValueReference,
        *mut usize,
        *mut fmi3ValueReference,
        *mut usize,
        *mut fmi3DependencyKind,
        usize
    ) -> fmi3Status;
    fmi3GetFMUState => fmi3GetFMUStateTYPE: fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
    fmi3SetFMUState => fmi3SetFMUStateTYPE: fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
    fmi3FreeFMUState => fmi3FreeFMUStateTYPE: fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
    fmi3SerializedFMUStateSize => fmi3SerializedFMUStateSizeTYPE: fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
    fmi3SerializeFMUState => fmi3SerializeFMUStateTYPE: fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status;
    fmi3DeserializeFMUState => fmi3DeserializeFMUStateTYPE: fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status;
    fmi3GetDirectionalDerivative => fmi3GetDirectionalDerivativeTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
        usize,
        *mut fmi3Float64,
        usize
    ) -> fmi3Status;
    fmi3GetAdjointDerivative => fmi3GetAdjointDerivativeTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
        usize,
        *mut fmi3Float64,
        usize
    ) -> fmi3Status;
    fmi3EnterConfigurationMode => fmi3EnterConfigurationModeTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3ExitConfigurationMode => fmi3ExitConfigurationModeTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3GetIntervalDecimal => fmi3GetIntervalDecimalTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Float64,
        *mut fmi3IntervalQualifier
    ) -> fmi3Status;
    fmi3GetIntervalFraction => fmi3GetIntervalFractionTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt64,
        *mut fmi3UInt64,
        *mut fmi3IntervalQualifier
    ) -> fmi3Status;
    fmi3GetShiftDecimal => fmi3GetShiftDecimalTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Float64) -> fmi3Status;
    fmi3GetShiftFraction => fmi3GetShiftFractionTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt64,
        *mut fmi3UInt64
    ) -> fmi3Status;
    fmi3SetIntervalDecimal => fmi3SetIntervalDecimalTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Float64) -> fmi3Status;
    fmi3SetIntervalFraction => fmi3SetIntervalFractionTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt64,
        *const fmi3UInt64
    ) -> fmi3Status;
    fmi3SetShiftDecimal => fmi3SetShiftDecimalTYPE: fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Float64) -> fmi3Status;
    fmi3SetShiftFraction => fmi3SetShiftFractionTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt64,
        *const fmi3UInt64
    ) -> fmi3Status;
    fmi3EvaluateDiscreteStates => fmi3EvaluateDiscreteStatesTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3UpdateDiscreteStates => fmi3UpdateDiscreteStatesTYPE: fn(
        fmi3Instance,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64
    ) -> fmi3Status;
    fmi3EnterContinuousTimeMode => fmi3EnterContinuousTimeModeTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3CompletedIntegratorStep => fmi3CompletedIntegratorStepTYPE: fn(
        fmi3Instance,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean
    ) -> fmi3Status;
    fmi3SetTime => fmi3SetTimeTYPE: fn(fmi3Instance, fmi3Float64) -> fmi3Status;
    fmi3SetContinuousStates => fmi3SetContinuousStatesTYPE: fn(fmi3Instance, *const fmi3Float64, usize) -> fmi3Status;
    fmi3GetContinuousStateDerivatives => fmi3GetContinuousStateDerivativesTYPE: fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
    fmi3GetEventIndicators => fmi3GetEventIndicatorsTYPE: fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
    fmi3GetContinuousStates => fmi3GetContinuousStatesTYPE: fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
    fmi3GetNominalsOfContinuousStates => fmi3GetNominalsOfContinuousStatesTYPE: fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
    fmi3GetNumberOfEventIndicators => fmi3GetNumberOfEventIndicatorsTYPE: fn(fmi3Instance, *mut usize) -> fmi3Status;
    fmi3GetNumberOfContinuousStates => fmi3GetNumberOfContinuousStatesTYPE: fn(fmi3Instance, *mut usize) -> fmi3Status;
    fmi3EnterStepMode => fmi3EnterStepModeTYPE: fn(fmi3Instance) -> fmi3Status;
    fmi3GetOutputDerivatives => fmi3GetOutputDerivativesTYPE: fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Int32,
        *mut fmi3Float64,
        usize
    ) -> fmi3Status;
    fmi3DoStep => fmi3DoStepTYPE: fn(
        fmi3Instance,
        fmi3Float64,
        fmi3Float64,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64
    ) -> fmi3Status;
    fmi3ActivateModelPartition => fmi3ActivateModelPartitionTYPE: fn(fmi3Instance, fmi3ValueReference, fmi3Float64) -> fmi3Status;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_function_is_named_once() {
        let mut names = FUNCTION_NAMES.to_vec();
        assert!(names.iter().all(|n| n.starts_with("fmi3")));
        names.sort_unstable();
        names.dedup();
        // fmi3FunctionTypes.h declares 75 functions.
        assert_eq!(names.len(), FUNCTION_NAMES.len());
        assert_eq!(names.len(), 75);
    }

    #[test]
    fn booleans_and_clocks_are_one_byte_as_c99_bool() {
        assert_eq!(size_of::<fmi3Boolean>(), 1);
        assert_eq!(size_of::<fmi3Clock>(), 1);
    }
}
