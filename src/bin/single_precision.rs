//! The controllers in `f32` against `f64` in the native closed loop (f64 plant), on every
//! scenario at the paper's 1 ms: `cargo run --release --bin single_precision` prints the table
//! as Markdown. Each controller is built as `ControllerKind::build` builds it (ADRC Table 3 at
//! 1 ms, the paper's PID, our LADRC, each saturated at the scenario's limit); the `f32` one is
//! the same parameters rounded once, fed the `f64` inputs rounded (as an ADC reading would be).
//! `tests/single_precision.rs` asserts on the same rows.

use vcm_adrc::adrc::{Adrc, AdrcParams};
use vcm_adrc::control::{Controller, Pid, PidParams};
use vcm_adrc::ladrc::{Ladrc, LadrcParams};
use vcm_adrc::math::Real;
use vcm_adrc::metrics::Metrics;
use vcm_adrc::plant::PlantParams;
use vcm_adrc::road::Iso8608;
use vcm_adrc::simulate::{ControllerKind, Scenario, SimError, Trace, simulate};

/// The paper's sample time \[s\].
pub const H: f64 = 0.001;

/// One controller on one scenario, in both precisions.
#[derive(Clone, Debug)]
pub struct Row {
    pub controller: ControllerKind,
    pub scenario: &'static str,
    pub f64: Metrics,
    pub f32: Metrics,
    /// max_k |x_f32(t_k) - x_f64(t_k)| of the body displacement \[m\].
    pub body_difference: f64,
    /// max_k |u_f32(t_k) - u_f64(t_k)| \[V\].
    pub voltage_difference: f64,
}

/// The controller of `kind` computing in `F`, with `ControllerKind::build`'s parameters.
pub fn build<F: Real>(kind: ControllerKind, voltage_limit: Option<f64>) -> Result<Box<dyn Controller>, SimError> {
    Ok(match kind {
        ControllerKind::Adrc => {
            Box::new(Adrc::<F>::with_precision(AdrcParams { voltage_limit, ..AdrcParams::for_sample_time(H) })?)
        }
        ControllerKind::Pid => {
            Box::new(Pid::<F>::with_precision(PidParams { voltage_limit, ..PidParams::for_sample_time(H) })?)
        }
        ControllerKind::Ladrc => {
            Box::new(Ladrc::<F>::with_precision(LadrcParams { voltage_limit, ..LadrcParams::default() })?)
        }
        ControllerKind::Passive => Box::new(vcm_adrc::control::Passive),
    })
}

/// The four scenarios of the paper's comparison.
pub fn scenarios() -> Vec<Scenario> {
    let iso = Scenario::random(&Iso8608::default()).expect("the default ISO road is valid");
    vec![Scenario::step(), Scenario::bump(), Scenario::cam(), iso]
}

/// Runs `kind` on `scenario` in both precisions.
pub fn row(kind: ControllerKind, scenario: &Scenario) -> Result<Row, SimError> {
    let run = |mut c: Box<dyn Controller>| -> Result<Trace, SimError> {
        simulate(&PlantParams::default(), c.as_mut(), scenario, H)
    };
    let double = run(build::<f64>(kind, scenario.voltage_limit)?)?;
    let single = run(build::<f32>(kind, scenario.voltage_limit)?)?;
    assert_eq!(double.len(), single.len());
    let largest = |f: fn(&vcm_adrc::simulate::Sample) -> f64| {
        double.iter().zip(&single).map(|(a, b)| (f(a) - f(b)).abs()).fold(0.0, f64::max)
    };
    Ok(Row {
        controller: kind,
        scenario: scenario.name,
        f64: Metrics::of(&double),
        f32: Metrics::of(&single),
        body_difference: largest(|s| s.plant.body_displacement),
        voltage_difference: largest(|s| s.voltage),
    })
}

/// Every controlled controller (ADRC, PID, LADRC) on every scenario.
pub fn rows() -> Result<Vec<Row>, SimError> {
    let kinds = [ControllerKind::Adrc, ControllerKind::Pid, ControllerKind::Ladrc];
    let scenarios = scenarios();
    kinds.iter().flat_map(|&k| scenarios.iter().map(move |s| row(k, s))).collect()
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let time = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t:.3}"));
    let mut out = String::from(
        "| controller | scenario | peak body f64 [mm] | peak body f32 [mm] | settling 2 % f64 [s] | f32 [s] \
         | peak voltage f64 [V] | f32 [V] | max abs body diff [m] | max abs voltage diff [V] |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        out += &format!(
            "| {} | {} | {:.7} | {:.7} | {} | {} | {:.6} | {:.6} | {:.2e} | {:.2e} |\n",
            r.controller.name(),
            r.scenario,
            r.f64.peak_body_displacement * 1e3,
            r.f32.peak_body_displacement * 1e3,
            time(r.f64.settling_time_2),
            time(r.f32.settling_time_2),
            r.f64.peak_voltage,
            r.f32.peak_voltage,
            r.body_difference,
            r.voltage_difference
        );
    }
    out
}

fn main() -> Result<(), SimError> {
    print!("{}", markdown(&rows()?));
    Ok(())
}
