//! The sweep's co-simulation master (`tools/sweep.py --engine fmu`): the road, a controller and
//! a plant FMU (ours, or a user's with the same variable names) through their FMI 2.0 C ABI,
//! without Python between the communication steps.
//!
//! `cosim_master road=ROAD.fmu plant=PLANT.fmu adrc=ADRC.fmu pid=PID.fmu` loads each FMU once
//! and instantiates each role once; every case then reuses the instances (`fmi2Reset`, or a
//! new instance after an error). Cases come on stdin, one per line, as `sweep_cases` reads them
//! (`case=17 controller=PID setpoint=0 stop_time=1 plant.body_mass=6.1 road.seed=5 ...`; here a
//! `role.name` is any variable of that FMU, set by its declared type in Initialization Mode), with
//! an optional `master=jacobi` (default `gauss-seidel`). For each case one JSON line is printed
//! and flushed at once (`vcm_adrc::metrics::serve_cases`), so a caller can time each case.
//!
//! The loop is the fmpy master's of `tools/sweep.py`, call for call, so the two give the same
//! trajectories bit for bit: at every t_k = k*h (h = `controller.sample_time`, 1 ms unless set),
//! the road's height goes to the plant, the plant's outputs are read, the controller reads the
//! plant's `measured_displacement` (or `body_displacement` where the plant has none) and the
//! setpoint and steps, and then (k < n) the plant gets the command (Gauss-Seidel: this one;
//! Jacobi: the one before the controller's step) and the plant and the road step. The metrics
//! are `vcm_adrc::metrics::Metrics` of the recorded samples.
//!
//! A case's optional `trace=PATH` also writes its samples to PATH as CSV, each value in shortest
//! round-trip form: `time,setpoint,measured_displacement,voltage,body_displacement`, what the
//! controller read and commanded at each t_k (the firmware's replays, `cargo xtask firmware`).

use std::io::{self, Write};
use std::path::Path;
use std::process::ExitCode;

use fmi_host::md::VarType;
use fmi_host::{Fmu, Instance, Status};
use vcm_adrc::metrics::{Metrics, serve_cases};
use vcm_adrc::plant::PlantOutputs;
use vcm_adrc::simulate::Sample;

/// The plant's outputs the master reads (a user's plant needs these, as with the fmpy master).
const PLANT_OUTPUTS: [&str; 5] =
    ["body_displacement", "body_acceleration", "suspension_deflection", "tire_deflection", "coil_current"];

/// One FMU in its role, instantiated once and reused.
struct Role {
    name: &'static str,
    fmu: &'static Fmu,
    instance: Option<Instance<'static>>,
    /// Instantiated and not yet initialised: no reset needed.
    fresh: bool,
}

impl Role {
    fn load(name: &'static str, path: &Path) -> Result<Self, String> {
        // Loaded for the life of the process (the binary is never unloaded anyway).
        let fmu: &'static Fmu = Box::leak(Box::new(Fmu::load(path)?));
        let mut role = Self { name, fmu, instance: None, fresh: false };
        role.instantiate()?;
        Ok(role)
    }

    fn instantiate(&mut self) -> Result<(), String> {
        self.instance = None;
        self.instance = Some(self.fmu.instantiate(self.name)?);
        self.fresh = true;
        Ok(())
    }

