//! Every FMI 3.0 function, with its exact C signature (checked against `fmi3FunctionTypes.h` by
//! `tests/c/check_signatures.c`). FMI 3.0 requires an FMU to export all of them; what this
//! layer offers through FMI 3.0 is Co-Simulation (with event mode if the importer asks), Model
//! Exchange (where the model offers it, as in FMI 2.0) and Scheduled Execution (where the model
//! has a clock), with FMU state and (where the model has them) directional and adjoint
//! derivatives. Every other function returns `fmi3Error` with a message naming what is not
//! offered. Each body converts arguments and delegates
//! to the same safe core as the FMI 2.0 functions (`crate::instance`), through `boundary`.
//!
//! # Safety (shared by every function)
//! The caller is an FMI 3.0 importer: `instance` is NULL or a live instance from
//! `fmi3InstantiateCoSimulation`, not called concurrently; arrays are NULL or hold the stated
//! number of elements; strings are NULL or NUL-terminated. What can be checked (NULL, lengths,
//! value references) is checked; the rest is the importer's side of the contract.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)] // stated once above; FMI's signatures

use std::ffi::{CStr, CString, c_char};
use std::ptr;

use super::types::*;
use crate::calls::{Function, Interface, Standard, Status};
use crate::ffi::boundary::{
    NULL_ARRAY, catch, factory, get_values, set_values, slice, slice_mut, string, texts, with_instance,
};
use crate::ffi::fmu_state_calls;
use crate::ffi::model_exchange::{completed_integrator_step, fill};
use crate::instance::{Component, Typed, TypedMut};
use crate::logging::{Category, Logger, Message};
use crate::model_exchange::Derivative;
use crate::var::CBool;

/// `fmi3GetVersion`: `"3.0"`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging`: as `fmi2SetDebugLogging`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    let f = Function::SetDebugLogging;
    // SAFETY: `categories` holds `nCategories` strings (FMI 3.0 §2.2.4); each is checked for NULL.
    unsafe {
        with_instance(instance, f, |i| {
            let names: Option<Vec<String>> =
                slice(categories, nCategories).and_then(|all| all.iter().map(|&name| string(name)).collect());
            match names {
                Some(names) => i.set_debug_logging(loggingOn, &names.iter().map(String::as_str).collect::<Vec<_>>()),
                None => i.reject(f, "categories (or one of its strings) is NULL"),
            }
        })
    }
}

/// The importer's logger, copied at instantiation: FMI 3.0 passes no instance name to it.
struct LogMessage {
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
}

// SAFETY: FMI 3.0 lets an instance be called from another thread than the one that created it,
// so the importer's callback must accept that; `environment` is only handed back, never read.
unsafe impl Send for LogMessage {}

impl LogMessage {
    fn log(&self, status: Status, category: &CStr, message: &CStr) {
        if let Some(callback) = self.callback {
            // SAFETY: the importer's non-NULL callback with the FMI 3.0 signature; the strings
            // are NUL-terminated and outlive the call.
            unsafe { callback(self.environment, status as fmi3Status, category.as_ptr(), message.as_ptr()) }
        }
    }
}

/// Checks what the three `fmi3Instantiate*` functions share and creates the instance.
///
/// # Safety
/// The strings are NULL or NUL-terminated.
unsafe fn instantiate(
    function: &str,
    interface: Interface,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    loggingOn: bool,
    log: LogMessage,
    refuse: Option<String>,
) -> fmi3Instance {
    let fail = |log: &LogMessage, message: &str| {
        let message = CString::new(format!("{function}: {message}").replace('\0', "\\0")).unwrap_or_default();
        log.log(Status::Error, Category::StatusError.c_name(), &message);
        ptr::null_mut()
    };
    if let Some(reason) = refuse {
        return fail(&log, &reason);
    }
    // SAFETY: NULL or NUL-terminated, guaranteed by the caller.
    match unsafe { string(instanceName) }.as_deref() {
        None => return fail(&log, "instanceName is NULL"),
        Some("") => return fail(&log, "instanceName is empty (FMI 3.0 requires a non-empty name)"),
        Some(name) if name.trim().is_empty() => {
            return fail(&log, "instanceName has no character but blanks (FMI 3.0 requires one that is not)");
        }
        Some(_) => {}
    }
    // SAFETY: as above.
    let Some(token) = (unsafe { string(instantiationToken) }) else {
        return fail(&log, "instantiationToken is NULL");
    };
    let logger = Logger::new(Box::new(move |s, c, m| log.log(s, c.c_name(), m)), loggingOn);
    match factory().instantiate(Standard::Fmi3, &token, interface, logger) {
        Ok(instance) => Box::into_raw(Box::new(instance)).cast(),
        Err((logger, message)) => {
            logger.log(Status::Error, Category::StatusError, &mut Message::of(format_args!("{function}: {message}")));
            ptr::null_mut()
        }
    }
}

/// `fmi3InstantiateModelExchange`: a Model Exchange instance, or NULL with a logged message (no
/// [`crate::Model::MODEL_EXCHANGE`], a wrong token, a NULL or blank name). `resourcePath` and
/// `visible` are ignored.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = (resourcePath, visible);
    let log = LogMessage { callback: logMessage, environment: instanceEnvironment };
    // SAFETY: the strings are NULL or NUL-terminated (FMI 3.0 §2.3.1).
    catch(ptr::null_mut(), || unsafe {
        instantiate(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            instanceName,
            instantiationToken,
            loggingOn,
            log,
            None,
        )
    })
}

