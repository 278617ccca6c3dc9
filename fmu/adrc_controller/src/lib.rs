//! The `AdrcController` FMU: [`vcm_adrc::adrc::Adrc`] sampled every `sample_time` seconds.
//!
//! `fmi2DoStep(t, H)` runs the controller at every sample instant start + k*sample_time in
//! [t, t+H) with the inputs set before the call; `voltage` is then the command of the latest
//! instant. Stepped before the plant with H = sample_time this is the paper's zero-delay loop.
#![forbid(unsafe_code)]

use fmi_export::{Causality::*, DefaultExperiment, Model, ModelError, StateFields, Var, Variability::Discrete};
use sampled_fmu::{DEFAULT_SAMPLE_TIME, SampledFmu};
use vcm_adrc::adrc::{Adrc, AdrcParams, AdrcState};
use vcm_adrc::sampling::SampledLoop;

/// The FMU's variables and the running controller.
#[derive(Debug)]
pub struct AdrcController {
    sampled: SampledLoop<Adrc>,
    params: AdrcParams,
    /// The ESO's bandwidth relative to its gains' (`AdrcParams::with_eso_bandwidth_scale`).
    eso_bandwidth_scale: f64,
}

impl AdrcController {
    fn internals(&self) -> AdrcState {
        self.sampled.controller().map_or_else(AdrcState::default, |adrc| *adrc.state())
    }

    /// The parameters the controller runs with: once initialised, the running controller's;
    /// before, what the current settings give (an ESO gain of 0 is Han's rule for
    /// `sample_time`).
    fn effective_params(&self) -> AdrcParams {
        let h = self.sampled.sample_time;
        match self.sampled.controller() {
            Some(adrc) => *adrc.params(),
            // An invalid sample time reads the 1 ms gains until fmi2ExitInitializationMode
            // reports it, rather than NaN (as the road reads 0 for an invalid profile).
            None if !(h.is_finite() && h > 0.0) => self.designed(DEFAULT_SAMPLE_TIME),
            None => self.designed(h),
        }
    }

    /// The parameters for sample time `h`: the automatic ESO gains, then the bandwidth scale.
    fn designed(&self, h: f64) -> AdrcParams {
        self.params.with_automatic_eso_gains(h).with_eso_bandwidth_scale(self.eso_bandwidth_scale)
    }
}

type V = Var<AdrcController>;

/// A real parameter of the controller, named as its field of `AdrcParams`.
macro_rules! parameter {
    ($field:ident) => {
        V::real(stringify!($field), Parameter, |s| s.params.$field).set_real(|s, v| s.params.$field = v)
    };
}

