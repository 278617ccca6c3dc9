//! `fmi-host matrix3`: for each FMI 3.0 FMU and each interface it declares, every function
//! that takes an instance in every reachable state (a fresh instance per cell, its state told
//! afterwards by the probes of [`crate::standard3`]), checked against the standard's table;
//! then a table of bad inputs, each compared afterwards with a twin instance bit for bit.

use std::ffi::CString;
use std::fmt::Write as _;

use crate::drive3::{self, Start, compare_twins, drive, ok, probe, start_time};
use crate::recorder::{Message, Status};
use crate::fmu3::{DiscreteUpdate, Fmu3, Instance3, MeArray, Plain, StepResult};
use crate::md3::{Causality, VarType};
use crate::mutate::{self, Mutation};
use crate::standard3::{self, Allowed, Capability, Function3, Interface, State3};

/// The result of a run.
#[derive(Debug, Default)]
pub struct Report3 {
    pub markdown: String,
    pub cells: usize,
    pub bad_inputs: usize,
    pub failures: Vec<String>,
    /// Cell failures grouped by (function, what happened, expected) → (cells, where).
    grouped: std::collections::BTreeMap<(String, String), (usize, std::collections::BTreeSet<String>)>,
}

/// What one call did.
struct Outcome {
    status: Status,
    messages: Vec<Message>,
    after: Option<State3>,
    seen: String,
    /// The cell could not be prepared (e.g. no FMU state to pass).
    skipped: Option<String>,
}

fn inputs_of(md: &crate::md3::ModelDescription3, t: VarType) -> (Vec<u32>, Vec<f64>) {
    // Of the float types only the continuous inputs: those may be set in every state a set is
    // allowed in, Continuous-Time Mode included (§3.2.3: there no discrete input may be set).
    let continuous = |v: &&crate::md3::Variable| {
        !matches!(t, VarType::Float32 | VarType::Float64) || v.variability == crate::md3::Variability::Continuous
    };
    // An array input passes a value per element (its start values).
    let inputs: Vec<_> = md.accessed_by(t).filter(|v| v.causality == Causality::Input).filter(continuous).collect();
    (inputs.iter().map(|v| v.value_reference).collect(), inputs.iter().flat_map(|v| md.start_values(v)).collect())
}

