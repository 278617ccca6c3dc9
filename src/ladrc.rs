//! Linear ADRC with Gao's bandwidth parameterisation: a third-order linear ESO whose discrete
//! poles sit exactly at `exp(-omega_o*h)`, and a PD law on the estimates.
//!
//! The observer is the "current estimator" of Miklosovic, Radke and Gao (2006): the chain of
//! integrators `z1' = z2, z2' = z3 + b0*u, z3' = 0` is discretised exactly under a zero-order
//! hold (`Phi`, `Gamma`), predicted with the previous command and corrected with the current
//! measurement, so the estimate at t_k already uses y_k:
//!
//! ```text
//! zp = Phi*z + Gamma*u_prev;  z = zp + L*(y - zp1)
//! L  = [1 - beta^3, 3/(2h)*(1 - beta)^2*(1 + beta), (1 - beta)^3/h^2],  beta = exp(-omega_o*h)
//! u  = (omega_c^2*(r - z1) - 2*omega_c*z2 - z3)/b0
//! ```

use crate::control::{Controller, saturate};
use crate::math::{exp, powi};
use crate::plant::{ParamError, PlantParams, require_positive};

/// Gao's three tuning knobs plus the optional saturation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LadrcParams {
    /// Input gain b0 \[m/(s2 V)\].
    pub b0: f64,
    /// Controller bandwidth omega_c \[rad/s\].
    pub omega_c: f64,
    /// Observer bandwidth omega_o \[rad/s\].
    pub omega_o: f64,
    /// Saturation of the voltage command \[V\], `None` for unsaturated.
    pub voltage_limit: Option<f64>,
}

impl LadrcParams {
    /// Our defaults (not from the paper): b0 from the plant's static voltage-to-acceleration
    /// gain kF/(Ra*mb), omega_c = 20 rad/s and the usual omega_o = 5*omega_c.
    pub fn for_plant(plant: &PlantParams) -> Self {
        Self {
            b0: plant.force_constant / (plant.coil_resistance * plant.body_mass),
            omega_c: 20.0,
            omega_o: 100.0,
            voltage_limit: None,
        }
    }

    /// Rejects non-positive or non-finite values.
    pub fn validate(&self) -> Result<(), ParamError> {
        require_positive("b0", self.b0)?;
        require_positive("omega_c", self.omega_c)?;
        require_positive("omega_o", self.omega_o)?;
        if let Some(limit) = self.voltage_limit {
            require_positive("voltage_limit", limit)?;
        }
        Ok(())
    }
}

impl Default for LadrcParams {
    fn default() -> Self {
        Self::for_plant(&PlantParams::default())
    }
}

/// Linear ADRC; estimates and the last command start at zero.
#[derive(Clone, Debug)]
pub struct Ladrc {
    params: LadrcParams,
    z: [f64; 3],
    u_prev: f64,
}

impl Ladrc {
    /// A controller at rest; rejects invalid parameters.
    pub fn new(params: LadrcParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { params, z: [0.0; 3], u_prev: 0.0 })
    }

    /// The estimates `[z1, z2, z3]`: output, its rate and the total disturbance.
    pub fn estimates(&self) -> [f64; 3] {
        self.z
    }
}

impl Controller for Ladrc {
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64 {
        let p = &self.params;
        let [z1, z2, z3] = self.z;
        let bu = p.b0 * self.u_prev;
        let predicted = [z1 + h * z2 + 0.5 * h * h * (z3 + bu), z2 + h * (z3 + bu), z3];
        let beta = exp(-p.omega_o * h);
        let gains = [1.0 - powi(beta, 3), 1.5 / h * powi(1.0 - beta, 2) * (1.0 + beta), powi(1.0 - beta, 3) / (h * h)];
        let innovation = measurement - predicted[0];
        for i in 0..3 {
            self.z[i] = predicted[i] + gains[i] * innovation;
        }
        let [z1, z2, z3] = self.z;
        let u0 = p.omega_c * p.omega_c * (setpoint - z1) - 2.0 * p.omega_c * z2;
        let u = saturate((u0 - z3) / p.b0, p.voltage_limit);
        self.u_prev = u;
        u
    }

    fn reset(&mut self) {
        self.z = [0.0; 3];
        self.u_prev = 0.0;
    }
}
