//! Driving an FMI 3.0 instance to a state, telling its state with the probes of
//! [`crate::standard3`], advancing it in its operating state, and comparing it with a twin.

use std::fmt;

use crate::recorder::Status;
use crate::fmu3::{DiscreteUpdate, Fmu3, Instance3, Plain, StepResult};
use crate::md3::Variability;
use crate::md3::{Causality, ModelDescription3, VarType, Variable};
use crate::standard3::{Interface, Probe, State3, candidates, signature};

/// The columns of the matrix: a state and how it is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Start {
    Instantiated,
    /// `fmi3EnterConfigurationMode` from Instantiated (a model with structural parameters).
    ConfigurationMode,
    InitializationMode,
    /// After `fmi3ExitInitializationMode` (Co-Simulation with event mode, Model Exchange).
    EventMode,
    StepMode,
    ContinuousTimeMode,
    ClockActivationMode,
    /// `fmi3Terminate` from the operating state.
    Terminated,
    /// `fmi3ExitInitializationMode` failed on a parameter the model rejects (the standard:
    /// Terminated, §2.3.1).
    TerminatedByError,
    /// `fmi3Reset` from the operating state.
    AfterReset,
}

impl Start {
    /// The columns that exist for an interface, in order (Configuration Mode is reached only in
    /// a model with structural parameters).
    pub fn columns(i: Interface) -> Vec<Start> {
        let mut v = vec![Self::Instantiated, Self::ConfigurationMode, Self::InitializationMode];
        match i {
            Interface::CsNoEvent => v.push(Self::StepMode),
            Interface::CsEvent => v.extend([Self::EventMode, Self::StepMode]),
            Interface::ModelExchange => v.extend([Self::EventMode, Self::ContinuousTimeMode]),
            Interface::ScheduledExecution => v.push(Self::ClockActivationMode),
        }
        v.extend([Self::Terminated, Self::TerminatedByError, Self::AfterReset]);
        v
    }

    /// The state the standard says the instance is in.
    pub const fn state(self) -> State3 {
        match self {
            Self::Instantiated | Self::AfterReset => State3::Instantiated,
            Self::ConfigurationMode => State3::ConfigurationMode,
            Self::InitializationMode => State3::InitializationMode,
            Self::EventMode => State3::EventMode,
            Self::StepMode => State3::StepMode,
            Self::ContinuousTimeMode => State3::ContinuousTimeMode,
            Self::ClockActivationMode => State3::ClockActivationMode,
            Self::Terminated | Self::TerminatedByError => State3::Terminated,
        }
    }

    pub const fn heading(self) -> &'static str {
        match self {
            Self::Instantiated => "Instantiated",
            Self::ConfigurationMode => "Configuration Mode",
            Self::InitializationMode => "Initialization Mode",
            Self::EventMode => "Event Mode",
            Self::StepMode => "Step Mode",
            Self::ContinuousTimeMode => "Continuous-Time Mode",
            Self::ClockActivationMode => "Clock Activation Mode",
            Self::Terminated => "Terminated",
            Self::TerminatedByError => "Terminated by an error",
            Self::AfterReset => "Instantiated after fmi3Reset",
        }
    }
}

impl fmt::Display for Start {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.heading())
    }
}

/// A parameter value the model rejects at `fmi3ExitInitializationMode` (searched among known
/// names): `(variable, value)`.
pub fn poison(md: &ModelDescription3) -> Option<(&Variable, f64)> {
    [("sample_time", -1.0), ("body_mass", -1.0), ("bump_frequency", -1.0)]
        .into_iter()
        .find_map(|(name, value)| md.by_name(name).filter(|v| v.is_settable()).map(|v| (v, value)))
}

