//! Every FMI 3.0 function that takes an instance, in every reachable state of
//! the co-simulation state machine, for every model: allowed calls succeed,
//! the others return fmi3Error with one log line and leave the instance in
//! the error state, from which fmi3Reset recovers it.

mod common;

use common::Messages;
use fmi_abi::{Fmi2Error, Fmi2Res};
use fmi_export::fmi3::variables::declared;
use fmi_export::fmi3::{Fmu, Function, State};
use fmi_export::model::Standard;
use fmi_export::variables::{Causality, Kind};
use fmi_export::{Environment, ModelEntry, Variant};
use fmu_npc::models::MODELS;

/// The standard's co-simulation state machine (FMI 3.0.2, section 4.2)
/// without event mode, clocks and structural parameters, which these FMUs
/// do not declare, restricted to the states they can be in. One deliberate
/// addition, marked `+`: fmi3Terminate is also accepted in the error state.
/// Every function missing here is one the FMUs do not provide: refused in
/// every state.
const ALLOWED: &str = "
    function                      Inst Init Step Term Err
    fmi3SetDebugLogging           x    x    x    x    x
    fmi3EnterInitializationMode   x    .    .    .    .
    fmi3ExitInitializationMode    .    x    .    .    .
    fmi3Terminate                 .    .    x    .    +
    fmi3Reset                     x    x    x    x    x
    fmi3GetFloat32                .    x    x    x    x
    fmi3GetFloat64                .    x    x    x    x
    fmi3GetInt8                   .    x    x    x    x
    fmi3GetUInt8                  .    x    x    x    x
    fmi3GetInt16                  .    x    x    x    x
    fmi3GetUInt16                 .    x    x    x    x
    fmi3GetInt32                  .    x    x    x    x
    fmi3GetUInt32                 .    x    x    x    x
    fmi3GetInt64                  .    x    x    x    x
    fmi3GetUInt64                 .    x    x    x    x
    fmi3GetBoolean                .    x    x    x    x
    fmi3GetString                 .    x    x    x    x
    fmi3GetBinary                 .    x    x    x    x
    fmi3GetClock                  .    x    x    x    x
    fmi3SetFloat32                x    x    x    .    .
    fmi3SetFloat64                x    x    x    .    .
    fmi3SetInt8                   x    x    x    .    .
    fmi3SetUInt8                  x    x    x    .    .
    fmi3SetInt16                  x    x    x    .    .
    fmi3SetUInt16                 x    x    x    .    .
    fmi3SetInt32                  x    x    x    .    .
    fmi3SetUInt32                 x    x    x    .    .
    fmi3SetInt64                  x    x    x    .    .
    fmi3SetUInt64                 x    x    x    .    .
    fmi3SetBoolean                x    x    x    .    .
    fmi3SetString                 x    x    x    .    .
    fmi3SetBinary                 x    x    x    .    .
    fmi3SetClock                  x    x    x    .    .
    fmi3GetFMUState               x    x    x    x    x
    fmi3SetFMUState               x    x    x    x    x
    fmi3FreeFMUState              x    x    x    x    x
    fmi3SerializedFMUStateSize    x    x    x    x    x
    fmi3SerializeFMUState         x    x    x    x    x
    fmi3DeserializeFMUState       x    x    x    x    x
    fmi3DoStep                    .    .    x    .    .
";

const STATES: [State; 5] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepMode,
    State::Terminated,
    State::Error,
];

/// Whether the table allows `f` in `state`; `None` for a function it lacks.
fn allowed(f: Function, state: State) -> Option<bool> {
    let column = STATES.iter().position(|s| *s == state).unwrap();
    let row = ALLOWED
        .lines()
        .map(|line| line.split_whitespace().collect::<Vec<_>>())
        .find(|cells| cells.first() == Some(&f.name()))?;
    Some(row[1 + column] != ".")
}

struct Unit {
    fmu: Box<dyn Fmu>,
    messages: Messages,
}

fn instance(model: &ModelEntry) -> Unit {
    let messages = Messages::default();
    let logger = Box::new(messages.clone());
    let made = (model.instantiate_fmi3)(
        "probe",
        logger,
        false,
        Environment::default(),
        &Variant::default(),
    );
    Unit {
        fmu: made.unwrap(),
        messages,
    }
}

fn start(u: &mut Unit) {
    u.fmu.enter_initialization_mode(0.0, None).unwrap();
    u.fmu.exit_initialization_mode().unwrap();
}

/// An instance of `model` brought into `state` by legal calls (the error
/// state by an unknown value reference).
fn in_state(model: &ModelEntry, state: State) -> Unit {
    let mut u = instance(model);
    match state {
        State::Instantiated => {}
        State::InitializationMode => {
            u.fmu.enter_initialization_mode(0.0, None).unwrap();
        }
        _ => start(&mut u),
    }
    match state {
        State::Terminated => u.fmu.terminate().map(|_| ()).unwrap(),
        State::Error => assert!(u.fmu.get_float64(&[u32::MAX], &mut [0.0]).is_err()),
        _ => {}
    }
    u
}

