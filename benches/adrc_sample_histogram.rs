//! The ADRC's cost per sample on the paper's scenarios, for callgrind to count: each scenario's
//! native closed loop (step, bump, cam, ISO 8608 road) with every ADRC sample called through
//! [`adrc_sample`], which is never inlined, so that `--toggle-collect` and `--dump-after` on it
//! give one instruction count per sample. `benches/adrc_histogram.sh` runs it and prints the
//! distribution; run directly (`cargo bench --bench adrc_sample_histogram [-- SCENARIO]`) it
//! only prints the samples taken.

use std::hint::black_box;
use std::process::ExitCode;

use vcm_adrc::adrc::{Adrc, AdrcParams};
use vcm_adrc::control::Controller;
use vcm_adrc::plant::PlantParams;
use vcm_adrc::road::Iso8608;
use vcm_adrc::simulate::{Scenario, simulate};

const H: f64 = 1e-3;

/// One ADRC sample: the unit callgrind counts (everything it calls is counted with it).
#[inline(never)]
fn adrc_sample(adrc: &mut Adrc, setpoint: f64, measurement: f64, h: f64) -> f64 {
    adrc.step(black_box(setpoint), black_box(measurement), black_box(h))
}

/// The ADRC seen by the loop, every sample through [`adrc_sample`].
struct Counted(Adrc);

impl Controller for Counted {
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64 {
        adrc_sample(&mut self.0, setpoint, measurement, h)
    }

    fn reset(&mut self) {
        self.0.reset();
    }
}

fn scenario(name: &str) -> Option<Scenario> {
    match name {
        "step" => Some(Scenario::step()),
        "bump" => Some(Scenario::bump()),
        "cam" => Some(Scenario::cam()),
        "iso" => Scenario::random(&Iso8608::default()).ok(),
        _ => None,
    }
}

fn main() -> ExitCode {
    // `cargo bench` passes `--bench`; any argument that names no scenario is ignored.
    let mut names: Vec<String> = std::env::args().skip(1).filter(|a| scenario(a).is_some()).collect();
    if names.is_empty() {
        names = ["step", "bump", "cam", "iso"].map(String::from).to_vec();
    }
    for name in names {
        let scenario = scenario(&name).expect("filtered above");
        let params = AdrcParams { voltage_limit: scenario.voltage_limit, ..AdrcParams::for_sample_time(H) };
        let mut adrc = Counted(Adrc::new(params).expect("Table 3 is valid"));
        match simulate(&PlantParams::default(), &mut adrc, &scenario, H) {
            Ok(trace) => println!("{name}: {} ADRC samples", trace.len()),
            Err(e) => {
                eprintln!("{name}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}