/// Calls `f` once with valid arguments on `i` (in `state`, at the start time).
pub(crate) fn call(
    i: &Instance3<'_>,
    state: State3,
    f: Function3,
    t: f64,
    h: f64,
    mark: &mut usize,
) -> Result<Status, String> {
    use Function3::*;
    *mark = i.recorder().len();
    let md = i.md();
    let clocks: Vec<u32> = md.input_clocks().map(|c| c.value_reference).collect();
    let n_states = md.number_of_states();
    let n_ind = md.number_of_event_indicators;
    let output = md.variables.iter().find(|v| v.causality == Causality::Output && v.var_type == VarType::Float64);
    let input = md.variables.iter().find(|v| v.causality == Causality::Input && v.var_type == VarType::Float64);
    let with_state = |then: &dyn Fn(usize) -> Status| -> Result<Status, String> {
        let mut s = 0usize;
        let g = i.get_fmu_state(Some(&mut s));
        if !ok(g) || s == 0 {
            return Err(format!("fmi3GetFMUState returned {g}: no FMU state to pass"));
        }
        Ok(then(s))
    };
    Ok(match f {
        SetDebugLogging => i.set_debug_logging(false, 0, None),
        EnterInitializationMode => i.enter_initialization_mode(None, t, None),
        ExitInitializationMode => i.plain(Plain::ExitInitializationMode),
        EnterEventMode => i.plain(Plain::EnterEventMode),
        Terminate => i.plain(Plain::Terminate),
        Reset => i.plain(Plain::Reset),
        EnterConfigurationMode => i.plain(Plain::EnterConfigurationMode),
        ExitConfigurationMode => i.plain(Plain::ExitConfigurationMode),
        EvaluateDiscreteStates => i.plain(Plain::EvaluateDiscreteStates),
        EnterContinuousTimeMode => i.plain(Plain::EnterContinuousTimeMode),
        EnterStepMode => i.plain(Plain::EnterStepMode),
        Get(ty) => {
            let vrs: Vec<u32> = md.accessed_by(ty).map(|v| v.value_reference).collect();
            i.get(ty, Some(&vrs), vrs.len(), md.count_of(&vrs), false).0
        }
        // In Configuration Mode only the structural parameters may be set (§2.3), to their starts.
        Set(ty) if state == State3::ConfigurationMode => {
            let structural: Vec<_> =
                md.accessed_by(ty).filter(|v| v.causality == Causality::StructuralParameter).collect();
            let vrs: Vec<u32> = structural.iter().map(|v| v.value_reference).collect();
            let values: Vec<f64> = structural.iter().flat_map(|v| md.start_values(v)).collect();
            i.set(ty, Some(&vrs), vrs.len(), Some(&values), values.len())
        }
        Set(ty) => {
            let (vrs, values) = inputs_of(md, ty);
            i.set(ty, Some(&vrs), vrs.len(), Some(&values), values.len())
        }
        GetClock => i.get_clock(Some(&[]), 0, Some(&mut [])),
        SetClock => i.set_clock(Some(&[]), 0, Some(&[])),
        GetNumberOfVariableDependencies => {
            let mut n = 0;
            i.get_number_of_variable_dependencies(output.map_or(0, |v| v.value_reference), Some(&mut n))
        }
        GetVariableDependencies => i.get_variable_dependencies(output.map_or(0, |v| v.value_reference), 0),
        GetFmuState => {
            let mut s = 0usize;
            let status = i.get_fmu_state(Some(&mut s));
            if s != 0 {
                i.free_fmu_state(Some(&mut s));
            }
            status
        }
        SetFmuState => with_state(&|s| i.set_fmu_state(s))?,
        FreeFmuState => with_state(&|mut s| i.free_fmu_state(Some(&mut s)))?,
        SerializedFmuStateSize => with_state(&|s| i.serialized_fmu_state_size(s, Some(&mut 0)))?,
        SerializeFmuState => with_state(&|s| {
            let mut size = 0;
            i.serialized_fmu_state_size(s, Some(&mut size));
            let mut blob = vec![0u8; size];
            i.serialize_fmu_state(s, size, Some(&mut blob))
        })?,
        DeserializeFmuState => {
            let mut state = 0usize;
            let g = i.get_fmu_state(Some(&mut state));
            if !ok(g) || state == 0 {
                return Err(format!("fmi3GetFMUState returned {g}: no FMU state to pass"));
            }
            let mut size = 0;
            i.serialized_fmu_state_size(state, Some(&mut size));
            let mut blob = vec![0u8; size];
            i.serialize_fmu_state(state, size, Some(&mut blob));
            let mut restored = 0usize;
            i.deserialize_fmu_state(Some(&blob), blob.len(), Some(&mut restored))
        }
        GetDirectionalDerivative | GetAdjointDerivative => {
            let (u, k) = (output.map(|v| v.value_reference), input.map(|v| v.value_reference));
            let (u, k): (Vec<u32>, Vec<u32>) = (u.into_iter().collect(), k.into_iter().collect());
            let adjoint = f == GetAdjointDerivative;
            let (n_seed, n_sens) = if adjoint { (u.len(), k.len()) } else { (k.len(), u.len()) };
            let seed = vec![1.0; n_seed];
            let mut sens = vec![0.0; n_sens];
            i.derivative(adjoint, Some(&u), u.len(), Some(&k), k.len(), Some(&seed), n_seed, Some(&mut sens), n_sens)
        }
        GetIntervalDecimal => {
            let (mut iv, mut q) = (vec![0.0; clocks.len()], vec![0; clocks.len()]);
            i.get_interval_decimal(Some(&clocks), clocks.len(), Some(&mut iv), Some(&mut q))
        }
        GetIntervalFraction => i.get_interval_fraction(Some(&[]), 0, false),
        GetShiftDecimal => {
            let mut sh = vec![0.0; clocks.len()];
            i.get_shift_decimal(Some(&clocks), clocks.len(), Some(&mut sh))
        }
        GetShiftFraction => i.get_shift_fraction(Some(&[]), 0, false),
        SetIntervalDecimal => i.set_decimal(false, Some(&[]), 0, Some(&[])),
        SetShiftDecimal => i.set_decimal(true, Some(&[]), 0, Some(&[])),
        SetIntervalFraction => i.set_fraction(false, Some(&[]), 0, Some(&[]), Some(&[])),
        SetShiftFraction => i.set_fraction(true, Some(&[]), 0, Some(&[]), Some(&[])),
        UpdateDiscreteStates => i.update_discrete_states(Some(&mut DiscreteUpdate::default())),
        CompletedIntegratorStep => i.completed_integrator_step(true, Some(&mut [false; 2])),
        SetTime => i.set_time(t + h),
        SetContinuousStates => {
            let mut x = vec![0.0; n_states];
            if !ok(i.me_array(MeArray::States, Some(&mut x), n_states)) {
                let start = |v: &crate::md3::Variable| md.start_values(v);
                x = md.states().iter().flat_map(|v| v.map_or_else(|| vec![0.0], start)).collect();
            }
            *mark = i.recorder().len();
            i.set_continuous_states(Some(&x), n_states)
        }
        GetContinuousStateDerivatives => i.me_array(MeArray::Derivatives, Some(&mut vec![0.0; n_states]), n_states),
        GetEventIndicators => i.me_array(MeArray::EventIndicators, Some(&mut vec![0.0; n_ind]), n_ind),
        GetContinuousStates => i.me_array(MeArray::States, Some(&mut vec![0.0; n_states]), n_states),
        GetNominalsOfContinuousStates => i.me_array(MeArray::Nominals, Some(&mut vec![0.0; n_states]), n_states),
        GetNumberOfEventIndicators => i.get_count(true, Some(&mut 0)),
        GetNumberOfContinuousStates => i.get_count(false, Some(&mut 0)),
        GetOutputDerivatives => {
            let vr: Vec<u32> = output.map(|v| v.value_reference).into_iter().collect();
            let n = vr.len();
            i.get_output_derivatives(Some(&vr), n, Some(&vec![1; n]), Some(&mut vec![0.0; n]), n)
        }
        DoStep => i.do_step(t, h, false, Some(&mut StepResult::default())),
        ActivateModelPartition => i.activate_model_partition(clocks.first().copied().unwrap_or(0), t),
    })
}