/// `fmi3InstantiateCoSimulation`: a Co-Simulation instance, with Event Mode if `eventModeUsed`,
/// or NULL with a logged message. Refuses required intermediate variables (there are none);
/// `earlyReturnAllowed` and `intermediateUpdate` change nothing, as a step never returns early.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // No resources, no UI. The FMU never returns early (mightReturnEarlyFromDoStep=false) and
    // has no intermediate variables, so `earlyReturnAllowed` and the intermediate-update
    // callback change nothing.
    let _ = (resourcePath, visible, earlyReturnAllowed, requiredIntermediateVariables, intermediateUpdate);
    let log = LogMessage { callback: logMessage, environment: instanceEnvironment };
    let interface = if eventModeUsed { Interface::CoSimulationWithEventMode } else { Interface::CoSimulation };
    let refuse = if nRequiredIntermediateVariables > 0 {
        Some(format!(
            "{nRequiredIntermediateVariables} required intermediate variables: this FMU has none \
             (providesIntermediateUpdate=false)"
        ))
    } else {
        None
    };
    // SAFETY: the strings are NULL or NUL-terminated (FMI 3.0 §2.3.1).
    catch(ptr::null_mut(), || unsafe {
        instantiate("fmi3InstantiateCoSimulation", interface, instanceName, instantiationToken, loggingOn, log, refuse)
    })
}

/// `fmi3InstantiateScheduledExecution`: for a model with a [`crate::Model::SAMPLE_CLOCK`], and
/// only with the token of its [`crate::Fmi3Variant::Scheduled`] description; NULL otherwise. The
/// clock-update and preemption callbacks are not used.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    // The partition has no output clocks and needs no preemption lock: one sample is atomic.
    let _ = (resourcePath, visible, clockUpdate, lockPreemption, unlockPreemption);
    let log = LogMessage { callback: logMessage, environment: instanceEnvironment };
    // SAFETY: the strings are NULL or NUL-terminated (FMI 3.0 §2.3.1).
    catch(ptr::null_mut(), || unsafe {
        instantiate(
            "fmi3InstantiateScheduledExecution",
            Interface::ScheduledExecution,
            instanceName,
            instantiationToken,
            loggingOn,
            log,
            None,
        )
    })
}

/// `fmi3FreeInstance`: as `fmi2FreeInstance`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    if instance.is_null() {
        return;
    }
    // SAFETY: a non-NULL `instance` came from `Box::into_raw` in `instantiate` and is freed once.
    catch((), || drop(unsafe { Box::from_raw(instance.cast::<crate::ffi::boundary::Handle>()) }));
}

/// `fmi3EnterInitializationMode`: `fmi2SetupExperiment` and `fmi2EnterInitializationMode` in
/// one, with their checks.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    // FMI 3.0 passes the experiment here; the core takes it as FMI 2.0's fmi2SetupExperiment
    // and fmi2EnterInitializationMode, both named fmi3EnterInitializationMode in messages.
    // SAFETY: `instance` is NULL or from `fmi3InstantiateCoSimulation`.
    unsafe {
        with_instance(instance, Function::EnterInitializationMode, |i| {
            let tolerance = toleranceDefined.then_some(tolerance);
            match i.setup_experiment(tolerance, startTime, stopTimeDefined.then_some(stopTime)) {
                Status::Ok => i.enter_initialization_mode(),
                failed => failed,
            }
        })
    }
}

/// A function taking only the instance, delegated to the core.
///
/// # Safety
/// `instance` is NULL or from `fmi3InstantiateCoSimulation`.
unsafe fn simple(instance: fmi3Instance, f: Function, body: fn(&mut dyn Component) -> Status) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe { with_instance(instance, f, body) }
}

/// `fmi3ExitInitializationMode`: calls [`crate::Model::exit_initialization`]; then Step Mode
/// (Co-Simulation), Event Mode (Model Exchange, or Co-Simulation with event mode) or Clock
/// Activation Mode (Scheduled Execution).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { simple(instance, Function::ExitInitializationMode, |i| i.exit_initialization_mode()) }
}

/// `fmi3Terminate`: state Terminated; the model is not called.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { simple(instance, Function::Terminate, |i| i.terminate()) }
}

/// `fmi3Reset`: as `fmi2Reset`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { simple(instance, Function::Reset, |i| i.reset()) }
}

/// A function this FMU does not offer through FMI 3.0: `fmi3Error` with the reason.
///
/// # Safety
/// `instance` is NULL or from `fmi3InstantiateCoSimulation`.
unsafe fn not_offered(instance: fmi3Instance, name: &'static str, reason: &'static str) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe { with_instance(instance, Function::SetDebugLogging, |i| i.reject_named(name, reason)) }
}

/// `fmi3EnterStepMode`: Co-Simulation with event mode, from Event Mode.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { simple(instance, Function::EnterStepMode, |i| i.enter_step_mode()) }
}

/// `fmi3EnterConfigurationMode`: from Instantiated, for a model with structural parameters
/// (`fmi3Error` for one without).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { simple(instance, Function::EnterConfigurationMode, |i| i.enter_configuration_mode()) }
}

/// `fmi3ExitConfigurationMode`: back to Instantiated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { simple(instance, Function::ExitConfigurationMode, |i| i.exit_configuration_mode()) }
}

/// `fmi3EvaluateDiscreteStates`: not supported (`providesEvaluateDiscreteStates=false`): `fmi3Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe {
        not_offered(instance, "fmi3EvaluateDiscreteStates", "not supported (providesEvaluateDiscreteStates=false)")
    }
}

// --- variables -------------------------------------------------------------------------------

