//! Every FMI function in every reachable state of the co-simulation state
//! machine, for every model: allowed calls succeed (or give their documented
//! status), the others return fmi2Error with a log line and leave the
//! instance in the error state, from which fmi2Reset recovers it.

mod common;

use common::Unit;
use fmi_abi::{Fmi2Error, Fmi2Res};
use fmi_export::ModelEntry;
use fmi_export::fmi2::{Function, State, StatusKind};
use fmi_export::variables::{Causality, Kind};
use fmu_npc::models::MODELS;

/// The standard's table of allowed calls for co-simulation (FMI 2.0.4,
/// section 4.2.4), restricted to the states these FMUs can be in: their
/// fmi2DoStep is synchronous and never returns fmi2Discard, so stepInProgress,
/// stepFailed and stepCanceled never occur. One deliberate addition, marked
/// `+`: fmi2Terminate is also accepted in the error state.
const ALLOWED: &str = "
    function                      Inst Init Step Term Err
    fmi2SetDebugLogging           x    x    x    x    x
    fmi2SetupExperiment           x    .    .    .    .
    fmi2EnterInitializationMode   x    .    .    .    .
    fmi2ExitInitializationMode    .    x    .    .    .
    fmi2Terminate                 .    .    x    .    +
    fmi2Reset                     x    x    x    x    x
    fmi2GetReal                   .    x    x    x    x
    fmi2GetInteger                .    x    x    x    x
    fmi2GetBoolean                .    x    x    x    x
    fmi2GetString                 .    x    x    x    x
    fmi2SetReal                   x    x    x    .    .
    fmi2SetInteger                x    x    x    .    .
    fmi2SetBoolean                x    x    x    .    .
    fmi2SetString                 x    x    x    .    .
    fmi2GetFMUstate               x    x    x    x    x
    fmi2SetFMUstate               x    x    x    x    x
    fmi2FreeFMUstate              x    x    x    x    x
    fmi2SerializedFMUstateSize    x    x    x    x    x
    fmi2SerializeFMUstate         x    x    x    x    x
    fmi2DeSerializeFMUstate       x    x    x    x    x
    fmi2GetDirectionalDerivative  .    x    x    x    x
    fmi2SetRealInputDerivatives   x    x    x    .    .
    fmi2GetRealOutputDerivatives  .    .    x    x    x
    fmi2DoStep                    .    .    x    .    .
    fmi2CancelStep                .    .    .    .    .
    fmi2GetStatus                 .    .    x    x    .
    fmi2GetRealStatus             .    .    x    x    .
    fmi2GetIntegerStatus          .    .    x    x    .
    fmi2GetBooleanStatus          .    .    x    x    .
    fmi2GetStringStatus           .    .    x    x    .
";

const STATES: [State; 5] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::Terminated,
    State::Error,
];

const FUNCTIONS: [Function; 30] = [
    Function::SetDebugLogging,
    Function::SetupExperiment,
    Function::EnterInitializationMode,
    Function::ExitInitializationMode,
    Function::Terminate,
    Function::Reset,
    Function::GetReal,
    Function::GetInteger,
    Function::GetBoolean,
    Function::GetString,
    Function::SetReal,
    Function::SetInteger,
    Function::SetBoolean,
    Function::SetString,
    Function::GetFMUstate,
    Function::SetFMUstate,
    Function::FreeFMUstate,
    Function::SerializedFMUstateSize,
    Function::SerializeFMUstate,
    Function::DeSerializeFMUstate,
    Function::GetDirectionalDerivative,
    Function::SetRealInputDerivatives,
    Function::GetRealOutputDerivatives,
    Function::DoStep,
    Function::CancelStep,
    Function::GetStatus,
    Function::GetRealStatus,
    Function::GetIntegerStatus,
    Function::GetBooleanStatus,
    Function::GetStringStatus,
];

fn allowed(function: Function, state: State) -> bool {
    let column = STATES.iter().position(|s| *s == state).unwrap();
    let row = ALLOWED
        .lines()
        .map(str::split_whitespace)
        .map(Iterator::collect::<Vec<_>>)
        .find(|cells| cells.first() == Some(&function.name()))
        .unwrap_or_else(|| panic!("{} is missing from the table", function.name()));
    row[1 + column] != "."
}

/// An instance of `model` brought into `state` by legal calls (the error
/// state by an unknown value reference).
fn in_state(model: &ModelEntry, state: State) -> Unit {
    let mut u = Unit::of(model, "probe");
    if state == State::Instantiated {
        return u;
    }
    u.initialize();
    if state == State::InitializationMode {
        return u;
    }
    u.start();
    match state {
        State::Terminated => {
            u.fmu.terminate().unwrap();
        }
        State::Error => {
            assert!(u.fmu.get_real(&[u32::MAX], &mut [0.0]).is_err());
        }
        _ => {}
    }
    u
}

/// Value references of one input and one output of each kind the model has,
/// and the step its model description proposes.
struct Probe {
    step: f64,
    /// A Real input, or none (a source such as SignalTable has none; the
    /// set of no values still tests the state machine).
    real_input: Vec<u32>,
    real_output: u32,
    integer_output: Option<u32>,
    boolean_output: Option<u32>,
}

fn probe(model: &ModelEntry) -> Probe {
    let table = (model.table)();
    let vars = table.variables();
    let find = |kind: Kind, causality: Causality| {
        vars.iter()
            .find(|v| v.kind == kind && v.causality == causality)
            .map(|v| v.value_reference)
    };
    Probe {
        step: table.default_step(),
        real_input: find(Kind::Real, Causality::Input).into_iter().collect(),
        real_output: find(Kind::Real, Causality::Output).unwrap(),
        integer_output: find(Kind::Integer, Causality::Output),
        boolean_output: find(Kind::Boolean, Causality::Output),
    }
}

