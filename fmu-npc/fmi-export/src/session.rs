//! What an instance of every FMI version shares: its name, the host's logger
//! and the categories switched on, its state in the version's state machine
//! (checked in one place, [`Session::enter`]), its core, and FMU states.
//! Each version's instance is a [`Session`] with that version's [`Machine`].

use crate::core::Core;
use crate::log::{self, CALLS, CATEGORIES, Logger};
use crate::model::Model;
use crate::snapshot::{self, Phase, Snapshot};
use fmi_abi::{Fmi2Error as Error, Fmi2Res as Res, Fmi2Result as Status, LogStatus};
use std::any::Any;
use std::fmt;

/// A version's state machine: its states, its functions and which function
/// may be called in which state.
pub trait Machine: 'static {
    type State: Phase + fmt::Display + fmt::Debug + PartialEq + Send;
    type Function: Copy;
    /// The state after fmiXError.
    const ERROR: Self::State;
    /// The state after fmiXFatal, in which only freeing is allowed.
    const FATAL: Self::State;
    /// The version's prefix of function names: `fmi2`, `fmi3`.
    const PREFIX: &'static str;
    fn name(f: Self::Function) -> &'static str;
    fn allowed_states(f: Self::Function) -> &'static [Self::State];
    /// Why `f`, allowed in no state, is refused in `state`.
    fn never_allowed(f: Self::Function, state: &Self::State) -> String;
}

/// What a version's FMU state handle holds.
pub type Saved<M, V> = Snapshot<M, <V as Machine>::State>;

pub struct Session<M: Model, V: Machine> {
    name: String,
    logger: Box<dyn Logger>,
    pub logging: [bool; CATEGORIES],
    pub state: V::State,
    pub core: Core<M>,
}

impl<M: Model, V: Machine> Session<M, V> {
    pub fn new(
        name: &str,
        logger: Box<dyn Logger>,
        logging_on: bool,
        state: V::State,
        core: Core<M>,
    ) -> Self {
        Session {
            name: name.to_string(),
            logger,
            logging: [logging_on; CATEGORIES],
            state,
            core,
        }
    }

    pub fn instance_name(&self) -> &str {
        &self.name
    }

    pub fn log(&self, status: LogStatus, category: &str, message: &str) {
        self.logger.log(status, category, message);
    }

    /// Reports `message` of `f` as an error; the instance enters the error
    /// state (unless it is fatal already).
    #[cold]
    pub fn error(&mut self, f: V::Function, message: &str) -> Error {
        let text = format!("{}: {message}", V::name(f));
        self.log(LogStatus::Error, "logStatusError", &text);
        if self.state != V::FATAL {
            self.state = V::ERROR;
        }
        Error::Error
    }

    /// The one place that decides whether `f` may be called now. Inlined:
    /// `f` is a constant at each call, so the check folds to a comparison.
    #[inline]
    pub fn enter(&mut self, f: V::Function) -> Result<(), Error> {
        if self.logging[CALLS] {
            self.log(LogStatus::Ok, "logCalls", V::name(f));
        }
        if V::allowed_states(f).contains(&self.state) {
            Ok(())
        } else {
            Err(self.refuse_call(f))
        }
    }

    /// The error for a call that is not allowed in the current state.
    #[cold]
    pub fn refuse_call(&mut self, f: V::Function) -> Error {
        let state = &self.state;
        if *state == V::FATAL {
            let prefix = V::PREFIX;
            let message = format!(
                "the instance is unusable after {prefix}Fatal; only {prefix}FreeInstance is \
                 allowed"
            );
            return self.error(f, &message);
        }
        let allowed = V::allowed_states(f);
        let message = if allowed.is_empty() {
            V::never_allowed(f, state)
        } else {
            let allowed: Vec<String> = allowed.iter().map(|s| s.to_string()).collect();
            format!(
                "not allowed in state {state}; it may be called in state {}",
                allowed.join(", ")
            )
        };
        self.error(f, &message)
    }

