//! The FMI C types and constants under their official names, transcribed once from the
//! standard's headers: [`fmi2`] from `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h`, [`fmi3`]
//! from `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`. The layer (`fmi_export`) exports its
//! functions in these types and the test importer (`fmi_host`) calls FMUs through them, as C
//! code on both sides includes the same headers. Whether the transcription matches the headers
//! is checked by C compilers: the layer's generated header includes the official ones instead
//! of these (`fmu/export/tests/c/check_signatures.c`), and the C hosts and fmpy call the FMUs
//! through their own declarations.
//!
//! C enums cross the ABI as `int` here, not as Rust enums: a value outside the enum is a number
//! to reject, never undefined behaviour.
#![no_std]
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub mod fmi2;
pub mod fmi3;
