//! `Dahlquist`, the Modelica Reference FMUs' test equation `x' = -k x` (v0.0.41: the same
//! names, value references, start values and default experiment; `time` declared first, at
//! value reference 0 in both standards). Co-Simulation steps with the exact solution
//! `x(t + h) = x(t) exp(-k h)`, where the Reference FMU takes forward-Euler steps of 0.1 s.
#![forbid(unsafe_code)]

use fmi_export::{Causality::*, DefaultExperiment, Initial::Exact, Model, ModelError, StateFields, Var};

/// The model's variables.
#[derive(Debug)]
pub struct Dahlquist {
    time: f64,
    x: f64,
    k: f64,
}

type V = Var<Dahlquist>;

static VARIABLES: [V; 4] = [
    V::real("time", Independent, |s| s.time).describe("Simulation time"),
    V::real("x", Output, |s| s.x).initial(Exact).set_real(|s, v| s.x = v).describe("the only state"),
    V::real("der(x)", Local, |s| -s.k * s.x).depends_on(&["x"]),
    V::real("k", Parameter, |s| s.k).set_real(|s, v| s.k = v),
];

impl Model for Dahlquist {
    const MODEL_NAME: &'static str = "Dahlquist";
    const DESCRIPTION: &'static str = "This model implements the Dahlquist test equation.";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(10.0).with_step(0.1);
    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        Self { time: 0.0, x: 1.0, k: 1.0 }
    }

    fn enter_initialization(&mut self, start_time: f64) {
        self.time = start_time;
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        self.x *= (-self.k * step).exp();
        self.time = current_time + step;
        Ok(())
    }

    /// `x` is saved as a settable variable (its initial value may be set); `time` is not.
    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        fields.real("time", &mut self.time);
    }

    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[("x", "der(x)")];

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }
}

fmi_export::export_fmu!(Dahlquist);
