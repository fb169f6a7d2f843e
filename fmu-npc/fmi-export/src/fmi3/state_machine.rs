//! The FMI 3.0 co-simulation state machine: the states these FMUs can be in
//! and, in one table, which function may be called in which state. The FMUs
//! declare no event mode, no clocks and no structural parameters, so Event
//! Mode, Configuration Mode and Reconfiguration Mode never arise, and the
//! functions that need them are refused in every state with the reason.

use crate::session::Machine;
use crate::snapshot::Phase;
use std::fmt;

/// The states of the co-simulation state machine this FMU can be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepMode,
    Terminated,
    Error,
    Fatal,
}

impl Phase for State {
    fn code(self) -> i64 {
        self as i64
    }

    /// The states an FMU state can hold: never Fatal, since fmi3GetFMUState
    /// is not allowed there.
    fn from_saved_code(code: i64) -> Option<Self> {
        [
            State::Instantiated,
            State::InitializationMode,
            State::StepMode,
            State::Terminated,
            State::Error,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }

    fn needs_model(self) -> bool {
        matches!(self, State::StepMode | State::Terminated)
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// Declares [`Function`], one variant per FMI 3.0 function that takes an
/// instance, named `fmi3` + the variant.
macro_rules! functions {
    ($($variant:ident),* $(,)?) => {
        /// The FMI 3.0 functions that take an instance.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Function {
            $($variant),*
        }

        impl Function {
            /// Every function, in the order of the standard's header.
            pub const ALL: &[Function] = &[$(Function::$variant),*];

            pub fn name(self) -> &'static str {
                match self {
                    $(Function::$variant => concat!("fmi3", stringify!($variant))),*
                }
            }
        }
    };
}

functions! {
    SetDebugLogging, FreeInstance, EnterInitializationMode, ExitInitializationMode,
    EnterEventMode, Terminate, Reset,
    GetFloat32, GetFloat64, GetInt8, GetUInt8, GetInt16, GetUInt16, GetInt32, GetUInt32,
    GetInt64, GetUInt64, GetBoolean, GetString, GetBinary, GetClock,
    SetFloat32, SetFloat64, SetInt8, SetUInt8, SetInt16, SetUInt16, SetInt32, SetUInt32,
    SetInt64, SetUInt64, SetBoolean, SetString, SetBinary, SetClock,
    GetNumberOfVariableDependencies, GetVariableDependencies,
    GetFMUState, SetFMUState, FreeFMUState, SerializedFMUStateSize, SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative, GetAdjointDerivative,
    EnterConfigurationMode, ExitConfigurationMode,
    GetIntervalDecimal, GetIntervalFraction, GetShiftDecimal, GetShiftFraction,
    SetIntervalDecimal, SetIntervalFraction, SetShiftDecimal, SetShiftFraction,
    EvaluateDiscreteStates, UpdateDiscreteStates,
    EnterContinuousTimeMode, CompletedIntegratorStep, SetTime, SetContinuousStates,
    GetContinuousStateDerivatives, GetEventIndicators, GetContinuousStates,
    GetNominalsOfContinuousStates, GetNumberOfEventIndicators, GetNumberOfContinuousStates,
    EnterStepMode, GetOutputDerivatives, DoStep,
    ActivateModelPartition,
}

use State::{Error as Err_, Fatal, InitializationMode as Init, Instantiated as Inst};
use State::{StepMode as Step, Terminated as Term};

impl Function {
    /// Why this FMU does not provide the function (what its model
    /// description says), or `None` for one it provides.
    pub fn unsupported(self) -> Option<&'static str> {
        use Function::*;
        Some(match self {
            EnterEventMode | EnterStepMode | UpdateDiscreteStates => "hasEventMode is false",
            EvaluateDiscreteStates => "providesEvaluateDiscreteStates is false",
            GetNumberOfVariableDependencies | GetVariableDependencies => {
                "providesPerElementDependencies is false"
            }
            GetDirectionalDerivative => "providesDirectionalDerivatives is false",
            GetAdjointDerivative => "providesAdjointDerivatives is false",
            EnterConfigurationMode | ExitConfigurationMode => "it has no structural parameters",
            GetIntervalDecimal | GetIntervalFraction | GetShiftDecimal | GetShiftFraction
            | SetIntervalDecimal | SetIntervalFraction | SetShiftDecimal | SetShiftFraction => {
                "it has no clocks"
            }
            EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates
            | GetNumberOfEventIndicators
            | GetNumberOfContinuousStates => "it has no <ModelExchange> interface",
            ActivateModelPartition => "it has no <ScheduledExecution> interface",
            GetOutputDerivatives => "maxOutputDerivativeOrder is 0",
            _ => return None,
        })
    }

