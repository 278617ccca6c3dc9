//! The native closed loop (MODEL.md, "Controller outputs and loop timing"): at t_k = k*h the
//! controller samples y_k = x(t_k) and the setpoint, returns u_k with no computation delay, and
//! the plant is advanced exactly over [t_k, t_k+1) with u_k and the road height xr(t_k) held
//! (zero-order hold on both). It is the reference the FMU co-simulations are compared against.

use alloc::boxed::Box;
use alloc::vec::Vec;
use core::fmt;

use crate::adrc::{Adrc, AdrcParams};
use crate::control::{Controller, Passive, Pid, PidParams};
use crate::ladrc::{Ladrc, LadrcParams};
use crate::limits::{LimitedPlant, LimitedStepError, Limits};
use crate::math::round;
use crate::plant::{ActuatorLimits, ParamError, Plant, PlantInputs, PlantOutputs, PlantParams, require_positive};
use crate::road::{Cam, HalfSineBump, Iso8608, RandomRoad, RoadCursor, RoadProfile};
use crate::sensor::{Sensor, SensorParams};

/// What a closed-loop run drives: a setpoint step at t = 0 and a road.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name used in tables and file names.
    pub name: &'static str,
    /// Body-height setpoint from t = 0 on \[m\].
    pub setpoint: f64,
    /// Road under the tyre.
    pub road: RoadProfile,
    /// Length of the run \[s\].
    pub duration: f64,
    /// Voltage saturation the scenario imposes on every controller \[V\].
    pub voltage_limit: Option<f64>,
}

impl Scenario {
    /// Flat road, body-height setpoint 0 -> 20 mm at t = 0, 1 s, unsaturated.
    pub fn step() -> Self {
        Self { name: "step", setpoint: 0.02, road: RoadProfile::Flat, duration: 1.0, voltage_limit: None }
    }

    /// Setpoint 0, the 20 mm / 10 rad/s half-sine bump at t0 = 0.1 s, 1 s, unsaturated.
    pub fn bump() -> Self {
        Self {
            name: "bump",
            setpoint: 0.0,
            road: RoadProfile::HalfSineBump(HalfSineBump::default()),
            duration: 1.0,
            voltage_limit: None,
        }
    }

    /// The bench: setpoint 0, the (assumed eccentric, 10 mm lift) cam at 50 rpm, the 24 V
    /// supply as voltage limit, 3.6 s (three turns).
    pub fn cam() -> Self {
        Self {
            name: "cam",
            setpoint: 0.0,
            road: RoadProfile::Cam(Cam::default()),
            duration: 3.6,
            voltage_limit: Some(ActuatorLimits::BENCH_SUPPLY_VOLTAGE),
        }
    }

    /// Setpoint 0 on an ISO 8608 random road, 5 s, saturated at Table 1's 63.4 V.
    pub fn random(road: &Iso8608) -> Result<Self, ParamError> {
        Ok(Self {
            name: "random",
            setpoint: 0.0,
            road: RoadProfile::Random(RandomRoad::new(road)?),
            duration: 5.0,
            voltage_limit: Some(ActuatorLimits::TABLE_1.max_voltage),
        })
    }
}

/// The controllers the library compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// Han's nonlinear ADRC with Table 3's parameters.
    Adrc,
    /// The paper's PID.
    Pid,
    /// Gao's linear ADRC with our defaults.
    Ladrc,
    /// 0 V on the coil.
    Passive,
}

impl ControllerKind {
    /// All of them, in table order.
    pub const ALL: [ControllerKind; 4] = [Self::Adrc, Self::Pid, Self::Ladrc, Self::Passive];

    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Adrc => "ADRC",
            Self::Pid => "PID",
            Self::Ladrc => "LADRC",
            Self::Passive => "passive",
        }
    }

    /// The controller with its default parameters at sample time `h`, saturated at
    /// `voltage_limit`: the same controllers as the FMUs with only their `sample_time` set. The
    /// ADRC's ESO gains follow Han's rule for `h` ([`AdrcParams::for_sample_time`]), the PID's
    /// per-sample gains are the paper's continuous gains at `h` ([`PidParams::for_sample_time`]);
    /// at h = 1 ms both are exactly the paper's. `h` must be finite and > 0.
    pub fn build(self, h: f64, voltage_limit: Option<f64>) -> Result<Box<dyn Controller>, ParamError> {
        require_positive("sample_time", h)?;
        Ok(match self {
            Self::Adrc => Box::new(Adrc::new(AdrcParams { voltage_limit, ..AdrcParams::for_sample_time(h) })?),
            Self::Pid => Box::new(Pid::new(PidParams { voltage_limit, ..PidParams::for_sample_time(h) })?),
            Self::Ladrc => Box::new(Ladrc::new(LadrcParams { voltage_limit, ..LadrcParams::default() })?),
            Self::Passive => Box::new(Passive),
        })
    }
}

