//! `rust-fmi-check --reference DIR FMU...`: each FMI 3.0 FMU loaded and stepped by rust-fmi
//! (`fmi` 0.8, an FMI 3.0 importer that shares no code with this project), in Co-Simulation
//! without and with event mode, and in Model Exchange (integrated by this program's RK4, 200
//! substeps per step, its time events handled; matched to 1e-10 of each column's range, the
//! plant's seen at 7e-12), from the inputs of `DIR/<model>_in.csv` over the experiment of
//! `DIR/<model>_ref.opt`. Every output must match `DIR/<model>_ref.csv` at every
//! communication point to the tolerance the reference-result test uses (1e-12 of the column's
//! range, at least 1e-12), and the run with event mode must equal the run without bit for bit
//! (with event mode: the outputs read after each step, before the importer's Event Mode takes
//! the event at its end, as FMI 2.0's `fmi2DoStep` leaves them).
//!
//! rust-fmi 0.8 rejects two things the FMI 3.0 schema allows and these model descriptions use:
//! a `unit` attribute on a `Float64` variable ("unknown field `unit` in element FmiFloat64": it
//! takes units only through `declaredType`) and the `A` and `K` exponents of `<BaseUnit>` (it
//! reads them as `a` and `k`). So the importer is given each FMU with `<UnitDefinitions>` and
//! the `unit` attributes taken out of its model description (`fmpy validate` and
//! `fmutool -check` accept the original); binaries, variables and structure are as packaged.
//! Prints one line per FMU and run; exits 1 if any check fails, 2 on a usage error.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fmi::EventFlags;
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet, ModelExchange};
use fmi::traits::FmiImport;

/// A CSV of the reference results: the column names and the rows (time first).
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn read_table(path: &Path) -> Result<Table, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().ok_or_else(|| format!("{}: empty", path.display()))?;
    let names = header.split(',').map(|n| n.trim_matches('"').to_owned()).collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',').map(|v| v.trim().parse::<f64>().map_err(|e| format!("{}: {v}: {e}", path.display()))).collect()
        })
        .collect::<Result<_, _>>()?;
    Ok(Table { names, rows })
}

/// `StepSize` and `StopTime` of a `_ref.opt` file.
fn read_options(path: &Path) -> Result<(f64, f64), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let value = |key: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(key).and_then(|r| r.trim_start_matches([',', ' ']).trim().parse::<f64>().ok()))
            .ok_or_else(|| format!("{}: no {key}", path.display()))
    };
    Ok((value("StepSize")?, value("StopTime")?))
}

/// The inputs at `t`, interpolated as the reference results' master (fmpy) does: linear
/// between the rows around `t` in the form `w0 v0 + w1 v1` (`w1 = 1 - w0`), the first and last
/// rows held outside. Even a constant input comes out an ulp off at some times in this form,
/// and the reference results carry that.
fn inputs_at(inputs: &Table, t: f64) -> Vec<f64> {
    let rows = &inputs.rows;
    // numpy's searchsorted (left): the first row whose time is >= t.
    let i = rows.partition_point(|r| r[0] < t);
    if rows.len() < 2 || i == 0 {
        return rows[0][1..].to_vec();
    }
    if i == rows.len() {
        return rows[i - 1][1..].to_vec();
    }
    let (r0, r1) = (&rows[i - 1], &rows[i]);
    let w0 = (r1[0] - t) / (r1[0] - r0[0]);
    let w1 = 1.0 - w0;
    r0[1..].iter().zip(&r1[1..]).map(|(v0, v1)| w0 * v0 + w1 * v1).collect()
}

struct Run {
    steps: usize,
    events: usize,
    mismatches: Vec<String>,
    /// The outputs after each step.
    trace: Vec<Vec<f64>>,
    /// The largest difference from the reference, relative to its column's scale.
    worst: f64,
}

impl Run {
    fn new() -> Self {
        Self { steps: 0, events: 0, mismatches: Vec::new(), trace: Vec::new(), worst: 0.0 }
    }
}