/// The variable the third probe sets to its start value: a fixed Float64 parameter with a
/// start value that is not the poison; for a model without one, a Float64, Int32 or Boolean
/// variable with `initial = "exact"` and a start value that is no input, no tunable parameter
/// and not constant (settable in Instantiated and Initialization Mode, §2.3.2, §2.3.3, and in
/// none of the later states of this host's columns, §3.2.1, §4.2.1, §4.2.2, §5.2.1: there
/// only inputs and tunable parameters are; e.g. Stair's `counter`). `(type, vr, start value)`.
pub fn probe_parameter(md: &ModelDescription3) -> Option<(VarType, u32, f64)> {
    let poisoned = poison(md).map(|(v, _)| v.value_reference);
    let fixed = md
        .of_type(VarType::Float64)
        .filter(|v| v.causality == Causality::Parameter && v.variability == Variability::Fixed)
        .filter(|v| Some(v.value_reference) != poisoned)
        .find_map(|v| v.start_f64().map(|s| (VarType::Float64, v.value_reference, s)));
    fixed.or_else(|| {
        md.variables
            .iter()
            .filter(|v| matches!(v.var_type, VarType::Float64 | VarType::Int32 | VarType::Boolean))
            .filter(|v| v.initial.as_deref() == Some("exact") && v.variability != Variability::Constant)
            .filter(|v| !matches!(v.causality, Causality::Input | Causality::Independent))
            .filter(|v| !(v.causality == Causality::Parameter && v.variability == Variability::Tunable))
            .filter(|v| Some(v.value_reference) != poisoned)
            .find_map(|v| {
                let start = match v.var_type {
                    VarType::Boolean => v.start_bool().map(f64::from),
                    _ => v.start_f64(),
                };
                start.map(|s| (v.var_type, v.value_reference, s))
            })
    })
}

/// One call of a drive or probe, with its status and whether it logged an error.
pub fn ok(s: Status) -> bool {
    matches!(s, Status::Ok | Status::Warning)
}

fn expect(what: &str, s: Status) -> Result<(), String> {
    if ok(s) { Ok(()) } else { Err(format!("{what} returned {s}")) }
}

/// `fmi3UpdateDiscreteStates` until no further update is needed (at most 10 times).
pub fn settle(i: &Instance3<'_>) -> Result<DiscreteUpdate, String> {
    let mut u = DiscreteUpdate::default();
    for _ in 0..10 {
        expect("fmi3UpdateDiscreteStates", i.update_discrete_states(Some(&mut u)))?;
        if !u.discrete_states_need_update {
            return Ok(u);
        }
    }
    Err("fmi3UpdateDiscreteStates still needs an update after 10 calls".into())
}

/// Drives an instance to its operating state after initialization (Step Mode, Continuous-Time
/// Mode, Clock Activation Mode) from Initialization Mode.
fn to_operating(i: &Instance3<'_>) -> Result<(), String> {
    expect("fmi3ExitInitializationMode", i.plain(Plain::ExitInitializationMode))?;
    match i.interface {
        Interface::CsEvent => {
            settle(i)?;
            expect("fmi3EnterStepMode", i.plain(Plain::EnterStepMode))
        }
        Interface::ModelExchange => {
            settle(i)?;
            expect("fmi3EnterContinuousTimeMode", i.plain(Plain::EnterContinuousTimeMode))
        }
        _ => Ok(()),
    }
}

/// The start time the host uses.
pub fn start_time(md: &ModelDescription3) -> f64 {
    md.default_experiment.start_time.unwrap_or(0.0)
}

