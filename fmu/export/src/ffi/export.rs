//! Every FMI 2.0 common and co-simulation function, written once with its exact C signature
//! (checked against `fmi2FunctionTypes.h` by `tests/c/check_signatures.c`). Each body only
//! converts arguments and delegates to the safe core through `boundary`.
//!
//! # Safety (shared by every function)
//! The caller is an FMI 2.0 importer: `c` is NULL or a live instance from `fmi2Instantiate`,
//! not called concurrently; arrays are NULL or hold the stated number of elements; strings are
//! NULL or NUL-terminated. Everything that can be checked (NULL, lengths, enum values, value
//! references) is checked; the rest is the importer's side of the contract.
#![allow(clippy::missing_safety_doc)] // stated once above, not per function

use std::ffi::c_char;
use std::ptr;

use super::boundary::{
    Callbacks, NULL_ARRAY, catch, factory, get_values, set_values, slice, slice_mut, status_kind, string, texts,
    with_instance,
};
use super::fmu_state_calls;
use super::hot::hot_calls;
use super::types::*;
use crate::calls::{Function, Interface, Standard, Status};
use crate::instance::Component;
use crate::logging::{Category, Logger, Message};
use crate::model_exchange::Derivative;
use crate::var::CBool;

/// `fmi2GetTypesPlatform`: `"default"`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: switches the named log categories (all of them if none is named;
/// `logAll` names all); an unknown category is refused.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let f = Function::SetDebugLogging;
    // SAFETY: `categories` holds `nCategories` strings (FMI 2.0 §2.1.5); each is checked for NULL.
    unsafe {
        with_instance(c, f, |instance| {
            let names: Option<Vec<String>> =
                slice(categories, nCategories).and_then(|all| all.iter().map(|&name| string(name)).collect());
            match names {
                Some(names) => {
                    instance.set_debug_logging(loggingOn != 0, &names.iter().map(String::as_str).collect::<Vec<_>>())
                }
                None => instance.reject(f, "categories (or one of its strings) is NULL"),
            }
        })
    }
}

/// `fmi2Instantiate`: a new instance in state Instantiated, or NULL (see the crate's boundary
/// conventions for when). `fmuResourceLocation` and `visible` are ignored.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = (fmuResourceLocation, visible); // no resources, no UI
    // SAFETY: the strings are NULL or NUL-terminated and `functions` is NULL or valid (FMI 2.0 §2.1.5).
    catch(ptr::null_mut(), || unsafe {
        let name = string(instanceName);
        let Some(callbacks) = Callbacks::copy(functions, name.as_deref().unwrap_or("")) else {
            return ptr::null_mut(); // nobody to tell
        };
        let fail = |message: &str| {
            let mut message = Message::of(format_args!("fmi2Instantiate: {message}"));
            callbacks.log(Status::Error, Category::StatusError, message.as_c_str());
            ptr::null_mut()
        };
        match name.as_deref() {
            None => return fail("instanceName is NULL"),
            Some("") => return fail("instanceName is empty (FMI 2.0 requires a non-empty name)"),
            Some(_) => {}
        }
        let interface = match fmuType {
            fmi2CoSimulation => Interface::CoSimulation,
            fmi2ModelExchange => Interface::ModelExchange,
            other => return fail(&format!("fmuType {other} is neither fmi2ModelExchange nor fmi2CoSimulation")),
        };
        let Some(guid) = string(fmuGUID) else {
            return fail("fmuGUID is NULL");
        };
        let logger = Logger::new(Box::new(move |s, c, m| callbacks.log(s, c, m)), loggingOn != 0);
        match factory().instantiate(Standard::Fmi2, &guid, interface, logger) {
            Ok(instance) => Box::into_raw(Box::new(instance)).cast(),
            Err((logger, message)) => {
                logger.log(
                    Status::Error,
                    Category::StatusError,
                    &mut Message::of(format_args!("fmi2Instantiate: {message}")),
                );
                ptr::null_mut()
            }
        }
    })
}

