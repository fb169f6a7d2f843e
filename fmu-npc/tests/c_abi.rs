//! The exported C functions under misuse: NULL and wrong pointers, wrong
//! GUIDs, bad strings, and thousands of instances created and freed.
//! (Messages are routed to standard error here: these calls pass no logger.)

use fmi_export::Model;
use fmi_export::fmi2::description::guid;
use fmu_npc::models::{MODELS, NetworkDelay};

const OK: i32 = 0;
const ERROR: i32 = 3;

/// Every call through the C ABI; the only unsafe code of this test.
#[allow(unsafe_code)]
mod c {
    use fmi_abi::fmi2::*;
    use fmu_npc::ffi::*;
    use std::ffi::{CString, c_char};
    use std::ptr;

    pub struct Args {
        pub name: Option<CString>,
        pub fmu_type: i32,
        pub guid: Option<CString>,
        pub resources: Option<CString>,
        pub callbacks: bool,
    }

    impl Args {
        pub fn new(guid: &str) -> Self {
            Args {
                name: Some(CString::new("inst").unwrap()),
                fmu_type: 1,
                guid: Some(CString::new(guid).unwrap()),
                resources: Some(CString::new("file:///tmp/resources").unwrap()),
                callbacks: true,
            }
        }
    }

    fn ptr_of(s: &Option<CString>) -> *const c_char {
        s.as_ref().map_or(ptr::null(), |s| s.as_ptr())
    }

    pub fn instantiate(a: &Args) -> fmi2Component {
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        };
        let functions: *const fmi2CallbackFunctions =
            if a.callbacks { &callbacks } else { ptr::null() };
        // SAFETY: every pointer is NULL or valid for the call.
        unsafe {
            fmi2Instantiate(
                ptr_of(&a.name),
                a.fmu_type,
                ptr_of(&a.guid),
                ptr_of(&a.resources),
                functions,
                0,
                0,
            )
        }
    }

    pub fn free(c: fmi2Component) {
        // SAFETY: c is NULL or a live instance, not used afterwards.
        unsafe { fmi2FreeInstance(c) }
    }

    pub fn setup_and_enter(c: fmi2Component) -> (i32, i32) {
        // SAFETY: c is NULL or a live instance.
        unsafe {
            (
                fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
                fmi2EnterInitializationMode(c),
            )
        }
    }

    pub fn get_real_raw(c: fmi2Component, vr: *const u32, n: usize, out: *mut f64) -> i32 {
        // SAFETY: the test passes NULL pointers with n > 0 on purpose; the FMU
        // checks them before use, and valid ones hold n elements.
        unsafe { fmi2GetReal(c, vr, n, out) }
    }

    pub fn set_string_raw(c: fmi2Component, vr: u32, value: *const c_char) -> i32 {
        let values = [value];
        // SAFETY: one value reference and one (possibly NULL) string pointer.
        unsafe { fmi2SetString(c, &vr, 1, values.as_ptr()) }
    }

    pub fn get_state_null(c: fmi2Component) -> i32 {
        // SAFETY: a NULL out-pointer, which the FMU must refuse.
        unsafe { fmi2GetFMUstate(c, ptr::null_mut()) }
    }

    pub fn deserialize(c: fmi2Component, bytes: &[u8]) -> i32 {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: the buffer holds bytes.len() bytes; state is an out-pointer.
        let status =
            unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), bytes.len(), &mut state) };
        if !state.is_null() {
            // SAFETY: a state made by the call above, freed once.
            unsafe { fmi2FreeFMUstate(c, &mut state) };
        }
        status
    }

    pub fn versions() -> (String, String) {
        // SAFETY: both return static C strings.
        unsafe {
            (
                std::ffi::CStr::from_ptr(fmi2GetVersion())
                    .to_string_lossy()
                    .into_owned(),
                std::ffi::CStr::from_ptr(fmi2GetTypesPlatform())
                    .to_string_lossy()
                    .into_owned(),
            )
        }
    }

    pub fn non_utf8() -> CString {
        CString::new(vec![0x66, 0xff, 0xfe]).unwrap()
    }
}

/// The GUID of every model in the registry.
fn guids() -> Vec<&'static str> {
    MODELS.iter().map(|m| (m.guid)()).collect()
}

#[test]
fn version_and_platform() {
    assert_eq!(c::versions(), ("2.0".to_string(), "default".to_string()));
}

