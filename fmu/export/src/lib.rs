//! # fmi_export: the FMI layer, written once: FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange
//!
//! An FMU crate declares a variable table and implements [`Model`]; one line,
//! `fmi_export::export_fmu!(MyModel);`, turns it into an FMU binary exporting every FMI 2.0
//! common, co-simulation and model-exchange function and every FMI 3.0 function (FMI 3.0 gets
//! Co-Simulation with and without event mode, Model Exchange, and Scheduled Execution for a
//! slave with a [`Model::SAMPLE_CLOCK`]; configuration mode and the other optional parts return
//! `fmi3Error` with a message).
//! [`model_description`] and [`model_description_fmi3`] write the matching `modelDescription.xml`
//! of each standard (FMI 3.0 in two forms, [`Fmi3Variant`]: without the clock, which every
//! importer reads, and with Scheduled Execution); [`guid`] and [`instantiation_token`] tie
//! binary and XML together. The core indexes the variable table from 0; each face translates
//! its standard's value references (FMI 2.0: the index; FMI 3.0: the 1-based position in
//! `<ModelVariables>`, so the index plus one, then `time` and the clock). Both
//! faces (`ffi::export`, `ffi::fmi3`) are thin: they convert arguments and call the same core,
//! which names functions by the standard of the instance (`calls::Standard`). A slave offers Model Exchange by setting
//! [`Model::MODEL_EXCHANGE`] and, if it has continuous states, naming them in
//! [`Model::CONTINUOUS_STATES`] with the methods that read, set and differentiate them.
//!
//! Layout: `calls` (both state machines as data), `instance` (the entry guard every call goes
//! through, variable access), `model_exchange` (what only Model Exchange has), `fmu_state`,
//! `logging`, `describe` (the XML), `ffi` (all `unsafe`: the C exports of both interfaces;
//! `ffi::hot`, the three calls on every communication point's path, compiled for the slave type).
//!
//! ```
//! #![forbid(unsafe_code)]
//! use fmi_export::{Causality::*, DefaultExperiment, ModelError, Model, Var};
//!
//! pub struct Gain { k: f64, u: f64, y: f64 }
//!
//! type V = Var<Gain>; // `V::real`: a closure inside a method chain cannot see the element type
//!
//! static VARS: [V; 3] = [
//!     V::real("u", Input, |s| s.u).set_real(|s, v| s.u = v).unit("m").describe("input"),
//!     V::real("y", Output, |s| s.y).unit("m").describe("output"),
//!     V::real("k", Parameter, |s| s.k).set_real(|s, v| s.k = v).unit("1"),
//! ];
//!
//! impl Model for Gain {
//!     const MODEL_NAME: &'static str = "Gain";
//!     const DESCRIPTION: &'static str = "y = k u, sampled";
//!     const DEFAULT_EXPERIMENT: DefaultExperiment =
//!         DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: Some(0.01), tolerance: None };
//!     const VARIABLES: &'static [Var<Self>] = &VARS;
//!     fn new() -> Self { Gain { k: 2.0, u: 0.0, y: 0.0 } }
//!     fn exit_initialization(&mut self, _start: f64) -> Result<(), ModelError> { Ok(()) }
//!     fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), ModelError> {
//!         self.y = self.k * self.u;
//!         Ok(())
//!     }
//!     // What fmi2GetFMUstate saves besides the variables: here the output of the last step.
//!     fn state_fields(&mut self, fields: &mut fmi_export::StateFields<'_>) {
//!         fields.real("y", &mut self.y);
//!     }
//! }
//!
//! fmi_export::export_fmu!(Gain);
//! # fn main() { assert!(fmi_export::model_description::<Gain>("doc").contains("modelName=\"Gain\"")); }
//! ```
//!
#![doc = include_str!("../docs/guide.md")]
//!
//! ## Boundary conventions (what an importer can rely on)
//! - **NULL**: a NULL `fmi2Component` returns `fmi2Error` (void functions do nothing). NULL
//!   `vr`/`value` arrays are accepted only when `nvr == 0`. `fmi2Instantiate` returns NULL if
//!   `functions` or `functions->logger` is NULL (silently: there is no one to tell), or, with a
//!   logged message, if `instanceName`/`fmuGUID` is NULL or the name empty, `fmuType` is
//!   neither interface (or `fmi2ModelExchange` for a co-simulation-only slave), or the GUID
//!   differs from the one in modelDescription.xml. A function of the other interface (`fmi2DoStep`
//!   on a Model Exchange instance) is an error with a message, as an illegal call is.
//! - **Panics** never cross the C boundary: every exported body runs under `catch_unwind`. A
//!   panic is logged (category `logStatusError`), the instance enters state Error, and the call
//!   returns `fmi2Error` (NULL for `fmi2Instantiate`). Requires `panic = "unwind"`.
//! - **Statuses**: `fmi2OK` on success; `fmi2Error` for an illegal call sequence
//!   ("fmi2DoStep: Illegal call sequence (state Instantiated)."), a bad value reference, a
//!   non-finite Real (set, or read outside state Error from a model that overflowed), a value
//!   outside the variable's declared `min`/`max` (at set, and in a restored state), setting a
//!   variable that may not be set, a bad `doStep` time argument or an
//!   unsupported optional function: these change nothing, the importer may correct and retry.
//!   A [`ModelError`] from the model (or a panic) also returns `fmi2Error` but leaves the
//!   instance in state Error, where only `fmi2Reset`, `fmi2FreeInstance`, `fmi2SetDebugLogging`,
//!   the getters and the FMU-state functions other than `fmi2GetFMUstate` are allowed (so
//!   `fmi2SetFMUstate` can return to a state saved before). `fmi2Discard` only from the status
//!   queries that have nothing to report. Never `fmi2Warning`, `fmi2Fatal` or `fmi2Pending`.
//! - **Logging**: the callbacks struct is copied at instantiate; `componentEnvironment` and the
//!   copied `instanceName` are passed back on every call; messages are formatted in Rust and
//!   passed as the argument of a `"%s"` format, so `%` in a message is harmless. Messages are
//!   formatted on the stack, so reporting a rejected call allocates nothing; one longer than
//!   508 bytes is cut at a character boundary and ends in "..." (at most 511). Categories:
//!   `logStatusError` (always sent; the importer filters), `logStatusWarning`, `logCalls`, and
//!   `logAll` as a shorthand in `fmi2SetDebugLogging`; unknown categories → `fmi2Error`.
//! - **Threads**: instances are independent (`canBeInstantiatedOnlyOncePerProcess="false"`);
//!   one instance must not be called concurrently, as FMI 2.0 requires.
//! - **FMI 3.0** follows the same conventions under its own names, except: the
//!   `fmi3Instantiate*` functions also refuse an instance name of blanks only, and accept a NULL
//!   `logMessage` (nothing is then logged); the logger receives the message itself (FMI 3.0's is
//!   not variadic); the get and set functions of types the model has no variable of accept only
//!   an empty call; `fmi3Discard` is never returned.
//!
//! All `unsafe` code is in the `ffi` module.
#![deny(unsafe_code, clippy::undocumented_unsafe_blocks)]
#![warn(missing_docs)]