    fn instance(&self) -> &Instance<'static> {
        self.instance.as_ref().expect("instantiated at load and after every failed reset")
    }

    fn vr(&self, name: &str) -> Result<u32, String> {
        self.fmu
            .md
            .by_name(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("{}: no variable {name}", self.fmu.md.model_name))
    }

    fn has(&self, name: &str) -> bool {
        self.fmu.md.by_name(name).is_some()
    }

    /// What the FMU logged at Discard or worse since the case started.
    fn logged_errors(&self) -> impl Iterator<Item = String> {
        let messages = self.instance().recorder().all().into_iter();
        messages.filter(|m| matches!(m.status, Status::Discard | Status::Error | Status::Fatal)).map(|m| m.text)
    }

    /// The failure of `what`, as the fmpy master reports it: `<model>: <what>: <messages>`.
    fn error(&self, what: &str) -> String {
        let texts: Vec<String> = self.logged_errors().collect();
        let detail = if texts.is_empty() { "no message".to_string() } else { texts.join("; ") };
        format!("{}: {what}: {detail}", self.fmu.md.model_name)
    }

    fn check(&self, status: Status, what: impl FnOnce() -> String) -> Result<(), String> {
        match status {
            Status::Ok | Status::Warning => Ok(()),
            _ => Err(self.error(&what())),
        }
    }

    /// Reset (or a new instance if that fails), then the experiment from 0 and `values` set in
    /// Initialization Mode, in their order.
    fn start(&mut self, values: &[(&str, &str)]) -> Result<(), String> {
        if !self.fresh && !matches!(self.instance().reset(), Status::Ok | Status::Warning) {
            self.instantiate()?;
        }
        self.fresh = false;
        self.instance().recorder().clear();
        let i = self.instance();
        self.check(i.setup_experiment(None, 0.0, None), || "fmi2SetupExperiment failed".into())?;
        self.check(i.enter_initialization_mode(), || "fmi2EnterInitializationMode failed".into())?;
        for &(name, text) in values {
            let v = self.fmu.md.by_name(name).ok_or_else(|| format!("KeyError: '{name}'"))?;
            let vr = [v.value_reference];
            let status = match v.var_type {
                VarType::Boolean => {
                    let on = match text {
                        "true" | "1" => 1,
                        "false" | "0" => 0,
                        _ => return Err(format!("{name} = {text:?} is not a Boolean")),
                    };
                    i.set_boolean(Some(&vr), 1, Some(&[on]))
                }
                VarType::Integer | VarType::Enumeration => {
                    let x = number(name, text)?;
                    i.set_integer(Some(&vr), 1, Some(&[x.trunc() as i32]))
                }
                VarType::Real => i.set_real(Some(&vr), 1, Some(&[number(name, text)?])),
                VarType::String => return Err(format!("{name} is a String")),
            };
            self.check(status, || format!("setting {name} = {text} failed"))?;
        }
        self.check(i.exit_initialization_mode(), || "fmi2ExitInitializationMode failed".into())
    }
}

fn number(name: &str, text: &str) -> Result<f64, String> {
    match text {
        "true" => Ok(1.0),
        "false" => Ok(0.0),
        _ => text.parse::<f64>().map_err(|_| format!("{name} = {text:?} is not a number")),
    }
}

/// One case line, parsed.
struct Case<'a> {
    id: Option<i64>,
    controller: &'a str,
    setpoint: f64,
    stop_time: f64,
    jacobi: bool,
    trace: Option<&'a str>,
    road: Vec<(&'a str, &'a str)>,
    control: Vec<(&'a str, &'a str)>,
    plant: Vec<(&'a str, &'a str)>,
}

