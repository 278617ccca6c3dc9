//! The calls on every communication point's path (`fmi2SetReal`, `fmi2GetReal`, `fmi2DoStep`),
//! compiled for the FMU's own slave type instead of through the type-erased instance.
//!
//! The other exports reach the instance through `Box<dyn Component>`: one frame in the export
//! (NULL and panic guard, pointers to slices) and another behind the virtual call. For these
//! three, `export_fmu!` puts [`HotCalls::of`] the slave type into a link-time static, and the
//! export jumps straight to a function that does the same guard and checks with the instance's
//! code inlined: one frame. The checks, messages and statuses are the same code as the other
//! exports', so the behaviour is the same; only the dispatch differs.
//!
//! Each of the three first tries its fast path (`Instance::read_quietly`,
//! `Instance::write_quietly`, `Instance::step_quietly`): the same checks, reporting nothing,
//! under the panic guard. Anything unusual returns `None`, and the export then calls the full
//! path, which checks again and says what is wrong, as a tail call after the guard: so a
//! one-value get or set whose accessor inlines is leaf code, with no frame and no saved
//! registers (see `fast_access` for which variables take it). A get or set of several values
//! has its own fast path at the start of that function (`Instance::read_all_quietly`,
//! `Instance::write_all_quietly`), with each accessor called through the table.

use super::boundary::{Handle, NULL_ARRAY, panicked, slice, slice_mut, to_c};
use super::types::*;
use crate::calls::{Function, Status};
use crate::instance::{Component, Instance};
use crate::model::Model;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// `fmi2GetReal`, `fmi2SetReal` and `fmi2DoStep` for one slave type.
#[derive(Debug)]
pub struct HotCalls {
    // The C ABI, as the exports': so that an export's call of one is a jump.
    pub(crate) get_real:
        unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status,
    pub(crate) set_real:
        unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status,
    pub(crate) do_step: unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real) -> fmi2Status,
}

impl HotCalls {
    /// The calls for slave type `S`, which must be the type this binary's factory instantiates
    /// (`export_fmu!` makes both from the one type it is given).
    pub const fn of<S: Model>() -> Self {
        Self { get_real: get_real::<S>, set_real: set_real::<S>, do_step: do_step::<S> }
    }
}

unsafe extern "Rust" {
    /// Defined by `export_fmu!` next to the factory hook, from the same slave type.
    static __FMI2_SLAVE_HOT_CALLS_V1: HotCalls;
}

pub(crate) fn hot_calls() -> &'static HotCalls {
    // SAFETY: `export_fmu!` defines this static with this type; a missing one is a link error.
    unsafe { &__FMI2_SLAVE_HOT_CALLS_V1 }
}

/// The instance behind `c` as the concrete `Instance<S>`, and as the `dyn Component` that
/// reports a panic; `None` for NULL.
///
/// # Safety
/// `c` is NULL or a live pointer from this binary's `fmi2Instantiate`, whose factory creates
/// `Instance<S>` and nothing else; not used concurrently.
#[inline(always)]
unsafe fn instance<'a, S: Model>(c: fmi2Component) -> Option<(&'a mut Instance<S>, *mut dyn Component)> {
    // SAFETY: guaranteed by the caller; `as_mut` handles NULL.
    let handle = unsafe { c.cast::<Handle>().as_mut() }?;
    let erased: *mut dyn Component = &mut **handle;
    // SAFETY: the one factory of this binary made the instance as an `Instance<S>` (the caller's
    // contract), so the data pointer of the `dyn Component` points to one.
    Some((unsafe { &mut *erased.cast::<Instance<S>>() }, erased))
}

/// The fast path of a hot call: `body` on the instance, under the panic guard. `None` (NULL, or
/// `body` declined) sends the call to its full path.
///
/// The full path is called by the export after this returns, not from inside: then nothing is
/// live across a call here, and when `body` inlines to plain loads, compares and stores (a
/// one-value get or set) the fast path needs no stack frame, no saved registers and no landing
/// pad, and the full path is a tail call.
///
/// # Safety
/// As [`instance`].
#[inline(always)]
unsafe fn quickly<S: Model>(
    c: fmi2Component,
    f: Function,
    body: impl FnOnce(&mut Instance<S>) -> Option<Status>,
) -> Option<fmi2Status> {
    // SAFETY: guaranteed by the caller.
    let (instance, erased) = unsafe { instance::<S>(c) }?;
    match catch_unwind(AssertUnwindSafe(|| body(instance))) {
        Ok(status) => status.map(to_c),
        // SAFETY: as in `instance`; the instance was not moved.
        Err(payload) => Some(panicked(unsafe { &mut *erased }, f, payload)),
    }
}

/// As `boundary::with_instance`, on the instance as the concrete `Instance<S>`: the full path.
///
/// # Safety
/// As [`instance`].
#[inline(always)]
unsafe fn with_slave<S: Model>(
    c: fmi2Component,
    f: Function,
    body: impl FnOnce(&mut Instance<S>) -> Status,
) -> fmi2Status {
    // SAFETY: guaranteed by the caller.
    let Some((instance, erased)) = (unsafe { instance::<S>(c) }) else {
        return fmi2Error;
    };
    match catch_unwind(AssertUnwindSafe(|| body(instance))) {
        Ok(status) => to_c(status),
        // SAFETY: as in `instance`; the instance was not moved.
        Err(payload) => panicked(unsafe { &mut *erased }, f, payload),
    }
}

