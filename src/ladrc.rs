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
use crate::math::{Real, exp, powi};
use crate::plant::{ParamError, PlantParams, require_positive, require_voltage_limit};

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
        require_voltage_limit(self.voltage_limit)
    }
}

impl Default for LadrcParams {
    fn default() -> Self {
        Self::for_plant(&PlantParams::default())
    }
}

/// Linear ADRC; estimates and the last command start at zero.
///
/// `F` is the float type it computes in (`f64` by default; [`Ladrc::with_precision`] for
/// another).
#[derive(Clone, Debug)]
pub struct Ladrc<F = f64> {
    params: LadrcParams,
    /// b0, omega_c and the limit rounded to `F` once.
    b0: F,
    omega_c: F,
    voltage_limit: Option<F>,
    z: [F; 3],
    u_prev: F,
    /// The observer gains and the sample time they are for (NaN before the first sample):
    /// recomputed only when `h` changes, as a firmware tabulates them (on a Cortex-M4F their
    /// f64 `exp` is most of a sample's cost).
    gains: (F, [F; 3]),
}

impl Ladrc {
    /// A controller at rest, in `f64`; rejects invalid parameters.
    pub fn new(params: LadrcParams) -> Result<Self, ParamError> {
        Self::with_precision(params)
    }
}

impl<F: Real> Ladrc<F> {
    /// A controller at rest computing in `F` (`Ladrc::<f32>::with_precision(params)`); the
    /// parameters validated in `f64` and rounded to `F` once.
    pub fn with_precision(params: LadrcParams) -> Result<Self, ParamError> {
        params.validate()?;
        let f = F::from_f64;
        Ok(Self {
            params,
            b0: f(params.b0),
            omega_c: f(params.omega_c),
            voltage_limit: params.voltage_limit.map(f),
            z: [F::ZERO; 3],
            u_prev: F::ZERO,
            gains: (F::from_f64(f64::NAN), [F::ZERO; 3]),
        })
    }

    /// The estimates `[z1, z2, z3]`: output, its rate and the total disturbance.
    pub fn estimates(&self) -> [F; 3] {
        self.z
    }

    /// One sample in `F`. The observer gains depend on `h` and are computed in `f64` and
    /// rounded, once per sample time; the observer and the law run in `F`.
    pub fn sample(&mut self, setpoint: F, measurement: F, h: F) -> F {
        let f = F::from_f64;
        let (b0, omega_c) = (self.b0, self.omega_c);
        let [z1, z2, z3] = self.z;
        let bu = b0 * self.u_prev;
        let predicted = [z1 + h * z2 + f(0.5) * h * h * (z3 + bu), z2 + h * (z3 + bu), z3];
        if self.gains.0 != h {
            self.gains = (h, Self::observer_gains(self.params.omega_o, h.to_f64()).map(f));
        }
        let gains = self.gains.1;
        let innovation = measurement - predicted[0];
        for i in 0..3 {
            self.z[i] = predicted[i] + gains[i] * innovation;
        }
        let [z1, z2, z3] = self.z;
        let u0 = omega_c * omega_c * (setpoint - z1) - f(2.0) * omega_c * z2;
        let u = saturate((u0 - z3) / b0, self.voltage_limit);
        self.u_prev = u;
        u
    }

    /// L of the current estimator at sample time `h`, poles at beta = exp(-omega_o*h).
    fn observer_gains(omega_o: f64, h: f64) -> [f64; 3] {
        let beta = exp(-omega_o * h);
        [1.0 - powi(beta, 3), 1.5 / h * powi(1.0 - beta, 2) * (1.0 + beta), powi(1.0 - beta, 3) / (h * h)]
    }
}

impl<F: Real> Controller for Ladrc<F> {
    /// [`Ladrc::sample`] with the inputs rounded to `F` and the command back in `f64` (the
    /// identity for `f64`).
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64 {
        self.sample(F::from_f64(setpoint), F::from_f64(measurement), F::from_f64(h)).to_f64()
    }

    fn reset(&mut self) {
        self.z = [F::ZERO; 3];
        self.u_prev = F::ZERO;
    }
}
