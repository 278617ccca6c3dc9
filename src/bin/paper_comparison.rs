//! Reproduces the paper's step and bump comparison with the native closed loop and prints a
//! Markdown table: `cargo run --release --bin paper_comparison`.

use std::process::ExitCode;

use vcm_adrc::limits::Limits;
use vcm_adrc::metrics::Metrics;
use vcm_adrc::plant::PlantParams;
use vcm_adrc::sensor::SensorParams;
use vcm_adrc::simulate::{ControllerKind, Scenario, simulate_bench};

const SAMPLE_TIME: f64 = 0.001;

fn mm(v: f64) -> String {
    format!("{:.3}", v * 1e3)
}

fn seconds(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |t| format!("{t:.3}"))
}

fn main() -> ExitCode {
    let plant = PlantParams::default();
    println!(
        "| scenario | controller | overshoot [mm] | rise 50 % [s] | settling 5 % [s] | settling 2 % [s] | peak body [mm] | peak susp. defl. [mm] | peak tyre defl. [mm] | RMS body acc. [m/s2] | peak voltage [V] | peak current [A] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    // The last rows: the cam read through the bench's sensor, then that on the plant with Table
    // 1's current and thrust limits and end-stops (the paper's bench as modelled).
    let (ideal, none) = (SensorParams::IDEAL, Limits::NONE);
    let runs = [
        (Scenario::step(), ideal, none),
        (Scenario::bump(), ideal, none),
        (Scenario::cam(), ideal, none),
        (Scenario { name: "cam_bench_sensor", ..Scenario::cam() }, SensorParams::BENCH, none),
        (Scenario { name: "cam_bench", ..Scenario::cam() }, SensorParams::BENCH, Limits::TABLE_1),
    ];
    for (scenario, sensor, limits) in runs {
        for kind in ControllerKind::ALL {
            let run = kind
                .build(SAMPLE_TIME, scenario.voltage_limit)
                .map_err(|e| e.into())
                .and_then(|mut c| simulate_bench(&plant, &sensor, &limits, c.as_mut(), &scenario, SAMPLE_TIME));
            let trace = match run {
                Ok(trace) => trace,
                Err(e) => {
                    eprintln!("{} / {}: {e}", scenario.name, kind.name());
                    return ExitCode::FAILURE;
                }
            };
            let m = Metrics::of(&trace);
            println!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3} | {:.2} | {:.3} |",
                scenario.name,
                kind.name(),
                mm(m.overshoot),
                seconds(m.rise_time_50),
                seconds(m.settling_time_5),
                seconds(m.settling_time_2),
                mm(m.peak_body_displacement),
                mm(m.peak_suspension_deflection),
                mm(m.peak_tire_deflection),
                m.rms_body_acceleration,
                m.peak_voltage,
                m.peak_current,
            );
        }
    }
    ExitCode::SUCCESS
}