/// A Real output (its reference and size), the Real inputs, and the step.
struct Probe {
    output: (u32, usize),
    inputs: Vec<(u32, usize)>,
    step: f64,
}

fn probe(model: &ModelEntry) -> Probe {
    let table = (model.table)();
    let real = |causality| {
        declared(&table)
            .into_iter()
            .filter(move |d| d.first().kind == Kind::Real && d.first().causality == causality)
            .map(|d| (d.value_reference(), d.elements.len()))
    };
    Probe {
        output: real(Causality::Output).next().unwrap(),
        inputs: real(Causality::Input).collect(),
        step: table.default_step(),
    }
}

/// Calls `f` with valid arguments; `donor` is a stepping instance of the
/// same model that gives its state.
fn call(u: &mut Unit, p: &Probe, f: Function, donor: &mut Unit) -> Result<Fmi2Res, Fmi2Error> {
    let state = donor.fmu.get_state().unwrap();
    let bytes = donor
        .fmu
        .serialize_state(Function::SerializeFMUState, state.as_ref())
        .unwrap();
    let fmu = u.fmu.as_mut();
    let (vr, n) = p.output;
    let inputs: Vec<u32> = p.inputs.iter().map(|(vr, _)| *vr).collect();
    let values = vec![0.5; p.inputs.iter().map(|(_, n)| n).sum()];
    use Function::*;
    match f {
        SetDebugLogging => fmu.set_debug_logging(true, &["logEvents"]),
        EnterInitializationMode => fmu.enter_initialization_mode(0.0, Some(10.0)),
        ExitInitializationMode => fmu.exit_initialization_mode(),
        Terminate => fmu.terminate(),
        Reset => fmu.reset(),
        GetFloat64 => fmu.get_float64(&[vr], &mut vec![0.0; n]),
        GetInt32 => fmu.get_int32(&[], &mut []),
        GetBoolean => fmu.get_boolean(&[], &mut []),
        GetString => fmu.get_string(&[], 0, &mut Vec::new()),
        SetFloat64 => fmu.set_float64(&inputs, &values),
        SetInt32 => fmu.set_int32(&[], &[]),
        SetBoolean => fmu.set_boolean(&[], &[]),
        SetString => fmu.set_string(&[], &[]),
        GetFloat32 | GetInt8 | GetUInt8 | GetInt16 | GetUInt16 | GetUInt32 | GetInt64
        | GetUInt64 | GetBinary | GetClock | SetFloat32 | SetInt8 | SetUInt8 | SetInt16
        | SetUInt16 | SetUInt32 | SetInt64 | SetUInt64 | SetBinary | SetClock => {
            fmu.typeless(f, "another type", &[])
        }
        GetFMUState => fmu.get_state().map(|_| Fmi2Res::Ok),
        SetFMUState => fmu.set_state(state.as_ref()),
        FreeFMUState => fmu.free_state(),
        SerializedFMUStateSize | SerializeFMUState => {
            fmu.serialize_state(f, state.as_ref()).map(|_| Fmi2Res::Ok)
        }
        DeserializeFMUState => fmu.deserialize_state(&bytes).map(|_| Fmi2Res::Ok),
        DoStep => fmu.do_step(0.0, p.step).map(|_| Fmi2Res::Ok),
        FreeInstance => unreachable!("not in the matrix"),
        _ => fmu.unsupported(f),
    }
}

fn matrix(model: &ModelEntry) -> usize {
    let p = probe(model);
    let mut donor = in_state(model, State::StepMode);
    donor.fmu.do_step(0.0, p.step).unwrap();
    let mut cases = 0;
    for state in STATES {
        for &f in Function::ALL
            .iter()
            .filter(|f| **f != Function::FreeInstance)
        {
            let mut u = in_state(model, state);
            let before = u.messages.errors().len();
            let got = call(&mut u, &p, f, &mut donor);
            let context = format!("{} {} in state {state}", model.identifier, f.name());
            match allowed(f, state) {
                Some(true) => {
                    assert_eq!(got, Ok(Fmi2Res::Ok), "{context}: {:?}", u.messages.errors())
                }
                refused => {
                    assert_eq!(got, Err(Fmi2Error::Error), "{context} must be refused");
                    let errors = u.messages.errors();
                    assert_eq!(errors.len(), before + 1, "{context}: one log line");
                    let rule = match refused {
                        Some(_) => "not allowed in state",
                        None => "not supported by this FMU",
                    };
                    let error = errors.last().unwrap();
                    assert!(
                        error.starts_with(f.name()) && error.contains(rule),
                        "{context}: {error}"
                    );
                    u.fmu.reset().unwrap();
                    start(&mut u);
                    u.fmu.do_step(0.0, p.step).unwrap();
                }
            }
            cases += 1;
        }
    }
    cases
}

/// The registry drives the loop: a model added to it is covered here
/// without an edit.
#[test]
fn every_function_in_every_state_of_every_model() {
    let cases: usize = MODELS.iter().map(matrix).sum();
    assert_eq!(
        cases,
        MODELS.len() * STATES.len() * (Function::ALL.len() - 1)
    );
    assert!(MODELS.iter().all(|m| !m.token(Standard::Fmi3).is_empty()));
}
