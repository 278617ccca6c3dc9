//! The sweep's native engine (`tools/sweep.py --engine native`): runs a batch of closed-loop
//! cases read from stdin and prints one JSON line of metrics per case on stdout.
//!
//! Input: one case per line, whitespace-separated `name=value` tokens, named as the FMUs name
//! their variables:
//!
//! ```text
//! case=17 controller=PID setpoint=0 stop_time=1 plant.body_mass=6.1 road.profile=1 controller.limit_voltage=true controller.voltage_limit=24
//! ```
//!
//! `case` (any integer, echoed back), `controller` (`ADRC` or `PID`), `setpoint` \[m\] and
//! `stop_time` \[s\] are required; `plant.*` are `VcmQuarterCar`'s parameters, `controller.*`
//! those of `AdrcController` or `PidController`, `road.*` those of `RoadProfile`, each with the
//! FMU's default when absent (the road's default profile is the bump, as the FMU's). The
//! communication step is `controller.sample_time` (default 1 ms). The loop is
//! `vcm_adrc::simulate::simulate_measured` (the controller reads the plant's sensor, ideal
//! unless `plant.sensor_*`/`plant.daq_*` say otherwise), which the Gauss-Seidel fmpy master
//! reproduces.
//!
//! Output, per input line, in order: `{"case":17,"status":"ok","metrics":{...}}` with
//! `vcm_adrc::metrics::Metrics` (null for a figure that does not exist), or
//! `{"case":17,"status":"failed","error":"..."}` for a rejected parameter, an unknown name or a
//! diverging loop (a command that is not finite, with the controller FMUs' message). Every
//! number is printed in shortest round-trip form. Exit status 2 for an unreadable stdin only.

use std::process::ExitCode;

use vcm_adrc::adrc::{Adrc, AdrcParams};
use vcm_adrc::control::{Controller, Pid, PidParams, voltage_limit};
use vcm_adrc::metrics::{Metrics, serve_cases};
use vcm_adrc::plant::{BackEmfSign, PlantParams};
use vcm_adrc::road::{RoadParams, RoadProfile};
use vcm_adrc::sensor::SensorParams;
use vcm_adrc::simulate::{Scenario, simulate_measured};

/// The controller FMUs' default saturation voltage (Table 1's 63.4 V), used when
/// `limit_voltage` is set without `voltage_limit`.
const DEFAULT_VOLTAGE_LIMIT: f64 = 63.4;

/// Everything one case sets, with the FMUs' defaults.
struct Case {
    id: i64,
    controller: String,
    setpoint: f64,
    stop_time: f64,
    plant: PlantParams,
    /// `VcmQuarterCar`'s sensor: what the controller reads (`measured_displacement`).
    sensor: SensorParams,
    adrc: AdrcParams,
    /// `AdrcController`'s `eso_bandwidth_scale`.
    eso_bandwidth_scale: f64,
    pid: (f64, f64, f64, bool),
    sample_time: f64,
    limit_voltage: bool,
    voltage_limit: f64,
    road: RoadParams,
}

fn number(name: &str, text: &str) -> Result<f64, String> {
    match text {
        "true" => Ok(1.0),
        "false" => Ok(0.0),
        _ => text.parse::<f64>().map_err(|_| format!("{name} = {text:?} is not a number")),
    }
}

fn integer(name: &str, text: &str) -> Result<i64, String> {
    let value = number(name, text)?;
    if value.fract() != 0.0 || value.abs() > 2f64.powi(31) {
        return Err(format!("{name} = {text} is not an integer"));
    }
    Ok(value as i64)
}

fn boolean(name: &str, text: &str) -> Result<bool, String> {
    match text {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        _ => Err(format!("{name} = {text:?} is not a Boolean")),
    }
}

