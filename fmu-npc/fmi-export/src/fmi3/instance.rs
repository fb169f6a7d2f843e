//! An FMI 3.0 co-simulation instance: the state machine checked in one place
//! ([`Instance::enter`]), arrays as one variable each, logging by the same
//! categories as FMI 2.0, and FMU states, over the version-neutral [`Core`].

use super::description::token;
use super::state_machine::{Fmi3, Function, State};
use super::variables::{declared, time_reference, type_name};
use crate::core::{CallNames, Core, Outputs};
use crate::log::{EVENTS, Logger};
use crate::model::{Environment, Model};
use crate::session::Session;
use crate::variables::{Kind, Values};
use crate::variant::{Variant, VariantError};
use fmi_abi::{Fmi2Error as Error, Fmi2Res as Res, Fmi2Result as Status, LogStatus};
use std::any::Any;
use std::fmt;

/// The object-safe face of an instance, as the C functions drive it. FMI
/// 3.0's status codes are FMI 2.0's (OK, Warning, Discard, Error, Fatal).
pub trait Fmu: Send {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status;
    fn enter_initialization_mode(&mut self, start_time: f64, stop_time: Option<f64>) -> Status;
    fn exit_initialization_mode(&mut self) -> Status;
    fn terminate(&mut self) -> Status;
    fn reset(&mut self) -> Status;
    fn free_instance(&mut self);
    fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Status;
    fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Status;
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status;
    /// The strings of `vrs`, `n_values` of them.
    fn get_string(&mut self, vrs: &[u32], n_values: usize, out: &mut Vec<String>) -> Status;
    fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status;
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status;
    /// A get or set of a type no variable of these FMUs has (Float32, the
    /// other integer types, Binary, Clock): fine for no value reference.
    fn typeless(&mut self, f: Function, type_name: &str, vrs: &[u32]) -> Status;
    fn get_state(&mut self) -> Result<Box<dyn Any + Send>, Error>;
    /// fmi3GetFMUState into a state handle this instance's model made before.
    fn update_state(&mut self, state: &mut (dyn Any + Send)) -> Status;
    fn set_state(&mut self, state: &(dyn Any + Send)) -> Status;
    fn free_state(&mut self) -> Status;
    fn serialize_state(&mut self, f: Function, state: &(dyn Any + Send)) -> Result<Vec<u8>, Error>;
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Error>;
    /// One communication step; the time reached (`lastSuccessfulTime`).
    fn do_step(&mut self, current_time: f64, step_size: f64) -> Result<f64, Error>;
    /// A function this FMU does not provide ([`Function::unsupported`]).
    fn unsupported(&mut self, f: Function) -> Status;
    /// Reports a bad argument found before the call could run.
    fn fail(&mut self, f: Function, message: &str) -> Error;
    /// Reports a caught panic; the instance is unusable afterwards.
    fn panicked(&mut self, f: Function, message: &str) -> Error;
}

/// The FMI 3.0 functions the core's messages name.
static CALL_NAMES: CallNames = CallNames {
    exit_initialization_mode: "fmi3ExitInitializationMode",
    do_step: "fmi3DoStep",
};

/// An FMI 3.0 variable as a get or set finds it by its value reference.
#[derive(Clone, Copy)]
struct Entry {
    kind: Kind,
    /// Its values: the elements of an array, 1 for a scalar.
    len: usize,
    /// The independent variable `time`, which the core does not hold.
    time: bool,
}

pub struct Instance<M: Model> {
    s: Session<M, Fmi3>,
    /// By value reference: the variable it declares, `None` for the other
    /// elements of an array.
    entries: Vec<Option<Entry>>,
    /// 0, 1, 2, ...: the table's value references, sliced for an array.
    references: Vec<u32>,
    /// The table's value references a set names, reused between calls.
    expanded: Vec<u32>,
}

impl<M: Model> Instance<M> {
    /// An instance of `variant`.
    pub fn varied(
        name: &str,
        logger: Box<dyn Logger>,
        logging_on: bool,
        environment: Environment,
        variant: &Variant,
    ) -> Result<Self, VariantError> {
        let core = Core::varied(environment, variant, &CALL_NAMES)?;
        let table = &core.layout.table;
        let time = time_reference(table);
        let mut entries = vec![None; time as usize + 1];
        for d in declared(table) {
            let (kind, len) = (d.first().kind, d.elements.len());
            entries[d.value_reference() as usize] = Some(Entry {
                kind,
                len,
                time: false,
            });
        }
        entries[time as usize] = Some(Entry {
            kind: Kind::Real,
            len: 1,
            time: true,
        });
        Ok(Instance {
            s: Session::new(name, logger, logging_on, State::Instantiated, core),
            entries,
            references: (0..time).collect(),
            expanded: Vec::new(),
        })
    }

    pub fn state(&self) -> State {
        self.s.state
    }

