//! The pointer arguments of an FMI call, made from what the host's methods take: a slice or
//! `None` for NULL, checked to hold at least as many elements as the count passed with it (so
//! the host itself never hands an FMU a pointer it may not read), and FMU-state slots and
//! handles and strings, whatever the standard.

use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr;

/// Pointer for an array argument: NULL for `None`, else the slice, which holds at least `n`
/// elements (checked, so the host never passes a short array).
pub(crate) fn array<T>(s: Option<&[T]>, n: usize) -> *const T {
    match s {
        None => ptr::null(),
        Some(s) => {
            assert!(s.len() >= n, "host bug: array of {} elements passed with n = {n}", s.len());
            s.as_ptr()
        }
    }
}

/// [`array`] for an output array.
pub(crate) fn array_mut<T>(s: Option<&mut [T]>, n: usize) -> *mut T {
    match s {
        None => ptr::null_mut(),
        Some(s) => {
            assert!(s.len() >= n, "host bug: array of {} elements passed with n = {n}", s.len());
            s.as_mut_ptr()
        }
    }
}

/// Pointer for one output value: NULL for `None`.
pub(crate) fn out<T>(s: Option<&mut T>) -> *mut T {
    s.map_or(ptr::null_mut(), ptr::from_mut)
}

/// The importer's FMU-state variable (`fmi2FMUstate*`, `fmi3FMUState*`; NULL for `None`).
/// `usize` and a data pointer have the same size and alignment on this target, and the FMU
/// only ever stores a pointer value into the slot.
pub(crate) fn slot(s: Option<&mut usize>) -> *mut *mut c_void {
    s.map_or(ptr::null_mut(), |s| ptr::from_mut(s).cast::<*mut c_void>())
}

/// An FMU-state value the host passes: any number (a real handle, NULL or forged). The FMU
/// under test must never dereference a handle it did not hand out.
pub(crate) fn handle(h: usize) -> *mut c_void {
    ptr::without_provenance_mut(h)
}

/// A string argument: NULL for `None`.
pub(crate) fn c_string(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(ptr::null(), |s| s.as_ptr())
}

/// An array of string arguments (`fmi2String[]`, `fmi3String[]`): NULL for each `None`.
pub(crate) fn strings(strings: &[Option<&CStr>]) -> Vec<*const c_char> {
    strings.iter().map(|s| s.map_or(ptr::null(), CStr::as_ptr)).collect()
}