impl Case {
    fn parse(line: &str) -> (Option<i64>, Result<Self, String>) {
        let mut case = Case {
            id: 0,
            controller: String::new(),
            setpoint: f64::NAN,
            stop_time: f64::NAN,
            plant: PlantParams::default(),
            sensor: SensorParams::IDEAL,
            adrc: AdrcParams { beta01: 0.0, beta02: 0.0, beta03: 0.0, ..AdrcParams::default() },
            eso_bandwidth_scale: 1.0,
            pid: (PidParams::PAPER_KP, PidParams::PAPER_INTEGRAL_GAIN, PidParams::PAPER_DERIVATIVE_GAIN, false),
            sample_time: 0.001,
            limit_voltage: false,
            voltage_limit: DEFAULT_VOLTAGE_LIMIT,
            road: RoadParams::default(),
        };
        let mut id = None;
        let mut pid_names = Vec::new();
        let mut adrc_names = Vec::new();
        for token in line.split_whitespace() {
            let Some((name, value)) = token.split_once('=') else {
                return (id, Err(format!("token {token:?} is not name=value")));
            };
            if let Err(e) = case.set(name, value, &mut pid_names, &mut adrc_names) {
                return (id, Err(e));
            }
            if name == "case" {
                id = Some(case.id);
            }
        }
        if id.is_none() {
            return (None, Err("no case=N on the line".into()));
        }
        let wrong = match case.controller.as_str() {
            "ADRC" => pid_names.first(),
            "PID" => adrc_names.first(),
            other => return (id, Err(format!("controller = {other:?}: expected ADRC or PID"))),
        };
        if let Some(name) = wrong {
            return (id, Err(format!("{} has no parameter {name}", case.controller)));
        }
        if !(case.setpoint.is_finite() && case.stop_time.is_finite()) {
            return (id, Err("setpoint and stop_time are required".into()));
        }
        (id, Ok(case))
    }

    fn set(
        &mut self,
        name: &str,
        value: &str,
        pid_names: &mut Vec<String>,
        adrc_names: &mut Vec<String>,
    ) -> Result<(), String> {
        let real = || number(name, value);
        let p = &mut self.plant;
        let a = &mut self.adrc;
        let r = &mut self.road;
        match name {
            "case" => self.id = integer(name, value)?,
            "controller" => self.controller = value.to_string(),
            "setpoint" => self.setpoint = real()?,
            "stop_time" => self.stop_time = real()?,
            "plant.body_mass" => p.body_mass = real()?,
            "plant.wheel_mass" => p.wheel_mass = real()?,
            "plant.spring_stiffness" => p.spring_stiffness = real()?,
            "plant.damping" => p.damping = real()?,
            "plant.tire_stiffness" => p.tire_stiffness = real()?,
            "plant.coil_inductance" => p.coil_inductance = real()?,
            "plant.coil_resistance" => p.coil_resistance = real()?,
            "plant.force_constant" => p.force_constant = real()?,
            "plant.back_emf_constant" => p.back_emf_constant = real()?,
            "plant.paper_back_emf_sign" => {
                p.back_emf_sign = if boolean(name, value)? { BackEmfSign::Paper } else { BackEmfSign::EnergyConsistent }
            }
            "plant.sensor_resolution" => self.sensor.resolution = real()?,
            "plant.sensor_range" => self.sensor.range = real()?,
            "plant.sensor_noise" => self.sensor.noise_std = real()?,
            "plant.sensor_noise_interval" => self.sensor.noise_interval = real()?,
            // As the FMU's Int32 parameters: the seed's bits, a negative count refused.
            "plant.sensor_seed" => self.sensor.noise_seed = u64::from(integer(name, value)? as i32 as u32),
            "plant.daq_bits" => {
                self.sensor.daq_bits = u32::try_from(integer(name, value)?).unwrap_or(u32::MAX);
            }
            "plant.daq_span" => self.sensor.daq_span = real()?,
            "plant.sensor_gain" => self.sensor.gain = real()?,
            "controller.sample_time" => self.sample_time = real()?,
            "controller.limit_voltage" => self.limit_voltage = boolean(name, value)?,
            "controller.voltage_limit" => self.voltage_limit = real()?,
            "controller.kp" | "controller.integral_gain" | "controller.derivative_gain" | "controller.anti_windup" => {
                pid_names.push(name.to_string());
                match name {
                    "controller.kp" => self.pid.0 = real()?,
                    "controller.integral_gain" => self.pid.1 = real()?,
                    "controller.derivative_gain" => self.pid.2 = real()?,
                    _ => self.pid.3 = boolean(name, value)?,
                }
            }
            "controller.eso_bandwidth_scale" => {
                self.eso_bandwidth_scale = real()?;
                adrc_names.push(name.to_string());
            }
            _ if name.starts_with("controller.") => {
                let field = match &name["controller.".len()..] {
                    "r0" => &mut a.r0,
                    "h0" => &mut a.h0,
                    "delta" => &mut a.delta,
                    "alpha1" => &mut a.alpha1,
                    "alpha2" => &mut a.alpha2,
                    "b" => &mut a.b,
                    "beta01" => &mut a.beta01,
                    "beta02" => &mut a.beta02,
                    "beta03" => &mut a.beta03,
                    "alpha11" => &mut a.alpha11,
                    "alpha12" => &mut a.alpha12,
                    "delta1" => &mut a.delta1,
                    "beta11" => &mut a.beta11,
                    "beta12" => &mut a.beta12,
                    "b0" => &mut a.b0,
                    _ => return Err(format!("unknown variable {name}")),
                };
                *field = real()?;
                adrc_names.push(name.to_string());
            }
            "road.profile" => r.profile = integer(name, value)?,
            "road.bump_height" => r.bump.height = real()?,
            "road.bump_frequency" => r.bump.frequency = real()?,
            "road.bump_start" => r.bump.start = real()?,
            "road.cam_lift" => r.cam.lift = real()?,
            "road.cam_speed" => r.cam.speed_rpm = real()?,
            "road.road_class" => r.road_class = integer(name, value)?,
            "road.vehicle_speed" => r.vehicle_speed = real()?,
            "road.seed" => r.seed = integer(name, value)?,
            "road.harmonics" => r.harmonics = integer(name, value)?,
            _ => return Err(format!("unknown variable {name}")),
        }
        Ok(())
    }

