//! The one FFI boundary: link-time hook, NULL checks, pointer → slice, panic → status, logger calls.

use std::any::Any;
use std::ffi::{CStr, CString};
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::types::*;
use crate::calls::{Function, Status};
use crate::instance::{Component, Factory};
use crate::logging::Category;

unsafe extern "Rust" {
    /// Defined by `export_fmu!` in the FMU crate (critical-section style link-time hook);
    /// the version suffix keeps an FMU built against an incompatible layer from linking.
    fn __fmi_export_factory_v1() -> &'static dyn Factory;
}

pub(crate) fn factory() -> &'static dyn Factory {
    // SAFETY: `export_fmu!` defines this symbol with exactly this signature; it has no
    // preconditions. A missing definition is a link error, not UB.
    unsafe { __fmi_export_factory_v1() }
}

/// What an `fmi2Component` points to: a thin pointer to the type-erased instance.
pub(crate) type Handle = Box<dyn Component>;

pub(crate) const NULL_ARRAY: &str = "an array argument is NULL although its length is > 0";

pub(crate) fn to_c(status: Status) -> fmi2Status {
    status as fmi2Status
}

/// Runs `body` and maps a panic to `on_panic`, for calls that have no instance to report to.
pub(crate) fn catch<R>(on_panic: R, body: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(on_panic)
}

/// Runs `body` on the instance behind `c`: NULL → `fmi2Error`; a panic → logged, the instance
/// poisoned (state Error), `fmi2Error`. Inlined into each export (no-panic path: a NULL check).
///
/// # Safety
/// `c` is NULL or a live pointer returned by `fmi2Instantiate`, not used concurrently (FMI 2.0 §2.1.5).
#[inline(always)]
pub(crate) unsafe fn with_instance(
    c: fmi2Component,
    f: Function,
    body: impl FnOnce(&mut dyn Component) -> Status,
) -> fmi2Status {
    // SAFETY: guaranteed by the caller; `as_mut` handles NULL.
    let Some(instance) = (unsafe { c.cast::<Handle>().as_mut() }) else {
        return fmi2Error;
    };
    match catch_unwind(AssertUnwindSafe(|| body(&mut **instance))) {
        Ok(status) => to_c(status),
        Err(payload) => panicked(&mut **instance, f, payload),
    }
}

#[cold]
#[inline(never)]
pub(crate) fn panicked(instance: &mut dyn Component, f: Function, payload: Box<dyn Any + Send>) -> fmi2Status {
    let message = panic_message(&*payload);
    // Logging must not unwind into C either.
    let _ = catch_unwind(AssertUnwindSafe(|| instance.poison(f, &message)));
    fmi2Error
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    match (payload.downcast_ref::<&str>(), payload.downcast_ref::<String>()) {
        (Some(s), _) => (*s).to_owned(),
        (_, Some(s)) => s.clone(),
        _ => "(non-string panic payload)".to_owned(),
    }
}

