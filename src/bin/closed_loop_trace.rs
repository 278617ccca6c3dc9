//! Writes one native closed-loop run as CSV on stdout, every value in shortest round-trip form:
//! `cargo run --release --bin closed_loop_trace -- <adrc|pid|ladrc|passive> <step|bump|cam|iso|cam_bench_sensor>
//! [sample time in s, default 0.001]`; `iso` is [`Scenario::random`] on the default ISO 8608
//! road (class C, 20 m/s, seed 1, 5 s, saturated at 63.4 V); `cam_bench_sensor` the cam with the
//! controller reading the body displacement through [`SensorParams::BENCH`]. The controller is built for the sample time as
//! `ControllerKind::build` builds it (as the controller FMUs do with only `sample_time` set).
//! The FMU co-simulation tests compare against it sample by sample.

use std::process::ExitCode;

use vcm_adrc::plant::PlantParams;
use vcm_adrc::road::Iso8608;
use vcm_adrc::sensor::SensorParams;
use vcm_adrc::simulate::{ControllerKind, Scenario, simulate_measured};

const SAMPLE_TIME: f64 = 0.001;

fn parse(args: &[String]) -> Option<(ControllerKind, Scenario, SensorParams, f64)> {
    let kind = match args.first()?.as_str() {
        "adrc" => ControllerKind::Adrc,
        "pid" => ControllerKind::Pid,
        "ladrc" => ControllerKind::Ladrc,
        "passive" => ControllerKind::Passive,
        _ => return None,
    };
    let (scenario, sensor) = match args.get(1)?.as_str() {
        "step" => (Scenario::step(), SensorParams::IDEAL),
        "bump" => (Scenario::bump(), SensorParams::IDEAL),
        "cam" => (Scenario::cam(), SensorParams::IDEAL),
        "iso" => (Scenario::random(&Iso8608::default()).ok()?, SensorParams::IDEAL),
        "cam_bench_sensor" => (Scenario::cam(), SensorParams::BENCH),
        _ => return None,
    };
    let sample_time = match args.get(2) {
        Some(text) => text.parse().ok()?,
        None => SAMPLE_TIME,
    };
    (args.len() <= 3).then_some((kind, scenario, sensor, sample_time))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((kind, scenario, sensor, h)) = parse(&args) else {
        eprintln!(
            "usage: closed_loop_trace <adrc|pid|ladrc|passive> <step|bump|cam|iso|cam_bench_sensor> [sample time in s]"
        );
        return ExitCode::from(2);
    };
    let run = kind
        .build(h, scenario.voltage_limit)
        .map_err(Into::into)
        .and_then(|mut c| simulate_measured(&PlantParams::default(), &sensor, c.as_mut(), &scenario, h));
    let trace = match run {
        Ok(trace) => trace,
        Err(e) => {
            eprintln!("closed_loop_trace: {e}");
            return ExitCode::FAILURE;
        }
    };
    println!(
        "time,setpoint,road_height,voltage,body_displacement,body_velocity,body_acceleration,wheel_displacement,wheel_velocity,suspension_deflection,tire_deflection,coil_current,actuator_force"
    );
    for s in &trace {
        let p = &s.plant;
        println!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.time,
            s.setpoint,
            s.road_height,
            s.voltage,
            p.body_displacement,
            p.body_velocity,
            p.body_acceleration,
            p.wheel_displacement,
            p.wheel_velocity,
            p.suspension_deflection,
            p.tire_deflection,
            p.coil_current,
            p.actuator_force
        );
    }
    ExitCode::SUCCESS
}