static VARIABLES: [V; 28] = [
    sampled_fmu::reference_var("body-height setpoint v0"),
    sampled_fmu::measured_displacement_var(),
    sampled_fmu::voltage_var("coil voltage command u of the latest sample, held until the next"),
    V::real("disturbance_estimate", Output, |s| s.internals().eso.z3)
        .variability(Discrete)
        .unit("m/s2")
        .describe("ESO estimate z3 of the total disturbance"),
    V::real("tracked_reference", Output, |s| s.internals().td.v1)
        .variability(Discrete)
        .unit("m")
        .describe("tracking-differentiator output v1"),
    sampled_fmu::sample_time_var("controller sample time h (the automatic ESO gains beta01..03 follow it)"),
    parameter!(r0).unit("m/s2").describe("TD speed factor (acceleration bound of the transient)"),
    parameter!(h0).unit("s").describe("TD filter factor"),
    parameter!(delta).unit("m").describe("ESO linear-zone width of fal"),
    parameter!(alpha1).unit("1").describe("ESO fal exponent in the z2 correction"),
    parameter!(alpha2).unit("1").describe("ESO fal exponent in the z3 correction"),
    parameter!(b).describe("input gain assumed by the ESO [m/(s2 V)]"),
    parameter!(beta01).describe("ESO gain on z1. 0 (default): Han's rule 1/h for sample_time; > 0: this gain"),
    parameter!(beta02)
        .describe("ESO gain on z2. 0 (default): Han's rule 1/(1.6 h^1.5) for sample_time; > 0: this gain"),
    parameter!(beta03)
        .describe("ESO gain on z3. 0 (default): Han's rule 1/(8.6 h^2.2) for sample_time; > 0: this gain"),
    parameter!(alpha11).unit("1").describe("NLSEF fal exponent on the position error (0 < alpha11 < 1)"),
    parameter!(alpha12).unit("1").describe("NLSEF fal exponent on the velocity error (> 1)"),
    parameter!(delta1).unit("m").describe("NLSEF linear-zone width of fal"),
    parameter!(beta11).describe("NLSEF gain on the position error (Table 3: 500; 1500 is the other reading)"),
    parameter!(beta12).describe("NLSEF gain on the velocity error"),
    parameter!(b0).describe("compensation gain: u = (u0 - z3)/b0 [m/(s2 V)]"),
    sampled_fmu::limit_voltage_var("saturate the command at +-voltage_limit (the ESO is fed the applied voltage)"),
    sampled_fmu::voltage_limit_var(),
    V::real("beta01_used", CalculatedParameter, |s| s.effective_params().beta01)
        .depends_on(&["sample_time", "beta01", "eso_bandwidth_scale"])
        .describe("ESO gain on z1 the controller uses (beta01, or Han's rule if beta01 = 0)"),
    V::real("beta02_used", CalculatedParameter, |s| s.effective_params().beta02)
        .depends_on(&["sample_time", "beta02", "eso_bandwidth_scale"])
        .describe("ESO gain on z2 the controller uses (beta02, or Han's rule if beta02 = 0)"),
    V::real("beta03_used", CalculatedParameter, |s| s.effective_params().beta03)
        .depends_on(&["sample_time", "beta03", "eso_bandwidth_scale"])
        .describe("ESO gain on z3 the controller uses (beta03, or Han's rule if beta03 = 0)"),
    // After the variables above, so that their value references stay.
    V::real("eso_bandwidth_scale", Parameter, |s| s.eso_bandwidth_scale)
        .set_real(|s, v| s.eso_bandwidth_scale = v)
        .unit("1")
        .describe("ESO bandwidth scale k: the gains beta01..03 times k, k^2, k^3 (1: as given or Han's rule)"),
    sampled_fmu::output_delay_var(),
];

impl Model for AdrcController {
    const MODEL_NAME: &'static str = "AdrcController";
    const DESCRIPTION: &'static str = "Han's nonlinear ADRC (tracking differentiator, extended state observer, nonlinear state-error feedback) for a voice-coil-motor active suspension, Pan, Luo, Wu, Actuators 2022, 11, 351";
    const DEFAULT_EXPERIMENT: DefaultExperiment = sampled_fmu::DEFAULT_EXPERIMENT;

    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        // Table 3; ESO gains 0 = automatic (Han's rule for whatever sample_time is set).
        let params = AdrcParams { beta01: 0.0, beta02: 0.0, beta03: 0.0, ..AdrcParams::default() };
        Self { sampled: sampled_fmu::new_loop(), params, eso_bandwidth_scale: 1.0 }
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        let k = self.eso_bandwidth_scale;
        if !(k.is_finite() && k > 0.0) {
            return Err(format!("parameter eso_bandwidth_scale = {k} is invalid: expected a finite value > 0").into());
        }
        let params = self.params;
        sampled_fmu::start(self, start_time, |voltage_limit, h| {
            let designed = params.with_automatic_eso_gains(h).with_eso_bandwidth_scale(k);
            Adrc::new(AdrcParams { voltage_limit, ..designed })
        })
    }

    sampled_fmu::slave_items!();
}

impl SampledFmu for AdrcController {
    type Controller = Adrc;

    fn sampled(&mut self) -> &mut SampledLoop<Adrc> {
        &mut self.sampled
    }

    fn sampled_ref(&self) -> &SampledLoop<Adrc> {
        &self.sampled
    }

