//! Writes one native closed-loop run as CSV on stdout, every value in shortest round-trip form:
//! `cargo run --release --bin closed_loop_trace -- <adrc|pid|ladrc|passive> <step|bump|cam|iso|cam_bench_sensor|cam_bench>
//! [sample time in s, default 0.001]`; `iso` is [`Scenario::random`] on the default ISO 8608
//! road (class C, 20 m/s, seed 1, 5 s, saturated at 63.4 V); `cam_bench_sensor` the cam with the
//! controller reading the body displacement through [`SensorParams::BENCH`]; `cam_bench` that on
//! the plant with Table 1's limits ([`Limits::TABLE_1`]). The controller is built for the sample time as
//! `ControllerKind::build` builds it (as the controller FMUs do with only `sample_time` set).
//! The FMU co-simulation tests compare against it sample by sample.

use std::process::ExitCode;

use vcm_adrc::limits::Limits;
use vcm_adrc::plant::PlantParams;
use vcm_adrc::road::Iso8608;
use vcm_adrc::sensor::SensorParams;
use vcm_adrc::simulate::{ControllerKind, Scenario, simulate_bench};

const SAMPLE_TIME: f64 = 0.001;

fn parse(args: &[String]) -> Option<(ControllerKind, Scenario, SensorParams, Limits, f64)> {
    let kind = match args.first()?.as_str() {
        "adrc" => ControllerKind::Adrc,
        "pid" => ControllerKind::Pid,
        "ladrc" => ControllerKind::Ladrc,
        "passive" => ControllerKind::Passive,
        _ => return None,
    };
    let (ideal, none) = (SensorParams::IDEAL, Limits::NONE);
    let (scenario, sensor, limits) = match args.get(1)?.as_str() {
        "step" => (Scenario::step(), ideal, none),
        "bump" => (Scenario::bump(), ideal, none),
        "cam" => (Scenario::cam(), ideal, none),
        "iso" => (Scenario::random(&Iso8608::default()).ok()?, ideal, none),
        "cam_bench_sensor" => (Scenario::cam(), SensorParams::BENCH, none),
        "cam_bench" => (Scenario::cam(), SensorParams::BENCH, Limits::TABLE_1),
        _ => return None,
    };
    let sample_time = match args.get(2) {
        Some(text) => text.parse().ok()?,
        None => SAMPLE_TIME,
    };
    (args.len() <= 3).then_some((kind, scenario, sensor, limits, sample_time))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((kind, scenario, sensor, limits, h)) = parse(&args) else {
        eprintln!(
            "usage: closed_loop_trace <adrc|pid|ladrc|passive> <step|bump|cam|iso|cam_bench_sensor|cam_bench> [sample time in s]"
        );
        return ExitCode::from(2);
    };
    let run = kind
        .build(h, scenario.voltage_limit)
        .map_err(Into::into)
        .and_then(|mut c| simulate_bench(&PlantParams::default(), &sensor, &limits, c.as_mut(), &scenario, h));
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
