//! Random sequences of FMI calls and packets against each FMU, through the
//! exported C functions. Invariants: every status is a valid fmi2Status, no
//! call returns fmi2Fatal (that would mean a caught panic), and fmi2Reset
//! always brings an instance back.
#![no_main]

use fmi_export::variables::{Kind, Table};
use fmu_npc::models::MODELS;
use libfuzzer_sys::fuzz_target;

/// The C calls; the only unsafe code of the fuzz target.
mod c {
    use fmi_abi::fmi2::*;
    use fmu_npc::ffi::*;
    use std::ffi::{CString, c_char, c_int, c_void};

    unsafe extern "C" {
        fn fuzz_logger(
            env: *mut c_void,
            instance: *const c_char,
            status: c_int,
            category: *const c_char,
            message: *const c_char,
            ...
        );
    }

    pub struct Instance(fmi2Component);

    fn check(status: fmi2Status) -> fmi2Status {
        assert!(
            (0..=3).contains(&status),
            "status {status}: fatal or invalid"
        );
        status
    }

    impl Instance {
        pub fn new(guid: &str) -> Self {
            let callbacks = fmi2CallbackFunctions {
                logger: Some(fuzz_logger),
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            };
            let name = CString::new("fuzz").unwrap();
            let guid = CString::new(guid).unwrap();
            let uri = CString::new("file:///tmp").unwrap();
            // SAFETY: valid C strings and callbacks for the duration of the call.
            let c = unsafe {
                fmi2Instantiate(
                    name.as_ptr(),
                    1,
                    guid.as_ptr(),
                    uri.as_ptr(),
                    &callbacks,
                    0,
                    1,
                )
            };
            assert!(!c.is_null());
            Instance(c)
        }

        pub fn setup(&self, start: f64) -> fmi2Status {
            // SAFETY: a live instance.
            check(unsafe { fmi2SetupExperiment(self.0, 0, 0.0, start, 0, 0.0) })
        }
        pub fn enter(&self) -> fmi2Status {
            // SAFETY: a live instance.
            check(unsafe { fmi2EnterInitializationMode(self.0) })
        }
        pub fn exit(&self) -> fmi2Status {
            // SAFETY: a live instance.
            check(unsafe { fmi2ExitInitializationMode(self.0) })
        }
        pub fn terminate(&self) -> fmi2Status {
            // SAFETY: a live instance.
            check(unsafe { fmi2Terminate(self.0) })
        }
        pub fn reset(&self) -> fmi2Status {
            // SAFETY: a live instance.
            check(unsafe { fmi2Reset(self.0) })
        }
        pub fn step(&self, time: f64, h: f64) -> fmi2Status {
            // SAFETY: a live instance.
            check(unsafe { fmi2DoStep(self.0, time, h, 0) })
        }
        pub fn set_real(&self, vr: &[u32], v: &[f64]) -> fmi2Status {
            // SAFETY: slices of vr.len() elements.
            check(unsafe { fmi2SetReal(self.0, vr.as_ptr(), vr.len(), v.as_ptr()) })
        }
        pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> fmi2Status {
            // SAFETY: slices of vr.len() elements.
            check(unsafe { fmi2SetInteger(self.0, vr.as_ptr(), vr.len(), v.as_ptr()) })
        }
        pub fn set_boolean(&self, vr: &[u32], v: &[i32]) -> fmi2Status {
            // SAFETY: slices of vr.len() elements.
            check(unsafe { fmi2SetBoolean(self.0, vr.as_ptr(), vr.len(), v.as_ptr()) })
        }
        pub fn set_string(&self, vr: &[u32], text: &str) -> fmi2Status {
            let s = CString::new(text.replace('\0', "")).unwrap();
            let values = vec![s.as_ptr(); vr.len()];
            // SAFETY: slices of vr.len() elements, the strings outlive the call.
            check(unsafe { fmi2SetString(self.0, vr.as_ptr(), vr.len(), values.as_ptr()) })
        }
        pub fn get_real(&self, vr: &[u32]) -> fmi2Status {
            let mut out = vec![0.0; vr.len()];
            // SAFETY: slices of vr.len() elements.
            check(unsafe { fmi2GetReal(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr()) })
        }
        pub fn get_integer(&self, vr: &[u32]) -> fmi2Status {
            let mut out = vec![0; vr.len()];
            // SAFETY: slices of vr.len() elements.
            check(unsafe { fmi2GetInteger(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr()) })
        }
        pub fn get_boolean(&self, vr: &[u32]) -> fmi2Status {
            let mut out = vec![0; vr.len()];
            // SAFETY: slices of vr.len() elements.
            check(unsafe { fmi2GetBoolean(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr()) })
        }
        pub fn get_string(&self, vr: &[u32]) -> fmi2Status {
            let mut out = vec![std::ptr::null(); vr.len()];
            // SAFETY: slices of vr.len() elements.
            let status =
                check(unsafe { fmi2GetString(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr()) });
            if status == 0 {
                for p in out {
                    // SAFETY: on fmi2OK every entry is a valid C string until the next call.
                    assert!(
                        !p.is_null()
                            && unsafe { std::ffi::CStr::from_ptr(p) }.to_bytes().len() < 1 << 20
                    );
                }
            }
            status
        }
        pub fn logging(&self, on: bool) -> fmi2Status {
            let names = [c"logEvents".as_ptr(), c"logCalls".as_ptr()];
            // SAFETY: two valid C strings.
            check(unsafe {
                fmi2SetDebugLogging(self.0, c_int::from(on), names.len(), names.as_ptr())
            })
        }
        /// Gets a state, optionally serializes it and feeds back a mutated
        /// copy, and sets one of the states; frees everything it made.
        pub fn state_round(&self, mutate: Option<(usize, u8)>, truncate: Option<usize>) {
            let mut state: fmi2FMUstate = std::ptr::null_mut();
            // SAFETY: a live instance and a valid out-pointer.
            if check(unsafe { fmi2GetFMUstate(self.0, &mut state) }) != 0 {
                return;
            }
            let mut size = 0usize;
            // SAFETY: state is live; size is a valid out-pointer.
            if check(unsafe { fmi2SerializedFMUstateSize(self.0, state, &mut size) }) == 0 {
                let mut bytes = vec![0 as fmi2Byte; size];
                // SAFETY: the buffer holds `size` bytes.
                check(unsafe { fmi2SerializeFMUstate(self.0, state, bytes.as_mut_ptr(), size) });
                if let Some((at, x)) = mutate {
                    if !bytes.is_empty() {
                        let i = at % bytes.len();
                        bytes[i] ^= x as fmi2Byte;
                    }
                }
                let len = truncate.map_or(bytes.len(), |t| t.min(bytes.len()));
                let mut copy: fmi2FMUstate = std::ptr::null_mut();
                // SAFETY: the buffer holds at least `len` bytes; copy is an out-pointer.
                if check(unsafe { fmi2DeSerializeFMUstate(self.0, bytes.as_ptr(), len, &mut copy) })
                    == 0
                {
                    // SAFETY: copy is a live state made above.
                    check(unsafe { fmi2SetFMUstate(self.0, copy) });
                    // SAFETY: copy is live and freed once.
                    check(unsafe { fmi2FreeFMUstate(self.0, &mut copy) });
                }
            }
            // SAFETY: state is live and set back, then freed once.
            check(unsafe { fmi2SetFMUstate(self.0, state) });
            // SAFETY: as above.
            check(unsafe { fmi2FreeFMUstate(self.0, &mut state) });
        }
    }

