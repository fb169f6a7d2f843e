//! An FMI 2.0 co-simulation instance: the state machine checked in one place
//! ([`Instance::enter`]), logging as the FMI 2.0 categories say, and FMU
//! states, over the version-neutral [`Core`].

use super::description::guid;
use super::state_machine::{Fmi2, Function, State, StatusKind};
use crate::core::{CallNames, Core, Outputs};
use crate::log::{EVENTS, Logger};
use crate::model::{Environment, Model};
use crate::session::Session;
#[cfg(test)]
use crate::snapshot;
use crate::variables::Kind;
use crate::variant::{Variant, VariantError};
use fmi_abi::{Fmi2Error, Fmi2Res, Fmi2Result, LogStatus};
use std::any::Any;
use std::fmt;

/// The object-safe face of an instance, as the C functions drive it.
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

/// The FMI 2.0 functions the core's messages name.
static CALL_NAMES: CallNames = CallNames {
    exit_initialization_mode: "fmi2ExitInitializationMode",
    do_step: "fmi2DoStep",
};

pub struct Instance<M: Model> {
    s: Session<M, Fmi2>,
}

impl<M: Model> Instance<M> {
    /// An instance of the model's default variant.
    pub fn new(
        name: &str,
        logger: Box<dyn Logger>,
        logging_on: bool,
        environment: Environment,
    ) -> Self {
        let core = Core::new(environment, &CALL_NAMES);
        Instance {
            s: Session::new(name, logger, logging_on, State::Instantiated, core),
        }
    }

    /// An instance of `variant`.
    pub fn varied(
        name: &str,
        logger: Box<dyn Logger>,
        logging_on: bool,
        environment: Environment,
        variant: &Variant,
    ) -> Result<Self, VariantError> {
        let core = Core::varied(environment, variant, &CALL_NAMES)?;
        Ok(Instance {
            s: Session::new(name, logger, logging_on, State::Instantiated, core),
        })
    }

    pub fn state(&self) -> State {
        self.s.state
    }

    pub fn instance_name(&self) -> &str {
        self.s.instance_name()
    }

    /// fmi2Discard for a status the slave cannot give; the state is unchanged.
    fn discard_status(&self, f: Function, kind: Option<StatusKind>) -> Fmi2Error {
        let kind = kind.map_or("an unknown fmi2StatusKind".to_string(), |k| {
            format!("{k:?}")
        });
        self.s.log(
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

    /// What a get may do to the outputs in `state`.
    #[inline]
    fn outputs(state: State) -> Outputs {
        match state {
            State::InitializationMode => Outputs::Configure,
            State::StepComplete => Outputs::Evaluate,
            _ => Outputs::Keep,
        }
    }

    /// Parameters may be set until initialization ends.
    #[inline]
    fn parameters_open(&self) -> bool {
        matches!(
            self.s.state,
            State::Instantiated | State::InitializationMode
        )
    }

    #[inline]
    fn get<T>(
        &mut self,
        f: Function,
        kind: Kind,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&crate::variables::Values, usize) -> T,
    ) -> Fmi2Result {
        self.s.enter(f)?;
        let state = self.s.state;
        let result = self
            .s
            .core
            .get(kind, vrs, out, || Self::outputs(state), read);
        self.s.checked(f, result)?;
        Ok(Fmi2Res::Ok)
    }

    #[inline]
    fn set<T: Copy + fmt::Display>(
        &mut self,
        f: Function,
        kind: Kind,
        vrs: &[u32],
        values: &[T],
        finite: impl Fn(T) -> bool,
        write: impl Fn(&mut crate::variables::Values, usize, T),
    ) -> Fmi2Result {
        self.s.enter(f)?;
        let open = self.parameters_open();
        let result = self.s.core.set(kind, vrs, values, open, finite, write);
        self.s.checked(f, result)?;
        Ok(Fmi2Res::Ok)
    }
}

impl<M: Model> Fmu for Instance<M> {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Fmi2Result {
        self.s
            .set_debug_logging(Function::SetDebugLogging, on, categories)
    }

    fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Fmi2Result {
        let f = Function::SetupExperiment;
        self.s.enter(f)?;
        let result = self.s.core.setup(start_time, stop_time);
        self.s.checked(f, result)?;
        Ok(Fmi2Res::Ok)
    }

    fn enter_initialization_mode(&mut self) -> Fmi2Result {
        self.s.enter(Function::EnterInitializationMode)?;
        self.s.state = State::InitializationMode;
        Ok(Fmi2Res::Ok)
    }

    fn exit_initialization_mode(&mut self) -> Fmi2Result {
        let f = Function::ExitInitializationMode;
        self.s.enter(f)?;
        let result = self.s.core.start();
        self.s.checked(f, result)?;
        self.s.state = State::StepComplete;
        Ok(Fmi2Res::Ok)
    }

    fn terminate(&mut self) -> Fmi2Result {
        self.s.enter(Function::Terminate)?;
        self.s.state = State::Terminated;
        Ok(Fmi2Res::Ok)
    }

    fn reset(&mut self) -> Fmi2Result {
        self.s.enter(Function::Reset)?;
        self.s.core.reset();
        self.s.state = State::Instantiated;
        Ok(Fmi2Res::Ok)
    }

    fn free_instance(&mut self) {
        // The state check only logs: freeing always goes ahead.
        let _ = self.s.enter(Function::FreeInstance);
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
        self.s.enter(f)?;
        let result = self.s.core.get_strings(vrs, out);
        self.s.checked(f, result)?;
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
        self.s.get_state(Function::GetFMUstate)
    }

    fn update_state(&mut self, state: &mut (dyn Any + Send)) -> Fmi2Result {
        self.s.update_state(Function::GetFMUstate, state)
    }

    fn set_state(&mut self, state: &(dyn Any + Send)) -> Fmi2Result {
        self.s.set_state(Function::SetFMUstate, state)
    }

    fn free_state(&mut self) -> Fmi2Result {
        self.s.enter(Function::FreeFMUstate)?;
        Ok(Fmi2Res::Ok)
    }

