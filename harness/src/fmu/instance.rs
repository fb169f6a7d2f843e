//! An FMU instance and its states, with every `fmi2Status` turned into a
//! `Result` that names the instance, the function and the FMU's messages.

use super::Unpacked;
use super::description::ModelDescription;
use super::ffi::{Component, InstantiateArgs, StateId};
use super::log::{LogBook, LogRecord};
use fmi_abi::status::result_of;
use fmi_abi::{Fmi2Error, Fmi2Res};
use std::ffi::{CStr, CString, c_int};
use std::fmt;
use std::sync::atomic::AtomicBool;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex, PoisonError};

/// One Co-Simulation instance of an FMU.
///
/// Dropping it frees its states and then the instance (fmi2FreeInstance),
/// exactly once. It is `Send` (and `Sync`): FMI 2.0 binds an instance to no
/// thread and only forbids concurrent calls on it, and every call here goes
/// through `&mut self`. No call takes a lock: a [`State`] dropped elsewhere
/// is handed back and freed at the instance's next call.
pub struct Instance {
    /// Declared first: the instance is freed before `fmu` lets go of the binary.
    component: Component,
    returned: Arc<ReturnedStates>,
    book: Arc<LogBook>,
    name: String,
    fmu: Live,
    /// fmi2Boolean buffer reused by every Boolean get and set.
    booleans: Vec<c_int>,
}

/// A share of the FMU counted as a live instance while it is held.
struct Live(Arc<Unpacked>);

impl Drop for Live {
    fn drop(&mut self) {
        self.0.live_instances.fetch_sub(1, Ordering::SeqCst);
    }
}

/// A saved FMU state (fmi2GetFMUstate, fmi2DeSerializeFMUstate) of one
/// instance. Dropping it hands it back to the instance, which frees it
/// (fmi2FreeFMUstate) at its next call, or frees it with itself.
pub struct State {
    returned: Arc<ReturnedStates>,
    id: StateId,
    instance: String,
}

impl Drop for State {
    fn drop(&mut self) {
        self.returned.give_back(self.id);
    }
}

/// The states of one instance dropped since its last call.
#[derive(Default)]
struct ReturnedStates {
    /// Set when `ids` may hold something: the one thing a call reads.
    pending: AtomicBool,
    ids: Mutex<Vec<StateId>>,
}

impl ReturnedStates {
    fn ids(&self) -> std::sync::MutexGuard<'_, Vec<StateId>> {
        // A push or a take cannot leave the list half done.
        self.ids.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn give_back(&self, id: StateId) {
        self.ids().push(id);
        self.pending.store(true, Ordering::Release);
    }

    /// The states given back so far.
    fn take(&self) -> Vec<StateId> {
        if !self.pending.load(Ordering::Acquire) {
            return Vec::new();
        }
        // Cleared first: a state given back meanwhile sets it again.
        self.pending.store(false, Ordering::Release);
        std::mem::take(&mut *self.ids())
    }
}

impl fmt::Debug for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "State of instance '{}'", self.instance)
    }
}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Instance '{}' of {}",
            self.name, self.fmu.0.description.model_name
        )
    }
}

/// How an FMI call failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Failure {
    /// It returned fmi2Discard, fmi2Error or fmi2Fatal.
    Status(Fmi2Error),
    /// It returned a number that is no fmi2Status.
    InvalidStatus(i32),
    /// fmi2Instantiate returned NULL.
    NoInstance,
    /// The harness did not call it: the arguments or the model
    /// description's capability flags rule the call out (the text says how).
    Refused(String),
    /// It returned fmi2OK or fmi2Warning with a result that breaks a rule.
    BadResult(String),
}

/// A failed FMI call: which instance, which function, how, and what the FMU
/// logged during the call.
#[derive(Clone, Debug, PartialEq)]
pub struct CallError {
    pub instance: String,
    /// The FMI function, e.g. `fmi2DoStep`.
    pub function: &'static str,
    pub failure: Failure,
    pub messages: Vec<LogRecord>,
}

