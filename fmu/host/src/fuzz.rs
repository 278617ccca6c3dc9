//! `fmi-host fuzz`: random sequences of FMI calls with random arguments, each on fresh
//! instances, checked call by call.
//!
//! The host keeps its own model of each instance (its state per the standard's table, its
//! start time and time reached) and of the FMU states handed out (live or freed, the state and
//! time they hold). When it does not know an instance's state (after a rejected call that may
//! have failed in the model, or a restore from a state it cannot describe) it asks with the
//! probes of [`crate::drive::probe`]. Checks on every call:
//!
//! - the status is fmi2OK, fmi2Warning, fmi2Error, or fmi2Discard for a status query; never
//!   fmi2Fatal, fmi2Pending or a value that is no fmi2Status;
//! - every fmi2Error came with an error message for that instance (and none for another one);
//!   messages are `"%s"`-formatted, carry the instance name, report no panic;
//! - a call the standard does not allow in the state is rejected as an illegal call sequence
//!   and an allowed one is not;
//! - a call the host knows to be invalid (NULL array with n > 0, unknown or wrong-type value
//!   reference, non-finite Real, a variable that may not be set now, a NULL or freed or forged
//!   FMUstate, a non-positive step, a communication point that does not continue the last step)
//!   does not return fmi2OK; a rejected call does not change the state (fmi2DoStep and
//!   fmi2ExitInitializationMode may go to Error);
//! - values read with fmi2OK are finite Reals and fmi2True/fmi2False Booleans, the last
//!   successful time is the one reached;
//! - fmi2FreeInstance logs no error.

use std::ffi::{CStr, CString};
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use crate::drive::{self, Observed, observe};
use crate::ffi::{fmi2ModelExchange, fmi2Status};
use crate::fmu::{Callbacks, Fmu, Instance};
use crate::fuzz_driver::{Config, Hang, Progress, Stats, kind_of, random_calls, run_sequences, run_watched, stream_of};
use crate::recorder::Status;
use crate::md::{Causality, ModelDescription, ScalarVariable, VarType, Variability};
use crate::mutate;
use crate::rng::Rng;
use crate::standard::{Function, State};

/// A failed check, with the calls leading to it.
#[derive(Debug, Clone)]
pub struct Failure {
    pub fmu: String,
    pub sequence: usize,
    pub message: String,
    pub recent: Vec<String>,
}

/// The host's model of one instance.
struct Tracked<'a> {
    instance: Instance<'a>,
    id: usize,
    state: Option<State>,
    start: Option<f64>,
    time: Option<f64>,
    /// In StepFailed: the step that returned fmi2Discard (its communication point and end).
    failed_step: Option<(f64, f64)>,
}

/// The host's record of one FMUstate value handed out by the FMU.
#[derive(Debug, Clone)]
struct Handle {
    value: usize,
    owner: usize,
    live: bool,
    state: Option<State>,
    start: Option<f64>,
    time: Option<f64>,
    size: Option<usize>,
}

/// A serialized state of this FMU, unmodified.
#[derive(Debug, Clone)]
struct Blob {
    bytes: Vec<u8>,
    state: Option<State>,
    start: Option<f64>,
    time: Option<f64>,
}

/// Where a value of `fmi2DeSerializeFMUstate` came from.
#[derive(Debug, Clone)]
enum BlobSource {
    Valid(Blob),
    Mutated,
    Random,
}

/// One generated call.
#[derive(Debug, Clone)]
enum Op {
    SetDebugLogging { on: bool, n: usize, categories: Option<Vec<Option<CString>>> },
    SetupExperiment { tolerance: Option<f64>, start: f64, stop: Option<f64> },
    Enter,
    Exit,
    Terminate,
    Reset,
    CancelStep,
    Get { t: VarType, vrs: Option<Vec<u32>>, n: usize, out: bool },
    SetReal { vrs: Option<Vec<u32>>, n: usize, values: Option<Vec<f64>> },
    SetInteger { vrs: Option<Vec<u32>>, n: usize, values: Option<Vec<i32>> },
    SetBoolean { vrs: Option<Vec<u32>>, n: usize, values: Option<Vec<i32>> },
    SetString { vrs: Option<Vec<u32>>, n: usize, values: Option<Vec<Option<CString>>> },
    GetFmuState { slot: Option<usize> },
    SetFmuState { handle: usize },
    FreeFmuState { slot: Option<usize> },
    SerializedSize { handle: usize, out: bool },
    Serialize { handle: usize, size: usize, buffer: bool },
    DeSerialize { bytes: Option<Vec<u8>>, size: usize, slot: bool, source: BlobSource },
    DirectionalDerivative { n_unknown: usize, n_known: usize, null: bool },
    SetInputDerivatives { n: usize, null: bool },
    GetOutputDerivatives { n: usize, null: bool },
    DoStep { t: f64, h: f64, flag: bool },
    Status { f: Function, kind: i32, out: bool },
}

impl Op {
    fn function(&self) -> Function {
        match self {
            Self::SetDebugLogging { .. } => Function::SetDebugLogging,
            Self::SetupExperiment { .. } => Function::SetupExperiment,
            Self::Enter => Function::EnterInitializationMode,
            Self::Exit => Function::ExitInitializationMode,
            Self::Terminate => Function::Terminate,
            Self::Reset => Function::Reset,
            Self::CancelStep => Function::CancelStep,
            Self::Get { t, .. } => match t {
                VarType::Real => Function::GetReal,
                VarType::Integer => Function::GetInteger,
                VarType::Boolean => Function::GetBoolean,
                _ => Function::GetString,
            },
            Self::SetReal { .. } => Function::SetReal,
            Self::SetInteger { .. } => Function::SetInteger,
            Self::SetBoolean { .. } => Function::SetBoolean,
            Self::SetString { .. } => Function::SetString,
            Self::GetFmuState { .. } => Function::GetFmuState,
            Self::SetFmuState { .. } => Function::SetFmuState,
            Self::FreeFmuState { .. } => Function::FreeFmuState,
            Self::SerializedSize { .. } => Function::SerializedFmuStateSize,
            Self::Serialize { .. } => Function::SerializeFmuState,
            Self::DeSerialize { .. } => Function::DeSerializeFmuState,
            Self::DirectionalDerivative { .. } => Function::GetDirectionalDerivative,
            Self::SetInputDerivatives { .. } => Function::SetRealInputDerivatives,
            Self::GetOutputDerivatives { .. } => Function::GetRealOutputDerivatives,
            Self::DoStep { .. } => Function::DoStep,
            Self::Status { f, .. } => *f,
        }
    }

    fn describe(&self) -> String {
        let arr = |v: &Option<Vec<u32>>| v.as_ref().map_or("NULL".to_owned(), |v| format!("{v:?}"));
        match self {
            Self::SetDebugLogging { on, n, categories } => format!("fmi2SetDebugLogging({on}, {n}, {categories:?})"),
            Self::SetupExperiment { tolerance, start, stop } => {
                format!("fmi2SetupExperiment(tol={tolerance:?}, start={start:e}, stop={stop:?})")
            }
            Self::Get { vrs, n, out, .. } => {
                format!("{}(vr={}, n={n}, value={})", self.function(), arr(vrs), if *out { "buf" } else { "NULL" })
            }
            Self::SetReal { vrs, n, values } => format!("fmi2SetReal(vr={}, n={n}, value={values:?})", arr(vrs)),
            Self::SetInteger { vrs, n, values } => format!("fmi2SetInteger(vr={}, n={n}, value={values:?})", arr(vrs)),
            Self::SetBoolean { vrs, n, values } => format!("fmi2SetBoolean(vr={}, n={n}, value={values:?})", arr(vrs)),
            Self::SetString { vrs, n, values } => format!("fmi2SetString(vr={}, n={n}, value={values:?})", arr(vrs)),
            Self::GetFmuState { slot } => format!("fmi2GetFMUstate(slot={})", slot_text(*slot)),
            Self::SetFmuState { handle } => format!("fmi2SetFMUstate({handle:#x})"),
            Self::FreeFmuState { slot } => format!("fmi2FreeFMUstate(slot={})", slot_text(*slot)),
            Self::SerializedSize { handle, out } => {
                format!("fmi2SerializedFMUstateSize({handle:#x}, size={})", if *out { "&n" } else { "NULL" })
            }
            Self::Serialize { handle, size, buffer } => {
                format!("fmi2SerializeFMUstate({handle:#x}, {}, {size})", if *buffer { "buf" } else { "NULL" })
            }
            Self::DeSerialize { bytes, size, slot, source } => format!(
                "fmi2DeSerializeFMUstate({}, {size}, {}) [{}]",
                if bytes.is_some() { "bytes" } else { "NULL" },
                if *slot { "&s" } else { "NULL" },
                match source {
                    BlobSource::Valid(_) => "valid",
                    BlobSource::Mutated => "mutated",
                    BlobSource::Random => "random",
                }
            ),
            Self::DirectionalDerivative { n_unknown, n_known, null } => {
                format!("fmi2GetDirectionalDerivative({n_unknown}, {n_known}, null={null})")
            }
            Self::SetInputDerivatives { n, null } => format!("fmi2SetRealInputDerivatives(n={n}, null={null})"),
            Self::GetOutputDerivatives { n, null } => format!("fmi2GetRealOutputDerivatives(n={n}, null={null})"),
            Self::DoStep { t, h, flag } => format!("fmi2DoStep({t:e}, {h:e}, {flag})"),
            Self::Status { f, kind, out } => format!("{f}({kind}, {})", if *out { "&v" } else { "NULL" }),
            Self::Enter | Self::Exit | Self::Terminate | Self::Reset | Self::CancelStep => {
                format!("{}()", self.function())
            }
        }
    }
}

