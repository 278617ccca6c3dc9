//! The FMI 2.0 C types and function signatures, declared here from the standard's headers
//! (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), independently of the FMUs' own crates, and
//! the table of every function an FMU binary exports, resolved once by `dlsym`.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use crate::loader::sym;
use std::ffi::{c_char, c_double, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = c_double;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2CallbackLogger`: `(env, instanceName, status, category, message, ...)`, C-variadic.
pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

pub type GetTypesPlatformFn = unsafe extern "C" fn() -> *const c_char;
pub type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
pub type SetDebugLoggingFn = unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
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
pub type SetupExperimentFn =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
/// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`, `fmi2Terminate`, `fmi2Reset`,
/// `fmi2CancelStep`.
pub type ComponentFn = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type GetFn<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status;
pub type SetFn<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;
pub type GetFmuStateFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type SetFmuStateFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
pub type FreeFmuStateFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type SerializedFmuStateSizeFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
pub type SerializeFmuStateFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
pub type DeSerializeFmuStateFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
pub type GetDirectionalDerivativeFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> fmi2Status;
pub type SetRealInputDerivativesFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *const fmi2Real,
) -> fmi2Status;
pub type GetRealOutputDerivativesFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *mut fmi2Real,
) -> fmi2Status;
pub type DoStepFn = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
pub type GetStatusFn<T> = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut T) -> fmi2Status;

/// `fmi2EventInfo` (filled by `fmi2NewDiscreteStates`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct fmi2EventInfo {
    pub newDiscreteStatesNeeded: fmi2Boolean,
    pub terminateSimulation: fmi2Boolean,
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    pub nextEventTimeDefined: fmi2Boolean,
    pub nextEventTime: fmi2Real,
}

pub type NewDiscreteStatesFn = unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
pub type CompletedIntegratorStepFn =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean) -> fmi2Status;
pub type SetTimeFn = unsafe extern "C" fn(fmi2Component, fmi2Real) -> fmi2Status;
/// `fmi2SetContinuousStates`.
pub type SetArrayFn = unsafe extern "C" fn(fmi2Component, *const fmi2Real, usize) -> fmi2Status;
/// `fmi2GetDerivatives`, `fmi2GetEventIndicators`, `fmi2GetContinuousStates`,
/// `fmi2GetNominalsOfContinuousStates`.
pub type GetArrayFn = unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;

/// The ten FMI 2.0 Model Exchange functions, resolved from one loaded binary.
#[derive(Debug, Clone, Copy)]
pub struct MeApi {
    pub enter_event_mode: ComponentFn,
    pub new_discrete_states: NewDiscreteStatesFn,
    pub enter_continuous_time_mode: ComponentFn,
    pub completed_integrator_step: CompletedIntegratorStepFn,
    pub set_time: SetTimeFn,
    pub set_continuous_states: SetArrayFn,
    pub get_derivatives: GetArrayFn,
    pub get_event_indicators: GetArrayFn,
    pub get_continuous_states: GetArrayFn,
    pub get_nominals_of_continuous_states: GetArrayFn,
}


impl MeApi {
    /// Resolves the Model Exchange functions.
    ///
    /// # Safety
    /// As [`Api::resolve`].
    pub unsafe fn resolve(library: &'static libloading::Library) -> Result<Self, String> {
        Ok(Self {
            enter_event_mode: sym!(library, "fmi2EnterEventMode"),
            new_discrete_states: sym!(library, "fmi2NewDiscreteStates"),
            enter_continuous_time_mode: sym!(library, "fmi2EnterContinuousTimeMode"),
            completed_integrator_step: sym!(library, "fmi2CompletedIntegratorStep"),
            set_time: sym!(library, "fmi2SetTime"),
            set_continuous_states: sym!(library, "fmi2SetContinuousStates"),
            get_derivatives: sym!(library, "fmi2GetDerivatives"),
            get_event_indicators: sym!(library, "fmi2GetEventIndicators"),
            get_continuous_states: sym!(library, "fmi2GetContinuousStates"),
            get_nominals_of_continuous_states: sym!(library, "fmi2GetNominalsOfContinuousStates"),
        })
    }
}