/// `nValues` must be `nValueReferences`: every variable of the type is a scalar.
fn scalar_count(n_vr: usize, n_values: usize) -> Result<(), String> {
    if n_values == n_vr {
        Ok(())
    } else {
        Err(format!(
            "nValues = {n_values}, but nValueReferences = {n_vr} and this FMU has no array variables of the type"
        ))
    }
}

/// Whether a typed get or set `f` counts an array's elements (the core checks `nValues`):
/// the numeric types of a model with arrays. Booleans, Strings and Binaries are scalars here.
fn counts_elements(i: &dyn Component, f: Function) -> bool {
    !matches!(f, Function::GetBoolean | Function::SetBoolean | Function::GetString | Function::SetString)
        && i.has_arrays()
}

/// A typed get's or set's `nValues` checked: as [`scalar_count`], unless `f` counts elements.
fn counts(i: &dyn Component, f: Function, n_vrs: usize, n_values: usize) -> Result<(), String> {
    scalar_count(n_vrs, n_values).or_else(|e| counts_elements(i, f).then_some(()).ok_or(e))
}

/// FMI 3.0 value references as the core's indices into the model's table
/// ([`Standard::index`]: a value reference is a 1-based position, `time` and the clock after
/// the model's variables). Up to [`CHUNK`] of them on the stack, more on the heap.
enum Indices {
    Stack([u32; CHUNK], usize),
    Heap(Vec<u32>),
}

impl Indices {
    /// `vrs` of `i`'s model as indices.
    fn of(i: &dyn Component, vrs: &[u32]) -> Self {
        let declared = i.time_declared();
        let index = |&vr: &u32| Standard::Fmi3.index(vr, declared);
        if vrs.len() <= CHUNK {
            let mut buffer = [0; CHUNK];
            for (slot, vr) in buffer.iter_mut().zip(vrs) {
                *slot = index(vr);
            }
            Self::Stack(buffer, vrs.len())
        } else {
            Self::Heap(vrs.iter().map(index).collect())
        }
    }
}

impl std::ops::Deref for Indices {
    type Target = [u32];

    fn deref(&self) -> &[u32] {
        match self {
            Self::Stack(buffer, n) => &buffer[..*n],
            Self::Heap(all) => all,
        }
    }
}

/// The shape every typed get shares: `nValues` checked against `nValueReferences`, both arrays
/// against NULL, then `body` on the instance with the value references as indices.
///
/// # Safety
/// `instance` is NULL or a live instance; `vrs` holds `n_vrs` elements and `values` `n_values`
/// writable ones, each NULL only if its length is 0.
unsafe fn get_scalars<T>(
    instance: fmi3Instance,
    f: Function,
    vrs: *const fmi3ValueReference,
    n_vrs: usize,
    values: *mut T,
    n_values: usize,
    body: impl FnOnce(&mut dyn Component, &[u32], &mut [T]) -> Status,
) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe {
        with_instance(instance, f, |i| match counts(i, f, n_vrs, n_values) {
            Ok(()) => get_values(i, f, vrs, n_vrs, values, n_values, |i, vrs, values| {
                let indices = Indices::of(i, vrs);
                body(i, &indices, values)
            }),
            Err(message) => i.reject(f, &message),
        })
    }
}

/// As [`get_scalars`], for the typed sets: `values` is read only.
///
/// # Safety
/// As [`get_scalars`]; `values` holds `n_values` readable elements.
unsafe fn set_scalars<T>(
    instance: fmi3Instance,
    f: Function,
    vrs: *const fmi3ValueReference,
    n_vrs: usize,
    values: *const T,
    n_values: usize,
    body: impl FnOnce(&mut dyn Component, &[u32], &[T]) -> Status,
) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe {
        with_instance(instance, f, |i| match counts(i, f, n_vrs, n_values) {
            Ok(()) => set_values(i, f, vrs, n_vrs, values, n_values, |i, vrs, values| {
                let indices = Indices::of(i, vrs);
                body(i, &indices, values)
            }),
            Err(message) => i.reject(f, &message),
        })
    }
}

/// The numeric types only FMI 3.0 has, with their functions and the core's typed values.
trait Fmi3Only: Sized {
    /// `fmi3Get<Type>`.
    const GET: Function;
    /// `fmi3Set<Type>`.
    const SET: Function;
    /// The values of a get, as the core's typed get takes them.
    fn to_get(values: &mut [Self]) -> TypedMut<'_>;
    /// The values of a set, as the core's typed set takes them.
    fn to_set(values: &[Self]) -> Typed<'_>;
}

macro_rules! impl_fmi3_only {
    ($(($variant:ident, $t:ty, $ctor:ident, $setter:ident, $tag:literal, $name:literal, $get:ident, $set:ident)),* $(,)?) => {
        $(
            impl Fmi3Only for $t {
                const GET: Function = Function::$get;
                const SET: Function = Function::$set;
                fn to_get(values: &mut [Self]) -> TypedMut<'_> {
                    TypedMut::$variant(values)
                }
                fn to_set(values: &[Self]) -> Typed<'_> {
                    Typed::$variant(values)
                }
            }
        )*
    };
}
crate::numeric_types::with_fmi3_numeric_types!(impl_fmi3_only);

/// `fmi3Get<Type>` of a type only FMI 3.0 has: [`get_scalars`], then the core's typed get.
///
/// # Safety
/// As [`get_scalars`].
unsafe fn get_typed<T: Fmi3Only>(
    instance: fmi3Instance,
    vrs: *const fmi3ValueReference,
    n_vrs: usize,
    values: *mut T,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe { get_scalars(instance, T::GET, vrs, n_vrs, values, n_values, |i, vrs, v| i.get_typed(vrs, T::to_get(v))) }
}

