//! Driving instances into a state, telling which state they are in, and comparing two of them:
//! the building blocks of the matrix and the bad-input table.

use std::fmt::{self, Write as _};

use crate::fmu::{Fmu, Instance};
use crate::recorder::{Message, Status};
use crate::md::{Causality, ModelDescription, ScalarVariable, VarType, Variability};
use crate::standard::{self, PROBES, State};

/// The text every FMU of this project logs for a call the state machine does not allow. The
/// standard does not prescribe a text; this host requires it so the rejection is visible.
pub const ILLEGAL: &str = "Illegal call sequence";

/// What one call returned and logged.
#[derive(Debug, Clone)]
pub struct Observed {
    pub status: Status,
    pub messages: Vec<Message>,
}

impl Observed {
    /// Rejected as an illegal call sequence: `fmi2Error` and a message saying so.
    pub fn is_illegal(&self) -> bool {
        self.status == Status::Error && self.messages.iter().any(|m| m.text.contains(ILLEGAL))
    }

    /// An `fmi2Error` message was logged.
    pub fn has_error_message(&self) -> bool {
        self.messages.iter().any(|m| m.status == Status::Error)
    }

    /// The first message of status Error, else the first message, else "".
    pub fn first_text(&self) -> &str {
        self.messages
            .iter()
            .find(|m| m.status == Status::Error)
            .or(self.messages.first())
            .map_or("", |m| m.text.as_str())
    }

    /// Problems with the messages themselves: another instance's name, a format other than
    /// `"%s"`, or a caught panic (which the FMU reports but which is a bug).
    pub fn message_problems(&self, instance_name: &str) -> Vec<String> {
        let mut problems = Vec::new();
        for m in &self.messages {
            if m.instance_name != instance_name {
                problems
                    .push(format!("message logged under instance name {:?}, not {instance_name:?}", m.instance_name));
            }
            if !m.percent_s {
                problems.push(format!("message not passed as the argument of \"%s\": format {:?}", m.text));
            }
            if m.text.contains("panic") {
                problems.push(format!("the FMU panicked: {:?}", m.text));
            }
        }
        problems
    }
}

/// `fmi2GetDirectionalDerivative` of `unknown` with respect to `known`, seeded with ones.
pub fn directional_derivative(instance: &Instance<'_>, unknown: &[u32], known: &[u32]) -> Observed {
    let dv_known = vec![1.0; known.len()];
    let mut dv_unknown = vec![0.0; unknown.len()];
    observe(instance, |i| {
        i.get_directional_derivative(
            Some(unknown),
            unknown.len(),
            Some(known),
            known.len(),
            Some(&dv_known),
            Some(&mut dv_unknown),
        )
    })
}

/// Runs `call` on `instance` and collects what it logged meanwhile.
pub fn observe<'a>(instance: &Instance<'a>, call: impl FnOnce(&Instance<'a>) -> Status) -> Observed {
    let mark = instance.recorder().len();
    let status = call(instance);
    Observed { status, messages: instance.recorder().since(mark) }
}

/// The state of `instance`, told by which of the three [`PROBES`] calls are rejected as an
/// illegal call sequence. None of them changes anything when it succeeds (no variable, or only
/// a status read), and a rejected call changes nothing (which the matrix checks for every
/// other function); so probing does not disturb what it measures.
pub fn probe(instance: &Instance<'_>) -> Result<State, String> {
    probe_with_statuses(instance).0
}

/// [`probe`], with the statuses of the probe calls made (for counting them).
pub fn probe_with_statuses(instance: &Instance<'_>) -> (Result<State, String>, Vec<Status>) {
    let mut statuses = Vec::with_capacity(3);
    let result = probe_into(instance, &mut statuses);
    (result, statuses)
}

fn probe_into(instance: &Instance<'_>, statuses: &mut Vec<Status>) -> Result<State, String> {
    let mut signature = [false; 3];
    let mut probing = Probing::default();
    for (i, f) in PROBES.into_iter().enumerate() {
        let observed = observe(instance, |inst| match f {
            standard::Function::GetReal => inst.get_real(Some(&[]), 0, Some(&mut [])),
            standard::Function::SetReal => inst.set_real(Some(&[]), 0, Some(&[])),
            _ => {
                let mut b = -1;
                inst.get_boolean_status(crate::ffi::fmi2Terminated, Some(&mut b))
            }
        });
        statuses.push(observed.status);
        signature[i] = probing.answer(f, &observed, &[Status::Ok, Status::Discard], "success")?;
    }
    probing.state(standard::state_from_probes(signature))
}

