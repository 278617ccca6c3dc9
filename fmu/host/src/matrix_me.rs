//! The Model Exchange part of `fmi-host matrix`: for every FMU that declares
//! `<ModelExchange>`, every function (common, Model Exchange and co-simulation-only) in every
//! state of the FMI 2.0.4 Model Exchange state machine ([`crate::standard::me`]), on fresh
//! instances created with `fmuType = fmi2ModelExchange`; and the ten Model Exchange functions
//! on co-simulation instances, which must refuse them.
//!
//! A cell is measured as in the co-simulation matrix: a fresh instance is driven to the
//! column's state, [`probe`] confirms it, the function is called once with valid arguments,
//! and [`probe`] tells the state afterwards. The Model Exchange probe is four calls that change
//! nothing: `fmi2GetReal` and `fmi2SetReal` with `nvr = 0`, `fmi2SetContinuousStates` with
//! the current states (read just before) and `fmi2GetNominalsOfContinuousStates`, with arrays
//! of the model's number of states. The
//! standard allows them in four different sets of states, which tell Instantiated,
//! InitializationMode, EventMode, ContinuousTimeMode and "Terminated or Error" apart. The
//! table marks exactly the same calls in Terminated and in Error, so no call can tell those
//! two apart; the host knows which one its sequence reached from the statuses it got (only a
//! failing `fmi2ExitInitializationMode` leads to Error), and the probe checks the rest.

use std::fmt::Write as _;

use crate::drive::{self, Driven, Observed, Poison, Probing, Start, observe};
use crate::ffi::fmi2EventInfo;
use crate::fmu::{Fmu, Instance};
use crate::recorder::Status;
use crate::matrix::{self, Cell, Expect, judge};
use crate::md::{Causality, VarType, Variability};
use crate::standard::me::{self, Call, MeFunction, MeState};
use crate::standard::{Function, State};

/// The columns of the Model Exchange matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeColumn {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
    AfterReset,
}

impl MeColumn {
    pub const ALL: [MeColumn; 7] = [
        Self::Instantiated,
        Self::InitializationMode,
        Self::EventMode,
        Self::ContinuousTimeMode,
        Self::Terminated,
        Self::Error,
        Self::AfterReset,
    ];

    pub fn state(self) -> MeState {
        match self {
            Self::Instantiated | Self::AfterReset => MeState::Instantiated,
            Self::InitializationMode => MeState::InitializationMode,
            Self::EventMode => MeState::EventMode,
            Self::ContinuousTimeMode => MeState::ContinuousTimeMode,
            Self::Terminated => MeState::Terminated,
            Self::Error => MeState::Error,
        }
    }

    fn title(self) -> &'static str {
        match self {
            Self::AfterReset => "after fmi2Reset",
            other => other.state().name(),
        }
    }
}

/// The state of a Model Exchange instance as far as the four probe calls tell it (Terminated
/// stands for "Terminated or Error", see the module documentation).
pub fn probe(instance: &Instance<'_>) -> Result<MeState, String> {
    let nx = instance.md().number_of_states();
    let mut signature = [false; 4];
    let mut probing = Probing::default();
    for (k, call) in me::PROBES.into_iter().enumerate() {
        let observed = observe(instance, |i| match call {
            Call::Cs(Function::GetReal) => i.get_real(Some(&[]), 0, Some(&mut [])),
            Call::Cs(Function::SetReal) => i.set_real(Some(&[]), 0, Some(&[])),
            Call::Me(MeFunction::SetContinuousStates) => {
                // The current values, so that an accepted call changes nothing; where they
                // cannot be read (Instantiated) the call must be rejected anyway.
                let mut x = vec![0.0; nx];
                if i.get_continuous_states(Some(&mut x), nx) != Status::Ok {
                    x = instance_state_starts(i);
                }
                i.set_continuous_states(Some(&x), nx)
            }
            _ => i.get_nominals_of_continuous_states(Some(&mut vec![0.0; nx]), nx),
        });
        signature[k] = probing.answer(call, &observed, &[Status::Ok], "fmi2OK")?;
    }
    probing.state(me::state_from_probes(signature))
}

