//! FMI 3.0 (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`).

use core::ffi::{c_char, c_double, c_float, c_int, c_void};

/// An instance, as the importer holds it.
pub type fmi3Instance = *mut c_void;
/// The importer's pointer, handed back to its callbacks untouched.
pub type fmi3InstanceEnvironment = *mut c_void;
/// An FMU state handle.
pub type fmi3FMUState = *mut c_void;
/// A value reference.
pub type fmi3ValueReference = u32;
/// `fmi3Float32` (`float`).
pub type fmi3Float32 = c_float;
/// `fmi3Float64` (`double`).
pub type fmi3Float64 = c_double;
/// `fmi3Int8`.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`.
pub type fmi3Int32 = i32;
/// `fmi3UInt32`.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`.
pub type fmi3UInt64 = u64;
/// C99 `bool` (one byte on every FMI platform). An FMU reading arrays of it from an importer
/// should read bytes (any non-zero true), so that an out-of-range byte never becomes an invalid
/// Rust `bool`.
pub type fmi3Boolean = bool;
/// `fmi3Char`.
pub type fmi3Char = c_char;
/// A NUL-terminated string.
pub type fmi3String = *const fmi3Char;
/// A byte of a serialized FMU state or of a Binary value.
pub type fmi3Byte = u8;
/// A Binary value.
pub type fmi3Binary = *const fmi3Byte;
/// A clock's activation flag, C99 `bool`: `fmi3ClockActive` = true, `fmi3ClockInactive` = false.
pub type fmi3Clock = bool;

/// `fmi3Status` (an enum).
pub type fmi3Status = c_int;
/// The call succeeded.
pub const fmi3OK: fmi3Status = 0;
/// Succeeded with a warning.
pub const fmi3Warning: fmi3Status = 1;
/// The call did nothing.
pub const fmi3Discard: fmi3Status = 2;
/// The call failed; the logger says why.
pub const fmi3Error: fmi3Status = 3;
/// Every instance is unusable.
pub const fmi3Fatal: fmi3Status = 4;

/// A kind of dependency (`fmi3GetVariableDependencies`; an enum).
pub type fmi3DependencyKind = c_int;
/// What `fmi3GetInterval*` says about a clock's interval (an enum).
pub type fmi3IntervalQualifier = c_int;
/// The interval is not yet known.
pub const fmi3IntervalNotYetKnown: fmi3IntervalQualifier = 0;
/// The interval is unchanged since the last call.
pub const fmi3IntervalUnchanged: fmi3IntervalQualifier = 1;
/// The interval is known and given.
pub const fmi3IntervalChanged: fmi3IntervalQualifier = 2;

/// `(instanceEnvironment, status, category, message)`: not variadic, unlike FMI 2.0's.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// Co-Simulation's intermediate update callback.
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
/// Scheduled Execution: tells the importer an output clock ticked.
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// Scheduled Execution: enters a critical section.
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// Scheduled Execution: leaves it.
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
