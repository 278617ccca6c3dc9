//! An independent classical RK4 on the plant's equations of motion, used as the high-accuracy
//! reference for the exact discretisation and for the energy balance.
#![allow(dead_code)]

use vcm_adrc::plant::{PlantInputs, PlantParams, PlantState, derivatives};

/// `y + a*k` on the state arrays.
fn axpy(y: [f64; 5], a: f64, k: [f64; 5]) -> [f64; 5] {
    core::array::from_fn(|i| y[i] + a * k[i])
}

/// One RK4 step of length `dt` with inputs given as functions of time.
pub fn rk4_step(p: &PlantParams, s: [f64; 5], t: f64, dt: f64, inputs: &dyn Fn(f64) -> PlantInputs) -> [f64; 5] {
    let f = |t: f64, s: [f64; 5]| derivatives(p, &PlantState::from_array(s), &inputs(t)).to_array();
    let k1 = f(t, s);
    let k2 = f(t + dt / 2.0, axpy(s, dt / 2.0, k1));
    let k3 = f(t + dt / 2.0, axpy(s, dt / 2.0, k2));
    let k4 = f(t + dt, axpy(s, dt, k3));
    core::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// RK4 over [t, t + span] in `n` equal steps with `inputs` held constant.
pub fn rk4_held(p: &PlantParams, s: [f64; 5], span: f64, n: usize, inputs: PlantInputs) -> [f64; 5] {
    let dt = span / n as f64;
    (0..n).fold(s, |s, k| rk4_step(p, s, k as f64 * dt, dt, &|_| inputs))
}
