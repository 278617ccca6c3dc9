//! `fmi-host matrix`: every function in every state (the call × state matrix) and a table of
//! bad inputs, each checked against the standard, written as markdown.
//!
//! How a cell is measured: a fresh instance is driven to the column's state by a fixed
//! sequence ([`drive::drive`]); [`drive::probe`] confirms the state; the function is called
//! once with valid arguments; [`drive::probe`] then tells the state afterwards. The probe is
//! three calls that change nothing (`fmi2GetReal` and `fmi2SetReal` with no variable,
//! `fmi2GetBooleanStatus(fmi2Terminated)`), allowed by the standard in three different sets
//! of states, so which of them come back as "Illegal call sequence" names the state.

use std::ffi::{CStr, CString};
use std::fmt::Write as _;

use crate::drive::{self, Driven, Observed, Poison, Start, Value, observe, probe};
use crate::ffi::{fmi2CoSimulation, fmi2DoStepStatus, fmi2LastSuccessfulTime, fmi2ModelExchange, fmi2PendingStatus};
use crate::ffi::{fmi2Status, fmi2Terminated};
use crate::fmu::{Callbacks, Fmu, Instance};
use crate::recorder::Status;
use crate::md::{Causality, VarType, Variability};
use crate::mutate::{self, Mutation};
use crate::standard::{Function, State};

/// The columns of the matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    AfterReset,
}

impl Column {
    pub const ALL: [Column; 7] = [
        Self::Instantiated,
        Self::InitializationMode,
        Self::StepComplete,
        Self::StepFailed,
        Self::Terminated,
        Self::Error,
        Self::AfterReset,
    ];

    /// How the host reaches the column's state for `s`; `None` where it cannot.
    pub(crate) fn start(self, s: &Subject<'_>) -> Option<Start> {
        Some(match self {
            Self::Instantiated => Start::Instantiated,
            Self::InitializationMode => Start::InitializationMode,
            Self::StepComplete => Start::StepComplete,
            Self::StepFailed => Start::StepFailed(s.step_failed?),
            Self::Terminated => Start::Terminated,
            Self::Error if s.poison.is_some() => Start::Error,
            Self::Error => return None,
            Self::AfterReset => Start::AfterReset,
        })
    }

    pub(crate) fn title(self) -> &'static str {
        match self {
            Self::Instantiated => "Instantiated",
            Self::InitializationMode => "InitializationMode",
            Self::StepComplete => "StepComplete",
            Self::StepFailed => "StepFailed",
            Self::Terminated => "Terminated",
            Self::Error => "Error",
            Self::AfterReset => "after fmi2Reset",
        }
    }
}

/// One FMU under test with what the tables need about it.
pub(crate) struct Subject<'a> {
    pub(crate) fmu: &'a Fmu,
    /// `None`: no parameter value fails fmi2ExitInitializationMode, so state Error is not
    /// reachable ([`drive::find_poison`]).
    pub(crate) poison: Option<Poison>,
    /// The fmi2DoStep that returns fmi2Discard, if the FMU ends the simulation itself within
    /// its default experiment ([`drive::find_step_failed`]): state StepFailed is reachable.
    pub(crate) step_failed: Option<usize>,
    /// A serialized state of another FMU, for "state of another FMU".
    pub(crate) foreign: Option<(String, Vec<u8>)>,
}

/// What the standard (and the model description's capability flags) lead the host to expect
/// of one call, in either interface's table (`S`: its instance states).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Expect<S> {
    /// Not allowed in this state: fmi2Error, "Illegal call sequence" logged, state unchanged.
    Illegal,
    /// A co-simulation-only function on a Model Exchange instance, or a Model Exchange
    /// function on a co-simulation instance: fmi2Error with an error message, state unchanged.
    Refused,
    /// Allowed, but an optional function the FMU declares it does not provide: fmi2Error with
    /// a message, state unchanged. The text says which declaration.
    Unsupported(String),
    /// A status query: fmi2OK with a value, or fmi2Discard (nothing to report), state unchanged.
    Query,
    /// fmi2GetFMUstate in Error: allowed ("7: values usable for debugging only"), but a state
    /// got there cannot be restored (§2.1.3 restarts "from a formerly stored FMU state ... if
    /// fmi2GetFMUstate was called before in non-erroneous state"), so the FMU may refuse with
    /// fmi2Error and a message. State unchanged.
    MayRefuse,
    /// fmi2OK, then this state.
    Succeed(S),
}

/// Checks one observed call against `expected` in `state`; returns the cell text and pushes
/// the failures.
pub(crate) fn judge<S>(
    expected: &Expect<S>,
    valid: &Valid,
    state: impl std::fmt::Display,
    failures: &mut Vec<String>,
) -> String {
    let o = &valid.observed;
    match expected {
        Expect::Illegal => {
            if !o.is_illegal() {
                failures.push(format!(
                    "not allowed in {state} by the standard, expected fmi2Error with \"{}\", got {} ({:?})",
                    drive::ILLEGAL,
                    o.status,
                    o.first_text()
                ));
            }
            "illegal".into()
        }
        Expect::Refused => {
            if o.status != Status::Error || !o.has_error_message() {
                failures.push(format!(
                    "a function of the other interface: expected fmi2Error with a message, got {} ({:?})",
                    o.status,
                    o.first_text()
                ));
            }
            "refused".into()
        }
        Expect::Unsupported(why) => {
            if o.status != Status::Error || !o.has_error_message() || o.is_illegal() {
                failures.push(format!(
                    "unsupported ({why}): expected fmi2Error with a message other than an illegal call sequence, got {} ({:?})",
                    o.status,
                    o.first_text()
                ));
            }
            "unsupported".into()
        }
        Expect::Query => {
            if !matches!(o.status, Status::Ok | Status::Discard) {
                failures.push(format!("status query: expected fmi2OK or fmi2Discard, got {}", o.status));
            }
            o.status.to_string()
        }
        Expect::MayRefuse => match o.status {
            Status::Ok => "OK".into(),
            Status::Error if o.has_error_message() && !o.is_illegal() => "refused".into(),
            other => {
                failures.push(format!("expected fmi2OK or a refusal with a message, got {other}"));
                other.to_string()
            }
        },
        Expect::Succeed(_) => {
            if o.status != Status::Ok {
                failures.push(format!(
                    "allowed by the standard: expected fmi2OK, got {} ({:?})",
                    o.status,
                    o.first_text()
                ));
            }
            format!("{}{}", o.status, if valid.nvr0 { "⁰" } else { "" })
        }
    }
}

