//! The controllers as firmware: what the microcontroller program (`src/main.rs`) and the host
//! that checks it (`firmware/check`) share. `no_std` and no I/O; it allocates (the outputs, and
//! in closed loop the trace and the random road).
//!
//! A run is one controller, in one precision, either
//!
//! - replaying a recorded measurement sequence ([`Mode::Replay`]): the input is a [`Header`]
//!   ([`HEADER_BYTES`]) and then, per sample, the setpoint and the measured displacement
//!   ([`INPUT_BYTES`], two little-endian f64); or
//! - in closed loop with the library's plant on one of the paper's scenarios, all on the
//!   microcontroller ([`Mode::ClosedLoop`], [`run`]): the input is the header alone.
//!
//! The output is, per sample, the command, the body displacement (closed loop; NaN in a replay)
//! and the counter's ticks of the controller's step ([`OUTPUT_BYTES`]), then a [`Trailer`] (the
//! stack's high-water marks and the counter's calibration).
//!
//! The controllers are built as the FMUs build them with only `sample_time` (and the voltage
//! limit) set, so the firmware's commands can be compared with the FMUs' sample by sample.

#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]

extern crate alloc;

use alloc::vec::Vec;

use strum::{FromRepr, IntoStaticStr};
// A build of some of the controllers (its features) uses some of these.
#[allow(unused_imports)]
use vcm_adrc::adrc::{Adrc, AdrcParams};
use vcm_adrc::control::Controller;
#[allow(unused_imports)]
use vcm_adrc::control::{Pid, PidParams};
#[allow(unused_imports)]
use vcm_adrc::ladrc::{Ladrc, LadrcParams};
use vcm_adrc::plant::ParamError;
#[cfg(feature = "closed-loop")]
use vcm_adrc::plant::PlantParams;
use vcm_adrc::road::Iso8608;
use vcm_adrc::simulate::{Scenario, SimError};
#[cfg(feature = "closed-loop")]
use vcm_adrc::simulate::{Trace, simulate};

/// The input's first four bytes.
pub const MAGIC: [u8; 4] = *b"VCMF";
/// The protocol's version, the input's fifth byte.
pub const VERSION: u8 = 2;
/// Bytes of the input's header.
pub const HEADER_BYTES: usize = 32;
/// Bytes of one input sample: setpoint \[m\], measured displacement \[m\].
pub const INPUT_BYTES: usize = 16;
/// Bytes of one output sample: command \[V\] (f64), body displacement \[m\] (f64, NaN in a
/// replay), the counter's ticks of the controller's step (u32), 4 zero bytes.
pub const OUTPUT_BYTES: usize = 24;
/// The firmware's heap \[bytes\]: the replay's buffers, the closed loop's trace (5001 samples
/// of the ISO road, about 0.6 MB) and the random road.
pub const HEAP_BYTES: usize = 2 * 1024 * 1024;
/// Bytes of the output's trailer.
pub const TRAILER_BYTES: usize = 16;

/// The controllers the firmware carries; the protocol writes the discriminant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, FromRepr, IntoStaticStr)]
#[repr(u8)]
pub enum Kind {
    /// Han's ADRC with Table 3's parameters (the `AdrcController` FMU).
    #[strum(serialize = "ADRC")]
    Adrc = 0,
    /// The paper's PID (the `PidController` FMU).
    #[strum(serialize = "PID")]
    Pid = 1,
    /// Gao's linear ADRC with the library's defaults (no FMU).
    #[strum(serialize = "LADRC")]
    Ladrc = 2,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Kind::Adrc, Kind::Pid, Kind::Ladrc];

    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// The arithmetic the controller computes in; the protocol writes the discriminant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, FromRepr, IntoStaticStr)]
#[repr(u8)]
pub enum Precision {
    /// f32: the Cortex-M4F's FPU.
    #[strum(serialize = "f32")]
    Single = 32,
    /// f64: in software on a Cortex-M4F (its FPU is single precision), as the FMUs compute.
    #[strum(serialize = "f64")]
    Double = 64,
}

