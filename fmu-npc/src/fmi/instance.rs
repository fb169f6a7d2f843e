//! The generic FMI 2.0 co-simulation instance: the state machine (which call
//! is allowed when, decided in one place), value-reference dispatch through
//! the variable table, time keeping, FMU states and logging.

use super::model::{Events, Layout, LayoutRef, Model};
use super::status::{Fmi2Error, Fmi2Res, Fmi2Result, LogStatus};
use super::variables::{Causality, Kind, TS, Values};
use crate::codec::{Decoder, Encoder};
use std::any::Any;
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

impl State {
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

/// The log categories of every model, with their descriptions.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "Notable events of a step: packets ignored, fallback engaged or released",
    ),
    ("logCalls", "Every FMI function call"),
    (
        "logStatusWarning",
        "Warnings (always reported, whatever the logging settings)",
    ),
    (
        "logStatusError",
        "Errors, each naming the function, the variable or parameter and the rule \
         (always reported, whatever the logging settings)",
    ),
];
const EVENTS: usize = 0;
const CALLS: usize = 1;

/// Where an instance's messages go: the host's logger callback.
pub trait Logger: Send {
    fn log(&self, status: LogStatus, category: &str, message: &str);
}

/// What an FMU state handle holds.
struct Snapshot<M> {
    state: State,
    start_time: f64,
    sample: i64,
    values: Values,
    model: Option<M>,
    parameters_changed: bool,
    outputs_fresh: bool,
}

impl<M: Clone> Clone for Snapshot<M> {
    fn clone(&self) -> Self {
        Snapshot {
            state: self.state,
            start_time: self.start_time,
            sample: self.sample,
            values: self.values.clone(),
            model: self.model.clone(),
            parameters_changed: self.parameters_changed,
            outputs_fresh: self.outputs_fresh,
        }
    }
}

/// Magic bytes at the start of a serialized FMU state.
const STATE_MAGIC: &[u8; 8] = b"NPCFMUS1";

/// FNV-1a over a serialized state, appended to it so that corrupted bytes
/// are rejected rather than restored.
fn state_checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The object-safe face of an instance, as the FFI layer drives it.
pub trait Fmu: Send {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Fmi2Result;
    fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Fmi2Result;
    fn enter_initialization_mode(&mut self) -> Fmi2Result;
    fn exit_initialization_mode(&mut self) -> Fmi2Result;
    fn terminate(&mut self) -> Fmi2Result;
    fn reset(&mut self) -> Fmi2Result;
    fn free_instance(&mut self);
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Fmi2Result;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Fmi2Result;
    /// Booleans as fmi2Boolean: 1 true, 0 false.
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Fmi2Result;
    fn get_string(&mut self, vrs: &[u32], out: &mut Vec<String>) -> Fmi2Result;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Fmi2Result;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Fmi2Result;
    /// Booleans as fmi2Boolean: any value but 0 is true.
    fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Fmi2Result;
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Fmi2Result;
    fn get_state(&mut self) -> Result<Box<dyn Any + Send>, Fmi2Error>;
    /// fmi2GetFMUstate into a state handle this instance's model made before.
    fn update_state(&mut self, state: &mut (dyn Any + Send)) -> Fmi2Result;
    fn set_state(&mut self, state: &(dyn Any + Send)) -> Fmi2Result;
    fn free_state(&mut self) -> Fmi2Result;
    fn serialize_state(
        &mut self,
        f: Function,
        state: &(dyn Any + Send),
    ) -> Result<Vec<u8>, Fmi2Error>;
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Fmi2Error>;
    fn do_step(&mut self, current_time: f64, step_size: f64) -> Fmi2Result;
    fn real_status(&mut self, kind: StatusKind) -> Result<f64, Fmi2Error>;
    fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Fmi2Error>;
    /// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus.
    fn unavailable_status(&mut self, f: Function, kind: Option<StatusKind>) -> Fmi2Result;
    /// A function this FMU does not provide (its capability flag is false).
    fn unsupported(&mut self, f: Function, reason: &str) -> Fmi2Result;
    /// Reports a bad argument found before the call could run.
    fn fail(&mut self, f: Function, message: &str) -> Fmi2Error;
    /// Reports a caught panic; the instance is unusable afterwards.
    fn panicked(&mut self, f: Function, message: &str) -> Fmi2Error;
}

