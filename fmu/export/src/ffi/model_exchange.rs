//! The FMI 2.0 Model Exchange functions, with their exact C signatures (checked against
//! `fmi2FunctionTypes.h` by `tests/c/check_signatures.c`). As in `export`, each body only
//! converts arguments and delegates to the safe core; the safety contract is the one stated
//! there.
#![allow(clippy::missing_safety_doc)] // stated once in `export`

use super::boundary::{NULL_ARRAY, slice, slice_mut, with_instance};
use super::types::*;
use crate::calls::{Function, Status};
use crate::instance::Component;

/// `fmi2EnterEventMode`: enters Event Mode (Model Exchange only).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { with_instance(c, Function::EnterEventMode, |i| i.enter_event_mode()) }
}

/// `fmi2NewDiscreteStates`: calls [`crate::Model::update_discrete_states`] and then
/// [`crate::Model::settle_modes`]. One pass always suffices (`newDiscreteStatesNeeded` is false);
/// `terminateSimulation` is [`crate::Model::terminated`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, fmi2eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    let f = Function::NewDiscreteStates;
    // SAFETY: `fmi2eventInfo` is NULL or points to a writable `fmi2EventInfo`.
    unsafe {
        with_instance(c, f, |i| match fmi2eventInfo.as_mut() {
            None => i.reject(f, "fmi2eventInfo is NULL"),
            Some(info) => match i.new_discrete_states() {
                Ok(update) => {
                    *info = fmi2EventInfo {
                        newDiscreteStatesNeeded: fmi2False,
                        terminateSimulation: fmi2Boolean::from(update.terminate),
                        nominalsOfContinuousStatesChanged: fmi2False,
                        valuesOfContinuousStatesChanged: fmi2Boolean::from(update.states_changed),
                        nextEventTimeDefined: fmi2Boolean::from(update.next_event.is_some()),
                        nextEventTime: update.next_event.unwrap_or(0.0),
                    };
                    Status::Ok
                }
                Err(status) => status,
            },
        })
    }
}

/// `fmi2EnterContinuousTimeMode`: enters Continuous-Time Mode.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { with_instance(c, Function::EnterContinuousTimeMode, |i| i.enter_continuous_time_mode()) }
}

/// `fmi2CompletedIntegratorStep`: the model has no step events, so `enterEventMode` is always
/// false; `terminateSimulation` is [`crate::Model::terminated`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint; // states stay valid either way
    // SAFETY: the two flags are NULL or writable.
    unsafe {
        with_instance(c, Function::CompletedIntegratorStep, |i| {
            completed_integrator_step(i, (enterEventMode.as_mut(), terminateSimulation.as_mut()))
        })
    }
}

/// What `fmi2CompletedIntegratorStep` and `fmi3CompletedIntegratorStep` do once their two flags
/// are references (`None` for NULL): `enterEventMode` false and `terminateSimulation`
/// [`crate::Model::terminated`], in the standard's Boolean `B`.
pub(crate) fn completed_integrator_step<B: From<bool>>(
    i: &mut dyn Component,
    flags: (Option<&mut B>, Option<&mut B>),
) -> Status {
    match flags {
        (Some(enter), Some(terminate)) => {
            let status = i.completed_integrator_step();
            if status == Status::Ok {
                (*enter, *terminate) = (B::from(false), B::from(i.model_terminated()));
            }
            status
        }
        _ => i.reject(Function::CompletedIntegratorStep, "enterEventMode or terminateSimulation is NULL"),
    }
}

/// `fmi2SetTime`: calls [`crate::Model::set_time`]; refuses a non-finite time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { with_instance(c, Function::SetTime, |i| i.set_time(time)) }
}

/// `fmi2SetContinuousStates`: calls [`crate::Model::set_continuous_states`]; refuses a length
/// other than the number of states or a non-finite value, changing nothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    let f = Function::SetContinuousStates;
    // SAFETY: `x` is NULL or holds `nx` elements.
    unsafe {
        with_instance(c, f, |i| match slice(x, nx) {
            Some(x) => i.set_continuous_states(x),
            None => i.reject(f, NULL_ARRAY),
        })
    }
}

/// Shared shape of the functions that fill an array of `n` Reals.
///
/// # Safety
/// `c` is NULL or from `fmi2Instantiate`; `out` is NULL or holds `n` writable elements.
pub(crate) unsafe fn fill(
    c: fmi2Component,
    f: Function,
    out: *mut fmi2Real,
    n: usize,
    body: impl FnOnce(&mut dyn Component, &mut [f64]) -> Status,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        with_instance(c, f, |i| match slice_mut(out, n) {
            Some(out) => body(&mut *i, out),
            None => i.reject(f, NULL_ARRAY),
        })
    }
}

/// `fmi2GetDerivatives`: [`crate::Model::derivatives`]; `nx` must be the number of states.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: forwarded (FMI 2.0 §3.2.2).
    unsafe { fill(c, Function::GetDerivatives, derivatives, nx, |i, dx| i.get_derivatives(dx)) }
}

/// `fmi2GetEventIndicators`: the values of the variables named in
/// [`crate::Model::EVENT_INDICATORS`]; `ni` must be their number.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: forwarded.
    unsafe { fill(c, Function::GetEventIndicators, eventIndicators, ni, |i, z| i.get_event_indicators(z)) }
}

/// `fmi2GetContinuousStates`: [`crate::Model::continuous_states`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: forwarded.
    unsafe { fill(c, Function::GetContinuousStates, x, nx, |i, x| i.get_continuous_states(x)) }
}

/// `fmi2GetNominalsOfContinuousStates`: [`crate::Model::nominals`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: forwarded.
    unsafe {
        fill(c, Function::GetNominalsOfContinuousStates, x_nominal, nx, |i, x| i.get_nominals_of_continuous_states(x))
    }
}
