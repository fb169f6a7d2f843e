//! The FMI 2.0 co-simulation state machine: the states these FMUs can be
//! in and, in one table, which function may be called in which state. An
//! FMI 3.0 table would sit beside this one, over the same instance core.

use crate::session::Machine;
use crate::snapshot::Phase;
use std::fmt;

/// The states of the co-simulation state machine that this FMU can be in.
/// fmi2DoStep is synchronous and never returns fmi2Discard, so the states
/// stepInProgress, stepFailed and stepCanceled never arise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    Fatal,
}

impl Phase for State {
    fn code(self) -> i64 {
        self as i64
    }

    /// The states an FMU state can hold: never Fatal, since fmi2GetFMUstate
    /// is not allowed there.
    fn from_saved_code(code: i64) -> Option<Self> {
        [
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
            State::Terminated,
            State::Error,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }

    fn needs_model(self) -> bool {
        matches!(self, State::StepComplete | State::Terminated)
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        };
        f.write_str(name)
    }
}

/// The FMI functions that take an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

use State::{Error as Err_, Fatal, InitializationMode as Init, Instantiated as Inst};
use State::{StepComplete as Step, Terminated as Term};

impl Function {
    pub fn name(self) -> &'static str {
        use Function::*;
        match self {
            SetDebugLogging => "fmi2SetDebugLogging",
            FreeInstance => "fmi2FreeInstance",
            SetupExperiment => "fmi2SetupExperiment",
            EnterInitializationMode => "fmi2EnterInitializationMode",
            ExitInitializationMode => "fmi2ExitInitializationMode",
            Terminate => "fmi2Terminate",
            Reset => "fmi2Reset",
            GetReal => "fmi2GetReal",
            GetInteger => "fmi2GetInteger",
            GetBoolean => "fmi2GetBoolean",
            GetString => "fmi2GetString",
            SetReal => "fmi2SetReal",
            SetInteger => "fmi2SetInteger",
            SetBoolean => "fmi2SetBoolean",
            SetString => "fmi2SetString",
            GetFMUstate => "fmi2GetFMUstate",
            SetFMUstate => "fmi2SetFMUstate",
            FreeFMUstate => "fmi2FreeFMUstate",
            SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            SerializeFMUstate => "fmi2SerializeFMUstate",
            DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            DoStep => "fmi2DoStep",
            CancelStep => "fmi2CancelStep",
            GetStatus => "fmi2GetStatus",
            GetRealStatus => "fmi2GetRealStatus",
            GetIntegerStatus => "fmi2GetIntegerStatus",
            GetBooleanStatus => "fmi2GetBooleanStatus",
            GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the function may be called (the standard's
    /// co-simulation state machine, as the Reference FMUs' masks give it;
    /// fmi2Terminate is also allowed after an error, so a master can always
    /// end a run the same way).
    #[inline]
    pub fn allowed_states(self) -> &'static [State] {
        use Function::*;
        match self {
            SetDebugLogging => &[Inst, Init, Step, Term, Err_],
            FreeInstance => &[Inst, Init, Step, Term, Err_, Fatal],
            SetupExperiment | EnterInitializationMode => &[Inst],
            ExitInitializationMode => &[Init],
            Terminate => &[Step, Err_],
            Reset => &[Inst, Init, Step, Term, Err_],
            GetReal | GetInteger | GetBoolean | GetString => &[Init, Step, Term, Err_],
            SetReal | SetInteger | SetBoolean | SetString => &[Inst, Init, Step],
            GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => &[Inst, Init, Step, Term, Err_],
            GetDirectionalDerivative => &[Init, Step, Term, Err_],
            SetRealInputDerivatives => &[Inst, Init, Step],
            GetRealOutputDerivatives => &[Step, Term, Err_],
            DoStep => &[Step],
            CancelStep => &[],
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                &[Step, Term]
            }
        }
    }
}

/// `fmi2StatusKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

/// FMI 2.0's state machine, as the shared session checks it.
pub struct Fmi2;

impl Machine for Fmi2 {
    type State = State;
    type Function = Function;
    const ERROR: State = State::Error;
    const FATAL: State = State::Fatal;
    const PREFIX: &'static str = "fmi2";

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

    fn never_allowed(_: Function, state: &State) -> String {
        format!(
            "not allowed in state {state}; it may be called in no state of this FMU (it never \
             has an asynchronous step in progress)"
        )
    }
}