    /// The states in which the function may be called: the standard's
    /// co-simulation state machine without event mode (fmi3Terminate is
    /// also allowed after an error, so a master can always end a run the
    /// same way, as for FMI 2.0); none for a function not provided.
    #[inline]
    pub fn allowed_states(self) -> &'static [State] {
        use Function::*;
        if self.unsupported().is_some() {
            return &[];
        }
        match self {
            SetDebugLogging | Reset => &[Inst, Init, Step, Term, Err_],
            FreeInstance => &[Inst, Init, Step, Term, Err_, Fatal],
            EnterInitializationMode => &[Inst],
            ExitInitializationMode => &[Init],
            Terminate => &[Step, Err_],
            GetFloat32 | GetFloat64 | GetInt8 | GetUInt8 | GetInt16 | GetUInt16 | GetInt32
            | GetUInt32 | GetInt64 | GetUInt64 | GetBoolean | GetString | GetBinary | GetClock => {
                &[Init, Step, Term, Err_]
            }
            SetFloat32 | SetFloat64 | SetInt8 | SetUInt8 | SetInt16 | SetUInt16 | SetInt32
            | SetUInt32 | SetInt64 | SetUInt64 | SetBoolean | SetString | SetBinary | SetClock => {
                &[Inst, Init, Step]
            }
            GetFMUState
            | SetFMUState
            | FreeFMUState
            | SerializedFMUStateSize
            | SerializeFMUState
            | DeserializeFMUState => &[Inst, Init, Step, Term, Err_],
            DoStep => &[Step],
            _ => unreachable!("every other function is unsupported"),
        }
    }
}

/// FMI 3.0's state machine, as the shared session checks it.
pub struct Fmi3;

impl Machine for Fmi3 {
    type State = State;
    type Function = Function;
    const ERROR: State = State::Error;
    const FATAL: State = State::Fatal;
    const PREFIX: &'static str = "fmi3";

    #[inline]
    fn name(f: Function) -> &'static str {
        f.name()
    }

    /// Inlined into the instance's calls, so that with `f` a constant the
    /// check folds to a comparison.
    #[inline]
    fn allowed_states(f: Function) -> &'static [State] {
        f.allowed_states()
    }

    fn never_allowed(f: Function, _: &State) -> String {
        let reason = f.unsupported().unwrap_or("it is allowed in no state");
        format!("not supported by this FMU: {reason}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_functions_are_the_headers_but_version_and_instantiation() {
        let mut ours: Vec<&str> = Function::ALL.iter().map(|f| f.name()).collect();
        let mut header: Vec<&str> = fmi_abi::fmi3::FUNCTION_NAMES
            .iter()
            .copied()
            .filter(|n| *n != "fmi3GetVersion" && !n.starts_with("fmi3Instantiate"))
            .collect();
        assert_eq!(ours, header, "in the header's order");
        ours.sort_unstable();
        ours.dedup();
        header.sort_unstable();
        assert_eq!(ours.len(), header.len());
    }

    #[test]
    fn a_function_is_either_provided_in_some_state_or_refused_with_a_reason() {
        for &f in Function::ALL {
            match f.unsupported() {
                Some(reason) => assert!(!reason.is_empty() && f.allowed_states().is_empty()),
                None => assert!(!f.allowed_states().is_empty(), "{}", f.name()),
            }
        }
        assert!(
            Function::FreeInstance
                .allowed_states()
                .contains(&State::Fatal)
        );
        assert!(
            Function::ALL
                .iter()
                .filter(|f| **f != Function::FreeInstance)
                .all(|f| !f.allowed_states().contains(&State::Fatal))
        );
    }
}