    /// TD (v1, v2), ESO (z1, z2, z3) and the command the ESO is fed next.
    fn controller_fields(adrc: &mut Adrc, fields: &mut StateFields<'_>) {
        let s = adrc.state_mut();
        fields.real("td.v1", &mut s.td.v1);
        fields.real("td.v2", &mut s.td.v2);
        fields.real("eso.z1", &mut s.eso.z1);
        fields.real("eso.z2", &mut s.eso.z2);
        fields.real("eso.z3", &mut s.eso.z3);
        fields.real("u_prev", &mut s.u_prev);
    }
}

fmi_export::export_fmu!(AdrcController);

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh instance with `configure` applied, initialised: the parameters it runs with.
    fn initialised(configure: impl FnOnce(&mut AdrcController)) -> Result<AdrcParams, ModelError> {
        let mut fmu = AdrcController::new();
        configure(&mut fmu);
        fmu.exit_initialization(0.0)?;
        Ok(*fmu.sampled.controller().expect("started").params())
    }

    #[test]
    fn defaults_are_the_papers_parameters_bit_for_bit() {
        let fmu = AdrcController::new();
        assert_eq!((fmu.params.beta01, fmu.params.beta02, fmu.params.beta03), (0.0, 0.0, 0.0));
        assert_eq!(initialised(|_| {}), Ok(AdrcParams::for_sample_time(0.001)));
    }

    #[test]
    fn setting_only_the_sample_time_gives_hans_rule_for_it() {
        for h in [0.0005, 0.002] {
            let before = {
                let mut fmu = AdrcController::new();
                fmu.sampled.sample_time = h;
                fmu.effective_params()
            };
            let running = initialised(|fmu| fmu.sampled.sample_time = h).unwrap();
            assert_eq!(running, AdrcParams::for_sample_time(h));
            assert_eq!(before, running, "the *_used values in Initialization Mode are the ones used");
        }
    }

    #[test]
    fn an_explicit_gain_is_used_as_given_and_a_negative_one_is_refused() {
        let running = initialised(|fmu| {
            fmu.sampled.sample_time = 0.002;
            fmu.params.beta01 = 800.0;
        })
        .unwrap();
        let (_, beta02, beta03) = AdrcParams::eso_gains(0.002);
        assert_eq!((running.beta01, running.beta02, running.beta03), (800.0, beta02, beta03));
        let refused = initialised(|fmu| fmu.params.beta02 = -1.0).unwrap_err();
        assert!(refused.0.starts_with("parameter beta02 = -1 "), "{refused}");
    }

    #[test]
    fn the_eso_bandwidth_scale_multiplies_the_gains_by_its_powers() {
        assert_eq!(initialised(|fmu| fmu.eso_bandwidth_scale = 1.0), Ok(AdrcParams::for_sample_time(0.001)));
        let (beta01, beta02, beta03) = AdrcParams::eso_gains(0.001);
        let half = initialised(|fmu| fmu.eso_bandwidth_scale = 0.5).unwrap();
        assert_eq!((half.beta01, half.beta02, half.beta03), (beta01 * 0.5, beta02 * 0.25, beta03 * 0.125));
        // Given gains are scaled too, and the *_used values before initialisation say so.
        let mut fmu = AdrcController::new();
        (fmu.eso_bandwidth_scale, fmu.params.beta01) = (2.0, 300.0);
        assert_eq!(fmu.effective_params().beta01, 600.0);
        for bad in [0.0, -1.0, f64::NAN] {
            let refused = initialised(|fmu| fmu.eso_bandwidth_scale = bad).unwrap_err();
            assert!(refused.0.starts_with("parameter eso_bandwidth_scale = "), "{refused}");
        }
    }

    #[test]
    fn used_gains_are_read_only_calculated_parameters() {
        // Their values (effective_params) are checked through fmpy in tests/python.
        for (name, gain) in [("beta01_used", "beta01"), ("beta02_used", "beta02"), ("beta03_used", "beta03")] {
            let v = VARIABLES.iter().find(|v| v.name() == name).unwrap();
            assert_eq!(v.causality(), CalculatedParameter, "{name}");
            assert!(!v.is_settable() && !v.has_start(), "{name}");
            assert_eq!(v.dependencies(), ["sample_time", gain, "eso_bandwidth_scale"], "{name}");
        }
    }
}