/// What a run of one model is compared with: its reference results, their experiment and
/// inputs, and the value references of the variables they name.
struct Case {
    expected: Table,
    step: f64,
    stop: f64,
    inputs: Option<Table>,
    input_vrs: Vec<u32>,
    output_vrs: Vec<u32>,
    /// Each output column's largest magnitude (or 1): what the tolerances are relative to.
    scale: Vec<f64>,
}

impl Case {
    fn load(import: &Fmi3Import, reference: &Path) -> Result<Self, String> {
        let md = import.model_description();
        let name = &md.model_name;
        let vr = |n: &str| {
            md.model_variables
                .iter_abstract()
                .find(|v| v.name() == n)
                .map(|v| v.value_reference())
                .ok_or_else(|| format!("no variable {n}"))
        };
        let expected = read_table(&reference.join(format!("{name}_ref.csv")))?;
        let (step, stop) = read_options(&reference.join(format!("{name}_ref.opt")))?;
        let inputs_file = reference.join(format!("{name}_in.csv"));
        let inputs = if inputs_file.exists() { Some(read_table(&inputs_file)?) } else { None };
        let input_vrs: Vec<u32> = match &inputs {
            Some(t) => t.names[1..].iter().map(|n| vr(n)).collect::<Result<_, _>>()?,
            None => Vec::new(),
        };
        let output_vrs: Vec<u32> = expected.names[1..].iter().map(|n| vr(n)).collect::<Result<_, _>>()?;
        let scale =
            (1..expected.names.len()).map(|j| expected.rows.iter().fold(1.0_f64, |m, r| m.max(r[j].abs()))).collect();
        Ok(Self { expected, step, stop, inputs, input_vrs, output_vrs, scale })
    }

    /// Sets the inputs of the reference at `t`, if it has any.
    fn set_inputs(&self, instance: &mut impl GetSet, t: f64) -> Result<(), String> {
        match &self.inputs {
            Some(table) => {
                status("fmi3SetFloat64", instance.set_float64(&self.input_vrs, &inputs_at(table, t))).map(|_| ())
            }
            None => Ok(()),
        }
    }

    /// Compares the outputs `out` with row `k` of the reference to `tolerance` of each column's
    /// scale, into `result`.
    fn compare(&self, k: usize, out: &[f64], tolerance: f64, result: &mut Run) {
        let Some(row) = self.expected.rows.get(k) else {
            result.mismatches.push(format!("step {k}: beyond the reference's {} rows", self.expected.rows.len()));
            return;
        };
        for (j, (&got, &want)) in out.iter().zip(&row[1..]).enumerate() {
            result.worst = result.worst.max((got - want).abs() / self.scale[j]);
            // Written so that a NaN fails too.
            let close = (got - want).abs() <= tolerance * self.scale[j];
            if !close && result.mismatches.len() < 5 {
                result.mismatches.push(format!(
                    "t = {}: {} = {got:e}, reference {want:e}",
                    row[0],
                    self.expected.names[j + 1]
                ));
            }
        }
    }

    /// After a run of `steps` steps: whether it covered the reference's rows.
    fn check_length(&self, result: &mut Run) {
        if result.steps + 1 != self.expected.rows.len() {
            result.mismatches.push(format!(
                "{} steps, the reference has {} rows",
                result.steps,
                self.expected.rows.len()
            ));
        }
    }
}

/// The Co-Simulation runs' tolerance (the reference-result test's): 1e-12 of each column's scale.
const CS_TOLERANCE: f64 = 1e-12;

fn status<T, E: std::fmt::Debug>(what: &str, r: Result<T, E>) -> Result<T, String> {
    r.map_err(|e| format!("{what}: {e:?}"))
}