impl Precision {
    pub const ALL: [Precision; 2] = [Precision::Double, Precision::Single];

    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// What a run does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The controller on the recorded samples that follow the header.
    Replay,
    /// The controller and the library's plant on one of the paper's scenarios.
    ClosedLoop(Road),
}

/// The paper's scenarios (`vcm_adrc::simulate::Scenario`); the protocol writes the discriminant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, FromRepr)]
#[repr(u8)]
pub enum Road {
    Step = 1,
    Bump = 2,
    Cam = 3,
    /// The ISO 8608 road of [`Iso8608::default`].
    Random = 4,
}

impl Road {
    pub const ALL: [Road; 4] = [Road::Step, Road::Bump, Road::Cam, Road::Random];

    pub fn scenario(self) -> Result<Scenario, ParamError> {
        Ok(match self {
            Road::Step => Scenario::step(),
            Road::Bump => Scenario::bump(),
            Road::Cam => Scenario::cam(),
            Road::Random => Scenario::random(&Iso8608::default())?,
        })
    }

    /// The `RoadProfile` FMU's `profile` that gives this scenario's road.
    pub fn road_profile(self) -> i32 {
        match self {
            Road::Step => 0,
            Road::Bump => 1,
            Road::Cam => 2,
            Road::Random => 3,
        }
    }
}

impl Mode {
    fn code(self) -> u8 {
        match self {
            Mode::Replay => 0,
            Mode::ClosedLoop(road) => road as u8,
        }
    }

    fn from_code(code: u8) -> Option<Self> {
        if code == 0 {
            return Some(Mode::Replay);
        }
        Road::from_repr(code).map(Mode::ClosedLoop)
    }
}

/// What a run computes: which controller, its precision and its settings, how, and for how
/// many samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Header {
    pub kind: Kind,
    pub precision: Precision,
    pub mode: Mode,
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
    /// A controller, precision or mode code this firmware does not know.
    UnknownCode(u8),
    /// A controller parameter the library rejects (e.g. a sample time that is not > 0).
    Param(ParamError),
    /// A controller, precision or mode this build of the firmware leaves out (its features).
    NotInThisBuild,
}

impl Header {
    pub fn to_bytes(&self) -> [u8; HEADER_BYTES] {
        let mut b = [0u8; HEADER_BYTES];
        b[..4].copy_from_slice(&MAGIC);
        (b[4], b[5], b[6], b[7]) = (VERSION, self.kind as u8, self.precision as u8, self.mode.code());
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
            kind: Kind::from_repr(b[5]).ok_or(InputError::UnknownCode(b[5]))?,
            precision: Precision::from_repr(b[6]).ok_or(InputError::UnknownCode(b[6]))?,
            mode: Mode::from_code(b[7]).ok_or(InputError::UnknownCode(b[7]))?,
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    /// \[V\]
    pub command: f64,
    /// \[m\], NaN in a replay.
    pub body_displacement: f64,
    /// The counter's ticks of the controller's step, its own cost taken off.
    pub ticks: u32,
}

impl Output {
    pub fn to_bytes(&self) -> [u8; OUTPUT_BYTES] {
        let mut b = [0u8; OUTPUT_BYTES];
        b[..8].copy_from_slice(&self.command.to_le_bytes());
        b[8..16].copy_from_slice(&self.body_displacement.to_le_bytes());
        b[16..20].copy_from_slice(&self.ticks.to_le_bytes());
        b
    }

    pub fn parse(b: &[u8; OUTPUT_BYTES]) -> Self {
        Self {
            command: f64_at(b, 0),
            body_displacement: f64_at(b, 8),
            ticks: u32::from_le_bytes([b[16], b[17], b[18], b[19]]),
        }
    }
}

/// What the firmware reports after the samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Trailer {
    /// The deepest the stack went during the run, below its top \[bytes\] (from a painted stack).
    pub stack_bytes: u32,
    /// The deepest it went below the frame that calls [`run`]: the controller's stack, with
    /// the plant's and the loop's in closed loop \[bytes\].
    pub run_stack_bytes: u32,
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
        b[4..8].copy_from_slice(&self.run_stack_bytes.to_le_bytes());
        b[8..12].copy_from_slice(&self.overhead_ticks.to_le_bytes());
        b[12..16].copy_from_slice(&self.calibration_ticks.to_le_bytes());
        b
    }

    pub fn parse(b: &[u8; TRAILER_BYTES]) -> Self {
        let u = |i: usize| u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        Self { stack_bytes: u(0), run_stack_bytes: u(4), overhead_ticks: u(8), calibration_ticks: u(12) }
    }
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    let mut bytes = [0u8; 8];
    bytes.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(bytes)
}