fn slot_text(slot: Option<usize>) -> String {
    slot.map_or("NULL".to_owned(), |s| format!("&{s:#x}"))
}

/// Values read or written by a call, for the checks after it.
#[derive(Debug, Default)]
struct Outputs {
    reals: Vec<f64>,
    ints: Vec<i32>,
    slot: Option<usize>,
    size: Option<usize>,
    bytes: Option<Vec<u8>>,
}

/// The fuzzer for one FMU.
struct Fuzzer<'a> {
    fmu: &'a Fmu,
    md: &'a ModelDescription,
    rng: Rng,
    stats: Stats,
    failures: Vec<Failure>,
    handles: Vec<Handle>,
    blobs: Vec<Blob>,
    next_id: usize,
    sequence: usize,
    progress: &'a Progress,
    h: f64,
    max_calls: usize,
    /// Print every call to stderr before making it (`FMI_HOST_TRACE=1`), to reproduce a hang or crash.
    trace: bool,
}

const MAX_FAILURES_KEPT: usize = 60;
const MAX_KEPT_PER_KIND: u64 = 3;

/// Values that look like start values, scaled; edge cases; non-finite; any bits.
fn random_real(rng: &mut Rng, v: Option<&ScalarVariable>, valid: bool) -> f64 {
    let start = v.and_then(ScalarVariable::start_real).unwrap_or(0.0);
    let w: &[u32] = if valid { &[40, 30, 20, 10, 0, 0, 0] } else { &[20, 12, 18, 12, 14, 12, 12] };
    match rng.weighted(w) {
        0 => start,
        1 => {
            if start == 0.0 {
                rng.uniform(-1.0, 1.0)
            } else {
                start * rng.uniform(0.5, 2.0)
            }
        }
        2 => rng.uniform(-10.0, 10.0),
        3 => rng.uniform(-1e3, 1e3),
        4 => *rng.pick(&[
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-300,
            5e-324,
            f64::MIN_POSITIVE,
            1e300,
            -1e300,
            f64::MAX,
            -f64::MAX,
            1e10,
            -1e10,
            1e-3,
        ]),
        5 => *rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN]),
        _ => f64::from_bits(rng.u64()),
    }
}

fn random_integer(rng: &mut Rng, v: Option<&ScalarVariable>, valid: bool) -> i32 {
    let start = v.and_then(ScalarVariable::start_integer).unwrap_or(0);
    let bound = |s: Option<&String>| s.and_then(|s| s.parse::<i32>().ok());
    let (min, max) = (bound(v.and_then(|v| v.min.as_ref())), bound(v.and_then(|v| v.max.as_ref())));
    let w: &[u32] = if valid { &[40, 30, 30, 0, 0] } else { &[20, 30, 20, 15, 15] };
    match rng.weighted(w) {
        0 => start,
        1 => rng.between(0, 10) as i32 - 1,
        2 => *rng.pick(&[min.unwrap_or(0), max.unwrap_or(1), start + 1, start - 1]),
        3 => *rng.pick(&[i32::MAX, i32::MIN, -1, 9, 100_001, 1 << 20]),
        _ => rng.u32() as i32,
    }
}

fn random_boolean(rng: &mut Rng, valid: bool) -> i32 {
    if valid || rng.chance(0.7) { rng.below(2) as i32 } else { *rng.pick(&[2, -1, i32::MIN, i32::MAX, 255]) }
}

impl<'a> Fuzzer<'a> {
    fn fail(&mut self, message: String) {
        self.stats.failures += 1;
        let seen = self.stats.failure_kinds.entry(kind_of(&message)).or_default();
        *seen += 1;
        // The first few of each kind, so a rare kind is not drowned by a frequent one.
        if *seen <= MAX_KEPT_PER_KIND && self.failures.len() < MAX_FAILURES_KEPT {
            self.failures.push(Failure {
                fmu: self.fmu.file_name(),
                sequence: self.sequence,
                message,
                recent: self.progress.lock().clone(),
            });
        }
    }

    fn note(&mut self, line: String) {
        self.progress.lock().push(line);
    }

    fn live(&self, value: usize) -> Option<&Handle> {
        self.handles.iter().rev().find(|h| h.value == value && h.live)
    }

    /// A declared value reference of type `t` (or, unless `valid`, of another type or unknown).
    fn random_vr(&mut self, t: VarType, valid: bool) -> u32 {
        let of_type: Vec<u32> = self.md.of_type(t).map(|v| v.value_reference).collect();
        let all: Vec<u32> = self.md.variables.iter().map(|v| v.value_reference).collect();
        let max = self.md.max_value_reference();
        let choice = if valid { 0 } else { self.rng.weighted(&[50, 20, 15, 15]) };
        match choice {
            0 if !of_type.is_empty() => *self.rng.pick(&of_type),
            1 | 0 if !all.is_empty() => *self.rng.pick(&all),
            2 => *self.rng.pick(&[max + 1, max + 2, max + 100, u32::MAX, 1 << 31]),
            _ if !all.is_empty() => *self.rng.pick(&all),
            _ => max + 1,
        }
    }

    fn random_vrs(&mut self, t: VarType, valid: bool) -> (Option<Vec<u32>>, usize) {
        let count = self.md.of_type(t).count();
        let n = match self.rng.weighted(&[10, 45, 20, 15, 10]) {
            0 => 0,
            1 => 1,
            2 => 2,
            3 => self.rng.between(3, 5),
            _ => count.max(1),
        };
        if !valid && self.rng.chance(0.04) {
            return (None, if self.rng.chance(0.2) { 0 } else { n.max(1) });
        }
        let vrs = if n == count && valid && count > 0 && self.rng.chance(0.5) {
            self.md.of_type(t).map(|v| v.value_reference).collect()
        } else {
            (0..n).map(|_| self.random_vr(t, valid)).collect()
        };
        (Some(vrs), n)
    }