    pub fn instance_name(&self) -> &str {
        self.s.instance_name()
    }

    /// What a get may do to the outputs in `state`.
    fn outputs(state: State) -> Outputs {
        match state {
            State::InitializationMode => Outputs::Configure,
            State::StepMode => Outputs::Evaluate,
            _ => Outputs::Keep,
        }
    }

    /// Why `vr` is no variable of the type `wanted`.
    #[cold]
    fn bad_reference(&self, vr: u32, wanted: &str) -> String {
        match self.entries.get(vr as usize).copied().flatten() {
            Some(entry) => {
                let variable = match entry.time {
                    true => "time",
                    false => &self.s.core.layout.table.variables()[vr as usize].name,
                };
                let variable = variable.split('[').next().unwrap_or(variable);
                format!(
                    "value reference {vr} is {} '{variable}', not {wanted}",
                    type_name(entry.kind)
                )
            }
            None => format!(
                "unknown value reference {vr}: no variable of {}'s FMI 3.0 model description \
                 has it (an array has one value reference, its first element's)",
                M::IDENTIFIER
            ),
        }
    }

    /// The variables `vrs` names, each of `kind`, holding `n_values` values
    /// in all; or the message naming the first that is not.
    fn entries_of(&self, kind: Kind, vrs: &[u32], n_values: usize) -> Result<Vec<Entry>, String> {
        let mut found = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            match self.entries.get(vr as usize).copied().flatten() {
                Some(entry) if entry.kind == kind => found.push(entry),
                _ => return Err(self.bad_reference(vr, type_name(kind))),
            }
        }
        let total: usize = found.iter().map(|e| e.len).sum();
        if total != n_values {
            return Err(format!(
                "nValues = {n_values}, but the {} value reference(s) name {total} values \
                 (an array counts its elements)",
                vrs.len()
            ));
        }
        Ok(found)
    }

    fn get<T>(
        &mut self,
        f: Function,
        kind: Kind,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Values, usize) -> T,
        time: impl Fn(f64) -> T,
    ) -> Status {
        self.s.enter(f)?;
        let entries = self.entries_of(kind, vrs, out.len());
        let entries = self.s.checked(f, entries)?;
        let state = self.s.state;
        let mut at = 0;
        for (&vr, entry) in vrs.iter().zip(entries) {
            let values = &mut out[at..at + entry.len];
            if entry.time {
                values[0] = time(self.s.core.time());
            } else {
                let references = &self.references[vr as usize..vr as usize + entry.len];
                let outputs = || Self::outputs(state);
                let got = self.s.core.get(kind, references, values, outputs, &read);
                self.s.checked(f, got)?;
            }
            at += entry.len;
        }
        Ok(Res::Ok)
    }

    /// The table's value references of the variables `vrs` names, checked
    /// to hold `n_values` values of `kind` that may be set.
    fn expand(&mut self, kind: Kind, vrs: &[u32], n_values: usize) -> Result<Vec<u32>, String> {
        let entries = self.entries_of(kind, vrs, n_values)?;
        let mut expanded = std::mem::take(&mut self.expanded);
        expanded.clear();
        for (&vr, entry) in vrs.iter().zip(entries) {
            if entry.time {
                self.expanded = expanded;
                return Err("'time' is the independent variable: it cannot be set".into());
            }
            expanded.extend(vr..vr + entry.len as u32);
        }
        Ok(expanded)
    }

    fn set<T: Copy + fmt::Display>(
        &mut self,
        f: Function,
        kind: Kind,
        vrs: &[u32],
        values: &[T],
        finite: impl Fn(T) -> bool,
        write: impl Fn(&mut Values, usize, T),
    ) -> Status {
        self.s.enter(f)?;
        let expanded = self.expand(kind, vrs, values.len());
        let expanded = self.s.checked(f, expanded)?;
        let open = matches!(
            self.s.state,
            State::Instantiated | State::InitializationMode
        );
        let result = self
            .s
            .core
            .set(kind, &expanded, values, open, finite, write);
        self.expanded = expanded;
        self.s.checked(f, result)?;
        Ok(Res::Ok)
    }
}

