//! Figures of merit of a closed-loop run (MODEL.md, "What the paper reports").

use alloc::vec::Vec;

use crate::math::{powi, sqrt};
use crate::plant::ActuatorLimits;
use crate::simulate::Sample;

/// Step-response and ride figures of one run. Times are measured from t = 0, where the setpoint
/// steps; the step figures are `None` for runs with a zero setpoint or that never get there.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    /// How far the body goes past the setpoint, max(x - r) (in the step's direction) \[m\].
    pub overshoot: f64,
    /// Last time |x - r| leaves a 2 % band around r \[s\].
    pub settling_time_2: Option<f64>,
    /// Last time |x - r| leaves a 5 % band around r \[s\].
    pub settling_time_5: Option<f64>,
    /// First time x reaches 50 % of r \[s\].
    pub rise_time_50: Option<f64>,
    /// max |x| \[m\].
    pub peak_body_displacement: f64,
    /// max |xw - x| \[m\].
    pub peak_suspension_deflection: f64,
    /// max |xr - xw| \[m\].
    pub peak_tire_deflection: f64,
    /// Root mean square of x'' over the run \[m/s2\].
    pub rms_body_acceleration: f64,
    /// max |va| \[V\].
    pub peak_voltage: f64,
    /// max |ia| \[A\].
    pub peak_current: f64,
    /// max |F0| \[N\].
    pub peak_force: f64,
}

fn settling_time(trace: &[Sample], target: f64, band: f64) -> Option<f64> {
    let outside = |s: &Sample| (s.plant.body_displacement - target).abs() > band * target.abs();
    match trace.iter().rposition(outside) {
        None => trace.first().map(|s| s.time),
        Some(last) if last + 1 < trace.len() => Some(trace[last + 1].time),
        Some(_) => None,
    }
}

impl Metrics {
    /// Computes every figure from the samples (the setpoint of the first sample is the target).
    pub fn of(trace: &[Sample]) -> Self {
        let target = trace.first().map_or(0.0, |s| s.setpoint);
        let peak = |f: fn(&Sample) -> f64| trace.iter().map(f).fold(0.0, |m: f64, v| m.max(v.abs()));
        let step = target != 0.0;
        let direction = target.signum();
        let overshoot = if step {
            trace.iter().map(|s| direction * (s.plant.body_displacement - target)).fold(0.0, f64::max)
        } else {
            0.0
        };
        let mean_square =
            trace.iter().map(|s| powi(s.plant.body_acceleration, 2)).sum::<f64>() / trace.len().max(1) as f64;
        Self {
            overshoot,
            settling_time_2: step.then(|| settling_time(trace, target, 0.02)).flatten(),
            settling_time_5: step.then(|| settling_time(trace, target, 0.05)).flatten(),
            rise_time_50: step
                .then(|| trace.iter().find(|s| direction * s.plant.body_displacement >= 0.5 * target.abs()))
                .flatten()
                .map(|s| s.time),
            peak_body_displacement: peak(|s| s.plant.body_displacement),
            peak_suspension_deflection: peak(|s| s.plant.suspension_deflection),
            peak_tire_deflection: peak(|s| s.plant.tire_deflection),
            rms_body_acceleration: sqrt(mean_square),
            peak_voltage: peak(|s| s.voltage),
            peak_current: peak(|s| s.plant.coil_current),
            peak_force: peak(|s| s.plant.actuator_force),
        }
    }

    /// The Table 1 limits this run exceeded, by name.
    pub fn limits_exceeded(&self, limits: &ActuatorLimits) -> Vec<&'static str> {
        let checks = [
            ("voltage", self.peak_voltage, limits.max_voltage),
            ("current", self.peak_current, limits.max_current),
            ("force", self.peak_force, limits.max_force),
            ("motor stroke", self.peak_suspension_deflection, 0.5 * limits.motor_stroke),
        ];
        checks.iter().filter(|(_, peak, limit)| peak > limit).map(|(name, _, _)| *name).collect()
    }
}

