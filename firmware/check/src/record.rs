//! The sequences the firmware replays: what each controller read and commanded at every sample
//! of its closed loop on the paper's scenarios, from the FMUs where there is one.

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Command, Stdio};

use vcm_adrc::ladrc::{Ladrc, LadrcParams};
use vcm_adrc::plant::PlantParams;
use vcm_adrc::simulate::{Scenario, simulate};
use vcm_firmware::{Kind, Road};

use crate::DynError;

/// The controller's sample time \[s\]: the paper's, and the FMUs' default.
pub const SAMPLE_TIME: f64 = 0.001;

/// One closed loop, as the controller saw it.
#[derive(Debug)]
pub struct Recording {
    pub kind: Kind,
    /// The library's scenario name (`step`, `bump`, `cam`, `random`).
    pub scenario: &'static str,
    pub voltage_limit: Option<f64>,
    /// Where it comes from: the FMUs' co-simulation, or the library's native loop.
    pub source: &'static str,
    pub setpoint: Vec<f64>,
    pub measured: Vec<f64>,
    /// What the controller commanded at each sample \[V\].
    pub commands: Vec<f64>,
}

/// The paper's scenarios, those the firmware's closed loop runs, with RoadProfile's `profile`
/// for each.
fn scenarios() -> Result<Vec<(Scenario, i32)>, DynError> {
    Road::ALL.into_iter().map(|road| Ok((road.scenario()?, road.road_profile()))).collect()
}

/// ADRC and PID from the FMUs through `master` (traces in `dir`), the linear ADRC natively.
pub fn all(master: &Path, fmu_dir: &Path, dir: &Path) -> Result<Vec<Recording>, DynError> {
    std::fs::create_dir_all(dir)?;
    let scenarios = scenarios()?;
    let mut cases = String::new();
    let mut traces = Vec::new();
    for kind in [Kind::Adrc, Kind::Pid] {
        for (scenario, profile) in &scenarios {
            let trace = dir.join(format!("{}_{}.csv", kind.name(), scenario.name));
            let mut line = format!(
                "case={} controller={} setpoint={} stop_time={} road.profile={profile} trace={}",
                traces.len(),
                kind.name(),
                scenario.setpoint,
                scenario.duration,
                trace.display()
            );
            if let Some(limit) = scenario.voltage_limit {
                write!(line, " controller.limit_voltage=true controller.voltage_limit={limit}")?;
            }
            cases.push_str(&line);
            cases.push('\n');
            traces.push((kind, scenario, trace));
        }
    }
    let fmu = |name: &str| format!("{}", fmu_dir.join(format!("{name}.fmu")).display());
    let mut child = Command::new(master)
        .arg(format!("road={}", fmu("RoadProfile")))
        .arg(format!("adrc={}", fmu("AdrcController")))
        .arg(format!("pid={}", fmu("PidController")))
        .arg(format!("plant={}", fmu("VcmQuarterCar")))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("{}: {e}", master.display()))?;
    child.stdin.take().ok_or("no stdin")?.write_all(cases.as_bytes())?;
    let answers: Vec<String> =
        BufReader::new(child.stdout.take().ok_or("no stdout")?).lines().collect::<Result<_, _>>()?;
    if !child.wait()?.success() || answers.len() != traces.len() {
        return Err(format!("{} failed: {answers:?}", master.display()).into());
    }
    if let Some(bad) = answers.iter().find(|a| !a.contains("\"status\":\"ok\"")) {
        return Err(format!("the FMU closed loop failed: {bad}").into());
    }
    let mut recordings = Vec::new();
    for (kind, scenario, trace) in traces {
        let (setpoint, measured, commands) = read_trace(&trace)?;
        recordings.push(Recording {
            kind,
            scenario: scenario.name,
            voltage_limit: scenario.voltage_limit,
            source: "FMU",
            setpoint,
            measured,
            commands,
        });
    }
    for (scenario, _) in &scenarios {
        let params = LadrcParams { voltage_limit: scenario.voltage_limit, ..LadrcParams::default() };
        let trace = simulate(&PlantParams::default(), &mut Ladrc::new(params)?, scenario, SAMPLE_TIME)?;
        recordings.push(Recording {
            kind: Kind::Ladrc,
            scenario: scenario.name,
            voltage_limit: scenario.voltage_limit,
            source: "native",
            setpoint: trace.iter().map(|s| s.setpoint).collect(),
            measured: trace.iter().map(|s| s.plant.body_displacement).collect(),
            commands: trace.iter().map(|s| s.voltage).collect(),
        });
    }
    Ok(recordings)
}

/// (setpoint, measured, command) columns of a `cosim_master` trace.
type Columns = (Vec<f64>, Vec<f64>, Vec<f64>);

fn read_trace(path: &Path) -> Result<Columns, DynError> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut columns = (Vec::new(), Vec::new(), Vec::new());
    for line in text.lines().skip(1) {
        let values: Vec<f64> = line.split(',').map(str::parse).collect::<Result<_, _>>()?;
        let [_, setpoint, measured, command, _] = values[..] else {
            return Err(format!("{}: a line of {} values: {line}", path.display(), values.len()).into());
        };
        columns.0.push(setpoint);
        columns.1.push(measured);
        columns.2.push(command);
    }
    Ok(columns)
}
