//! What an FMU crate implements: the [`Model`] trait.

use std::fmt;

use crate::calls::Standard;
use crate::fmu_state::StateFields;
use crate::var::Var;

/// `<DefaultExperiment>` of the model description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`, in seconds.
    pub start_time: f64,
    /// `stopTime`, in seconds.
    pub stop_time: f64,
    /// `stepSize`: the communication step an importer uses by default, in seconds (none: the
    /// importer chooses).
    pub step_size: Option<f64>,
    /// `tolerance`, the default relative tolerance of an integrator; `None` leaves it out.
    pub tolerance: Option<f64>,
}

impl DefaultExperiment {
    /// From time 0 to `stop_time`, the importer choosing the step and the tolerance.
    pub const fn until(stop_time: f64) -> Self {
        Self { start_time: 0.0, stop_time, step_size: None, tolerance: None }
    }

    /// With the communication step `step_size`.
    pub const fn with_step(self, step_size: f64) -> Self {
        Self { step_size: Some(step_size), ..self }
    }
}

/// The clock of [`Model::SAMPLE_CLOCK`]: a `<Clock>` of the FMI 3.0 model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleClock {
    /// The clock variable's name (it is not in the variable table: the layer declares it).
    pub name: &'static str,
    /// Its `description`.
    pub description: &'static str,
    /// The parameter (a Float64 of the variable table, in seconds) whose value is the interval.
    pub interval: &'static str,
}

/// An error reported by the model; the instance logs it, returns `fmi2Error` and enters state Error.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError(pub String);

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

impl From<String> for ModelError {
    fn from(s: String) -> Self {
        Self(s)
    }
}

impl From<&str> for ModelError {
    fn from(s: &str) -> Self {
        Self(s.to_owned())
    }
}