/// `fmi3Set<Type>` of a type only FMI 3.0 has: [`set_scalars`], then the core's typed set.
///
/// # Safety
/// As [`set_scalars`].
unsafe fn set_typed<T: Fmi3Only>(
    instance: fmi3Instance,
    vrs: *const fmi3ValueReference,
    n_vrs: usize,
    values: *const T,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe { set_scalars(instance, T::SET, vrs, n_vrs, values, n_values, |i, vrs, v| i.set_typed(vrs, T::to_set(v))) }
}

/// `fmi3GetFloat64`: the model's variables, and `time`, the independent variable, whose value
/// reference follows theirs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_scalars(instance, Function::GetReal, valueReferences, nValueReferences, values, nValues, get_float64) }
}

/// Reads through the core; `time` (index = the number of model variables) is read beside it,
/// where FMI 3.0 allows getting variables.
fn get_float64(i: &mut dyn Component, vrs: &[u32], values: &mut [f64]) -> Status {
    let time = i.variable_count() as u32;
    // A model that declares its time reads it as any other variable.
    if i.time_declared() || !vrs.contains(&time) {
        return i.get_real(vrs, values);
    }
    for (value, &vr) in values.iter_mut().zip(vrs) {
        // For `time`, an empty get runs the calling-sequence check that a get of it must pass.
        let status = if vr == time {
            i.get_real(&[], &mut [])
        } else {
            i.get_real(std::slice::from_ref(&vr), std::slice::from_mut(value))
        };
        if status != Status::Ok {
            return status;
        }
        if vr == time {
            *value = i.current_time();
        }
    }
    Status::Ok
}

/// `fmi3SetFloat64`: as `fmi2SetReal`; setting `time` is refused.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_scalars(instance, Function::SetReal, valueReferences, nValueReferences, values, nValues, set_float64) }
}

/// Writes through the core; `time` is refused by name (the core knows no variable there).
fn set_float64(i: &mut dyn Component, vrs: &[u32], values: &[f64]) -> Status {
    let time = i.variable_count() as u32;
    if !i.time_declared() && vrs.contains(&time) {
        let message = format!(
            "time (vr {}) is the independent variable and cannot be set: Model Exchange sets it with fmi3SetTime, \
             Co-Simulation advances it with fmi3DoStep",
            Standard::Fmi3.value_reference(time, false)
        );
        return i.reject(Function::SetReal, &message);
    }
    i.set_real(vrs, values)
}

/// `fmi3GetInt32`: the [`crate::VarType::Integer`] variables.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe {
        get_scalars(instance, Function::GetInteger, valueReferences, nValueReferences, values, nValues, |i, vrs, v| {
            i.get_integer(vrs, v)
        })
    }
}

/// `fmi3SetInt32`: as `fmi2SetInteger`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe {
        set_scalars(instance, Function::SetInteger, valueReferences, nValueReferences, values, nValues, |i, vrs, v| {
            i.set_integer(vrs, v)
        })
    }
}

/// Booleans pass through the core's `fmi2Boolean` form in chunks on the stack (no allocation).
const CHUNK: usize = 32;

/// `fmi3GetBoolean`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section; only `true` or `false` is written to `values`.
    unsafe {
        get_scalars(
            instance,
            Function::GetBoolean,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            |i, vrs, values| {
                if vrs.is_empty() {
                    return i.get_boolean(&[], &mut []);
                }
                for (vrs, values) in vrs.chunks(CHUNK).zip(values.chunks_mut(CHUNK)) {
                    let mut buffer = [CBool(0); CHUNK];
                    let status = i.get_boolean(vrs, &mut buffer[..vrs.len()]);
                    if status != Status::Ok {
                        return status;
                    }
                    for (value, b) in values.iter_mut().zip(&buffer) {
                        *value = b.0 != 0;
                    }
                }
                Status::Ok
            },
        )
    }
}

/// `fmi3SetBoolean`: each value is read as a byte, any non-zero one true; all or nothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // `values` is read as bytes (`bool` is one byte), so a byte other than 0 or 1 from C is read
    // as true instead of becoming an invalid `bool`.
    let bytes = values.cast::<u8>();
    // SAFETY: see the module's safety section.
    unsafe {
        set_scalars(
            instance,
            Function::SetBoolean,
            valueReferences,
            nValueReferences,
            bytes,
            nValues,
            |i, vrs, values| {
                if vrs.len() > CHUNK {
                    // All or nothing: the core checks every value before it writes one, so a batch
                    // longer than a chunk goes through it at once.
                    let all: Vec<CBool> = values.iter().map(|&b| CBool((b != 0).into())).collect();
                    return i.set_boolean(vrs, &all);
                }
                let mut buffer = [CBool(0); CHUNK];
                for (b, &value) in buffer.iter_mut().zip(values) {
                    *b = CBool((value != 0).into());
                }
                i.set_boolean(vrs, &buffer[..vrs.len()])
            },
        )
    }
}

/// `fmi3GetString`: the model's String variables; the pointers stay valid until the next
/// `fmi3GetString`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    let f = Function::GetString;
    // SAFETY: `valueReferences` holds `nValueReferences` elements and `values` `nValues`.
    unsafe {
        get_scalars(instance, f, valueReferences, nValueReferences, values, nValues, |i, vrs, out| {
            match i.get_string(vrs) {
                Ok(strings) => {
                    for (slot, text) in out.iter_mut().zip(strings) {
                        *slot = text.as_ptr();
                    }
                    Status::Ok
                }
                Err(status) => status,
            }
        })
    }
}

