//! The FMI 2.0 function signatures, declared here from the standard's `fmi2FunctionTypes.h`, and
//! the table of every function an FMU binary exports, resolved once by `dlsym`. The C types are
//! the standard's one transcription ([`fmi_types::fmi2`]), which the layer uses too; the
//! signatures, the calling sequences and every check are the host's own, independent of the
//! FMUs' crates.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use crate::loader::{function_table, status_functions};
use std::ffi::c_char;

pub use fmi_types::fmi2::*;

pub type GetTypesPlatformFn = unsafe extern "C" fn() -> *const c_char;
pub type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
// The functions on an instance that return a status: `unsafe extern "C" fn(fmi2Component, …) -> status`.
status_functions! {
    fmi2Component => fmi2Status;
    SetDebugLoggingFn = (fmi2Boolean, usize, *const fmi2String);
    SetupExperimentFn = (fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    /// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`, `fmi2Terminate`, `fmi2Reset`,
    /// `fmi2CancelStep`.
    ComponentFn = ();
    GetFn<T> = (*const fmi2ValueReference, usize, *mut T);
    SetFn<T> = (*const fmi2ValueReference, usize, *const T);
    GetFmuStateFn = (*mut fmi2FMUstate);
    SetFmuStateFn = (fmi2FMUstate);
    FreeFmuStateFn = (*mut fmi2FMUstate);
    SerializedFmuStateSizeFn = (fmi2FMUstate, *mut usize);
    SerializeFmuStateFn = (fmi2FMUstate, *mut fmi2Byte, usize);
    DeSerializeFmuStateFn = (*const fmi2Byte, usize, *mut fmi2FMUstate);
    GetDirectionalDerivativeFn = (
        *const fmi2ValueReference,
        usize,
        *const fmi2ValueReference,
        usize,
        *const fmi2Real,
        *mut fmi2Real,
    );
    SetRealInputDerivativesFn = (*const fmi2ValueReference, usize, *const fmi2Integer, *const fmi2Real);
    GetRealOutputDerivativesFn = (*const fmi2ValueReference, usize, *const fmi2Integer, *mut fmi2Real);
    DoStepFn = (fmi2Real, fmi2Real, fmi2Boolean);
    GetStatusFn<T> = (fmi2StatusKind, *mut T);
    NewDiscreteStatesFn = (*mut fmi2EventInfo);
    CompletedIntegratorStepFn = (fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean);
    SetTimeFn = (fmi2Real);
    /// `fmi2SetContinuousStates`.
    SetArrayFn = (*const fmi2Real, usize);
    /// `fmi2GetDerivatives`, `fmi2GetEventIndicators`, `fmi2GetContinuousStates`,
    /// `fmi2GetNominalsOfContinuousStates`.
    GetArrayFn = (*mut fmi2Real, usize);
}

pub type InstantiateFn = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
pub type FreeInstanceFn = unsafe extern "C" fn(fmi2Component);

function_table! {
    /// The ten FMI 2.0 Model Exchange functions, resolved from one loaded binary.
    pub struct MeApi;
    /// Resolves the Model Exchange functions.
    ///
    /// # Safety
    /// As [`Api::resolve`].
    resolve {
        enter_event_mode: ComponentFn = "fmi2EnterEventMode",
        new_discrete_states: NewDiscreteStatesFn = "fmi2NewDiscreteStates",
        enter_continuous_time_mode: ComponentFn = "fmi2EnterContinuousTimeMode",
        completed_integrator_step: CompletedIntegratorStepFn = "fmi2CompletedIntegratorStep",
        set_time: SetTimeFn = "fmi2SetTime",
        set_continuous_states: SetArrayFn = "fmi2SetContinuousStates",
        get_derivatives: GetArrayFn = "fmi2GetDerivatives",
        get_event_indicators: GetArrayFn = "fmi2GetEventIndicators",
        get_continuous_states: GetArrayFn = "fmi2GetContinuousStates",
        get_nominals_of_continuous_states: GetArrayFn = "fmi2GetNominalsOfContinuousStates",
    }
}

function_table! {
    /// Every FMI 2.0 common and co-simulation function, resolved from one loaded binary.
    pub struct Api;
    /// Resolves every function. The library must stay loaded for as long as the table is used
    /// (the host never unloads an FMU binary).
    ///
    /// # Safety
    /// `library` is an FMI 2.0 binary: each symbol it exports under an FMI 2.0 name has the
    /// standard's signature.
    resolve {
        get_types_platform: GetTypesPlatformFn = "fmi2GetTypesPlatform",
        get_version: GetVersionFn = "fmi2GetVersion",
        set_debug_logging: SetDebugLoggingFn = "fmi2SetDebugLogging",
        instantiate: InstantiateFn = "fmi2Instantiate",
        free_instance: FreeInstanceFn = "fmi2FreeInstance",
        setup_experiment: SetupExperimentFn = "fmi2SetupExperiment",
        enter_initialization_mode: ComponentFn = "fmi2EnterInitializationMode",
        exit_initialization_mode: ComponentFn = "fmi2ExitInitializationMode",
        terminate: ComponentFn = "fmi2Terminate",
        reset: ComponentFn = "fmi2Reset",
        get_real: GetFn<fmi2Real> = "fmi2GetReal",
        get_integer: GetFn<fmi2Integer> = "fmi2GetInteger",
        get_boolean: GetFn<fmi2Boolean> = "fmi2GetBoolean",
        get_string: GetFn<fmi2String> = "fmi2GetString",
        set_real: SetFn<fmi2Real> = "fmi2SetReal",
        set_integer: SetFn<fmi2Integer> = "fmi2SetInteger",
        set_boolean: SetFn<fmi2Boolean> = "fmi2SetBoolean",
        set_string: SetFn<fmi2String> = "fmi2SetString",
        get_fmu_state: GetFmuStateFn = "fmi2GetFMUstate",
        set_fmu_state: SetFmuStateFn = "fmi2SetFMUstate",
        free_fmu_state: FreeFmuStateFn = "fmi2FreeFMUstate",
        serialized_fmu_state_size: SerializedFmuStateSizeFn = "fmi2SerializedFMUstateSize",
        serialize_fmu_state: SerializeFmuStateFn = "fmi2SerializeFMUstate",
        de_serialize_fmu_state: DeSerializeFmuStateFn = "fmi2DeSerializeFMUstate",
        get_directional_derivative: GetDirectionalDerivativeFn = "fmi2GetDirectionalDerivative",
        set_real_input_derivatives: SetRealInputDerivativesFn = "fmi2SetRealInputDerivatives",
        get_real_output_derivatives: GetRealOutputDerivativesFn = "fmi2GetRealOutputDerivatives",
        do_step: DoStepFn = "fmi2DoStep",
        cancel_step: ComponentFn = "fmi2CancelStep",
        get_status: GetStatusFn<fmi2Status> = "fmi2GetStatus",
        get_real_status: GetStatusFn<fmi2Real> = "fmi2GetRealStatus",
        get_integer_status: GetStatusFn<fmi2Integer> = "fmi2GetIntegerStatus",
        get_boolean_status: GetStatusFn<fmi2Boolean> = "fmi2GetBooleanStatus",
        get_string_status: GetStatusFn<fmi2String> = "fmi2GetStringStatus",
    }
}