/// One run of `fmu` through rust-fmi, compared with the reference as it goes.
fn run(import: &Fmi3Import, case: &Case, event_mode: bool) -> Result<Run, String> {
    let mut cs =
        status("fmi3InstantiateCoSimulation", import.instantiate_cs("rust-fmi", false, false, event_mode, false, &[]))?;
    let update = |cs: &mut <Fmi3Import as Fmi3Model>::InstanceCS| -> Result<(), String> {
        let mut flags = EventFlags::default();
        loop {
            status("fmi3UpdateDiscreteStates", cs.update_discrete_states(&mut flags))?;
            if !flags.discrete_states_need_update {
                return Ok(());
            }
        }
    };
    status("fmi3EnterInitializationMode", cs.enter_initialization_mode(None, 0.0, None))?;
    case.set_inputs(&mut cs, 0.0)?;
    status("fmi3ExitInitializationMode", cs.exit_initialization_mode())?;
    if event_mode {
        update(&mut cs)?; // the initial event
        status("fmi3EnterStepMode", cs.enter_step_mode())?;
    }
    let mut out = vec![0.0; case.output_vrs.len()];
    let mut result = Run::new();
    if !event_mode {
        // With event mode the outputs at the start are after the initial event (not FMI 2.0's).
        status("fmi3GetFloat64", cs.get_float64(&case.output_vrs, &mut out))?;
        case.compare(0, &out, CS_TOLERANCE, &mut result);
    }
    let (step, n) = (case.step, (case.stop / case.step).round() as usize);
    for k in 0..n {
        // The communication points of the reference's master (fmpy): t_k = k h, each step the
        // difference of two of them (so it varies by an ulp or so around h).
        let (t, next) = (k as f64 * step, (k + 1) as f64 * step);
        case.set_inputs(&mut cs, t)?;
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        status("fmi3DoStep", cs.do_step(t, next - t, true, &mut event, &mut terminate, &mut early, &mut last))?;
        if terminate || early {
            return Err(format!("fmi3DoStep at t = {t}: terminateSimulation {terminate}, earlyReturn {early}"));
        }
        status("fmi3GetFloat64", cs.get_float64(&case.output_vrs, &mut out))?;
        case.compare(k + 1, &out, CS_TOLERANCE, &mut result);
        result.trace.push(out.clone());
        if event {
            result.events += 1;
            status("fmi3EnterEventMode", cs.enter_event_mode())?;
            case.set_inputs(&mut cs, next)?;
            update(&mut cs)?;
            status("fmi3EnterStepMode", cs.enter_step_mode())?;
        }
        result.steps += 1;
    }
    case.check_length(&mut result);
    status("fmi3Terminate", cs.terminate())?;
    Ok(result)
}

/// RK4 substeps per communication step of the Model Exchange run: 5 us at the 1 ms step, fine
/// enough for the plant's fastest mode (the coil, La/Ra = 0.71 ms) that RK4's error (h^4) stays
/// far below [`ME_TOLERANCE`].
const ME_SUBSTEPS: usize = 200;
/// The Model Exchange run's tolerance, relative to each column's largest magnitude: it is
/// integrated by this host's RK4, not by the FMU's exact step, so it matches to the
/// integrator's error, not to rounding.
const ME_TOLERANCE: f64 = 1e-10;