/// `fmi2FreeInstance`: frees the instance and every FMU state it made that is still alive;
/// NULL does nothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a non-NULL `c` came from `Box::into_raw` in `fmi2Instantiate` and is freed once
    // (the importer must not use it afterwards).
    catch((), || drop(unsafe { Box::from_raw(c.cast::<super::boundary::Handle>()) }));
}

/// `fmi2SetupExperiment`: records the start and stop time (the tolerance is not used); refuses a
/// non-finite start or a stop before it.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let tolerance = (toleranceDefined != 0).then_some(tolerance);
    let stop = (stopTimeDefined != 0).then_some(stopTime);
    // SAFETY: `c` is NULL or from `fmi2Instantiate` (FMI 2.0 §2.1.5).
    unsafe { with_instance(c, Function::SetupExperiment, |i| i.setup_experiment(tolerance, startTime, stop)) }
}

/// `fmi2EnterInitializationMode`: calls [`crate::Model::enter_initialization`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { with_instance(c, Function::EnterInitializationMode, |i| i.enter_initialization_mode()) }
}

/// `fmi2ExitInitializationMode`: calls [`crate::Model::exit_initialization`] (an error leaves the
/// instance in state Error); Co-Simulation is then ready to step, Model Exchange in Event Mode.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { with_instance(c, Function::ExitInitializationMode, |i| i.exit_initialization_mode()) }
}

/// `fmi2Terminate`: state Terminated; the model is not called.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { with_instance(c, Function::Terminate, |i| i.terminate()) }
}

/// `fmi2Reset`: a fresh model from [`crate::Model::new`], state Instantiated, the experiment
/// forgotten; allowed in state Error.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { with_instance(c, Function::Reset, |i| i.reset()) }
}

/// `fmi2GetReal`, on the hot path compiled for the model type (`ffi::hot`). A non-finite value
/// (a model that overflowed) is an error outside state Error.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or hold `nvr` elements (FMI 2.0 §2.1.7); the hot call
    // checks both and `c` as every export does.
    unsafe { (hot_calls().get_real)(c, vr, nvr, value) }
}

/// What the typed gets but `fmi2GetReal` share: both arrays of `nvr` elements checked against
/// NULL, then `body` on the instance.
///
/// # Safety
/// `c` is NULL or from `fmi2Instantiate`; `vr` and `value` are NULL or hold `nvr` elements.
unsafe fn get<T>(
    c: fmi2Component,
    f: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    body: impl FnOnce(&mut dyn Component, &[u32], &mut [T]) -> Status,
) -> fmi2Status {
    // SAFETY: guaranteed by the caller.
    unsafe { with_instance(c, f, |i| get_values(i, f, vr, nvr, value, nvr, body)) }
}

/// As [`get`], for the typed sets but `fmi2SetReal`: `value` is read only.
///
/// # Safety
/// As [`get`].
unsafe fn set<T>(
    c: fmi2Component,
    f: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    body: impl FnOnce(&mut dyn Component, &[u32], &[T]) -> Status,
) -> fmi2Status {
    // SAFETY: guaranteed by the caller.
    unsafe { with_instance(c, f, |i| set_values(i, f, vr, nvr, value, nvr, body)) }
}

/// `fmi2GetInteger`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or hold `nvr` elements.
    unsafe { get(c, Function::GetInteger, vr, nvr, value, |i, vr, value| i.get_integer(vr, value)) }
}

/// `fmi2GetBoolean`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or hold `nvr` elements; `CBool` is a transparent `c_int`.
    unsafe { get(c, Function::GetBoolean, vr, nvr, value.cast::<CBool>(), |i, vr, value| i.get_boolean(vr, value)) }
}

/// `fmi2GetString`: the model has no String variables, so only `nvr == 0` succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or hold `nvr` elements.
    unsafe {
        get(c, Function::GetString, vr, nvr, value, |i, vr, out| match i.get_string(vr) {
            Ok(strings) => {
                for (slot, text) in out.iter_mut().zip(strings) {
                    *slot = text.as_ptr();
                }
                Status::Ok
            }
            Err(status) => status,
        })
    }
}