/// Drives a fresh Model Exchange instance to `column`'s state; with `capture_at_end`, takes an
/// FMU state where the sequence ends (for Error: in InitializationMode just before the failing
/// `fmi2ExitInitializationMode`). Returns the instance and the state the capture holds.
pub fn drive<'a>(
    fmu: &'a Fmu,
    name: &str,
    column: MeColumn,
    poison: Option<&Poison>,
    capture_at_end: bool,
) -> Result<(Driven<'a>, Option<MeState>), String> {
    use drive::ok;
    let instance = fmu.instantiate_me(name)?;
    let mut driven = Driven { instance, time: 0.0, capture: None };
    let mut saved = None;
    let i = &driven.instance;
    let target = column.state();
    let poison = drive::poison_for(column == MeColumn::Error, poison)?;
    drive::initialize(i, poison, column != MeColumn::Instantiated, None)?;
    if let Some(poison) = poison {
        if capture_at_end {
            // The state kind is recorded in `saved`; `Capture::state` is a co-simulation state.
            driven.capture = Some(drive::capture(i, State::InitializationMode, 0.0)?);
            saved = Some(MeState::InitializationMode);
        }
        drive::exit_poisoned(i, poison)?;
    } else if !matches!(column, MeColumn::Instantiated | MeColumn::InitializationMode) {
        ok("fmi2ExitInitializationMode", observe(i, Instance::exit_initialization_mode))?;
        if column != MeColumn::EventMode {
            let mut rounds = 0;
            loop {
                let mut info = fmi2EventInfo::default();
                ok("fmi2NewDiscreteStates", observe(i, |i| i.new_discrete_states(Some(&mut info))))?;
                if info.terminateSimulation != 0 {
                    return Err("fmi2NewDiscreteStates after initialization asked to terminate".into());
                }
                rounds += 1;
                if info.newDiscreteStatesNeeded == 0 {
                    break;
                }
                if rounds == 100 {
                    return Err("fmi2NewDiscreteStates still needs new discrete states after 100 rounds".into());
                }
            }
            ok("fmi2EnterContinuousTimeMode", observe(i, Instance::enter_continuous_time_mode))?;
            match column {
                MeColumn::Terminated => ok("fmi2Terminate", observe(i, Instance::terminate))?,
                MeColumn::AfterReset => ok("fmi2Reset", observe(i, Instance::reset))?,
                _ => {}
            }
        }
    }
    if capture_at_end && driven.capture.is_none() {
        driven.capture = Some(drive::capture(&driven.instance, State::Instantiated, driven.time)?);
        saved = Some(target);
    }
    let reached = probe(&driven.instance)?;
    if !me::indistinguishable(reached, target) {
        return Err(format!("driving to {} reached {reached}, not {target}", column.title()));
    }
    Ok((driven, saved))
}

/// The start values of the continuous states (0 where a state has none): a valid argument of
/// `fmi2SetContinuousStates` in any state.
fn state_starts(d: &Driven<'_>) -> Vec<f64> {
    instance_state_starts(&d.instance)
}

fn instance_state_starts(i: &Instance<'_>) -> Vec<f64> {
    i.md().states().into_iter().map(|v| v.and_then(|v| v.start_real()).unwrap_or(0.0)).collect()
}

/// An array of `n` reals read by `get` (NaN where it writes nothing), and what the call logged.
fn read_array<'a>(
    i: &Instance<'a>,
    n: usize,
    get: fn(&Instance<'a>, Option<&mut [f64]>, usize) -> Status,
) -> (Observed, Vec<f64>) {
    let mut out = vec![f64::NAN; n];
    let o = observe(i, |i| get(i, Some(&mut out), n));
    (o, out)
}

