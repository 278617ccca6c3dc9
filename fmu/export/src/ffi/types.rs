//! The FMI 2.0 C types under their official names, from [`fmi_types::fmi2`] (one transcription
//! of the standard's headers, shared with the test importer). `cbindgen.toml` excludes them
//! from the generated header, which includes `fmi2FunctionTypes.h` instead, so the names resolve
//! to the official definitions and a C compiler can check our prototypes against them.
//!
//! How the layer uses them: an [`fmi2Component`] points to the layer's boxed, type-erased
//! instance; an [`fmi2FMUstate`] is looked up in the layer's store of live states before any
//! use, so a stale or made-up handle is an error, not undefined behaviour; an
//! [`fmi2ValueReference`] is the variable's index in [`crate::Model::VARIABLES`]. Of the
//! statuses the layer returns [`fmi2OK`], [`fmi2Error`] (with the reason logged) and
//! [`fmi2Discard`] (only a status query with nothing to report), never a warning, fatal or
//! pending. Of the callbacks only `logger` and `componentEnvironment` are used: the layer
//! allocates with Rust's allocator and its steps are synchronous.

pub use fmi_types::fmi2::*;
