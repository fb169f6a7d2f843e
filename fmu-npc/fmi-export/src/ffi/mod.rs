//! The C interface of every FMI version, and every `unsafe` block of the
//! crate: each function checks its pointers, turns them into safe slices and
//! strings, and hands over to the version's instance; a panic is caught
//! here, logged, and turns the instance fatal. What both versions' functions
//! share is here; [`fmi2`] and [`fmi3`] hold the functions.
#![allow(unsafe_code)]

pub mod fmi2;
pub mod fmi3;

use fmi_abi::status::status_code;
use fmi_abi::{Fmi2Error, Fmi2Res, Fmi2Result};
use std::any::Any;
use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The most values one call may name; more is taken for a corrupt count.
const MAX_VALUES: usize = 1 << 24;

/// An instance that a bad argument is reported to, as the version's
/// function `F` names it.
pub(crate) trait Refuse<F> {
    fn refuse(&mut self, f: F, message: &str) -> Fmi2Error;
}

/// A C string for the logger: no interior NUL.
fn c_text(text: &str) -> CString {
    let clean = text.replace('\0', "?");
    CString::new(clean).expect("interior NULs were replaced")
}

fn panic_text(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// Runs `body` on the instance `C` behind `pointer` (of the function
/// `name` gives), catching panics, which `panicked` reports; the status code.
#[inline]
fn guarded<C>(
    pointer: *mut c_void,
    name: impl FnOnce() -> &'static str,
    body: impl FnOnce(&mut C) -> Fmi2Result,
    panicked: impl FnOnce(&mut C, &str) -> Fmi2Error,
) -> i32 {
    if pointer.is_null() {
        eprintln!("{}: the instance is NULL", name());
        return status_code(Err(Fmi2Error::Error));
    }
    // SAFETY: a non-NULL instance is one the version's instantiate function
    // returned and its free function has not freed; the standard makes this
    // the host's duty, and allows no concurrent calls on one instance.
    let instance = unsafe { &mut *(pointer as *mut C) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
        Ok(result) => status_code(result),
        Err(payload) => {
            let text = panic_text(payload.as_ref());
            let fatal = catch_unwind(AssertUnwindSafe(|| panicked(instance, &text)));
            status_code(Err(fatal.unwrap_or(Fmi2Error::Fatal)))
        }
    }
}

/// The `n` values behind `ptr`, which the host passes as an array of `n`.
#[inline]
fn input<'a, T, F, R: Refuse<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    what: &str,
    ptr: *const T,
    n: usize,
) -> Result<&'a [T], Fmi2Error> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() || n > MAX_VALUES {
        return Err(bad_array(fmu, f, what, ptr.is_null(), n, "holds"));
    }
    // SAFETY: non-NULL, and the standard has the host pass an array of `n`
    // initialised elements that stays valid during the call.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Room for `n` values behind `ptr`.
#[inline]
fn output<'a, T, F, R: Refuse<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    what: &str,
    ptr: *mut T,
    n: usize,
) -> Result<&'a mut [T], Fmi2Error> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() || n > MAX_VALUES {
        return Err(bad_array(fmu, f, what, ptr.is_null(), n, "must hold"));
    }
    // SAFETY: non-NULL, and the standard has the host pass room for `n`
    // elements, not aliased by anything else during the call.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// The error for an array argument that is NULL or implausibly long.
#[cold]
fn bad_array<F, R: Refuse<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    what: &str,
    null: bool,
    n: usize,
    holds: &str,
) -> Fmi2Error {
    if null {
        fmu.refuse(f, &format!("{what} is NULL but {holds} {n} values"))
    } else {
        fmu.refuse(f, &format!("{n} values is implausibly many for {what}"))
    }
}

/// A UTF-8 string the host passes.
fn text_in<'a, F, R: Refuse<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    what: &str,
    s: *const c_char,
) -> Result<&'a str, Fmi2Error> {
    if s.is_null() {
        return Err(fmu.refuse(f, &format!("{what} is NULL")));
    }
    // SAFETY: non-NULL, and the standard has the host pass a NUL-terminated
    // string that stays valid during the call.
    let c = unsafe { CStr::from_ptr(s) };
    match c.to_str() {
        Ok(text) => Ok(text),
        Err(_) => Err(fmu.refuse(f, &format!("{what} is not valid UTF-8"))),
    }
}

/// Writes `value` where the host's pointer `ptr` points.
fn write<T, F, R: Refuse<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    what: &str,
    ptr: *mut T,
    value: T,
) -> Fmi2Result {
    output(fmu, f, what, ptr, 1)?[0] = value;
    Ok(Fmi2Res::Ok)
}

/// A string argument of an instantiate function: `Ok(None)` for NULL.
fn optional_text<'a>(s: *const c_char) -> Result<Option<&'a str>, ()> {
    if s.is_null() {
        return Ok(None);
    }
    // SAFETY: non-NULL, and the standard has the host pass a NUL-terminated string.
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str().map(Some).map_err(|_| ())
}

/// What an FMU state handle points to, in either version.
type StateHandle = Box<dyn Any + Send>;

/// The FMU-state calls of a version's instance, which the shared C halves
/// below drive.
pub(crate) trait States<F>: Refuse<F> {
    fn get_state(&mut self) -> Result<StateHandle, Fmi2Error>;
    fn update_state(&mut self, state: &mut (dyn Any + Send)) -> Fmi2Result;
    fn set_state(&mut self, state: &(dyn Any + Send)) -> Fmi2Result;
    fn free_state(&mut self) -> Fmi2Result;
    fn serialize_state(&mut self, f: F, state: &(dyn Any + Send)) -> Result<Vec<u8>, Fmi2Error>;
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<StateHandle, Fmi2Error>;
}