/// A model: Co-Simulation always; Model Exchange and FMI 3.0 Scheduled Execution if it opts in.
/// Its variable table and `new()` define the whole FMI interface.
pub trait Model: Sized + Send + 'static {
    /// `modelName` and `modelIdentifier` (= FMU file stem and shared-library name).
    const MODEL_NAME: &'static str;
    /// The model description's `description`.
    const DESCRIPTION: &'static str;
    /// The model description's `<DefaultExperiment>`.
    const DEFAULT_EXPERIMENT: DefaultExperiment;
    /// `canHandleVariableCommunicationStepSize`, written to the XML only: the layer accepts
    /// any step size > 0 either way.
    const CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE: bool = true;

    /// Whether the FMU also exists as FMI 2.0 (an FMI 2.0 description, `fmi2Instantiate`): not for
    /// a model FMI 2.0 cannot describe, one whose states or inputs are arrays. Then
    /// `fmi2Instantiate` refuses and the tools package the FMI 3.0 FMU alone.
    const FMI2: bool = true;

    /// The variables; a variable's value reference is its index here. A constant (usually
    /// `&VARIABLES`, a `static` table), so that the hot path can read an accessor at compile time.
    const VARIABLES: &'static [Var<Self>];

    /// A fresh instance; its field values are the start values written to the XML.
    fn new() -> Self;

    /// Called by `fmi2EnterInitializationMode` (`fmi3EnterInitializationMode`) with the
    /// experiment's start time; the importer may set further values until
    /// [`Model::exit_initialization`]. Outputs read in Initialization Mode may depend on it.
    fn enter_initialization(&mut self, _start_time: f64) {}

    /// Called by `fmi2ExitInitializationMode` after parameters and inputs were set:
    /// validate parameters, build the model. By default nothing to check.
    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// Advances from `current_time` by `step` (> 0); inputs were set before the call.
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError>;

    /// Names every field of the model's state that running changes (integrator states, observer
    /// estimates, counters, the held command), for `fmi2GetFMUstate`, `fmi2SetFMUstate` and
    /// their serialization. The layer itself saves the settable variables (parameters, inputs),
    /// the FMI state and the time; on restore it builds a fresh slave, sets those, replays
    /// `enter_initialization`/`exit_initialization` as far as the saved instance had got, and
    /// then calls this to write the fields back. So caches and anything derived from the
    /// parameters must not be visited: they are rebuilt. The same code saves and restores, so
    /// visit the same fields in the same situations.
    fn state_fields(&mut self, fields: &mut StateFields<'_>);

    // --- Model Exchange (optional): the same model under the importer's own solver. ---

    /// Whether the FMU also offers Model Exchange: `<ModelExchange>` in the model description and
    /// `fmuType = fmi2ModelExchange` at `fmi2Instantiate`.
    const MODEL_EXCHANGE: bool = false;

    /// The continuous states, in state-vector order, as (state variable, its derivative variable)
    /// names of the variable table. The derivative variables are written with `derivative=` and
    /// listed in `<Derivatives>`.
    const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[];

    /// The event indicators, as names of continuous Real variables of the table (locals or
    /// outputs) whose values they are: `numberOfEventIndicators` in FMI 2.0, `<EventIndicator>`
    /// in FMI 3.0. An event where one changes domain (> 0 or <= 0); the model then switches its
    /// modes in [`Model::settle_modes`].
    const EVENT_INDICATORS: &'static [&'static str] = &[];

    /// Model Exchange: the time the equations are evaluated at (`fmi2SetTime`; the start time at
    /// `fmi2ExitInitializationMode`).
    fn set_time(&mut self, _time: f64) {}

    /// Model Exchange: the number of continuous states now (`fmi3GetNumberOfContinuousStates`,
    /// the length of every state vector). By default one per scalar state of
    /// [`Model::CONTINUOUS_STATES`] and an array state's element count, which its structural
    /// parameters set.
    fn continuous_state_count(&self) -> usize {
        if !const { crate::var::states_have_arrays(Self::VARIABLES, Self::CONTINUOUS_STATES) } {
            return Self::CONTINUOUS_STATES.len();
        }
        let slots = const { crate::var::state_slots(Self::VARIABLES, Self::CONTINUOUS_STATES, false) };
        let count = |&slot: &usize| Self::VARIABLES[slot].element_count(Self::VARIABLES, self).unwrap_or(0);
        slots[..Self::CONTINUOUS_STATES.len()].iter().map(count).sum()
    }

    /// Model Exchange: the state vector, in the order of [`Model::CONTINUOUS_STATES`] (an array
    /// state's elements in row-major order). By default the state variables' getters.
    fn continuous_states(&self, x: &mut [f64]) {
        let slots = const { crate::var::state_slots(Self::VARIABLES, Self::CONTINUOUS_STATES, false) };
        if const { crate::var::states_have_arrays(Self::VARIABLES, Self::CONTINUOUS_STATES) } {
            return crate::var::read_states(Self::VARIABLES, &slots[..Self::CONTINUOUS_STATES.len()], self, x);
        }
        for (x, &slot) in x.iter_mut().zip(&slots) {
            *x = Self::VARIABLES[slot].real_value(self);
        }
    }

    /// Model Exchange: sets the state vector (finite values, checked by the layer). By default
    /// through the state variables' setters: a model that keeps this default must give every
    /// state one, or it does not compile:
    ///
    /// ```compile_fail,E0080
    /// use fmi_export::{Causality::*, DefaultExperiment, Model, ModelError, StateFields, Var};
    /// struct Lag { y: f64 }
    /// static VARS: [Var<Lag>; 2] = [
    ///     Var::real("y", Output, |s: &Lag| s.y), // no setter
    ///     Var::real("der_y", Local, |s: &Lag| -s.y).depends_on(&["y"]),
    /// ];
    /// impl Model for Lag {
    ///     const MODEL_NAME: &'static str = "Lag";
    ///     const DESCRIPTION: &'static str = "y' = -y";
    ///     const DEFAULT_EXPERIMENT: DefaultExperiment =
    ///         DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: Some(0.1), tolerance: None };
    ///     const VARIABLES: &'static [Var<Self>] = &VARS;
    ///     const MODEL_EXCHANGE: bool = true;
    ///     const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[("y", "der_y")];
    ///     fn new() -> Self { Lag { y: 1.0 } }
    ///     fn do_step(&mut self, _: f64, h: f64) -> Result<(), ModelError> { self.y *= (-h).exp(); Ok(()) }
    ///     fn state_fields(&mut self, fields: &mut StateFields<'_>) { fields.real("y", &mut self.y); }
    /// }
    /// Lag::new().set_continuous_states(&[2.0]); // error: "a continuous state has no Real setter"
    /// ```
    fn set_continuous_states(&mut self, x: &[f64]) {
        const {
            assert!(
                crate::var::states_settable(Self::VARIABLES, Self::CONTINUOUS_STATES),
                "a continuous state has no Real setter in the table: give it one, or implement Model::set_continuous_states"
            )
        };
        let slots = const { crate::var::state_slots(Self::VARIABLES, Self::CONTINUOUS_STATES, false) };
        if const { crate::var::states_have_arrays(Self::VARIABLES, Self::CONTINUOUS_STATES) } {
            return crate::var::write_states(Self::VARIABLES, &slots[..Self::CONTINUOUS_STATES.len()], self, x);
        }
        for (&x, &slot) in x.iter().zip(&slots) {
            Self::VARIABLES[slot].set_real_value(self, x);
        }
    }

    /// Model Exchange: dx/dt at the current time, states and inputs. By default the state
    /// derivative variables' getters.
    fn derivatives(&self, dx: &mut [f64]) {
        let slots = const { crate::var::state_slots(Self::VARIABLES, Self::CONTINUOUS_STATES, true) };
        if const { crate::var::states_have_arrays(Self::VARIABLES, Self::CONTINUOUS_STATES) } {
            return crate::var::read_states(Self::VARIABLES, &slots[..Self::CONTINUOUS_STATES.len()], self, dx);
        }
        for (dx, &slot) in dx.iter_mut().zip(&slots) {
            *dx = Self::VARIABLES[slot].real_value(self);
        }
    }

    /// Model Exchange: a typical magnitude of each state, for the solver's error control.
    fn nominals(&self, x: &mut [f64]) {
        x.fill(1.0);
    }

    /// Event Mode at `time` (the initial event after initialization, a time event, a state
    /// event): updates the discrete states with the current inputs and returns the next time
    /// event, if there is one. Model Exchange, and FMI 3.0 Co-Simulation with event mode, where
    /// `fmi3DoStep` also calls it (between [`Model::do_step`]s) at each time event inside a step.
    fn update_discrete_states(&mut self, _time: f64) -> Result<Option<f64>, ModelError> {
        Ok(None)
    }

    /// Whether the layer handles the model's time events in Co-Simulation without event mode
    /// too (FMI 2.0's, and FMI 3.0's without `eventModeUsed`), as it does with event mode: it
    /// asks for the first event at the start, steps the model to each event inside a step and
    /// calls [`Model::update_discrete_states`] there and at the step's end, so that `do_step`
    /// only integrates and a step with event mode ends before the event's update, as FMI 3.0
    /// asks. Then `update_discrete_states` must act only on the events due at `time`: it is
    /// also called where none is (after an FMI 2.0 state is restored, to learn the next one).
    /// Off by default: a model that samples inside `do_step` (the controllers here) keeps doing so.
    const CO_SIMULATION_TIME_EVENTS: bool = false;

    /// Event Mode, after [`Model::update_discrete_states`] in `fmi2NewDiscreteStates`
    /// (`fmi3UpdateDiscreteStates`; not inside `fmi3DoStep`): switches the
    /// model's modes to those its states and inputs now imply (a state event: an event indicator
    /// changed domain). True if that changed a continuous state (the importer then reads them
    /// again: `valuesOfContinuousStatesChanged`).
    fn settle_modes(&mut self) -> Result<bool, ModelError> {
        Ok(false)
    }

    /// Whether the model has ended the simulation itself (a counter at its last value, a
    /// process finished), asked after every step and event. Co-Simulation: FMI 2.0's
    /// `fmi2DoStep` then returns `fmi2Discard` (the instance in state StepFailed, where the
    /// importer may read the results and terminate) and `fmi2GetBooleanStatus(fmi2Terminated)`
    /// is true; FMI 3.0's `fmi3DoStep` sets `terminateSimulation`. Model Exchange (and FMI 3.0
    /// Co-Simulation in Event Mode): `terminateSimulation` of the event update and of
    /// `CompletedIntegratorStep`.
    fn terminated(&self) -> bool {
        false
    }

    // --- FMI 3.0 Scheduled Execution (optional): the importer's clock ticks the model. ---

    /// A periodic input clock whose every tick runs the model's one partition
    /// ([`Model::tick`]): the FMU then also offers FMI 3.0 Scheduled Execution. Its interval is
    /// the value of a parameter, so it is fixed at initialization (`intervalVariability="fixed"`).
    const SAMPLE_CLOCK: Option<SampleClock> = None;

    /// Scheduled Execution: the clock ticked at `time` (the importer's `activationTime`): run the
    /// partition once with the current inputs.
    fn tick(&mut self, _time: f64) -> Result<(), ModelError> {
        Err("this model has no clock".into())
    }

    /// Scheduled Execution: the clock's interval now (after initialization: the one it runs at).
    fn clock_interval(&self) -> f64 {
        f64::NAN
    }

    // --- Directional derivatives (optional, both interfaces). ---

    /// Whether [`Model::partial_derivative`] is implemented (`providesDirectionalDerivative`).
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;

    /// The partial derivative of variable `unknown` (an output, or a state derivative in Model
    /// Exchange) with respect to `known` (an input, or a continuous state in Model Exchange), by
    /// value reference, at the current point; `None` if `unknown` or `known` is not one.
    fn partial_derivative(&self, _unknown: u32, _known: u32) -> Option<f64> {
        None
    }
}