impl<'a> Case<'a> {
    fn parse(line: &'a str) -> (Option<i64>, Result<Self, String>) {
        let mut case = Case {
            id: None,
            controller: "",
            setpoint: f64::NAN,
            stop_time: f64::NAN,
            jacobi: false,
            trace: None,
            road: Vec::new(),
            control: Vec::new(),
            plant: Vec::new(),
        };
        for token in line.split_whitespace() {
            let Some((name, value)) = token.split_once('=') else {
                return (case.id, Err(format!("token {token:?} is not name=value")));
            };
            let set = match name {
                "case" => value.parse().map(|id| case.id = Some(id)).map_err(|_| format!("case = {value:?}")),
                "setpoint" => number(name, value).map(|v| case.setpoint = v),
                "stop_time" => number(name, value).map(|v| case.stop_time = v),
                "master" => match value {
                    "gauss-seidel" | "jacobi" => {
                        case.jacobi = value == "jacobi";
                        Ok(())
                    }
                    _ => Err(format!("master = {value:?}: expected gauss-seidel or jacobi")),
                },
                "controller" => {
                    case.controller = value;
                    Ok(())
                }
                "trace" => {
                    case.trace = Some(value);
                    Ok(())
                }
                _ => {
                    let list = match name.split_once('.') {
                        Some(("road", _)) => Some(&mut case.road),
                        Some(("controller", _)) => Some(&mut case.control),
                        Some(("plant", _)) => Some(&mut case.plant),
                        _ => None,
                    };
                    match (list, name.split_once('.')) {
                        (Some(list), Some((_, var))) => {
                            list.push((var, value));
                            Ok(())
                        }
                        _ => Err(format!("unknown variable {name}")),
                    }
                }
            };
            if let Err(e) = set {
                return (case.id, Err(e));
            }
        }
        if case.id.is_none() {
            return (None, Err("no case=N on the line".into()));
        }
        if !matches!(case.controller, "ADRC" | "PID") {
            return (case.id, Err(format!("controller = {:?}: expected ADRC or PID", case.controller)));
        }
        if !(case.setpoint.is_finite() && case.stop_time.is_finite()) {
            return (case.id, Err("setpoint and stop_time are required".into()));
        }
        (case.id, Ok(case))
    }
}

struct Master {
    road: Role,
    adrc: Role,
    pid: Role,
    plant: Role,
    /// The samples of the current case (kept between cases: no allocation per case).
    samples: Vec<Sample>,
    /// What the controller read at each of them.
    measured: Vec<f64>,
}

impl Master {
    fn run(&mut self, case: &Case<'_>) -> Result<Metrics, String> {
        let h = match case.control.iter().rev().find(|(n, _)| *n == "sample_time") {
            Some((n, v)) => number(n, v)?,
            None => 0.001,
        };
        let Self { road, adrc, pid, plant, samples, measured: readings } = self;
        let ctrl = if case.controller == "ADRC" { adrc } else { pid };
        road.start(&case.road)?;
        ctrl.start(&case.control)?;
        plant.start(&case.plant)?;
        // As Python's round(): ties to even.
        let n = (case.stop_time / h).round_ties_even();
        if !(0.0..=1e8).contains(&n) {
            return Err(format!("stop_time {} s at sample time {h} s", case.stop_time));
        }
        let n = n as usize;
        let road_height = [road.vr("road_height")?];
        let (plant_road, plant_voltage) = ([plant.vr("road_height")?], [plant.vr("voltage")?]);
        let mut outputs_vr = [0u32; 5];
        for (vr, name) in outputs_vr.iter_mut().zip(PLANT_OUTPUTS) {
            *vr = plant.vr(name)?;
        }
        let sensed = if plant.has("measured_displacement") { Some([plant.vr("measured_displacement")?]) } else { None };
        let ctrl_inputs = [ctrl.vr("reference")?, ctrl.vr("measured_displacement")?];
        let ctrl_voltage = [ctrl.vr("voltage")?];
        let (r, c, p) = (road.instance(), ctrl.instance(), plant.instance());
        let (mut xr, mut out, mut u, mut measured) = ([0.0], [0.0; 5], [0.0], [0.0]);
        let failed = |status: Status| !matches!(status, Status::Ok | Status::Warning);
        samples.clear();
        readings.clear();
        for k in 0..=n {
            let t = k as f64 * h;
            let mut bad = failed(r.get_real(Some(&road_height), 1, Some(&mut xr)));
            bad |= failed(p.set_real(Some(&plant_road), 1, Some(&xr)));
            bad |= failed(p.get_real(Some(&outputs_vr), 5, Some(&mut out)));
            match &sensed {
                Some(vr) => bad |= failed(p.get_real(Some(vr), 1, Some(&mut measured))),
                None => measured[0] = out[0],
            }
            let previous = if case.jacobi {
                bad |= failed(c.get_real(Some(&ctrl_voltage), 1, Some(&mut u)));
                u[0]
            } else {
                0.0
            };
            bad |= failed(c.set_real(Some(&ctrl_inputs), 2, Some(&[case.setpoint, measured[0]])));
            ctrl.check(c.do_step(t, h, true), || format!("fmi2DoStep at t = {t} s failed"))?;
            bad |= failed(c.get_real(Some(&ctrl_voltage), 1, Some(&mut u)));
            readings.push(measured[0]);
            samples.push(Sample {
                time: t,
                setpoint: case.setpoint,
                road_height: xr[0],
                voltage: u[0],
                plant: PlantOutputs {
                    body_displacement: out[0],
                    body_acceleration: out[1],
                    suspension_deflection: out[2],
                    tire_deflection: out[3],
                    coil_current: out[4],
                    ..PlantOutputs::default()
                },
            });
            if k < n {
                let applied = if case.jacobi { previous } else { u[0] };
                bad |= failed(p.set_real(Some(&plant_voltage), 1, Some(&[applied])));
                plant.check(p.do_step(t, h, true), || format!("fmi2DoStep at t = {t} s failed"))?;
                road.check(r.do_step(t, h, true), || format!("fmi2DoStep at t = {t} s failed"))?;
            }
            if bad {
                let messages: Vec<String> =
                    [&*road, &*ctrl, &*plant].iter().flat_map(|role| role.logged_errors()).collect();
                return Err(format!("a get/set call failed at t = {t} s: {}", messages.join("; ")));
            }
        }
        if let Some(path) = case.trace {
            write_trace(path, samples, readings).map_err(|e| format!("trace={path}: {e}"))?;
        }
        Ok(Metrics::of(samples))
    }
}

