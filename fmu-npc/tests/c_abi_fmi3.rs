//! The exported FMI 3.0 C functions: every model instantiated by its token,
//! every variable read through its array, and misuse (NULL pointers, wrong
//! sizes, unknown references, wrong states, what the FMUs do not provide)
//! answered with fmi3Error and a message naming the function, the variable
//! and the rule, the instance going on where the standard lets it.

use fmi_export::fmi3::variables::{declared, time_reference};
use fmi_export::model::Standard;
use fmi_export::variables::Kind;
use fmu_npc::models::MODELS;

const OK: i32 = 0;
const ERROR: i32 = 3;

/// Every call through the C ABI; the only unsafe code of this test.
#[allow(unsafe_code)]
mod c {
    use fmi_abi::fmi3::*;
    use fmu_npc::ffi::*;
    use std::ffi::{CStr, CString, c_void};
    use std::ptr;

    /// The messages an instance logged, kept where its environment points.
    pub type Messages = Box<Vec<String>>;

    unsafe extern "C" fn keep(environment: *mut c_void, _: i32, _: *const i8, message: *const i8) {
        // SAFETY: the environment is the Messages box the test passed, alive
        // while its instance is; the message is a NUL-terminated string.
        unsafe {
            let messages = &mut *(environment as *mut Vec<String>);
            messages.push(CStr::from_ptr(message).to_string_lossy().into_owned());
        }
    }

    /// An instance of the model whose token is `token`, or NULL.
    pub fn instantiate(token: &str, messages: &mut Messages, required: usize) -> fmi3Instance {
        let (name, token) = (CString::new("inst").unwrap(), CString::new(token).unwrap());
        let references = [0u32; 2];
        let environment = messages.as_mut() as *mut Vec<String> as *mut c_void;
        // SAFETY: the strings and the references outlive the call; the
        // environment outlives the instance (the test frees it first).
        unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                false,
                false,
                false,
                references.as_ptr(),
                required,
                environment,
                Some(keep),
                None,
            )
        }
    }

    pub fn model_exchange(token: &str, messages: &mut Messages) -> fmi3Instance {
        let (name, token) = (CString::new("me").unwrap(), CString::new(token).unwrap());
        let environment = messages.as_mut() as *mut Vec<String> as *mut c_void;
        // SAFETY: as for instantiate.
        unsafe {
            fmi3InstantiateModelExchange(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                false,
                environment,
                Some(keep),
            )
        }
    }

    pub fn initialize(c: fmi3Instance) -> (i32, i32) {
        // SAFETY: c is NULL or a live instance.
        unsafe {
            (
                fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                fmi3ExitInitializationMode(c),
            )
        }
    }

    /// fmi3GetFloat64 of `vrs` into room for `n` values (NULL room when `n`
    /// is None).
    pub fn get_float64(c: fmi3Instance, vrs: &[u32], n: Option<usize>) -> (i32, Vec<f64>) {
        let mut values = vec![0.0; n.unwrap_or(0)];
        let (pointer, count) = match n {
            Some(n) => (values.as_mut_ptr(), n),
            None => (ptr::null_mut(), vrs.len()),
        };
        // SAFETY: `vrs` and `values` are valid for the counts passed, or NULL.
        let status = unsafe { fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), pointer, count) };
        (status, values)
    }

    pub fn get_int32(c: fmi3Instance, vrs: &[u32], n: usize) -> (i32, Vec<i32>) {
        let mut values = vec![0; n];
        // SAFETY: valid for the counts passed.
        let status = unsafe { fmi3GetInt32(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), n) };
        (status, values)
    }

    pub fn get_boolean(c: fmi3Instance, vrs: &[u32], n: usize) -> (i32, Vec<bool>) {
        let mut values = vec![false; n];
        // SAFETY: valid for the counts passed.
        let status = unsafe { fmi3GetBoolean(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), n) };
        (status, values)
    }

    pub fn get_string(c: fmi3Instance, vrs: &[u32], n: usize) -> (i32, Vec<String>) {
        let mut values = vec![ptr::null(); n];
        // SAFETY: valid for the counts passed; the strings are read before
        // the next call.
        unsafe {
            let status = fmi3GetString(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), n);
            let texts = values
                .iter()
                .filter(|p| !p.is_null())
                .map(|&p| CStr::from_ptr(p).to_string_lossy().into_owned())
                .collect();
            (status, texts)
        }
    }

    pub fn get_float32(c: fmi3Instance, vrs: &[u32]) -> i32 {
        let mut values = vec![0.0f32; vrs.len()];
        // SAFETY: valid for the counts passed.
        unsafe { fmi3GetFloat32(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), vrs.len()) }
    }

    pub fn set_float64(c: fmi3Instance, vrs: &[u32], values: &[f64]) -> i32 {
        // SAFETY: valid for the counts passed.
        unsafe { fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }

    /// fmi3DoStep; `flags` false passes NULL for the four outputs.
    pub fn do_step(c: fmi3Instance, t: f64, h: f64, flags: bool) -> (i32, f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0);
        // SAFETY: the outputs are valid or NULL.
        let status = unsafe {
            if flags {
                fmi3DoStep(
                    c,
                    t,
                    h,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            } else {
                fmi3DoStep(
                    c,
                    t,
                    h,
                    true,
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                )
            }
        };
        if flags && status == 0 {
            assert!(!event && !terminate && !early, "no events, no early return");
        }
        (status, last)
    }

    pub fn enter_event_mode(c: fmi3Instance) -> i32 {
        // SAFETY: c is NULL or a live instance.
        unsafe { fmi3EnterEventMode(c) }
    }

    pub fn reset(c: fmi3Instance) -> i32 {
        // SAFETY: c is a live instance.
        unsafe { fmi3Reset(c) }
    }

    pub fn free(c: fmi3Instance) {
        // SAFETY: c is NULL or a live instance, not used afterwards.
        unsafe { fmi3FreeInstance(c) }
    }
}

