//! The FMI 3.0 C types and function signatures, declared here from the standard's headers
//! (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h` of FMI 3.0), independently of the FMUs' own
//! crates, and the table of every function an FMI 3.0 binary exports, resolved once by `dlsym`.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use crate::loader::sym;
use std::ffi::{c_char, c_double, c_float, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = c_float;
pub type fmi3Float64 = c_double;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C99 `bool` (one byte on every FMI platform).
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C99 `bool`: `fmi3ClockActive` = true, `fmi3ClockInactive` = false.
pub type fmi3Clock = bool;
/// `fmi3Status` (an enum: `int`): fmi3OK 0, fmi3Warning 1, fmi3Discard 2, fmi3Error 3, fmi3Fatal 4.
pub type fmi3Status = i32;
/// `fmi3DependencyKind` (an enum).
pub type fmi3DependencyKind = i32;
/// `fmi3IntervalQualifier` (an enum): NotYetKnown 0, Unchanged 1, Changed 2.
pub type fmi3IntervalQualifier = i32;

pub const fmi3IntervalNotYetKnown: fmi3IntervalQualifier = 0;
pub const fmi3IntervalUnchanged: fmi3IntervalQualifier = 1;
pub const fmi3IntervalChanged: fmi3IntervalQualifier = 2;

/// `fmi3LogMessageCallback`: `(instanceEnvironment, status, category, message)`, not variadic.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

pub type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
pub type SetDebugLoggingFn = unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status;
pub type InstantiateModelExchangeFn = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
) -> fmi3Instance;
pub type InstantiateCoSimulationFn = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *const fmi3ValueReference,
    usize,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3IntermediateUpdateCallback,
) -> fmi3Instance;
pub type InstantiateScheduledExecutionFn = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3ClockUpdateCallback,
    fmi3LockPreemptionCallback,
    fmi3UnlockPreemptionCallback,
) -> fmi3Instance;
pub type FreeInstanceFn = unsafe extern "C" fn(fmi3Instance);
pub type EnterInitializationModeFn =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Float64) -> fmi3Status;
/// `fmi3ExitInitializationMode`, `fmi3EnterEventMode`, `fmi3Terminate`, `fmi3Reset`,
/// `fmi3EnterConfigurationMode`, `fmi3ExitConfigurationMode`, `fmi3EvaluateDiscreteStates`,
/// `fmi3EnterContinuousTimeMode`, `fmi3EnterStepMode`.
pub type InstanceFn = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// The typed getters but Binary: `(instance, vr[], nvr, values[], nValues)`.
pub type GetFn<T> = unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *mut T, usize) -> fmi3Status;
pub type SetFn<T> = unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *const T, usize) -> fmi3Status;
pub type GetBinaryFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut usize,
    *mut fmi3Binary,
    usize,
) -> fmi3Status;
pub type SetBinaryFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const usize,
    *const fmi3Binary,
    usize,
) -> fmi3Status;
pub type GetClockFn =
    unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Clock) -> fmi3Status;
pub type SetClockFn =
    unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Clock) -> fmi3Status;
pub type GetNumberOfVariableDependenciesFn =
    unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, *mut usize) -> fmi3Status;
pub type GetVariableDependenciesFn = unsafe extern "C" fn(
    fmi3Instance,
    fmi3ValueReference,
    *mut usize,
    *mut fmi3ValueReference,
    *mut usize,
    *mut fmi3DependencyKind,
    usize,
) -> fmi3Status;
pub type GetFmuStateFn = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
pub type SetFmuStateFn = unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
pub type FreeFmuStateFn = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
pub type SerializedFmuStateSizeFn = unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
pub type SerializeFmuStateFn = unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status;
pub type DeserializeFmuStateFn =
    unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status;
/// `fmi3GetDirectionalDerivative`, `fmi3GetAdjointDerivative`.
pub type DerivativeFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
pub type GetIntervalDecimalFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float64,
    *mut fmi3IntervalQualifier,
) -> fmi3Status;
pub type GetIntervalFractionFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    *mut fmi3UInt64,
    *mut fmi3IntervalQualifier,
) -> fmi3Status;
pub type GetShiftDecimalFn =
    unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *mut fmi3Float64) -> fmi3Status;
