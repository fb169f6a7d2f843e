//! Random sequences of FMI 3.0 calls against each FMU, through the exported
//! C functions: arrays with right and wrong value counts, any value
//! reference, FMU states (mutated, truncated), the functions the FMUs do not
//! provide. Invariants: every status is a valid fmi3Status, no call returns
//! fmi3Fatal (that would mean a caught panic), and fmi3Reset always brings an
//! instance back.
#![no_main]

#[path = "bytes.rs"]
mod bytes;

use bytes::Bytes;
use fmi_export::fmi3::variables::declared;
use fmi_export::model::Standard;
use fmi_export::variables::{Kind, Table};
use fmu_npc::models::MODELS;
use libfuzzer_sys::fuzz_target;

/// The C calls; the only unsafe code of the fuzz target.
mod c {
    use fmi_abi::fmi3::*;
    use fmu_npc::ffi::*;
    use std::ffi::{CStr, CString, c_char, c_void};
    use std::ptr;

    unsafe extern "C" fn logger(
        _: *mut c_void,
        status: i32,
        category: *const c_char,
        message: *const c_char,
    ) {
        assert!((0..=4).contains(&status) && !category.is_null() && !message.is_null());
        // SAFETY: the FMU passes NUL-terminated strings valid during the call.
        assert!(unsafe { CStr::from_ptr(message) }.to_bytes().len() < 1 << 20);
    }

    pub struct Instance(fmi3Instance);

    fn check(status: fmi3Status) -> fmi3Status {
        assert!(
            (0..=3).contains(&status),
            "status {status}: fatal or invalid"
        );
        status
    }

    impl Instance {
        pub fn new(token: &str) -> Self {
            let name = CString::new("fuzz").unwrap();
            let token = CString::new(token).unwrap();
            // SAFETY: valid C strings and callback for the duration of the call.
            let c = unsafe {
                fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    true,
                    false,
                    false,
                    ptr::null(),
                    0,
                    ptr::null_mut(),
                    Some(logger),
                    None,
                )
            };
            assert!(!c.is_null());
            Instance(c)
        }