impl CallError {
    /// The status to act on: the one returned, else fmi2Error (fmi2Fatal for
    /// a status that is none, as nothing is known of the instance then).
    pub fn status(&self) -> Fmi2Error {
        match self.failure {
            Failure::Status(s) => s,
            Failure::InvalidStatus(_) => Fmi2Error::Fatal,
            Failure::NoInstance | Failure::Refused(_) | Failure::BadResult(_) => Fmi2Error::Error,
        }
    }
}

impl fmt::Display for CallError {
    /// `instance 'gen': fmi2DoStep returned fmi2Error: <the FMU's messages>`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "instance '{}': {} ", self.instance, self.function)?;
        match &self.failure {
            Failure::Status(s) => write!(f, "returned {}", s.name())?,
            Failure::InvalidStatus(code) => {
                write!(f, "returned {code}, which is no fmi2Status (0..4)")?
            }
            Failure::NoInstance => write!(f, "returned NULL")?,
            Failure::Refused(why) => return write!(f, "not called: {why}"),
            Failure::BadResult(why) => write!(f, "{why}")?,
        }
        if self.messages.is_empty() {
            return write!(f, " (the FMU logged nothing)");
        }
        let texts: Vec<&str> = self.messages.iter().map(|r| r.message.as_str()).collect();
        write!(f, ": {}", texts.join("; "))
    }
}

impl std::error::Error for CallError {}

/// Refuses a call whose two slices differ in length.
fn same_length(vrs: usize, values: usize) -> Result<(), String> {
    if vrs == values {
        Ok(())
    } else {
        Err(format!("{vrs} value references but {values} values"))
    }
}

impl Instance {
    pub(super) fn new(
        fmu: Arc<Unpacked>,
        name: &str,
        logging_on: bool,
    ) -> Result<Instance, CallError> {
        let function = "fmi2Instantiate";
        let book = Arc::new(LogBook::new(name));
        let refuse = |why: String| CallError {
            instance: name.to_string(),
            function,
            failure: Failure::Refused(why),
            messages: Vec::new(),
        };
        if name.trim().is_empty() {
            return Err(refuse("the instance name is empty".into()));
        }
        let c = |what: &str, text: &str| {
            CString::new(text).map_err(|_| refuse(format!("the {what} contains a NUL character")))
        };
        let args = InstantiateArgs {
            name: c("instance name", name)?,
            guid: c("GUID", &fmu.description.guid)?,
            resource_location: c("resource location", &fmu.resource_location)?,
            logging_on,
        };
        // Counted before instantiating, so two threads cannot both pass.
        let before = fmu.live_instances.fetch_add(1, Ordering::SeqCst);
        let live = Live(fmu);
        let co_simulation = &live.0.description.co_simulation;
        if co_simulation.can_be_instantiated_only_once_per_process && before > 0 {
            return Err(refuse(format!(
                "{} declares canBeInstantiatedOnlyOncePerProcess=\"true\" and has an instance \
                 already (open the .fmu again for another copy of its binary)",
                live.0.path.display()
            )));
        }
        match Component::instantiate(Arc::clone(&live.0.binary), args, Arc::clone(&book)) {
            Some(component) => Ok(Instance {
                component,
                returned: Arc::default(),
                book,
                name: name.to_string(),
                fmu: live,
                booleans: Vec::new(),
            }),
            None => Err(CallError {
                instance: name.to_string(),
                function,
                failure: Failure::NoInstance,
                messages: book.take(),
            }),
        }
    }