/// Calls a Model Exchange function once with valid arguments (arrays sized from the model
/// description) on any instance; `state` is the state it is in (for `fmi2SetTime`).
fn call_me_function(d: &Driven<'_>, f: MeFunction, state: Option<MeState>) -> matrix::Valid {
    let i = &d.instance;
    let md = i.md();
    let (nx, nz) = (md.number_of_states(), md.number_of_event_indicators);
    let mut problem = None;
    let mut finite = |what: &str, values: &[f64], o: &Observed| {
        if o.status == Status::Ok && state != Some(MeState::Error) && values.iter().any(|x| !x.is_finite()) {
            problem = Some(format!("{what}: non-finite value read: {values:?}"));
        }
    };
    let observed = match f {
        MeFunction::EnterEventMode => observe(i, Instance::enter_event_mode),
        MeFunction::EnterContinuousTimeMode => observe(i, Instance::enter_continuous_time_mode),
        MeFunction::NewDiscreteStates => {
            let mut info = fmi2EventInfo {
                newDiscreteStatesNeeded: -1,
                terminateSimulation: -1,
                nominalsOfContinuousStatesChanged: -1,
                valuesOfContinuousStatesChanged: -1,
                nextEventTimeDefined: -1,
                nextEventTime: f64::NAN,
            };
            let o = observe(i, |i| i.new_discrete_states(Some(&mut info)));
            let flags = [
                info.newDiscreteStatesNeeded,
                info.terminateSimulation,
                info.nominalsOfContinuousStatesChanged,
                info.valuesOfContinuousStatesChanged,
                info.nextEventTimeDefined,
            ];
            if o.status == Status::Ok && flags.iter().any(|&b| b != 0 && b != 1) {
                problem = Some(format!("fmi2EventInfo flags other than fmi2True/fmi2False: {info:?}"));
            } else if o.status == Status::Ok && info.nextEventTimeDefined == 1 && !info.nextEventTime.is_finite() {
                problem = Some(format!("nextEventTimeDefined with nextEventTime {}", info.nextEventTime));
            }
            o
        }
        MeFunction::CompletedIntegratorStep => {
            let (mut enter, mut terminate) = (-1, -1);
            let o = observe(i, |i| i.completed_integrator_step(true, Some(&mut enter), Some(&mut terminate)));
            if o.status == Status::Ok && [enter, terminate].iter().any(|&b| b != 0 && b != 1) {
                problem = Some(format!("enterEventMode {enter}, terminateSimulation {terminate}: not fmi2Booleans"));
            }
            o
        }
        MeFunction::SetTime => {
            // In EventMode the time stays where it is; in ContinuousTimeMode (and for a call the
            // state does not allow) the next instant, one default step later.
            let t = if state == Some(MeState::EventMode) { d.time } else { d.time + md.step_size() };
            observe(i, |i| i.set_time(t))
        }
        MeFunction::SetContinuousStates => {
            let x = state_starts(d);
            observe(i, |i| i.set_continuous_states(Some(&x), x.len()))
        }
        MeFunction::GetDerivatives => {
            let (o, out) = read_array(i, nx, Instance::get_derivatives);
            finite("derivatives", &out, &o);
            o
        }
        MeFunction::GetEventIndicators => {
            let (o, out) = read_array(i, nz, Instance::get_event_indicators);
            finite("event indicators", &out, &o);
            o
        }
        MeFunction::GetContinuousStates => {
            let (o, out) = read_array(i, nx, Instance::get_continuous_states);
            finite("states", &out, &o);
            o
        }
        MeFunction::GetNominalsOfContinuousStates => {
            let (o, out) = read_array(i, nx, Instance::get_nominals_of_continuous_states);
            if o.status == Status::Ok && out.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                problem = Some(format!("nominals not finite and > 0: {out:?}"));
            }
            o
        }
    };
    let nvr0 = match f {
        MeFunction::GetEventIndicators => nz == 0,
        MeFunction::SetContinuousStates
        | MeFunction::GetDerivatives
        | MeFunction::GetContinuousStates
        | MeFunction::GetNominalsOfContinuousStates => nx == 0,
        _ => false,
    };
    matrix::Valid { observed, value_problem: problem, nvr0 }
}