/// The answers of one probing, co-simulation or Model Exchange, for the error that no state
/// matches them.
#[derive(Debug, Default)]
pub(crate) struct Probing {
    seen: Vec<String>,
}

impl Probing {
    /// Whether the probe `call` was allowed (it returned one of `allowed`, which a failure
    /// names `allowed_name`) or rejected as an illegal call sequence; anything else is an error.
    pub(crate) fn answer(
        &mut self,
        call: impl fmt::Display,
        observed: &Observed,
        allowed: &[Status],
        allowed_name: &str,
    ) -> Result<bool, String> {
        let answer = match observed.status {
            s if allowed.contains(&s) => true,
            Status::Error if observed.is_illegal() => false,
            other => {
                return Err(format!(
                    "probe {call} returned {other} ({:?}), neither {allowed_name} nor an illegal call sequence",
                    observed.first_text()
                ));
            }
        };
        self.seen.push(format!("{call} {}", if answer { "allowed" } else { "illegal" }));
        Ok(answer)
    }

    /// The state the answers tell, if one does.
    pub(crate) fn state<S>(self, state: Option<S>) -> Result<S, String> {
        state.ok_or_else(|| format!("no state matches the probes: {}", self.seen.join(", ")))
    }
}

/// The host's view of one instance: the instance, the time it is at, and its FMU-state
/// capture if one was asked for.
#[derive(Debug)]
pub struct Driven<'a> {
    pub instance: Instance<'a>,
    /// The end of the last step (the next communication point).
    pub time: f64,
    pub capture: Option<Capture>,
}

/// An FMU state taken while driving: its handle, its serialized bytes, the instance state
/// it was taken in, and the time.
#[derive(Debug, Clone)]
pub struct Capture {
    pub handle: usize,
    pub bytes: Vec<u8>,
    pub state: State,
    pub time: f64,
}

/// A value to set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Value {
    pub fn start_of(v: &ScalarVariable) -> Option<Self> {
        match v.var_type {
            VarType::Real => v.start_real().map(Self::Real),
            VarType::Integer => v.start_integer().map(Self::Integer),
            VarType::Boolean => v.start_boolean().map(Self::Boolean),
            _ => None,
        }
    }
}

/// Sets one variable; returns what the call returned and logged.
pub fn set(instance: &Instance<'_>, vr: u32, value: Value) -> Observed {
    observe(instance, |i| match value {
        Value::Real(x) => i.set_real(Some(&[vr]), 1, Some(&[x])),
        Value::Integer(x) => i.set_integer(Some(&[vr]), 1, Some(&[x])),
        Value::Boolean(x) => i.set_boolean(Some(&[vr]), 1, Some(&[i32::from(x)])),
    })
}

/// Fails with the call's description unless it returned `fmi2OK`.
pub fn ok(what: &str, observed: Observed) -> Result<(), String> {
    if observed.status == Status::Ok {
        Ok(())
    } else {
        Err(format!("{what} returned {}: {:?}", observed.status, observed.first_text()))
    }
}

/// Where a driven instance starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// Fresh from fmi2Instantiate.
    Instantiated,
    /// fmi2SetupExperiment (start 0, no stop time) and fmi2EnterInitializationMode.
    InitializationMode,
    /// ... then fmi2ExitInitializationMode and one fmi2DoStep of the default step size.
    StepComplete,
    /// As StepComplete, with stopTime set in fmi2SetupExperiment.
    StepCompleteWithStop(f64),
    /// StepComplete, then fmi2Terminate.
    Terminated,
    /// StepComplete, then fmi2Reset.
    AfterReset,
    /// A parameter the model rejects, then setup, enter and exit initialization (which fails).
    Error,
    /// As StepComplete, but stepping on (default step size, no stopTime) until the `n`-th
    /// fmi2DoStep returns fmi2Discard: the FMU ended the simulation ([`find_step_failed`]).
    StepFailed(usize),
}

impl Start {
    pub fn state(self) -> State {
        match self {
            Self::Instantiated | Self::AfterReset => State::Instantiated,
            Self::InitializationMode => State::InitializationMode,
            Self::StepComplete | Self::StepCompleteWithStop(_) => State::StepComplete,
            Self::Terminated => State::Terminated,
            Self::Error => State::Error,
            Self::StepFailed(_) => State::StepFailed,
        }
    }
}

