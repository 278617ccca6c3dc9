//! Voice-coil-motor active suspension: plant, controllers, scenarios and metrics.
#![forbid(unsafe_code)]

pub mod adrc;
pub mod control;
pub mod ladrc;
pub mod metrics;
pub mod plant;
pub mod road;
pub mod sampling;
pub mod simulate;