/// Calls `call` once with valid arguments for `state`. Getters read what the co-simulation
/// matrix reads (footnote 2: outputs in InitializationMode); setters write start values to the
/// variables the footnotes allow (1, 3 as in co-simulation; 4: inputs and tunable parameters
/// in EventMode; 5: continuous-time Real inputs in ContinuousTimeMode).
fn call_valid(d: &Driven<'_>, call: Call, state: MeState) -> matrix::Valid {
    match call {
        Call::Me(f) => call_me_function(d, f, Some(state)),
        Call::Cs(Function::SetReal) if state == MeState::ContinuousTimeMode => {
            let md = d.instance.md();
            let vars: Vec<_> = md
                .of_type(VarType::Real)
                .filter(|v| v.causality == Causality::Input && v.variability == Variability::Continuous)
                .filter(|v| v.start.is_some())
                .collect();
            let values: Vec<f64> = vars.iter().filter_map(|v| v.start_real()).collect();
            let vrs: Vec<u32> = vars.iter().map(|v| v.value_reference).collect();
            let observed = observe(&d.instance, |i| i.set_real(Some(&vrs), vrs.len(), Some(&values)));
            matrix::Valid { observed, value_problem: None, nvr0: vrs.is_empty() }
        }
        Call::Cs(f) => {
            // The co-simulation state whose variable choice is the Model Exchange one.
            let cs = match state {
                MeState::Instantiated => State::Instantiated,
                MeState::InitializationMode => State::InitializationMode,
                MeState::EventMode => State::StepComplete,
                MeState::ContinuousTimeMode => State::StepComplete,
                MeState::Terminated => State::Terminated,
                MeState::Error => State::Error,
            };
            matrix::call_valid(d, f, cs)
        }
    }
}

fn needs_capture(call: Call) -> bool {
    matches!(call, Call::Cs(f) if matrix::needs_capture(f))
}

/// What the standard's Model Exchange table leads the host to expect.
fn expect(fmu: &Fmu, call: Call, state: MeState, saved: Option<MeState>) -> Expect<MeState> {
    if call.is_cs_only() {
        return Expect::Refused;
    }
    if !call.allowed_in(state) {
        return Expect::Illegal;
    }
    if let Some(flag) = call.capability().filter(|f| !fmu.md.me_flag(f)) {
        return Expect::Unsupported(format!("{flag}=false"));
    }
    if call == Call::Cs(Function::GetFmuState) && state == MeState::Error {
        return Expect::MayRefuse;
    }
    match (call, saved) {
        (Call::Cs(Function::SetFmuState), Some(saved)) => Expect::Succeed(saved),
        _ => Expect::Succeed(call.next_state(state)),
    }
}

fn measure(fmu: &Fmu, poison: Option<&Poison>, column: MeColumn, call: Call) -> Cell {
    let before = column.state();
    let name = format!("{}-ME-{}-{}", fmu.md.model_name, column.title().replace(' ', "_"), call.c_name());
    let (driven, saved) = match drive(fmu, &name, column, poison, needs_capture(call)) {
        Ok(d) => d,
        Err(e) => {
            return Cell {
                text: "**FAIL** (setup)".into(),
                failures: vec![format!("{call} in {}: setup: {e}", column.title())],
            };
        }
    };
    let expected = expect(fmu, call, before, saved);
    let valid = call_valid(&driven, call, before);
    let mut failures = valid.observed.message_problems(&driven.instance.name);
    failures.extend(valid.value_problem.clone());
    let text = judge(&expected, &valid, before, &mut failures);
    let expected_after = match expected {
        Expect::Succeed(next) if valid.observed.status == Status::Ok => next,
        // Only fmi2ExitInitializationMode runs model code that may fail into Error here.
        _ if call.may_fail_in_model() && valid.observed.status == Status::Error && !valid.observed.is_illegal() => {
            MeState::Error
        }
        _ => before,
    };
    let after = match probe(&driven.instance) {
        // Terminated and Error read alike: report the one the sequence must have reached.
        Ok(a) if me::indistinguishable(a, expected_after) => expected_after,
        Ok(a) => {
            failures.push(format!("state afterwards {a}, expected {expected_after}"));
            a
        }
        Err(e) => {
            failures.push(format!("state afterwards unknown: {e}"));
            expected_after
        }
    };
    let text = if after == before { text } else { format!("{text} → {after}") };
    if failures.is_empty() {
        Cell::pass(text)
    } else {
        let failures = failures.into_iter().map(|e| format!("{call} in {} (Model Exchange): {e}", column.title()));
        Cell { text: format!("**FAIL** {text}"), failures: failures.collect() }
    }
}