/// A parameter value that makes fmi2ExitInitializationMode fail (and so the instance enter
/// state Error).
#[derive(Debug, Clone)]
pub struct Poison {
    pub variable: ScalarVariable,
    pub value: Value,
}

impl Poison {
    pub fn describe(&self) -> String {
        let value = match self.value {
            Value::Real(x) => format!("{x}"),
            Value::Integer(x) => x.to_string(),
            Value::Boolean(x) => x.to_string(),
        };
        format!("{} = {value}", self.variable.name)
    }
}

/// Finds a poison for `fmu`: first the known non-physical values of this project's FMUs
/// (from their validation: masses, sample times and the bump's frequency must be > 0), then, for
/// any other FMU, -1 (and 9 for Integers) for each parameter in turn. `Ok(None)`: none of
/// these fails fmi2ExitInitializationMode, so state Error cannot be reached by this host (an
/// error for the FMUs whose known value must work).
pub fn find_poison(fmu: &Fmu) -> Result<Option<Poison>, String> {
    let md = &fmu.md;
    let known: &[(&str, Value)] = match md.model_name.as_str() {
        "VcmQuarterCar" => &[("body_mass", Value::Real(-1.0))],
        "AdrcController" | "PidController" => &[("sample_time", Value::Real(-1.0))],
        "RoadProfile" => &[("bump_frequency", Value::Real(-1.0))],
        _ => &[],
    };
    let mut candidates: Vec<Poison> = known
        .iter()
        .filter_map(|(name, value)| md.by_name(name).map(|v| Poison { variable: v.clone(), value: *value }))
        .collect();
    for v in md.variables.iter().filter(|v| v.causality == Causality::Parameter && v.is_settable()) {
        match v.var_type {
            VarType::Real => candidates.push(Poison { variable: v.clone(), value: Value::Real(-1.0) }),
            VarType::Integer => {
                candidates.push(Poison { variable: v.clone(), value: Value::Integer(9) });
                candidates.push(Poison { variable: v.clone(), value: Value::Integer(-1) });
            }
            _ => {}
        }
    }
    for poison in candidates {
        let instance = fmu.instantiate("poison-search")?;
        let poisoned = set(&instance, poison.variable.value_reference, poison.value).status == Status::Ok
            && instance.setup_experiment(None, 0.0, None) == Status::Ok
            && instance.enter_initialization_mode() == Status::Ok
            && instance.exit_initialization_mode() == Status::Error;
        if poisoned && probe(&instance) == Ok(State::Error) {
            return Ok(Some(poison));
        }
    }
    if known.is_empty() {
        Ok(None)
    } else {
        Err(format!("{}: no parameter value found that fails fmi2ExitInitializationMode", fmu.file_name()))
    }
}

/// What [`find_poison`] tried, for the note of an FMU without one.
pub fn poison_tried(fmu: &Fmu) -> String {
    let n = fmu.md.variables.iter().filter(|v| v.causality == Causality::Parameter && v.is_settable()).count();
    format!(
        "no parameter value the host tries (-1 for each of the {n} settable Real parameters, 9 and -1 for Integers) \
makes fmi2ExitInitializationMode fail"
    )
}

/// The most steps [`find_step_failed`] takes.
const MAX_STEPS_TO_DISCARD: usize = 100_000;

/// Whether `fmu` ends the simulation itself within its default experiment: a fresh instance
/// (fmi2SetupExperiment(startTime 0, no stopTime), enter and exit initialization) steps with
/// the default step size (the inputs of [`input_values`]) up to the default experiment's
/// stopTime; `Ok(Some(n))` if the `n`-th fmi2DoStep returned fmi2Discard (all before it
/// fmi2OK), which the standard says leaves the slave in StepFailed. `Ok(None)` if every step
/// returned fmi2OK until one did not return fmi2Discard, or there is no stopTime.
pub fn find_step_failed(fmu: &Fmu) -> Result<Option<usize>, String> {
    let h = fmu.md.step_size();
    let Some(stop) = fmu.md.default_experiment.stop_time.filter(|t| t.is_finite() && *t > 0.0) else {
        return Ok(None);
    };
    let steps = ((stop / h).ceil() as usize).min(MAX_STEPS_TO_DISCARD);
    let instance = fmu.instantiate("step-failed-search")?;
    let i = &instance;
    initialize(i, None, true, None)?;
    ok("fmi2ExitInitializationMode", observe(i, Instance::exit_initialization_mode))?;
    for k in 0..steps {
        match input_step(i, k, h)?.status {
            Status::Ok => {}
            Status::Discard => return Ok(Some(k + 1)),
            // An error (e.g. an open-loop controller diverging on the host's ramp inputs)
            // ends the search: it is not fmi2Discard.
            _ => return Ok(None),
        }
    }
    Ok(None)
}

