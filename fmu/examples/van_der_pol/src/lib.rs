//! `VanDerPol`, the Modelica Reference FMUs' van der Pol oscillator (v0.0.41: the same names,
//! value references, start values and default experiment, `time` first at value reference 0):
//! `x0' = x1`, `x1' = mu (1 - x0^2) x1 - x0`, with the Jacobian as directional derivatives.
//! Co-Simulation integrates with classic Runge-Kutta (4th order) in substeps of at most 1 ms,
//! where the Reference FMU takes forward-Euler steps of 10 ms.
#![forbid(unsafe_code)]

use fmi_export::{Causality::*, DefaultExperiment, Initial::Exact, Model, ModelError, StateFields, Var};

/// The longest Runge-Kutta substep of Co-Simulation \[s\].
const MAX_SUBSTEP: f64 = 1e-3;

/// The most substeps one communication step may take (a step of 10,000 s).
const MAX_SUBSTEPS: f64 = 1e7;

/// The model's variables.
#[derive(Debug)]
pub struct VanDerPol {
    time: f64,
    x: [f64; 2],
    mu: f64,
}

type V = Var<VanDerPol>;

static VARIABLES: [V; 6] = [
    V::real("time", Independent, |s| s.time).describe("Simulation time"),
    V::real("x0", Output, |s| s.x[0]).initial(Exact).set_real(|s, v| s.x[0] = v).describe("the first state"),
    V::real("der(x0)", Local, |s| s.rate(s.x)[0]).depends_on(&["x1"]),
    V::real("x1", Output, |s| s.x[1]).initial(Exact).set_real(|s, v| s.x[1] = v).describe("the second state"),
    V::real("der(x1)", Local, |s| s.rate(s.x)[1]).depends_on(&["x0", "x1"]),
    V::real("mu", Parameter, |s| s.mu).set_real(|s, v| s.mu = v),
];

impl VanDerPol {
    fn rate(&self, [x0, x1]: [f64; 2]) -> [f64; 2] {
        [x1, self.mu * (1.0 - x0 * x0) * x1 - x0]
    }

    fn rk4(&self, x: [f64; 2], h: f64) -> [f64; 2] {
        let add = |x: [f64; 2], k: [f64; 2], c: f64| [x[0] + c * k[0], x[1] + c * k[1]];
        let k1 = self.rate(x);
        let k2 = self.rate(add(x, k1, h / 2.0));
        let k3 = self.rate(add(x, k2, h / 2.0));
        let k4 = self.rate(add(x, k3, h));
        let k = [0, 1].map(|i| k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        add(x, k, h / 6.0)
    }
}

impl Model for VanDerPol {
    const MODEL_NAME: &'static str = "VanDerPol";
    const DESCRIPTION: &'static str = "This model implements the van der Pol oscillator";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(20.0).with_step(1e-2);
    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        Self { time: 0.0, x: [2.0, 0.0], mu: 1.0 }
    }

    fn enter_initialization(&mut self, start_time: f64) {
        self.time = start_time;
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        let n = (step / MAX_SUBSTEP).ceil().max(1.0);
        if n > MAX_SUBSTEPS {
            return Err(format!("a step of {step} s would take more than {MAX_SUBSTEPS} substeps of 1 ms").into());
        }
        for _ in 0..n as u64 {
            self.x = self.rk4(self.x, step / n);
        }
        self.time = current_time + step;
        Ok(())
    }

    /// `x0`, `x1` and `mu` are saved as settable variables; `time` is not.
    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        fields.real("time", &mut self.time);
    }

    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[("x0", "der(x0)"), ("x1", "der(x1)")];

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;

    /// d(der(x0), der(x1)) / d(x0, x1), by index in the table (= value reference).
    fn partial_derivative(&self, unknown: u32, known: u32) -> Option<f64> {
        let [x0, x1] = self.x;
        match (unknown, known) {
            (2, 1) => Some(0.0),
            (2, 3) => Some(1.0),
            (4, 1) => Some(-2.0 * self.mu * x0 * x1 - 1.0),
            (4, 3) => Some(self.mu * (1.0 - x0 * x0)),
            _ => None,
        }
    }
}

fmi_export::export_fmu!(VanDerPol);

#[cfg(test)]
mod tests {
    use super::*;

    /// The partial derivatives against central differences of the rates.
    #[test]
    fn the_jacobian_is_the_rates_derivative() {
        let model = VanDerPol { time: 0.0, x: [1.3, -0.4], mu: 1.7 };
        let d = 1e-6;
        for (column, known) in [(0, 1), (1, 3)] {
            let (mut up, mut down) = (model.x, model.x);
            up[column] += d;
            down[column] -= d;
            for (row, unknown) in [(0, 2), (1, 4)] {
                let numeric = (model.rate(up)[row] - model.rate(down)[row]) / (2.0 * d);
                let exact = model.partial_derivative(unknown, known).unwrap();
                assert!((numeric - exact).abs() < 1e-8, "d{unknown}/d{known}: {numeric} vs {exact}");
            }
        }
    }

    /// RK4 is 4th order: halving the substep divides the error after 1 s by about 16.
    #[test]
    fn runge_kutta_converges_at_fourth_order() {
        let run = |h: f64| {
            let mut m = VanDerPol::new();
            for _ in 0..(1.0 / h).round() as u64 {
                m.x = m.rk4(m.x, h);
            }
            m.x[0]
        };
        let reference = run(1e-4);
        let (coarse, fine) = (run(0.04) - reference, run(0.02) - reference);
        let order = (coarse / fine).abs().log2();
        assert!((order - 4.0).abs() < 0.2, "observed order {order}");
    }
}