/// The GUID: an FNV-1a 128-bit hash of the model name and every variable's interface
/// attributes, so binary and XML agree by construction and any interface change changes it.
pub fn guid<S: Model>() -> String {
    interface_hash::<S>(String::from(S::MODEL_NAME), Standard::Fmi2)
}

/// The FMI 3.0 `instantiationToken`: the GUID's hash over the same interface, with the
/// standard in front, so it differs from the FMI 2.0 GUID (an FMI 2.0 state or instance is never
/// mistaken for an FMI 3.0 one) and changes with any interface change as the GUID does (its
/// value references are FMI 3.0's: the index plus one).
pub fn instantiation_token<S: Model>() -> String {
    interface_hash::<S>(format!("FMI 3.0\n{}", S::MODEL_NAME), Standard::Fmi3)
}

/// The `instantiationToken` of the FMI 3.0 description that adds Scheduled Execution and the
/// clock ([`crate::Fmi3Variant::Scheduled`]): another hash, so that the binary knows which
/// description its importer read and offers Scheduled Execution only to the one that declares
/// it. Both are the same model: their FMU states are interchangeable (they carry
/// [`instantiation_token`]).
pub fn scheduled_instantiation_token<S: Model>() -> String {
    interface_hash::<S>(format!("FMI 3.0 Scheduled Execution\n{}", S::MODEL_NAME), Standard::Fmi3)
}

fn interface_hash<S: Model>(mut text: String, standard: Standard) -> String {
    for (index, v) in S::VARIABLES.iter().enumerate() {
        text.push_str(&format!(
            "\n{}:{}:{}:{}:{}:{}",
            standard.value_reference(index as u32, crate::var::declares_time(S::VARIABLES)),
            v.name(),
            v.var_type().as_str(),
            v.causality().as_str(),
            v.get_variability().as_str(),
            v.get_unit().unwrap_or(""),
        ));
    }
    let h = fnv1a_128(text.as_bytes()).to_be_bytes();
    let hex = |r: std::ops::Range<usize>| h[r].iter().map(|b| format!("{b:02x}")).collect::<String>();
    format!("{{{}-{}-{}-{}-{}}}", hex(0..4), hex(4..6), hex(6..8), hex(8..10), hex(10..16))
}

fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013b;
    bytes.iter().fold(OFFSET, |h, &b| (h ^ u128::from(b)).wrapping_mul(PRIME))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_128_matches_reference_vectors() {
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }
}