    fn serialize_state(
        &mut self,
        f: Function,
        state: &(dyn Any + Send),
    ) -> Result<Vec<u8>, Fmi2Error> {
        self.s.serialize_state(f, state, guid::<M>())
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Fmi2Error> {
        self.s
            .deserialize_state(Function::DeSerializeFMUstate, bytes, guid::<M>())
    }

    fn do_step(&mut self, current_time: f64, step_size: f64) -> Fmi2Result {
        let f = Function::DoStep;
        self.s.enter(f)?;
        let mut notes = Vec::new();
        let collect = self.s.logging[EVENTS].then_some(&mut notes);
        let result = self.s.core.do_step(current_time, step_size, collect);
        self.s.checked(f, result)?;
        for note in notes {
            self.s.log(LogStatus::Ok, "logEvents", &note);
        }
        Ok(Fmi2Res::Ok)
    }

    fn real_status(&mut self, kind: StatusKind) -> Result<f64, Fmi2Error> {
        let f = Function::GetRealStatus;
        self.s.enter(f)?;
        if kind != StatusKind::LastSuccessfulTime {
            return Err(self.discard_status(f, Some(kind)));
        }
        Ok(self.s.core.time())
    }

    fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Fmi2Error> {
        let f = Function::GetBooleanStatus;
        self.s.enter(f)?;
        if kind != StatusKind::Terminated {
            return Err(self.discard_status(f, Some(kind)));
        }
        // The slave never asks to end the simulation.
        Ok(false)
    }

    fn unavailable_status(&mut self, f: Function, kind: Option<StatusKind>) -> Fmi2Result {
        self.s.enter(f)?;
        Err(self.discard_status(f, kind))
    }

    fn unsupported(&mut self, f: Function, reason: &str) -> Fmi2Result {
        self.s.enter(f)?;
        Err(self.s.error(
            f,
            &format!("not supported by this FMU ({reason} in its model description)"),
        ))
    }

    fn fail(&mut self, f: Function, message: &str) -> Fmi2Error {
        self.s.error(f, message)
    }

    fn panicked(&mut self, f: Function, message: &str) -> Fmi2Error {
        self.s.panicked(f, message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Counter;

    struct Silent;
    impl Logger for Silent {
        fn log(&self, _: LogStatus, _: &str, _: &str) {}
    }

    fn stepping() -> Instance<Counter> {
        let mut i =
            Instance::<Counter>::new("counter", Box::new(Silent), false, Environment::default());
        i.setup_experiment(0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

    /// Found by the fuzzer: a deserialized state could hold the Fatal phase
    /// and leave the instance unusable (even for fmi2Reset).
    #[test]
    fn a_state_can_never_restore_the_fatal_phase() {
        let mut i = stepping();
        let mut saved = i.s.saved();
        saved.phase = State::Fatal;
        let forged = snapshot::encode(&saved, guid::<Counter>());
        let err = i.deserialize_state(&forged).unwrap_err();
        assert_eq!(err, Fmi2Error::Error);
        assert_eq!(i.state(), State::Error);
        i.reset().unwrap();
        assert_eq!(i.state(), State::Instantiated);
    }

    #[test]
    fn a_flipped_bit_anywhere_is_rejected() {
        let mut i = stepping();
        i.set_real(&[1], &[2.5]).unwrap();
        i.do_step(0.0, 1.0).unwrap();
        let bytes = snapshot::encode(&i.s.saved(), guid::<Counter>());
        let (layout, env) = (&i.s.core.layout, &i.s.core.environment);
        let decode = |bytes: &[u8]| {
            snapshot::decode::<Counter, State>(
                bytes,
                guid::<Counter>(),
                &layout.table,
                &layout.vars,
                env,
            )
        };
        for at in (0..bytes.len()).step_by(7) {
            let mut corrupt = bytes.clone();
            corrupt[at] ^= 0x10;
            assert!(decode(&corrupt).is_err(), "flip at {at}");
        }
        let decoded = decode(&bytes);
        assert_eq!(
            decoded.unwrap().data.model.unwrap(),
            Counter {
                total: 2.5,
                samples: 1
            }
        );
    }

    #[derive(Clone, Default)]
    struct Kept(std::sync::Arc<std::sync::Mutex<Vec<(LogStatus, String)>>>);
    impl Logger for Kept {
        fn log(&self, status: LogStatus, _: &str, message: &str) {
            self.0.lock().unwrap().push((status, message.to_string()));
        }
    }

    #[test]
    fn an_unknown_log_category_is_a_warning_and_the_known_ones_are_set() {
        let kept = Kept::default();
        let mut i = Instance::<Counter>::new(
            "counter",
            Box::new(kept.clone()),
            false,
            Environment::default(),
        );
        assert_eq!(
            i.set_debug_logging(true, &["logAll", "logCalls"]),
            Ok(Fmi2Res::Warning)
        );
        assert_eq!(i.state(), State::Instantiated, "the instance goes on");
        i.setup_experiment(0.0, None).unwrap();
        let log = kept.0.lock().unwrap();
        assert_eq!(log[0].0, LogStatus::Warning);
        assert!(
            log[0]
                .1
                .starts_with("fmi2SetDebugLogging: unknown log category 'logAll', ignored"),
            "{log:?}"
        );
        assert_eq!(
            log[1],
            (LogStatus::Ok, "fmi2SetupExperiment".into()),
            "logCalls is on"
        );
    }

    #[test]
    fn a_step_commits_the_inputs_and_the_clock_follows() {
        let mut i = stepping();
        let mut y = [0.0];
        for n in 0..3 {
            i.set_real(&[1], &[1.5]).unwrap();
            i.do_step(f64::from(n), 1.0).unwrap();
        }
        i.get_real(&[2], &mut y).unwrap();
        assert_eq!(y, [4.5]);
        assert_eq!(i.real_status(StatusKind::LastSuccessfulTime), Ok(3.0));
        assert_eq!(i.do_step(5.0, 1.0), Err(Fmi2Error::Error));
    }
}