/// Every FMI 2.0 common and co-simulation function, resolved from one loaded binary.
#[derive(Debug, Clone, Copy)]
pub struct Api {
    pub get_types_platform: GetTypesPlatformFn,
    pub get_version: GetVersionFn,
    pub set_debug_logging: SetDebugLoggingFn,
    pub instantiate: InstantiateFn,
    pub free_instance: FreeInstanceFn,
    pub setup_experiment: SetupExperimentFn,
    pub enter_initialization_mode: ComponentFn,
    pub exit_initialization_mode: ComponentFn,
    pub terminate: ComponentFn,
    pub reset: ComponentFn,
    pub get_real: GetFn<fmi2Real>,
    pub get_integer: GetFn<fmi2Integer>,
    pub get_boolean: GetFn<fmi2Boolean>,
    pub get_string: GetFn<fmi2String>,
    pub set_real: SetFn<fmi2Real>,
    pub set_integer: SetFn<fmi2Integer>,
    pub set_boolean: SetFn<fmi2Boolean>,
    pub set_string: SetFn<fmi2String>,
    pub get_fmu_state: GetFmuStateFn,
    pub set_fmu_state: SetFmuStateFn,
    pub free_fmu_state: FreeFmuStateFn,
    pub serialized_fmu_state_size: SerializedFmuStateSizeFn,
    pub serialize_fmu_state: SerializeFmuStateFn,
    pub de_serialize_fmu_state: DeSerializeFmuStateFn,
    pub get_directional_derivative: GetDirectionalDerivativeFn,
    pub set_real_input_derivatives: SetRealInputDerivativesFn,
    pub get_real_output_derivatives: GetRealOutputDerivativesFn,
    pub do_step: DoStepFn,
    pub cancel_step: ComponentFn,
    pub get_status: GetStatusFn<fmi2Status>,
    pub get_real_status: GetStatusFn<fmi2Real>,
    pub get_integer_status: GetStatusFn<fmi2Integer>,
    pub get_boolean_status: GetStatusFn<fmi2Boolean>,
    pub get_string_status: GetStatusFn<fmi2String>,
}

impl Api {
    /// Resolves every function. The library must stay loaded for as long as the table is used
    /// (the host never unloads an FMU binary).
    ///
    /// # Safety
    /// `library` is an FMI 2.0 binary: each symbol it exports under an FMI 2.0 name has the
    /// standard's signature.
    pub unsafe fn resolve(library: &'static libloading::Library) -> Result<Self, String> {
        Ok(Self {
            get_types_platform: sym!(library, "fmi2GetTypesPlatform"),
            get_version: sym!(library, "fmi2GetVersion"),
            set_debug_logging: sym!(library, "fmi2SetDebugLogging"),
            instantiate: sym!(library, "fmi2Instantiate"),
            free_instance: sym!(library, "fmi2FreeInstance"),
            setup_experiment: sym!(library, "fmi2SetupExperiment"),
            enter_initialization_mode: sym!(library, "fmi2EnterInitializationMode"),
            exit_initialization_mode: sym!(library, "fmi2ExitInitializationMode"),
            terminate: sym!(library, "fmi2Terminate"),
            reset: sym!(library, "fmi2Reset"),
            get_real: sym!(library, "fmi2GetReal"),
            get_integer: sym!(library, "fmi2GetInteger"),
            get_boolean: sym!(library, "fmi2GetBoolean"),
            get_string: sym!(library, "fmi2GetString"),
            set_real: sym!(library, "fmi2SetReal"),
            set_integer: sym!(library, "fmi2SetInteger"),
            set_boolean: sym!(library, "fmi2SetBoolean"),
            set_string: sym!(library, "fmi2SetString"),
            get_fmu_state: sym!(library, "fmi2GetFMUstate"),
            set_fmu_state: sym!(library, "fmi2SetFMUstate"),
            free_fmu_state: sym!(library, "fmi2FreeFMUstate"),
            serialized_fmu_state_size: sym!(library, "fmi2SerializedFMUstateSize"),
            serialize_fmu_state: sym!(library, "fmi2SerializeFMUstate"),
            de_serialize_fmu_state: sym!(library, "fmi2DeSerializeFMUstate"),
            get_directional_derivative: sym!(library, "fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: sym!(library, "fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: sym!(library, "fmi2GetRealOutputDerivatives"),
            do_step: sym!(library, "fmi2DoStep"),
            cancel_step: sym!(library, "fmi2CancelStep"),
            get_status: sym!(library, "fmi2GetStatus"),
            get_real_status: sym!(library, "fmi2GetRealStatus"),
            get_integer_status: sym!(library, "fmi2GetIntegerStatus"),
            get_boolean_status: sym!(library, "fmi2GetBooleanStatus"),
            get_string_status: sym!(library, "fmi2GetStringStatus"),
        })
    }
}