/// How a cell is read.
fn verdict(fmu: &Fmu3, interface: Interface, start: Start, f: Function3, o: &Outcome) -> (String, Option<String>) {
    let s = start.state();
    let md = &fmu.md;
    let capability = f.capability().filter(|c| !matches!(c, Capability::VariablesOf(_)));
    let unsupported = capability.filter(|c| !c.holds(md, interface.kind()));
    let allowed = if f.belongs_to(interface) { f.allowed_for(md, interface, s) } else { Allowed::No };
    let errors: Vec<&Message> = o.messages.iter().filter(|m| m.status == Status::Error).collect();
    let illegal_msg = errors.iter().any(|m| m.text.contains("Illegal call sequence"));
    let first = errors.first().map_or(String::new(), |m| format!(": \"{}\"", m.text));
    let rejected_cleanly = |what: &str, need_illegal: bool| -> (String, Option<String>) {
        if o.status != Status::Error {
            return (format!("**FAIL** {}", o.status), Some(format!("{what}: expected fmi3Error, got {}", o.status)));
        }
        if errors.is_empty() {
            return ("**FAIL** no message".into(), Some(format!("{what}: fmi3Error without an error message")));
        }
        if need_illegal && !illegal_msg {
            return (
                "**FAIL** message".into(),
                Some(format!("{what}: the message does not say \"Illegal call sequence\"{first}")),
            );
        }
        if o.after != Some(s) {
            return (
                "**FAIL** state".into(),
                Some(format!("{what}: rejected, but the state is {:?} afterwards ({}), not {s}", o.after, o.seen)),
            );
        }
        (String::new(), None)
    };
    let accepted = |what: &str| -> (String, Option<String>) {
        let expected = if f == Function3::SetFmuState { s } else { f.next_state(interface, s) };
        if !ok(o.status) {
            return (
                format!("**FAIL** {}", o.status),
                Some(format!("{what}: expected fmi3OK, got {}{first}", o.status)),
            );
        }
        if o.after != Some(expected) {
            return (
                "**FAIL** state".into(),
                Some(format!("{what}: accepted, then in {:?} ({}), not {expected}", o.after, o.seen)),
            );
        }
        (String::new(), None)
    };
    if let Some(why) = &o.skipped {
        return (format!("n/a ({why})"), None);
    }
    match allowed {
        Allowed::No => {
            // A function no state of the interface certainly allows (only open cells) may be
            // refused with any message, like an unsupported one.
            let certain = interface.states().iter().any(|&st| f.allowed_for(md, interface, st) == Allowed::Yes);
            let need_illegal = f.belongs_to(interface) && unsupported.is_none() && certain;
            let kind = if !f.belongs_to(interface) {
                "other interface"
            } else if unsupported.is_some() {
                "illegal, unsupported"
            } else {
                "illegal"
            };
            let (fail_cell, fail) = rejected_cleanly(&format!("not allowed ({kind})"), need_illegal);
            if fail.is_some() { (fail_cell, fail) } else { (format!("✗ {kind}"), None) }
        }
        Allowed::Yes if unsupported.is_some() => {
            let c = unsupported.map(Capability::describe).unwrap_or_default();
            let (fail_cell, fail) = rejected_cleanly(&format!("unsupported ({c})"), false);
            if fail.is_some() { (fail_cell, fail) } else { (format!("✗ {c}"), None) }
        }
        Allowed::Yes => {
            if start == Start::TerminatedByError && f == Function3::GetFmuState && o.status == Status::Error {
                let (fail_cell, fail) = rejected_cleanly("after an error", false);
                return if fail.is_some() { (fail_cell, fail) } else { ("✗ (after an error)".into(), None) };
            }
            let (fail_cell, fail) = accepted("allowed");
            if fail.is_some() {
                (fail_cell, fail)
            } else {
                let next = if f == Function3::SetFmuState { s } else { f.next_state(interface, s) };
                (if next == s { "OK".into() } else { format!("OK → {next}") }, None)
            }
        }
        Allowed::Open(reason) => {
            if ok(o.status) {
                let (fail_cell, fail) = accepted(&format!("open ({reason})"));
                if fail.is_some() { (fail_cell, fail) } else { ("open: OK".into(), None) }
            } else {
                let (fail_cell, fail) = rejected_cleanly(&format!("open ({reason})"), false);
                if fail.is_some() { (fail_cell, fail) } else { ("open: ✗".into(), None) }
            }
        }
    }
}