/// One sample of a closed-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// t_k \[s\].
    pub time: f64,
    /// Setpoint at t_k \[m\].
    pub setpoint: f64,
    /// Road height at t_k, held over the next step \[m\].
    pub road_height: f64,
    /// Command u_k, held over [t_k, t_k+1) \[V\].
    pub voltage: f64,
    /// Plant outputs at t_k.
    pub plant: PlantOutputs,
}

/// A closed-loop run sampled at every t_k.
pub type Trace = Vec<Sample>;

/// Why a run could not start.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A plant, controller or road parameter is invalid.
    Param(ParamError),
    /// The sample time or duration is not finite and positive, or asks for more than
    /// [`MAX_SAMPLES`] samples.
    Timing { sample_time: f64, duration: f64 },
    /// The loop diverged: the plant state would have left the finite numbers at `time`.
    Diverged { time: f64 },
    /// The controller's command stopped being finite at its `sample`-th sample (reported as
    /// the controller FMUs report it).
    ControllerDiverged { sample: u64, command: f64 },
    /// The plant's limits switched more often within one step than it can follow, at `time`.
    Chattering { time: f64 },
}

/// The longest run [`simulate`] records (about 28 h at 1 ms).
pub const MAX_SAMPLES: f64 = 1e8;

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Param(e) => e.fmt(f),
            Self::Timing { sample_time, duration } => write!(
                f,
                "sample time {sample_time} s and duration {duration} s must be finite, > 0 and give at most {MAX_SAMPLES} samples"
            ),
            Self::Diverged { time } => {
                write!(f, "the closed loop diverged: the plant state overflowed at t = {time} s")
            }
            &Self::ControllerDiverged { sample, command } => {
                crate::sampling::LoopError::Diverged { sample, command }.fmt(f)
            }
            Self::Chattering { time } => write!(
                f,
                "the plant's limits switched more than {} times within the step from t = {time} s",
                crate::limits::MAX_SWITCHES_PER_STEP
            ),
        }
    }
}

impl core::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        Self::Param(e)
    }
}

/// Runs `controller` against the plant on `scenario` with sample time `h`; returns the samples
/// at t_k = k*h for k = 0..=round(duration/h).
pub fn simulate(
    plant: &PlantParams,
    controller: &mut dyn Controller,
    scenario: &Scenario,
    h: f64,
) -> Result<Trace, SimError> {
    simulate_measured(plant, &SensorParams::IDEAL, controller, scenario, h)
}

/// [`simulate`] with the controller reading the body displacement through `sensor` (as
/// `VcmQuarterCar`'s `measured_displacement`, at t_k); the trace keeps the true displacement.
/// With [`SensorParams::IDEAL`] it is [`simulate`], bit for bit.
pub fn simulate_measured(
    plant: &PlantParams,
    sensor: &SensorParams,
    controller: &mut dyn Controller,
    scenario: &Scenario,
    h: f64,
) -> Result<Trace, SimError> {
    simulate_bench(plant, sensor, &Limits::NONE, controller, scenario, h)
}

/// The plant the loop advances: the linear one, or with the bench's limits.
#[allow(clippy::large_enum_variant, reason = "one per run, on the stack; boxing would only add an allocation")]
enum Dynamics {
    Linear(Plant),
    Limited(LimitedPlant),
}

impl Dynamics {
    fn state(&self) -> &crate::plant::PlantState {
        match self {
            Self::Linear(p) => p.state(),
            Self::Limited(p) => p.state(),
        }
    }

    fn outputs(&self, u: &PlantInputs) -> crate::plant::PlantOutputs {
        match self {
            Self::Linear(p) => p.outputs(u),
            Self::Limited(p) => p.outputs(u),
        }
    }

    fn step(&mut self, u: &PlantInputs, h: f64, time: f64, duration: f64) -> Result<(), SimError> {
        let step_error = |e: crate::plant::StepError| match e.overflow {
            true => SimError::Diverged { time },
            false => SimError::Timing { sample_time: e.step, duration },
        };
        match self {
            Self::Linear(p) => p.step(u, h).map_err(step_error),
            Self::Limited(p) => p.step(u, h).map(|_| ()).map_err(|e| match e {
                LimitedStepError::Step(e) => step_error(e),
                LimitedStepError::Chattering(_) => SimError::Chattering { time },
            }),
        }
    }
}