/// Tells StepFailed from Terminated, which the three [`PROBES`] read alike, by the one call
/// the standard's table allows in StepFailed but not in Terminated: fmi2Terminate. It changes
/// the state, so it is the last call made on the instance. Other states pass through.
pub fn tell_step_failed(instance: &Instance<'_>, probed: State) -> Result<State, String> {
    if probed != State::Terminated {
        return Ok(probed);
    }
    let o = observe(instance, Instance::terminate);
    match o.status {
        Status::Ok => Ok(State::StepFailed),
        Status::Error if o.is_illegal() => Ok(State::Terminated),
        other => Err(format!(
            "fmi2Terminate (telling StepFailed from Terminated) returned {other} ({:?}), neither fmi2OK nor an illegal call sequence",
            o.first_text()
        )),
    }
}

/// Takes an FMU state now, with its serialized form.
pub fn capture(instance: &Instance<'_>, state: State, time: f64) -> Result<Capture, String> {
    let mut handle = 0usize;
    ok("fmi2GetFMUstate", observe(instance, |i| i.get_fmu_state(Some(&mut handle))))?;
    if handle == 0 {
        return Err("fmi2GetFMUstate returned fmi2OK but no state".into());
    }
    let mut size = 0usize;
    ok("fmi2SerializedFMUstateSize", observe(instance, |i| i.serialized_fmu_state_size(handle, Some(&mut size))))?;
    let mut bytes = vec![0u8; size];
    ok("fmi2SerializeFMUstate", observe(instance, |i| i.serialize_fmu_state(handle, size, Some(&mut bytes))))?;
    Ok(Capture { handle, bytes, state, time })
}

/// Real inputs for step `k` of a continuation: the start value plus a small ramp, different
/// per input, so that the outputs move.
pub fn input_values(md: &ModelDescription, k: usize) -> (Vec<u32>, Vec<f64>) {
    md.variables
        .iter()
        .filter(|v| v.causality == Causality::Input && v.var_type == VarType::Real)
        .enumerate()
        .map(|(i, v)| (v.value_reference, v.start_real().unwrap_or(0.0) + 0.01 * (k + 1) as f64 * (i + 1) as f64))
        .unzip()
}

/// Step `k` (from k·h, of `h`) with the inputs of [`input_values`] for `k` set first: what
/// fmi2DoStep returned.
fn input_step(i: &Instance<'_>, k: usize, h: f64) -> Result<Observed, String> {
    let (vrs, values) = input_values(&i.fmu.md, k);
    ok("fmi2SetReal (inputs)", observe(i, |i| i.set_real(Some(&vrs), vrs.len(), Some(&values))))?;
    Ok(observe(i, |i| i.do_step(k as f64 * h, h, false)))
}

/// The poison a drive to Error needs (`to_error`), or none.
pub(crate) fn poison_for(to_error: bool, poison: Option<&Poison>) -> Result<Option<&Poison>, String> {
    match (to_error, poison) {
        (true, None) => Err("state Error is not reachable: no parameter value fails".into()),
        (true, p) => Ok(p),
        (false, _) => Ok(None),
    }
}

/// The start of both FMI 2.0 drives: the poison set, if any, and with `enter`
/// fmi2SetupExperiment (to `stop`) and fmi2EnterInitializationMode.
pub(crate) fn initialize(
    i: &Instance<'_>,
    poison: Option<&Poison>,
    enter: bool,
    stop: Option<f64>,
) -> Result<(), String> {
    if let Some(poison) = poison {
        ok(&format!("fmi2SetReal etc. {}", poison.describe()), set(i, poison.variable.value_reference, poison.value))?;
    }
    if enter {
        ok("fmi2SetupExperiment", observe(i, |i| i.setup_experiment(None, 0.0, stop)))?;
        ok("fmi2EnterInitializationMode", observe(i, Instance::enter_initialization_mode))?;
    }
    Ok(())
}

