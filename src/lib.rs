//! Voice-coil-motor active suspension (Pan, Luo, Wu, *Actuators* 2022, 11, 351): the
//! quarter-car plant with its motor ([`plant`]), Han's nonlinear ADRC ([`adrc`]), the PID
//! baseline and the passive reference ([`control`]), Gao's linear ADRC ([`ladrc`]), roads
//! ([`road`]), figures of merit ([`metrics`]), the native closed loop ([`simulate`]), the
//! sampling of a controller inside co-simulation steps ([`sampling`]) and the bench's
//! displacement measurement ([`sensor`]). Pure Rust: no FFI, no I/O of its own (the sweep
//! engines' loop, [`metrics::serve_cases`], reads and writes the streams its caller passes).
//!
//! Features: `std` (default) for hosts. Without it the crate is `no_std`, its float functions
//! from `libm` ([`math`]), for microcontrollers; `alloc` (part of `std`) adds what needs a
//! heap: the ISO 8608 random road, [`simulate`] and [`metrics`].
//!
//! ```
//! use vcm_adrc::metrics::Metrics;
//! use vcm_adrc::plant::PlantParams;
//! use vcm_adrc::simulate::{ControllerKind, Scenario, simulate};
//!
//! let h = 0.001;
//! let mut adrc = ControllerKind::Adrc.build(h, None)?;
//! let trace = simulate(&PlantParams::default(), adrc.as_mut(), &Scenario::bump(), h)?;
//! // The half-sine bump lifts the wheel by 20 mm; the body moves by less than half a millimetre.
//! assert!(Metrics::of(&trace).peak_body_displacement < 0.5e-3);
//! # Ok::<(), vcm_adrc::simulate::SimError>(())
//! ```
#![cfg_attr(not(any(feature = "std", test)), no_std)]
#![forbid(unsafe_code)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod adrc;
pub mod control;
pub mod ladrc;
pub mod limits;
pub mod math;
#[cfg(feature = "alloc")]
pub mod metrics;
pub mod plant;
pub mod road;
pub mod sampling;
pub mod sensor;
#[cfg(feature = "alloc")]
pub mod simulate;