/// [`simulate_measured`] on the plant with the bench's `limits` (the current and thrust clamp,
/// the end-stops; [`crate::limits::LimitedPlant`], as `VcmQuarterCar` with them on). With
/// [`Limits::NONE`] it is [`simulate_measured`], bit for bit (the linear plant).
pub fn simulate_bench(
    plant: &PlantParams,
    sensor: &SensorParams,
    limits: &Limits,
    controller: &mut dyn Controller,
    scenario: &Scenario,
    h: f64,
) -> Result<Trace, SimError> {
    let sensor: Sensor = sensor.validate()?;
    let timing_ok = h.is_finite()
        && h > 0.0
        && scenario.duration.is_finite()
        && scenario.duration > 0.0
        && scenario.duration / h <= MAX_SAMPLES;
    if !timing_ok {
        return Err(SimError::Timing { sample_time: h, duration: scenario.duration });
    }
    scenario.road.validate()?;
    let mut plant = match limits.any() {
        false => Dynamics::Linear(Plant::new(*plant)?),
        true => Dynamics::Limited(LimitedPlant::new(*plant, *limits)?),
    };
    let samples = round(scenario.duration / h) as usize;
    let mut trace = Vec::with_capacity(samples + 1);
    // The road read step by step (the random road's harmonics advanced, not summed anew).
    let mut road = RoadCursor::new(scenario.road.clone());
    for k in 0..=samples {
        let time = k as f64 * h;
        let inputs = PlantInputs { voltage: 0.0, road_height: road.height(time) };
        let measurement = sensor.read(plant.state().body_displacement, time, 0.0);
        let voltage = controller.step(scenario.setpoint, measurement, h);
        if !voltage.is_finite() {
            return Err(SimError::ControllerDiverged { sample: k as u64 + 1, command: voltage });
        }
        let inputs = PlantInputs { voltage, ..inputs };
        trace.push(Sample {
            time,
            setpoint: scenario.setpoint,
            road_height: inputs.road_height,
            voltage,
            plant: plant.outputs(&inputs),
        });
        if k < samples {
            // h was checked to be finite and > 0.
            plant.step(&inputs, h, time, scenario.duration)?;
        }
    }
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adrc::{Adrc, AdrcParams};
    use crate::plant::PlantParams;
    use crate::road::Iso8608;

    /// The closed loop with the fast powers against the one with `powf` on the paper's scenarios
    /// (Table 3 at 1 ms): the last-bit differences of the powers stay in the last bits of the
    /// body displacement, within 1e-14 m at every sample.
    #[test]
    fn fast_powers_keep_the_closed_loop_within_1e_14_m_of_powf() {
        let h = 0.001;
        let scenarios =
            [Scenario::step(), Scenario::bump(), Scenario::cam(), Scenario::random(&Iso8608::default()).unwrap()];
        for scenario in scenarios {
            let params = AdrcParams { voltage_limit: scenario.voltage_limit, ..AdrcParams::for_sample_time(h) };
            let run = |mut adrc: Adrc| simulate(&PlantParams::default(), &mut adrc, &scenario, h).unwrap();
            let (fast, reference) = (run(Adrc::new(params).unwrap()), run(Adrc::with_powf(params).unwrap()));
            assert_eq!(fast.len(), reference.len());
            let (mut body, mut voltage, mut differing) = (0.0f64, 0.0f64, 0);
            for (f, r) in fast.iter().zip(&reference) {
                let d = (f.plant.body_displacement - r.plant.body_displacement).abs();
                body = body.max(d);
                voltage = voltage.max((f.voltage - r.voltage).abs());
                differing += (d != 0.0) as usize;
            }
            std::println!(
                "{}: {differing} of {} samples differ, body by at most {body:e} m, voltage by {voltage:e} V",
                scenario.name,
                fast.len()
            );
            assert!(body <= 1e-14, "{}: {body:e} m", scenario.name);
            // The powers are taken, and so the comparison is one, except on the cam, where every
            // fal stays in its linear zone.
            assert_eq!(differing == 0, scenario.name == "cam", "{}", scenario.name);
        }
        // Exponents without a square-root form take powf in both: the same run, bit for bit.
        let params = AdrcParams { alpha1: 0.55, alpha2: 0.3, alpha11: 0.7, alpha12: 1.4, ..AdrcParams::default() };
        let run = |mut adrc: Adrc| simulate(&PlantParams::default(), &mut adrc, &Scenario::step(), h).unwrap();
        assert_eq!(run(Adrc::new(params).unwrap()), run(Adrc::with_powf(params).unwrap()));
    }
}
