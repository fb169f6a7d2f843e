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
/// `name`), catching panics, which `panicked` reports; the status code.
fn guarded<C>(
    pointer: *mut c_void,
    name: &str,
    body: impl FnOnce(&mut C) -> Fmi2Result,
    panicked: impl FnOnce(&mut C, &str) -> Fmi2Error,
) -> i32 {
    if pointer.is_null() {
        eprintln!("{name}: the instance is NULL");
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
