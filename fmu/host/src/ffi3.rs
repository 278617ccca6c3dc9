//! The FMI 3.0 function signatures, declared here from the standard's `fmi3FunctionTypes.h`, and
//! the table of every function an FMI 3.0 binary exports, resolved once by `dlsym`. The C types
//! are the standard's one transcription ([`fmi_types::fmi3`]), shared with the layer as the FMI
//! 2.0 ones are (see `ffi.rs`).
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use crate::loader::{function_table, status_functions};
use std::ffi::c_char;

pub use fmi_types::fmi3::*;

pub type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
// The functions on an instance that return a status: `unsafe extern "C" fn(fmi3Instance, …) -> status`.
status_functions! {
    fmi3Instance => fmi3Status;
    SetDebugLoggingFn = (fmi3Boolean, usize, *const fmi3String);
    EnterInitializationModeFn = (fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Float64);
    /// `fmi3ExitInitializationMode`, `fmi3EnterEventMode`, `fmi3Terminate`, `fmi3Reset`,
    /// `fmi3EnterConfigurationMode`, `fmi3ExitConfigurationMode`, `fmi3EvaluateDiscreteStates`,
    /// `fmi3EnterContinuousTimeMode`, `fmi3EnterStepMode`.
    InstanceFn = ();
    /// The typed getters but Binary: `(instance, vr[], nvr, values[], nValues)`.
    GetFn<T> = (*const fmi3ValueReference, usize, *mut T, usize);
    SetFn<T> = (*const fmi3ValueReference, usize, *const T, usize);
    GetBinaryFn = (*const fmi3ValueReference, usize, *mut usize, *mut fmi3Binary, usize);
    SetBinaryFn = (*const fmi3ValueReference, usize, *const usize, *const fmi3Binary, usize);
    GetClockFn = (*const fmi3ValueReference, usize, *mut fmi3Clock);
    SetClockFn = (*const fmi3ValueReference, usize, *const fmi3Clock);
    GetNumberOfVariableDependenciesFn = (fmi3ValueReference, *mut usize);
    GetVariableDependenciesFn = (
        fmi3ValueReference,
        *mut usize,
        *mut fmi3ValueReference,
        *mut usize,
        *mut fmi3DependencyKind,
        usize,
    );
    GetFmuStateFn = (*mut fmi3FMUState);
    SetFmuStateFn = (fmi3FMUState);
    FreeFmuStateFn = (*mut fmi3FMUState);
    SerializedFmuStateSizeFn = (fmi3FMUState, *mut usize);
    SerializeFmuStateFn = (fmi3FMUState, *mut fmi3Byte, usize);
    DeserializeFmuStateFn = (*const fmi3Byte, usize, *mut fmi3FMUState);
    /// `fmi3GetDirectionalDerivative`, `fmi3GetAdjointDerivative`.
    DerivativeFn = (
        *const fmi3ValueReference,
        usize,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
        usize,
        *mut fmi3Float64,
        usize,
    );
    GetIntervalDecimalFn = (*const fmi3ValueReference, usize, *mut fmi3Float64, *mut fmi3IntervalQualifier);
    GetIntervalFractionFn = (
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt64,
        *mut fmi3UInt64,
        *mut fmi3IntervalQualifier,
    );
    GetShiftDecimalFn = (*const fmi3ValueReference, usize, *mut fmi3Float64);
    GetShiftFractionFn = (*const fmi3ValueReference, usize, *mut fmi3UInt64, *mut fmi3UInt64);
    /// `fmi3SetIntervalDecimal`, `fmi3SetShiftDecimal`.
    SetDecimalFn = (*const fmi3ValueReference, usize, *const fmi3Float64);
    /// `fmi3SetIntervalFraction`, `fmi3SetShiftFraction`.
    SetFractionFn = (*const fmi3ValueReference, usize, *const fmi3UInt64, *const fmi3UInt64);
    UpdateDiscreteStatesFn = (
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    );
    CompletedIntegratorStepFn = (fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean);
    SetTimeFn = (fmi3Float64);
    SetContinuousStatesFn = (*const fmi3Float64, usize);
    /// `fmi3GetContinuousStateDerivatives`, `fmi3GetEventIndicators`, `fmi3GetContinuousStates`,
    /// `fmi3GetNominalsOfContinuousStates`.
    GetArrayFn = (*mut fmi3Float64, usize);
    /// `fmi3GetNumberOfEventIndicators`, `fmi3GetNumberOfContinuousStates`.
    GetCountFn = (*mut usize);
    GetOutputDerivativesFn = (*const fmi3ValueReference, usize, *const fmi3Int32, *mut fmi3Float64, usize);
    DoStepFn = (
        fmi3Float64,
        fmi3Float64,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    );
    ActivateModelPartitionFn = (fmi3ValueReference, fmi3Float64);
}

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