/// One Model Exchange run of `fmu` through rust-fmi: this host integrates the continuous
/// states (RK4, [`ME_SUBSTEPS`] per communication step, inputs held over the step) and handles
/// the time events the FMU announces (`nextEventTime`), stopping on each; the outputs at every
/// communication point after the first are compared with the reference (the first is the
/// initial event's, as with event mode).
fn run_me(import: &Fmi3Import, case: &Case) -> Result<Run, String> {
    let mut me = status("fmi3InstantiateModelExchange", import.instantiate_me("rust-fmi-me", false, false))?;
    // Event Mode: update until settled, then back to Continuous-Time Mode; the next time event.
    let handle_event = |me: &mut <Fmi3Import as Fmi3Model>::InstanceME| -> Result<Option<f64>, String> {
        let mut flags = EventFlags::default();
        loop {
            flags.reset();
            status("fmi3UpdateDiscreteStates", me.update_discrete_states(&mut flags))?;
            if !flags.discrete_states_need_update {
                break;
            }
        }
        status("fmi3EnterContinuousTimeMode", me.enter_continuous_time_mode())?;
        Ok(flags.next_event_time)
    };
    status("fmi3EnterInitializationMode", me.enter_initialization_mode(None, 0.0, None))?;
    case.set_inputs(&mut me, 0.0)?;
    status("fmi3ExitInitializationMode", me.exit_initialization_mode())?;
    let mut next_event = handle_event(&mut me)?;
    let n_states = status("fmi3GetNumberOfContinuousStates", me.get_number_of_continuous_states())?;
    let mut x = vec![0.0; n_states];
    status("fmi3GetContinuousStates", me.get_continuous_states(&mut x))?;
    // The point (t, x) set into the FMU, and the derivatives there.
    let set_point = |me: &mut <Fmi3Import as Fmi3Model>::InstanceME, t: f64, x: &[f64]| {
        status("fmi3SetTime", me.set_time(t))?;
        if !x.is_empty() {
            status("fmi3SetContinuousStates", me.set_continuous_states(x))?;
        }
        Ok::<_, String>(())
    };
    let derivative = |me: &mut <Fmi3Import as Fmi3Model>::InstanceME, t: f64, x: &[f64]| {
        set_point(me, t, x)?;
        let mut dx = vec![0.0; x.len()];
        if !x.is_empty() {
            status("fmi3GetContinuousStateDerivatives", me.get_continuous_state_derivatives(&mut dx))?;
        }
        Ok::<_, String>(dx)
    };
    let mut result = Run::new();
    let mut out = vec![0.0; case.output_vrs.len()];
    let (step, n) = (case.step, (case.stop / case.step).round() as usize);
    let mut t = 0.0;
    for k in 0..n {
        let end = (k + 1) as f64 * step;
        // Within the step, up to each announced event in it and on to its end.
        while t < end {
            let until = next_event.filter(|&e| e > t && e < end).unwrap_or(end);
            let h = (until - t) / ME_SUBSTEPS as f64;
            for j in 0..ME_SUBSTEPS {
                let s = t + j as f64 * h;
                let k1 = derivative(&mut me, s, &x)?;
                let at = |k: &[f64], c: f64| x.iter().zip(k).map(|(x, k)| x + c * h * k).collect::<Vec<_>>();
                let k2 = derivative(&mut me, s + h / 2.0, &at(&k1, 0.5))?;
                let k3 = derivative(&mut me, s + h / 2.0, &at(&k2, 0.5))?;
                let k4 = derivative(&mut me, s + h, &at(&k3, 1.0))?;
                for (i, xi) in x.iter_mut().enumerate() {
                    *xi += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            t = until;
            set_point(&mut me, t, &x)?;
            let (mut enter, mut terminate) = (false, false);
            status("fmi3CompletedIntegratorStep", me.completed_integrator_step(true, &mut enter, &mut terminate))?;
            if t < end {
                // An event inside the step (the bump's start and end).
                status("fmi3EnterEventMode", me.enter_event_mode())?;
                next_event = handle_event(&mut me)?;
                result.events += 1;
            }
        }
        status("fmi3GetFloat64", me.get_float64(&case.output_vrs, &mut out))?;
        case.compare(k + 1, &out, ME_TOLERANCE, &mut result);
        // The event at the communication point (a controller's sample), with its inputs.
        case.set_inputs(&mut me, end)?;
        if next_event.is_some_and(|e| e <= end * (1.0 + 1e-12)) {
            status("fmi3EnterEventMode", me.enter_event_mode())?;
            next_event = handle_event(&mut me)?;
            result.events += 1;
            if n_states > 0 {
                status("fmi3GetContinuousStates", me.get_continuous_states(&mut x))?;
            }
        }
        result.steps += 1;
    }
    case.check_length(&mut result);
    status("fmi3Terminate", me.terminate())?;
    Ok(result)
}

/// The FMU's archive with the unit information rust-fmi 0.8 cannot parse taken out of its
/// model description (see the module's documentation).
fn without_units(fmu: &Path) -> Result<Vec<u8>, String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", fmu.display());
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).map_err(|e| fail(&e))?).map_err(|e| fail(&e))?;
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).map_err(|e| fail(&e))?;
        let name = entry.name().map_err(|e| fail(&e))?.into_owned();
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut entry, &mut bytes).map_err(|e| fail(&e))?;
        if name == "modelDescription.xml" {
            let xml = String::from_utf8(bytes).map_err(|e| fail(&e))?;
            bytes = strip_units(&xml).into_bytes();
        }
        out.start_file(name, zip::write::SimpleFileOptions::default()).map_err(|e| fail(&e))?;
        std::io::Write::write_all(&mut out, &bytes).map_err(|e| fail(&e))?;
    }
    Ok(out.finish().map_err(|e| fail(&e))?.into_inner())
}