/// A fresh instance of `interface` driven to `start`.
pub fn drive<'a>(fmu: &'a Fmu3, interface: Interface, start: Start, name: &str) -> Result<Instance3<'a>, String> {
    let i = fmu.instantiate(interface, name)?;
    let t0 = start_time(&fmu.md);
    if start == Start::Instantiated {
        return Ok(i);
    }
    if start == Start::ConfigurationMode {
        expect("fmi3EnterConfigurationMode", i.plain(Plain::EnterConfigurationMode))?;
        return Ok(i);
    }
    if start == Start::TerminatedByError {
        let (v, value) = poison(&fmu.md).ok_or("no parameter known to be rejected")?;
        expect(
            &format!("fmi3Set{}({} = {value})", v.var_type.access().name(), v.name),
            i.set(v.var_type.access(), Some(&[v.value_reference]), 1, Some(&[value]), 1),
        )?;
        expect("fmi3EnterInitializationMode", i.enter_initialization_mode(None, t0, None))?;
        let s = i.plain(Plain::ExitInitializationMode);
        return if s == Status::Error {
            Ok(i)
        } else {
            Err(format!("fmi3ExitInitializationMode with {} = {value} returned {s}, not fmi3Error", v.name))
        };
    }
    expect("fmi3EnterInitializationMode", i.enter_initialization_mode(None, t0, None))?;
    match start {
        Start::InitializationMode => return Ok(i),
        Start::EventMode => {
            expect("fmi3ExitInitializationMode", i.plain(Plain::ExitInitializationMode))?;
            return Ok(i);
        }
        _ => {}
    }
    to_operating(&i)?;
    match start {
        Start::Terminated => expect("fmi3Terminate", i.plain(Plain::Terminate))?,
        Start::AfterReset => expect("fmi3Reset", i.plain(Plain::Reset))?,
        _ => {}
    }
    Ok(i)
}

/// What the probes saw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Probed {
    /// The state, if the probes name one.
    pub state: Option<State3>,
    /// The probes' outcomes, for reports.
    pub seen: String,
}

/// Tells the state of `inst` among `reachable` states of its interface. With `last` the
/// fourth probe may be made (it changes the state, so the instance must not be used again);
/// without it, a pair of states it would separate is reported as unknown.
pub fn probe(inst: &Instance3<'_>, reachable: &[State3], last: bool) -> Probed {
    let md = inst.md();
    let p = probe_parameter(md);
    let get = ok(inst.get(VarType::Float64, Some(&[]), 0, 0, false).0);
    let set = ok(inst.set(VarType::Float64, Some(&[]), 0, Some(&[]), 0));
    let fixed = match p {
        Some((t, vr, start)) => ok(inst.set(t, Some(&[vr]), 1, Some(&[start]), 1)),
        None => false,
    };
    let sig = [get, set, fixed];
    let mut seen = format!("get {} set {} fixed {}", u8::from(get), u8::from(set), u8::from(fixed));
    let mut c = candidates(inst.interface, reachable, sig);
    if p.is_none() {
        // No variable for the third probe (StateSpace: its parameters are tunable or
        // structural): the first two tell the states apart, and the fourth where they cannot.
        c = reachable.iter().copied().filter(|&s| signature(inst.interface, s)[..2] == sig[..2]).collect();
    }
    // States the first probes cannot tell apart, told by calls each allowed in one of them
    // only, made last as they change the state; a refused one changes nothing, so the next
    // may follow (FMI 3.0 §2.3.1: an illegal call returns fmi3Error and has no effect here).
    if c.len() > 1 && last {
        let interface = inst.interface;
        let fourth: [(State3, Probe, Plain, &str); 3] = [
            (State3::ConfigurationMode, Probe::LeaveConfigurationMode, Plain::ExitConfigurationMode, "leaveConfigurationMode"),
            (State3::InitializationMode, Probe::LeaveInitializationMode, Plain::ExitInitializationMode, "leaveInitializationMode"),
            (
                State3::EventMode,
                Probe::LeaveEventMode,
                if interface == Interface::ModelExchange { Plain::EnterContinuousTimeMode } else { Plain::EnterStepMode },
                "leaveEventMode",
            ),
        ];
        for (state, probe, call, name) in fourth {
            if c.len() < 2 || !c.contains(&state) {
                continue;
            }
            let left = ok(inst.plain(call));
            seen.push_str(&format!(" {name} {}", u8::from(left)));
            c.retain(|&s| probe.accepted(interface, s) == left);
            if left {
                break;
            }
        }
    }
    Probed { state: (c.len() == 1).then(|| c[0]), seen }
}