pub struct Instance<M: Model> {
    name: String,
    logger: Box<dyn Logger>,
    logging: [bool; LOG_CATEGORIES.len()],
    now: Snapshot<M>,
    /// The model's tables, shared with its other live instances.
    layout: LayoutRef<M::Vars>,
}

impl<M: Model> Instance<M> {
    pub fn new(name: &str, logger: Box<dyn Logger>, logging_on: bool) -> Self {
        let layout = M::layout();
        Instance {
            name: name.to_string(),
            logger,
            logging: [logging_on; LOG_CATEGORIES.len()],
            now: Self::fresh(&layout),
            layout,
        }
    }

    fn fresh(layout: &Layout<M::Vars>) -> Snapshot<M> {
        Snapshot {
            state: State::Instantiated,
            start_time: 0.0,
            sample: 0,
            values: layout.table.start_values(),
            model: None,
            parameters_changed: true,
            outputs_fresh: false,
        }
    }

    pub fn state(&self) -> State {
        self.now.state
    }

    pub fn instance_name(&self) -> &str {
        &self.name
    }

    fn log(&self, status: LogStatus, category: &str, message: &str) {
        self.logger.log(status, category, message);
    }

    /// fmi2Discard for a status the slave cannot give; the state is unchanged.
    fn discard_status(&self, f: Function, kind: Option<StatusKind>) -> Fmi2Error {
        let kind = kind.map_or("an unknown fmi2StatusKind".to_string(), |k| {
            format!("{k:?}")
        });
        self.log(
            LogStatus::Discard,
            "logStatusWarning",
            &format!(
                "{}: {kind} is not available: fmi2DoStep is synchronous and never returns \
                 fmi2Pending",
                f.name()
            ),
        );
        Fmi2Error::Discard
    }

    fn error(&mut self, f: Function, message: &str) -> Fmi2Error {
        self.log(
            LogStatus::Error,
            "logStatusError",
            &format!("{}: {message}", f.name()),
        );
        if self.now.state != State::Fatal {
            self.now.state = State::Error;
        }
        Fmi2Error::Error
    }

    /// The one place that decides whether `f` may be called now. Inlined:
    /// `f` is a constant at each call, so the check folds to a comparison.
    #[inline]
    fn enter(&mut self, f: Function) -> Result<(), Fmi2Error> {
        if self.logging[CALLS] {
            self.log(LogStatus::Ok, "logCalls", f.name());
        }
        if f.allowed_states().contains(&self.now.state) {
            Ok(())
        } else {
            Err(self.refuse_call(f))
        }
    }

    /// The error for a call that is not allowed in the current state.
    #[cold]
    fn refuse_call(&mut self, f: Function) -> Fmi2Error {
        let state = self.now.state;
        if state == State::Fatal {
            return self.error(
                f,
                "the instance is unusable after fmi2Fatal; only fmi2FreeInstance is allowed",
            );
        }
        let allowed: Vec<String> = f.allowed_states().iter().map(|s| s.to_string()).collect();
        let allowed = if allowed.is_empty() {
            "no state of this FMU (it never has an asynchronous step in progress)".to_string()
        } else {
            format!("state {}", allowed.join(", "))
        };
        self.error(
            f,
            &format!("not allowed in state {state}; it may be called in {allowed}"),
        )
    }

    /// Whether a variable of this causality may be set now: inputs always,
    /// parameters until initialization ends, outputs never.
    fn settable(&self, causality: Causality) -> bool {
        match causality {
            Causality::Input => true,
            Causality::Parameter => matches!(
                self.now.state,
                State::Instantiated | State::InitializationMode
            ),
            Causality::Output => false,
        }
    }

