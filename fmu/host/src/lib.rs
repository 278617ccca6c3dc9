//! # fmi_host: an independent FMI 2.0 and FMI 3.0 importer for testing FMUs
//!
//! Loads `.fmu` files as black boxes, the way third-party tools do: unzips them, reads
//! `modelDescription.xml` with `quick-xml`, `dlopen`s `binaries/linux64/<id>.so` and calls the
//! standard's C functions through its own declarations of the FMI 2.0 types ([`ffi`]). It does
//! not depend on the FMUs' crates or their FMI layer; the FMI 2.0.4 co-simulation
//! calling-sequence table it checks against is written here from the standard ([`standard`]).
//!
//! - Standard-neutral: [`loader`] (unzip, `dlopen`, symbol lookup, the macros that declare a
//!   standard's function table and call an instance's functions), [`recorder`] (statuses and
//!   logged messages), [`pointers`] (the pointer arguments of a call), [`fuzz_driver`] (a
//!   thread per FMU under a hang watchdog, the fuzzers' settings and statistics),
//!   [`model_description`] (the XML walk and what both model descriptions share), [`mutate`],
//!   [`rng`].
//! - [`matrix`]: every function in every state, and a table of bad inputs; [`matrix_me`] the
//!   Model Exchange matrices; [`matrix_report`] the markdown of both (`docs/boundary.md`).
//! - [`fuzz`]: random call sequences with random arguments, checked call by call.
//! - [`matrix3`]: the same for FMI 3.0 FMUs ([`md3`], [`standard3`] written from the
//!   FMI 3.0.2 standard, [`ffi3`], [`fmu3`], [`drive3`]).
//!
//! All `unsafe` code is in [`loader`], [`ffi`], [`fmu`], [`ffi3`] and [`fmu3`]. Without the
//! default feature `loader`, only the FMI 2.0 state table ([`standard`]) is built.

/// The modules that load and drive FMUs, built with the feature `loader` only.
macro_rules! loader_modules {
    ($($module:ident),+ $(,)?) => {
        $(
            #[cfg(feature = "loader")]
            pub mod $module;
        )+
    };
}

loader_modules!(
    drive,
    drive3,
    ffi,
    ffi3,
    fmu,
    fmu3,
    fuzz,
    fuzz3,
    fuzz_driver,
    matrix,
    matrix3,
    matrix_me,
    matrix_report,
    md,
    md3,
    model_description,
    loader,
    pointers,
    recorder,
    mutate,
    rng
);
pub mod standard;
#[cfg(feature = "loader")]
pub mod standard3;

#[cfg(feature = "loader")]
pub use fmu::{Fmu, Instance};
#[cfg(feature = "loader")]
pub use recorder::{Message, Status};