fn expect(fmu: &Fmu, f: Function, state: State, saved: Option<State>) -> Expect<State> {
    if !f.allowed_in(state) {
        return Expect::Illegal;
    }
    if let Some(cap) = f.capability().filter(|c| !c.holds(&fmu.md)) {
        return Expect::Unsupported(cap.describe());
    }
    if f.is_status_query() {
        return Expect::Query;
    }
    if f == Function::GetFmuState && state == State::Error {
        return Expect::MayRefuse;
    }
    let next = match (f, saved) {
        (Function::SetFmuState, Some(saved)) => saved,
        _ => f.next_state(state),
    };
    Expect::Succeed(next)
}

/// A valid call of `f` and what it returned.
pub(crate) struct Valid {
    pub(crate) observed: Observed,
    /// A returned value that is wrong although the call succeeded.
    pub(crate) value_problem: Option<String>,
    /// The call passed no variable because none of its type may be used here.
    pub(crate) nvr0: bool,
}

pub(crate) fn needs_capture(f: Function) -> bool {
    matches!(
        f,
        Function::SetFmuState
            | Function::FreeFmuState
            | Function::SerializedFmuStateSize
            | Function::SerializeFmuState
            | Function::DeSerializeFmuState
    )
}

fn vrs_of(vars: &[&crate::md::ScalarVariable]) -> Vec<u32> {
    vars.iter().map(|v| v.value_reference).collect()
}

/// Calls `f` once with valid arguments for `state` (see the legend of the generated file).
pub(crate) fn call_valid(d: &Driven<'_>, f: Function, state: State) -> Valid {
    let i = &d.instance;
    let md = i.md();
    let h = md.step_size();
    let mut problem = None;
    let first = |t: VarType, c: Causality| md.of_type(t).find(|v| v.causality == c).map(|v| v.value_reference);
    // The variables a typed fmi2Get or fmi2Set reads or writes in `state`; none, for a typed
    // function, marks the cell (nvr = 0).
    let (typed, vars) = match f {
        Function::GetReal => (true, drive::gettable_in(md, VarType::Real, state)),
        Function::GetInteger => (true, drive::gettable_in(md, VarType::Integer, state)),
        Function::GetBoolean => (true, drive::gettable_in(md, VarType::Boolean, state)),
        Function::GetString => (true, drive::gettable_in(md, VarType::String, state)),
        Function::SetReal => (true, drive::settable_in(md, VarType::Real, state)),
        Function::SetInteger => (true, drive::settable_in(md, VarType::Integer, state)),
        Function::SetBoolean => (true, drive::settable_in(md, VarType::Boolean, state)),
        Function::SetString => (true, drive::settable_in(md, VarType::String, state)),
        _ => (false, Vec::new()),
    };
    let mut nvr0 = typed && vars.is_empty();
    let vrs = vrs_of(&vars);
    let observed = match f {
        Function::SetDebugLogging => {
            let names: Vec<CString> =
                md.log_categories.iter().take(1).filter_map(|c| CString::new(c.as_str()).ok()).collect();
            let refs: Vec<Option<&CStr>> = names.iter().map(|c| Some(c.as_c_str())).collect();
            observe(i, |i| i.set_debug_logging(true, refs.len(), Some(&refs)))
        }
        Function::SetupExperiment => observe(i, |i| i.setup_experiment(None, 0.0, None)),
        Function::EnterInitializationMode => observe(i, Instance::enter_initialization_mode),
        Function::ExitInitializationMode => observe(i, Instance::exit_initialization_mode),
        Function::Terminate => observe(i, Instance::terminate),
        Function::Reset => observe(i, Instance::reset),
        Function::CancelStep => observe(i, Instance::cancel_step),
        Function::GetReal => {
            let mut out = vec![f64::NAN; vrs.len()];
            let o = observe(i, |i| i.get_real(Some(&vrs), vrs.len(), Some(&mut out)));
            // In Error the values are "usable for debugging only" (footnote 7).
            if o.status == Status::Ok && state != State::Error && out.iter().any(|x| !x.is_finite()) {
                problem = Some(format!("non-finite value read: {out:?}"));
            }
            o
        }
        Function::GetInteger => {
            let mut out = vec![0; vrs.len()];
            observe(i, |i| i.get_integer(Some(&vrs), vrs.len(), Some(&mut out)))
        }
        Function::GetBoolean => {
            let mut out = vec![-1; vrs.len()];
            let o = observe(i, |i| i.get_boolean(Some(&vrs), vrs.len(), Some(&mut out)));
            if o.status == Status::Ok && out.iter().any(|&b| b != 0 && b != 1) {
                problem = Some(format!("fmi2Boolean values other than fmi2True/fmi2False: {out:?}"));
            }
            o
        }
        Function::GetString => {
            let mut out = vec![0usize; vrs.len()];
            observe(i, |i| i.get_string(Some(&vrs), vrs.len(), Some(&mut out)))
        }
        Function::SetReal => {
            let values: Vec<f64> = vars.iter().filter_map(|v| v.start_real()).collect();
            observe(i, |i| i.set_real(Some(&vrs), vrs.len(), Some(&values)))
        }
        Function::SetInteger => {
            let values: Vec<i32> = vars.iter().filter_map(|v| v.start_integer()).collect();
            observe(i, |i| i.set_integer(Some(&vrs), vrs.len(), Some(&values)))
        }
        Function::SetBoolean => {
            let values: Vec<i32> = vars.iter().filter_map(|v| v.start_boolean()).map(i32::from).collect();
            observe(i, |i| i.set_boolean(Some(&vrs), vrs.len(), Some(&values)))
        }
        Function::SetString => {
            let owned: Vec<CString> =
                vars.iter().map(|v| CString::new(v.start.clone().unwrap_or_default()).unwrap_or_default()).collect();
            let values: Vec<Option<&CStr>> = owned.iter().map(|s| Some(s.as_c_str())).collect();
            observe(i, |i| i.set_string(Some(&vrs), vrs.len(), Some(&values)))
        }
        Function::GetFmuState => {
            let mut slot = 0usize;
            let o = observe(i, |i| i.get_fmu_state(Some(&mut slot)));
            if o.status == Status::Ok && slot == 0 {
                problem = Some("fmi2OK but *FMUstate is NULL".into());
            }
            o
        }
        Function::SetFmuState => {
            let c = d.capture.as_ref().expect("captured");
            observe(i, |i| i.set_fmu_state(c.handle))
        }
        Function::FreeFmuState => {
            let mut slot = d.capture.as_ref().expect("captured").handle;
            observe(i, |i| i.free_fmu_state(Some(&mut slot)))
        }
        Function::SerializedFmuStateSize => {
            let c = d.capture.as_ref().expect("captured");
            let mut size = 0;
            let o = observe(i, |i| i.serialized_fmu_state_size(c.handle, Some(&mut size)));
            if o.status == Status::Ok && size != c.bytes.len() {
                problem = Some(format!("size {size}, but {} a moment ago", c.bytes.len()));
            }
            o
        }
        Function::SerializeFmuState => {
            let c = d.capture.as_ref().expect("captured");
            let mut bytes = vec![0u8; c.bytes.len()];
            let o = observe(i, |i| i.serialize_fmu_state(c.handle, bytes.len(), Some(&mut bytes)));
            if o.status == Status::Ok && bytes != c.bytes {
                problem = Some("the bytes differ from a moment ago".into());
            }
            o
        }
        Function::DeSerializeFmuState => {
            let c = d.capture.as_ref().expect("captured");
            let mut slot = 0usize;
            let o = observe(i, |i| i.de_serialize_fmu_state(Some(&c.bytes), c.bytes.len(), Some(&mut slot)));
            if o.status == Status::Ok && slot == 0 {
                problem = Some("fmi2OK but *FMUstate is NULL".into());
            }
            o
        }
        Function::GetDirectionalDerivative => {
            let unknown: Vec<u32> = first(VarType::Real, Causality::Output).into_iter().collect();
            let known: Vec<u32> = first(VarType::Real, Causality::Input).into_iter().collect();
            drive::directional_derivative(i, &unknown, &known)
        }
        Function::SetRealInputDerivatives => {
            let vrs: Vec<u32> = first(VarType::Real, Causality::Input).into_iter().collect();
            nvr0 = vrs.is_empty();
            let (order, values) = (vec![1; vrs.len()], vec![0.0; vrs.len()]);
            observe(i, |i| i.set_real_input_derivatives(Some(&vrs), vrs.len(), Some(&order), Some(&values)))
        }
        Function::GetRealOutputDerivatives => {
            let vrs: Vec<u32> = first(VarType::Real, Causality::Output).into_iter().collect();
            let order = vec![1; vrs.len()];
            let mut out = vec![0.0; vrs.len()];
            observe(i, |i| i.get_real_output_derivatives(Some(&vrs), vrs.len(), Some(&order), Some(&mut out)))
        }
        Function::DoStep => {
            let t = d.time;
            observe(i, |i| i.do_step(t, h, false))
        }
        Function::GetStatus => {
            let mut s: fmi2Status = -1;
            observe(i, |i| i.get_status(fmi2DoStepStatus, Some(&mut s)))
        }
        Function::GetRealStatus => {
            let mut t = f64::NAN;
            let o = observe(i, |i| i.get_real_status(fmi2LastSuccessfulTime, Some(&mut t)));
            let tolerance = 1e-12 * d.time.abs().max(1.0);
            if state == State::StepFailed {
                // After fmi2Discard the slave computed a part of the step from d.time (§4.2.3).
                if o.status == Status::Ok && !(t >= d.time - tolerance && t <= d.time + h + tolerance) {
                    problem =
                        Some(format!("fmi2LastSuccessfulTime is {t}, outside the failed step [{}, {}]", d.time, d.time + h));
                }
            } else if o.status == Status::Ok && (t - d.time).abs() > tolerance {
                problem = Some(format!("fmi2LastSuccessfulTime is {t}, expected {}", d.time));
            }
            o
        }
        Function::GetIntegerStatus => {
            let mut v = -1;
            observe(i, |i| i.get_integer_status(fmi2DoStepStatus, Some(&mut v)))
        }
        Function::GetBooleanStatus => {
            let mut v = -1;
            let o = observe(i, |i| i.get_boolean_status(fmi2Terminated, Some(&mut v)));
            if o.status == Status::Ok && v != 0 && v != 1 {
                problem = Some(format!("fmi2Terminated is {v}, not an fmi2Boolean"));
            }
            o
        }
        Function::GetStringStatus => {
            let mut v = 0usize;
            observe(i, |i| i.get_string_status(fmi2PendingStatus, Some(&mut v)))
        }
    };
    Valid { observed, value_problem: problem, nvr0 }
}