    /// The instance name it was instantiated with.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn description(&self) -> &ModelDescription {
        &self.fmu.0.description
    }

    /// Removes and returns the messages the FMU logged so far: the newest
    /// of them, within [`crate::fmu::MAX_KEPT_BYTES`].
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.book.take()
    }

    fn error(&self, function: &'static str, failure: Failure, mark: usize) -> CallError {
        CallError {
            instance: self.name.clone(),
            function,
            failure,
            messages: self.book.since(mark),
        }
    }

    /// A call the harness did not make, so the FMU logged nothing for it.
    fn refuse(&self, function: &'static str, why: String) -> CallError {
        CallError {
            instance: self.name.clone(),
            function,
            failure: Failure::Refused(why),
            messages: Vec::new(),
        }
    }

    /// Interprets a returned status; `mark` is where the call's messages
    /// begin in the log.
    fn check(
        &self,
        function: &'static str,
        code: c_int,
        mark: usize,
    ) -> Result<Fmi2Res, CallError> {
        let failure = match result_of(code) {
            Some(Ok(res)) => return Ok(res),
            Some(Err(e)) => Failure::Status(e),
            None => Failure::InvalidStatus(code),
        };
        Err(self.error(function, failure, mark))
    }

    /// Makes one call and interprets its status. After fmi2Fatal (or a
    /// status that is none) the instance is abandoned: the standard allows no
    /// further call, so later ones are refused without reaching the FMU.
    fn call(
        &mut self,
        function: &'static str,
        body: impl FnOnce(&mut Component) -> c_int,
    ) -> Result<Fmi2Res, CallError> {
        let component = self.component();
        if component.is_abandoned() {
            return Err(self.refuse(
                function,
                "the instance returned fmi2Fatal before, after which FMI 2.0 allows no call; \
                 it is left unfreed"
                    .into(),
            ));
        }
        let mark = self.book.len();
        let code = body(&mut self.component);
        let result = self.check(function, code, mark);
        if let Err(e) = &result
            && e.status() == Fmi2Error::Fatal
        {
            self.component.abandon();
        }
        result
    }

    /// The component, after freeing the states given back since the last
    /// call (statuses ignored, as in a drop; the FMU's messages are logged).
    fn component(&mut self) -> &mut Component {
        for id in self.returned.take() {
            let _ = self.component.free_state(id);
        }
        &mut self.component
    }

    /// fmi2SetDebugLogging: `categories` empty means all of them.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<Fmi2Res, CallError> {
        let function = "fmi2SetDebugLogging";
        let names = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.refuse(function, "a category contains a NUL character".into()))?;
        let names: Vec<&CStr> = names.iter().map(CString::as_c_str).collect();
        self.call(function, |c| c.set_debug_logging(logging_on, &names))
    }

    /// fmi2SetupExperiment with no tolerance; `stop` `None` for no stop time.
    pub fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Fmi2Res, CallError> {
        self.call("fmi2SetupExperiment", |c| c.setup_experiment(start, stop))
    }

    pub fn enter_initialization_mode(&mut self) -> Result<Fmi2Res, CallError> {
        self.call(
            "fmi2EnterInitializationMode",
            Component::enter_initialization_mode,
        )
    }

    pub fn exit_initialization_mode(&mut self) -> Result<Fmi2Res, CallError> {
        self.call(
            "fmi2ExitInitializationMode",
            Component::exit_initialization_mode,
        )
    }

    pub fn terminate(&mut self) -> Result<Fmi2Res, CallError> {
        self.call("fmi2Terminate", Component::terminate)
    }

    pub fn reset(&mut self) -> Result<Fmi2Res, CallError> {
        self.call("fmi2Reset", Component::reset)
    }

    /// fmi2DoStep from `current_time` over `step_size`.
    pub fn do_step(&mut self, current_time: f64, step_size: f64) -> Result<Fmi2Res, CallError> {
        self.call("fmi2DoStep", |c| c.do_step(current_time, step_size))
    }

    /// fmi2GetReal: `values[i]` receives value reference `vrs[i]`.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2GetReal";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        self.call(function, |c| c.get_real(vrs, values))
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2GetInteger";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        self.call(function, |c| c.get_integer(vrs, values))
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2GetBoolean";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        let mut raw = std::mem::take(&mut self.booleans);
        raw.clear();
        raw.resize(vrs.len(), 0);
        let status = self.call(function, |c| c.get_boolean(vrs, &mut raw));
        if status.is_ok() {
            for (value, r) in values.iter_mut().zip(&raw) {
                *value = *r != 0;
            }
        }
        self.booleans = raw;
        status
    }

    /// fmi2GetString; a NULL string from the FMU is an error.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2GetString";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        let mark = self.book.len();
        let (code, texts) = self.component().get_string(vrs);
        let status = self.check(function, code, mark)?;
        for ((value, text), vr) in values.iter_mut().zip(texts).zip(vrs) {
            *value = text.ok_or_else(|| {
                let why = format!("returned NULL for value reference {vr}");
                self.error(function, Failure::BadResult(why), mark)
            })?;
        }
        Ok(status)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2SetReal";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        self.call(function, |c| c.set_real(vrs, values))
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2SetInteger";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        self.call(function, |c| c.set_integer(vrs, values))
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2SetBoolean";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        let mut raw = std::mem::take(&mut self.booleans);
        raw.clear();
        raw.extend(values.iter().map(|&b| c_int::from(b)));
        let status = self.call(function, |c| c.set_boolean(vrs, &raw));
        self.booleans = raw;
        status
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<Fmi2Res, CallError> {
        let function = "fmi2SetString";
        same_length(vrs.len(), values.len()).map_err(|why| self.refuse(function, why))?;
        let texts = values
            .iter()
            .zip(vrs)
            .map(|(v, vr)| {
                CString::new(*v).map_err(|_| {
                    let why =
                        format!("the value for value reference {vr} contains a NUL character");
                    self.refuse(function, why)
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let texts: Vec<&CStr> = texts.iter().map(CString::as_c_str).collect();
        self.call(function, |c| c.set_string(vrs, &texts))
    }

    /// Refuses a state function the model description rules out.
    fn capable(&self, function: &'static str, serialize: bool) -> Result<(), CallError> {
        let cs = &self.description().co_simulation;
        let (flag, value) = if serialize {
            ("canSerializeFMUstate", cs.can_serialize_fmu_state)
        } else {
            ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state)
        };
        if value {
            Ok(())
        } else {
            let why = format!("the model description declares {flag}=\"false\"");
            Err(self.refuse(function, why))
        }
    }

    /// Wraps a state the FMU returned with `code`.
    fn new_state(
        &self,
        function: &'static str,
        (code, id): (c_int, Option<StateId>),
        mark: usize,
    ) -> Result<State, CallError> {
        let state = id.map(|id| State {
            returned: Arc::clone(&self.returned),
            id,
            instance: self.name.clone(),
        });
        // Wrapped first, so that a state returned with an error is freed too.
        self.check(function, code, mark)?;
        state.ok_or_else(|| {
            let why = "returned no state (NULL)".to_string();
            self.error(function, Failure::BadResult(why), mark)
        })
    }

    /// The id of `state` if it belongs to this instance.
    fn own(&self, function: &'static str, state: &State) -> Result<StateId, CallError> {
        if Arc::ptr_eq(&state.returned, &self.returned) {
            Ok(state.id)
        } else {
            let why = format!("the state belongs to instance '{}'", state.instance);
            Err(self.refuse(function, why))
        }
    }

    /// fmi2GetFMUstate: a copy of the instance's state. (A warning's
    /// messages are in the log.)
    pub fn get_state(&mut self) -> Result<State, CallError> {
        let function = "fmi2GetFMUstate";
        self.capable(function, false)?;
        let mark = self.book.len();
        let made = self.component().get_state();
        self.new_state(function, made, mark)
    }

    /// fmi2SetFMUstate: back to `state`, a state of this instance.
    pub fn set_state(&mut self, state: &State) -> Result<Fmi2Res, CallError> {
        let function = "fmi2SetFMUstate";
        let id = self.own(function, state)?;
        let mark = self.book.len();
        let code = self.component().set_state(id);
        match code {
            Some(code) => self.check(function, code, mark),
            None => Err(self.refuse(function, "the state was freed".into())),
        }
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate: the bytes of
    /// `state`, for [`Self::deserialize_state`] in this or a later process.
    pub fn serialize_state(&mut self, state: &State) -> Result<Vec<u8>, CallError> {
        let (size_function, function) = ("fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate");
        self.capable(size_function, true)?;
        let id = self.own(size_function, state)?;
        let freed = |this: &Self| this.refuse(function, "the state was freed".into());
        let mark = self.book.len();
        let sized = self.component().serialized_state_size(id);
        let (code, size) = sized.ok_or_else(|| freed(self))?;
        self.check(size_function, code, mark)?;
        let mut bytes = vec![0u8; size];
        let mark = self.book.len();
        let code = self.component().serialize_state(id, &mut bytes);
        self.check(function, code.ok_or_else(|| freed(self))?, mark)?;
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate: a state of this instance from `bytes`.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<State, CallError> {
        let function = "fmi2DeSerializeFMUstate";
        self.capable(function, true)?;
        let mark = self.book.len();
        let made = self.component().deserialize_state(bytes);
        self.new_state(function, made, mark)
    }
}