/// One controller in one precision, built as the FMU (or, for the LADRC, the library's
/// `ControllerKind::build`) builds it. The features `adrc`, `pid`, `ladrc`, `single` and
/// `double` (all on by default) choose which the firmware carries: a build of one controller
/// in one precision (with `closed-loop` off) is what its flash and RAM are measured on.
#[derive(Debug)]
pub enum Firmware {
    #[cfg(all(feature = "adrc", feature = "double"))]
    AdrcDouble(Adrc<f64>),
    #[cfg(all(feature = "adrc", feature = "single"))]
    AdrcSingle(Adrc<f32>),
    #[cfg(all(feature = "pid", feature = "double"))]
    PidDouble(Pid<f64>),
    #[cfg(all(feature = "pid", feature = "single"))]
    PidSingle(Pid<f32>),
    #[cfg(all(feature = "ladrc", feature = "double"))]
    LadrcDouble(Ladrc<f64>),
    #[cfg(all(feature = "ladrc", feature = "single"))]
    LadrcSingle(Ladrc<f32>),
}

#[cfg(not(all(
    any(feature = "adrc", feature = "pid", feature = "ladrc"),
    any(feature = "single", feature = "double")
)))]
compile_error!("the firmware needs at least one of the features adrc, pid, ladrc and one of single, double");

impl Firmware {
    pub fn new(header: &Header) -> Result<Self, InputError> {
        #[allow(unused_imports)] // a build of one precision uses one of them
        use Precision::{Double, Single};
        let (h, voltage_limit) = (header.sample_time, header.voltage_limit);
        if !(h.is_finite() && h > 0.0) {
            return Err(InputError::Param(ParamError { name: "sample_time", value: h, expected: "finite and > 0" }));
        }
        // The parameters are computed in f64 and rounded once to the controller's precision,
        // as the gains of a firmware are computed offline.
        #[allow(unused_variables)] // in a build without the controller
        let adrc = || AdrcParams { voltage_limit, ..AdrcParams::for_sample_time(h) };
        #[allow(unused_variables)]
        let pid = || PidParams { voltage_limit, ..PidParams::for_sample_time(h) };
        #[allow(unused_variables)]
        let ladrc = || LadrcParams { voltage_limit, ..LadrcParams::default() };
        let built = match (header.kind, header.precision) {
            #[cfg(all(feature = "adrc", feature = "double"))]
            (Kind::Adrc, Double) => Adrc::new(adrc()).map(Self::AdrcDouble),
            #[cfg(all(feature = "adrc", feature = "single"))]
            (Kind::Adrc, Single) => Adrc::<f32>::with_precision(adrc()).map(Self::AdrcSingle),
            #[cfg(all(feature = "pid", feature = "double"))]
            (Kind::Pid, Double) => Pid::new(pid()).map(Self::PidDouble),
            #[cfg(all(feature = "pid", feature = "single"))]
            (Kind::Pid, Single) => Pid::<f32>::with_precision(pid()).map(Self::PidSingle),
            #[cfg(all(feature = "ladrc", feature = "double"))]
            (Kind::Ladrc, Double) => Ladrc::new(ladrc()).map(Self::LadrcDouble),
            #[cfg(all(feature = "ladrc", feature = "single"))]
            (Kind::Ladrc, Single) => Ladrc::<f32>::with_precision(ladrc()).map(Self::LadrcSingle),
            #[allow(unreachable_patterns)] // with every feature on, every pair is above
            _ => return Err(InputError::NotInThisBuild),
        };
        built.map_err(InputError::Param)
    }