/// `fmi3SetString`: sets the model's String variables, all or nothing; each value must be a
/// non-NULL UTF-8 string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    let f = Function::SetString;
    // SAFETY: `valueReferences` holds `nValueReferences` elements and `values` `nValues`, each
    // NULL or NUL-terminated, which `texts` checks.
    unsafe {
        set_scalars(instance, f, valueReferences, nValueReferences, values, nValues, |i, vrs, values| {
            match texts(values) {
                Ok(values) => i.set_string(vrs, &values),
                Err(message) => i.reject(f, &message),
            }
        })
    }
}

/// The clock functions this FMU does not offer (`fmi3GetClock`, `fmi3SetClock`, the fractional
/// and the settable intervals and shifts): allowed where `like` is (the entry guard's checks),
/// and then only an empty call succeeds.
///
/// # Safety
/// `instance` is NULL or a live instance; `valueReferences` is NULL or holds
/// `nValueReferences` elements.
unsafe fn clocks_refused(
    instance: fmi3Instance,
    name: &'static str,
    like: Function,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe {
        with_instance(instance, like, |i| {
            if let Err(status) = i.admit_as(like, name) {
                return status;
            }
            match slice(valueReferences, nValueReferences) {
                Some([]) => Status::Ok,
                Some([vr, ..]) => i.reject_named(
                    name,
                    &format!(
                        "value reference {vr}: this FMU's clocks are only read with fmi3GetIntervalDecimal and \
                         fmi3GetShiftDecimal (intervalVariability fixed: the interval is its parameter's; \
                         supportsFraction=false); the sample clock is activated by fmi3ActivateModelPartition in \
                         Scheduled Execution, and its ticks are time events in Model Exchange and Co-Simulation"
                    ),
                ),
                None => i.reject_named(name, NULL_ARRAY),
            }
        })
    }
}

// Written out, not generated by a macro: cbindgen reads the source as written.

/// `fmi3GetFloat32`: the model's `Float32` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetFloat32`: sets the model's `Float32` variables, all or nothing, by the rules of
/// `fmi3SetInt32`; a NaN or an infinity is refused.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetInt8`: the model's `Int8` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetInt8`: sets the model's `Int8` variables, all or nothing, by the rules of
/// `fmi3SetInt32`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetUInt8`: the model's `UInt8` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetUInt8`: sets the model's `UInt8` variables, all or nothing, by the rules of
/// `fmi3SetInt32`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetInt16`: the model's `Int16` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetInt16`: sets the model's `Int16` variables, all or nothing, by the rules of
/// `fmi3SetInt32`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetUInt16`: the model's `UInt16` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetUInt16`: sets the model's `UInt16` variables, all or nothing, by the rules of
/// `fmi3SetInt32`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetUInt32`: the model's `UInt32` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetUInt32`: sets the model's `UInt32` variables, all or nothing, by the rules of
/// `fmi3SetInt32`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetInt64`: the model's `Int64` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetInt64`: sets the model's `Int64` variables, all or nothing, by the rules of
/// `fmi3SetInt32`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetUInt64`: the model's `UInt64` variables (FMI 3.0 only), as `fmi3GetInt32` its Int32s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { get_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3SetUInt64`: sets the model's `UInt64` variables, all or nothing, by the rules of
/// `fmi3SetInt32`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { set_typed(instance, valueReferences, nValueReferences, values, nValues) }
}

/// `fmi3GetBinary`: the model's Binary variables, each as a pointer and a size; the bytes are
/// copies that stay valid until the next `fmi3GetBinary`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let f = Function::GetBinary;
    // SAFETY: `valueReferences` holds `nValueReferences` elements, `valueSizes` and `values`
    // `nValues` writable ones.
    unsafe {
        with_instance(instance, f, |i| {
            if let Err(message) = scalar_count(nValueReferences, nValues) {
                return i.reject(f, &message);
            }
            match (slice(valueReferences, nValueReferences), slice_mut(valueSizes, nValues), slice_mut(values, nValues))
            {
                (Some(vrs), Some(sizes), Some(out)) => {
                    let indices = Indices::of(i, vrs);
                    match i.get_binary(&indices) {
                        Ok(copies) => {
                            for ((size, slot), bytes) in sizes.iter_mut().zip(out.iter_mut()).zip(copies) {
                                (*size, *slot) = (bytes.len(), bytes.as_ptr());
                            }
                            Status::Ok
                        }
                        Err(status) => status,
                    }
                }
                _ => i.reject(f, NULL_ARRAY),
            }
        })
    }
}

/// `fmi3SetBinary`: sets the model's Binary variables, all or nothing; a value may be NULL only
/// with size 0.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let f = Function::SetBinary;
    // SAFETY: `valueReferences` holds `nValueReferences` elements, `valueSizes` and `values`
    // `nValues`, and each value `valueSizes[k]` readable bytes (NULL only if 0, checked).
    unsafe {
        with_instance(instance, f, |i| {
            if let Err(message) = scalar_count(nValueReferences, nValues) {
                return i.reject(f, &message);
            }
            match (slice(valueReferences, nValueReferences), slice(valueSizes, nValues), slice(values, nValues)) {
                (Some(vrs), Some(sizes), Some(pointers)) => {
                    let mut bytes = Vec::with_capacity(pointers.len());
                    for (k, (&size, &p)) in sizes.iter().zip(pointers).enumerate() {
                        match slice(p, size) {
                            Some(data) => bytes.push(data),
                            None => return i.reject(f, &format!("value[{k}] is NULL with size {size}")),
                        }
                    }
                    let indices = Indices::of(i, vrs);
                    i.set_binary(&indices, &bytes)
                }
                _ => i.reject(f, NULL_ARRAY),
            }
        })
    }
}