/// # Safety
/// As `fmi2GetReal`.
unsafe extern "C" fn get_real<S: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetReal;
    // One value, the common call: two NULL checks make the arrays (the length is known).
    if nvr == 1 && !vr.is_null() && !value.is_null() {
        let read = |i: &mut Instance<S>| {
            // SAFETY: `vr` and `value` are not NULL and hold one element (FMI 2.0 §2.1.7).
            let (vr, value) = unsafe { (*vr, &mut *value) };
            i.read_quietly(f, vr).map(|v| *value = v).map(|()| Status::Ok)
        };
        // SAFETY: `c` is this binary's (see `HotCalls::of`).
        if let Some(status) = unsafe { quickly::<S>(c, f, read) } {
            return status;
        }
    }
    // SAFETY: as `fmi2GetReal`.
    unsafe { get_real_general::<S>(c, vr, nvr, value) }
}

/// `fmi2GetReal` but the one-value fast path: the fast path of several values, then the full
/// path, which checks everything again and says what is wrong.
///
/// # Safety
/// As `fmi2GetReal`.
#[inline(never)]
unsafe extern "C" fn get_real_general<S: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetReal;
    // Several values: their fast path first (each accessor through the table, not the
    // one-value jump table), then the full one.
    if nvr > 1 && !vr.is_null() && !value.is_null() {
        let read = |i: &mut Instance<S>| {
            // SAFETY: `vr` and `value` are not NULL and hold `nvr` elements (FMI 2.0 §2.1.7).
            let (vrs, values) =
                unsafe { (std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts_mut(value, nvr)) };
            i.read_all_quietly(f, vrs, values).then_some(Status::Ok)
        };
        // SAFETY: `c` is this binary's (see `HotCalls::of`).
        if let Some(status) = unsafe { quickly::<S>(c, f, read) } {
            return status;
        }
    }
    // SAFETY: `c` is this binary's (see `HotCalls::of`); `vr` and `value` are NULL or hold `nvr`
    // elements (FMI 2.0 §2.1.7).
    unsafe {
        with_slave::<S>(c, f, |i| match (slice(vr, nvr), slice_mut(value, nvr)) {
            (Some(vr), Some(value)) => i.get_real(vr, value),
            _ => null_array(i, f),
        })
    }
}

/// Out of line: the message formatting would otherwise make every call's frame large.
#[cold]
#[inline(never)]
fn null_array<S: Model>(i: &mut Instance<S>, f: Function) -> Status {
    i.reject(f, NULL_ARRAY)
}

/// # Safety
/// As `fmi2SetReal`.
unsafe extern "C" fn set_real<S: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    let f = Function::SetReal;
    // As `get_real`.
    if nvr == 1 && !vr.is_null() && !value.is_null() {
        let write = |i: &mut Instance<S>| {
            // SAFETY: `vr` and `value` are not NULL and hold one element (FMI 2.0 §2.1.7).
            let (vr, value) = unsafe { (*vr, *value) };
            i.write_quietly(f, vr, value).then_some(Status::Ok)
        };
        // SAFETY: `c` is this binary's (see `HotCalls::of`).
        if let Some(status) = unsafe { quickly::<S>(c, f, write) } {
            return status;
        }
    }
    // SAFETY: as `fmi2SetReal`.
    unsafe { set_real_general::<S>(c, vr, nvr, value) }
}

/// `fmi2SetReal` but the one-value fast path, as [`get_real_general`].
///
/// # Safety
/// As `fmi2SetReal`.
#[inline(never)]
unsafe extern "C" fn set_real_general<S: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    let f = Function::SetReal;
    // As `get_real_general`.
    if nvr > 1 && !vr.is_null() && !value.is_null() {
        let write = |i: &mut Instance<S>| {
            // SAFETY: `vr` and `value` are not NULL and hold `nvr` elements (FMI 2.0 §2.1.7).
            let (vrs, values) =
                unsafe { (std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts(value, nvr)) };
            i.write_all_quietly(f, vrs, values).then_some(Status::Ok)
        };
        // SAFETY: `c` is this binary's (see `HotCalls::of`).
        if let Some(status) = unsafe { quickly::<S>(c, f, write) } {
            return status;
        }
    }
    // SAFETY: as `get_real_general`.
    unsafe {
        with_slave::<S>(c, f, |i| match (slice(vr, nvr), slice(value, nvr)) {
            (Some(vr), Some(value)) => i.set_real(vr, value),
            _ => null_array(i, f),
        })
    }
}

/// # Safety
/// As `fmi2DoStep`.
unsafe extern "C" fn do_step<S: Model>(c: fmi2Component, t: fmi2Real, h: fmi2Real) -> fmi2Status {
    let f = Function::DoStep;
    // SAFETY: `c` is this binary's (see `HotCalls::of`).
    if let Some(status) = unsafe { quickly::<S>(c, f, |i| i.step_quietly(t, h)) } {
        return status;
    }
    // SAFETY: as above.
    unsafe { do_step_full::<S>(c, t, h) }
}

/// `fmi2DoStep`'s full path, which checks everything again and says what is wrong.
///
/// # Safety
/// As `fmi2DoStep`.
#[inline(never)]
unsafe extern "C" fn do_step_full<S: Model>(c: fmi2Component, t: fmi2Real, h: fmi2Real) -> fmi2Status {
    // SAFETY: as `do_step`.
    unsafe { with_slave::<S>(c, Function::DoStep, |i| i.do_step_checked(t, h)) }
}