fn drive_sequence(interface: Interface, start: Start) -> String {
    let inst = match interface {
        Interface::CsNoEvent => "fmi3InstantiateCoSimulation(eventModeUsed = false)",
        Interface::CsEvent => "fmi3InstantiateCoSimulation(eventModeUsed = true)",
        Interface::ModelExchange => "fmi3InstantiateModelExchange",
        Interface::ScheduledExecution => "fmi3InstantiateScheduledExecution",
    };
    let operating = match interface {
        Interface::CsNoEvent | Interface::ScheduledExecution => "fmi3ExitInitializationMode",
        Interface::CsEvent => "fmi3ExitInitializationMode, fmi3UpdateDiscreteStates, fmi3EnterStepMode",
        Interface::ModelExchange => "fmi3ExitInitializationMode, fmi3UpdateDiscreteStates, fmi3EnterContinuousTimeMode",
    };
    match start {
        Start::Instantiated => inst.into(),
        Start::ConfigurationMode => format!("{inst}, fmi3EnterConfigurationMode"),
        Start::InitializationMode => format!("{inst}, fmi3EnterInitializationMode"),
        Start::EventMode => format!("{inst}, fmi3EnterInitializationMode, fmi3ExitInitializationMode"),
        Start::StepMode | Start::ContinuousTimeMode | Start::ClockActivationMode => {
            format!("{inst}, fmi3EnterInitializationMode, {operating}")
        }
        Start::Terminated => format!("{inst}, fmi3EnterInitializationMode, {operating}, fmi3Terminate"),
        Start::TerminatedByError => {
            format!(
                "{inst}, fmi3Set (a rejected parameter value), fmi3EnterInitializationMode, fmi3ExitInitializationMode → fmi3Error"
            )
        }
        Start::AfterReset => format!("{inst}, fmi3EnterInitializationMode, {operating}, fmi3Reset"),
    }
}

fn cell(fmu: &Fmu3, interface: Interface, start: Start, f: Function3, reachable: &[State3]) -> Result<Outcome, String> {
    let i = drive(fmu, interface, start, "cell")?;
    let (t, h) = (start_time(&fmu.md), fmu.md.step_size());
    let mut mark = i.recorder().len();
    let status = match call(&i, start.state(), f, t, h, &mut mark) {
        Ok(s) => s,
        Err(why) => {
            return Ok(Outcome {
                status: Status::Ok,
                messages: Vec::new(),
                after: None,
                seen: String::new(),
                skipped: Some(why),
            });
        }
    };
    let messages = i.recorder().since(mark);
    let p = probe(&i, reachable, true);
    Ok(Outcome { status, messages, after: p.state, seen: p.seen, skipped: None })
}