/// `fmi3GetClock`: refused for any clock (only an empty call succeeds): the sample clock is
/// activated by `fmi3ActivateModelPartition`, and its ticks are time events elsewhere.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    let _ = values;
    // SAFETY: see the module's safety section; nothing is written.
    unsafe { clocks_refused(instance, "fmi3GetClock", Function::GetClock, valueReferences, nValueReferences) }
}

/// `fmi3SetClock`: refused for any clock, as `fmi3GetClock`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    let _ = values;
    // SAFETY: see the module's safety section; nothing is read.
    unsafe { clocks_refused(instance, "fmi3SetClock", Function::SetClock, valueReferences, nValueReferences) }
}

/// `fmi3GetIntervalDecimal`: the sample clock's interval ([`crate::Model::clock_interval`]),
/// qualified `fmi3IntervalChanged`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let f = Function::GetIntervalDecimal;
    // SAFETY: the arrays are NULL or hold `nValueReferences` elements (see the module's safety section).
    unsafe {
        with_instance(instance, f, |i| {
            let (Some(clocks), Some(intervals), Some(qualifiers)) = (
                slice(valueReferences, nValueReferences),
                slice_mut(intervals, nValueReferences),
                slice_mut(qualifiers, nValueReferences),
            ) else {
                return i.reject(f, NULL_ARRAY);
            };
            let status = i.get_interval_decimal(&Indices::of(i, clocks), intervals);
            if status == Status::Ok {
                // The interval is the sample time parameter's: known, and the importer's to read.
                qualifiers.fill(fmi3IntervalChanged);
            }
            status
        })
    }
}

/// `fmi3GetIntervalFraction`: refused (`supportsFraction=false`); only an empty call succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (counters, resolutions, qualifiers);
    // SAFETY: see the module's safety section; nothing is read or written.
    unsafe {
        clocks_refused(
            instance,
            "fmi3GetIntervalFraction",
            Function::GetIntervalDecimal,
            valueReferences,
            nValueReferences,
        )
    }
}

/// `fmi3GetShiftDecimal`: 0 (the clock ticks at the start time and every interval after).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    let f = Function::GetShiftDecimal;
    // SAFETY: the arrays are NULL or hold `nValueReferences` elements (see the module's safety section).
    unsafe {
        with_instance(instance, f, |i| {
            match (slice(valueReferences, nValueReferences), slice_mut(shifts, nValueReferences)) {
                (Some(clocks), Some(shifts)) => i.get_shift_decimal(&Indices::of(i, clocks), shifts),
                _ => i.reject(f, NULL_ARRAY),
            }
        })
    }
}

/// `fmi3GetShiftFraction`: refused (`supportsFraction=false`); only an empty call succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    let _ = (counters, resolutions);
    // SAFETY: see the module's safety section; nothing is read or written.
    unsafe {
        clocks_refused(instance, "fmi3GetShiftFraction", Function::GetShiftDecimal, valueReferences, nValueReferences)
    }
}

/// `fmi3SetIntervalDecimal`: refused (the interval is fixed, its parameter's); only an empty call
/// succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *const fmi3Float64,
) -> fmi3Status {
    let _ = intervals;
    // SAFETY: see the module's safety section; nothing is read or written.
    unsafe {
        clocks_refused(
            instance,
            "fmi3SetIntervalDecimal",
            Function::SetIntervalDecimal,
            valueReferences,
            nValueReferences,
        )
    }
}

/// `fmi3SetIntervalFraction`: refused; only an empty call succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (counters, resolutions);
    // SAFETY: see the module's safety section; nothing is read or written.
    unsafe {
        clocks_refused(
            instance,
            "fmi3SetIntervalFraction",
            Function::SetIntervalDecimal,
            valueReferences,
            nValueReferences,
        )
    }
}

/// `fmi3SetShiftDecimal`: refused; only an empty call succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *const fmi3Float64,
) -> fmi3Status {
    let _ = shifts;
    // SAFETY: see the module's safety section; nothing is read or written.
    unsafe {
        clocks_refused(instance, "fmi3SetShiftDecimal", Function::SetIntervalDecimal, valueReferences, nValueReferences)
    }
}

/// `fmi3SetShiftFraction`: refused; only an empty call succeeds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (counters, resolutions);
    // SAFETY: see the module's safety section; nothing is read or written.
    unsafe {
        clocks_refused(
            instance,
            "fmi3SetShiftFraction",
            Function::SetIntervalDecimal,
            valueReferences,
            nValueReferences,
        )
    }
}

/// Why the two variable-dependency functions are refused.
const NO_DEPENDENCIES: &str =
    "not supported (providesPerElementDependencies=false; the dependencies are in modelDescription.xml)";

/// `fmi3GetNumberOfVariableDependencies`: not supported (the dependencies are in
/// modelDescription.xml): `fmi3Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    let _ = (valueReference, nDependencies);
    // SAFETY: see the module's safety section.
    unsafe { not_offered(instance, "fmi3GetNumberOfVariableDependencies", NO_DEPENDENCIES) }
}

/// `fmi3GetVariableDependencies`: not supported: `fmi3Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    let _ = (dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds);
    let _ = nDependencies;
    // SAFETY: see the module's safety section.
    unsafe { not_offered(instance, "fmi3GetVariableDependencies", NO_DEPENDENCIES) }
}

// --- FMU state -------------------------------------------------------------------------------

const FMI3_STATE: fmu_state_calls::Names = fmu_state_calls::Names { argument: "FMUState", c_type: "fmi3FMUState" };

/// `fmi3GetFMUState`: as `fmi2GetFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: `FMUState` is NULL or points to the importer's `fmi3FMUState` variable (FMI 3.0 §2.2.11).
    unsafe { fmu_state_calls::get(instance, FMUState, FMI3_STATE) }
}

