//! The controllers as firmware: what the microcontroller program (`src/main.rs`) and the host
//! that checks it (`firmware/check`) share. `no_std`, no allocation, no I/O.
//!
//! A run is one controller, in one precision, replaying a recorded measurement sequence:
//!
//! - the input is a [`Header`] ([`HEADER_BYTES`]) and then, per sample, the setpoint and the
//!   measured displacement ([`INPUT_BYTES`], two little-endian f64);
//! - the output is, per sample, the command and the SysTick ticks the sample took
//!   ([`OUTPUT_BYTES`]), then a [`Trailer`] (the stack's high-water mark and the counter's
//!   calibration).
//!
//! The controllers are built as the FMUs build them with only `sample_time` (and the voltage
//! limit) set, so the firmware's commands can be compared with the FMUs' sample by sample.

#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]

use vcm_adrc::adrc::{Adrc, AdrcParams};
use vcm_adrc::control::{Controller, Pid, PidParams};
use vcm_adrc::ladrc::{Ladrc, LadrcParams};
use vcm_adrc::plant::ParamError;

/// The input's first four bytes.
pub const MAGIC: [u8; 4] = *b"VCMF";
/// The protocol's version, the input's fifth byte.
pub const VERSION: u8 = 1;
/// Bytes of the input's header.
pub const HEADER_BYTES: usize = 32;
/// Bytes of one input sample: setpoint \[m\], measured displacement \[m\].
pub const INPUT_BYTES: usize = 16;
/// Bytes of one output sample: command \[V\] (f64), SysTick ticks of the sample (u32), 4 zero bytes.
pub const OUTPUT_BYTES: usize = 16;
/// Bytes of the output's trailer.
pub const TRAILER_BYTES: usize = 16;

/// The controllers the firmware carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Han's ADRC with Table 3's parameters (the `AdrcController` FMU).
    Adrc = 0,
    /// The paper's PID (the `PidController` FMU).
    Pid = 1,
    /// Gao's linear ADRC with the library's defaults (no FMU).
    Ladrc = 2,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Kind::Adrc, Kind::Pid, Kind::Ladrc];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Adrc => "ADRC",
            Kind::Pid => "PID",
            Kind::Ladrc => "LADRC",
        }
    }

    fn from_code(code: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|k| *k as u8 == code)
    }
}

/// The arithmetic the controller computes in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// f32: the Cortex-M4F's FPU.
    Single = 32,
    /// f64: in software on a Cortex-M4F (its FPU is single precision), as the FMUs compute.
    Double = 64,
}

impl Precision {
    pub const ALL: [Precision; 2] = [Precision::Double, Precision::Single];

    pub fn name(self) -> &'static str {
        match self {
            Precision::Single => "f32",
            Precision::Double => "f64",
        }
    }

    fn from_code(code: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|p| *p as u8 == code)
    }
}

/// What a run replays: which controller, its precision and its settings, and how many samples
/// follow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Header {
    pub kind: Kind,
    pub precision: Precision,
    pub samples: u32,
    /// \[s\]
    pub sample_time: f64,
    /// \[V\], `None` for unsaturated.
    pub voltage_limit: Option<f64>,
}

/// Why an input cannot be replayed.
#[derive(Clone, Debug, PartialEq)]
pub enum InputError {
    /// Not this protocol, or another version of it.
    NotAnInput,
    /// A controller or precision code this firmware does not know.
    UnknownCode(u8),
    /// A controller parameter the library rejects (e.g. a sample time that is not > 0).
    Param(ParamError),
}

impl Header {
    pub fn to_bytes(&self) -> [u8; HEADER_BYTES] {
        let mut b = [0u8; HEADER_BYTES];
        b[..4].copy_from_slice(&MAGIC);
        (b[4], b[5], b[6]) = (VERSION, self.kind as u8, self.precision as u8);
        b[8..12].copy_from_slice(&self.samples.to_le_bytes());
        b[16..24].copy_from_slice(&self.sample_time.to_le_bytes());
        b[24..32].copy_from_slice(&self.voltage_limit.unwrap_or(f64::NAN).to_le_bytes());
        b
    }