    /// The error for a value reference that is unknown or of another kind.
    #[cold]
    fn bad_reference(&mut self, f: Function, vr: u32, kind: Kind) -> Fmi2Error {
        let table = &self.layout.table;
        let message = match table.get(vr) {
            Some(v) => format!(
                "value reference {vr} is {} '{}', not {}",
                v.kind.xml_name(),
                v.name,
                kind.xml_name()
            ),
            None => format!(
                "unknown value reference {vr}: {} has value references 0..{}",
                M::IDENTIFIER,
                table.variables().len() - 1
            ),
        };
        self.error(f, &message)
    }

    /// Builds the model from the current parameters when they changed.
    fn configure(&mut self, f: Function) -> Result<(), Fmi2Error> {
        if self.now.model.is_some() && !self.now.parameters_changed {
            return Ok(());
        }
        let values = &self.now.values;
        let ts = values.real(TS);
        if !(ts.is_finite() && ts > 0.0) {
            return Err(self.error(
                f,
                &format!("parameter Ts = {ts}: the sample period must be finite and > 0"),
            ));
        }
        for v in self.layout.table.variables() {
            if v.causality != Causality::Parameter {
                continue;
            }
            let x = match v.kind {
                Kind::Real => values.real[v.slot()],
                Kind::Integer => f64::from(values.integer[v.slot()]),
                _ => continue,
            };
            let below = v.min.is_some_and(|m| x < m);
            let above = v.max.is_some_and(|m| x > m);
            if below || above {
                let range = |b: Option<f64>| b.map_or(String::new(), |b| b.to_string());
                return Err(self.error(
                    f,
                    &format!(
                        "parameter {} = {x} is outside its range [{}, {}]",
                        v.name,
                        range(v.min),
                        range(v.max)
                    ),
                ));
            }
        }
        match M::configure(&self.layout.vars, values) {
            Ok(model) => {
                self.now.model = Some(model);
                self.now.parameters_changed = false;
                self.now.outputs_fresh = false;
                Ok(())
            }
            Err(e) => Err(self.error(f, &format!("{e}"))),
        }
    }

    /// Brings the outputs up to date if any of `vrs` is an output.
    fn refresh_outputs(&mut self, f: Function, vrs: &[u32]) -> Result<(), Fmi2Error> {
        if self.now.outputs_fresh {
            return Ok(());
        }
        let access = self.layout.table.access();
        let wants_output = vrs.iter().any(|&vr| {
            access
                .get(vr as usize)
                .is_some_and(|a| a.causality == Causality::Output)
        });
        if !wants_output {
            return Ok(());
        }
        match self.now.state {
            State::InitializationMode => self.configure(f)?,
            State::StepComplete => {}
            // After termination or an error the outputs stay as last computed.
            _ => return Ok(()),
        }
        self.evaluate();
        Ok(())
    }

    fn evaluate(&mut self) {
        if let Some(model) = self.now.model.as_mut() {
            model.evaluate(&self.layout.vars, &mut self.now.values);
            self.now.outputs_fresh = true;
        }
    }