/// `fmi2SetReal`, on the hot path. Refuses, changing nothing, a non-finite value, one outside the
/// variable's `min`/`max`, and a variable that may not be set in the current state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: as `fmi2GetReal`.
    unsafe { (hot_calls().set_real)(c, vr, nvr, value) }
}

/// `fmi2SetInteger`; refuses as `fmi2SetReal` does (except for finiteness).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or hold `nvr` elements.
    unsafe { set(c, Function::SetInteger, vr, nvr, value, |i, vr, value| i.set_integer(vr, value)) }
}

/// `fmi2SetBoolean`; any non-zero value is true.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are NULL or hold `nvr` elements; `CBool` is a transparent `c_int`.
    unsafe { set(c, Function::SetBoolean, vr, nvr, value.cast::<CBool>(), |i, vr, value| i.set_boolean(vr, value)) }
}

/// `fmi2SetString`: the model has no String variables, so only `nvr == 0` succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let f = Function::SetString;
    // SAFETY: `vr` and `value` are NULL or hold `nvr` elements; each string is NULL or
    // NUL-terminated (FMI 2.0 §2.1.7), which `texts` checks.
    unsafe {
        set(c, f, vr, nvr, value, |i, vr, values| match texts(values) {
            Ok(values) => i.set_string(vr, &values),
            Err(message) => i.reject(f, &message),
        })
    }
}

/// The optional functions this layer does not implement: they check `c` and the calling
/// sequence, then log why they are unsupported and return `fmi2Error`.
///
/// # Safety
/// `c` is NULL or from `fmi2Instantiate`.
unsafe fn unsupported(c: fmi2Component, f: Function) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { with_instance(c, f, |i| i.unsupported(f)) }
}

const FMI2_STATE: fmu_state_calls::Names = fmu_state_calls::Names { argument: "FMUstate", c_type: "fmi2FMUstate" };

/// `fmi2GetFMUstate`: saves the instance ([`crate::fmu_state`]) into a new state, or into the one
/// `*FMUstate` already holds; refused in state Error, where there is nothing defined to save.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `FMUstate` is NULL or points to the importer's `fmi2FMUstate` variable (FMI 2.0 §2.1.8).
    unsafe { fmu_state_calls::get(c, FMUstate, FMI2_STATE) }
}

/// `fmi2SetFMUstate`: restores a state of this FMU; the instance is unchanged if the state is
/// refused. The stop time stays the instance's own.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`; `FMUstate` is only looked up.
    unsafe { fmu_state_calls::set(c, FMUstate, FMI2_STATE) }
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL; a NULL state does nothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `FMUstate` is NULL or points to the importer's `fmi2FMUstate` variable.
    unsafe { fmu_state_calls::free(c, FMUstate, FMI2_STATE) }
}

/// `fmi2SerializedFMUstateSize`: the size of the state's serialized form.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `size` is NULL or writable; `FMUstate` is only looked up.
    unsafe { fmu_state_calls::size(c, FMUstate, size, FMI2_STATE) }
}

/// `fmi2SerializeFMUstate`: copies the serialized state into `serializedState`; refuses a buffer
/// smaller than `fmi2SerializedFMUstateSize`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `serializedState` is NULL or holds `size` writable bytes (FMI 2.0 §2.1.8);
    // `fmi2Byte` is `char`, the same size and alignment as `u8`.
    unsafe { fmu_state_calls::serialize(c, FMUstate, serializedState.cast::<u8>(), size, FMI2_STATE) }
}

/// `fmi2DeSerializeFMUstate`: checks the bytes in full (a trial restore) before it makes a new
/// state, so a bad blob fails here rather than at `fmi2SetFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `serializedState` is NULL or holds `size` bytes; `FMUstate` is NULL or writable.
    unsafe { fmu_state_calls::deserialize(c, serializedState.cast::<u8>(), size, FMUstate, FMI2_STATE) }
}