    pub fn parse(b: &[u8; HEADER_BYTES]) -> Result<Self, InputError> {
        if b[..4] != MAGIC || b[4] != VERSION {
            return Err(InputError::NotAnInput);
        }
        let limit = f64_at(b, 24);
        Ok(Self {
            kind: Kind::from_code(b[5]).ok_or(InputError::UnknownCode(b[5]))?,
            precision: Precision::from_code(b[6]).ok_or(InputError::UnknownCode(b[6]))?,
            samples: u32::from_le_bytes([b[8], b[9], b[10], b[11]]),
            sample_time: f64_at(b, 16),
            voltage_limit: (!limit.is_nan()).then_some(limit),
        })
    }
}

/// One input sample.
pub fn input_to_bytes(setpoint: f64, measurement: f64) -> [u8; INPUT_BYTES] {
    let mut b = [0u8; INPUT_BYTES];
    b[..8].copy_from_slice(&setpoint.to_le_bytes());
    b[8..].copy_from_slice(&measurement.to_le_bytes());
    b
}

/// (setpoint, measurement) of one input sample.
pub fn parse_input(b: &[u8; INPUT_BYTES]) -> (f64, f64) {
    (f64_at(b, 0), f64_at(b, 8))
}

/// One output sample.
pub fn output_to_bytes(command: f64, ticks: u32) -> [u8; OUTPUT_BYTES] {
    let mut b = [0u8; OUTPUT_BYTES];
    b[..8].copy_from_slice(&command.to_le_bytes());
    b[8..12].copy_from_slice(&ticks.to_le_bytes());
    b
}

/// (command, ticks) of one output sample.
pub fn parse_output(b: &[u8; OUTPUT_BYTES]) -> (f64, u32) {
    (f64_at(b, 0), u32::from_le_bytes([b[8], b[9], b[10], b[11]]))
}

/// What the firmware reports after the samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Trailer {
    /// The deepest the stack went during the run, below its top \[bytes\] (from a painted stack).
    pub stack_bytes: u32,
    /// The deepest it went below the sample loop's frame: the controller's stack \[bytes\].
    pub controller_stack_bytes: u32,
    /// SysTick ticks between two reads with nothing between them: the counter's own cost,
    /// subtracted from every sample's ticks.
    pub overhead_ticks: u32,
    /// Ticks of [`CALIBRATION_LOOPS`] turns of a two-instruction loop, less the overhead.
    pub calibration_ticks: u32,
}

/// Turns of the calibration loop (`subs; bne`: two instructions a turn).
pub const CALIBRATION_LOOPS: u32 = 10_000;

impl Trailer {
    pub fn to_bytes(&self) -> [u8; TRAILER_BYTES] {
        let mut b = [0u8; TRAILER_BYTES];
        b[..4].copy_from_slice(&self.stack_bytes.to_le_bytes());
        b[4..8].copy_from_slice(&self.controller_stack_bytes.to_le_bytes());
        b[8..12].copy_from_slice(&self.overhead_ticks.to_le_bytes());
        b[12..16].copy_from_slice(&self.calibration_ticks.to_le_bytes());
        b
    }

    pub fn parse(b: &[u8; TRAILER_BYTES]) -> Self {
        let u = |i: usize| u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        Self { stack_bytes: u(0), controller_stack_bytes: u(4), overhead_ticks: u(8), calibration_ticks: u(12) }
    }
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    let mut bytes = [0u8; 8];
    bytes.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(bytes)
}

/// One controller in one precision, built as the FMU (or, for the LADRC, the library's
/// `ControllerKind::build`) builds it.
#[derive(Debug)]
pub enum Firmware {
    AdrcDouble(Adrc<f64>),
    AdrcSingle(Adrc<f32>),
    PidDouble(Pid<f64>),
    PidSingle(Pid<f32>),
    LadrcDouble(Ladrc<f64>),
    LadrcSingle(Ladrc<f32>),
}

