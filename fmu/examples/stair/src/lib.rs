//! `Stair`, the Modelica Reference FMUs' counter of seconds (v0.0.41: the same names, value
//! references, start value and default experiment, `time` first at value reference 0): `counter`
//! starts at 1 and goes up by one at every whole second, time events; at 10 (t = 9 s) the model
//! ends the simulation itself.
#![forbid(unsafe_code)]

use fmi_export::{
    Causality::*, DefaultExperiment, Initial::Exact, Model, ModelError, StateFields, Var, Variability::Discrete,
};

/// The counter's last value: reaching it ends the simulation.
const LAST: i32 = 10;

/// The model's variables and its next time event.
#[derive(Debug)]
pub struct Stair {
    time: f64,
    counter: i32,
    next_event: f64,
}

type V = Var<Stair>;

static VARIABLES: [V; 2] = [
    V::real("time", Independent, |s| s.time).describe("Simulation time"),
    V::integer("counter", Output, |s| s.counter)
        .set_integer(|s, v| s.counter = v)
        .variability(Discrete)
        .initial(Exact)
        .max(LAST as f64)
        .describe("counts the seconds"),
];

impl Stair {
    /// Counts every whole second up to `time` not counted yet (a time within 1e-9 s of one is
    /// at it: a master's steps of 0.2 s reach 1 s to rounding).
    fn count_to(&mut self, time: f64) -> Result<(), ModelError> {
        while time + 1e-9 * time.abs().max(1.0) >= self.next_event {
            if self.counter >= LAST {
                return Err(format!("counter cannot be incremented beyond {LAST} (t = {time})").into());
            }
            self.counter += 1;
            self.next_event += 1.0;
        }
        Ok(())
    }
}

impl Model for Stair {
    const MODEL_NAME: &'static str = "Stair";
    const DESCRIPTION: &'static str = "This model generates a stair signal using time events";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(10.0).with_step(0.2);
    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        Self { time: 0.0, counter: 1, next_event: 1.0 }
    }

    fn enter_initialization(&mut self, start_time: f64) {
        self.time = start_time;
    }

    /// Nothing but time passes between events: the layer calls `update_discrete_states` at
    /// each second ([`Model::CO_SIMULATION_TIME_EVENTS`]).
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        self.time = current_time + step;
        Ok(())
    }

    const CO_SIMULATION_TIME_EVENTS: bool = true;

    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        fields.real("time", &mut self.time);
        fields.integer("counter", &mut self.counter);
        fields.real("next_event", &mut self.next_event);
    }

    fn terminated(&self) -> bool {
        self.counter >= LAST
    }

    const MODEL_EXCHANGE: bool = true;

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// The seconds due at `time`, in every interface (the initial event at the start counts
    /// nothing).
    fn update_discrete_states(&mut self, time: f64) -> Result<Option<f64>, ModelError> {
        self.count_to(time)?;
        Ok(Some(self.next_event))
    }
}

fmi_export::export_fmu!(Stair);