    /// The road as `RoadProfile` realises it, with its messages for invalid integers.
    fn road(&self) -> Result<RoadProfile, String> {
        RoadProfile::from_params(&self.road).map_err(|e| e.to_string())
    }

    fn controller(&self) -> Result<Box<dyn Controller>, String> {
        let h = self.sample_time;
        let limit = voltage_limit(self.limit_voltage, self.voltage_limit).map_err(|e| e.to_string())?;
        let controller: Box<dyn Controller> = if self.controller == "ADRC" {
            let k = self.eso_bandwidth_scale;
            if !(k.is_finite() && k > 0.0) {
                return Err(format!("parameter eso_bandwidth_scale = {k} is invalid: expected a finite value > 0"));
            }
            let designed = self.adrc.with_automatic_eso_gains(h).with_eso_bandwidth_scale(k);
            let params = AdrcParams { voltage_limit: limit, ..designed };
            Box::new(Adrc::new(params).map_err(|e| e.to_string())?)
        } else {
            let (kp, integral, derivative, anti_windup) = self.pid;
            let gains = PidParams::try_from_continuous(kp, integral, derivative, h).map_err(|e| e.to_string())?;
            Box::new(Pid::new(PidParams { voltage_limit: limit, anti_windup, ..gains }).map_err(|e| e.to_string())?)
        };
        Ok(controller)
    }

    fn run(&self) -> Result<Metrics, String> {
        let scenario = Scenario {
            name: "sweep",
            setpoint: self.setpoint,
            road: self.road()?,
            duration: self.stop_time,
            voltage_limit: None,
        };
        let mut controller = self.controller()?;
        let trace = simulate_measured(&self.plant, &self.sensor, controller.as_mut(), &scenario, self.sample_time)
            .map_err(|e| e.to_string())?;
        Ok(Metrics::of(&trace))
    }
}

fn main() -> ExitCode {
    let served = serve_cases(std::io::stdin().lock(), std::io::stdout().lock(), |line| {
        let (id, case) = Case::parse(line);
        (id, case.and_then(|c| c.run()))
    });
    served.map_or_else(
        |e| {
            eprintln!("sweep_cases: {e}");
            ExitCode::from(e.status())
        },
        |()| ExitCode::SUCCESS,
    )
}
