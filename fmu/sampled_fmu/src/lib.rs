//! The glue both controller FMUs (`AdrcController`, `PidController`) share around their
//! algorithm: a [`SampledLoop`] stepped by `doStep`, its sample instants as Model Exchange and
//! Co-Simulation events, its clock for FMI 3.0 Scheduled Execution, and the sample count and
//! held command in the FMU state. A controller FMU implements [`SampledFmu`] and puts
//! [`slave_items!`] in its [`fmi_export::Model`] impl, which forwards the sampling methods to
//! the functions here: the sampling semantics are written once.
#![forbid(unsafe_code)]

use fmi_export::{Causality, DefaultExperiment, Model, Var, Variability};
#[doc(hidden)]
pub use fmi_export::{ModelError, SampleClock, StateFields};
use vcm_adrc::control::Controller;
use vcm_adrc::plant::ParamError;
use vcm_adrc::sampling::{LoopError, MAX_OUTPUT_DELAY, SampledLoop};

/// Both controllers' default sample time, the paper's \[s\].
pub const DEFAULT_SAMPLE_TIME: f64 = 0.001;

/// Both controllers' default experiment: one second, one step a sample.
pub const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(1.0).with_step(DEFAULT_SAMPLE_TIME);

/// A fresh loop of [`DEFAULT_SAMPLE_TIME`], unsaturated, its limit when saturated Table 1's 63.4 V.
pub fn new_loop<C: Controller>() -> SampledLoop<C> {
    SampledLoop::new(DEFAULT_SAMPLE_TIME, 63.4)
}

/// `exit_initialization`: starts the loop at `start_time` with the controller `build` makes
/// for (voltage limit, sample time); an invalid setting is the model's error.
pub fn start<F: SampledFmu>(
    fmu: &mut F,
    start_time: f64,
    build: impl FnOnce(Option<f64>, f64) -> Result<F::Controller, ParamError>,
) -> Result<(), ModelError> {
    fmu.sampled().start(start_time, build).map_err(|e| e.to_string().into())
}

/// The clock of both controllers: one tick, one sample; its interval is `sample_time`.
pub const SAMPLE_CLOCK: SampleClock = SampleClock {
    name: "sample_clock",
    description: "ticks the controller's samples: one sample per activation (Scheduled Execution); interval sample_time",
    interval: "sample_time",
};

/// A controller FMU: a sampled loop and the controller's own running state.
pub trait SampledFmu {
    type Controller: Controller;

    fn sampled(&mut self) -> &mut SampledLoop<Self::Controller>;

    fn sampled_ref(&self) -> &SampledLoop<Self::Controller>;