fn measure_free(fmu: &Fmu, poison: Option<&Poison>, column: MeColumn) -> Cell {
    let name = format!("{}-ME-{}-free", fmu.md.model_name, column.title().replace(' ', "_"));
    match drive(fmu, &name, column, poison, true) {
        Err(e) => Cell {
            text: "**FAIL** (setup)".into(),
            failures: vec![format!("fmi2FreeInstance in {}: setup: {e}", column.title())],
        },
        Ok((d, _)) => matrix::free_cell(d.instance, &format!("{} (Model Exchange)", column.title())),
    }
}

/// A Model Exchange function on a co-simulation instance driven to `start`: it must be
/// refused with fmi2Error and a message, and leave the state unchanged. With `tell` (the FMU
/// can reach StepFailed), a last fmi2Terminate tells StepFailed from Terminated.
pub(crate) fn measure_on_cs(
    fmu: &Fmu,
    poison: Option<&Poison>,
    start: Start,
    title: &str,
    f: MeFunction,
    tell: bool,
) -> Cell {
    let before = start.state();
    let name = format!("{}-{}-{}", fmu.md.model_name, title.replace(' ', "_"), f.c_name());
    let d = match drive::drive(fmu, &name, start, poison, false) {
        Ok(d) => d,
        Err(e) => {
            return Cell { text: "**FAIL** (setup)".into(), failures: vec![format!("{f} in {title}: setup: {e}")] };
        }
    };
    let valid = call_me_function(&d, f, None);
    let mut failures = valid.observed.message_problems(&d.instance.name);
    let text = judge(&Expect::<MeState>::Refused, &valid, before, &mut failures);
    let after = drive::probe(&d.instance)
        .and_then(|a| if tell { drive::tell_step_failed(&d.instance, a) } else { Ok(a) });
    match after {
        Ok(a) if a == before => {}
        Ok(a) => failures.push(format!("state afterwards {a}, expected {before}")),
        Err(e) => failures.push(format!("state afterwards unknown: {e}")),
    }
    if failures.is_empty() {
        Cell::pass(text)
    } else {
        let failures = failures.into_iter().map(|e| format!("{f} in {title}: {e}"));
        Cell { text: format!("**FAIL** {text}"), failures: failures.collect() }
    }
}

/// The generated Model Exchange section for `fmu`: its matrix and failures. Returns the
/// markdown, the failures and the number of cells.
pub fn section(fmu: &Fmu, poison: Option<&Poison>) -> (String, Vec<String>, usize) {
    let mut md = String::new();
    let mut failures = Vec::new();
    let mut cells = 0;
    let name = fmu.file_name();
    let _ = writeln!(md, "## {name}: Model Exchange call × state matrix\n");
    let _ = writeln!(
        md,
        "{} continuous states (variables with a `derivative` attribute), numberOfEventIndicators = {}.\n",
        fmu.md.number_of_states(),
        fmu.md.number_of_event_indicators
    );
    matrix::table_head(&mut md, MeColumn::ALL.map(MeColumn::title));
    let mut rows: Vec<Call> = Call::all().into_iter().filter(|c| !c.is_cs_only()).collect();
    rows.extend(Call::all().into_iter().filter(|c| c.is_cs_only()));
    for call in rows {
        let _ = write!(md, "| {call}{} |", if call.is_cs_only() { " (CS only)" } else { "" });
        for c in MeColumn::ALL {
            if c == MeColumn::Error && poison.is_none() {
                let _ = write!(md, " unreachable |");
                continue;
            }
            let cell = measure(fmu, poison, c, call);
            cells += 1;
            let _ = write!(md, " {} |", cell.text);
            failures.extend(cell.failures);
        }
        md.push('\n');
    }
    let _ = write!(md, "| fmi2FreeInstance |");
    for c in MeColumn::ALL {
        if c == MeColumn::Error && poison.is_none() {
            let _ = write!(md, " unreachable |");
            continue;
        }
        let cell = measure_free(fmu, poison, c);
        cells += 1;
        let _ = write!(md, " {} |", cell.text);
        failures.extend(cell.failures);
    }
    md.push_str("\n\n");
    if poison.is_none() {
        let _ = writeln!(md, "Error: not reachable for this FMU: {}.\n", drive::poison_tried(fmu));
    }
    if !failures.is_empty() {
        let _ = writeln!(md, "### {name}: Model Exchange failures\n");
        for f in &failures {
            let _ = writeln!(md, "- {}", matrix::escape(f));
        }
        md.push('\n');
    }
    (md, failures, cells)
}