/// How a version names what its FMU-state functions take: the state
/// argument (`FMUstate`, `FMUState`) and the size function.
pub(crate) struct StateNames {
    pub state: &'static str,
    pub size_function: &'static str,
}

/// The handle behind a non-NULL `state`.
fn handle<'a, F, R: Refuse<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    names: &StateNames,
    state: *mut c_void,
) -> Result<&'a StateHandle, Fmi2Error> {
    if state.is_null() {
        return Err(fmu.refuse(f, &format!("{} is NULL", names.state)));
    }
    // SAFETY: a live state returned by the version's get or deserialize function.
    Ok(unsafe { &*(state as *const StateHandle) })
}

/// fmiXGetFMUState: a new state where `*state` is NULL, else the state
/// there overwritten.
fn get_fmu_state<F: Copy, R: States<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    names: &StateNames,
    state: *mut *mut c_void,
) -> Fmi2Result {
    let slot = output(fmu, f, names.state, state, 1)?;
    if slot[0].is_null() {
        let snapshot = fmu.get_state()?;
        slot[0] = Box::into_raw(Box::new(snapshot)) as *mut c_void;
        return Ok(Fmi2Res::Ok);
    }
    // SAFETY: a non-NULL *state is a state returned before and not freed
    // (the standard's rule for reusing it).
    let handle = unsafe { &mut *(slot[0] as *mut StateHandle) };
    fmu.update_state(handle.as_mut())
}

fn set_fmu_state<F: Copy, R: States<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    names: &StateNames,
    state: *mut c_void,
) -> Fmi2Result {
    let handle = handle(fmu, f, names, state)?;
    fmu.set_state(handle.as_ref())
}

/// fmiXFreeFMUState: frees `*state` (nothing for NULL) and sets it NULL.
fn free_fmu_state<F: Copy, R: States<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    names: &StateNames,
    state: *mut *mut c_void,
) -> Fmi2Result {
    let slot = output(fmu, f, names.state, state, 1)?;
    if slot[0].is_null() {
        return Ok(Fmi2Res::Ok);
    }
    // SAFETY: a live state made by this library, given up by the host here.
    drop(unsafe { Box::from_raw(slot[0] as *mut StateHandle) });
    slot[0] = std::ptr::null_mut();
    fmu.free_state()
}

fn serialized_size<F: Copy, R: States<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    names: &StateNames,
    state: *mut c_void,
    size: *mut usize,
) -> Fmi2Result {
    let handle = handle(fmu, f, names, state)?;
    let bytes = fmu.serialize_state(f, handle.as_ref())?;
    write(fmu, f, "size", size, bytes.len())
}

fn serialize<F: Copy, R: States<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    names: &StateNames,
    state: *mut c_void,
    buffer: *mut u8,
    size: usize,
) -> Fmi2Result {
    let handle = handle(fmu, f, names, state)?;
    let bytes = fmu.serialize_state(f, handle.as_ref())?;
    if size < bytes.len() {
        let message = format!(
            "size = {size} is less than the {} bytes of the state ({} gives it)",
            bytes.len(),
            names.size_function
        );
        return Err(fmu.refuse(f, &message));
    }
    output(fmu, f, "serializedState", buffer, bytes.len())?.copy_from_slice(&bytes);
    Ok(Fmi2Res::Ok)
}

fn deserialize<F: Copy, R: States<F> + ?Sized>(
    fmu: &mut R,
    f: F,
    names: &StateNames,
    buffer: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Fmi2Result {
    let bytes = input(fmu, f, "serializedState", buffer, size)?;
    let slot = output(fmu, f, names.state, state, 1)?;
    let snapshot = fmu.deserialize_state(bytes)?;
    slot[0] = Box::into_raw(Box::new(snapshot)) as *mut c_void;
    Ok(Fmi2Res::Ok)
}

/// Implements [`States`] for a version's `dyn Fmu` by its own methods.
macro_rules! states_of {
    ($fmu:path, $function:path) => {
        impl $crate::ffi::States<$function> for dyn $fmu {
            fn get_state(&mut self) -> Result<Box<dyn std::any::Any + Send>, fmi_abi::Fmi2Error> {
                <dyn $fmu>::get_state(self)
            }
            fn update_state(
                &mut self,
                state: &mut (dyn std::any::Any + Send),
            ) -> fmi_abi::Fmi2Result {
                <dyn $fmu>::update_state(self, state)
            }
            fn set_state(&mut self, state: &(dyn std::any::Any + Send)) -> fmi_abi::Fmi2Result {
                <dyn $fmu>::set_state(self, state)
            }
            fn free_state(&mut self) -> fmi_abi::Fmi2Result {
                <dyn $fmu>::free_state(self)
            }
            fn serialize_state(
                &mut self,
                f: $function,
                state: &(dyn std::any::Any + Send),
            ) -> Result<Vec<u8>, fmi_abi::Fmi2Error> {
                <dyn $fmu>::serialize_state(self, f, state)
            }
            fn deserialize_state(
                &mut self,
                bytes: &[u8],
            ) -> Result<Box<dyn std::any::Any + Send>, fmi_abi::Fmi2Error> {
                <dyn $fmu>::deserialize_state(self, bytes)
            }
        }
    };
}
use states_of;