/// An importer array of `n` elements; `None` if it is NULL while `n > 0`.
///
/// # Safety
/// If non-NULL, `p` points to `n` initialised `T`s that stay valid and unaliased for `'a`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    match n {
        0 => Some(&[]),
        // SAFETY: non-NULL with `n` elements, guaranteed by the caller.
        _ => (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// # Safety
/// As [`slice`], and the elements are writable and not read or written elsewhere for `'a`.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    match n {
        0 => Some(&mut []),
        // SAFETY: non-NULL with `n` writable elements, guaranteed by the caller.
        _ => (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}

/// A typed get's arrays as slices, then `body` on them; a NULL one is refused ([`NULL_ARRAY`]).
/// What every typed get of both standards does once its counts are checked.
///
/// # Safety
/// `vrs` is NULL or holds `n_vrs` elements, `values` is NULL or holds `n_values` writable ones.
#[inline(always)]
pub(crate) unsafe fn get_values<T>(
    i: &mut dyn Component,
    f: Function,
    vrs: *const fmi2ValueReference,
    n_vrs: usize,
    values: *mut T,
    n_values: usize,
    body: impl FnOnce(&mut dyn Component, &[u32], &mut [T]) -> Status,
) -> Status {
    // SAFETY: guaranteed by the caller.
    match unsafe { (slice(vrs, n_vrs), slice_mut(values, n_values)) } {
        (Some(vrs), Some(values)) => body(i, vrs, values),
        _ => i.reject(f, NULL_ARRAY),
    }
}

/// As [`get_values`], for the typed sets: `values` is read only.
///
/// # Safety
/// As [`get_values`]; `values` is NULL or holds `n_values` readable elements.
#[inline(always)]
pub(crate) unsafe fn set_values<T>(
    i: &mut dyn Component,
    f: Function,
    vrs: *const fmi2ValueReference,
    n_vrs: usize,
    values: *const T,
    n_values: usize,
    body: impl FnOnce(&mut dyn Component, &[u32], &[T]) -> Status,
) -> Status {
    // SAFETY: guaranteed by the caller.
    match unsafe { (slice(vrs, n_vrs), slice(values, n_values)) } {
        (Some(vrs), Some(values)) => body(i, vrs, values),
        _ => i.reject(f, NULL_ARRAY),
    }
}

/// A NUL-terminated importer string, lossily decoded; `None` if NULL.
///
/// # Safety
/// If non-NULL, `p` points to a NUL-terminated string valid for the duration of the call.
pub(crate) unsafe fn string(p: fmi2String) -> Option<String> {
    // SAFETY: non-NULL and NUL-terminated, guaranteed by the caller.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// The importer's String values as text: each must be non-NULL, NUL-terminated UTF-8 (FMI 2.0
/// §2.2.7, FMI 3.0 §2.2.6.1); the first that is not is named in the error.
///
/// # Safety
/// Each non-NULL pointer of `values` points to a NUL-terminated string valid for the call.
pub(crate) unsafe fn texts(values: &[*const std::ffi::c_char]) -> Result<Vec<&str>, String> {
    values
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            if p.is_null() {
                return Err(format!("value[{k}] is NULL, not a string"));
            }
            // SAFETY: non-NULL and NUL-terminated, guaranteed by the caller.
            unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| format!("value[{k}] is not UTF-8"))
        })
        .collect()
}

/// The importer's callbacks, copied by value at instantiate (FMI 2.0 §2.1.5).
pub(crate) struct Callbacks {
    functions: fmi2CallbackFunctions,
    instance_name: CString,
}

// SAFETY: FMI 2.0 allows an instance to be used from another thread than the one that created
// it, so the importer's callbacks must accept that; we never dereference `componentEnvironment`,
// only hand it back.
unsafe impl Send for Callbacks {}

impl Callbacks {
    /// `None` if `functions` or its logger is NULL: there would be no way to report anything.
    ///
    /// # Safety
    /// `functions` is NULL or points to a valid `fmi2CallbackFunctions`.
    pub(crate) unsafe fn copy(functions: *const fmi2CallbackFunctions, instance_name: &str) -> Option<Self> {
        // SAFETY: guaranteed by the caller; `as_ref` handles NULL.
        let functions = *unsafe { functions.as_ref() }?;
        functions.logger?;
        Some(Self { functions, instance_name: c_string(instance_name) })
    }

    /// Passes a pre-formatted message as the `%s` argument, so a `%` in it is never re-read.
    pub(crate) fn log(&self, status: Status, category: Category, message: &CStr) {
        let Some(logger) = self.functions.logger else {
            return;
        };
        // SAFETY: the logger is the importer's non-NULL callback with the FMI signature; every
        // string is NUL-terminated and outlives the call; the format "%s" takes one string.
        unsafe {
            logger(
                self.functions.componentEnvironment,
                self.instance_name.as_ptr(),
                to_c(status),
                category.c_name().as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
}

/// Reads `fmi2StatusKind` without trusting the importer's integer.
pub(crate) fn status_kind(kind: fmi2StatusKind) -> Option<crate::calls::StatusKind> {
    use crate::calls::StatusKind::*;
    Some(match kind {
        fmi2DoStepStatus => DoStepStatus,
        fmi2PendingStatus => PendingStatus,
        fmi2LastSuccessfulTime => LastSuccessfulTime,
        fmi2Terminated => Terminated,
        _ => return None,
    })
}
