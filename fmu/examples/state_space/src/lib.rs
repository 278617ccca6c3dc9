//! `StateSpace`, the Modelica Reference FMUs' linear time-invariant system (v0.0.41: the same
//! names, value references, start values and default experiment, `time` first at value reference
//! 0), FMI 3.0 only: its matrices and vectors are arrays whose sizes are structural parameters.
//!
//! `der(x) = A x + B u`, `y = C x + D u`, with `A` n x n, `B` n x m, `C` r x n, `D` r x m and
//! `x(0) = x0` (the Reference FMU's readme; its `model.c` starts `x` at 0 whatever `x0` says, the
//! same for the default `x0 = 0`). The importer sets `m`, `n` and `r` (0 to 5) in Configuration
//! Mode; setting one resizes the arrays it sizes to their start pattern (identity matrices,
//! `u = 1, 2, 3, ...`, zeros). Co-Simulation integrates with classic Runge-Kutta (4th order) in
//! substeps of at most 1 ms, where the Reference FMU takes forward-Euler steps of 1 ms.
#![forbid(unsafe_code)]

use fmi_export::{
    Causality::*, DefaultExperiment, Dimension, Dimension::Of, Elements, Model, ModelError, SetElements, StateFields,
    Var, Variability::Tunable,
};

/// The longest Runge-Kutta substep of Co-Simulation \[s\].
const MAX_SUBSTEP: f64 = 1e-3;

/// The most substeps one communication step may take (a step of 10,000 s).
const MAX_SUBSTEPS: f64 = 1e7;

/// The largest `m`, `n` and `r` (the Reference FMU's `M_MAX`, `N_MAX`, `R_MAX`).
const MAX_SIZE: f64 = 5.0;

/// The model's variables; every matrix row-major, `y` and `der(x)` kept current with the rest.
#[derive(Debug)]
pub struct StateSpace {
    time: f64,
    m: u64,
    n: u64,
    r: u64,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    x0: Vec<f64>,
    u: Vec<f64>,
    y: Vec<f64>,
    x: Vec<f64>,
    der_x: Vec<f64>,
}

type V = Var<StateSpace>;

/// One of the sizes `m`, `n`, `r`: a structural parameter from 0 to [`MAX_SIZE`].
const fn size(
    name: &'static str,
    get: fn(&StateSpace) -> u64,
    set: fn(&mut StateSpace, u64),
    description: &'static str,
) -> V {
    V::uint64(name, StructuralParameter, get).set_uint64(set).min(0.0).max(MAX_SIZE).describe(description)
}

/// A matrix or `x0`: a tunable array parameter of `dimensions`.
const fn tunable(
    name: &'static str,
    dimensions: &'static [Dimension],
    get: fn(&StateSpace) -> &[f64],
    set: fn(&mut StateSpace, &[f64]),
    description: &'static str,
) -> V {
    V::array(name, Parameter, dimensions, Elements::Real(get))
        .set_array(SetElements::Real(set))
        .variability(Tunable)
        .describe(description)
}

static VARIABLES: [V; 13] = [
    V::real("time", Independent, |s| s.time).describe("Simulation time"),
    size("m", |s| s.m, |s, v| s.resize(v, s.n, s.r), "Number of inputs"),
    size("n", |s| s.n, |s, v| s.resize(s.m, v, s.r), "Number of states"),
    size("r", |s| s.r, |s, v| s.resize(s.m, s.n, v), "Number of outputs"),
    tunable("A", &[Of("n"), Of("n")], |s| &s.a, |s, v| s.set(|s| &mut s.a, v), "Matrix coefficient A"),
    tunable("B", &[Of("n"), Of("m")], |s| &s.b, |s, v| s.set(|s| &mut s.b, v), "Matrix coefficient B"),
    tunable("C", &[Of("r"), Of("n")], |s| &s.c, |s, v| s.set(|s| &mut s.c, v), "Matrix coefficient C"),
    tunable("D", &[Of("r"), Of("m")], |s| &s.d, |s, v| s.set(|s| &mut s.d, v), "Matrix coefficient D"),
    tunable("x0", &[Of("n")], |s| &s.x0, |s, v| s.x0.copy_from_slice(v), "Initial state vector"),
    V::array("u", Input, &[Of("m")], Elements::Real(|s| &s.u))
        .set_array(SetElements::Real(|s, v| s.set(|s| &mut s.u, v)))
        .describe("Input vector"),
    V::array("y", Output, &[Of("r")], Elements::Real(|s| &s.y)).depends_on(&["x", "u"]).describe("Output vector"),
    V::array("x", Local, &[Of("n")], Elements::Real(|s| &s.x))
        .set_array(SetElements::Real(|s, v| s.set(|s| &mut s.x, v)))
        .describe("State vector"),
    V::array("der(x)", Local, &[Of("n")], Elements::Real(|s| &s.der_x))
        .depends_on(&["x", "u"])
        .describe("Derivative of the state vector"),
];

/// `rows` x `cols` with ones on the diagonal.
fn identity(rows: u64, cols: u64) -> Vec<f64> {
    (0..rows).flat_map(|i| (0..cols).map(move |j| if i == j { 1.0 } else { 0.0 })).collect()
}

/// `y += M v` for the row-major `M` of `y.len()` rows.
fn add_product(y: &mut [f64], matrix: &[f64], v: &[f64]) {
    if v.is_empty() {
        return;
    }
    for (yi, row) in y.iter_mut().zip(matrix.chunks_exact(v.len())) {
        *yi += row.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    }
}