    /// The controller, behind the library's f64 interface (an f32 controller rounds the
    /// measurement to f32 on the way in, as it would read an ADC, and its command is exact in f64).
    pub fn controller(&mut self) -> &mut dyn Controller {
        match self {
            #[cfg(all(feature = "adrc", feature = "double"))]
            Self::AdrcDouble(c) => c,
            #[cfg(all(feature = "adrc", feature = "single"))]
            Self::AdrcSingle(c) => c,
            #[cfg(all(feature = "pid", feature = "double"))]
            Self::PidDouble(c) => c,
            #[cfg(all(feature = "pid", feature = "single"))]
            Self::PidSingle(c) => c,
            #[cfg(all(feature = "ladrc", feature = "double"))]
            Self::LadrcDouble(c) => c,
            #[cfg(all(feature = "ladrc", feature = "single"))]
            Self::LadrcSingle(c) => c,
        }
    }
}

/// Time on the target: the microcontroller's counter, or none on a host.
pub trait Stopwatch {
    /// A reading to measure from.
    fn start(&self) -> u32;
    /// Ticks since `start`, the counter's own cost taken off.
    fn ticks_since(&self, start: u32) -> u32;
}

/// No counter: every sample takes 0 ticks (the same code on a host).
#[derive(Debug)]
pub struct NoStopwatch;

impl Stopwatch for NoStopwatch {
    fn start(&self) -> u32 {
        0
    }
    fn ticks_since(&self, _: u32) -> u32 {
        0
    }
}

/// A controller whose every step is timed.
struct Timed<'a> {
    controller: &'a mut dyn Controller,
    clock: &'a dyn Stopwatch,
    ticks: Vec<u32>,
}

impl Controller for Timed<'_> {
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64 {
        let start = self.clock.start();
        let command = self.controller.step(setpoint, measurement, h);
        self.ticks.push(self.clock.ticks_since(start));
        command
    }

    fn reset(&mut self) {
        self.controller.reset();
    }
}