/// The variables the twin comparison reads: every Float64, Int32 and Boolean variable, with
/// its count of values (an array's elements).
fn readable(md: &ModelDescription3) -> Vec<(VarType, u32, String, usize)> {
    md.variables
        .iter()
        .filter(|v| matches!(v.var_type, VarType::Float64 | VarType::Int32 | VarType::Boolean))
        .map(|v| (v.var_type, v.value_reference, v.name.clone(), md.count(v)))
        .collect()
}

/// Every readable value's bits (an array's element by element, named `name[k]`).
pub fn snapshot(i: &Instance3<'_>) -> Result<Vec<(String, u64)>, String> {
    let mut values = Vec::new();
    for (t, vr, name, n) in readable(i.md()) {
        let (s, v) = i.get(t, Some(&[vr]), 1, n, false);
        if !ok(s) {
            return Err(format!("fmi3Get{}({name}) returned {s}", t.name()));
        }
        if n == 1 {
            values.push((name, v[0].to_bits()));
        } else {
            values.extend(v.iter().enumerate().map(|(k, x)| (format!("{name}[{k}]"), x.to_bits())));
        }
    }
    Ok(values)
}

/// One step of the operating state at time `t` (`h` long): fmi3DoStep (with event handling
/// in event mode), fmi3SetTime + fmi3CompletedIntegratorStep + an event iteration in Model
/// Exchange, fmi3ActivateModelPartition in Scheduled Execution.
pub fn advance(i: &Instance3<'_>, t: f64, h: f64) -> Result<(), String> {
    match i.interface {
        Interface::CsNoEvent | Interface::CsEvent => {
            let mut r = StepResult::default();
            expect("fmi3DoStep", i.do_step(t, h, false, Some(&mut r)))?;
            if r.event_handling_needed && i.interface == Interface::CsEvent {
                expect("fmi3EnterEventMode", i.plain(Plain::EnterEventMode))?;
                settle(i)?;
                expect("fmi3EnterStepMode", i.plain(Plain::EnterStepMode))?;
            }
            Ok(())
        }
        Interface::ModelExchange => {
            expect("fmi3SetTime", i.set_time(t + h))?;
            let mut flags = [false; 2];
            expect("fmi3CompletedIntegratorStep", i.completed_integrator_step(false, Some(&mut flags)))?;
            expect("fmi3EnterEventMode", i.plain(Plain::EnterEventMode))?;
            settle(i)?;
            expect("fmi3EnterContinuousTimeMode", i.plain(Plain::EnterContinuousTimeMode))
        }
        Interface::ScheduledExecution => {
            let clock = i.md().input_clocks().next().map(|c| c.value_reference).ok_or("no input clock")?;
            expect("fmi3ActivateModelPartition", i.activate_model_partition(clock, t))
        }
    }
}

/// Advances `a` and `b` by `steps` equal steps from `t0` and requires every readable value
/// to agree bit for bit after each.
pub fn compare_twins(a: &Instance3<'_>, b: &Instance3<'_>, t0: f64, h: f64, steps: usize) -> Result<(), String> {
    for k in 0..steps {
        let t = t0 + k as f64 * h;
        advance(a, t, h).map_err(|e| format!("after the bad input, step {k}: {e}"))?;
        advance(b, t, h).map_err(|e| format!("twin, step {k}: {e}"))?;
        let (sa, sb) = (snapshot(a)?, snapshot(b)?);
        if let Some(((name, x), (_, y))) = sa.iter().zip(&sb).find(|(x, y)| x != y) {
            return Err(format!(
                "after step {k}, {name} = {} differs from the twin's {}",
                f64::from_bits(*x),
                f64::from_bits(*y)
            ));
        }
    }
    Ok(())
}