function_table! {
    /// Every FMI 3.0 function (all 75 of `fmi3FunctionTypes.h`), resolved from one loaded binary
    /// (FMI 3.0 requires a binary to export all of them, whatever it supports).
    pub struct Api3;
    /// Resolves every function. The library must stay loaded for as long as the table is used.
    ///
    /// # Safety
    /// `library` is an FMI 3.0 binary: each symbol it exports under an FMI 3.0 name has the
    /// standard's signature.
    resolve {
        get_version: GetVersionFn = "fmi3GetVersion",
        set_debug_logging: SetDebugLoggingFn = "fmi3SetDebugLogging",
        instantiate_model_exchange: InstantiateModelExchangeFn = "fmi3InstantiateModelExchange",
        instantiate_co_simulation: InstantiateCoSimulationFn = "fmi3InstantiateCoSimulation",
        instantiate_scheduled_execution: InstantiateScheduledExecutionFn = "fmi3InstantiateScheduledExecution",
        free_instance: FreeInstanceFn = "fmi3FreeInstance",
        enter_initialization_mode: EnterInitializationModeFn = "fmi3EnterInitializationMode",
        exit_initialization_mode: InstanceFn = "fmi3ExitInitializationMode",
        enter_event_mode: InstanceFn = "fmi3EnterEventMode",
        terminate: InstanceFn = "fmi3Terminate",
        reset: InstanceFn = "fmi3Reset",
        get_float32: GetFn<fmi3Float32> = "fmi3GetFloat32",
        get_float64: GetFn<fmi3Float64> = "fmi3GetFloat64",
        get_int8: GetFn<fmi3Int8> = "fmi3GetInt8",
        get_uint8: GetFn<fmi3UInt8> = "fmi3GetUInt8",
        get_int16: GetFn<fmi3Int16> = "fmi3GetInt16",
        get_uint16: GetFn<fmi3UInt16> = "fmi3GetUInt16",
        get_int32: GetFn<fmi3Int32> = "fmi3GetInt32",
        get_uint32: GetFn<fmi3UInt32> = "fmi3GetUInt32",
        get_int64: GetFn<fmi3Int64> = "fmi3GetInt64",
        get_uint64: GetFn<fmi3UInt64> = "fmi3GetUInt64",
        get_boolean: GetFn<fmi3Boolean> = "fmi3GetBoolean",
        get_string: GetFn<fmi3String> = "fmi3GetString",
        get_binary: GetBinaryFn = "fmi3GetBinary",
        get_clock: GetClockFn = "fmi3GetClock",
        set_float32: SetFn<fmi3Float32> = "fmi3SetFloat32",
        set_float64: SetFn<fmi3Float64> = "fmi3SetFloat64",
        set_int8: SetFn<fmi3Int8> = "fmi3SetInt8",
        set_uint8: SetFn<fmi3UInt8> = "fmi3SetUInt8",
        set_int16: SetFn<fmi3Int16> = "fmi3SetInt16",
        set_uint16: SetFn<fmi3UInt16> = "fmi3SetUInt16",
        set_int32: SetFn<fmi3Int32> = "fmi3SetInt32",
        set_uint32: SetFn<fmi3UInt32> = "fmi3SetUInt32",
        set_int64: SetFn<fmi3Int64> = "fmi3SetInt64",
        set_uint64: SetFn<fmi3UInt64> = "fmi3SetUInt64",
        set_boolean: SetFn<fmi3Boolean> = "fmi3SetBoolean",
        set_string: SetFn<fmi3String> = "fmi3SetString",
        set_binary: SetBinaryFn = "fmi3SetBinary",
        set_clock: SetClockFn = "fmi3SetClock",
        get_number_of_variable_dependencies: GetNumberOfVariableDependenciesFn = "fmi3GetNumberOfVariableDependencies",
        get_variable_dependencies: GetVariableDependenciesFn = "fmi3GetVariableDependencies",
        get_fmu_state: GetFmuStateFn = "fmi3GetFMUState",
        set_fmu_state: SetFmuStateFn = "fmi3SetFMUState",
        free_fmu_state: FreeFmuStateFn = "fmi3FreeFMUState",
        serialized_fmu_state_size: SerializedFmuStateSizeFn = "fmi3SerializedFMUStateSize",
        serialize_fmu_state: SerializeFmuStateFn = "fmi3SerializeFMUState",
        deserialize_fmu_state: DeserializeFmuStateFn = "fmi3DeserializeFMUState",
        get_directional_derivative: DerivativeFn = "fmi3GetDirectionalDerivative",
        get_adjoint_derivative: DerivativeFn = "fmi3GetAdjointDerivative",
        enter_configuration_mode: InstanceFn = "fmi3EnterConfigurationMode",
        exit_configuration_mode: InstanceFn = "fmi3ExitConfigurationMode",
        get_interval_decimal: GetIntervalDecimalFn = "fmi3GetIntervalDecimal",
        get_interval_fraction: GetIntervalFractionFn = "fmi3GetIntervalFraction",
        get_shift_decimal: GetShiftDecimalFn = "fmi3GetShiftDecimal",
        get_shift_fraction: GetShiftFractionFn = "fmi3GetShiftFraction",
        set_interval_decimal: SetDecimalFn = "fmi3SetIntervalDecimal",
        set_interval_fraction: SetFractionFn = "fmi3SetIntervalFraction",
        set_shift_decimal: SetDecimalFn = "fmi3SetShiftDecimal",
        set_shift_fraction: SetFractionFn = "fmi3SetShiftFraction",
        evaluate_discrete_states: InstanceFn = "fmi3EvaluateDiscreteStates",
        update_discrete_states: UpdateDiscreteStatesFn = "fmi3UpdateDiscreteStates",
        enter_continuous_time_mode: InstanceFn = "fmi3EnterContinuousTimeMode",
        completed_integrator_step: CompletedIntegratorStepFn = "fmi3CompletedIntegratorStep",
        set_time: SetTimeFn = "fmi3SetTime",
        set_continuous_states: SetContinuousStatesFn = "fmi3SetContinuousStates",
        get_continuous_state_derivatives: GetArrayFn = "fmi3GetContinuousStateDerivatives",
        get_event_indicators: GetArrayFn = "fmi3GetEventIndicators",
        get_continuous_states: GetArrayFn = "fmi3GetContinuousStates",
        get_nominals_of_continuous_states: GetArrayFn = "fmi3GetNominalsOfContinuousStates",
        get_number_of_event_indicators: GetCountFn = "fmi3GetNumberOfEventIndicators",
        get_number_of_continuous_states: GetCountFn = "fmi3GetNumberOfContinuousStates",
        enter_step_mode: InstanceFn = "fmi3EnterStepMode",
        get_output_derivatives: GetOutputDerivativesFn = "fmi3GetOutputDerivatives",
        do_step: DoStepFn = "fmi3DoStep",
        activate_model_partition: ActivateModelPartitionFn = "fmi3ActivateModelPartition",
    }
}