pub type GetShiftFractionFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    *mut fmi3UInt64,
) -> fmi3Status;
/// `fmi3SetIntervalDecimal`, `fmi3SetShiftDecimal`.
pub type SetDecimalFn =
    unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *const fmi3Float64) -> fmi3Status;
/// `fmi3SetIntervalFraction`, `fmi3SetShiftFraction`.
pub type SetFractionFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt64,
    *const fmi3UInt64,
) -> fmi3Status;
pub type UpdateDiscreteStatesFn = unsafe extern "C" fn(
    fmi3Instance,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> fmi3Status;
pub type CompletedIntegratorStepFn =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean) -> fmi3Status;
pub type SetTimeFn = unsafe extern "C" fn(fmi3Instance, fmi3Float64) -> fmi3Status;
pub type SetContinuousStatesFn = unsafe extern "C" fn(fmi3Instance, *const fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetContinuousStateDerivatives`, `fmi3GetEventIndicators`, `fmi3GetContinuousStates`,
/// `fmi3GetNominalsOfContinuousStates`.
pub type GetArrayFn = unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetNumberOfEventIndicators`, `fmi3GetNumberOfContinuousStates`.
pub type GetCountFn = unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status;
pub type GetOutputDerivativesFn = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int32,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
pub type DoStepFn = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Float64,
    fmi3Float64,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> fmi3Status;
pub type ActivateModelPartitionFn = unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, fmi3Float64) -> fmi3Status;


/// Every FMI 3.0 function (all 75 of `fmi3FunctionTypes.h`), resolved from one loaded binary
/// (FMI 3.0 requires a binary to export all of them, whatever it supports).
#[derive(Debug, Clone, Copy)]
pub struct Api3 {
    pub get_version: GetVersionFn,
    pub set_debug_logging: SetDebugLoggingFn,
    pub instantiate_model_exchange: InstantiateModelExchangeFn,
    pub instantiate_co_simulation: InstantiateCoSimulationFn,
    pub instantiate_scheduled_execution: InstantiateScheduledExecutionFn,
    pub free_instance: FreeInstanceFn,
    pub enter_initialization_mode: EnterInitializationModeFn,
    pub exit_initialization_mode: InstanceFn,
    pub enter_event_mode: InstanceFn,
    pub terminate: InstanceFn,
    pub reset: InstanceFn,
    pub get_float32: GetFn<fmi3Float32>,
    pub get_float64: GetFn<fmi3Float64>,
    pub get_int8: GetFn<fmi3Int8>,
    pub get_uint8: GetFn<fmi3UInt8>,
    pub get_int16: GetFn<fmi3Int16>,
    pub get_uint16: GetFn<fmi3UInt16>,
    pub get_int32: GetFn<fmi3Int32>,
    pub get_uint32: GetFn<fmi3UInt32>,
    pub get_int64: GetFn<fmi3Int64>,
    pub get_uint64: GetFn<fmi3UInt64>,
    pub get_boolean: GetFn<fmi3Boolean>,
    pub get_string: GetFn<fmi3String>,
    pub get_binary: GetBinaryFn,
    pub get_clock: GetClockFn,
    pub set_float32: SetFn<fmi3Float32>,
    pub set_float64: SetFn<fmi3Float64>,
    pub set_int8: SetFn<fmi3Int8>,
    pub set_uint8: SetFn<fmi3UInt8>,
    pub set_int16: SetFn<fmi3Int16>,
    pub set_uint16: SetFn<fmi3UInt16>,
    pub set_int32: SetFn<fmi3Int32>,
    pub set_uint32: SetFn<fmi3UInt32>,
    pub set_int64: SetFn<fmi3Int64>,
    pub set_uint64: SetFn<fmi3UInt64>,
    pub set_boolean: SetFn<fmi3Boolean>,
    pub set_string: SetFn<fmi3String>,
    pub set_binary: SetBinaryFn,
    pub set_clock: SetClockFn,
    pub get_number_of_variable_dependencies: GetNumberOfVariableDependenciesFn,
    pub get_variable_dependencies: GetVariableDependenciesFn,
    pub get_fmu_state: GetFmuStateFn,
    pub set_fmu_state: SetFmuStateFn,
    pub free_fmu_state: FreeFmuStateFn,
    pub serialized_fmu_state_size: SerializedFmuStateSizeFn,
    pub serialize_fmu_state: SerializeFmuStateFn,
    pub deserialize_fmu_state: DeserializeFmuStateFn,
    pub get_directional_derivative: DerivativeFn,
    pub get_adjoint_derivative: DerivativeFn,
    pub enter_configuration_mode: InstanceFn,
    pub exit_configuration_mode: InstanceFn,
    pub get_interval_decimal: GetIntervalDecimalFn,
    pub get_interval_fraction: GetIntervalFractionFn,
    pub get_shift_decimal: GetShiftDecimalFn,
    pub get_shift_fraction: GetShiftFractionFn,
    pub set_interval_decimal: SetDecimalFn,
    pub set_interval_fraction: SetFractionFn,
    pub set_shift_decimal: SetDecimalFn,
    pub set_shift_fraction: SetFractionFn,
    pub evaluate_discrete_states: InstanceFn,
    pub update_discrete_states: UpdateDiscreteStatesFn,
    pub enter_continuous_time_mode: InstanceFn,
    pub completed_integrator_step: CompletedIntegratorStepFn,
    pub set_time: SetTimeFn,
    pub set_continuous_states: SetContinuousStatesFn,
    pub get_continuous_state_derivatives: GetArrayFn,
    pub get_event_indicators: GetArrayFn,
    pub get_continuous_states: GetArrayFn,
    pub get_nominals_of_continuous_states: GetArrayFn,
    pub get_number_of_event_indicators: GetCountFn,
    pub get_number_of_continuous_states: GetCountFn,
    pub enter_step_mode: InstanceFn,
    pub get_output_derivatives: GetOutputDerivativesFn,
    pub do_step: DoStepFn,
    pub activate_model_partition: ActivateModelPartitionFn,
}