fn write_trace(path: &str, samples: &[Sample], measured: &[f64]) -> io::Result<()> {
    let mut out = io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "time,setpoint,measured_displacement,voltage,body_displacement")?;
    for (s, y) in samples.iter().zip(measured) {
        writeln!(out, "{},{},{},{},{}", s.time, s.setpoint, y, s.voltage, s.plant.body_displacement)?;
    }
    out.flush()
}

fn load(args: &[String]) -> Result<Master, String> {
    let mut paths = [None, None, None, None];
    for arg in args {
        let (role, path) = arg.split_once('=').ok_or_else(|| format!("argument {arg:?} is not role=path"))?;
        let slot = ["road", "adrc", "pid", "plant"]
            .iter()
            .position(|&r| r == role)
            .ok_or_else(|| format!("unknown role {role:?}: expected road, adrc, pid or plant"))?;
        paths[slot] = Some(Path::new(path));
    }
    let path = |i: usize, role: &str| paths[i].ok_or_else(|| format!("no {role}=PATH argument"));
    Ok(Master {
        road: Role::load("road", path(0, "road")?)?,
        adrc: Role::load("adrc", path(1, "adrc")?)?,
        pid: Role::load("pid", path(2, "pid")?)?,
        plant: Role::load("plant", path(3, "plant")?)?,
        samples: Vec::new(),
        measured: Vec::new(),
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut master = match load(&args) {
        Ok(master) => master,
        Err(e) => {
            eprintln!("cosim_master: {e}");
            eprintln!("usage: cosim_master road=ROAD.fmu adrc=ADRC.fmu pid=PID.fmu plant=PLANT.fmu < cases");
            return ExitCode::from(2);
        }
    };
    let served = serve_cases(std::io::stdin().lock(), std::io::stdout().lock(), |line| {
        let (id, case) = Case::parse(line);
        (id, case.and_then(|c| master.run(&c)))
    });
    served.map_or_else(
        |e| {
            eprintln!("cosim_master: {e}");
            ExitCode::from(e.status())
        },
        |()| ExitCode::SUCCESS,
    )
}