/// One measured cell.
pub(crate) struct Cell {
    pub(crate) text: String,
    pub(crate) failures: Vec<String>,
}

impl Cell {
    pub(crate) fn pass(text: impl Into<String>) -> Self {
        Self { text: text.into(), failures: Vec::new() }
    }
}

pub(crate) fn measure(s: &Subject<'_>, column: Column, f: Function) -> Cell {
    let Some(start) = column.start(s) else {
        return Cell::pass("unreachable");
    };
    let before = start.state();
    let name = format!("{}-{}-{}", s.fmu.md.model_name, column.title().replace(' ', "_"), f.c_name());
    let driven = match drive::drive(s.fmu, &name, start, s.poison.as_ref(), needs_capture(f)) {
        Ok(d) => d,
        Err(e) => return Cell { text: "**FAIL** (setup)".into(), failures: vec![format!("setup: {e}")] },
    };
    let saved = driven.capture.as_ref().map(|c| c.state);
    let expected = expect(s.fmu, f, before, saved);
    let valid = call_valid(&driven, f, before);
    // Where StepFailed is reachable, a last fmi2Terminate tells it from Terminated.
    let after = probe(&driven.instance)
        .and_then(|a| if s.step_failed.is_some() { drive::tell_step_failed(&driven.instance, a) } else { Ok(a) });
    let o = &valid.observed;
    let mut failures = o.message_problems(&driven.instance.name);
    failures.extend(valid.value_problem.clone());
    let after = match after {
        Ok(a) => a,
        Err(e) => {
            failures.push(format!("state afterwards unknown: {e}"));
            State::Error
        }
    };
    let arrow = |a: State| if a == before { String::new() } else { format!(" → {a}") };
    let text = judge(&expected, &valid, before, &mut failures);
    let expected_after = match expected {
        Expect::Succeed(next) if o.status == Status::Ok => next,
        _ => before,
    };
    if after != expected_after {
        failures.push(format!("state afterwards {after}, expected {expected_after}"));
    }
    let text = format!("{text}{}", arrow(after));
    if failures.is_empty() {
        Cell::pass(text)
    } else {
        let failures = failures.into_iter().map(|e| format!("{f} in {}: {e}", column.title())).collect();
        Cell { text: format!("**FAIL** {text}"), failures }
    }
}

/// `fmi2FreeInstance` in a column: nothing to observe afterwards but that nothing failed.
pub(crate) fn measure_free(s: &Subject<'_>, column: Column) -> Cell {
    let Some(start) = column.start(s) else {
        return Cell::pass("unreachable");
    };
    let name = format!("{}-{}-free", s.fmu.md.model_name, column.title().replace(' ', "_"));
    match drive::drive(s.fmu, &name, start, s.poison.as_ref(), true) {
        Err(e) => Cell { text: "**FAIL** (setup)".into(), failures: vec![format!("setup: {e}")] },
        Ok(d) => free_cell(d.instance, column.title()),
    }
}