impl Api3 {
    /// Resolves every function. The library must stay loaded for as long as the table is used.
    ///
    /// # Safety
    /// `library` is an FMI 3.0 binary: each symbol it exports under an FMI 3.0 name has the
    /// standard's signature.
    pub unsafe fn resolve(library: &'static libloading::Library) -> Result<Self, String> {
        Ok(Self {
            get_version: sym!(library, "fmi3GetVersion"),
            set_debug_logging: sym!(library, "fmi3SetDebugLogging"),
            instantiate_model_exchange: sym!(library, "fmi3InstantiateModelExchange"),
            instantiate_co_simulation: sym!(library, "fmi3InstantiateCoSimulation"),
            instantiate_scheduled_execution: sym!(library, "fmi3InstantiateScheduledExecution"),
            free_instance: sym!(library, "fmi3FreeInstance"),
            enter_initialization_mode: sym!(library, "fmi3EnterInitializationMode"),
            exit_initialization_mode: sym!(library, "fmi3ExitInitializationMode"),
            enter_event_mode: sym!(library, "fmi3EnterEventMode"),
            terminate: sym!(library, "fmi3Terminate"),
            reset: sym!(library, "fmi3Reset"),
            get_float32: sym!(library, "fmi3GetFloat32"),
            get_float64: sym!(library, "fmi3GetFloat64"),
            get_int8: sym!(library, "fmi3GetInt8"),
            get_uint8: sym!(library, "fmi3GetUInt8"),
            get_int16: sym!(library, "fmi3GetInt16"),
            get_uint16: sym!(library, "fmi3GetUInt16"),
            get_int32: sym!(library, "fmi3GetInt32"),
            get_uint32: sym!(library, "fmi3GetUInt32"),
            get_int64: sym!(library, "fmi3GetInt64"),
            get_uint64: sym!(library, "fmi3GetUInt64"),
            get_boolean: sym!(library, "fmi3GetBoolean"),
            get_string: sym!(library, "fmi3GetString"),
            get_binary: sym!(library, "fmi3GetBinary"),
            get_clock: sym!(library, "fmi3GetClock"),
            set_float32: sym!(library, "fmi3SetFloat32"),
            set_float64: sym!(library, "fmi3SetFloat64"),
            set_int8: sym!(library, "fmi3SetInt8"),
            set_uint8: sym!(library, "fmi3SetUInt8"),
            set_int16: sym!(library, "fmi3SetInt16"),
            set_uint16: sym!(library, "fmi3SetUInt16"),
            set_int32: sym!(library, "fmi3SetInt32"),
            set_uint32: sym!(library, "fmi3SetUInt32"),
            set_int64: sym!(library, "fmi3SetInt64"),
            set_uint64: sym!(library, "fmi3SetUInt64"),
            set_boolean: sym!(library, "fmi3SetBoolean"),
            set_string: sym!(library, "fmi3SetString"),
            set_binary: sym!(library, "fmi3SetBinary"),
            set_clock: sym!(library, "fmi3SetClock"),
            get_number_of_variable_dependencies: sym!(library, "fmi3GetNumberOfVariableDependencies"),
            get_variable_dependencies: sym!(library, "fmi3GetVariableDependencies"),
            get_fmu_state: sym!(library, "fmi3GetFMUState"),
            set_fmu_state: sym!(library, "fmi3SetFMUState"),
            free_fmu_state: sym!(library, "fmi3FreeFMUState"),
            serialized_fmu_state_size: sym!(library, "fmi3SerializedFMUStateSize"),
            serialize_fmu_state: sym!(library, "fmi3SerializeFMUState"),
            deserialize_fmu_state: sym!(library, "fmi3DeserializeFMUState"),
            get_directional_derivative: sym!(library, "fmi3GetDirectionalDerivative"),
            get_adjoint_derivative: sym!(library, "fmi3GetAdjointDerivative"),
            enter_configuration_mode: sym!(library, "fmi3EnterConfigurationMode"),
            exit_configuration_mode: sym!(library, "fmi3ExitConfigurationMode"),
            get_interval_decimal: sym!(library, "fmi3GetIntervalDecimal"),
            get_interval_fraction: sym!(library, "fmi3GetIntervalFraction"),
            get_shift_decimal: sym!(library, "fmi3GetShiftDecimal"),
            get_shift_fraction: sym!(library, "fmi3GetShiftFraction"),
            set_interval_decimal: sym!(library, "fmi3SetIntervalDecimal"),
            set_interval_fraction: sym!(library, "fmi3SetIntervalFraction"),
            set_shift_decimal: sym!(library, "fmi3SetShiftDecimal"),
            set_shift_fraction: sym!(library, "fmi3SetShiftFraction"),
            evaluate_discrete_states: sym!(library, "fmi3EvaluateDiscreteStates"),
            update_discrete_states: sym!(library, "fmi3UpdateDiscreteStates"),
            enter_continuous_time_mode: sym!(library, "fmi3EnterContinuousTimeMode"),
            completed_integrator_step: sym!(library, "fmi3CompletedIntegratorStep"),
            set_time: sym!(library, "fmi3SetTime"),
            set_continuous_states: sym!(library, "fmi3SetContinuousStates"),
            get_continuous_state_derivatives: sym!(library, "fmi3GetContinuousStateDerivatives"),
            get_event_indicators: sym!(library, "fmi3GetEventIndicators"),
            get_continuous_states: sym!(library, "fmi3GetContinuousStates"),
            get_nominals_of_continuous_states: sym!(library, "fmi3GetNominalsOfContinuousStates"),
            get_number_of_event_indicators: sym!(library, "fmi3GetNumberOfEventIndicators"),
            get_number_of_continuous_states: sym!(library, "fmi3GetNumberOfContinuousStates"),
            enter_step_mode: sym!(library, "fmi3EnterStepMode"),
            get_output_derivatives: sym!(library, "fmi3GetOutputDerivatives"),
            do_step: sym!(library, "fmi3DoStep"),
            activate_model_partition: sym!(library, "fmi3ActivateModelPartition"),
        })
    }
}
