//! Voice-coil-motor active suspension: plant, controllers, scenarios and metrics.
#![forbid(unsafe_code)]