/// `xml` without its `<UnitDefinitions>` element and without any ` unit="..."` attribute.
fn strip_units(xml: &str) -> String {
    let mut text = xml.to_owned();
    if let (Some(start), Some(end)) = (text.find("<UnitDefinitions>"), text.find("</UnitDefinitions>")) {
        text.replace_range(start..end + "</UnitDefinitions>".len(), "");
    }
    while let Some(at) = text.find(" unit=\"") {
        let close = text[at + 7..].find('"').map_or(text.len(), |c| at + 7 + c + 1);
        text.replace_range(at..close, "");
    }
    text
}

/// A run that matched the reference, else its mismatches (joined) or its error.
fn matched(run: Result<Run, String>) -> Result<Run, String> {
    let run = run?;
    if run.mismatches.is_empty() { Ok(run) } else { Err(run.mismatches.join("; ")) }
}

fn check(fmu: &Path, reference: &Path) -> Result<bool, String> {
    let import: Fmi3Import =
        fmi::import::new(std::io::Cursor::new(without_units(fmu)?)).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let md = import.model_description();
    if md.fmi_version != "3.0" {
        return Err(format!("{}: fmiVersion {}", fmu.display(), md.fmi_version));
    }
    let name = md.model_name.clone();
    let case = Case::load(&import, reference)?;
    let mut ok = true;
    let mut traces = Vec::new();
    for event_mode in [false, true] {
        let label = if event_mode { "Co-Simulation with event mode" } else { "Co-Simulation" };
        match matched(run(&import, &case, event_mode)) {
            Ok(r) => {
                println!("rust-fmi: {name}: {label}: {} steps match the reference ({} events)", r.steps, r.events);
                traces.push(r.trace);
            }
            Err(e) => {
                ok = false;
                println!("rust-fmi: {name}: {label}: FAILED: {e}");
            }
        }
    }
    if md.model_exchange.is_some() {
        match matched(run_me(&import, &case)) {
            Ok(r) => println!(
                "rust-fmi: {name}: Model Exchange (this host's RK4): {} steps match the reference to {ME_TOLERANCE:e} \
                 (largest difference {:.1e} of the column's range; {} events)",
                r.steps, r.worst, r.events
            ),
            Err(e) => {
                ok = false;
                println!("rust-fmi: {name}: Model Exchange: FAILED: {e}");
            }
        }
    }
    if let [plain, events] = traces.as_slice() {
        let bits = |t: &[Vec<f64>]| t.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        if bits(plain) == bits(events) {
            println!("rust-fmi: {name}: with and without event mode: equal bit for bit");
        } else {
            ok = false;
            println!("rust-fmi: {name}: FAILED: the run with event mode differs from the run without");
        }
    }
    Ok(ok)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (reference, fmus): (PathBuf, Vec<PathBuf>) = match args.as_slice() {
        [flag, dir, fmus @ ..] if flag == "--reference" && !fmus.is_empty() => {
            (PathBuf::from(dir), fmus.iter().map(PathBuf::from).collect())
        }
        _ => {
            eprintln!("usage: rust-fmi-check --reference DIR FMU...");
            return ExitCode::from(2);
        }
    };
    let mut ok = true;
    for fmu in &fmus {
        match check(fmu, &reference) {
            Ok(passed) => ok &= passed,
            Err(e) => {
                println!("rust-fmi: FAILED: {e}");
                ok = false;
            }
        }
    }
    if ok { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

#[cfg(test)]
mod tests {
    #[test]
    fn strip_units_removes_the_definitions_and_every_unit_attribute() {
        let xml = "<a><UnitDefinitions><Unit name=\"m\"><BaseUnit m=\"1\"/></Unit></UnitDefinitions>\
                   <Float64 name=\"x\" unit=\"m\" start=\"0\"/><Float64 name=\"y\" unit=\"m/s\"/></a>";
        assert_eq!(super::strip_units(xml), "<a><Float64 name=\"x\" start=\"0\"/><Float64 name=\"y\"/></a>");
    }
}