/// `fmi3SetFMUState`: as `fmi2SetFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    // SAFETY: `FMUState` is only looked up.
    unsafe { fmu_state_calls::set(instance, FMUState, FMI3_STATE) }
}

/// `fmi3FreeFMUState`: as `fmi2FreeFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: `FMUState` is NULL or points to the importer's `fmi3FMUState` variable.
    unsafe { fmu_state_calls::free(instance, FMUState, FMI3_STATE) }
}

/// `fmi3SerializedFMUStateSize`: as `fmi2SerializedFMUstateSize`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: `size` is NULL or writable; `FMUState` is only looked up.
    unsafe { fmu_state_calls::size(instance, FMUState, size, FMI3_STATE) }
}

/// `fmi3SerializeFMUState`: as `fmi2SerializeFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: `serializedState` is NULL or holds `size` writable bytes.
    unsafe { fmu_state_calls::serialize(instance, FMUState, serializedState, size, FMI3_STATE) }
}

/// `fmi3DeserializeFMUState`: as `fmi2DeSerializeFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: `serializedState` is NULL or holds `size` bytes; `FMUState` is NULL or writable.
    unsafe { fmu_state_calls::deserialize(instance, serializedState, size, FMUState, FMI3_STATE) }
}

// --- derivatives -----------------------------------------------------------------------------

/// What the directional and the adjoint derivative share: the arguments as slices (`unknowns`,
/// `knowns`, `seed`, `sensitivity`), the value references as indices, then the core's `kind`.
///
/// # Safety
/// `instance` is NULL or live; each array is NULL or holds its stated number of elements.
unsafe fn derivative(
    instance: fmi3Instance,
    kind: Derivative,
    (unknowns, n_unknowns): (*const fmi3ValueReference, usize),
    (knowns, n_knowns): (*const fmi3ValueReference, usize),
    (seed, n_seed): (*const fmi3Float64, usize),
    (sensitivity, n_sensitivity): (*mut fmi3Float64, usize),
) -> fmi3Status {
    let f = kind.function();
    // SAFETY: guaranteed by the caller.
    unsafe {
        with_instance(instance, f, |i| {
            match (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_mut(sensitivity, n_sensitivity),
            ) {
                (Some(unknowns), Some(knowns), Some(seed), Some(sensitivity)) => {
                    let (unknowns, knowns) = (Indices::of(i, unknowns), Indices::of(i, knowns));
                    i.get_derivative(kind, &unknowns, &knowns, seed, sensitivity)
                }
                _ => i.reject(f, NULL_ARRAY),
            }
        })
    }
}

/// `fmi3GetDirectionalDerivative`: as `fmi2GetDirectionalDerivative`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: each array is NULL or holds its stated number of elements.
    unsafe {
        derivative(
            instance,
            Derivative::Directional,
            (unknowns, nUnknowns),
            (knowns, nKnowns),
            (seed, nSeed),
            (sensitivity, nSensitivity),
        )
    }
}

/// `fmi3GetAdjointDerivative`: `seed` has one entry per unknown, `sensitivity` one per known.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: each array is NULL or holds its stated number of elements.
    unsafe {
        derivative(
            instance,
            Derivative::Adjoint,
            (unknowns, nUnknowns),
            (knowns, nKnowns),
            (seed, nSeed),
            (sensitivity, nSensitivity),
        )
    }
}

/// `fmi3GetOutputDerivatives`: not supported (`maxOutputDerivativeOrder=0`): `fmi3Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, orders, values, nValues);
    // SAFETY: see the module's safety section.
    unsafe { not_offered(instance, "fmi3GetOutputDerivatives", "not supported (maxOutputDerivativeOrder=0)") }
}

// --- Co-Simulation ---------------------------------------------------------------------------

/// `fmi3DoStep`: the same step as `fmi2DoStep`; with event mode, `eventHandlingNeeded` when the
/// step ended on a time event of the model (see `instance::step`). The FMU never terminates the
/// simulation and never returns early; `lastSuccessfulTime` is where it stands after the call
/// (the end of the step, or its start if the step failed).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    // A promise the master makes about fmi3SetFMUState; states here stay valid either way.
    let _ = noSetFMUStatePriorToCurrentPoint;
    let f = Function::DoStep;
    // SAFETY: the four out-pointers are NULL or writable (FMI 3.0 §4.2.1); all are checked.
    unsafe {
        with_instance(instance, f, |i| {
            let (Some(event), Some(terminate), Some(early), Some(last)) = (
                eventHandlingNeeded.as_mut(),
                terminateSimulation.as_mut(),
                earlyReturn.as_mut(),
                lastSuccessfulTime.as_mut(),
            ) else {
                return i.reject(
                    f,
                    "eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime must not be NULL",
                );
            };
            let status = i.do_step(currentCommunicationPoint, communicationStepSize);
            *event = status == Status::Ok && i.step_ended_at_event();
            (*terminate, *early) = (status == Status::Ok && i.model_terminated(), false);
            *last = i.current_time();
            status
        })
    }
}

/// `fmi3ActivateModelPartition`: Scheduled Execution: calls [`crate::Model::tick`] at
/// `activationTime`. Refuses another clock, a time before the previous activation, and a second
/// activation at the same time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe {
        with_instance(instance, Function::ActivateModelPartition, |i| {
            i.activate_model_partition(Standard::Fmi3.index(clockReference, i.time_declared()), activationTime)
        })
    }
}

// --- Model Exchange -------------------------------------------------------------------------