#[test]
fn instantiate_refuses_bad_arguments_with_null() {
    let guids = guids();
    let guid = guids[0];
    let refused: Vec<(&str, c::Args)> = vec![
        (
            "wrong GUID",
            c::Args {
                guid: Some(std::ffi::CString::new("{0000}").unwrap()),
                ..c::Args::new(guid)
            },
        ),
        (
            "NULL GUID",
            c::Args {
                guid: None,
                ..c::Args::new(guid)
            },
        ),
        (
            "NULL name",
            c::Args {
                name: None,
                ..c::Args::new(guid)
            },
        ),
        (
            "empty name",
            c::Args {
                name: Some(std::ffi::CString::new("").unwrap()),
                ..c::Args::new(guid)
            },
        ),
        (
            "model exchange",
            c::Args {
                fmu_type: 0,
                ..c::Args::new(guid)
            },
        ),
        (
            "not a file URI",
            c::Args {
                resources: Some(std::ffi::CString::new("http://x/").unwrap()),
                ..c::Args::new(guid)
            },
        ),
        (
            "non-UTF-8 name",
            c::Args {
                name: Some(c::non_utf8()),
                ..c::Args::new(guid)
            },
        ),
        (
            "NULL callbacks",
            c::Args {
                callbacks: false,
                ..c::Args::new(guid)
            },
        ),
    ];
    for (why, args) in refused {
        let comp = c::instantiate(&args);
        assert!(comp.is_null(), "{why} must give NULL");
    }
    for guid in &guids {
        let comp = c::instantiate(&c::Args {
            resources: None,
            ..c::Args::new(guid)
        });
        assert!(
            !comp.is_null(),
            "no resource location is fine: these FMUs need none"
        );
        c::free(comp);
    }
}

#[test]
fn null_pointers_are_errors_not_crashes() {
    let comp = c::instantiate(&c::Args::new(guids()[0]));
    assert_eq!(c::setup_and_enter(comp), (OK, OK));
    let mut out = [0.0; 2];
    let vrs = [0u32, 1];
    assert_eq!(
        c::get_real_raw(comp, std::ptr::null(), 2, out.as_mut_ptr()),
        ERROR
    );
    c::free(comp);
    let comp = c::instantiate(&c::Args::new(guids()[0]));
    c::setup_and_enter(comp);
    assert_eq!(
        c::get_real_raw(comp, vrs.as_ptr(), 2, std::ptr::null_mut()),
        ERROR
    );
    c::free(comp);
    let comp = c::instantiate(&c::Args::new(guids()[0]));
    c::setup_and_enter(comp);
    // Zero values with NULL arrays is a valid, empty call.
    assert_eq!(
        c::get_real_raw(comp, std::ptr::null(), 0, std::ptr::null_mut()),
        OK
    );
    assert_eq!(c::get_state_null(comp), ERROR);
    c::free(comp);
    // A NULL component.
    assert_eq!(c::setup_and_enter(std::ptr::null_mut()), (ERROR, ERROR));
    c::free(std::ptr::null_mut());
}

#[test]
fn null_and_non_utf8_strings_are_refused() {
    let comp = c::instantiate(&c::Args::new(guid::<NetworkDelay>()));
    let trace = NetworkDelay::layout()
        .table
        .by_name("trace")
        .unwrap()
        .value_reference;
    assert_eq!(c::set_string_raw(comp, trace, std::ptr::null()), ERROR);
    c::free(comp);
    let comp = c::instantiate(&c::Args::new(guid::<NetworkDelay>()));
    let bad = c::non_utf8();
    assert_eq!(c::set_string_raw(comp, trace, bad.as_ptr()), ERROR);
    c::free(comp);
    let comp = c::instantiate(&c::Args::new(guid::<NetworkDelay>()));
    let good = std::ffi::CString::new("").unwrap();
    assert_eq!(c::set_string_raw(comp, trace, good.as_ptr()), OK);
    assert_eq!(c::deserialize(comp, b"not a state"), ERROR);
    c::free(comp);
}

fn resident_kib() -> usize {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn ten_thousand_instances_created_and_freed_leave_no_growth() {
    let cycle = |n: usize| {
        for i in 0..n {
            let guid = guids()[i % MODELS.len()];
            let comp = c::instantiate(&c::Args::new(guid));
            assert!(!comp.is_null());
            assert_eq!(c::setup_and_enter(comp), (OK, OK));
            c::free(comp);
        }
    };
    // Warm up the allocator and the lazily built tables first.
    cycle(1_000);
    let before = resident_kib();
    cycle(10_000);
    let grown = resident_kib().saturating_sub(before);
    eprintln!("resident memory before {before} KiB, growth over 10,000 cycles {grown} KiB");
    assert!(
        grown < 1024,
        "resident memory grew by {grown} KiB over 10,000 cycles"
    );
}
