//! # fmu_fuzz: coverage-guided fuzz targets of the FMI layer, through one FMU's C boundary
//!
//! Three targets, each a function here so that the checked-in corpora replay as ordinary tests
//! on stable (`cargo test -p fmu_fuzz`); the binaries in `fuzz_targets/` only hand libFuzzer's
//! bytes to them (`cargo xtask fuzz`, nightly, AddressSanitizer on):
//!
//! - [`blob`]: `fmi2DeSerializeFMUstate` on arbitrary bytes, then `fmi2SetFMUstate`, reads and a
//!   step: the parser rejects or restores, and a rejected restore leaves the instance as it was;
//! - [`calls`]: call sequences decoded from the bytes (`arbitrary`), checked call by call
//!   against the FMI 2.0 co-simulation state table of `fmi_host` (written from the standard,
//!   not from this layer);
//! - [`get_set`]: the `fmi2Get*`/`fmi2Set*` functions with arbitrary value-reference arrays,
//!   values and NULLs: a rejected set changes nothing, an accepted one reads back.
//!
//! A failed check panics, and libFuzzer's panic hook turns any panic (one the layer would catch
//! at its boundary too) into a crash with the input saved.
//!
//! The FMU is chosen by a feature, exactly one: `plant` (the default), `adrc`, `pid`, `road`.
//! Each FMU crate exports the same C symbols, so one binary holds one FMU.

#![allow(non_upper_case_globals)] // the FMI names of its constants

pub mod blob;
pub mod calls;
pub mod get_set;
mod harness;

#[cfg(feature = "plant")]
pub type Fuzzed = vcm_quarter_car::VcmQuarterCar;
#[cfg(feature = "adrc")]
pub type Fuzzed = adrc_controller::AdrcController;
#[cfg(feature = "pid")]
pub type Fuzzed = pid_controller::PidController;
#[cfg(feature = "road")]
pub type Fuzzed = road_profile::RoadProfile;

const _: () = assert!(
    cfg!(feature = "plant") as u8
        + cfg!(feature = "adrc") as u8
        + cfg!(feature = "pid") as u8
        + cfg!(feature = "road") as u8
        == 1,
    "fmu_fuzz drives one FMU: enable exactly one of the features plant, adrc, pid, road"
);