impl Firmware {
    pub fn new(header: &Header) -> Result<Self, InputError> {
        use Precision::{Double, Single};
        let (h, voltage_limit) = (header.sample_time, header.voltage_limit);
        if !(h.is_finite() && h > 0.0) {
            return Err(InputError::Param(ParamError { name: "sample_time", value: h, expected: "finite and > 0" }));
        }
        // The parameters are computed in f64 and rounded once to the controller's precision,
        // as the gains of a firmware are computed offline.
        let adrc = AdrcParams { voltage_limit, ..AdrcParams::for_sample_time(h) };
        let pid = PidParams { voltage_limit, ..PidParams::for_sample_time(h) };
        let ladrc = LadrcParams { voltage_limit, ..LadrcParams::default() };
        let built = match (header.kind, header.precision) {
            (Kind::Adrc, Double) => Adrc::new(adrc).map(Self::AdrcDouble),
            (Kind::Adrc, Single) => Adrc::<f32>::with_precision(adrc).map(Self::AdrcSingle),
            (Kind::Pid, Double) => Pid::new(pid).map(Self::PidDouble),
            (Kind::Pid, Single) => Pid::<f32>::with_precision(pid).map(Self::PidSingle),
            (Kind::Ladrc, Double) => Ladrc::new(ladrc).map(Self::LadrcDouble),
            (Kind::Ladrc, Single) => Ladrc::<f32>::with_precision(ladrc).map(Self::LadrcSingle),
        };
        built.map_err(InputError::Param)
    }

    /// The controller, behind the library's f64 interface (an f32 controller rounds the
    /// measurement to f32 on the way in, as it would read an ADC, and its command is exact in f64).
    pub fn controller(&mut self) -> &mut dyn Controller {
        match self {
            Self::AdrcDouble(c) => c,
            Self::AdrcSingle(c) => c,
            Self::PidDouble(c) => c,
            Self::PidSingle(c) => c,
            Self::LadrcDouble(c) => c,
            Self::LadrcSingle(c) => c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_round_trips_and_rejects_what_is_not_one() {
        for kind in Kind::ALL {
            for precision in Precision::ALL {
                for voltage_limit in [None, Some(24.0)] {
                    let h = Header { kind, precision, samples: 5001, sample_time: 1e-3, voltage_limit };
                    assert_eq!(Header::parse(&h.to_bytes()), Ok(h));
                }
            }
        }
        let good = Header {
            kind: Kind::Pid,
            precision: Precision::Single,
            samples: 1,
            sample_time: 1e-3,
            voltage_limit: None,
        }
        .to_bytes();
        let mut bad = good;
        bad[0] = b'X';
        assert_eq!(Header::parse(&bad), Err(InputError::NotAnInput));
        let mut bad = good;
        bad[5] = 7;
        assert_eq!(Header::parse(&bad), Err(InputError::UnknownCode(7)));
        let mut bad = good;
        bad[6] = 16;
        assert_eq!(Header::parse(&bad), Err(InputError::UnknownCode(16)));
    }

    #[test]
    fn samples_and_trailer_round_trip() {
        assert_eq!(parse_input(&input_to_bytes(0.02, -1.5e-7)), (0.02, -1.5e-7));
        assert_eq!(parse_output(&output_to_bytes(-63.4, 123_456)), (-63.4, 123_456));
        let t =
            Trailer { stack_bytes: 6000, controller_stack_bytes: 1234, overhead_ticks: 77, calibration_ticks: 512_000 };
        assert_eq!(Trailer::parse(&t.to_bytes()), t);
    }

    #[test]
    fn a_bad_sample_time_is_refused() {
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let header = Header {
                kind: Kind::Adrc,
                precision: Precision::Double,
                samples: 1,
                sample_time: h,
                voltage_limit: None,
            };
            assert!(matches!(Firmware::new(&header), Err(InputError::Param(_))), "h = {h}");
        }
    }
}