        pub fn enter(&self, start: f64) -> fmi3Status {
            // SAFETY: a live instance.
            check(unsafe { fmi3EnterInitializationMode(self.0, false, 0.0, start, false, 0.0) })
        }
        pub fn exit(&self) -> fmi3Status {
            // SAFETY: a live instance.
            check(unsafe { fmi3ExitInitializationMode(self.0) })
        }
        pub fn terminate(&self) -> fmi3Status {
            // SAFETY: a live instance.
            check(unsafe { fmi3Terminate(self.0) })
        }
        pub fn reset(&self) -> fmi3Status {
            // SAFETY: a live instance.
            check(unsafe { fmi3Reset(self.0) })
        }
        pub fn step(&self, time: f64, h: f64) -> fmi3Status {
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            // SAFETY: a live instance and valid out-pointers.
            check(unsafe {
                fmi3DoStep(
                    self.0,
                    time,
                    h,
                    false,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            })
        }
        pub fn set_float64(&self, vr: &[u32], v: &[f64]) -> fmi3Status {
            // SAFETY: slices of their lengths.
            check(unsafe { fmi3SetFloat64(self.0, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) })
        }
        pub fn set_int32(&self, vr: &[u32], v: &[i32]) -> fmi3Status {
            // SAFETY: slices of their lengths.
            check(unsafe { fmi3SetInt32(self.0, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) })
        }
        pub fn set_boolean(&self, vr: &[u32], v: &[bool]) -> fmi3Status {
            // SAFETY: slices of their lengths.
            check(unsafe { fmi3SetBoolean(self.0, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) })
        }
        pub fn set_string(&self, vr: &[u32], text: &str, n: usize) -> fmi3Status {
            let s = CString::new(text.replace('\0', "")).unwrap();
            let values = vec![s.as_ptr(); n];
            // SAFETY: slices of their lengths; the strings outlive the call.
            check(unsafe { fmi3SetString(self.0, vr.as_ptr(), vr.len(), values.as_ptr(), n) })
        }
        pub fn get_float64(&self, vr: &[u32], n: usize) -> fmi3Status {
            let mut out = vec![0.0; n];
            // SAFETY: slices of their lengths.
            check(unsafe { fmi3GetFloat64(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr(), n) })
        }
        pub fn get_int32(&self, vr: &[u32], n: usize) -> fmi3Status {
            let mut out = vec![0; n];
            // SAFETY: slices of their lengths.
            check(unsafe { fmi3GetInt32(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr(), n) })
        }
        pub fn get_boolean(&self, vr: &[u32], n: usize) -> fmi3Status {
            let mut out = vec![false; n];
            // SAFETY: slices of their lengths.
            check(unsafe { fmi3GetBoolean(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr(), n) })
        }
        pub fn get_string(&self, vr: &[u32], n: usize) -> fmi3Status {
            let mut out = vec![ptr::null(); n];
            // SAFETY: slices of their lengths.
            let status =
                check(unsafe { fmi3GetString(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr(), n) });
            if status == 0 {
                for p in out {
                    // SAFETY: on fmi3OK every entry is a valid C string until the next call.
                    assert!(
                        !p.is_null() && unsafe { CStr::from_ptr(p) }.to_bytes().len() < 1 << 20
                    );
                }
            }
            status
        }
        /// A call of a function the FMUs do not provide, or of a type they
        /// have no variable of.
        pub fn unprovided(&self, which: u8, vr: &[u32]) -> fmi3Status {
            let mut out = vec![0.0f32; vr.len()];
            // SAFETY: a live instance; slices of their lengths.
            check(unsafe {
                match which % 4 {
                    0 => fmi3EnterEventMode(self.0),
                    1 => fmi3GetFloat32(self.0, vr.as_ptr(), vr.len(), out.as_mut_ptr(), out.len()),
                    2 => fmi3EnterConfigurationMode(self.0),
                    _ => fmi3EvaluateDiscreteStates(self.0),
                }
            })
        }
        pub fn logging(&self, on: bool) -> fmi3Status {
            let names = [c"logEvents".as_ptr(), c"logCalls".as_ptr()];
            // SAFETY: two valid C strings.
            check(unsafe { fmi3SetDebugLogging(self.0, on, names.len(), names.as_ptr()) })
        }
        /// Gets a state, serializes it and feeds back a (mutated, truncated)
        /// copy, and sets one of the states; frees everything it made.
        pub fn state_round(&self, mutate: Option<(usize, u8)>, truncate: Option<usize>) {
            let mut state: fmi3FMUState = ptr::null_mut();
            // SAFETY: a live instance and a valid out-pointer.
            if check(unsafe { fmi3GetFMUState(self.0, &mut state) }) != 0 {
                return;
            }
            let mut size = 0usize;
            // SAFETY: state is live; size is a valid out-pointer.
            if check(unsafe { fmi3SerializedFMUStateSize(self.0, state, &mut size) }) == 0 {
                let mut bytes = vec![0u8; size];
                // SAFETY: the buffer holds `size` bytes.
                check(unsafe { fmi3SerializeFMUState(self.0, state, bytes.as_mut_ptr(), size) });
                if let Some((at, x)) = mutate {
                    if !bytes.is_empty() {
                        let i = at % bytes.len();
                        bytes[i] ^= x;
                    }
                }
                let len = truncate.map_or(bytes.len(), |t| t.min(bytes.len()));
                let mut copy: fmi3FMUState = ptr::null_mut();
                // SAFETY: the buffer holds at least `len` bytes; copy is an out-pointer.
                if check(unsafe { fmi3DeserializeFMUState(self.0, bytes.as_ptr(), len, &mut copy) })
                    == 0
                {
                    // SAFETY: copy is a live state made above, set then freed once.
                    check(unsafe { fmi3SetFMUState(self.0, copy) });
                    // SAFETY: as above.
                    check(unsafe { fmi3FreeFMUState(self.0, &mut copy) });
                }
            }
            // SAFETY: state is live and set back, then freed once.
            check(unsafe { fmi3SetFMUState(self.0, state) });
            // SAFETY: as above.
            check(unsafe { fmi3FreeFMUState(self.0, &mut state) });
        }
    }