    impl Drop for Instance {
        fn drop(&mut self) {
            // SAFETY: the instance is live and freed once.
            unsafe { fmi2FreeInstance(self.0) }
        }
    }
}

#[path = "bytes.rs"]
mod bytes;

use bytes::Bytes;

/// Value references: mostly real ones of `kind`, sometimes anything.
fn references(input: &mut Bytes, table: &Table, kind: Kind) -> Vec<u32> {
    let of_kind: Vec<u32> = table
        .variables()
        .iter()
        .filter(|v| v.kind == kind)
        .map(|v| v.value_reference)
        .collect();
    input.references(&of_kind)
}

/// The table and GUID of the registry's model picked by `model`.
fn table_of(model: u8) -> (Table, &'static str) {
    let entry = &MODELS[usize::from(model) % MODELS.len()];
    ((entry.table)(), (entry.guid)())
}

fuzz_target!(|data: &[u8]| {
    let mut input = Bytes(data);
    let Some(model) = input.byte() else { return };
    let (table, guid) = table_of(model);
    let table = &table;
    let fmu = c::Instance::new(guid);
    // The communication point reached: steps of h follow each other.
    let mut time = 0.0f64;
    while let Some(op) = input.byte() {
        // Every call checks its own status (see `c::check`).
        let _status = match op % 16 {
            0 => {
                let start = if input.byte().unwrap_or(0) < 200 {
                    0.0
                } else {
                    input.f64()
                };
                let status = fmu.setup(start);
                if status == 0 {
                    time = start;
                }
                status
            }
            1 => fmu.enter(),
            2 => fmu.exit(),
            3 => fmu.terminate(),
            4 => {
                time = 0.0;
                let status = fmu.reset();
                assert_eq!(status, 0, "fmi2Reset must always recover the instance");
                status
            }
            5 => {
                let vr = references(&mut input, table, Kind::Real);
                let v: Vec<f64> = vr.iter().map(|_| input.f64()).collect();
                fmu.set_real(&vr, &v)
            }
            6 => {
                let vr = references(&mut input, table, Kind::Integer);
                let v: Vec<i32> = vr.iter().map(|_| (input.u32() as i32) % 40 - 3).collect();
                fmu.set_integer(&vr, &v)
            }
            7 => {
                let vr = references(&mut input, table, Kind::Boolean);
                let v: Vec<i32> = vr
                    .iter()
                    .map(|_| i32::from(input.byte().unwrap_or(0)))
                    .collect();
                fmu.set_boolean(&vr, &v)
            }
            8 => {
                let vr = references(&mut input, table, Kind::String);
                let text: String = (0..input.byte().unwrap_or(0) % 12)
                    .map(|_| char::from(input.byte().unwrap_or(b'x')))
                    .collect();
                fmu.set_string(&vr, &text)
            }
            9 => fmu.get_real(&references(&mut input, table, Kind::Real)),
            10 => fmu.get_integer(&references(&mut input, table, Kind::Integer)),
            11 => fmu.get_boolean(&references(&mut input, table, Kind::Boolean)),
            12 => fmu.get_string(&references(&mut input, table, Kind::String)),
            13 => {
                let h = if input.byte().unwrap_or(0) < 220 {
                    1.0
                } else {
                    input.f64()
                };
                let status = fmu.step(time, h);
                if status == 0 {
                    time += h;
                }
                status
            }
            14 => {
                let mutate = (input.byte().unwrap_or(0) > 128)
                    .then(|| (input.u32() as usize, input.byte().unwrap_or(1)));
                let truncate =
                    (input.byte().unwrap_or(0) > 200).then(|| input.u32() as usize % 4096);
                fmu.state_round(mutate, truncate);
                0
            }
            _ => fmu.logging(input.byte().unwrap_or(0) % 2 == 0),
        };
    }
});