/// `fmi3EnterEventMode`: Model Exchange, and Co-Simulation instantiated with `eventModeUsed`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe {
        simple(instance, Function::EnterEventMode, |i| {
            if i.interface() == Interface::CoSimulation {
                i.reject_named(
                    "fmi3EnterEventMode",
                    "this instance was created with eventModeUsed = false (fmi3InstantiateCoSimulation)",
                )
            } else {
                i.enter_event_mode()
            }
        })
    }
}

/// `fmi3UpdateDiscreteStates`: the Model Exchange event iteration, as `fmi2NewDiscreteStates`
/// (one pass always suffices: nothing needs another update, no nominal changes).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    let f = Function::NewDiscreteStates;
    // SAFETY: the six out-pointers are NULL or writable (FMI 3.0 §3.2.2); all are checked.
    unsafe {
        with_instance(instance, f, |i| {
            let outs = (
                discreteStatesNeedUpdate.as_mut(),
                terminateSimulation.as_mut(),
                nominalsOfContinuousStatesChanged.as_mut(),
                valuesOfContinuousStatesChanged.as_mut(),
                nextEventTimeDefined.as_mut(),
                nextEventTime.as_mut(),
            );
            let (Some(again), Some(terminate), Some(nominals), Some(values), Some(defined), Some(next)) = outs else {
                return i.reject(f, "an output argument is NULL");
            };
            match i.new_discrete_states() {
                Ok(update) => {
                    (*again, *terminate, *nominals) = (false, update.terminate, false);
                    *values = update.states_changed;
                    *defined = update.next_event.is_some();
                    *next = update.next_event.unwrap_or(0.0);
                    Status::Ok
                }
                Err(status) => status,
            }
        })
    }
}

/// `fmi3EnterContinuousTimeMode`: as `fmi2EnterContinuousTimeMode`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { simple(instance, Function::EnterContinuousTimeMode, |i| i.enter_continuous_time_mode()) }
}

/// `fmi3CompletedIntegratorStep`: as `fmi2CompletedIntegratorStep`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint; // states stay valid either way
    // SAFETY: both out-pointers are NULL or writable.
    unsafe {
        with_instance(instance, Function::CompletedIntegratorStep, |i| {
            completed_integrator_step(i, (enterEventMode.as_mut(), terminateSimulation.as_mut()))
        })
    }
}

/// `fmi3SetTime`: as `fmi2SetTime`, and refuses a time before the start time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { with_instance(instance, Function::SetTime, |i| i.set_time(time)) }
}

/// `fmi3SetContinuousStates`: as `fmi2SetContinuousStates`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let f = Function::SetContinuousStates;
    // SAFETY: `continuousStates` is NULL or holds `nContinuousStates` elements.
    unsafe {
        with_instance(instance, f, |i| match slice(continuousStates, nContinuousStates) {
            Some(x) => i.set_continuous_states(x),
            None => i.reject(f, NULL_ARRAY),
        })
    }
}

/// `fmi3GetContinuousStateDerivatives`: as `fmi2GetDerivatives`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: `derivatives` is NULL or holds `nContinuousStates` writable elements.
    unsafe { fill(instance, Function::GetDerivatives, derivatives, nContinuousStates, |i, dx| i.get_derivatives(dx)) }
}

/// `fmi3GetEventIndicators`: as `fmi2GetEventIndicators`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    // SAFETY: `eventIndicators` is NULL or holds `nEventIndicators` writable elements.
    unsafe {
        fill(instance, Function::GetEventIndicators, eventIndicators, nEventIndicators, |i, z| {
            i.get_event_indicators(z)
        })
    }
}

/// `fmi3GetContinuousStates`: as `fmi2GetContinuousStates`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: `continuousStates` is NULL or holds `nContinuousStates` writable elements.
    unsafe {
        fill(instance, Function::GetContinuousStates, continuousStates, nContinuousStates, |i, x| {
            i.get_continuous_states(x)
        })
    }
}

/// `fmi3GetNominalsOfContinuousStates`: as `fmi2GetNominalsOfContinuousStates`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: `nominals` is NULL or holds `nContinuousStates` writable elements.
    unsafe {
        fill(instance, Function::GetNominalsOfContinuousStates, nominals, nContinuousStates, |i, x| {
            i.get_nominals_of_continuous_states(x)
        })
    }
}

/// `fmi3GetNumberOfEventIndicators` and `fmi3GetNumberOfContinuousStates`: the model's counts now,
/// in any state of a Model Exchange instance.
///
/// # Safety
/// `instance` is NULL or from `fmi3InstantiateModelExchange`; `out` is NULL or writable.
unsafe fn count(instance: fmi3Instance, name: &'static str, out: *mut usize, states: bool) -> fmi3Status {
    // SAFETY: guaranteed by the caller.
    unsafe {
        let f = if states { Function::GetNumberOfContinuousStates } else { Function::GetNumberOfEventIndicators };
        with_instance(instance, f, |i| {
            if let Err(status) = i.admit_as(f, name) {
                return status;
            }
            match out.as_mut() {
                None => i.reject_named(name, "the output argument is NULL"),
                Some(out) => {
                    let (continuous_states, event_indicators) = i.sizes();
                    *out = if states { continuous_states } else { event_indicators };
                    Status::Ok
                }
            }
        })
    }
}

/// `fmi3GetNumberOfEventIndicators`: the length of [`crate::Model::EVENT_INDICATORS`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { count(instance, "fmi3GetNumberOfEventIndicators", nEventIndicators, false) }
}

/// `fmi3GetNumberOfContinuousStates`: [`crate::Model::continuous_state_count`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    // SAFETY: see the module's safety section.
    unsafe { count(instance, "fmi3GetNumberOfContinuousStates", nContinuousStates, true) }
}