/// `fmi2GetDirectionalDerivative`, from [`crate::Model::partial_derivative`]; refused unless
/// [`crate::Model::PROVIDES_DIRECTIONAL_DERIVATIVE`]. In Co-Simulation the knowns must be inputs and
/// the unknowns outputs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetDirectionalDerivative;
    // SAFETY: the arrays are NULL or hold nUnknown resp. nKnown elements (FMI 2.0 §2.1.9).
    unsafe {
        with_instance(c, f, |i| {
            match (
                slice(vUnknown_ref, nUnknown),
                slice(vKnown_ref, nKnown),
                slice(dvKnown, nKnown),
                slice_mut(dvUnknown, nUnknown),
            ) {
                (Some(unknowns), Some(knowns), Some(dv_known), Some(dv_unknown)) => {
                    i.get_derivative(Derivative::Directional, unknowns, knowns, dv_known, dv_unknown)
                }
                _ => i.reject(f, NULL_ARRAY),
            }
        })
    }
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs=false`): `fmi2Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { unsupported(c, Function::SetRealInputDerivatives) }
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder=0`): `fmi2Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { unsupported(c, Function::GetRealOutputDerivatives) }
}

/// `fmi2DoStep`, on the hot path: calls [`crate::Model::do_step`]. Refuses a step that is not finite
/// and > 0, does not start where the last one ended, or passes the stop time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // A promise the master makes about fmi2SetFMUstate; states here stay valid either way.
    let _ = noSetFMUStatePriorToCurrentPoint;
    // SAFETY: `c` is NULL or from `fmi2Instantiate`; the hot call checks it as every export does.
    unsafe { (hot_calls().do_step)(c, currentCommunicationPoint, communicationStepSize) }
}

/// `fmi2CancelStep`: not supported (steps are synchronous): `fmi2Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or from `fmi2Instantiate`.
    unsafe { unsupported(c, Function::CancelStep) }
}

/// Shared shape of the `fmi2Get*Status` functions: check `c`, `s` and `value`, then write.
///
/// # Safety
/// `c` is NULL or from `fmi2Instantiate`; `value` is NULL or writable.
unsafe fn get_status<T>(
    c: fmi2Component,
    f: Function,
    s: fmi2StatusKind,
    value: *mut T,
    query: impl FnOnce(&mut dyn Component, crate::calls::StatusKind) -> Result<T, Status>,
) -> fmi2Status {
    // SAFETY: `c` forwarded from the caller; `value` is checked for NULL before the write.
    unsafe {
        with_instance(c, f, |i| match (status_kind(s), value.as_mut()) {
            (Some(kind), Some(out)) => query(&mut *i, kind).map_or_else(
                |status| status,
                |v| {
                    *out = v;
                    Status::Ok
                },
            ),
            (None, _) => i.reject(f, &format!("{s} is not an fmi2StatusKind")),
            (_, None) => i.reject(f, "value is NULL"),
        })
    }
}

/// `fmi2GetStatus`: `fmi2Discard` (no asynchronous step to report on).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    let f = Function::GetStatus;
    // SAFETY: forwarded from the caller (FMI 2.0 §4.2.3).
    unsafe { get_status(c, f, s, value, |i, kind| Err(i.no_status(f, kind))) }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` only (the end of the last step); other kinds
/// `fmi2Discard`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { get_status(c, Function::GetRealStatus, s, value, |i, kind| i.real_status(kind)) }
}

/// `fmi2GetIntegerStatus`: `fmi2Discard` (nothing to report).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let f = Function::GetIntegerStatus;
    // SAFETY: forwarded from the caller.
    unsafe { get_status(c, f, s, value, |i, kind| Err(i.no_status(f, kind))) }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` only, always false; other kinds `fmi2Discard`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        get_status(c, Function::GetBooleanStatus, s, value, |i, kind| i.boolean_status(kind).map(fmi2Boolean::from))
    }
}

/// `fmi2GetStringStatus`: `fmi2Discard` (nothing to report).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    let f = Function::GetStringStatus;
    // SAFETY: forwarded from the caller.
    unsafe { get_status(c, f, s, value, |i, kind| Err(i.no_status(f, kind))) }
}