    impl Drop for Instance {
        fn drop(&mut self) {
            // SAFETY: the instance is live and freed once.
            unsafe { fmi3FreeInstance(self.0) }
        }
    }
}

/// Value references of FMI 3.0 variables, mostly of `kind`, sometimes
/// anything, and the values they hold: usually right, sometimes one off.
fn references(input: &mut Bytes, table: &Table, kind: Kind) -> (Vec<u32>, usize) {
    let variables = declared(table);
    let of_kind: Vec<u32> = variables
        .iter()
        .filter(|d| d.first().kind == kind)
        .map(|d| d.value_reference())
        .collect();
    let vrs = input.references(&of_kind);
    let size = |vr: &u32| {
        let found = variables.iter().find(|d| d.value_reference() == *vr);
        found.map_or(1, |d| d.elements.len())
    };
    let n: usize = vrs.iter().map(size).sum();
    let n = match input.byte().unwrap_or(0) {
        250.. => n + 1,
        240.. => n.saturating_sub(1),
        _ => n,
    };
    (vrs, n)
}

fuzz_target!(|data: &[u8]| {
    let mut input = Bytes(data);
    let Some(model) = input.byte() else { return };
    let entry = &MODELS[usize::from(model) % MODELS.len()];
    let table = &(entry.table)();
    let fmu = c::Instance::new(entry.token(Standard::Fmi3));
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
                let status = fmu.enter(start);
                if status == 0 {
                    time = start;
                }
                status
            }
            1 => fmu.exit(),
            2 => fmu.terminate(),
            3 => {
                time = 0.0;
                let status = fmu.reset();
                assert_eq!(status, 0, "fmi3Reset must always recover the instance");
                status
            }
            4 => {
                let (vr, n) = references(&mut input, table, Kind::Real);
                let v: Vec<f64> = (0..n).map(|_| input.f64()).collect();
                fmu.set_float64(&vr, &v)
            }
            5 => {
                let (vr, n) = references(&mut input, table, Kind::Integer);
                let v: Vec<i32> = (0..n).map(|_| (input.u32() as i32) % 40 - 3).collect();
                fmu.set_int32(&vr, &v)
            }
            6 => {
                let (vr, n) = references(&mut input, table, Kind::Boolean);
                let v: Vec<bool> = (0..n).map(|_| input.byte().unwrap_or(0) % 2 == 0).collect();
                fmu.set_boolean(&vr, &v)
            }
            7 => {
                let (vr, n) = references(&mut input, table, Kind::String);
                let text: String = (0..input.byte().unwrap_or(0) % 12)
                    .map(|_| char::from(input.byte().unwrap_or(b'x')))
                    .collect();
                fmu.set_string(&vr, &text, n)
            }
            8 => {
                let (vr, n) = references(&mut input, table, Kind::Real);
                fmu.get_float64(&vr, n)
            }
            9 => {
                let (vr, n) = references(&mut input, table, Kind::Integer);
                fmu.get_int32(&vr, n)
            }
            10 => {
                let (vr, n) = references(&mut input, table, Kind::Boolean);
                fmu.get_boolean(&vr, n)
            }
            11 => {
                let (vr, n) = references(&mut input, table, Kind::String);
                fmu.get_string(&vr, n)
            }
            12 => {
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
            13 => {
                let mutate = (input.byte().unwrap_or(0) > 128)
                    .then(|| (input.u32() as usize, input.byte().unwrap_or(1)));
                let truncate =
                    (input.byte().unwrap_or(0) > 200).then(|| input.u32() as usize % 4096);
                fmu.state_round(mutate, truncate);
                0
            }
            14 => {
                let which = input.byte().unwrap_or(0);
                let (vr, _) = references(&mut input, table, Kind::Real);
                fmu.unprovided(which, &vr)
            }
            _ => fmu.logging(input.byte().unwrap_or(0) % 2 == 0),
        };
    }
});
