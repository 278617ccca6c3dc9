//! The six FMU-state functions, written once for both faces: FMI 2.0's `fmi2*FMUstate` and
//! FMI 3.0's `fmi3*FMUState` take the same arguments (an instance, an opaque state handle, a
//! byte buffer) and do the same; only the names in their messages differ ([`Names`]).
//!
//! # Safety (shared by every function)
//! As the exports that call them: `c` is NULL or a live instance of this FMU; each pointer is
//! NULL or valid for what its C signature says (a state variable to read and write, a size to
//! write, a buffer of `size` bytes).

use std::ffi::{c_int, c_void};
use std::ptr;

use super::boundary::{NULL_ARRAY, slice, slice_mut, with_instance};
use crate::calls::{Function, Status};

/// How a face names the state argument and its C type in messages.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Names {
    /// The parameter: `FMUstate` (FMI 2.0) or `FMUState` (FMI 3.0).
    pub argument: &'static str,
    /// Its C type: `fmi2FMUstate` or `fmi3FMUState`.
    pub c_type: &'static str,
}

/// An FMU state handle as the safe core sees it: an opaque number, `None` for NULL.
fn handle(state: *mut c_void) -> Option<usize> {
    (!state.is_null()).then_some(state.addr())
}

/// The handle the importer gets: the number as a pointer without provenance (it is only ever
/// looked up, never dereferenced).
fn pointer(state: usize) -> *mut c_void {
    std::ptr::without_provenance_mut(state)
}

/// `*GetFMUstate`: a new state in `*slot`, or the state already there overwritten.
pub(crate) unsafe fn get(c: *mut c_void, slot: *mut *mut c_void, names: Names) -> c_int {
    let f = Function::GetFmuState;
    // SAFETY: `slot` is NULL or points to the importer's state variable, NULL or a state of this
    // FMU; the value is only looked up, never dereferenced.
    unsafe {
        with_instance(c, f, |i| match slot.as_mut() {
            None => i.reject(f, &format!("{} is NULL (it must point to an {} variable)", names.argument, names.c_type)),
            Some(slot) => match i.get_fmu_state(handle(*slot)) {
                Ok(state) => {
                    *slot = pointer(state);
                    Status::Ok
                }
                Err(status) => status,
            },
        })
    }
}

/// `*SetFMUstate`.
pub(crate) unsafe fn set(c: *mut c_void, state: *mut c_void, names: Names) -> c_int {
    let f = Function::SetFmuState;
    // SAFETY: `state` is only looked up.
    unsafe {
        with_instance(c, f, |i| match handle(state) {
            Some(state) => i.set_fmu_state(state),
            None => i.reject(f, &format!("{} is NULL", names.argument)),
        })
    }
}

/// `*FreeFMUstate`: freeing a NULL state does nothing; a freed one leaves NULL in `*slot`.
pub(crate) unsafe fn free(c: *mut c_void, slot: *mut *mut c_void, names: Names) -> c_int {
    let f = Function::FreeFmuState;
    // SAFETY: `slot` is NULL or points to the importer's state variable.
    unsafe {
        with_instance(c, f, |i| match slot.as_mut() {
            None => i.reject(f, &format!("{} is NULL (it must point to an {} variable)", names.argument, names.c_type)),
            Some(slot) => match handle(*slot) {
                None => Status::Ok,
                Some(state) => {
                    let status = i.free_fmu_state(state);
                    if status == Status::Ok {
                        *slot = ptr::null_mut();
                    }
                    status
                }
            },
        })
    }
}

/// `*SerializedFMUstateSize`.
pub(crate) unsafe fn size(c: *mut c_void, state: *mut c_void, size: *mut usize, names: Names) -> c_int {
    let f = Function::SerializedFmuStateSize;
    // SAFETY: `size` is NULL or writable; `state` is only looked up.
    unsafe {
        with_instance(c, f, |i| match (handle(state), size.as_mut()) {
            (Some(state), Some(size)) => match i.serialized_fmu_state_size(state) {
                Ok(n) => {
                    *size = n;
                    Status::Ok
                }
                Err(status) => status,
            },
            (None, _) => i.reject(f, &format!("{} is NULL", names.argument)),
            (_, None) => i.reject(f, "size is NULL"),
        })
    }
}

/// `*SerializeFMUstate` into `bytes` (`size` of them).
pub(crate) unsafe fn serialize(c: *mut c_void, state: *mut c_void, bytes: *mut u8, size: usize, names: Names) -> c_int {
    let f = Function::SerializeFmuState;
    // SAFETY: `bytes` is NULL or holds `size` writable bytes.
    unsafe {
        with_instance(c, f, |i| match (handle(state), slice_mut(bytes, size)) {
            (Some(state), Some(out)) => i.serialize_fmu_state(state, out),
            (None, _) => i.reject(f, &format!("{} is NULL", names.argument)),
            (_, None) => i.reject(f, NULL_ARRAY),
        })
    }
}

/// `*DeSerializeFMUstate` of `bytes` (`size` of them) into a new state in `*slot`.
pub(crate) unsafe fn deserialize(
    c: *mut c_void,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
    names: Names,
) -> c_int {
    let f = Function::DeSerializeFmuState;
    // SAFETY: `bytes` is NULL or holds `size` bytes; `slot` is NULL or writable.
    unsafe {
        with_instance(c, f, |i| match (slice(bytes, size), slot.as_mut()) {
            (Some(bytes), Some(slot)) => match i.deserialize_fmu_state(bytes) {
                Ok(state) => {
                    *slot = pointer(state);
                    Status::Ok
                }
                Err(status) => status,
            },
            (None, _) => i.reject(f, NULL_ARRAY),
            (_, None) => {
                i.reject(f, &format!("{} is NULL (it must point to an {} variable)", names.argument, names.c_type))
            }
        })
    }
}