    fn get<T: Copy>(
        &mut self,
        f: Function,
        kind: Kind,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Values, usize) -> T,
    ) -> Fmi2Result {
        self.enter(f)?;
        self.refresh_outputs(f, vrs)?;
        let access = self.layout.table.access();
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            match access.get(vr as usize) {
                Some(a) if a.kind == kind => *o = read(&self.now.values, a.slot as usize),
                _ => return Err(self.bad_reference(f, vr, kind)),
            }
        }
        Ok(Fmi2Res::Ok)
    }

    #[cold]
    fn refuse_set(&mut self, f: Function, vr: u32, value: &dyn fmt::Display) -> Fmi2Error {
        let v = &self.layout.table.variables()[vr as usize];
        let message = match v.causality {
            Causality::Output => format!("'{}' is an output: it cannot be set", v.name),
            Causality::Parameter if !self.settable(Causality::Parameter) => {
                format!(
                    "parameter '{}' is fixed: it can only be set before \
                     fmi2ExitInitializationMode",
                    v.name
                )
            }
            _ => format!(
                "'{}' = {value}: values must be finite; the value was not set",
                v.name
            ),
        };
        self.error(f, &message)
    }

    /// Checks every value first, so that a rejected call changes nothing.
    fn set<T: Copy + fmt::Display>(
        &mut self,
        f: Function,
        kind: Kind,
        vrs: &[u32],
        values: &[T],
        finite: impl Fn(T) -> bool,
        write: impl Fn(&mut Values, usize, T),
    ) -> Fmi2Result {
        self.enter(f)?;
        let access = self.layout.table.access();
        let mut sets_parameter = false;
        let accepted = vrs.iter().zip(values).all(|(&vr, &x)| {
            access.get(vr as usize).is_some_and(|a| {
                sets_parameter |= a.causality == Causality::Parameter;
                a.kind == kind && self.settable(a.causality) && finite(x)
            })
        });
        if !accepted {
            return Err(self.refuse_values(f, kind, vrs, values, finite));
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            write(&mut self.now.values, access[vr as usize].slot as usize, x);
        }
        if sets_parameter {
            self.now.parameters_changed = true;
        }
        if !vrs.is_empty() {
            self.now.outputs_fresh = false;
        }
        Ok(Fmi2Res::Ok)
    }

    /// The error for the first of `values` that [`Self::set`] refused.
    #[cold]
    fn refuse_values<T: Copy + fmt::Display>(
        &mut self,
        f: Function,
        kind: Kind,
        vrs: &[u32],
        values: &[T],
        finite: impl Fn(T) -> bool,
    ) -> Fmi2Error {
        for (&vr, &x) in vrs.iter().zip(values) {
            let allowed = match self.layout.table.access().get(vr as usize) {
                Some(a) if a.kind == kind => self.settable(a.causality),
                _ => return self.bad_reference(f, vr, kind),
            };
            if !allowed || !finite(x) {
                return self.refuse_set(f, vr, &x);
            }
        }
        self.error(f, "a value was refused")
    }

    fn snapshot_of<'s>(
        &mut self,
        f: Function,
        state: &'s (dyn Any + Send),
    ) -> Result<&'s Snapshot<M>, Fmi2Error> {
        match state.downcast_ref::<Snapshot<M>>() {
            Some(s) => Ok(s),
            None => Err(self.error(
                f,
                &format!("the FMU state was not made by a {} instance", M::IDENTIFIER),
            )),
        }
    }

    fn encode(&self, s: &Snapshot<M>) -> Vec<u8> {
        let mut e = Encoder::new();
        e.bytes(STATE_MAGIC);
        e.bytes(M::guid().as_bytes());
        e.i64(s.state.code());
        e.f64(s.start_time);
        e.i64(s.sample);
        e.f64s(&s.values.real);
        e.i64s(
            &s.values
                .integer
                .iter()
                .map(|&v| i64::from(v))
                .collect::<Vec<_>>(),
        );
        e.bools(&s.values.boolean);
        e.u64(s.values.string.len() as u64);
        for v in &s.values.string {
            e.bytes(v.as_bytes());
        }
        e.bool(s.parameters_changed);
        e.bool(s.outputs_fresh);
        e.bool(s.model.is_some());
        if let Some(m) = &s.model {
            m.save(&mut e);
        }
        let mut bytes = e.into_bytes();
        let checksum = state_checksum(&bytes);
        bytes.extend_from_slice(&checksum.to_le_bytes());
        bytes
    }

    fn decode(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        let bad = |e: crate::codec::DecodeError| e.to_string();
        let Some(split) = bytes.len().checked_sub(8) else {
            return Err(format!("truncated state: {} bytes", bytes.len()));
        };
        let (bytes, checksum) = bytes.split_at(split);
        if state_checksum(bytes).to_le_bytes() != checksum {
            return Err("corrupt or truncated state: its checksum does not match".into());
        }
        let mut d = Decoder::new(bytes);
        if d.bytes().map_err(bad)? != STATE_MAGIC {
            return Err("not a serialized state of these FMUs (wrong magic bytes)".into());
        }
        let guid = d.bytes().map_err(bad)?;
        if guid != M::guid().as_bytes() {
            return Err(format!(
                "the state was serialized by another model or version (GUID {}, this is {} {})",
                String::from_utf8_lossy(guid),
                M::IDENTIFIER,
                M::guid()
            ));
        }
        let code = d.i64().map_err(bad)?;
        let state =
            State::from_saved_code(code).ok_or(format!("corrupt state: state code {code}"))?;
        let start_time = d.f64().map_err(bad)?;
        let sample = d.i64().map_err(bad)?;
        let mut values = self.layout.table.start_values();
        d.f64s_into("real values", &mut values.real).map_err(bad)?;
        let mut ints = vec![0i64; values.integer.len()];
        d.i64s_into("integer values", &mut ints).map_err(bad)?;
        for (dst, src) in values.integer.iter_mut().zip(ints) {
            *dst = i32::try_from(src).map_err(|_| format!("corrupt state: integer {src}"))?;
        }
        d.bools_into("boolean values", &mut values.boolean)
            .map_err(bad)?;
        let strings = d.u64().map_err(bad)?;
        if strings != values.string.len() as u64 {
            return Err(format!(
                "corrupt state: {strings} strings, expected {}",
                values.string.len()
            ));
        }
        for v in values.string.iter_mut() {
            *v = String::from_utf8(d.bytes().map_err(bad)?.to_vec())
                .map_err(|_| "corrupt state: a string is not UTF-8".to_string())?;
        }
        let parameters_changed = d.bool().map_err(bad)?;
        let outputs_fresh = d.bool().map_err(bad)?;
        let model = if d.bool().map_err(bad)? {
            let mut m = M::configure(&self.layout.vars, &values)
                .map_err(|e| format!("the state's parameters are invalid: {e}"))?;
            m.restore(&mut d).map_err(bad)?;
            Some(m)
        } else {
            None
        };
        d.finish().map_err(bad)?;
        if model.is_none() && matches!(state, State::StepComplete | State::Terminated) {
            return Err(format!(
                "inconsistent state: {state} without a configured model"
            ));
        }
        Ok(Snapshot {
            state,
            start_time,
            sample,
            values,
            model,
            parameters_changed,
            outputs_fresh,
        })
    }
}