/// Frees a driven instance: nothing may fail and nothing may be logged as an error (`place`
/// names its column in a failure), in both standards' matrices of FMI 2.0.
pub(crate) fn free_cell(instance: Instance<'_>, place: &str) -> Cell {
    let instance_name = instance.name.clone();
    let o = Observed { status: Status::Ok, messages: instance.free_logged() };
    let mut failures = o.message_problems(&instance_name);
    if o.has_error_message() {
        failures.push(format!("fmi2FreeInstance logged an error: {:?}", o.first_text()));
    }
    if failures.is_empty() {
        Cell::pass("freed")
    } else {
        let failures = failures.into_iter().map(|e| format!("fmi2FreeInstance in {place}: {e}"));
        Cell { text: "**FAIL**".into(), failures: failures.collect() }
    }
}

/// How a bad-input case ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum After {
    /// The instance keeps its last good state (and its twin comparison must pass).
    Kept,
    /// The model rejected it: state Error, recovered with fmi2Reset.
    Poisoned,
}

type Run<'a> = Box<dyn Fn(&Driven<'_>) -> Observed + 'a>;

/// Makes the damage done to a serialized state.
type Corruption = Box<dyn Fn(&[u8]) -> Mutation>;

/// One bad input on an instance.
struct Case<'a> {
    what: String,
    call: String,
    start: Start,
    after: After,
    /// `None`: not applicable, with the reason in `call`.
    run: Option<Run<'a>>,
}

fn case<'a>(what: &str, call: String, start: Start, run: impl Fn(&Driven<'_>) -> Observed + 'a) -> Case<'a> {
    Case { what: what.to_owned(), call, start, after: After::Kept, run: Some(Box::new(run)) }
}

fn not_applicable<'a>(what: &str, why: &str) -> Case<'a> {
    Case { what: what.to_owned(), call: why.to_owned(), start: Start::StepComplete, after: After::Kept, run: None }
}

fn capture_of<'d>(d: &'d Driven<'_>) -> &'d drive::Capture {
    d.capture.as_ref().expect("bad-input instances are driven with a capture")
}