/// What a run computes, per sample: the replay of `samples` (setpoint, measurement), or the
/// closed loop of [`Mode::ClosedLoop`] (then `samples` is not read).
pub fn run(header: &Header, samples: &[(f64, f64)], clock: &dyn Stopwatch) -> Result<Vec<Output>, RunError> {
    let mut firmware = Firmware::new(header).map_err(RunError::Input)?;
    let h = header.sample_time;
    let mut timed =
        Timed { controller: firmware.controller(), clock, ticks: Vec::with_capacity(header.samples as usize) };
    let outputs: Vec<Output> = match header.mode {
        Mode::Replay => {
            let commands: Vec<f64> = samples.iter().map(|&(r, y)| timed.step(r, y, h)).collect();
            commands.into_iter().map(|command| Output { command, body_displacement: f64::NAN, ticks: 0 }).collect()
        }
        #[cfg(not(feature = "closed-loop"))]
        Mode::ClosedLoop(_) => return Err(RunError::Input(InputError::NotInThisBuild)),
        #[cfg(feature = "closed-loop")]
        Mode::ClosedLoop(road) => {
            let scenario = road.scenario().map_err(|e| RunError::Input(InputError::Param(e)))?;
            let trace: Trace = simulate(&PlantParams::default(), &mut timed, &scenario, h).map_err(RunError::Loop)?;
            trace
                .iter()
                .map(|s| Output { command: s.voltage, body_displacement: s.plant.body_displacement, ticks: 0 })
                .collect()
        }
    };
    let ticks = timed.ticks;
    Ok(outputs.into_iter().zip(ticks).map(|(o, ticks)| Output { ticks, ..o }).collect())
}

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    Input(InputError),
    /// The closed loop's own refusal (e.g. it diverged).
    Loop(SimError),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_round_trips_and_rejects_what_is_not_one() {
        for kind in Kind::ALL {
            for precision in Precision::ALL {
                for voltage_limit in [None, Some(24.0)] {
                    for mode in [Mode::Replay].into_iter().chain(Road::ALL.map(Mode::ClosedLoop)) {
                        let h = Header { kind, precision, mode, samples: 5001, sample_time: 1e-3, voltage_limit };
                        assert_eq!(Header::parse(&h.to_bytes()), Ok(h));
                    }
                }
            }
        }
        let good = Header {
            kind: Kind::Pid,
            precision: Precision::Single,
            mode: Mode::Replay,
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
        let mut bad = good;
        bad[7] = 5;
        assert_eq!(Header::parse(&bad), Err(InputError::UnknownCode(5)));
    }

    #[test]
    fn samples_and_trailer_round_trip() {
        assert_eq!(parse_input(&input_to_bytes(0.02, -1.5e-7)), (0.02, -1.5e-7));
        let o = Output { command: -63.4, body_displacement: 2e-4, ticks: 123_456 };
        assert_eq!(Output::parse(&o.to_bytes()), o);
        let t = Trailer { stack_bytes: 6000, run_stack_bytes: 1234, overhead_ticks: 77, calibration_ticks: 512_000 };
        assert_eq!(Trailer::parse(&t.to_bytes()), t);
    }

    /// The closed loop here is the library's: the same commands and displacements as
    /// `simulate` with the controller the FMU builds.
    #[test]
    fn the_closed_loop_is_the_librarys() {
        let header = Header {
            kind: Kind::Adrc,
            precision: Precision::Double,
            mode: Mode::ClosedLoop(Road::Bump),
            samples: 1001,
            sample_time: 1e-3,
            voltage_limit: None,
        };
        let outputs = run(&header, &[], &NoStopwatch).unwrap();
        let mut adrc = Adrc::new(AdrcParams::for_sample_time(1e-3)).unwrap();
        let trace = simulate(&PlantParams::default(), &mut adrc, &Scenario::bump(), 1e-3).unwrap();
        assert_eq!(outputs.len(), trace.len());
        for (o, s) in outputs.iter().zip(&trace) {
            assert_eq!(
                (o.command.to_bits(), o.body_displacement.to_bits()),
                (s.voltage.to_bits(), s.plant.body_displacement.to_bits())
            );
        }
    }

    /// A replay is the controller the FMU builds, stepped on the samples; the f32 one is
    /// another controller (so a build that quietly computed in f64 would show).
    #[test]
    fn a_replay_is_the_controller_on_the_samples() {
        let samples: Vec<(f64, f64)> =
            (0..200).map(|k| (0.02, 0.02 * (1.0 - vcm_adrc::math::exp(-(k as f64) / 40.0)))).collect();
        let header = |precision| Header {
            kind: Kind::Adrc,
            precision,
            mode: Mode::Replay,
            samples: samples.len() as u32,
            sample_time: 1e-3,
            voltage_limit: Some(24.0),
        };
        let double = run(&header(Precision::Double), &samples, &NoStopwatch).unwrap();
        let mut adrc =
            Adrc::new(AdrcParams { voltage_limit: Some(24.0), ..AdrcParams::for_sample_time(1e-3) }).unwrap();
        for (o, &(r, y)) in double.iter().zip(&samples) {
            assert_eq!(o.command.to_bits(), adrc.step(r, y, 1e-3).to_bits());
            assert!(o.body_displacement.is_nan() && o.ticks == 0);
        }
        let single = run(&header(Precision::Single), &samples, &NoStopwatch).unwrap();
        let largest = double.iter().zip(&single).map(|(d, s)| (d.command - s.command).abs()).fold(0.0, f64::max);
        assert!(largest > 0.0 && largest < 0.01, "f32 against f64: {largest} V");
    }

    #[test]
    fn a_bad_sample_time_is_refused() {
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let header = Header {
                kind: Kind::Adrc,
                precision: Precision::Double,
                mode: Mode::Replay,
                samples: 1,
                sample_time: h,
                voltage_limit: None,
            };
            assert!(matches!(Firmware::new(&header), Err(InputError::Param(_))), "h = {h}");
        }
    }
}
