//! The FMI 3.0 C types under their official names, from [`fmi_types::fmi3`]. Like the FMI 2.0
//! ones, `cbindgen.toml` keeps them out of the generated header, which includes the official
//! headers instead.
//!
//! How the layer uses them: an [`fmi3Instance`] points to the layer's boxed instance, an
//! [`fmi3FMUState`] is looked up before any use as [`crate::ffi::fmi2FMUstate`] is, and an
//! [`fmi3ValueReference`] is the variable's 1-based position in `<ModelVariables>` (the FMI 2.0
//! one plus one), then `time`, then the clock. Arrays of [`fmi3Boolean`] from the importer are
//! read as bytes. The layer never returns [`fmi3Warning`] or [`fmi3Fatal`], and refuses
//! `fmi3GetVariableDependencies` and the clocks of a model that has none.

pub use fmi_types::fmi3::*;
