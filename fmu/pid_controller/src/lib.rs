//! The `PidController` FMU: the paper's positional PID ([`vcm_adrc::control::Pid`]) sampled every
//! `sample_time` seconds, with the same sampling semantics as `AdrcController`.
#![forbid(unsafe_code)]

use fmi_export::{Causality::*, DefaultExperiment, Model, ModelError, StateFields, Var};
use sampled_fmu::SampledFmu;
use vcm_adrc::control::{Pid, PidParams};
use vcm_adrc::sampling::SampledLoop;

/// The continuous-time gains the FMU exposes; the per-sample gains of [`Pid`] are derived from
/// them for `sample_time` at initialisation ([`PidParams::try_from_continuous`]).
#[derive(Clone, Copy, Debug)]
struct Gains {
    /// Proportional gain \[V/m\].
    kp: f64,
    /// Integral gain \[V/(m s)\].
    integral: f64,
    /// Derivative gain \[V s/m\].
    derivative: f64,
    /// Conditional integration while saturated ([`PidParams::anti_windup`]).
    anti_windup: bool,
}

/// The FMU's variables and the running controller.
#[derive(Debug)]
pub struct PidController {
    sampled: SampledLoop<Pid>,
    gains: Gains,
}

type V = Var<PidController>;

static VARIABLES: [V; 11] = [
    sampled_fmu::reference_var("body-height setpoint"),
    sampled_fmu::measured_displacement_var(),
    sampled_fmu::voltage_var("coil voltage command of the latest sample, held until the next"),
    sampled_fmu::sample_time_var("controller sample time h (the per-sample gains are derived for it)"),
    V::real("kp", Parameter, |s| s.gains.kp).set_real(|s, v| s.gains.kp = v).unit("V/m").describe("proportional gain"),
    V::real("integral_gain", Parameter, |s| s.gains.integral)
        .set_real(|s, v| s.gains.integral = v)
        .unit("V/(m.s)")
        .describe("continuous-time integral gain; per sample: integral_gain*h (10 at 1 ms)"),
    V::real("derivative_gain", Parameter, |s| s.gains.derivative)
        .set_real(|s, v| s.gains.derivative = v)
        .unit("V.s/m")
        .describe("continuous-time derivative gain; per sample: derivative_gain/h (60000 at 1 ms)"),
    sampled_fmu::limit_voltage_var("saturate the command at +-voltage_limit"),
    sampled_fmu::voltage_limit_var(),
    V::boolean("anti_windup", Parameter, |s| s.gains.anti_windup).set_boolean(|s, v| s.gains.anti_windup = v).describe(
        "conditional integration while the command saturates (off: the paper's PID; acts only with limit_voltage)",
    ),
    sampled_fmu::output_delay_var(),
];

impl Model for PidController {
    const MODEL_NAME: &'static str = "PidController";
    const DESCRIPTION: &'static str = "Positional discrete PID baseline (Kp 2000 V/m, Ki 1e4 V/(m s), Kd 60 V s/m: 2000, 10, 60000 per sample at 1 ms) of Pan, Luo, Wu, Actuators 2022, 11, 351";
    const DEFAULT_EXPERIMENT: DefaultExperiment = sampled_fmu::DEFAULT_EXPERIMENT;

    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        let gains = Gains {
            kp: PidParams::PAPER_KP,
            integral: PidParams::PAPER_INTEGRAL_GAIN,
            derivative: PidParams::PAPER_DERIVATIVE_GAIN,
            anti_windup: false,
        };
        Self { sampled: sampled_fmu::new_loop(), gains }
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        let Gains { kp, integral, derivative, anti_windup } = self.gains;
        sampled_fmu::start(self, start_time, |voltage_limit, h| {
            let gains = PidParams::try_from_continuous(kp, integral, derivative, h)?;
            Pid::new(PidParams { voltage_limit, anti_windup, ..gains })
        })
    }

    sampled_fmu::slave_items!();
}

impl SampledFmu for PidController {
    type Controller = Pid;

    fn sampled(&mut self) -> &mut SampledLoop<Pid> {
        &mut self.sampled
    }

    fn sampled_ref(&self) -> &SampledLoop<Pid> {
        &self.sampled
    }

    /// The error sum and the previous error.
    fn controller_fields(pid: &mut Pid, fields: &mut StateFields<'_>) {
        let s = pid.state_mut();
        fields.real("error_sum", &mut s.error_sum);
        fields.real("previous_error", &mut s.previous_error);
    }
}

fmi_export::export_fmu!(PidController);

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh instance with `configure` applied, initialised: the per-sample gains it runs with.
    fn initialised(configure: impl FnOnce(&mut PidController)) -> Result<PidParams, ModelError> {
        let mut fmu = PidController::new();
        configure(&mut fmu);
        fmu.exit_initialization(0.0)?;
        Ok(*fmu.sampled.controller().expect("started").params())
    }

    #[test]
    fn defaults_are_the_papers_per_sample_gains_exactly() {
        let paper = PidParams { kp: 2000.0, ki: 10.0, kd: 60_000.0, voltage_limit: None, anti_windup: false };
        assert_eq!(initialised(|_| {}), Ok(paper));
    }

    #[test]
    fn setting_only_the_sample_time_keeps_the_continuous_gains() {
        for h in [0.0005, 0.002] {
            let running = initialised(|fmu| fmu.sampled.sample_time = h).unwrap();
            assert_eq!(running, PidParams::for_sample_time(h));
            assert!((running.ki / h - 1e4).abs() < 1e-9 && (running.kd * h - 60.0).abs() < 1e-12, "{running:?}");
        }
    }

    #[test]
    fn anti_windup_is_off_by_default_and_reaches_the_controller() {
        assert!(!initialised(|_| {}).unwrap().anti_windup);
        let on = initialised(|fmu| {
            fmu.gains.anti_windup = true;
            fmu.sampled.limit_voltage = true;
            fmu.sampled.voltage_limit = 24.0;
        });
        assert_eq!(on.map(|p| (p.anti_windup, p.voltage_limit)), Ok((true, Some(24.0))));
    }

    #[test]
    fn invalid_settings_are_named_as_the_fmu_names_them() {
        let message = |configure: fn(&mut PidController)| initialised(configure).unwrap_err().0;
        assert!(message(|fmu| fmu.gains.integral = -1.0).starts_with("parameter integral_gain = -1 "));
        assert!(message(|fmu| fmu.gains.derivative = -1.0).starts_with("parameter derivative_gain = -1 "));
        assert!(message(|fmu| fmu.sampled.sample_time = 0.0).starts_with("parameter sample_time = 0 "));
    }
}