    /// A core operation's result, its refusal reported as an error of `f`.
    #[inline]
    pub fn checked<T, E: fmt::Display>(
        &mut self,
        f: V::Function,
        result: Result<T, E>,
    ) -> Result<T, Error> {
        result.map_err(|refusal| self.error(f, &refusal.to_string()))
    }

    /// fmiXSetDebugLogging: tools pass categories of their own (logAll,
    /// say): the known ones are set, the others named in a warning, and the
    /// instance goes on.
    pub fn set_debug_logging(&mut self, f: V::Function, on: bool, categories: &[&str]) -> Status {
        self.enter(f)?;
        match log::choose::<M>(&mut self.logging, on, categories) {
            Ok(()) => Ok(Res::Ok),
            Err(unknown) => {
                let message = format!("{}: {unknown}", V::name(f));
                self.log(LogStatus::Warning, "logStatusWarning", &message);
                Ok(Res::Warning)
            }
        }
    }

    pub fn saved(&self) -> Saved<M, V> {
        Snapshot {
            phase: self.state,
            data: self.core.data.clone(),
        }
    }

    fn not_ours(&mut self, f: V::Function) -> Error {
        let message = format!("the FMU state was not made by a {} instance", M::IDENTIFIER);
        self.error(f, &message)
    }

    /// The snapshot behind a state handle, if this model made it.
    pub fn snapshot_of<'s>(
        &mut self,
        f: V::Function,
        state: &'s (dyn Any + Send),
    ) -> Result<&'s Saved<M, V>, Error> {
        match state.downcast_ref::<Saved<M, V>>() {
            Some(s) => Ok(s),
            None => Err(self.not_ours(f)),
        }
    }

    /// fmiXGetFMUState into a new handle.
    pub fn get_state(&mut self, f: V::Function) -> Result<Box<dyn Any + Send>, Error> {
        self.enter(f)?;
        Ok(Box::new(self.saved()))
    }

    /// fmiXGetFMUState into a handle this model made before.
    pub fn update_state(&mut self, f: V::Function, state: &mut (dyn Any + Send)) -> Status {
        self.enter(f)?;
        let saved = self.saved();
        match state.downcast_mut::<Saved<M, V>>() {
            Some(s) => {
                *s = saved;
                Ok(Res::Ok)
            }
            None => Err(self.not_ours(f)),
        }
    }

    /// fmiXSetFMUState.
    pub fn set_state(&mut self, f: V::Function, state: &(dyn Any + Send)) -> Status {
        self.enter(f)?;
        let s = self.snapshot_of(f, state)?;
        let (phase, data) = (s.phase, s.data.clone());
        self.state = phase;
        self.core.data = data;
        Ok(Res::Ok)
    }

    /// The bytes of a state handle, tagged with the version's `token`.
    pub fn serialize_state(
        &mut self,
        f: V::Function,
        state: &(dyn Any + Send),
        token: &str,
    ) -> Result<Vec<u8>, Error> {
        self.enter(f)?;
        let s = self.snapshot_of(f, state)?;
        Ok(snapshot::encode(s, token))
    }

    /// A state handle from the bytes of one tagged with `token`.
    pub fn deserialize_state(
        &mut self,
        f: V::Function,
        bytes: &[u8],
        token: &str,
    ) -> Result<Box<dyn Any + Send>, Error> {
        self.enter(f)?;
        let (layout, environment) = (&self.core.layout, &self.core.environment);
        let (table, vars) = (&layout.table, &layout.vars);
        let decoded = snapshot::decode::<M, V::State>(bytes, token, table, vars, environment);
        let s = self.checked(f, decoded)?;
        Ok(Box::new(s))
    }

    /// Reports a caught panic of `f`; the instance is unusable afterwards.
    pub fn panicked(&mut self, f: V::Function, message: &str) -> Error {
        let text = format!(
            "{}: internal error, the instance is unusable: {message}",
            V::name(f)
        );
        self.log(LogStatus::Fatal, "logStatusError", &text);
        self.state = V::FATAL;
        Error::Fatal
    }
}