    /// Visits the controller's own running state (observer estimates, error sums), after the
    /// sample count and the held command this glue saves.
    fn controller_fields(controller: &mut Self::Controller, fields: &mut StateFields<'_>);
}

/// A real variable of a `F: SampledFmu` that reads and writes the loop's field `$field`.
macro_rules! loop_real {
    ($name:literal, $causality:ident, $field:ident) => {
        Var::real($name, Causality::$causality, |s: &F| s.sampled_ref().$field)
            .set_real(|s: &mut F, v| s.sampled().$field = v)
    };
}

/// The input `reference`, the loop's setpoint \[m\], described as `description`.
pub const fn reference_var<F: SampledFmu + Model>(description: &'static str) -> Var<F> {
    loop_real!("reference", Input, setpoint).unit("m").describe(description)
}

/// The input `measured_displacement`, the loop's measurement \[m\].
pub const fn measured_displacement_var<F: SampledFmu + Model>() -> Var<F> {
    loop_real!("measured_displacement", Input, measurement).unit("m").describe("measured body displacement y = x")
}

/// The output `voltage`, the held command \[V\], described as `description`.
pub const fn voltage_var<F: SampledFmu + Model>(description: &'static str) -> Var<F> {
    Var::real("voltage", Causality::Output, |s: &F| s.sampled_ref().voltage())
        .variability(Variability::Discrete)
        .unit("V")
        .describe(description)
}

/// The parameter `sample_time` \[s\], described as `description`.
pub const fn sample_time_var<F: SampledFmu + Model>(description: &'static str) -> Var<F> {
    loop_real!("sample_time", Parameter, sample_time).unit("s").describe(description)
}

/// The parameter `limit_voltage`, whether the command saturates, described as `description`.
pub const fn limit_voltage_var<F: SampledFmu + Model>(description: &'static str) -> Var<F> {
    Var::boolean("limit_voltage", Causality::Parameter, |s: &F| s.sampled_ref().limit_voltage)
        .set_boolean(|s: &mut F, v| s.sampled().limit_voltage = v)
        .describe(description)
}

/// The parameter `voltage_limit`, the saturation voltage \[V\].
pub const fn voltage_limit_var<F: SampledFmu + Model>() -> Var<F> {
    loop_real!("voltage_limit", Parameter, voltage_limit)
        .unit("V")
        .describe("saturation voltage when limit_voltage (Table 1: 63.4; bench supply: 24)")
}

/// The loop-delay parameter both controllers declare (`SampledLoop::output_delay`), its
/// declared range the library's bound.
pub const fn output_delay_var<F: SampledFmu + Model>() -> Var<F> {
    Var::integer("output_delay", Causality::Parameter, |s: &F| s.sampled_ref().output_delay)
        .set_integer(|s: &mut F, v| s.sampled().output_delay = v)
        .min(0.0)
        .max(MAX_OUTPUT_DELAY as f64)
        .describe("the loop's delay in samples: each command is written out this many sample instants after the measurement it was computed from (1: computed during the sample, output at the next instant, as on a microcontroller); the algorithm does not know it; 0: none")
}

fn model_error(e: LoopError) -> ModelError {
    e.to_string().into()
}

/// The [`fmi_export::Model`] items every sampled controller shares: `do_step`, `state_fields`,
/// Model Exchange with the sample instants as time events, and the sample clock. Use it inside
/// `impl Model for X` of an `X: SampledFmu`.
#[macro_export]
macro_rules! slave_items {
    () => {
        #[inline] // into the layer's fmi2DoStep: it is on every communication point's path
        fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), $crate::ModelError> {
            $crate::do_step(self, current_time, step)
        }

        fn state_fields(&mut self, fields: &mut $crate::StateFields<'_>) {
            $crate::state_fields(self, fields);
        }

        const MODEL_EXCHANGE: bool = true;

        fn update_discrete_states(&mut self, time: f64) -> Result<Option<f64>, $crate::ModelError> {
            $crate::update_discrete_states(self, time)
        }

        const SAMPLE_CLOCK: Option<$crate::SampleClock> = Some($crate::SAMPLE_CLOCK);

        fn tick(&mut self, _time: f64) -> Result<(), $crate::ModelError> {
            $crate::tick(self)
        }

        fn clock_interval(&self) -> f64 {
            $crate::clock_interval(self)
        }
    };
}

/// `doStep`: the sample instants in [t, t + step) with the current inputs.
#[inline] // into the layer's fmi2DoStep: it is on every communication point's path
pub fn do_step<F: SampledFmu>(fmu: &mut F, current_time: f64, step: f64) -> Result<(), ModelError> {
    fmu.sampled().advance(current_time, step).map_err(model_error)
}

/// An event at `time` (Model Exchange, or Co-Simulation in event mode): the initial event
/// takes sample 0 with the inputs set then, as the first `doStep` does; each later event at
/// start + k*sample_time takes sample k; returns the next instant. The command is held in between.
pub fn update_discrete_states<F: SampledFmu>(fmu: &mut F, time: f64) -> Result<Option<f64>, ModelError> {
    fmu.sampled().sample_until(time).map(Some).map_err(model_error)
}

/// A tick of the clock (Scheduled Execution): one sample with the current inputs.
pub fn tick<F: SampledFmu>(fmu: &mut F) -> Result<(), ModelError> {
    fmu.sampled().take_next().map_err(model_error)
}

/// The clock's interval: the sample time.
pub fn clock_interval<F: SampledFmu>(fmu: &F) -> f64 {
    fmu.sampled_ref().sample_time
}

/// Once started: the sample count and the held command, then the controller's own state.
pub fn state_fields<F: SampledFmu>(fmu: &mut F, fields: &mut StateFields<'_>) {
    let Some(running) = fmu.sampled().running_mut() else { return };
    let (samples, command) = running.progress_mut();
    fields.count("samples_taken", samples);
    fields.real("voltage", command);
    // With a loop delay, the commands computed and not yet written out (none without one: the
    // state is then what it was before the delay existed).
    let pending = running.pending_mut();
    if !pending.is_empty() {
        fields.real_array("output_delay.pending", pending);
    }
    F::controller_fields(running.controller_mut(), fields);
}
