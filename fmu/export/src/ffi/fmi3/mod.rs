//! The FMI 3.0 C face: `types` mirrors the FMI 3.0 headers, `export` holds every FMI 3.0
//! function. It shares the boundary (`super::boundary`: pointers, panics, the instance handle)
//! and the whole safe core with the FMI 2.0 face.

pub mod export;
pub mod types;

pub use export::*;
pub use types::*;