impl StateSpace {
    /// Every array at its start pattern for `m` inputs, `n` states and `r` outputs.
    fn resize(&mut self, m: u64, n: u64, r: u64) {
        let zeros = |k: u64| vec![0.0; k as usize];
        (self.m, self.n, self.r) = (m, n, r);
        (self.a, self.b, self.c, self.d) = (identity(n, n), identity(n, m), identity(r, n), identity(r, m));
        self.x0 = zeros(n);
        self.u = (1..=m).map(|i| i as f64).collect();
        self.x = zeros(n);
        self.update();
    }

    /// Writes `values` into the array `field` picks (the layer checked their count), then
    /// brings `y` and `der(x)` up to date.
    fn set(&mut self, field: fn(&mut Self) -> &mut Vec<f64>, values: &[f64]) {
        field(self).copy_from_slice(values);
        self.update();
    }

    /// `der(x) = A x + B u`.
    fn rate(&self, x: &[f64]) -> Vec<f64> {
        let mut dx = vec![0.0; x.len()];
        add_product(&mut dx, &self.a, x);
        add_product(&mut dx, &self.b, &self.u);
        dx
    }

    /// `y = C x + D u` and `der(x)` from the current `x` and `u`.
    fn update(&mut self) {
        self.der_x = self.rate(&self.x);
        let mut y = vec![0.0; self.r as usize];
        add_product(&mut y, &self.c, &self.x);
        add_product(&mut y, &self.d, &self.u);
        self.y = y;
    }

    fn rk4(&self, x: &[f64], h: f64) -> Vec<f64> {
        let add = |k: &[f64], c: f64| -> Vec<f64> { x.iter().zip(k).map(|(x, k)| x + c * k).collect() };
        let k1 = self.rate(x);
        let k2 = self.rate(&add(&k1, h / 2.0));
        let k3 = self.rate(&add(&k2, h / 2.0));
        let k4 = self.rate(&add(&k3, h));
        x.iter().enumerate().map(|(i, x)| x + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])).collect()
    }
}

impl Model for StateSpace {
    const MODEL_NAME: &'static str = "StateSpace";
    const DESCRIPTION: &'static str = "This model implements a linear time-invariant (LTI) system";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(10.0);
    const VARIABLES: &'static [Var<Self>] = &VARIABLES;
    /// Its inputs and states are arrays, which FMI 2.0 has not.
    const FMI2: bool = false;

    fn new() -> Self {
        let mut model = Self {
            time: 0.0,
            m: 0,
            n: 0,
            r: 0,
            a: Vec::new(),
            b: Vec::new(),
            c: Vec::new(),
            d: Vec::new(),
            x0: Vec::new(),
            u: Vec::new(),
            y: Vec::new(),
            x: Vec::new(),
            der_x: Vec::new(),
        };
        model.resize(3, 3, 3);
        model
    }

    fn enter_initialization(&mut self, start_time: f64) {
        self.time = start_time;
    }

    /// `x(0) = x0`, with `x0` as the importer left it.
    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.x.clone_from(&self.x0);
        self.update();
        Ok(())
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        let substeps = (step / MAX_SUBSTEP).ceil().max(1.0);
        if substeps > MAX_SUBSTEPS {
            return Err(format!("a step of {step} s would take more than {MAX_SUBSTEPS} substeps of 1 ms").into());
        }
        for _ in 0..substeps as u64 {
            self.x = self.rk4(&self.x, step / substeps);
        }
        self.time = current_time + step;
        self.update();
        Ok(())
    }

    /// The sizes, matrices, `x0` and `u` are saved as settable variables (the sizes first, so
    /// the arrays are restored at their sizes); `time` and `x` are the state.
    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        fields.real("time", &mut self.time);
        fields.real_array("x", &mut self.x);
        self.update();
    }

    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[("x", "der(x)")];

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }
}

fmi_export::export_fmu!(StateSpace);

#[cfg(test)]
mod tests {
    use super::*;

    /// With the start values (identity matrices, `x(0) = 0`, `u = (1, 2, 3)`) the solution is
    /// `x_i = u_i (e^t - 1)`, `y = x + u = u e^t`: RK4 with 1 ms substeps within 1e-12 of it.
    #[test]
    fn co_simulation_follows_the_exponential() {
        let mut model = StateSpace::new();
        model.exit_initialization(0.0).unwrap();
        for k in 0..100 {
            model.do_step(f64::from(k) * 0.01, 0.01).unwrap();
        }
        for (i, y) in model.y.iter().enumerate() {
            let exact = (i + 1) as f64 * 1f64.exp();
            assert!((y - exact).abs() < 1e-12 * exact, "y[{i}] = {y}, exact {exact}");
        }
    }

    /// A non-square system: `B` is n x m, `C` r x n, `D` r x m, in row-major order.
    #[test]
    fn the_products_follow_the_dimensions() {
        let mut model = StateSpace::new();
        model.resize(1, 2, 3);
        model.x = vec![1.0, 2.0];
        model.b = vec![5.0, 7.0];
        model.c = vec![1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        model.d = vec![0.0, 0.0, 10.0];
        model.update();
        assert_eq!(model.u, [1.0]);
        assert_eq!(model.der_x, [1.0 + 5.0, 2.0 + 7.0]);
        assert_eq!(model.y, [1.0, 2.0, 3.0 + 10.0]);
    }
}