impl<M: Model> Fmu for Instance<M> {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        self.s
            .set_debug_logging(Function::SetDebugLogging, on, categories)
    }

    fn enter_initialization_mode(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        let f = Function::EnterInitializationMode;
        self.s.enter(f)?;
        let result = self.s.core.setup(start_time, stop_time);
        self.s.checked(f, result)?;
        self.s.state = State::InitializationMode;
        Ok(Res::Ok)
    }

    fn exit_initialization_mode(&mut self) -> Status {
        let f = Function::ExitInitializationMode;
        self.s.enter(f)?;
        let result = self.s.core.start();
        self.s.checked(f, result)?;
        self.s.state = State::StepMode;
        Ok(Res::Ok)
    }

    fn terminate(&mut self) -> Status {
        self.s.enter(Function::Terminate)?;
        self.s.state = State::Terminated;
        Ok(Res::Ok)
    }

    fn reset(&mut self) -> Status {
        self.s.enter(Function::Reset)?;
        self.s.core.reset();
        self.s.state = State::Instantiated;
        Ok(Res::Ok)
    }

    fn free_instance(&mut self) {
        // The state check only logs: freeing always goes ahead.
        let _ = self.s.enter(Function::FreeInstance);
    }

    fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        let f = Function::GetFloat64;
        self.get(f, Kind::Real, vrs, out, |v, s| v.real[s], |t| t)
    }

    fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        let read = |v: &Values, s: usize| v.integer[s];
        self.get(Function::GetInt32, Kind::Integer, vrs, out, read, |_| 0)
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        let read = |v: &Values, s: usize| v.boolean[s];
        self.get(Function::GetBoolean, Kind::Boolean, vrs, out, read, |_| {
            false
        })
    }

    fn get_string(&mut self, vrs: &[u32], n_values: usize, out: &mut Vec<String>) -> Status {
        let f = Function::GetString;
        self.s.enter(f)?;
        let expanded = self.expand(Kind::String, vrs, n_values);
        let expanded = self.s.checked(f, expanded)?;
        let result = self.s.core.get_strings(&expanded, out);
        self.expanded = expanded;
        self.s.checked(f, result)?;
        Ok(Res::Ok)
    }

    fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let write = |v: &mut Values, s: usize, x: f64| v.real[s] = x;
        self.set(
            Function::SetFloat64,
            Kind::Real,
            vrs,
            values,
            f64::is_finite,
            write,
        )
    }

    fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        let write = |v: &mut Values, s: usize, x: i32| v.integer[s] = x;
        self.set(
            Function::SetInt32,
            Kind::Integer,
            vrs,
            values,
            |_| true,
            write,
        )
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        let write = |v: &mut Values, s: usize, x: bool| v.boolean[s] = x;
        self.set(
            Function::SetBoolean,
            Kind::Boolean,
            vrs,
            values,
            |_| true,
            write,
        )
    }

    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        let write = |v: &mut Values, s: usize, x: &str| v.string[s] = x.to_string();
        self.set(
            Function::SetString,
            Kind::String,
            vrs,
            values,
            |_| true,
            write,
        )
    }

    fn typeless(&mut self, f: Function, type_name: &str, vrs: &[u32]) -> Status {
        self.s.enter(f)?;
        match vrs.first() {
            None => Ok(Res::Ok),
            Some(&vr) => {
                let message = self.bad_reference(vr, type_name);
                Err(self.s.error(f, &message))
            }
        }
    }

    fn get_state(&mut self) -> Result<Box<dyn Any + Send>, Error> {
        self.s.get_state(Function::GetFMUState)
    }

    fn update_state(&mut self, state: &mut (dyn Any + Send)) -> Status {
        self.s.update_state(Function::GetFMUState, state)
    }

    fn set_state(&mut self, state: &(dyn Any + Send)) -> Status {
        self.s.set_state(Function::SetFMUState, state)
    }

    fn free_state(&mut self) -> Status {
        self.s.enter(Function::FreeFMUState)?;
        Ok(Res::Ok)
    }

    fn serialize_state(&mut self, f: Function, state: &(dyn Any + Send)) -> Result<Vec<u8>, Error> {
        self.s.serialize_state(f, state, token::<M>())
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Error> {
        self.s
            .deserialize_state(Function::DeserializeFMUState, bytes, token::<M>())
    }

    fn do_step(&mut self, current_time: f64, step_size: f64) -> Result<f64, Error> {
        let f = Function::DoStep;
        self.s.enter(f)?;
        let mut notes = Vec::new();
        let collect = self.s.logging[EVENTS].then_some(&mut notes);
        let result = self.s.core.do_step(current_time, step_size, collect);
        self.s.checked(f, result)?;
        for note in notes {
            self.s.log(LogStatus::Ok, "logEvents", &note);
        }
        Ok(self.s.core.time())
    }

    fn unsupported(&mut self, f: Function) -> Status {
        // Allowed in no state: `enter` refuses it with the reason.
        self.s.enter(f)?;
        Err(self.s.refuse_call(f))
    }

    fn fail(&mut self, f: Function, message: &str) -> Error {
        self.s.error(f, message)
    }

    fn panicked(&mut self, f: Function, message: &str) -> Error {
        self.s.panicked(f, message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::{Counter, Integrator};
    use std::sync::{Arc, Mutex};

    #[derive(Clone, Default)]
    struct Kept(Arc<Mutex<Vec<(LogStatus, String)>>>);
    impl Logger for Kept {
        fn log(&self, status: LogStatus, _: &str, message: &str) {
            self.0.lock().unwrap().push((status, message.to_string()));
        }
    }

    impl Kept {
        fn last(&self) -> String {
            self.0.lock().unwrap().last().unwrap().1.clone()
        }
    }

    fn instance<M: Model>() -> (Instance<M>, Kept) {
        let kept = Kept::default();
        let logger = Box::new(kept.clone());
        let default = Variant::default();
        let i = Instance::<M>::varied("i", logger, false, Environment::default(), &default);
        (i.unwrap(), kept)
    }

    fn stepping<M: Model>() -> (Instance<M>, Kept) {
        let (mut i, kept) = instance::<M>();
        i.enter_initialization_mode(0.0, None).unwrap();
        i.exit_initialization_mode().unwrap();
        (i, kept)
    }

    #[test]
    fn a_step_commits_the_inputs_and_time_reads_as_the_time_reached() {
        // Counter: Ts = 0, u = 1, y = 2, echo = 3, samples = 4; time = 5.
        let (mut i, _) = stepping::<Counter>();
        for n in 0..3 {
            i.set_float64(&[1], &[1.5]).unwrap();
            assert_eq!(i.do_step(f64::from(n), 1.0), Ok(f64::from(n + 1)));
        }
        let mut y = [0.0; 2];
        i.get_float64(&[2, 5], &mut y).unwrap();
        assert_eq!(y, [4.5, 3.0]);
        let mut samples = [0];
        i.get_int32(&[4], &mut samples).unwrap();
        assert_eq!(samples, [3]);
    }

    #[test]
    fn misuse_is_an_error_naming_the_function_the_variable_and_the_rule() {
        let (mut i, kept) = stepping::<Counter>();
        let mut two = [0.0; 2];
        type Call = dyn Fn(&mut Instance<Counter>) -> Status;
        let cases: [(&Call, &str); 6] = [
            (
                &|i| i.get_float64(&[2], &mut [0.0; 2]),
                "fmi3GetFloat64: nValues = 2, but the 1 value reference(s) name 1 values",
            ),
            (
                &|i| i.get_float64(&[99], &mut [0.0]),
                "fmi3GetFloat64: unknown value reference 99",
            ),
            (
                &|i| i.get_int32(&[2], &mut [0]),
                "fmi3GetInt32: value reference 2 is Float64 'y', not Int32",
            ),
            (
                &|i| i.set_float64(&[5], &[1.0]),
                "fmi3SetFloat64: 'time' is the independent variable: it cannot be set",
            ),
            (
                &|i| i.set_float64(&[0], &[2.0]),
                "fmi3SetFloat64: parameter 'Ts' is fixed: it can only be set before fmi3ExitInitializationMode",
            ),
            (
                &|i| i.typeless(Function::GetFloat32, "Float32", &[1]),
                "fmi3GetFloat32: value reference 1 is Float64 'u', not Float32",
            ),
        ];
        for (call, message) in cases {
            assert_eq!(call(&mut i), Err(Error::Error), "{message}");
            assert!(kept.last().starts_with(message), "{}", kept.last());
            assert_eq!(i.state(), State::Error);
            i.reset().unwrap();
            i.enter_initialization_mode(0.0, None).unwrap();
            i.exit_initialization_mode().unwrap();
        }
        i.get_float64(&[2, 3], &mut two).unwrap();
        assert_eq!(i.unsupported(Function::EnterEventMode), Err(Error::Error));
        assert!(
            kept.last()
                .contains("not supported by this FMU: hasEventMode is false")
        );
        i.reset().unwrap();
        assert_eq!(i.do_step(0.0, 1.0), Err(Error::Error));
        assert!(
            kept.last().starts_with(
                "fmi3DoStep: not allowed in state Instantiated; it may be called in state StepMode"
            ),
            "{}",
            kept.last()
        );
    }

    #[test]
    fn a_serialized_state_restores_the_run_and_refuses_another_models() {
        let (mut i, _) = stepping::<Counter>();
        i.set_float64(&[1], &[2.0]).unwrap();
        i.do_step(0.0, 1.0).unwrap();
        let saved = i.get_state().unwrap();
        let bytes = i
            .serialize_state(Function::SerializeFMUState, saved.as_ref())
            .unwrap();
        i.do_step(1.0, 1.0).unwrap();
        let restored = i.deserialize_state(&bytes).unwrap();
        i.set_state(restored.as_ref()).unwrap();
        let mut y = [0.0; 2];
        i.get_float64(&[2, 5], &mut y).unwrap();
        assert_eq!(y, [2.0, 1.0]);
        let (mut other, kept) = stepping::<Integrator>();
        assert!(other.deserialize_state(&bytes).is_err());
        assert!(
            kept.last()
                .contains("serialized by another model or version"),
            "{}",
            kept.last()
        );
    }
}