/// The bad-input cases for one FMU (variables chosen from its model description).
fn cases<'a>(s: &'a Subject<'a>) -> Vec<Case<'a>> {
    let md = &s.fmu.md;
    let h = md.step_size();
    let find = |t: VarType, c: Causality| md.of_type(t).find(|v| v.causality == c);
    let real_input = find(VarType::Real, Causality::Input);
    let real_output = find(VarType::Real, Causality::Output);
    let fixed =
        |t: VarType| md.of_type(t).find(|v| v.causality == Causality::Parameter && v.variability == Variability::Fixed);
    let real_param = fixed(VarType::Real);
    let any_of = |t: VarType| md.of_type(t).next();
    let unknown = md.max_value_reference() + 1;
    let sc = Start::StepComplete;
    let mut v: Vec<Case<'a>> = Vec::new();

    // A Real that may be set: an input in StepComplete, else a parameter in Instantiated.
    let settable_real =
        real_input.map(|x| (x, Start::StepComplete)).or_else(|| real_param.map(|p| (p, Start::Instantiated)));
    let any_real = any_of(VarType::Real).map(|x| x.value_reference).unwrap_or(0);

    // --- NULL arrays with nvr > 0
    v.push(case("NULL vr array, nvr = 1", "fmi2GetReal(vr=NULL, nvr=1)".into(), sc, |d| {
        observe(&d.instance, |i| i.get_real(None, 1, Some(&mut [0.0])))
    }));
    v.push(case(
        "NULL value array, nvr = 1",
        format!("fmi2GetReal(vr=[{any_real}], nvr=1, value=NULL)"),
        sc,
        move |d| observe(&d.instance, |i| i.get_real(Some(&[any_real]), 1, None)),
    ));
    v.push(case("NULL vr array, nvr = 1", "fmi2SetReal(vr=NULL, nvr=1)".into(), sc, |d| {
        observe(&d.instance, |i| i.set_real(None, 1, Some(&[0.0])))
    }));
    match settable_real {
        Some((x, start)) => {
            let vr = x.value_reference;
            v.push(case(
                "NULL value array, nvr = 1",
                format!("fmi2SetReal(vr=[{vr}] {}, value=NULL)", x.name),
                start,
                move |d| observe(&d.instance, |i| i.set_real(Some(&[vr]), 1, None)),
            ));
        }
        None => v.push(not_applicable("NULL value array, nvr = 1", "fmi2SetReal: no settable Real")),
    }
    v.push(case("NULL vr array, nvr = 1", "fmi2GetInteger(vr=NULL, nvr=1)".into(), sc, |d| {
        observe(&d.instance, |i| i.get_integer(None, 1, Some(&mut [0])))
    }));
    v.push(case("NULL value array, nvr = 1", "fmi2SetInteger(vr=[0], nvr=1, value=NULL)".into(), sc, |d| {
        observe(&d.instance, |i| i.set_integer(Some(&[0]), 1, None))
    }));
    v.push(case("NULL vr array, nvr = 1", "fmi2GetBoolean(vr=NULL, nvr=1)".into(), sc, |d| {
        observe(&d.instance, |i| i.get_boolean(None, 1, Some(&mut [0])))
    }));
    v.push(case("NULL value array, nvr = 1", "fmi2SetBoolean(vr=[0], nvr=1, value=NULL)".into(), sc, |d| {
        observe(&d.instance, |i| i.set_boolean(Some(&[0]), 1, None))
    }));
    v.push(case("NULL vr array, nvr = 1", "fmi2GetString(vr=NULL, nvr=1)".into(), sc, |d| {
        observe(&d.instance, |i| i.get_string(None, 1, Some(&mut [0])))
    }));
    v.push(case("NULL value array, nvr = 1", "fmi2SetString(vr=[0], nvr=1, value=NULL)".into(), sc, |d| {
        observe(&d.instance, |i| i.set_string(Some(&[0]), 1, None))
    }));
    v.push(case("NULL categories, nCategories = 1", "fmi2SetDebugLogging(on, n=1, categories=NULL)".into(), sc, |d| {
        observe(&d.instance, |i| i.set_debug_logging(true, 1, None))
    }));
    v.push(case("a NULL category string", "fmi2SetDebugLogging(on, n=1, [NULL])".into(), sc, |d| {
        observe(&d.instance, |i| i.set_debug_logging(true, 1, Some(&[None])))
    }));
    v.push(case("unknown log category", "fmi2SetDebugLogging(on, n=1, [\"logNoSuchCategory\"])".into(), sc, |d| {
        observe(&d.instance, |i| i.set_debug_logging(true, 1, Some(&[Some(c"logNoSuchCategory")])))
    }));

    // --- value references
    v.push(case("unknown value reference", format!("fmi2GetReal(vr=[{unknown}])"), sc, move |d| {
        observe(&d.instance, |i| i.get_real(Some(&[unknown]), 1, Some(&mut [0.0])))
    }));
    v.push(case("unknown value reference", "fmi2GetReal(vr=[4294967295])".into(), sc, |d| {
        observe(&d.instance, |i| i.get_real(Some(&[u32::MAX]), 1, Some(&mut [0.0])))
    }));
    v.push(case("unknown value reference", format!("fmi2SetReal(vr=[{unknown}])"), sc, move |d| {
        observe(&d.instance, |i| i.set_real(Some(&[unknown]), 1, Some(&[0.0])))
    }));
    v.push(case("unknown value reference", format!("fmi2GetInteger(vr=[{unknown}])"), sc, move |d| {
        observe(&d.instance, |i| i.get_integer(Some(&[unknown]), 1, Some(&mut [0])))
    }));
    v.push(case("unknown value reference", format!("fmi2SetBoolean(vr=[{unknown}])"), sc, move |d| {
        observe(&d.instance, |i| i.set_boolean(Some(&[unknown]), 1, Some(&[1])))
    }));
    if let Some(x) = any_of(VarType::Real) {
        let vr = x.value_reference;
        let name = x.name.clone();
        v.push(case("wrong-type value reference", format!("fmi2GetInteger(vr=[{vr}] Real {name})"), sc, move |d| {
            observe(&d.instance, |i| i.get_integer(Some(&[vr]), 1, Some(&mut [0])))
        }));
        v.push(case(
            "wrong-type value reference",
            format!("fmi2GetBoolean(vr=[{vr}] Real {})", x.name),
            sc,
            move |d| observe(&d.instance, |i| i.get_boolean(Some(&[vr]), 1, Some(&mut [0]))),
        ));
        v.push(case(
            "wrong-type value reference",
            format!("fmi2SetInteger(vr=[{vr}] Real {})", x.name),
            sc,
            move |d| observe(&d.instance, |i| i.set_integer(Some(&[vr]), 1, Some(&[1]))),
        ));
        v.push(case("wrong-type value reference", format!("fmi2GetString(vr=[{vr}] Real {})", x.name), sc, move |d| {
            observe(&d.instance, |i| i.get_string(Some(&[vr]), 1, Some(&mut [0])))
        }));
    }
    match any_of(VarType::Integer).or_else(|| any_of(VarType::Boolean)) {
        Some(x) => {
            let vr = x.value_reference;
            let t = x.var_type.name();
            v.push(case(
                "wrong-type value reference",
                format!("fmi2GetReal(vr=[{vr}] {t} {})", x.name),
                sc,
                move |d| observe(&d.instance, |i| i.get_real(Some(&[vr]), 1, Some(&mut [0.0]))),
            ));
        }
        None => v.push(not_applicable("wrong-type value reference", "fmi2GetReal: no Integer or Boolean variable")),
    }
    match settable_real {
        Some((x, start)) => {
            let vr = x.value_reference;
            let new = x.start_real().unwrap_or(0.0) + 0.25;
            v.push(case(
                "mixed known/unknown array (must write nothing)",
                format!("fmi2SetReal(vr=[{vr} {}, {unknown}], [{new}, 1])", x.name),
                start,
                move |d| observe(&d.instance, |i| i.set_real(Some(&[vr, unknown]), 2, Some(&[new, 1.0]))),
            ));
            if let Some(other) = any_of(VarType::Integer).or_else(|| any_of(VarType::Boolean)) {
                let ovr = other.value_reference;
                v.push(case(
                    "mixed right/wrong-type array (must write nothing)",
                    format!("fmi2SetReal(vr=[{vr} {}, {ovr} {}], [{new}, 1])", x.name, other.name),
                    start,
                    move |d| observe(&d.instance, |i| i.set_real(Some(&[vr, ovr]), 2, Some(&[new, 1.0]))),
                ));
            }
            for (label, bad) in [("NaN", f64::NAN), ("+inf", f64::INFINITY), ("-inf", f64::NEG_INFINITY)] {
                let what = if x.causality == Causality::Input { "non-finite input" } else { "non-finite parameter" };
                v.push(case(what, format!("fmi2SetReal(vr=[{vr} {}], [{label}])", x.name), start, move |d| {
                    observe(&d.instance, |i| i.set_real(Some(&[vr]), 1, Some(&[bad])))
                }));
            }
            v.push(case(
                "non-finite value after a good one (must write nothing)",
                format!("fmi2SetReal(vr=[{vr} {}, {vr}], [{new}, NaN])", x.name),
                start,
                move |d| observe(&d.instance, |i| i.set_real(Some(&[vr, vr]), 2, Some(&[new, f64::NAN]))),
            ));
        }
        None => v.push(not_applicable("mixed known/unknown array", "no settable Real")),
    }
    if let Some(x) = real_output {
        let vr = x.value_reference;
        v.push(case("output set", format!("fmi2SetReal(vr=[{vr}] output {})", x.name), sc, move |d| {
            observe(&d.instance, |i| i.set_real(Some(&[vr]), 1, Some(&[0.0])))
        }));
    }
    // In Instantiated an output may be set only if it has initial exact or approx (footnote 1).
    let calculated_output =
        md.of_type(VarType::Real).find(|v| v.causality == Causality::Output && !v.settable_before_initialization(false));
    match calculated_output {
        Some(x) => {
            let vr = x.value_reference;
            v.push(case(
                "output set",
                format!("fmi2SetReal(vr=[{vr}] output {})", x.name),
                Start::Instantiated,
                move |d| observe(&d.instance, |i| i.set_real(Some(&[vr]), 1, Some(&[0.0]))),
            ));
        }
        None if real_output.is_some() => v.push(not_applicable(
            "output set in Instantiated",
            "every Real output has initial exact or approx: settable in Instantiated (footnote 1)",
        )),
        None => {}
    }
    // The independent variable has no start value and is set by fmi2SetupExperiment and
    // fmi2DoStep only: not settable in any state.
    let independent =
        md.variables.iter().find(|v| v.causality == Causality::Independent && v.var_type == VarType::Real);
    if let Some(x) = independent {
        let vr = x.value_reference;
        for start in [Start::Instantiated, Start::StepComplete] {
            v.push(case(
                "independent variable set",
                format!("fmi2SetReal(vr=[{vr}] independent {}, [1])", x.name),
                start,
                move |d| observe(&d.instance, |i| i.set_real(Some(&[vr]), 1, Some(&[1.0]))),
            ));
        }
    }
    for t in [VarType::Real, VarType::Integer, VarType::Boolean] {
        let Some(p) = fixed(t) else { continue };
        let (vr, value) = (p.value_reference, Value::start_of(p));
        let Some(value) = value else { continue };
        let f = match t {
            VarType::Real => "fmi2SetReal",
            VarType::Integer => "fmi2SetInteger",
            _ => "fmi2SetBoolean",
        };
        v.push(case(
            "fixed parameter set in StepComplete",
            format!("{f}(vr=[{vr}] {}, its start value)", p.name),
            sc,
            move |d| drive::set(&d.instance, vr, value),
        ));
    }

    // --- steps
    for (label, step) in
        [("0", 0.0), ("-h", -h), ("NaN", f64::NAN), ("+inf", f64::INFINITY), ("-inf", f64::NEG_INFINITY)]
    {
        v.push(case("non-positive or non-finite step size", format!("fmi2DoStep(t, {label})"), sc, move |d| {
            let t = d.time;
            observe(&d.instance, |i| i.do_step(t, step, false))
        }));
    }
    for (label, shift) in [("t + h", 1.0), ("t - h", -1.0)] {
        v.push(case(
            "communication point does not continue the last step",
            format!("fmi2DoStep({label}, h)"),
            sc,
            move |d| {
                let t = d.time + shift * h;
                observe(&d.instance, |i| i.do_step(t, h, false))
            },
        ));
    }
    for (label, t) in [("NaN", f64::NAN), ("+inf", f64::INFINITY), ("-inf", f64::NEG_INFINITY)] {
        v.push(case("communication point not finite", format!("fmi2DoStep({label}, h)"), sc, move |d| {
            observe(&d.instance, |i| i.do_step(t, h, false))
        }));
    }
    v.push(case(
        "communication point does not continue the last step, huge step",
        "fmi2DoStep(t + 1, 1e300)".into(),
        sc,
        move |d| {
            let t = d.time + 1.0;
            observe(&d.instance, |i| i.do_step(t, 1e300, false))
        },
    ));
    let stop = 10.0 * h;
    v.push(case(
        "step past stopTime",
        format!("fmi2DoStep(t, 20 h) with stopTime {stop}"),
        Start::StepCompleteWithStop(stop),
        move |d| {
            let t = d.time;
            observe(&d.instance, |i| i.do_step(t, 20.0 * h, false))
        },
    ));
    v.push(case("startTime not finite", "fmi2SetupExperiment(startTime=NaN)".into(), Start::Instantiated, |d| {
        observe(&d.instance, |i| i.setup_experiment(None, f64::NAN, None))
    }));
    v.push(case(
        "stopTime before startTime",
        "fmi2SetupExperiment(startTime=1, stopTime=0)".into(),
        Start::Instantiated,
        |d| observe(&d.instance, |i| i.setup_experiment(None, 1.0, Some(0.0))),
    ));
    match s.poison.clone() {
        Some(poison) => {
            v.push(Case {
                what: "non-physical parameter at fmi2ExitInitializationMode".into(),
                call: format!("{} in Instantiated, then fmi2ExitInitializationMode", poison.describe()),
                start: Start::Instantiated,
                after: After::Poisoned,
                run: Some(Box::new(move |d: &Driven<'_>| {
                    let i = &d.instance;
                    let _ = drive::set(i, poison.variable.value_reference, poison.value);
                    let _ = i.setup_experiment(None, 0.0, None);
                    let _ = i.enter_initialization_mode();
                    observe(i, Instance::exit_initialization_mode)
                })),
            });
        }
        None => v.push(not_applicable(
            "non-physical parameter at fmi2ExitInitializationMode",
            "no parameter value fails fmi2ExitInitializationMode (column Error not reachable)",
        )),
    }

    // --- status queries
    v.push(case("not an fmi2StatusKind", "fmi2GetRealStatus(s=42)".into(), sc, |d| {
        observe(&d.instance, |i| i.get_real_status(42, Some(&mut 0.0)))
    }));
    v.push(case("NULL value pointer", "fmi2GetBooleanStatus(fmi2Terminated, value=NULL)".into(), sc, |d| {
        observe(&d.instance, |i| i.get_boolean_status(fmi2Terminated, None))
    }));

    // --- FMU states
    v.push(case("NULL FMUstate pointer", "fmi2GetFMUstate(FMUstate=NULL)".into(), sc, |d| {
        observe(&d.instance, |i| i.get_fmu_state(None))
    }));
    v.push(case("NULL FMUstate", "fmi2SetFMUstate(NULL)".into(), sc, |d| observe(&d.instance, |i| i.set_fmu_state(0))));
    v.push(case("NULL FMUstate pointer", "fmi2FreeFMUstate(FMUstate=NULL)".into(), sc, |d| {
        observe(&d.instance, |i| i.free_fmu_state(None))
    }));
    v.push(case("NULL FMUstate", "fmi2SerializedFMUstateSize(NULL, &size)".into(), sc, |d| {
        observe(&d.instance, |i| i.serialized_fmu_state_size(0, Some(&mut 0)))
    }));
    v.push(case("NULL size pointer", "fmi2SerializedFMUstateSize(state, NULL)".into(), sc, |d| {
        let handle = capture_of(d).handle;
        observe(&d.instance, |i| i.serialized_fmu_state_size(handle, None))
    }));
    v.push(case("NULL FMUstate", "fmi2SerializeFMUstate(NULL, buffer, size)".into(), sc, |d| {
        let n = capture_of(d).bytes.len();
        observe(&d.instance, |i| i.serialize_fmu_state(0, n, Some(&mut vec![0; n])))
    }));
    v.push(case("NULL buffer", "fmi2SerializeFMUstate(state, NULL, size)".into(), sc, |d| {
        let c = capture_of(d);
        observe(&d.instance, |i| i.serialize_fmu_state(c.handle, c.bytes.len(), None))
    }));
    v.push(case("buffer too small", "fmi2SerializeFMUstate(state, buffer, size - 1)".into(), sc, |d| {
        let c = capture_of(d);
        let n = c.bytes.len() - 1;
        observe(&d.instance, |i| i.serialize_fmu_state(c.handle, n, Some(&mut vec![0; n])))
    }));
    v.push(case("NULL serializedState", "fmi2DeSerializeFMUstate(NULL, size, &state)".into(), sc, |d| {
        let n = capture_of(d).bytes.len();
        observe(&d.instance, |i| i.de_serialize_fmu_state(None, n, Some(&mut 0)))
    }));
    v.push(case("NULL FMUstate pointer", "fmi2DeSerializeFMUstate(bytes, size, NULL)".into(), sc, |d| {
        let c = capture_of(d);
        observe(&d.instance, |i| i.de_serialize_fmu_state(Some(&c.bytes), c.bytes.len(), None))
    }));
    v.push(case("forged FMUstate", "fmi2SetFMUstate(0x1000)".into(), sc, |d| {
        observe(&d.instance, |i| i.set_fmu_state(0x1000))
    }));
    v.push(case("forged FMUstate", "fmi2SetFMUstate(address of a host variable)".into(), sc, |d| {
        let host_variable = [0u64; 8];
        let address = host_variable.as_ptr() as usize;
        let o = observe(&d.instance, |i| i.set_fmu_state(address));
        std::hint::black_box(&host_variable);
        o
    }));
    v.push(case("forged FMUstate", "fmi2SerializedFMUstateSize(0x1000, &size)".into(), sc, |d| {
        observe(&d.instance, |i| i.serialized_fmu_state_size(0x1000, Some(&mut 0)))
    }));
    v.push(case(
        "forged FMUstate",
        "fmi2GetFMUstate(*FMUstate = 0x1000) (reuse of a state never returned)".into(),
        sc,
        |d| {
            let mut slot = 0x1000usize;
            observe(&d.instance, |i| i.get_fmu_state(Some(&mut slot)))
        },
    ));
    v.push(case("forged FMUstate", "fmi2FreeFMUstate(*FMUstate = 0x1000)".into(), sc, |d| {
        let mut slot = 0x1000usize;
        observe(&d.instance, |i| i.free_fmu_state(Some(&mut slot)))
    }));
    v.push(case(
        "stale FMUstate (freed)",
        "fmi2GetFMUstate, fmi2FreeFMUstate, then fmi2SetFMUstate(it)".into(),
        sc,
        |d| {
            let i = &d.instance;
            let mut slot = 0usize;
            let _ = i.get_fmu_state(Some(&mut slot));
            let stale = slot;
            let _ = i.free_fmu_state(Some(&mut slot));
            observe(i, |i| i.set_fmu_state(stale))
        },
    ));
    v.push(case("double free", "fmi2FreeFMUstate twice on the same state".into(), sc, |d| {
        let i = &d.instance;
        let mut slot = 0usize;
        let _ = i.get_fmu_state(Some(&mut slot));
        let mut again = slot;
        let _ = i.free_fmu_state(Some(&mut slot));
        observe(i, |i| i.free_fmu_state(Some(&mut again)))
    }));
    let mut garbage_rng = crate::rng::Rng::new(0x6172_6261_6765);
    let corruptions: Vec<(&str, Corruption)> = vec![
        ("a bit flipped in the middle", Box::new(|b: &[u8]| Mutation::FlipBits(vec![b.len() * 4]))),
        ("truncated by one byte", Box::new(|b: &[u8]| Mutation::Truncate(b.len() - 1))),
        ("extended by one byte", Box::new(|_: &[u8]| Mutation::Extend(vec![0]))),
        (
            "format version changed to 2",
            Box::new(|_: &[u8]| Mutation::Version { at: mutate::VERSION_OFFSET, value: 2 }),
        ),
        ("empty (size 0)", Box::new(|_: &[u8]| Mutation::Empty)),
        (
            "a model-state Real set to NaN, length and CRC-32 fitted",
            Box::new(|_: &[u8]| Mutation::ModelStateReal { index: 0, value: f64::NAN }),
        ),
        (
            "a model-state Real set to -inf, length and CRC-32 fitted",
            Box::new(|_: &[u8]| Mutation::ModelStateReal { index: 0, value: f64::NEG_INFINITY }),
        ),
        ("random bytes of the same length", {
            let garbage = garbage_rng.bytes(4096);
            Box::new(move |b: &[u8]| Mutation::Garbage(garbage[..b.len().min(4096)].to_vec()))
        }),
    ];
    for (label, mutation) in corruptions {
        v.push(case("corrupted serialized state", format!("fmi2DeSerializeFMUstate({label})"), sc, move |d| {
            let bytes = mutate::apply(&capture_of(d).bytes, &mutation(&capture_of(d).bytes));
            let (ptr_bytes, n) = (if bytes.is_empty() { Some(&[][..]) } else { Some(&bytes[..]) }, bytes.len());
            observe(&d.instance, |i| i.de_serialize_fmu_state(ptr_bytes, n, Some(&mut 0)))
        }));
    }
    match &s.foreign {
        Some((name, bytes)) => {
            v.push(case(
                "serialized state of another FMU",
                format!("fmi2DeSerializeFMUstate(a state of {name})"),
                sc,
                move |d| observe(&d.instance, |i| i.de_serialize_fmu_state(Some(bytes), bytes.len(), Some(&mut 0))),
            ));
        }
        None => v.push(not_applicable("serialized state of another FMU", "only one FMU given")),
    }
    v
}