pub const LEGEND: &str = "\
# Model Exchange (generated)

For every FMU that declares `<ModelExchange>`, the same measurement on instances created with \
`fmuType = fmi2ModelExchange`, against the FMI 2.0.4 Model Exchange calling-sequence table (§3.2.3), encoded \
in `fmu/host/src/standard.rs` (module `me`) from the standard. Rows: the 21 common functions, the ten Model \
Exchange functions, then the nine co-simulation-only functions, which no Model Exchange state allows (they must \
be `refused`: `fmi2Error` with a message, state unchanged), and `fmi2FreeInstance`.

- *Driving*: Instantiated = `fmi2Instantiate(fmi2ModelExchange)`; InitializationMode = \
`fmi2SetupExperiment(startTime 0, no stopTime)` + `fmi2EnterInitializationMode`; EventMode = … + \
`fmi2ExitInitializationMode`; ContinuousTimeMode = … + `fmi2NewDiscreteStates` (repeated while \
`newDiscreteStatesNeeded`) + `fmi2EnterContinuousTimeMode`; Terminated = ContinuousTimeMode + `fmi2Terminate`; \
Error = the parameter of the table above, setup, enter, and the failing `fmi2ExitInitializationMode`; after \
fmi2Reset = ContinuousTimeMode + `fmi2Reset`.
- *Telling the state*: four calls that change nothing — `fmi2GetReal` and `fmi2SetReal` with `nvr = 0`, \
`fmi2SetContinuousStates` with the current states (read by `fmi2GetContinuousStates` just before) and \
`fmi2GetNominalsOfContinuousStates`, arrays of the model's number of states — are allowed in four different \
sets of states (InitializationMode/EventMode/ContinuousTimeMode/Terminated/Error; Instantiated/\
InitializationMode/EventMode/ContinuousTimeMode; ContinuousTimeMode; Instantiated/EventMode/ContinuousTimeMode/\
Terminated/Error), which tells five classes apart. The Model Exchange table marks exactly the same calls in \
Terminated and in Error, so no call can tell those two apart: the probe reads them as one class, and the cell \
shows the one the sequence reached (Error only after the failing `fmi2ExitInitializationMode`).
- *Valid arguments*: as in co-simulation, except: setters write to inputs and tunable parameters in EventMode \
(footnote 4) and only to continuous-time Real inputs in ContinuousTimeMode (footnote 5); arrays of the Model \
Exchange functions have the model's number of continuous states (variables with a `derivative` attribute) or \
`numberOfEventIndicators` (`⁰`: that number is 0); `fmi2SetContinuousStates` writes the states' start values; \
`fmi2SetTime` keeps the time in EventMode and sets one default step later otherwise; \
`fmi2CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint = fmi2True)` stays in ContinuousTimeMode; \
`fmi2GetDirectionalDerivative` (first output by first input) is `unsupported` where `<ModelExchange>` says \
`providesDirectionalDerivative=false`. Values read with `fmi2OK` must be finite (except in Error), nominals \
> 0, returned `fmi2Boolean`s `fmi2True` or `fmi2False`.

The co-simulation matrices above also have a row per Model Exchange function: on a co-simulation instance each \
must be `refused` (`fmi2Error` with a message) and leave the state unchanged.

";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_cover_every_state() {
        let states: Vec<MeState> = MeColumn::ALL.iter().map(|c| c.state()).collect();
        for s in MeState::ALL {
            assert!(states.contains(&s), "{s}");
        }
        assert_eq!(MeColumn::AfterReset.title(), "after fmi2Reset");
    }
}
