//! [`export_fmi2!`](crate::export_fmi2) over the test registry: the symbols
//! compile against the shared signatures and reach the instance.
#![allow(unsafe_code)]

crate::export_fmi2!(crate::test_model::MODELS);

#[test]
fn the_exported_functions_instantiate_step_and_free() {
    use crate::test_model::Counter;
    use std::ffi::CString;
    let name = CString::new("counter").unwrap();
    let guid = CString::new(crate::fmi2::description::guid::<Counter>()).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let (u, y) = ([1u32], [2u32]);
    let mut out = [0.0];
    // SAFETY: valid strings and callbacks; the instance is used while live
    // and freed once.
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            FMI2_COSIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        assert_eq!(fmi2SetReal(c, u.as_ptr(), 1, [4.0].as_ptr()), 0);
        assert_eq!(fmi2DoStep(c, 0.0, 1.0, 0), 0);
        assert_eq!(fmi2GetReal(c, y.as_ptr(), 1, out.as_mut_ptr()), 0);
        fmi2FreeInstance(c);
    }
    assert_eq!(out, [4.0]);
}