impl<M: Model> Fmu for Instance<M> {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Fmi2Result {
        self.enter(Function::SetDebugLogging)?;
        let mut chosen = [categories.is_empty(); LOG_CATEGORIES.len()];
        for name in categories {
            match LOG_CATEGORIES.iter().position(|(c, _)| c == name) {
                Some(i) => chosen[i] = true,
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(c, _)| *c).collect();
                    return Err(self.error(
                        Function::SetDebugLogging,
                        &format!("unknown log category '{name}'; known: {}", known.join(", ")),
                    ));
                }
            }
        }
        for (flag, chosen) in self.logging.iter_mut().zip(chosen) {
            if chosen {
                *flag = on;
            }
        }
        Ok(Fmi2Res::Ok)
    }

    fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Fmi2Result {
        let f = Function::SetupExperiment;
        self.enter(f)?;
        if !start_time.is_finite() {
            return Err(self.error(f, &format!("startTime = {start_time} must be finite")));
        }
        if let Some(stop) = stop_time.filter(|&s| s.is_nan() || s < start_time) {
            return Err(self.error(
                f,
                &format!("stopTime = {stop} is before startTime = {start_time}"),
            ));
        }
        self.now.start_time = start_time;
        Ok(Fmi2Res::Ok)
    }

    fn enter_initialization_mode(&mut self) -> Fmi2Result {
        self.enter(Function::EnterInitializationMode)?;
        self.now.state = State::InitializationMode;
        Ok(Fmi2Res::Ok)
    }

    fn exit_initialization_mode(&mut self) -> Fmi2Result {
        let f = Function::ExitInitializationMode;
        self.enter(f)?;
        self.configure(f)?;
        self.now.sample = 0;
        self.now.state = State::StepComplete;
        Ok(Fmi2Res::Ok)
    }

    fn terminate(&mut self) -> Fmi2Result {
        self.enter(Function::Terminate)?;
        self.now.state = State::Terminated;
        Ok(Fmi2Res::Ok)
    }

    fn reset(&mut self) -> Fmi2Result {
        self.enter(Function::Reset)?;
        self.now = Self::fresh(&self.layout);
        Ok(Fmi2Res::Ok)
    }

    fn free_instance(&mut self) {
        // The state check only logs: freeing always goes ahead.
        let _ = self.enter(Function::FreeInstance);
    }

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Fmi2Result {
        self.get(Function::GetReal, Kind::Real, vrs, out, |v, s| v.real[s])
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Fmi2Result {
        self.get(Function::GetInteger, Kind::Integer, vrs, out, |v, s| {
            v.integer[s]
        })
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Fmi2Result {
        self.get(Function::GetBoolean, Kind::Boolean, vrs, out, |v, s| {
            i32::from(v.boolean[s])
        })
    }

    fn get_string(&mut self, vrs: &[u32], out: &mut Vec<String>) -> Fmi2Result {
        let f = Function::GetString;
        self.enter(f)?;
        out.clear();
        for &vr in vrs {
            let slot = match self.layout.table.access().get(vr as usize) {
                Some(a) if a.kind == Kind::String => a.slot as usize,
                _ => return Err(self.bad_reference(f, vr, Kind::String)),
            };
            out.push(self.now.values.string[slot].clone());
        }
        Ok(Fmi2Res::Ok)
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Fmi2Result {
        self.set(
            Function::SetReal,
            Kind::Real,
            vrs,
            values,
            f64::is_finite,
            |v, s, x| v.real[s] = x,
        )
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Fmi2Result {
        self.set(
            Function::SetInteger,
            Kind::Integer,
            vrs,
            values,
            |_| true,
            |v, s, x| v.integer[s] = x,
        )
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Fmi2Result {
        self.set(
            Function::SetBoolean,
            Kind::Boolean,
            vrs,
            values,
            |_| true,
            |v, s, x| v.boolean[s] = x != 0,
        )
    }

    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Fmi2Result {
        self.set(
            Function::SetString,
            Kind::String,
            vrs,
            values,
            |_| true,
            |v, s, x| v.string[s] = x.to_string(),
        )
    }

    fn get_state(&mut self) -> Result<Box<dyn Any + Send>, Fmi2Error> {
        self.enter(Function::GetFMUstate)?;
        Ok(Box::new(self.now.clone()))
    }

    fn update_state(&mut self, state: &mut (dyn Any + Send)) -> Fmi2Result {
        let f = Function::GetFMUstate;
        self.enter(f)?;
        match state.downcast_mut::<Snapshot<M>>() {
            Some(s) => {
                *s = self.now.clone();
                Ok(Fmi2Res::Ok)
            }
            None => Err(self.error(
                f,
                &format!("the FMU state was not made by a {} instance", M::IDENTIFIER),
            )),
        }
    }

    fn set_state(&mut self, state: &(dyn Any + Send)) -> Fmi2Result {
        let f = Function::SetFMUstate;
        self.enter(f)?;
        let s = self.snapshot_of(f, state)?.clone();
        self.now = s;
        Ok(Fmi2Res::Ok)
    }

    fn free_state(&mut self) -> Fmi2Result {
        self.enter(Function::FreeFMUstate)?;
        Ok(Fmi2Res::Ok)
    }

    fn serialize_state(
        &mut self,
        f: Function,
        state: &(dyn Any + Send),
    ) -> Result<Vec<u8>, Fmi2Error> {
        self.enter(f)?;
        let s = self.snapshot_of(f, state)?;
        Ok(self.encode(s))
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Fmi2Error> {
        let f = Function::DeSerializeFMUstate;
        self.enter(f)?;
        match self.decode(bytes) {
            Ok(s) => Ok(Box::new(s)),
            Err(message) => Err(self.error(f, &message)),
        }
    }

    fn do_step(&mut self, current_time: f64, step_size: f64) -> Fmi2Result {
        let f = Function::DoStep;
        self.enter(f)?;
        let ts = self.now.values.real(TS);
        if !(step_size.is_finite() && (step_size - ts).abs() <= 1e-9 * ts) {
            return Err(self.error(
                f,
                &format!(
                    "communicationStepSize = {step_size} is not the sample period Ts = {ts}: \
                     each step advances exactly one sample"
                ),
            ));
        }
        let position = (current_time - self.now.start_time) / ts;
        if !(position.is_finite() && position.round() == self.now.sample as f64) {
            let expected = self.now.start_time + self.now.sample as f64 * ts;
            return Err(self.error(
                f,
                &format!(
                    "currentCommunicationPoint = {current_time} is not the FMU's current \
                     sample {} (time {expected}): steps must follow each other",
                    self.now.sample
                ),
            ));
        }
        if !self.now.outputs_fresh {
            self.evaluate();
        }
        let mut notes = Vec::new();
        let mut events = Events::new(self.logging[EVENTS].then_some(&mut notes));
        let model = self
            .now
            .model
            .as_mut()
            .expect("fmi2ExitInitializationMode built the model before StepComplete");
        model.step(&self.layout.vars, &self.now.values, &mut events);
        for note in notes {
            self.log(
                LogStatus::Ok,
                "logEvents",
                &format!("sample {}: {note}", self.now.sample),
            );
        }
        self.now.sample += 1;
        self.now.outputs_fresh = false;
        Ok(Fmi2Res::Ok)
    }

    fn real_status(&mut self, kind: StatusKind) -> Result<f64, Fmi2Error> {
        let f = Function::GetRealStatus;
        self.enter(f)?;
        if kind != StatusKind::LastSuccessfulTime {
            return Err(self.discard_status(f, Some(kind)));
        }
        Ok(self.now.start_time + self.now.sample as f64 * self.now.values.real(TS))
    }

    fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Fmi2Error> {
        let f = Function::GetBooleanStatus;
        self.enter(f)?;
        if kind != StatusKind::Terminated {
            return Err(self.discard_status(f, Some(kind)));
        }
        // The slave never asks to end the simulation.
        Ok(false)
    }

    fn unavailable_status(&mut self, f: Function, kind: Option<StatusKind>) -> Fmi2Result {
        self.enter(f)?;
        Err(self.discard_status(f, kind))
    }

    fn unsupported(&mut self, f: Function, reason: &str) -> Fmi2Result {
        self.enter(f)?;
        Err(self.error(
            f,
            &format!("not supported by this FMU ({reason} in its model description)"),
        ))
    }

    fn fail(&mut self, f: Function, message: &str) -> Fmi2Error {
        self.error(f, message)
    }

    fn panicked(&mut self, f: Function, message: &str) -> Fmi2Error {
        self.log(
            LogStatus::Fatal,
            "logStatusError",
            &format!(
                "{}: internal error, the instance is unusable: {message}",
                f.name()
            ),
        );
        self.now.state = State::Fatal;
        Fmi2Error::Fatal
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ArxPlant;

    struct Silent;
    impl Logger for Silent {
        fn log(&self, _: LogStatus, _: &str, _: &str) {}
    }

    fn stepping_plant() -> Instance<ArxPlant> {
        let mut i = Instance::<ArxPlant>::new("plant", Box::new(Silent), false);
        i.setup_experiment(0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

    /// Found by the fuzzer: a deserialized state could hold the Fatal phase
    /// and leave the instance unusable (even for fmi2Reset).
    #[test]
    fn a_state_can_never_restore_the_fatal_phase() {
        let mut i = stepping_plant();
        let mut snapshot = i.now.clone();
        snapshot.state = State::Fatal;
        let forged = i.encode(&snapshot);
        let err = i.deserialize_state(&forged).unwrap_err();
        assert_eq!(err, Fmi2Error::Error);
        assert_eq!(i.state(), State::Error);
        i.reset().unwrap();
        assert_eq!(i.state(), State::Instantiated);
    }

    #[test]
    fn a_flipped_bit_anywhere_is_rejected() {
        let mut i = stepping_plant();
        let bytes = i.encode(&i.now);
        for at in (0..bytes.len()).step_by(7) {
            let mut corrupt = bytes.clone();
            corrupt[at] ^= 0x10;
            assert!(i.decode(&corrupt).is_err(), "flip at {at}");
        }
        assert!(i.decode(&bytes).is_ok());
        i.do_step(0.0, 1.0).unwrap();
    }
}