    fn variable(&self, vr: u32) -> Option<&'a ScalarVariable> {
        self.md.variables.iter().find(|v| v.value_reference == vr)
    }

    /// A handle to pass: mostly live ones of this FMU, else freed, forged or NULL.
    fn random_handle(&mut self, owner: usize) -> usize {
        let live: Vec<usize> = self.handles.iter().filter(|h| h.live).map(|h| h.value).collect();
        let own: Vec<usize> = self.handles.iter().filter(|h| h.live && h.owner == owner).map(|h| h.value).collect();
        let dead: Vec<usize> = self.handles.iter().filter(|h| !h.live).map(|h| h.value).collect();
        match self.rng.weighted(&[45, 15, 15, 12, 8]) {
            0 if !own.is_empty() => *self.rng.pick(&own),
            0 | 1 if !live.is_empty() => *self.rng.pick(&live),
            2 if !dead.is_empty() => *self.rng.pick(&dead),
            3 => *self.rng.pick(&[0x1000, 1, 8, usize::MAX, 0xdead_beef, usize::MAX - 7]),
            _ => 0,
        }
    }

    fn random_step(&mut self, valid: bool) -> f64 {
        let h = self.h;
        let w: &[u32] = if valid { &[60, 25, 15, 0, 0, 0] } else { &[35, 15, 10, 5, 10, 25] };
        match self.rng.weighted(w) {
            0 => h,
            1 => self.rng.uniform(0.0, 0.01),
            2 => self.rng.uniform(0.0, 0.1),
            3 => self.rng.uniform(0.0, 10.0),
            4 => 10f64.powf(self.rng.uniform(-12.0, 0.0)),
            _ => *self.rng.pick(&[0.0, -0.0, -h, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, 5e-324, f64::MAX]),
        }
    }

    fn random_point(&mut self, time: Option<f64>, h: f64, valid: bool) -> f64 {
        let t = time.unwrap_or(0.0);
        let w: &[u32] = if valid { &[95, 5, 0] } else { &[75, 5, 20] };
        match self.rng.weighted(w) {
            0 => t,
            1 => t + self.rng.uniform(-1e-13, 1e-13),
            _ => *self.rng.pick(&[t + h, t - h, 0.0, f64::NAN, f64::INFINITY, -1.0, t + 1.0, t * 2.0 + 1.0]),
        }
    }

    fn random_categories(&mut self, valid: bool) -> (usize, Option<Vec<Option<CString>>>) {
        let mut names: Vec<String> = self.md.log_categories.clone();
        if !valid {
            names.extend(["logAll".to_owned(), "logNoSuchCategory".to_owned(), String::new()]);
        }
        let n = self.rng.between(0, 3);
        if !valid && self.rng.chance(0.05) {
            return (n.max(1), None);
        }
        let cats = (0..n)
            .map(|_| {
                if !valid && self.rng.chance(0.05) || names.is_empty() {
                    None
                } else {
                    CString::new(self.rng.pick(&names).as_str()).ok()
                }
            })
            .collect();
        (n, Some(cats))
    }

    /// A blob for fmi2DeSerializeFMUstate.
    fn random_blob(&mut self, valid: bool) -> Op {
        if !valid && self.rng.chance(0.04) {
            return Op::DeSerialize {
                bytes: None,
                size: self.rng.between(1, 64),
                slot: true,
                source: BlobSource::Random,
            };
        }
        let slot = valid || !self.rng.chance(0.04);
        let choice = if valid { 0 } else { self.rng.weighted(&[35, 50, 8, 7]) };
        let (bytes, source) = match choice {
            0 | 1 if !self.blobs.is_empty() => {
                let blob = self.rng.pick(&self.blobs).clone();
                if choice == 0 {
                    (blob.bytes.clone(), BlobSource::Valid(blob))
                } else {
                    let m = mutate::random(&mut self.rng, &blob.bytes);
                    (mutate::apply(&blob.bytes, &m), BlobSource::Mutated)
                }
            }
            3 => (Vec::new(), BlobSource::Random),
            _ => {
                let n = self.rng.between(0, 300);
                (self.rng.bytes(n), BlobSource::Random)
            }
        };
        Op::DeSerialize { size: bytes.len(), bytes: Some(bytes), slot, source }
    }

    /// Draws one call for instance `t` (`valid`: one the host means to succeed).
    fn generate(&mut self, tracked: &Tracked<'_>, valid: bool) -> Op {
        let state = tracked.state.unwrap_or(State::Instantiated);
        let f = if valid {
            let choices: &[(Function, u32)] = match state {
                State::Instantiated => &[
                    (Function::SetupExperiment, 20),
                    (Function::EnterInitializationMode, 25),
                    (Function::SetReal, 10),
                    (Function::SetInteger, 5),
                    (Function::SetBoolean, 5),
                    (Function::GetFmuState, 5),
                    (Function::SetDebugLogging, 3),
                    (Function::DeSerializeFmuState, 4),
                    (Function::SetFmuState, 4),
                    (Function::Reset, 2),
                ],
                State::InitializationMode => &[
                    (Function::ExitInitializationMode, 40),
                    (Function::SetReal, 12),
                    (Function::SetInteger, 4),
                    (Function::SetBoolean, 4),
                    (Function::GetReal, 10),
                    (Function::GetFmuState, 5),
                    (Function::SetFmuState, 3),
                    (Function::Reset, 2),
                ],
                State::StepComplete => &[
                    (Function::DoStep, 40),
                    (Function::SetReal, 14),
                    (Function::GetReal, 14),
                    (Function::GetInteger, 3),
                    (Function::GetBoolean, 3),
                    (Function::GetFmuState, 6),
                    (Function::SerializeFmuState, 5),
                    (Function::SetFmuState, 5),
                    (Function::FreeFmuState, 2),
                    (Function::GetRealStatus, 3),
                    (Function::Terminate, 3),
                    (Function::Reset, 2),
                ],
                State::Terminated => &[
                    (Function::Reset, 40),
                    (Function::GetReal, 25),
                    (Function::GetFmuState, 10),
                    (Function::SetFmuState, 15),
                    (Function::GetBooleanStatus, 5),
                ],
                _ => &[(Function::Reset, 50), (Function::SetFmuState, 30), (Function::GetReal, 20)],
            };
            let weights: Vec<u32> = choices.iter().map(|c| c.1).collect();
            choices[self.rng.weighted(&weights)].0
        } else {
            *self.rng.pick(&Function::ALL)
        };
        self.arguments(f, tracked, valid)
    }

    fn arguments(&mut self, f: Function, tracked: &Tracked<'_>, valid: bool) -> Op {
        let state = tracked.state.unwrap_or(State::Instantiated);
        match f {
            Function::SetDebugLogging => {
                let on = self.rng.chance(0.5);
                let (n, categories) = self.random_categories(valid);
                Op::SetDebugLogging { on, n, categories }
            }
            Function::SetupExperiment => {
                let tolerance = if self.rng.chance(0.7) { None } else { Some(random_real(&mut self.rng, None, valid)) };
                let start = match if valid { self.rng.weighted(&[70, 30, 0]) } else { self.rng.weighted(&[60, 20, 20]) }
                {
                    0 => 0.0,
                    1 => self.rng.uniform(0.0, 10.0),
                    _ => *self.rng.pick(&[f64::NAN, f64::INFINITY, -1.0, 1e300, -0.0, -1e300]),
                };
                let stop = match if valid { self.rng.weighted(&[60, 40, 0]) } else { self.rng.weighted(&[60, 25, 15]) }
                {
                    0 => None,
                    1 => Some(start + self.rng.uniform(0.01, 10.0)),
                    _ => Some(*self.rng.pick(&[start - 1.0, f64::NAN, f64::INFINITY, start, f64::NEG_INFINITY])),
                };
                Op::SetupExperiment { tolerance, start, stop }
            }
            Function::EnterInitializationMode => Op::Enter,
            Function::ExitInitializationMode => Op::Exit,
            Function::Terminate => Op::Terminate,
            Function::Reset => Op::Reset,
            Function::CancelStep => Op::CancelStep,
            Function::GetReal | Function::GetInteger | Function::GetBoolean | Function::GetString => {
                let t = value_type(f);
                let (vrs, n) = self.random_vrs(t, valid);
                let out = valid || !self.rng.chance(0.04);
                Op::Get { t, vrs, n, out }
            }
            Function::SetReal | Function::SetInteger | Function::SetBoolean | Function::SetString => {
                let t = value_type(f);
                let (vrs, n) = if valid {
                    // Variables the state allows setting.
                    let allowed: Vec<u32> =
                        drive::settable_in(self.md, t, state).iter().map(|v| v.value_reference).collect();
                    if allowed.is_empty() {
                        (Some(Vec::new()), 0)
                    } else {
                        let n = self.rng.between(1, allowed.len().min(3));
                        (Some((0..n).map(|_| *self.rng.pick(&allowed)).collect()), n)
                    }
                } else {
                    self.random_vrs(t, valid)
                };
                let null_values = !valid && self.rng.chance(0.04);
                let vars: Vec<Option<&ScalarVariable>> =
                    vrs.iter().flatten().take(n).map(|&vr| self.variable(vr)).collect::<Vec<_>>();
                let len = vrs.as_ref().map_or(n, Vec::len);
                let var = |k: usize| vars.get(k).copied().flatten();
                match t {
                    VarType::Real => {
                        let values = values(null_values, len, |k| random_real(&mut self.rng, var(k), valid));
                        Op::SetReal { vrs, n, values }
                    }
                    VarType::Integer => {
                        let values = values(null_values, len, |k| random_integer(&mut self.rng, var(k), valid));
                        Op::SetInteger { vrs, n, values }
                    }
                    VarType::Boolean => {
                        let values = values(null_values, len, |_| random_boolean(&mut self.rng, valid));
                        Op::SetBoolean { vrs, n, values }
                    }
                    _ => {
                        let text = |_| if self.rng.chance(0.2) { None } else { CString::new("text").ok() };
                        Op::SetString { vrs, n, values: values(null_values, len, text) }
                    }
                }
            }
            Function::GetFmuState => {
                let live: Vec<usize> =
                    self.handles.iter().filter(|h| h.live && h.owner == tracked.id).map(|h| h.value).collect();
                let slot = match if valid {
                    self.rng.weighted(&[85, 15, 0, 0])
                } else {
                    self.rng.weighted(&[65, 15, 12, 8])
                } {
                    1 if !live.is_empty() => Some(*self.rng.pick(&live)),
                    2 => Some(self.random_handle(tracked.id)),
                    3 => None,
                    _ => Some(0),
                };
                Op::GetFmuState { slot }
            }
            Function::SetFmuState => {
                let handle = if valid { self.valid_handle(tracked.id) } else { self.random_handle(tracked.id) };
                Op::SetFmuState { handle }
            }
            Function::FreeFmuState => {
                let slot = match if valid { 0 } else { self.rng.weighted(&[75, 12, 13]) } {
                    0 => Some(self.valid_handle(tracked.id)),
                    1 => Some(self.random_handle(tracked.id)),
                    _ => None,
                };
                Op::FreeFmuState { slot }
            }
            Function::SerializedFmuStateSize => {
                let handle = if valid { self.valid_handle(tracked.id) } else { self.random_handle(tracked.id) };
                Op::SerializedSize { handle, out: valid || !self.rng.chance(0.06) }
            }
            Function::SerializeFmuState => {
                let handle = if valid { self.valid_handle(tracked.id) } else { self.random_handle(tracked.id) };
                let known = self.live(handle).and_then(|h| h.size);
                let size = match (known, if valid { 0 } else { self.rng.weighted(&[70, 10, 10, 5, 5]) }) {
                    (Some(n), 0) => n,
                    (Some(n), 1) => n.saturating_sub(1),
                    (Some(n), 2) => n + self.rng.between(1, 16),
                    (_, 3) => 0,
                    _ => self.rng.between(0, 2048),
                };
                Op::Serialize { handle, size, buffer: valid || !self.rng.chance(0.05) }
            }
            Function::DeSerializeFmuState => self.random_blob(valid),
            Function::GetDirectionalDerivative => Op::DirectionalDerivative {
                n_unknown: self.rng.below(3),
                n_known: self.rng.below(3),
                null: !valid && self.rng.chance(0.3),
            },
            Function::SetRealInputDerivatives => {
                Op::SetInputDerivatives { n: self.rng.below(3), null: !valid && self.rng.chance(0.3) }
            }
            Function::GetRealOutputDerivatives => {
                Op::GetOutputDerivatives { n: self.rng.below(3), null: !valid && self.rng.chance(0.3) }
            }
            Function::DoStep => {
                let h = self.random_step(valid);
                let t = self.random_point(tracked.time, h, valid);
                Op::DoStep { t, h, flag: self.rng.chance(0.5) }
            }
            Function::GetStatus
            | Function::GetRealStatus
            | Function::GetIntegerStatus
            | Function::GetBooleanStatus
            | Function::GetStringStatus => {
                let kind = if valid || self.rng.chance(0.8) {
                    match f {
                        Function::GetRealStatus if valid => 2,
                        Function::GetBooleanStatus if valid => 3,
                        _ => self.rng.below(4) as i32,
                    }
                } else {
                    *self.rng.pick(&[-1, 4, 42, i32::MIN, i32::MAX])
                };
                Op::Status { f, kind, out: valid || !self.rng.chance(0.05) }
            }
        }
    }

    /// A live handle of this instance if there is one, else any live one, else 0.
    fn valid_handle(&mut self, owner: usize) -> usize {
        let own: Vec<usize> = self.handles.iter().filter(|h| h.live && h.owner == owner).map(|h| h.value).collect();
        if own.is_empty() { 0 } else { *self.rng.pick(&own) }
    }

    /// Makes the call.
    fn execute(&mut self, i: &Instance<'_>, op: &Op) -> (Observed, Outputs) {
        let md = self.md;
        let mut out = Outputs::default();
        let o = match op {
            Op::SetDebugLogging { on, n, categories } => {
                let refs: Option<Vec<Option<&CStr>>> =
                    categories.as_ref().map(|c| c.iter().map(|s| s.as_deref()).collect());
                let n = refs.as_ref().map_or(*n, Vec::len);
                observe(i, |i| i.set_debug_logging(*on, n, refs.as_deref()))
            }
            Op::SetupExperiment { tolerance, start, stop } => {
                observe(i, |i| i.setup_experiment(*tolerance, *start, *stop))
            }
            Op::Enter => observe(i, Instance::enter_initialization_mode),
            Op::Exit => observe(i, Instance::exit_initialization_mode),
            Op::Terminate => observe(i, Instance::terminate),
            Op::Reset => observe(i, Instance::reset),
            Op::CancelStep => observe(i, Instance::cancel_step),
            Op::Get { t, vrs, n, out: has_out } => {
                let n = *n;
                let vrs = vrs.as_deref();
                match t {
                    VarType::Real => {
                        let mut buf = vec![f64::NAN; n];
                        let o = observe(i, |i| i.get_real(vrs, n, has_out.then_some(&mut buf[..])));
                        out.reals = buf;
                        o
                    }
                    VarType::Integer => {
                        let mut buf = vec![0; n];
                        observe(i, |i| i.get_integer(vrs, n, has_out.then_some(&mut buf[..])))
                    }
                    VarType::Boolean => {
                        let mut buf = vec![-7; n];
                        let o = observe(i, |i| i.get_boolean(vrs, n, has_out.then_some(&mut buf[..])));
                        out.ints = buf;
                        o
                    }
                    _ => {
                        let mut buf = vec![0usize; n];
                        observe(i, |i| i.get_string(vrs, n, has_out.then_some(&mut buf[..])))
                    }
                }
            }
            Op::SetReal { vrs, n, values } => {
                let n = fit(*n, vrs.as_deref(), values.as_deref());
                observe(i, |i| i.set_real(vrs.as_deref(), n, values.as_deref()))
            }
            Op::SetInteger { vrs, n, values } => {
                let n = fit(*n, vrs.as_deref(), values.as_deref());
                observe(i, |i| i.set_integer(vrs.as_deref(), n, values.as_deref()))
            }
            Op::SetBoolean { vrs, n, values } => {
                let n = fit(*n, vrs.as_deref(), values.as_deref());
                observe(i, |i| i.set_boolean(vrs.as_deref(), n, values.as_deref()))
            }
            Op::SetString { vrs, n, values } => {
                let refs: Option<Vec<Option<&CStr>>> =
                    values.as_ref().map(|v| v.iter().map(|s| s.as_deref()).collect());
                let n = fit(*n, vrs.as_deref(), refs.as_deref());
                observe(i, |i| i.set_string(vrs.as_deref(), n, refs.as_deref()))
            }
            Op::GetFmuState { slot } => {
                let mut s = slot.unwrap_or(0);
                let o = observe(i, |i| i.get_fmu_state(slot.is_some().then_some(&mut s)));
                out.slot = slot.map(|_| s);
                o
            }
            Op::SetFmuState { handle } => observe(i, |i| i.set_fmu_state(*handle)),
            Op::FreeFmuState { slot } => {
                let mut s = slot.unwrap_or(0);
                let o = observe(i, |i| i.free_fmu_state(slot.is_some().then_some(&mut s)));
                out.slot = slot.map(|_| s);
                o
            }
            Op::SerializedSize { handle, out: has_out } => {
                let mut size = usize::MAX;
                let o = observe(i, |i| i.serialized_fmu_state_size(*handle, has_out.then_some(&mut size)));
                out.size = has_out.then_some(size);
                o
            }
            Op::Serialize { handle, size, buffer } => {
                let mut buf = vec![0u8; *size];
                let o = observe(i, |i| i.serialize_fmu_state(*handle, *size, buffer.then_some(&mut buf[..])));
                out.bytes = Some(buf);
                o
            }
            Op::DeSerialize { bytes, size, slot, .. } => {
                let mut s = 0usize;
                let o = observe(i, |i| i.de_serialize_fmu_state(bytes.as_deref(), *size, slot.then_some(&mut s)));
                out.slot = slot.then_some(s);
                o
            }
            Op::DirectionalDerivative { n_unknown, n_known, null } => {
                let reals: Vec<u32> = md.of_type(VarType::Real).map(|v| v.value_reference).collect();
                let pick = |k: usize| reals.iter().copied().cycle().take(k).collect::<Vec<u32>>();
                if *null {
                    observe(i, |i| i.get_directional_derivative(None, *n_unknown, None, *n_known, None, None))
                } else {
                    drive::directional_derivative(i, &pick(*n_unknown), &pick(*n_known))
                }
            }
            Op::SetInputDerivatives { n, null } => {
                let vrs: Vec<u32> = (0..*n as u32).collect();
                let (order, values) = (vec![1; *n], vec![0.5; *n]);
                if *null {
                    observe(i, |i| i.set_real_input_derivatives(None, *n, None, None))
                } else {
                    observe(i, |i| i.set_real_input_derivatives(Some(&vrs), *n, Some(&order), Some(&values)))
                }
            }
            Op::GetOutputDerivatives { n, null } => {
                let vrs: Vec<u32> = (0..*n as u32).collect();
                let order = vec![1; *n];
                let mut values = vec![0.0; *n];
                if *null {
                    observe(i, |i| i.get_real_output_derivatives(None, *n, None, None))
                } else {
                    observe(i, |i| i.get_real_output_derivatives(Some(&vrs), *n, Some(&order), Some(&mut values)))
                }
            }
            Op::DoStep { t, h, flag } => observe(i, |i| i.do_step(*t, *h, *flag)),
            Op::Status { f, kind, out: has_out } => {
                let (mut s, mut x, mut v, mut p): (fmi2Status, f64, i32, usize) = (-1, f64::NAN, -7, 0);
                let o = match f {
                    Function::GetStatus => observe(i, |i| i.get_status(*kind, has_out.then_some(&mut s))),
                    Function::GetRealStatus => observe(i, |i| i.get_real_status(*kind, has_out.then_some(&mut x))),
                    Function::GetIntegerStatus => {
                        observe(i, |i| i.get_integer_status(*kind, has_out.then_some(&mut v)))
                    }
                    Function::GetBooleanStatus => {
                        observe(i, |i| i.get_boolean_status(*kind, has_out.then_some(&mut v)))
                    }
                    _ => observe(i, |i| i.get_string_status(*kind, has_out.then_some(&mut p))),
                };
                out.reals = vec![x];
                out.ints = vec![v];
                o
            }
        };
        (o, out)
    }

    /// Why the host knows `op` to be invalid whatever the state (so fmi2OK would be wrong).
    fn invalid(&self, op: &Op, tracked: &Tracked<'_>) -> Option<String> {
        let md = self.md;
        let state = tracked.state;
        let arrays = |vrs: &Option<Vec<u32>>, n: usize, values_null: bool| -> Option<String> {
            if n > 0 && (vrs.is_none() || values_null) {
                return Some("a NULL array with n > 0".into());
            }
            None
        };
        let vrs_bad = |vrs: &Option<Vec<u32>>, n: usize, t: VarType| -> Option<String> {
            let vrs = vrs.as_ref()?;
            vrs.iter()
                .take(n)
                .find(|&&vr| !md.has(vr, t))
                .map(|vr| format!("value reference {vr} is not a {}", t.name()))
        };
        let settable = |vrs: &Option<Vec<u32>>, n: usize| -> Option<String> {
            let vrs = vrs.as_ref()?;
            for &vr in vrs.iter().take(n) {
                let v = md.variables.iter().find(|v| v.value_reference == vr)?;
                // Footnotes 1 and 3: initial exact (or approx, Instantiated only) variables
                // may be set before initialization ends.
                let before_init = match state {
                    Some(State::Instantiated) => v.settable_before_initialization(false),
                    Some(State::InitializationMode) => v.settable_before_initialization(true),
                    _ => false,
                };
                if !v.is_settable() && !before_init {
                    return Some(format!("{} is not settable", v.name));
                }
                let in_steps = v.causality == Causality::Input || v.variability == Variability::Tunable;
                if state == Some(State::StepComplete) && !in_steps {
                    return Some(format!("{} may not be set in StepComplete", v.name));
                }
            }
            None
        };
        let handle_bad = |h: usize| -> Option<String> {
            if h == 0 {
                Some("FMUstate is NULL".into())
            } else if self.live(h).is_none() {
                Some(format!("FMUstate {h:#x} is not live (freed, or never handed out)"))
            } else {
                None
            }
        };
        match op {
            Op::SetDebugLogging { n, categories, .. } => match categories {
                None if *n > 0 => Some("categories NULL with n > 0".into()),
                Some(c) => c.iter().find_map(|c| match c {
                    None => Some("a NULL category".into()),
                    Some(name) if !md.log_categories.iter().any(|k| k.as_bytes() == name.to_bytes()) => {
                        (name.to_bytes() != b"logAll").then(|| format!("unknown category {name:?}"))
                    }
                    _ => None,
                }),
                _ => None,
            },
            Op::SetupExperiment { start, stop, .. } => {
                if !start.is_finite() {
                    Some("startTime not finite".into())
                } else if stop.is_some_and(|s| s.is_nan() || s < *start) {
                    Some("stopTime before startTime".into())
                } else {
                    None
                }
            }
            Op::Get { t, vrs, n, out } => arrays(vrs, *n, !out).or_else(|| vrs_bad(vrs, *n, *t)),
            Op::SetReal { vrs, n, values } => arrays(vrs, *n, values.is_none())
                .or_else(|| vrs_bad(vrs, *n, VarType::Real))
                .or_else(|| settable(vrs, *n))
                .or_else(|| {
                    values.as_ref()?.iter().take(*n).find(|x| !x.is_finite()).map(|x| format!("non-finite Real {x}"))
                }),
            Op::SetInteger { vrs, n, values } => arrays(vrs, *n, values.is_none())
                .or_else(|| vrs_bad(vrs, *n, VarType::Integer))
                .or_else(|| settable(vrs, *n)),
            Op::SetBoolean { vrs, n, values } => arrays(vrs, *n, values.is_none())
                .or_else(|| vrs_bad(vrs, *n, VarType::Boolean))
                .or_else(|| settable(vrs, *n)),
            Op::SetString { vrs, n, values } => {
                arrays(vrs, *n, values.is_none()).or_else(|| vrs_bad(vrs, *n, VarType::String))
            }
            Op::GetFmuState { slot } => match slot {
                None => Some("FMUstate pointer NULL".into()),
                Some(0) => None,
                Some(h) => handle_bad(*h).map(|e| format!("reuse: {e}")),
            },
            Op::SetFmuState { handle } => handle_bad(*handle),
            Op::FreeFmuState { slot } => match slot {
                None => Some("FMUstate pointer NULL".into()),
                Some(0) => None,
                Some(h) => handle_bad(*h),
            },
            Op::SerializedSize { handle, out } => {
                handle_bad(*handle).or_else(|| (!out).then(|| "size pointer NULL".to_owned()))
            }
            Op::Serialize { handle, size, buffer } => handle_bad(*handle).or_else(|| {
                if !buffer && *size > 0 {
                    return Some("buffer NULL".into());
                }
                let need = self.live(*handle)?.size?;
                (*size < need).then(|| format!("buffer of {size} bytes for a state of {need}"))
            }),
            Op::DeSerialize { bytes, size, slot, source } => {
                if bytes.is_none() && *size > 0 {
                    Some("bytes NULL".into())
                } else if !slot {
                    Some("FMUstate pointer NULL".into())
                } else if *size == 0 {
                    Some("empty serialized state".into())
                } else if matches!(source, BlobSource::Random) {
                    Some("random bytes".into())
                } else {
                    None
                }
            }
            Op::DoStep { t, h, .. } => {
                if !(h.is_finite() && *h > 0.0) {
                    Some(format!("step size {h}"))
                } else if !t.is_finite() {
                    Some(format!("communication point {t}"))
                } else {
                    let time = tracked.time?;
                    ((t - time).abs() > 1e-6 * time.abs().max(1.0))
                        .then(|| format!("communication point {t} does not continue {time}"))
                }
            }
            Op::Status { kind, out, .. } => {
                if !(0..=3).contains(kind) {
                    Some(format!("{kind} is not an fmi2StatusKind"))
                } else if !out {
                    Some("value pointer NULL".into())
                } else {
                    None
                }
            }
            Op::DirectionalDerivative { .. }
            | Op::SetInputDerivatives { .. }
            | Op::GetOutputDerivatives { .. }
            | Op::Enter
            | Op::Exit
            | Op::Terminate
            | Op::Reset
            | Op::CancelStep => None,
        }
    }

    /// Counts one call; returns its status.
    fn count(&mut self, f: &str, status: Status) -> Status {
        self.stats.count(f, status);
        status
    }

    /// Learns the state of `t` by probing, if unknown; then its time, if needed and possible.
    fn resolve(&mut self, t: &mut Tracked<'_>) -> bool {
        if t.state.is_none() {
            let (result, statuses) = drive::probe_with_statuses(&t.instance);
            for (f, status) in crate::standard::PROBES.into_iter().zip(statuses) {
                self.stats.count(f.c_name(), status);
                self.stats.probe_calls += 1;
            }
            match result {
                Ok(state) => {
                    self.note(format!("  (probe: {state})"));
                    t.state = Some(state);
                }
                Err(e) => {
                    self.fail(format!("instance {}: state unknown: {e}", t.instance.name));
                    return false;
                }
            }
        }
        if t.time.is_none() && matches!(t.state, Some(State::StepComplete | State::StepFailed | State::Terminated)) {
            let mut time = f64::NAN;
            let status = t.instance.get_real_status(crate::ffi::fmi2LastSuccessfulTime, Some(&mut time));
            self.count("fmi2GetRealStatus", status);
            self.stats.probe_calls += 1;
            let outside = t.failed_step.filter(|_| t.state == Some(State::StepFailed)).filter(|&(a, b)| {
                let tolerance = 1e-12 * b.abs().max(1.0);
                !(time >= a - tolerance && time <= b + tolerance)
            });
            if let Some((a, b)) = outside {
                self.fail(format!("in StepFailed: fmi2LastSuccessfulTime {time} outside the failed step [{a}, {b}]"));
            }
            if status == Status::Ok && time.is_finite() {
                t.time = Some(time);
            } else {
                self.fail(format!("fmi2GetRealStatus(fmi2LastSuccessfulTime) returned {status}, {time}"));
            }
        }
        true
    }

    /// One call on `all[k]`, checked; the model updated.
    fn step(&mut self, all: &mut [Tracked<'a>], k: usize) {
        self.progress.begin(&format!("{}: probing its state", all[k].instance.name));
        self.step_inner(all, k);
        self.progress.end();
    }

    fn step_inner(&mut self, all: &mut [Tracked<'a>], k: usize) {
        {
            let t = &mut all[k];
            if !self.resolve(t) {
                t.state = None;
                return;
            }
        }
        let valid = self.rng.chance(0.45);
        let op = self.generate(&all[k], valid);
        let state_name = all[k].state.map_or("unknown".to_owned(), |s| s.to_string());
        *self.stats.by_state.entry(state_name).or_default() += 1;
        let line = format!("{}: {}", all[k].instance.name, op.describe());
        if self.trace {
            eprintln!("[{} seq {}] {line}", self.stats.fmu, self.sequence);
        }
        self.progress.begin(&line);
        let before_other: Vec<usize> = all.iter().map(|t| t.instance.recorder().len()).collect();
        let (o, out) = self.execute(&all[k].instance, &op);
        let f = op.function();
        self.count(f.c_name(), o.status);
        self.note(format!("{} #{}: {} -> {}", all[k].instance.name, all[k].id, op.describe(), o.status));
        if !o.messages.is_empty() {
            self.note(format!("    logged: {}", drive::describe_messages(&o.messages)));
        }
        for (j, t) in all.iter().enumerate() {
            if j != k && t.instance.recorder().len() != before_other[j] {
                self.fail(format!("a call on {} logged to instance {}", all[k].instance.name, t.instance.name));
            }
        }
        let t = &all[k];
        let name = t.instance.name.clone();
        let state = t.state;
        // Status itself.
        match o.status {
            Status::Ok | Status::Warning | Status::Error => {}
            Status::Discard if f.is_status_query() => {}
            // The slave computed only part of the step (or ends the simulation): StepFailed.
            Status::Discard if f == Function::DoStep => {}
            other => self.fail(format!("{}: status {other}, which this FMU may never return", op.describe())),
        }
        if o.status == Status::Error && !o.has_error_message() {
            self.fail(format!("{}: fmi2Error without an error message", op.describe()));
        }
        for p in o.message_problems(&name) {
            self.fail(format!("{}: {p}", op.describe()));
        }
        // The calling sequence.
        if let Some(s) = state {
            if !f.allowed_in(s) && !o.is_illegal() {
                self.fail(format!(
                    "{} in {s}: not allowed by the standard, but returned {} ({:?}) instead of an illegal call sequence",
                    op.describe(),
                    o.status,
                    o.first_text()
                ));
            }
            if f.allowed_in(s) && o.is_illegal() {
                self.fail(format!("{} in {s}: allowed by the standard but rejected as illegal", op.describe()));
            }
        }
        let invalid = self.invalid(&op, t);
        if o.status == Status::Ok {
            if let Some(why) = &invalid {
                self.fail(format!("{}: returned fmi2OK although {why}", op.describe()));
            }
        }
        if o.status == Status::Ok {
            self.check_values(&op, &out, t);
        }
        if let Op::DeSerialize { source: BlobSource::Mutated, .. } = op {
            if o.status == Status::Ok {
                self.stats.mutated_accepted += 1;
            } else {
                self.stats.mutated_rejected += 1;
            }
        }
        self.update(all, k, &op, &o, &out);
    }

    fn check_values(&mut self, op: &Op, out: &Outputs, t: &Tracked<'_>) {
        match op {
            // In Error the values are "usable for debugging only" (footnote 7): a diverged
            // controller may show its infinite command there.
            Op::Get { t: VarType::Real, vrs: Some(vrs), n, .. } if t.state != Some(State::Error) => {
                for (vr, x) in vrs.iter().zip(&out.reals).take(*n) {
                    if !x.is_finite() {
                        let name = self.variable(*vr).map_or("?", |v| v.name.as_str());
                        self.fail(format!("{}: {name} (vr {vr}) = {x} read with fmi2OK", op.describe()));
                    }
                }
            }
            Op::Get { t: VarType::Boolean, n, .. } => {
                if let Some(b) = out.ints.iter().take(*n).find(|&&b| b != 0 && b != 1) {
                    self.fail(format!("{}: fmi2Boolean {b} read", op.describe()));
                }
            }
            Op::GetFmuState { slot: Some(before) } => {
                let after = out.slot.unwrap_or(0);
                if after == 0 {
                    self.fail(format!("{}: fmi2OK but no state", op.describe()));
                }
                if *before != 0 && after != *before {
                    self.fail(format!("{}: reuse returned another handle {after:#x}", op.describe()));
                }
            }
            Op::SerializedSize { .. } => {
                if let Some(size) = out.size.filter(|&s| s == 0 || s > 1 << 24) {
                    self.fail(format!("{}: implausible size {size}", op.describe()));
                }
            }
            Op::DeSerialize { .. } if out.slot == Some(0) => {
                self.fail(format!("{}: fmi2OK but no state", op.describe()));
            }
            Op::Status { f: Function::GetRealStatus, kind: 2, .. } => {
                let x = out.reals[0];
                if !x.is_finite() {
                    self.fail(format!("{}: last successful time {x}", op.describe()));
                } else if let Some(time) = t.time.filter(|time| x != *time) {
                    self.fail(format!("{}: last successful time {x}, but the host reached {time}", op.describe()));
                }
            }
            Op::Status { f: Function::GetBooleanStatus, .. } if out.ints[0] != 0 && out.ints[0] != 1 => {
                self.fail(format!("{}: fmi2Boolean {} returned", op.describe(), out.ints[0]));
            }
            _ => {}
        }
    }

    /// Updates the host's model after a call.
    fn update(&mut self, all: &mut [Tracked<'a>], k: usize, op: &Op, o: &Observed, out: &Outputs) {
        let f = op.function();
        let id = all[k].id;
        if o.is_illegal() {
            return;
        }
        let t = &mut all[k];
        if let (Status::Discard, Op::DoStep { t: point, h, .. }) = (o.status, op) {
            // §4.2.4: fmi2Discard from fmi2DoStep leads to StepFailed; the time reached lies in
            // the step, asked from the FMU when needed (and checked to lie there).
            t.state = Some(State::StepFailed);
            t.time = None;
            t.failed_step = Some((*point, point + h));
            return;
        }
        if o.status == Status::Error || o.status == Status::Discard {
            if o.status == Status::Error {
                // A rejected call: the state must be unchanged, unless the model failed.
                let before = t.state;
                t.state = None;
                if !self.resolve(t) {
                    return;
                }
                // The probes read StepFailed as Terminated; a rejected call keeps StepFailed.
                if before == Some(State::StepFailed) && t.state == Some(State::Terminated) {
                    t.state = before;
                }
                if t.state != before {
                    let may_fail = f.may_fail_in_model() && t.state == Some(State::Error);
                    if !may_fail && before.is_some() {
                        self.fail(format!(
                            "{}: rejected, but the state changed from {} to {}",
                            op.describe(),
                            before.map_or("?".into(), |s| s.to_string()),
                            t.state.map_or("?".into(), |s| s.to_string())
                        ));
                    }
                }
            }
            return;
        }
        let state = t.state;
        match op {
            Op::SetupExperiment { start, .. } => {
                t.start = Some(*start);
                t.time = Some(*start);
            }
            Op::Exit => t.time = t.start,
            Op::Reset => {
                t.start = Some(0.0);
                t.time = Some(0.0);
            }
            Op::DoStep { t: point, h, .. } => t.time = Some(point + h),
            Op::SetFmuState { handle } => {
                let record = self.live(*handle).cloned();
                match record {
                    Some(r) => {
                        t.state = r.state;
                        t.start = r.start;
                        t.time = r.time;
                    }
                    None => {
                        t.state = None;
                        t.start = None;
                        t.time = None;
                    }
                }
            }
            Op::GetFmuState { slot: Some(before) } => {
                let value = out.slot.unwrap_or(0);
                let record = Handle { value, owner: id, live: true, state, start: t.start, time: t.time, size: None };
                if *before != 0 {
                    if let Some(h) = self.handles.iter_mut().rev().find(|h| h.value == value && h.live) {
                        *h = Handle { owner: h.owner, ..record };
                    }
                } else {
                    self.add_handle(record);
                }
            }
            Op::FreeFmuState { slot: Some(h) } if *h != 0 => {
                if let Some(r) = self.handles.iter_mut().rev().find(|r| r.value == *h && r.live) {
                    r.live = false;
                }
            }
            Op::SerializedSize { handle, .. } => {
                let size = out.size;
                if let Some(r) = self.handles.iter_mut().rev().find(|r| r.value == *handle && r.live) {
                    r.size = size;
                }
            }
            Op::Serialize { handle, size, buffer: true } => {
                let record = self.live(*handle).cloned();
                if let (Some(r), Some(bytes)) = (record, &out.bytes) {
                    if let Some(need) = r.size.filter(|&n| n <= *size) {
                        let blob = Blob { bytes: bytes[..need].to_vec(), state: r.state, start: r.start, time: r.time };
                        if self.blobs.len() < 24 {
                            self.blobs.push(blob);
                        } else {
                            let at = self.rng.below(self.blobs.len());
                            self.blobs[at] = blob;
                        }
                    }
                }
            }
            Op::DeSerialize { source, .. } => {
                let value = out.slot.unwrap_or(0);
                let (state, start, time) = match source {
                    BlobSource::Valid(b) => (b.state, b.start, b.time),
                    _ => (None, None, None),
                };
                self.add_handle(Handle { value, owner: id, live: true, state, start, time, size: None });
            }
            _ => {}
        }
        if let Some(s) = state.filter(|_| !matches!(op, Op::SetFmuState { .. })) {
            t.state = Some(f.next_state(s));
        }
    }

    fn add_handle(&mut self, record: Handle) {
        // A value the FMU hands out again was freed before (its memory reused): forget the old.
        self.handles.retain(|h| h.value != record.value);
        self.handles.push(record);
        if self.handles.len() > 256 {
            if let Some(at) = self.handles.iter().position(|h| !h.live) {
                self.handles.remove(at);
            }
        }
    }

    fn instantiate_bad(&mut self) {
        let mut args = self.fmu.instantiate_args(&format!("bad{}", self.sequence));
        let (what, logger) = match self.rng.below(8) {
            0 => {
                args.name = Some(CString::default());
                ("empty name", true)
            }
            1 => {
                args.name = None;
                ("NULL name", true)
            }
            2 => {
                let guid = format!("{{{:016x}}}", self.rng.u64());
                args.guid = CString::new(guid).ok();
                ("wrong GUID", true)
            }
            3 => {
                args.guid = None;
                ("NULL GUID", true)
            }
            4 if !self.md.model_exchange => {
                args.fmu_type = fmi2ModelExchange;
                ("ModelExchange, which the FMU does not declare", true)
            }
            4 | 5 => {
                args.fmu_type = *self.rng.pick(&[-1, 2, 7, i32::MAX]);
                ("fmuType not an fmi2Type", true)
            }
            6 => {
                args.callbacks = Callbacks::Null;
                ("NULL functions", false)
            }
            _ => {
                args.callbacks = Callbacks::NoLogger;
                ("NULL logger", false)
            }
        };
        self.note(format!("fmi2Instantiate({what})"));
        self.progress.begin(&format!("fmi2Instantiate({what})"));
        let result = self.fmu.try_instantiate(&args);
        self.progress.end();
        match result {
            Ok(instance) => {
                self.count("fmi2Instantiate", Status::Ok);
                self.fail(format!("fmi2Instantiate({what}) returned an instance"));
                instance.free();
                self.count("fmi2FreeInstance", Status::Ok);
            }
            Err(messages) => {
                self.count("fmi2Instantiate", Status::Error);
                let o = Observed { status: Status::Error, messages };
                let name = args.name.as_ref().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                if logger && !o.has_error_message() {
                    self.fail(format!("fmi2Instantiate({what}) returned NULL without an error message"));
                }
                for p in o.message_problems(&name) {
                    self.fail(format!("fmi2Instantiate({what}): {p}"));
                }
            }
        }
    }

    fn sequence(&mut self, sequence: usize) {
        self.sequence = sequence;
        self.progress.lock().clear();
        if self.rng.chance(0.08) {
            self.instantiate_bad();
        }
        let n = 1 + self.rng.weighted(&[80, 15, 5]);
        let mut all: Vec<Tracked<'a>> = Vec::with_capacity(n);
        for j in 0..n {
            let mut args = self.fmu.instantiate_args(&format!("s{sequence}i{j}"));
            args.logging_on = self.rng.chance(0.1);
            args.visible = self.rng.chance(0.1);
            self.progress.begin("fmi2Instantiate");
            let result = self.fmu.try_instantiate(&args);
            self.progress.end();
            match result {
                Ok(instance) => {
                    self.count("fmi2Instantiate", Status::Ok);
                    self.stats.instances += 1;
                    self.next_id += 1;
                    all.push(Tracked {
                        instance,
                        id: self.next_id,
                        state: Some(State::Instantiated),
                        start: Some(0.0),
                        time: Some(0.0),
                        failed_step: None,
                    });
                }
                Err(messages) => {
                    self.count("fmi2Instantiate", Status::Error);
                    self.fail(format!("fmi2Instantiate failed: {}", drive::describe_messages(&messages)));
                }
            }
        }
        if all.is_empty() {
            return;
        }
        random_calls(self.max_calls, self, &mut all, |f| &mut f.rng, Self::step);
        // Free in a random order; the states of each die with it.
        while !all.is_empty() {
            let t = all.swap_remove(self.rng.below(all.len()));
            let (id, name) = (t.id, t.instance.name.clone());
            self.progress.begin(&format!("fmi2FreeInstance({name})"));
            let messages = t.instance.free_logged();
            self.progress.end();
            self.count("fmi2FreeInstance", Status::Ok);
            self.note(format!("{name}: fmi2FreeInstance"));
            let o = Observed { status: Status::Ok, messages };
            if o.has_error_message() {
                self.fail(format!("fmi2FreeInstance({name}) logged an error: {:?}", o.first_text()));
            }
            for h in self.handles.iter_mut().filter(|h| h.owner == id) {
                h.live = false;
            }
        }
    }
}

/// The type a `fmi2Get…` or `fmi2Set…` accesses.
fn value_type(f: Function) -> VarType {
    match f {
        Function::GetReal | Function::SetReal => VarType::Real,
        Function::GetInteger | Function::SetInteger => VarType::Integer,
        Function::GetBoolean | Function::SetBoolean => VarType::Boolean,
        _ => VarType::String,
    }
}

/// `len` values drawn by `draw` (from each one's index), or NULL (`None`) if `null`.
fn values<T>(null: bool, len: usize, draw: impl FnMut(usize) -> T) -> Option<Vec<T>> {
    (!null).then(|| (0..len).map(draw).collect())
}

/// `n` shrunk to what non-NULL arrays hold (the generator keeps them consistent; this is a
/// guard so the host never passes a short array).
fn fit<A, B>(n: usize, a: Option<&[A]>, b: Option<&[B]>) -> usize {
    let mut n = n;
    if let Some(a) = a {
        n = n.min(a.len());
    }
    if let Some(b) = b {
        n = n.min(b.len());
    }
    n
}

/// What fuzzing one FMU found.
pub type Outcome = (Stats, Vec<Failure>);

/// Fuzzes one FMU, reporting what it is doing to `progress`.
pub fn fuzz_fmu(fmu: &Fmu, config: &Config, progress: &Progress) -> Outcome {
    let mut fuzzer = Fuzzer {
        fmu,
        md: &fmu.md,
        rng: Rng::stream(config.seed, stream_of(&fmu.md.model_name)),
        stats: Stats::new(fmu.file_name()),
        failures: Vec::new(),
        handles: Vec::new(),
        blobs: Vec::new(),
        next_id: 0,
        sequence: 0,
        progress,
        h: fmu.md.step_size(),
        max_calls: config.max_calls.max(1),
        trace: std::env::var_os("FMI_HOST_TRACE").is_some_and(|v| v == "1"),
    };
    run_sequences(config, progress, &mut fuzzer, Fuzzer::sequence, |f| &mut f.stats);
    (fuzzer.stats, fuzzer.failures)
}

/// Fuzzes every FMU, one thread each, under a watchdog: a call that runs longer than
/// `config.call_timeout` is reported as a hang with the calls of its sequence (the thread
/// cannot be stopped, so the caller must exit the process when `run` returns). Returns the
/// report text and whether every check held.
pub fn run(fmus: Vec<Fmu>, config: &Config) -> (String, bool) {
    let started = Instant::now();
    // A hung thread outlives this function, so it shares what it uses.
    let fmus: Vec<Arc<Fmu>> = fmus.into_iter().map(Arc::new).collect();
    let mut hung: Vec<String> = Vec::new();
    let mut hung_partial: Vec<(String, u64, u64)> = Vec::new();
    let results = run_watched(&fmus, config, fuzz_fmu, |k, hang| {
            let Hang { current, history, sequences_done: done, calls } = hang;
            let mut report = format!(
                "HANG {}: in sequence {done} (after {done} complete sequences, {calls} calls), a call has not \
                 returned after {} s: {current}\n  the calls of its sequence:\n",
                fmus[k].file_name(),
                config.call_timeout.as_secs_f64()
            );
            for line in history {
                let _ = writeln!(report, "    {line}");
            }
            let _ = writeln!(report, "    {current}   <- does not return");
            eprint!("{report}");
            hung.push(report);
            hung_partial.push((fmus[k].file_name(), done, calls));
        },
    );
    for fmu in &fmus {
        fmu.remove_files();
    }
    let results: Vec<(Stats, Vec<Failure>)> = results.into_iter().flatten().collect();
    let mut text = String::new();
    let mut total = Stats::default();
    let mut ok = true;
    let _ = writeln!(
        text,
        "fmi-host fuzz: seed {}, {} sequences per FMU, up to {} calls each",
        config.seed, config.sequences, config.max_calls
    );
    for (fmu, done, calls) in &hung_partial {
        let _ = writeln!(
            text,
            "{fmu}: HUNG in sequence {done} after {done} complete sequences and {calls} calls (not in the totals below)"
        );
    }
    for (stats, failures) in &results {
        let _ = writeln!(text, "{stats}");
        total.sequences += stats.sequences;
        total.instances += stats.instances;
        total.calls += stats.calls;
        total.probe_calls += stats.probe_calls;
        total.failures += stats.failures;
        total.mutated_accepted += stats.mutated_accepted;
        total.mutated_rejected += stats.mutated_rejected;
        for (state, n) in &stats.by_state {
            *total.by_state.entry(state.clone()).or_default() += n;
        }
        for (f, by_status) in &stats.histogram {
            for (s, n) in by_status {
                *total.histogram.entry(f.clone()).or_default().entry(s.clone()).or_default() += n;
            }
        }
        ok &= failures.is_empty() && stats.failures == 0;
    }
    ok &= hung.is_empty();
    let statuses = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"];
    let _ = writeln!(
        text,
        "total: {} sequences, {} instances, {} calls ({} probes), {:.1} s wall",
        total.sequences,
        total.instances,
        total.calls,
        total.probe_calls,
        started.elapsed().as_secs_f64()
    );
    let states: Vec<String> = total.by_state.iter().map(|(s, n)| format!("{s} {n}")).collect();
    let _ = writeln!(text, "generated calls by the state they were made in: {}", states.join(", "));
    let _ = writeln!(text, "status histogram (all FMUs):");
    let _ = writeln!(
        text,
        "  {:<30} {:>10} {:>8} {:>8} {:>10} {:>6} {:>8} {:>6}",
        "function", "OK", "Warning", "Discard", "Error", "Fatal", "Pending", "other"
    );
    let mut sums = [0u64; 7];
    for (f, by_status) in &total.histogram {
        let mut row = [0u64; 7];
        for (s, n) in by_status {
            let at = statuses.iter().position(|x| x == s).unwrap_or(6);
            row[at] += n;
        }
        for (a, b) in sums.iter_mut().zip(row) {
            *a += b;
        }
        let _ = writeln!(
            text,
            "  {f:<30} {:>10} {:>8} {:>8} {:>10} {:>6} {:>8} {:>6}",
            row[0], row[1], row[2], row[3], row[4], row[5], row[6]
        );
    }
    let _ = writeln!(
        text,
        "  {:<30} {:>10} {:>8} {:>8} {:>10} {:>6} {:>8} {:>6}",
        "all", sums[0], sums[1], sums[2], sums[3], sums[4], sums[5], sums[6]
    );
    let mut kinds: Vec<(String, u64)> = Vec::new();
    for (stats, _) in &results {
        for (kind, n) in &stats.failure_kinds {
            kinds.push((format!("{}: {kind}", stats.fmu), *n));
        }
    }
    if !kinds.is_empty() {
        kinds.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        let _ = writeln!(text, "\nfailures by kind:");
        for (kind, n) in &kinds {
            let _ = writeln!(text, "  {n:>8}  {kind}");
        }
    }
    for report in &hung {
        let _ = write!(text, "\n{report}");
    }
    for (_, failures) in &results {
        for failure in failures {
            let _ = writeln!(text, "\nFAILURE {} sequence {}: {}", failure.fmu, failure.sequence, failure.message);
            let _ = writeln!(text, "  calls before it:");
            for line in &failure.recent {
                let _ = writeln!(text, "    {line}");
            }
        }
    }
    let _ = writeln!(
        text,
        "\n{}",
        if ok { "fuzz: every check held".to_owned() } else { format!("fuzz: {} failed checks", total.failures) }
    );
    (text, ok)
}