/// fmi2ExitInitializationMode with `poison` set: it must fail as a model error (Error).
pub(crate) fn exit_poisoned(i: &Instance<'_>, poison: &Poison) -> Result<(), String> {
    let exit = observe(i, Instance::exit_initialization_mode);
    if exit.status != Status::Error || exit.is_illegal() {
        return Err(format!(
            "fmi2ExitInitializationMode with {} returned {} ({:?}), not a model error",
            poison.describe(),
            exit.status,
            exit.first_text()
        ));
    }
    Ok(())
}

/// Drives a fresh instance named `name` to `start`; with `capture_at_end`, takes an FMU
/// state where the sequence ends (for Error: just before the failing
/// fmi2ExitInitializationMode, as no state can be taken in Error).
pub fn drive<'a>(
    fmu: &'a Fmu,
    name: &str,
    start: Start,
    poison: Option<&Poison>,
    capture_at_end: bool,
) -> Result<Driven<'a>, String> {
    let instance = fmu.instantiate(name)?;
    let h = fmu.md.step_size();
    let mut driven = Driven { instance, time: 0.0, capture: None };
    let i = &driven.instance;
    let stop = match start {
        Start::StepCompleteWithStop(stop) => Some(stop),
        _ => None,
    };
    let poison = poison_for(start == Start::Error, poison)?;
    initialize(i, poison, start != Start::Instantiated, stop)?;
    if let Some(poison) = poison {
        if capture_at_end {
            driven.capture = Some(capture(i, State::InitializationMode, 0.0)?);
        }
        exit_poisoned(i, poison)?;
    } else if let Start::StepFailed(n) = start {
        ok("fmi2ExitInitializationMode", observe(i, Instance::exit_initialization_mode))?;
        for k in 0..n {
            let t = k as f64 * h;
            let step = input_step(i, k, h)?;
            let expected = if k + 1 == n { Status::Discard } else { Status::Ok };
            if step.status != expected {
                return Err(format!("fmi2DoStep({t}, {h}), step {} of {n}, returned {}, expected {expected}", k + 1, step.status));
            }
            // The communication point of the failed step; it reached at most t + h.
            driven.time = t;
        }
    } else if !matches!(start, Start::Instantiated | Start::InitializationMode) {
        ok("fmi2ExitInitializationMode", observe(i, Instance::exit_initialization_mode))?;
        ok("fmi2DoStep", input_step(i, 0, h)?)?;
        driven.time = h;
        match start {
            Start::Terminated => ok("fmi2Terminate", observe(i, Instance::terminate))?,
            Start::AfterReset => {
                ok("fmi2Reset", observe(i, Instance::reset))?;
                driven.time = 0.0;
            }
            _ => {}
        }
    }
    if capture_at_end && driven.capture.is_none() {
        driven.capture = Some(capture(&driven.instance, start.state(), driven.time)?);
    }
    let reached = probe(&driven.instance)?;
    if !standard::probes_alike(reached, start.state()) {
        return Err(format!("driving to {start:?} reached {reached}, not {}", start.state()));
    }
    Ok(driven)
}

/// Every Real, Integer and Boolean value of an instance, read in one call per type.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    pub reals: Vec<u64>,
    pub integers: Vec<i32>,
    pub booleans: Vec<i32>,
}

pub fn read_all(instance: &Instance<'_>) -> Result<Values, String> {
    let md = instance.md();
    let vrs = |t| md.of_type(t).map(|v| v.value_reference).collect::<Vec<_>>();
    let (r, n, b) = (vrs(VarType::Real), vrs(VarType::Integer), vrs(VarType::Boolean));
    let (mut reals, mut integers, mut booleans) = (vec![0.0; r.len()], vec![0; n.len()], vec![0; b.len()]);
    ok("fmi2GetReal (all)", observe(instance, |i| i.get_real(Some(&r), r.len(), Some(&mut reals))))?;
    ok("fmi2GetInteger (all)", observe(instance, |i| i.get_integer(Some(&n), n.len(), Some(&mut integers))))?;
    ok("fmi2GetBoolean (all)", observe(instance, |i| i.get_boolean(Some(&b), b.len(), Some(&mut booleans))))?;
    Ok(Values { reals: reals.iter().map(|x| x.to_bits()).collect(), integers, booleans })
}