/// One row of the bad-input table.
pub(crate) struct Row {
    pub(crate) what: String,
    pub(crate) call: String,
    pub(crate) state: String,
    pub(crate) status: String,
    pub(crate) message: String,
    pub(crate) after: String,
    pub(crate) twin: String,
    pub(crate) failures: Vec<String>,
}

fn run_case(s: &Subject<'_>, n: usize, c: &Case<'_>) -> Row {
    let mut row = Row {
        what: c.what.clone(),
        call: c.call.clone(),
        state: c.start.state().to_string(),
        status: String::new(),
        message: String::new(),
        after: String::new(),
        twin: String::new(),
        failures: Vec::new(),
    };
    let Some(run) = &c.run else {
        row.state = "n/a".into();
        return row;
    };
    let fail = |row: &mut Row, e: String| row.failures.push(format!("{} ({}): {e}", c.call, c.what));
    let model = &s.fmu.md.model_name;
    let drive_twin =
        |who: &str| drive::drive(s.fmu, &format!("{model}-bad{n}-{who}"), c.start, s.poison.as_ref(), true);
    let (mut a, mut b) = match (drive_twin("a"), drive_twin("b")) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            fail(&mut row, format!("setup: {e}"));
            return row;
        }
    };
    let o = run(&a);
    row.status = o.status.to_string();
    row.message = o.first_text().to_owned();
    for p in o.message_problems(&a.instance.name) {
        fail(&mut row, p);
    }
    if o.status != Status::Error {
        fail(&mut row, format!("expected fmi2Error, got {}", o.status));
    }
    if !o.has_error_message() {
        fail(&mut row, "no error message was logged".into());
    }
    if o.is_illegal() {
        fail(&mut row, "rejected as an illegal call sequence, but the call is allowed in this state".into());
    }
    let expected = match c.after {
        After::Kept => c.start.state(),
        After::Poisoned => State::Error,
    };
    match probe(&a.instance) {
        Ok(state) => {
            row.after = state.to_string();
            if state != expected {
                fail(&mut row, format!("state afterwards {state}, expected {expected}"));
            }
        }
        Err(e) => fail(&mut row, format!("state afterwards unknown: {e}")),
    }
    let mut twin_state = c.start.state();
    if c.after == After::Poisoned {
        if a.instance.reset() != Status::Ok {
            fail(&mut row, "fmi2Reset after the model error did not return fmi2OK".into());
        }
        a.time = 0.0;
        twin_state = State::Instantiated;
        row.after = format!("{} (fmi2Reset → Instantiated)", row.after);
    }
    match drive::run_twins(&mut a, &mut b, twin_state, 5) {
        Ok(()) if twin_state == State::Terminated => row.twin = "same values".into(),
        Ok(()) => row.twin = "steps, same values".into(),
        Err(e) => {
            row.twin = "**differs**".into();
            fail(&mut row, format!("twin: {e}"));
        }
    }
    // Free `b` before `a`: nothing depends on the order, but it is fixed.
    drop(b);
    drop(a);
    row
}

