//! The C ABI: the only module of the crate with `unsafe` code.
//!
//! Names follow the FMI C API, hence the style allowances.
//!
//! `types` mirrors `fmi2TypesPlatform.h`/`fmi2FunctionTypes.h`, `boundary` turns raw pointers
//! into references and panics into statuses, `export` holds the exported functions, `hot` the
//! three on every communication point's path, compiled for the FMU's slave type.

#![allow(non_snake_case, non_camel_case_types, non_upper_case_globals)]

pub mod boundary;
pub mod export;
pub mod fmi3;
mod fmu_state_calls;
pub mod hot;
pub mod model_exchange;
#[cfg(feature = "testing")]
pub mod testing;
pub mod types;

pub use export::*;
pub use model_exchange::*;
pub use types::*;

// The crate's own unit tests link the exports, so they need the hook too.
#[cfg(test)]
crate::export_fmu!(crate::ffi::testing::Toy);