/// Calls `f` with valid arguments and returns its status; `donor` makes
/// another instance of the same model, ready to give its state.
fn call(
    u: &mut Unit,
    p: &Probe,
    f: Function,
    donor: &dyn Fn() -> Unit,
) -> Result<Fmi2Res, Fmi2Error> {
    let donor_state = || {
        let mut d = donor();
        let state = d.fmu.get_state().unwrap();
        let bytes = d
            .fmu
            .serialize_state(Function::SerializeFMUstate, state.as_ref())
            .unwrap();
        (state, bytes)
    };
    let fmu = u.fmu.as_mut();
    match f {
        Function::SetDebugLogging => fmu.set_debug_logging(true, &["logEvents"]),
        Function::SetupExperiment => fmu.setup_experiment(0.0, Some(10.0)),
        Function::EnterInitializationMode => fmu.enter_initialization_mode(),
        Function::ExitInitializationMode => fmu.exit_initialization_mode(),
        Function::Terminate => fmu.terminate(),
        Function::Reset => fmu.reset(),
        Function::GetReal => fmu.get_real(&[p.real_output], &mut [0.0]),
        Function::GetInteger => match p.integer_output {
            Some(vr) => fmu.get_integer(&[vr], &mut [0]),
            None => fmu.get_integer(&[], &mut []),
        },
        Function::GetBoolean => match p.boolean_output {
            Some(vr) => fmu.get_boolean(&[vr], &mut [0]),
            None => fmu.get_boolean(&[], &mut []),
        },
        Function::GetString => fmu.get_string(&[], &mut Vec::new()),
        Function::SetReal => fmu.set_real(&p.real_input, &vec![0.5; p.real_input.len()]),
        Function::SetInteger => fmu.set_integer(&[], &[]),
        Function::SetBoolean => fmu.set_boolean(&[], &[]),
        Function::SetString => fmu.set_string(&[], &[]),
        Function::GetFMUstate => fmu.get_state().map(|_| Fmi2Res::Ok),
        Function::SetFMUstate => fmu.set_state(donor_state().0.as_ref()),
        Function::FreeFMUstate => fmu.free_state(),
        Function::SerializedFMUstateSize | Function::SerializeFMUstate => fmu
            .serialize_state(f, donor_state().0.as_ref())
            .map(|_| Fmi2Res::Ok),
        Function::DeSerializeFMUstate => {
            fmu.deserialize_state(&donor_state().1).map(|_| Fmi2Res::Ok)
        }
        Function::GetDirectionalDerivative => {
            fmu.unsupported(f, "providesDirectionalDerivative is false")
        }
        Function::SetRealInputDerivatives => fmu.unsupported(f, "canInterpolateInputs is false"),
        Function::GetRealOutputDerivatives => fmu.unsupported(f, "maxOutputDerivativeOrder is 0"),
        Function::DoStep => fmu.do_step(0.0, p.step),
        Function::CancelStep => fmu.unsupported(f, "canRunAsynchronuously is false"),
        Function::GetStatus | Function::GetIntegerStatus | Function::GetStringStatus => {
            fmu.unavailable_status(f, Some(StatusKind::DoStepStatus))
        }
        Function::GetRealStatus => fmu
            .real_status(StatusKind::LastSuccessfulTime)
            .map(|_| Fmi2Res::Ok),
        Function::GetBooleanStatus => fmu
            .boolean_status(StatusKind::Terminated)
            .map(|_| Fmi2Res::Ok),
        Function::FreeInstance => unreachable!("not in the matrix"),
    }
}

/// What an allowed call gives besides fmi2OK.
fn expected_when_allowed(f: Function) -> Result<Fmi2Res, Fmi2Error> {
    match f {
        Function::GetDirectionalDerivative
        | Function::SetRealInputDerivatives
        | Function::GetRealOutputDerivatives => Err(Fmi2Error::Error),
        Function::GetStatus | Function::GetIntegerStatus | Function::GetStringStatus => {
            Err(Fmi2Error::Discard)
        }
        _ => Ok(Fmi2Res::Ok),
    }
}

fn matrix(model: &ModelEntry) -> usize {
    let p = probe(model);
    let mut cases = 0;
    for state in STATES {
        for f in FUNCTIONS {
            let mut u = in_state(model, state);
            let before = u.messages.errors().len();
            let got = call(&mut u, &p, f, &|| in_state(model, State::StepComplete));
            let context = format!("{} {} in state {state}", model.identifier, f.name());
            if allowed(f, state) {
                assert_eq!(
                    got,
                    expected_when_allowed(f),
                    "{context}: {:?}",
                    u.messages.errors()
                );
            } else {
                assert_eq!(got, Err(Fmi2Error::Error), "{context} must be refused");
                let errors = u.messages.errors();
                assert_eq!(errors.len(), before + 1, "{context}: one log line");
                assert!(
                    errors.last().unwrap().starts_with(f.name())
                        && errors.last().unwrap().contains("not allowed in state"),
                    "{context}: {errors:?}"
                );
                // Refused calls leave the instance in the error state, which
                // fmi2Reset leaves for a usable instance.
                u.fmu.reset().unwrap();
                u.initialize();
                u.start();
                u.fmu.do_step(0.0, p.step).unwrap();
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
    assert_eq!(cases, MODELS.len() * STATES.len() * FUNCTIONS.len());
}