/// Bad arguments of fmi2Instantiate: NULL, with a message (where there is a logger).
fn instantiate_rows(s: &Subject<'_>) -> Vec<Row> {
    let good = s.fmu.instantiate_args("bad-instantiate");
    let mut cases = Vec::new();
    let mut add = |what: &str, call: &str, args: crate::fmu::InstantiateArgs, logger: bool| {
        cases.push((what.to_owned(), call.to_owned(), args, logger));
    };
    add(
        "empty instance name",
        "fmi2Instantiate(instanceName=\"\")",
        crate::fmu::InstantiateArgs { name: Some(CString::default()), ..good.clone() },
        true,
    );
    add(
        "NULL instance name",
        "fmi2Instantiate(instanceName=NULL)",
        crate::fmu::InstantiateArgs { name: None, ..good.clone() },
        true,
    );
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap_or_default();
    add(
        "wrong GUID",
        "fmi2Instantiate(fmuGUID={00000000-…})",
        crate::fmu::InstantiateArgs { guid: Some(wrong), ..good.clone() },
        true,
    );
    add("NULL GUID", "fmi2Instantiate(fmuGUID=NULL)", crate::fmu::InstantiateArgs { guid: None, ..good.clone() }, true);
    // Only a bad input while the FMU does not declare <ModelExchange>.
    if !s.fmu.md.model_exchange {
        add(
            "fmuType ModelExchange (not declared)",
            "fmi2Instantiate(fmuType=fmi2ModelExchange)",
            crate::fmu::InstantiateArgs { fmu_type: fmi2ModelExchange, ..good.clone() },
            true,
        );
    }
    add(
        "fmuType not an fmi2Type",
        "fmi2Instantiate(fmuType=7)",
        crate::fmu::InstantiateArgs { fmu_type: 7, ..good.clone() },
        true,
    );
    add(
        "NULL callback functions",
        "fmi2Instantiate(functions=NULL)",
        crate::fmu::InstantiateArgs { callbacks: Callbacks::Null, ..good.clone() },
        false,
    );
    add(
        "NULL logger",
        "fmi2Instantiate(functions->logger=NULL)",
        crate::fmu::InstantiateArgs { callbacks: Callbacks::NoLogger, ..good.clone() },
        false,
    );
    debug_assert_eq!(good.fmu_type, fmi2CoSimulation);
    cases
        .into_iter()
        .map(|(what, call, args, logger)| {
            let mut row = Row {
                what,
                call: call.clone(),
                state: "(no instance)".into(),
                status: String::new(),
                message: String::new(),
                after: "—".into(),
                twin: "—".into(),
                failures: Vec::new(),
            };
            match s.fmu.try_instantiate(&args) {
                Ok(instance) => {
                    row.status = "an instance".into();
                    row.failures.push(format!("{call}: returned an instance, expected NULL"));
                    instance.free();
                }
                Err(messages) => {
                    row.status = "NULL".into();
                    let o = Observed { status: Status::Error, messages };
                    row.message = o.first_text().to_owned();
                    let expected_name =
                        args.name.as_ref().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                    if logger {
                        if !o.has_error_message() {
                            row.failures.push(format!("{call}: NULL but no error message"));
                        }
                        row.failures
                            .extend(o.message_problems(&expected_name).into_iter().map(|p| format!("{call}: {p}")));
                    } else {
                        row.message = "(no logger to tell)".into();
                        if !o.messages.is_empty() {
                            row.failures.push(format!("{call}: messages arrived without a logger?"));
                        }
                    }
                }
            }
            row
        })
        .collect()
}

