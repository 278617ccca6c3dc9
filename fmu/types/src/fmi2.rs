//! FMI 2.0 (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`).

use core::ffi::{c_char, c_double, c_int, c_uint, c_void};

/// An instance, as the importer holds it.
pub type fmi2Component = *mut c_void;
/// The importer's pointer, handed back to its logger untouched.
pub type fmi2ComponentEnvironment = *mut c_void;
/// An FMU state handle.
pub type fmi2FMUstate = *mut c_void;
/// A value reference.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real` (`double`).
pub type fmi2Real = c_double;
/// `fmi2Integer` (`int`).
pub type fmi2Integer = c_int;
/// `fmi2Boolean` (`int`: 0 false, any other value true).
pub type fmi2Boolean = c_int;
/// `fmi2Char`.
pub type fmi2Char = c_char;
/// A NUL-terminated string.
pub type fmi2String = *const fmi2Char;
/// A byte of a serialized FMU state.
pub type fmi2Byte = c_char;

/// `fmi2Status` (an enum).
pub type fmi2Status = c_int;
/// The call succeeded.
pub const fmi2OK: fmi2Status = 0;
/// Succeeded with a warning.
pub const fmi2Warning: fmi2Status = 1;
/// The call did nothing.
pub const fmi2Discard: fmi2Status = 2;
/// The call failed; the logger says why.
pub const fmi2Error: fmi2Status = 3;
/// Every instance is unusable.
pub const fmi2Fatal: fmi2Status = 4;
/// An asynchronous step is running.
pub const fmi2Pending: fmi2Status = 5;

/// The interface asked for at `fmi2Instantiate` (an enum).
pub type fmi2Type = c_int;
/// Model Exchange.
pub const fmi2ModelExchange: fmi2Type = 0;
/// Co-Simulation.
pub const fmi2CoSimulation: fmi2Type = 1;

/// What an `fmi2Get*Status` call asks for (an enum).
pub type fmi2StatusKind = c_int;
/// The status of an asynchronous `fmi2DoStep`.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// The progress text of a pending step.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// The time the last step reached (`fmi2GetRealStatus`).
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// Whether the slave wants the simulation stopped (`fmi2GetBooleanStatus`).
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// The importer's logger: `(env, instanceName, status, category, message, ...)`, C-variadic.
pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;
/// The importer's allocator.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// The importer's deallocator.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// The callback of an asynchronous step.
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// The callbacks passed to `fmi2Instantiate`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// Receives every message.
    pub logger: fmi2CallbackLogger,
    /// Allocates memory for the FMU.
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Frees what `allocateMemory` gave.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Called when an asynchronous step ends.
    pub stepFinished: fmi2StepFinished,
    /// Passed back as the logger's first argument.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// What `fmi2NewDiscreteStates` fills in.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct fmi2EventInfo {
    /// Another `fmi2NewDiscreteStates` is needed.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The model asks to stop.
    pub terminateSimulation: fmi2Boolean,
    /// The nominals of the continuous states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// A continuous state changed at the event.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` is a time event.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The next time event, if defined.
    pub nextEventTime: fmi2Real,
}