/// One case of a sweep as the sweep's engines print it (`sweep_cases`, `cosim_master`): a JSON
/// line `{"case":17,"status":"ok","metrics":{...}}` with the figures `tools/sweep.py` records
/// (null for one that does not exist), or `{"case":17,"status":"failed","error":"..."}`. Every
/// number in shortest round-trip form.
pub fn report_json(id: Option<i64>, result: Result<Metrics, alloc::string::String>) -> alloc::string::String {
    use core::fmt::Write as _;
    let mut out = alloc::string::String::from("{\"case\":");
    match id {
        Some(id) => {
            let _ = write!(out, "{id}");
        }
        None => out.push_str("null"),
    }
    match result {
        Ok(m) => {
            out.push_str(",\"status\":\"ok\",\"metrics\":{");
            let figures = [
                ("overshoot", Some(m.overshoot)),
                ("rise_time_50", m.rise_time_50),
                ("settling_time_5", m.settling_time_5),
                ("settling_time_2", m.settling_time_2),
                ("peak_body_displacement", Some(m.peak_body_displacement)),
                ("peak_suspension_deflection", Some(m.peak_suspension_deflection)),
                ("peak_tire_deflection", Some(m.peak_tire_deflection)),
                ("rms_body_acceleration", Some(m.rms_body_acceleration)),
                ("peak_voltage", Some(m.peak_voltage)),
                ("peak_current", Some(m.peak_current)),
            ];
            for (i, (name, value)) in figures.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                match value.filter(|v| v.is_finite()) {
                    Some(v) => {
                        let _ = write!(out, "\"{name}\":{v:?}");
                    }
                    None => {
                        let _ = write!(out, "\"{name}\":null");
                    }
                }
            }
            out.push_str("}}");
        }
        Err(e) => {
            out.push_str(",\"status\":\"failed\",\"error\":\"");
            for c in e.chars() {
                match c {
                    '"' => out.push_str("\\\""),
                    '\\' => out.push_str("\\\\"),
                    c if (c as u32) < 0x20 => {
                        let _ = write!(out, "\\u{:04x}", c as u32);
                    }
                    c => out.push(c),
                }
            }
            out.push_str("\"}");
        }
    }
    out
}

/// The sweep engines' loop (`sweep_cases`, `cosim_master`): every non-blank line of `input` is a
/// case, which `run` parses and runs into its id and result; each gets its [`report_json`] line
/// on `output`, flushed at once so that a caller can time each case. The binaries pass stdin and
/// stdout and map the error to their exit status ([`ServeError::status`]): the library opens no stream of its own.
#[cfg(feature = "std")]
pub fn serve_cases(
    input: impl std::io::BufRead,
    mut output: impl std::io::Write,
    mut run: impl FnMut(&str) -> (Option<i64>, Result<Metrics, alloc::string::String>),
) -> Result<(), ServeError> {
    for line in input.lines() {
        let line = line.map_err(|_| ServeError::UnreadableInput)?;
        if line.trim().is_empty() {
            continue;
        }
        let (id, result) = run(&line);
        writeln!(output, "{}", report_json(id, result))
            .and_then(|()| output.flush())
            .map_err(|_| ServeError::Output)?;
    }
    Ok(())
}

/// Why [`serve_cases`] stopped early.
#[cfg(feature = "std")]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServeError {
    /// The input is not readable text.
    UnreadableInput,
    /// A line could not be written.
    Output,
}

#[cfg(feature = "std")]
impl ServeError {
    /// The engines' exit status: 2 for unreadable input, 1 for a failed output.
    pub fn status(self) -> u8 {
        match self {
            ServeError::UnreadableInput => 2,
            ServeError::Output => 1,
        }
    }
}

#[cfg(feature = "std")]
impl core::fmt::Display for ServeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ServeError::UnreadableInput => "stdin is not readable text",
            ServeError::Output => "stdout failed",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::PlantOutputs;

    fn trace(xs: &[f64], setpoint: f64) -> Vec<Sample> {
        xs.iter()
            .enumerate()
            .map(|(k, &x)| Sample {
                time: k as f64 * 0.1,
                setpoint,
                road_height: 0.0,
                voltage: -2.0 * x,
                plant: PlantOutputs { body_displacement: x, body_acceleration: 1.0, ..Default::default() },
            })
            .collect()
    }

    #[test]
    fn step_figures_on_a_known_response() {
        let m = Metrics::of(&trace(&[0.0, 0.4, 0.8, 1.1, 1.04, 0.99, 1.01, 1.0], 1.0));
        assert!((m.overshoot - 0.1).abs() < 1e-12);
        assert_eq!(m.rise_time_50, Some(0.2));
        assert_eq!(m.settling_time_5, Some(0.4));
        assert_eq!(m.settling_time_2, Some(0.5));
        assert!((m.peak_voltage - 2.2).abs() < 1e-12);
        assert!((m.rms_body_acceleration - 1.0).abs() < 1e-12);
    }

    #[test]
    fn unsettled_and_zero_setpoint_runs_have_no_step_figures() {
        let m = Metrics::of(&trace(&[0.0, 0.5, 0.7], 1.0));
        assert_eq!(m.settling_time_2, None);
        let m = Metrics::of(&trace(&[0.0, -0.3, 0.2], 0.0));
        assert_eq!((m.overshoot, m.rise_time_50), (0.0, None));
        assert!((m.peak_body_displacement - 0.3).abs() < 1e-12);
    }
}