/// `fmi2Component` NULL for every function.
fn null_instance_row(s: &Subject<'_>) -> Row {
    let mut failures = Vec::new();
    for f in Function::ALL {
        let status = s.fmu.call_without_instance(f);
        if status != Status::Error {
            failures.push(format!("{f}(c=NULL) returned {status}, expected fmi2Error"));
        }
    }
    s.fmu.free_null_instance();
    Row {
        what: "NULL instance".into(),
        call: format!("each of the {} functions with c = NULL, and fmi2FreeInstance(NULL)", Function::ALL.len()),
        state: "(no instance)".into(),
        status: if failures.is_empty() { "Error (all)".into() } else { "**FAIL**".into() },
        message: "(no instance to log for)".into(),
        after: "—".into(),
        twin: "—".into(),
        failures,
    }
}

/// The outcome of `matrix`.
/// The bad-input rows of one FMU: each case of [`cases`], then `fmi2Instantiate`'s, then the
/// NULL instance.
pub(crate) fn bad_input_rows(s: &Subject<'_>) -> Vec<Row> {
    let mut rows: Vec<Row> = cases(s).iter().enumerate().map(|(k, c)| run_case(s, k + 1, c)).collect();
    rows.extend(instantiate_rows(s));
    rows.push(null_instance_row(s));
    rows
}

/// The head of a call × state table: the function column, then a column per title.
pub(crate) fn table_head<'t>(md: &mut String, titles: impl IntoIterator<Item = &'t str>) {
    let titles: Vec<&str> = titles.into_iter().collect();
    let _ = writeln!(md, "| function |{}", titles.iter().map(|t| format!(" {t} |")).collect::<String>());
    let _ = writeln!(md, "|---|{}", "---|".repeat(titles.len()));
}

pub(crate) fn escape(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}