/// Names the first differing variable of two [`Values`].
pub fn difference(md: &ModelDescription, a: &Values, b: &Values) -> Option<String> {
    let name = |t, i| md.of_type(t).nth(i).map_or("?", |v| v.name.as_str()).to_owned();
    for (i, (x, y)) in a.reals.iter().zip(&b.reals).enumerate() {
        if x != y {
            return Some(format!("{} = {} vs {}", name(VarType::Real, i), f64::from_bits(*x), f64::from_bits(*y)));
        }
    }
    for (i, (x, y)) in a.integers.iter().zip(&b.integers).enumerate() {
        if x != y {
            return Some(format!("{} = {x} vs {y}", name(VarType::Integer, i)));
        }
    }
    for (i, (x, y)) in a.booleans.iter().zip(&b.booleans).enumerate() {
        if x != y {
            return Some(format!("{} = {x} vs {y}", name(VarType::Boolean, i)));
        }
    }
    None
}

/// Runs both instances from `state` the same way (initialising first if needed, then
/// `steps` steps with the same inputs) and requires every step to succeed and every variable
/// to be bit-for-bit equal after each one. In Terminated only the values are compared.
pub fn run_twins<'f>(a: &mut Driven<'f>, b: &mut Driven<'f>, state: State, steps: usize) -> Result<(), String> {
    let md = a.instance.md();
    let h = md.step_size();
    if a.time != b.time {
        return Err(format!("the twins are at different times ({} and {})", a.time, b.time));
    }
    for d in [&mut *a, &mut *b] {
        let i = &d.instance;
        if state == State::Instantiated {
            ok("fmi2SetupExperiment", observe(i, |i| i.setup_experiment(None, 0.0, None)))?;
            ok("fmi2EnterInitializationMode", observe(i, Instance::enter_initialization_mode))?;
        }
        if matches!(state, State::Instantiated | State::InitializationMode) {
            ok("fmi2ExitInitializationMode", observe(i, Instance::exit_initialization_mode))?;
            d.time = 0.0;
        }
    }
    let compare = |a: &Driven<'_>, b: &Driven<'_>, when: &str| -> Result<(), String> {
        let (va, vb) = (read_all(&a.instance)?, read_all(&b.instance)?);
        match difference(md, &va, &vb) {
            Some(diff) => Err(format!("{when}: differs from its twin: {diff}")),
            None => Ok(()),
        }
    };
    compare(a, b, "before stepping")?;
    if state == State::Terminated {
        return Ok(());
    }
    for k in 1..=steps {
        let (vrs, values) = input_values(md, k);
        for d in [&mut *a, &mut *b] {
            let i = &d.instance;
            ok("fmi2SetReal (inputs)", observe(i, |i| i.set_real(Some(&vrs), vrs.len(), Some(&values))))?;
            let t = d.time;
            ok(&format!("fmi2DoStep({t}, {h})"), observe(i, |i| i.do_step(t, h, false)))?;
            d.time = t + h;
        }
        compare(a, b, &format!("after step {k}"))?;
    }
    Ok(())
}

/// Variables of type `t` that the standard's footnotes allow setting in `state` (1: initial
/// exact/approx, i.e. parameters and, where declared so, other variables such as outputs that
/// are states; 3: initial exact, and inputs; 6: inputs and tunable parameters), or, for a
/// state that allows no setting, every settable one.
pub fn settable_in(md: &ModelDescription, t: VarType, state: State) -> Vec<&ScalarVariable> {
    let parameter = |v: &ScalarVariable| {
        v.causality == Causality::Parameter && matches!(v.variability, Variability::Fixed | Variability::Tunable)
    };
    md.of_type(t)
        .filter(|v| v.start.is_some())
        .filter(|v| match state {
            State::Instantiated => parameter(v) || v.settable_before_initialization(false),
            State::InitializationMode => {
                parameter(v) || v.causality == Causality::Input || v.settable_before_initialization(true)
            }
            State::StepComplete => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
            }
            _ => v.is_settable(),
        })
        .collect()
}

/// Variables of type `t` that may be read in `state` (footnote 2: outputs in
/// InitializationMode; all otherwise).
pub fn gettable_in(md: &ModelDescription, t: VarType, state: State) -> Vec<&ScalarVariable> {
    md.of_type(t).filter(|v| state != State::InitializationMode || v.causality == Causality::Output).collect()
}

/// A short description of messages for reports.
pub fn describe_messages(messages: &[Message]) -> String {
    let mut s = String::new();
    for m in messages {
        let _ = write!(s, "[{} {}] {}; ", m.status, m.category, m.text);
    }
    s
}