/// One bad input: the call, made on `bad` (driven like `twin`); `Err` if it was not rejected
/// cleanly.
fn bad_input(
    fmu: &Fmu3,
    interface: Interface,
    name: &str,
    bad: &dyn Fn(&Instance3<'_>) -> Status,
) -> Result<String, String> {
    let reachable = interface.reachable(&fmu.md);
    let operating = match interface {
        Interface::CsNoEvent | Interface::CsEvent => Start::StepMode,
        Interface::ModelExchange => Start::ContinuousTimeMode,
        Interface::ScheduledExecution => Start::ClockActivationMode,
    };
    let (t0, h) = (start_time(&fmu.md), fmu.md.step_size());
    let a = drive(fmu, interface, operating, "bad")?;
    let b = drive(fmu, interface, operating, "twin")?;
    // Two good steps first, so that the state is not the initial one.
    compare_twins(&a, &b, t0, h, 2)?;
    let mark = a.recorder().len();
    let status = bad(&a);
    let messages = a.recorder().since(mark);
    let error = messages.iter().find(|m| m.status == Status::Error);
    if status != Status::Error {
        return Err(format!("{name}: returned {status}, not fmi3Error"));
    }
    let Some(error) = error else { return Err(format!("{name}: fmi3Error without an error message")) };
    let p = probe(&a, &reachable, false);
    if p.state.is_none_or(|s| s != operating.state()) && p.state.is_some() {
        return Err(format!("{name}: the state changed to {:?}", p.state));
    }
    compare_twins(&a, &b, t0 + 2.0 * h, h, 3).map_err(|e| format!("{name}: {e}"))?;
    Ok(error.text.clone())
}

/// A bad call made on an instance in its operating state.
type BadCall = Box<dyn Fn(&Instance3<'_>) -> Status>;

/// The bad inputs of one interface, as `(what, result)`.
fn bad_inputs(fmu: &Fmu3, interface: Interface) -> Vec<(String, Result<String, String>)> {
    let md = &fmu.md;
    let unknown = md.max_value_reference() + 1000;
    let output = md.variables.iter().find(|v| v.causality == Causality::Output && v.var_type == VarType::Float64);
    let out_vr = output.map_or(0, |v| v.value_reference);
    // An array passes its elements: `out_n` values for the output.
    let out_n = output.map_or(1, |v| md.count(v));
    let input = md.variables.iter().find(|v| v.causality == Causality::Input && v.var_type == VarType::Float64);
    let mut cases: Vec<(String, BadCall)> = vec![
        ("fmi3GetFloat64(vr = NULL, n = 1)".into(), Box::new(|i| i.get(VarType::Float64, None, 1, 1, false).0)),
        (
            format!("fmi3GetFloat64(values = NULL, nValues = {out_n})"),
            Box::new(move |i| i.get(VarType::Float64, Some(&[out_vr]), 1, out_n, true).0),
        ),
        ("fmi3SetFloat64(vr = NULL, n = 1)".into(), Box::new(|i| i.set(VarType::Float64, None, 1, Some(&[0.0]), 1))),
        (
            if out_n == 1 {
                "fmi3GetFloat64(nValues = 2 for one Float64)".into()
            } else {
                format!("fmi3GetFloat64(nValues = {} for an array of {out_n})", out_n + 1)
            },
            Box::new(move |i| i.get(VarType::Float64, Some(&[out_vr]), 1, out_n + 1, false).0),
        ),
        (
            format!("fmi3GetFloat64(unknown vr {unknown})"),
            Box::new(move |i| i.get(VarType::Float64, Some(&[unknown]), 1, 1, false).0),
        ),
        (
            format!("fmi3SetFloat64(unknown vr {unknown})"),
            Box::new(move |i| i.set(VarType::Float64, Some(&[unknown]), 1, Some(&[1.0]), 1)),
        ),
        ("fmi3DeserializeFMUState(NULL, 8)".into(), Box::new(|i| i.deserialize_fmu_state(None, 8, Some(&mut 0)))),
    ];
    if let Some(v) = input {
        let (vr, n) = (v.value_reference, md.count(v));
        let element = if n == 1 { String::new() } else { "[0]".into() };
        for (label, x) in [("NaN", f64::NAN), ("+inf", f64::INFINITY)] {
            let mut values = md.start_values(v);
            values[0] = x;
            cases.push((
                format!("fmi3SetFloat64({}{element} = {label})", v.name),
                Box::new(move |i| i.set(VarType::Float64, Some(&[vr]), 1, Some(&values), n)),
            ));
        }
        if n > 1 {
            // An array set with one element too few.
            let values = md.start_values(v);
            cases.push((
                format!("fmi3SetFloat64({}, nValues = {} for an array of {n})", v.name, n - 1),
                Box::new(move |i| i.set(VarType::Float64, Some(&[vr]), 1, Some(&values), n - 1)),
            ));
        }
    }
    if let Some(v) = output {
        let vr = v.value_reference;
        cases.push((
            format!("fmi3SetFloat64(output {})", v.name),
            Box::new(move |i| i.set(VarType::Float64, Some(&[vr]), 1, Some(&vec![1.0; out_n]), out_n)),
        ));
    }
    // A structural parameter is set in Configuration Mode only (§2.3).
    if let Some(v) = md.variables.iter().find(|v| v.causality == Causality::StructuralParameter) {
        let (vr, t, start) = (v.value_reference, v.var_type.access(), v.start_f64().unwrap_or(0.0));
        cases.push((
            format!("fmi3Set{}(structural parameter {} = its start, after Configuration Mode)", t.name(), v.name),
            Box::new(move |i| i.set(t, Some(&[vr]), 1, Some(&[start]), 1)),
        ));
    }
    // FMI 3.0's other numeric types and the Enumerations, where the model has inputs of them:
    // a value of another type, an output, a non-finite Float32, a value that is no item's.
    let other_numeric = standard3::TYPES
        .into_iter()
        .filter(|t| !matches!(t, VarType::Float64 | VarType::Boolean | VarType::String | VarType::Binary));
    for t in other_numeric.chain([VarType::Enumeration]) {
        let Some(v) = md.variables.iter().find(|v| v.causality == Causality::Input && v.var_type == t) else {
            continue;
        };
        let (vr, access) = (v.value_reference, t.access());
        let other = if access == VarType::Float32 { VarType::Int16 } else { VarType::Float32 };
        cases.push((
            format!("fmi3Set{}({}, of type {})", other.name(), v.name, t.name()),
            Box::new(move |i| i.set(other, Some(&[vr]), 1, Some(&[1.0]), 1)),
        ));
        if let Some(out) = md.variables.iter().find(|o| o.causality == Causality::Output && o.var_type == t) {
            let out_vr = out.value_reference;
            cases.push((
                format!("fmi3Set{}(output {})", access.name(), out.name),
                Box::new(move |i| i.set(access, Some(&[out_vr]), 1, Some(&[1.0]), 1)),
            ));
        }
        if t == VarType::Float32 {
            for (label, x) in [("NaN", f64::NAN), ("-inf", f64::NEG_INFINITY)] {
                cases.push((
                    format!("fmi3SetFloat32({} = {label})", v.name),
                    Box::new(move |i| i.set(VarType::Float32, Some(&[vr]), 1, Some(&[x]), 1)),
                ));
            }
        }
        if let (VarType::Enumeration, Some(bad)) = (t, md.enumeration_non_item(v)) {
            cases.push((
                format!("fmi3SetInt64({} = {bad}, no item of its type)", v.name),
                Box::new(move |i| i.set(VarType::Int64, Some(&[vr]), 1, Some(&[bad as f64]), 1)),
            ));
        }
    }
    // The independent variable is never set through fmi3SetFloat64.
    if let Some(time) = md.variables.iter().find(|v| v.causality == Causality::Independent) {
        let vr = time.value_reference;
        cases.push((
            format!("fmi3SetFloat64(time, the independent variable, vr {vr})"),
            Box::new(move |i| i.set(VarType::Float64, Some(&[vr]), 1, Some(&[1.0]), 1)),
        ));
    }
    for (label, m) in [
        ("a model-state Real set to NaN, length and CRC-32 fitted", Mutation::ModelStateReal { index: 0, value: f64::NAN }),
        ("a model-state Real set to +inf, length and CRC-32 fitted", Mutation::ModelStateReal { index: 0, value: f64::INFINITY }),
        ("bit flip", Mutation::FlipBits(vec![3, 77])),
        ("truncated", Mutation::Truncate(10)),
        ("empty", Mutation::Empty),
        ("random bytes", Mutation::Garbage(vec![0x5a; 64])),
        ("doubled", Mutation::Doubled),
    ] {
        cases.push((
            format!("fmi3DeserializeFMUState(serialized state, {label})"),
            Box::new(move |i| {
                let mut s = 0usize;
                let mut size = 0usize;
                if !ok(i.get_fmu_state(Some(&mut s))) || !ok(i.serialized_fmu_state_size(s, Some(&mut size))) {
                    return Status::Invalid(-1);
                }
                let mut blob = vec![0u8; size];
                i.serialize_fmu_state(s, size, Some(&mut blob));
                i.free_fmu_state(Some(&mut s));
                let bad = mutate::apply(&blob, &m);
                let mut restored = 0usize;
                i.deserialize_fmu_state(Some(&bad), bad.len(), Some(&mut restored))
            }),
        ));
    }
    match interface {
        Interface::CsNoEvent | Interface::CsEvent => {
            cases.push(("fmi3DoStep(h = 0)".into(), Box::new(|i| i.do_step(0.002, 0.0, false, None))));
            cases.push((
                "fmi3DoStep(t = NaN)".into(),
                Box::new(|i| i.do_step(f64::NAN, 0.001, false, Some(&mut StepResult::default()))),
            ));
        }
        Interface::ModelExchange => {
            cases.push(("fmi3SetTime(NaN)".into(), Box::new(|i| i.set_time(f64::NAN))));
            let t0 = start_time(md);
            cases.push((format!("fmi3SetTime({}, before the start time)", t0 - 1.0), Box::new(move |i| i.set_time(t0 - 1.0))));
            let n = md.number_of_states();
            if n > 0 {
                cases.push((
                    format!("fmi3SetContinuousStates(NaN × {n})"),
                    Box::new(move |i| i.set_continuous_states(Some(&vec![f64::NAN; n]), n)),
                ));
                cases.push((
                    format!("fmi3GetContinuousStates(n = {})", n + 1),
                    Box::new(move |i| i.me_array(MeArray::States, Some(&mut vec![0.0; n + 1]), n + 1)),
                ));
            }
        }
        Interface::ScheduledExecution => {
            cases.push((
                format!("fmi3ActivateModelPartition(unknown clock {unknown})"),
                Box::new(move |i| i.activate_model_partition(unknown, 0.002)),
            ));
            cases.push((
                format!("fmi3ActivateModelPartition(vr {out_vr}, not a clock)"),
                Box::new(move |i| i.activate_model_partition(out_vr, 0.002)),
            ));
            // The drive's two good steps activated the clock at t0 and t0 + h: again at t0 + h.
            if let Some(clock) = md.input_clocks().next().map(|c| c.value_reference) {
                let again = start_time(md) + md.step_size();
                cases.push((
                    format!("fmi3ActivateModelPartition(clock {clock}, a second time at {again})"),
                    Box::new(move |i| i.activate_model_partition(clock, again)),
                ));
            }
        }
    }
    cases.into_iter().map(|(name, f)| (name.clone(), bad_input(fmu, interface, &name, &*f))).collect()
}

/// Instantiation with bad arguments: each must return NULL with a message.
fn bad_instantiations(fmu: &Fmu3, interface: Interface) -> Vec<(String, Result<String, String>)> {
    let good = fmu.instantiate_args(interface, "bad");
    let mut wrong_token = good.clone();
    wrong_token.token = Some(CString::new("{00000000-0000-0000-0000-000000000000}").unwrap_or_default());
    let mut null_token = good.clone();
    null_token.token = None;
    let mut empty_name = good.clone();
    empty_name.name = Some(CString::default());
    let mut null_name = good.clone();
    null_name.name = None;
    let mut blank_name = good.clone();
    blank_name.name = Some(CString::new(" \t ").unwrap_or_default());
    let mut cases = vec![
        ("wrong instantiationToken", wrong_token),
        ("instantiationToken = NULL", null_token),
        ("instanceName = \"\"", empty_name),
        ("instanceName = \" \\t \" (blanks only)", blank_name),
        ("instanceName = NULL", null_name),
    ];
    if interface == Interface::CsNoEvent && !fmu.md.flag(crate::md3::Kind::CoSimulation, "hasEventMode") {
        let mut event = good.clone();
        event.event_mode_used = true;
        cases.push(("eventModeUsed = true without hasEventMode", event));
    }
    cases
        .into_iter()
        .map(|(name, args)| {
            let r = match fmu.try_instantiate(&args) {
                Ok(_) => Err(format!("{name}: an instance was returned")),
                Err(messages) => match messages.iter().find(|m| m.status == Status::Error) {
                    Some(m) => Ok(m.text.clone()),
                    None => Err(format!("{name}: NULL without an error message")),
                },
            };
            (name.to_owned(), r)
        })
        .collect()
}

fn escape(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// Runs everything on `fmus`; `command` is how the run was invoked (for the header).
pub fn run(fmus: &[Fmu3], command: &str) -> Report3 {
    let mut r = Report3::default();
    let mut md = String::new();
    let _ = writeln!(md, "# FMI 3.0 call × state matrix and bad inputs (generated)");
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "Generated by `{command}` (crate `fmu/host`, an independent FMI 3.0 importer); `cargo xtask test` regenerates it. \
         **Do not edit by hand.**"
    );
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "How to read it. For each FMU and each interface its model description declares (Co-Simulation without and \
         with event mode, Model Exchange, Scheduled Execution), a row per FMI 3.0 function that takes an instance and a \
         column per reachable state. Each cell is a fresh instance driven into the column's state, one call of the \
         function with valid arguments (arrays of the declared variables of that type, or none where the model has \
         none; see `src/matrix3.rs`), then the state told again by probes (`fmi3GetFloat64` and `fmi3SetFloat64` with \
         no variables, `fmi3SetFloat64` of a fixed parameter to its start value, and last `fmi3EnterStepMode` or \
         `fmi3EnterContinuousTimeMode` where those leave Event Mode and Step or Continuous-Time Mode apart). The expectation comes from the host's own \
         encoding of the FMI 3.0.2 state machines (`src/standard3.rs`), not from the FMU:"
    );
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "- `OK` / `OK → S`: allowed; returned fmi3OK and the instance is then in the standard's next state S.\n\
         - `✗ illegal`: not allowed in the state; returned fmi3Error, logged a message containing \"Illegal call \
         sequence\", and the state is unchanged.\n\
         - `✗ other interface`: the function belongs to no state of this interface; fmi3Error with a message, state \
         unchanged.\n\
         - `✗ <capability>` / `✗ illegal, unsupported`: an optional function the model description does not offer \
         (the flag shown is false): fmi3Error with a message, state unchanged, whatever the state.\n\
         - `open: OK` / `open: ✗`: the standard's text does not settle the cell (the reason is in `src/standard3.rs`); \
         either outcome is accepted.\n\
         - `**FAIL** …`: the FMU did something else; every failure is listed with its sequence below the table.\n\
         - `n/a`: the cell needs an argument the state cannot give (an FMU state after a refused fmi3GetFMUState)."
    );
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "Columns: the standard's state; \"Terminated by an error\" is the state after `fmi3ExitInitializationMode` \
         failed on a parameter value the model rejects (FMI 3.0 has no Error state: a function returning fmi3Error takes \
         the FMU to Terminated, §2.3.1, and values are then for debugging only, so `fmi3GetFMUState` may be refused \
         there: `✗ (after an error)`). A refused call must leave the state as it was (the FMI 2.0 rule; FMI 3.0 says \
         the FMU is then in Terminated and the importer may only call fmi3SetFMUState, fmi3Reset or fmi3FreeInstance, \
         which all work in every state either way). Configuration Mode is a column where the model has structural \
         parameters (reached by fmi3EnterConfigurationMode from Instantiated; where no fixed parameter can tell it from \
         Instantiated, and Initialization Mode from the states after it, fmi3ExitConfigurationMode and \
         fmi3ExitInitializationMode are made last, each after the one refused before it). Unreachable states: \
         Reconfiguration Mode (no tunable structural parameters), Step Discarded (fmi3DoStep never returns fmi3Discard), Intermediate Update and Clock \
         Update Mode (only inside callbacks this host passes as NULL)."
    );
    for fmu in fmus {
        let _ = writeln!(md);
        let _ = writeln!(md, "## {} (`{}`, FMI {})", fmu.md.model_name, fmu.file_name(), fmu.version());
        // Notes on the columns where this FMU differs from the legend.
        let fixed_probe = fmu.md.variables.iter().any(|v| {
            v.var_type == VarType::Float64 && v.causality == Causality::Parameter && v.variability == crate::md3::Variability::Fixed
        });
        if let (false, Some((t, vr, start))) = (fixed_probe, drive3::probe_parameter(&fmu.md)) {
            let name = fmu.md.variables.iter().find(|v| v.value_reference == vr).map_or("?", |v| v.name.as_str());
            let _ = writeln!(
                md,
                "\nNo fixed Float64 parameter: the third probe is `fmi3Set{}({name}, its start value {start})`, a variable with \
initial = exact, which the standard allows setting in Instantiated and Initialization Mode only (§2.3.2, §2.3.3).",
                t.name()
            );
            let accepted = fmu.instantiate(fmu.interfaces()[0], "probe-check").map(|i| ok(i.set(t, Some(&[vr]), 1, Some(&[start]), 1)));
            if accepted != Ok(true) {
                r.failures.push(format!(
                    "{}: fmi3Set{}({name} = {start}) in Instantiated refused, although {name} has initial = exact (§2.3.2): the probes cannot tell the states apart",
                    fmu.file_name(),
                    t.name()
                ));
            }
        }
        if drive3::poison(&fmu.md).is_none() {
            let _ = writeln!(
                md,
                "\nColumn \"Terminated by an error\": not reachable for this FMU: it has none of the parameters the host knows a \
rejected value of (`sample_time`, `body_mass`, `bump_frequency` = -1; `src/drive3.rs`)."
            );
        }
        for interface in fmu.interfaces() {
            let reachable = interface.reachable(&fmu.md);
            let columns: Vec<Start> = Start::columns(interface)
                .into_iter()
                .filter(|&c| c != Start::TerminatedByError || drive3::poison(&fmu.md).is_some())
                .filter(|&c| reachable.contains(&c.state()))
                .collect();
            let _ = writeln!(md);
            let _ = writeln!(md, "### {interface}");
            let _ = writeln!(md);
            // Check each column's drive once, with every probe.
            let mut usable = Vec::new();
            for &c in &columns {
                match drive(fmu, interface, c, "column") {
                    Ok(i) => {
                        let p = probe(&i, &reachable, true);
                        if p.state == Some(c.state()) {
                            usable.push(c);
                        } else {
                            r.failures.push(format!(
                                "{} {interface}: driven to {c} by {}, the probes say {:?} ({})",
                                fmu.file_name(),
                                drive_sequence(interface, c),
                                p.state,
                                p.seen
                            ));
                        }
                    }
                    Err(e) => r.failures.push(format!("{} {interface}: cannot drive to {c}: {e}", fmu.file_name())),
                }
            }
            let _ =
                writeln!(md, "| function | {} |", usable.iter().map(|c| c.heading()).collect::<Vec<_>>().join(" | "));
            let _ = writeln!(md, "|---|{}", "---|".repeat(usable.len()));
            let mut details = Vec::new();
            for f in Function3::all() {
                let mut row = format!("| `{f}` |");
                for &c in &usable {
                    r.cells += 1;
                    let (text, fail) = match cell(fmu, interface, c, f, &reachable) {
                        Ok(o) => verdict(fmu, interface, c, f, &o),
                        Err(e) => ("**FAIL** drive".into(), Some(format!("cannot drive: {e}"))),
                    };
                    if let Some(fail) = fail {
                        let short = fail.split(": \"").next().unwrap_or(&fail).split(" (get ").next().unwrap_or(&fail);
                        let g = r.grouped.entry((f.c_name(), short.to_owned())).or_default();
                        g.0 += 1;
                        g.1.insert(format!("{} ({})", c.state(), interface.name()));
                        let line = format!(
                            "{} {interface}, {f} in {c} (after {}): {fail}",
                            fmu.file_name(),
                            drive_sequence(interface, c)
                        );
                        details.push(line.clone());
                        r.failures.push(line);
                    }
                    let _ = write!(row, " {} |", escape(&text));
                }
                let _ = writeln!(md, "{row}");
            }
            // fmi3FreeInstance in every column.
            let mut row = "| `fmi3FreeInstance` |".to_owned();
            for &c in &usable {
                r.cells += 1;
                let text = match drive(fmu, interface, c, "free") {
                    Ok(i) => {
                        let errors: Vec<Message> =
                            i.free_logged().into_iter().filter(|m| m.status == Status::Error).collect();
                        if errors.is_empty() {
                            "OK".to_owned()
                        } else {
                            let line = format!(
                                "{} {interface}: fmi3FreeInstance in {c} logged {:?}",
                                fmu.file_name(),
                                errors[0].text
                            );
                            details.push(line.clone());
                            r.failures.push(line);
                            "**FAIL** error logged".to_owned()
                        }
                    }
                    Err(e) => {
                        r.failures.push(format!("{} {interface}: cannot drive to {c}: {e}", fmu.file_name()));
                        "**FAIL** drive".to_owned()
                    }
                };
                let _ = write!(row, " {text} |");
            }
            let _ = writeln!(md, "{row}");
            if !details.is_empty() {
                let _ = writeln!(md);
                let _ = writeln!(md, "Failures ({}):", details.len());
                let _ = writeln!(md);
                for d in details {
                    let _ = writeln!(md, "- {}", escape(&d));
                }
            }
        }
        fmu.free_null_instance();
        let _ = writeln!(md);
        let _ = writeln!(md, "### Bad inputs");
        let _ = writeln!(md);
        let _ = writeln!(
            md,
            "In the operating state after two good steps (Step, Continuous-Time or Clock Activation Mode); each must \
             return fmi3Error with an error message, leave the state as it was and then agree bit for bit, in every \
             Float64, Int32 and Boolean variable after each of 3 further steps, with a twin instance that never saw it. \
             Bad instantiations must return NULL with a message."
        );
        let _ = writeln!(md);
        let _ = writeln!(md, "| interface | input | result |");
        let _ = writeln!(md, "|---|---|---|");
        for interface in fmu.interfaces() {
            for (name, result) in bad_instantiations(fmu, interface).into_iter().chain(bad_inputs(fmu, interface)) {
                r.bad_inputs += 1;
                let text = match result {
                    Ok(message) => format!("fmi3Error, unchanged: \"{}\"", escape(&message)),
                    Err(e) => {
                        r.failures.push(format!("{} {interface}: bad input {e}", fmu.file_name()));
                        format!("**FAIL** {}", escape(&e))
                    }
                };
                let _ = writeln!(md, "| {} | `{}` | {text} |", interface.name(), escape(&name));
            }
        }
    }
    if !r.grouped.is_empty() {
        let _ = writeln!(md);
        let _ = writeln!(md, "## Summary of the failed cells");
        let _ = writeln!(md);
        let _ = writeln!(md, "| function | what happened | cells | states (interfaces) |");
        let _ = writeln!(md, "|---|---|---|---|");
        for ((f, what), (n, wher)) in &r.grouped {
            let places: Vec<&str> = wher.iter().map(String::as_str).collect();
            let _ = writeln!(md, "| `{f}` | {} | {n} | {} |", escape(what), escape(&places.join(", ")));
        }
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "{} cells, {} bad inputs, {} failures.", r.cells, r.bad_inputs, r.failures.len());
    r.markdown = md;
    r
}