mod calls;
mod describe;
mod describe3;
mod fast_access;
#[allow(unsafe_code)]
pub mod ffi;
pub mod fmu_state;
pub mod generated;
mod instance;
mod logging;
mod model;
mod model_exchange;
mod numeric_types;
mod var;
mod vr_access;

pub use describe::model_description;
pub use describe3::{
    Fmi3Variant, clock_value_reference, model_description_fmi3, model_description_fmi3_variant, time_value_reference,
};
pub use fmu_state::StateFields;
pub use model::{
    DefaultExperiment, Model, ModelError, SampleClock, guid, instantiation_token, scheduled_instantiation_token,
};
pub use var::{
    Causality, Dimension, Elements, EnumerationItem, EnumerationType, Initial, SetElements, Var, VarType, Variability,
};

/// Items `export_fmu!` expands to; not a stable API.
#[doc(hidden)]
pub mod __private {
    pub use crate::ffi::hot::HotCalls;
    pub use crate::instance::{Factory, FactoryOf};
}

/// Makes slave type `$t` the model behind this binary's FMI functions.
///
/// Defines the link-time hooks the exported C functions of this crate call: the factory
/// `__fmi_export_factory_v1`, and `__FMI2_SLAVE_HOT_CALLS_V1`, the hot-path calls compiled for
/// `$t` (`ffi::hot`); use it exactly once per FMU (cdylib) crate, at the crate root. Works
/// under `#![forbid(unsafe_code)]` because the `#[unsafe(no_mangle)]` comes from this macro.
///
/// It also defines `pub type __FmiExportModel = $t;` (hidden from the docs) where it is
/// invoked: at the crate root, `<crate>::__FmiExportModel` names the crate's model for tools
/// that know the crate but not its model, such as the fuzzer (`cargo xtask fuzz`).
#[macro_export]
macro_rules! export_fmu {
    ($t:ty) => {
        /// The model this crate exports (for tools: `cargo xtask fuzz`).
        #[doc(hidden)]
        #[allow(private_interfaces)] // a crate's model type need not be public
        pub type __FmiExportModel = $t;

        #[doc(hidden)]
        #[unsafe(no_mangle)]
        pub fn __fmi_export_factory_v1() -> &'static dyn $crate::__private::Factory {
            static FACTORY: $crate::__private::FactoryOf<$t> = $crate::__private::FactoryOf::NEW;
            &FACTORY
        }

        #[doc(hidden)]
        #[unsafe(no_mangle)]
        pub static __FMI2_SLAVE_HOT_CALLS_V1: $crate::__private::HotCalls = $crate::__private::HotCalls::of::<$t>();
    };
}