/// The last message of an instance.
fn last(messages: &c::Messages) -> &str {
    messages.last().map_or("", String::as_str)
}

#[test]
fn every_model_gives_each_of_its_variables_through_its_array() {
    for model in MODELS {
        let mut messages = c::Messages::default();
        let i = c::instantiate(model.token(Standard::Fmi3), &mut messages, 0);
        assert!(!i.is_null(), "{}: {messages:?}", model.identifier);
        assert_eq!(
            c::initialize(i),
            (OK, OK),
            "{}: {messages:?}",
            model.identifier
        );
        let table = (model.table)();
        for d in declared(&table) {
            let (vr, n) = ([d.value_reference()], d.elements.len());
            let status = match d.first().kind {
                Kind::Real => c::get_float64(i, &vr, Some(n)).0,
                Kind::Integer => c::get_int32(i, &vr, n).0,
                Kind::Boolean => c::get_boolean(i, &vr, n).0,
                Kind::String => c::get_string(i, &vr, n).0,
            };
            assert_eq!(status, OK, "{} {}: {messages:?}", model.identifier, d.name);
        }
        let time = [time_reference(&table)];
        let h = table.default_step();
        assert_eq!(c::do_step(i, 0.0, h, true), (OK, h));
        assert_eq!(c::get_float64(i, &time, Some(1)), (OK, vec![h]));
        c::free(i);
    }
}

#[test]
fn misuse_is_an_error_that_names_the_function_the_variable_and_the_rule() {
    let arx = MODELS.iter().find(|m| m.identifier == "ArxPlant").unwrap();
    let token = arx.token(Standard::Fmi3);
    let table = (arx.table)();
    let a = table.by_name("A[0]").unwrap().value_reference;
    let a1 = table.by_name("A[1]").unwrap().value_reference;
    let y = table.by_name("y").unwrap().value_reference;
    let n_a = table
        .variables()
        .iter()
        .filter(|v| v.name.starts_with("A["))
        .count();
    let mut messages = c::Messages::default();
    let i = c::instantiate(token, &mut messages, 0);
    assert_eq!(c::do_step(i, 0.0, 1.0, true).0, ERROR);
    assert!(
        last(&messages).contains(
            "fmi3DoStep: not allowed in state Instantiated; it may be called in state StepMode"
        ),
        "{messages:?}"
    );
    assert_eq!(c::reset(i), OK);
    assert_eq!(c::initialize(i), (OK, OK));
    let cases: [(Box<dyn Fn() -> i32>, String); 7] = [
        (
            Box::new(|| c::get_float64(i, &[a], Some(1)).0),
            format!("fmi3GetFloat64: nValues = 1, but the 1 value reference(s) name {n_a} values"),
        ),
        (
            Box::new(|| c::get_float64(i, &[a], None).0),
            "fmi3GetFloat64: values is NULL but must hold 1 values".to_string(),
        ),
        (
            Box::new(|| c::get_float64(i, &[a1], Some(1)).0),
            format!("fmi3GetFloat64: unknown value reference {a1}"),
        ),
        (
            Box::new(|| c::get_int32(i, &[y], 1).0),
            format!("fmi3GetInt32: value reference {y} is Float64 'y', not Int32"),
        ),
        (
            Box::new(|| c::get_float32(i, &[y])),
            format!("fmi3GetFloat32: value reference {y} is Float64 'y', not Float32"),
        ),
        (
            Box::new(|| c::set_float64(i, &[y], &[1.0])),
            "fmi3SetFloat64: 'y' is an output: it cannot be set".to_string(),
        ),
        (
            Box::new(|| c::enter_event_mode(i)),
            "fmi3EnterEventMode: not supported by this FMU: hasEventMode is false".to_string(),
        ),
    ];
    for (call, message) in cases {
        assert_eq!(call(), ERROR, "{message}");
        assert!(
            last(&messages).contains(&message),
            "{message}: {messages:?}"
        );
        assert_eq!(c::reset(i), OK);
        assert_eq!(c::initialize(i), (OK, OK));
    }
    // NULL step outputs are refused before the step: the time stays.
    assert_eq!(c::do_step(i, 0.0, 1.0, false).0, ERROR);
    assert!(last(&messages).contains("fmi3DoStep: eventHandlingNeeded is NULL"));
    let time = [time_reference(&table)];
    assert_eq!(c::get_float64(i, &time, Some(1)), (OK, vec![0.0]));
    c::free(i);
    assert_eq!(c::do_step(std::ptr::null_mut(), 0.0, 1.0, true).0, ERROR);
}

#[test]
fn what_the_fmus_do_not_offer_is_refused_at_instantiation_with_the_reason() {
    let token = MODELS[0].token(Standard::Fmi3);
    let mut messages = c::Messages::default();
    assert!(c::model_exchange(token, &mut messages).is_null());
    assert!(
        last(&messages).contains("Co-Simulation only"),
        "{messages:?}"
    );
    assert!(c::instantiate(token, &mut messages, 2).is_null());
    assert!(last(&messages).contains("nRequiredIntermediateVariables = 2"));
    let fmi2_guid = MODELS[0].token(Standard::Fmi2);
    assert!(c::instantiate(fmi2_guid, &mut messages, 0).is_null());
    assert!(
        last(&messages).contains("instantiationToken") && last(&messages).contains(token),
        "the message names the tokens it knows: {messages:?}"
    );
}
