//! Han's nonlinear active disturbance rejection control, second order (MODEL.md, "ADRC"):
//! tracking differentiator (TD), nonlinear extended state observer (ESO) and nonlinear
//! state-error feedback (NLSEF), compensated with `b0`.

use crate::control::{Controller, saturate};
use crate::math::{Real, powf};
use crate::plant::{ParamError, require_non_negative, require_positive, require_voltage_limit};

/// Han's power function with a linear zone:
///
/// ```text
/// fal(e, a, d) = e / d^(1-a)       if |e| <= d
///              = |e|^a * sign(e)   otherwise
/// ```
///
/// `d > 0` is required for the linear zone; `d <= 0` degenerates to the pure power law.
///
/// This is the reference definition, with `powf` for every exponent; [`Fal`], which the
/// controller uses, takes square roots instead for the paper's exponents. In `f32` the linear
/// zone's divisor is computed in `f64` and rounded, as [`Fal`]'s is.
pub fn fal<F: Real>(e: F, alpha: F, delta: F) -> F {
    Fal::with_powf(alpha.to_f64(), delta.to_f64()).eval(e)
}

/// How [`Fal`] raises |e| to alpha outside the linear zone, chosen once from alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Power {
    /// alpha = 0.5: sqrt(x).
    Half,
    /// alpha = 0.25: sqrt(sqrt(x)).
    Quarter,
    /// alpha = 0.75: sqrt(x) * sqrt(sqrt(x)).
    ThreeQuarters,
    /// alpha = 1.5: x * sqrt(x).
    ThreeHalves,
    /// Any other alpha: powf(x, alpha).
    General,
}

impl Power {
    fn of(alpha: f64) -> Self {
        match alpha {
            0.5 => Self::Half,
            0.25 => Self::Quarter,
            0.75 => Self::ThreeQuarters,
            1.5 => Self::ThreeHalves,
            _ => Self::General,
        }
    }
}

/// [`fal`] for fixed `alpha` and `delta`, prepared once: a controller evaluates it four times a
/// sample, mostly in the linear zone near equilibrium.
///
/// - The linear zone's divisor delta^(1-alpha) is computed at construction; inside the zone the
///   result is bit for bit [`fal`]'s.
/// - Outside it, the exponents of Table 3 (0.5, 0.25, 0.75, 1.5) are evaluated with square roots,
///   `sqrt(x)`, `sqrt(sqrt(x))`, `sqrt(x) * sqrt(sqrt(x))` and `x * sqrt(x)`, instead of `powf`:
///   `sqrt` is correctly rounded and one instruction on a double-precision FPU, where `pow` is a
///   library call of a hundred instructions or more. These differ from [`fal`]'s `powf` in the
///   last bits (at most 2 ulps, tested); every other exponent uses `powf` and is bit for bit
///   [`fal`].
///
/// Generic over the float type `F`; `alpha` and `delta` are parameters, given in `f64`, and the
/// divisor is computed in `f64` and rounded to `F` once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fal<F = f64> {
    alpha: F,
    delta: F,
    /// delta^(1-alpha).
    divisor: F,
    power: Power,
}

impl<F: Real> Fal<F> {
    pub fn new(alpha: f64, delta: f64) -> Self {
        Self { power: Power::of(alpha), ..Self::with_powf(alpha, delta) }
    }

    /// The same with `powf` for every exponent: [`fal`] itself, and the reference the fast forms
    /// are tested against.
    fn with_powf(alpha: f64, delta: f64) -> Self {
        let divisor = powf(delta, 1.0 - alpha);
        Self {
            alpha: F::from_f64(alpha),
            delta: F::from_f64(delta),
            divisor: F::from_f64(divisor),
            power: Power::General,
        }
    }

    #[inline]
    pub fn eval(&self, e: F) -> F {
        if e.abs() <= self.delta { e / self.divisor } else { self.power(e.abs()) * e.signum() }
    }

    /// x^alpha for x = |e| > delta.
    #[inline]
    fn power(&self, x: F) -> F {
        match self.power {
            Power::Half => x.sqrt(),
            Power::Quarter => x.sqrt().sqrt(),
            Power::ThreeQuarters => x.sqrt() * x.sqrt().sqrt(),
            Power::ThreeHalves => x * x.sqrt(),
            Power::General => x.powf(self.alpha),
        }
    }
}

/// Han's time-optimal synthesis function (the discrete "fastest" control of a double integrator
/// with acceleration bound `r` and filter factor `h0`):
///
/// ```text
/// d = r*h0;  d0 = h0*d;  y = x1 + h0*x2;  a0 = sqrt(d^2 + 8*r*|y|)
/// a = x2 + (a0 - d)/2*sign(y)   if |y| > d0,   else  x2 + y/h0
/// fhan = -r*sign(a)             if |a| > d,    else  -r*a/d
/// ```
pub fn fhan<F: Real>(x1: F, x2: F, r: F, h0: F) -> F {
    let d = r * h0;
    let d0 = h0 * d;
    let y = x1 + h0 * x2;
    let a0 = (d * d + F::from_f64(8.0) * r * y.abs()).sqrt();
    let a = if y.abs() > d0 { x2 + F::from_f64(0.5) * (a0 - d) * sign(y) } else { x2 + y / h0 };
    if a.abs() > d { -r * sign(a) } else { -r * a / d }
}

/// `sign` with sign(0) = 0, as in Han's formulas (`f64::signum` gives +-1 at +-0).
pub fn sign<F: Real>(v: F) -> F {
    if v > F::ZERO {
        F::ONE
    } else if v < F::ZERO {
        -F::ONE
    } else {
        F::ZERO
    }
}

/// Table 3 parameters (MODEL.md's reading) plus the optional voltage saturation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdrcParams {
    /// TD speed factor r0.
    pub r0: f64,
    /// TD filter factor h0 \[s\].
    pub h0: f64,
    /// ESO linear-zone width delta \[m\].
    pub delta: f64,
    /// ESO exponent for z2's correction, alpha1.
    pub alpha1: f64,
    /// ESO exponent for z3's correction, alpha2.
    pub alpha2: f64,
    /// Input gain the ESO assumes, b.
    pub b: f64,
    /// ESO gain beta01.
    pub beta01: f64,
    /// ESO gain beta02.
    pub beta02: f64,
    /// ESO gain beta03.
    pub beta03: f64,
    /// NLSEF exponent on the position error, alpha11 (0 < alpha11 < 1).
    pub alpha11: f64,
    /// NLSEF exponent on the velocity error, alpha12 (> 1).
    pub alpha12: f64,
    /// NLSEF linear-zone width delta1 \[m\].
    pub delta1: f64,
    /// NLSEF gain on the position error, beta11.
    pub beta11: f64,
    /// NLSEF gain on the velocity error, beta12.
    pub beta12: f64,
    /// Compensation gain b0.
    pub b0: f64,
    /// Saturation of the voltage command \[V\], `None` for unsaturated (the paper's simulations).
    pub voltage_limit: Option<f64>,
}

impl AdrcParams {
    /// Table 3 with the ESO gains derived from the sample time `h` \[s\]:
    /// beta01 = 1/h, beta02 = 1/(1.6*h^1.5), beta03 = 1/(8.6*h^2.2).
    pub fn for_sample_time(h: f64) -> Self {
        let (beta01, beta02, beta03) = Self::eso_gains(h);
        Self {
            r0: 10.0,
            h0: 0.005,
            delta: 0.005,
            alpha1: 0.5,
            alpha2: 0.25,
            b: 0.4,
            beta01,
            beta02,
            beta03,
            alpha11: 0.75,
            alpha12: 1.5,
            delta1: 0.005,
            beta11: 500.0,
            beta12: 1500.0,
            b0: 0.4,
            voltage_limit: None,
        }
    }

    /// Han's sample-time rule for the ESO gains: (1/h, 1/(1.6 h^1.5), 1/(8.6 h^2.2)).
    pub fn eso_gains(h: f64) -> (f64, f64, f64) {
        (1.0 / h, 1.0 / (1.6 * powf(h, 1.5)), 1.0 / (8.6 * powf(h, 2.2)))
    }

    /// These parameters with every ESO gain that is exactly 0 replaced by Han's rule for
    /// sample time `h` ([`AdrcParams::eso_gains`]); the other gains, including invalid ones,
    /// are kept for [`AdrcParams::validate`] to judge.
    ///
    /// This is the convention of the `AdrcController` FMU, whose `beta01..03` start at 0,
    /// "automatic", so that setting only the sample time gives the ESO designed for it. An
    /// automatic gain at h = 0.001 is bit-identical to [`AdrcParams::for_sample_time`]`(0.001)`'s.
    /// (Through this convention an ESO gain of exactly 0 cannot be asked for; a tiny positive
    /// value can.)
    pub fn with_automatic_eso_gains(self, h: f64) -> Self {
        let (beta01, beta02, beta03) = Self::eso_gains(h);
        let automatic = |given: f64, rule: f64| if given == 0.0 { rule } else { given };
        Self {
            beta01: automatic(self.beta01, beta01),
            beta02: automatic(self.beta02, beta02),
            beta03: automatic(self.beta03, beta03),
            ..self
        }
    }

    /// These parameters with the ESO's bandwidth scaled by `k`: beta01, beta02, beta03 times k,
    /// k^2, k^3, which moves the poles of the observer's linear part by the factor k (the
    /// bandwidth parametrisation). `k = 1` changes nothing, bit for bit.
    pub fn with_eso_bandwidth_scale(self, k: f64) -> Self {
        Self { beta01: self.beta01 * k, beta02: self.beta02 * (k * k), beta03: self.beta03 * (k * k * k), ..self }
    }

    /// Rejects non-finite values, non-positive r0, h0, delta, delta1, b0 and limits, negative
    /// gains, and exponents outside (0, 2].
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, value) in
            [("r0", self.r0), ("h0", self.h0), ("delta", self.delta), ("delta1", self.delta1), ("b0", self.b0)]
        {
            require_positive(name, value)?;
        }
        for (name, value) in [
            ("b", self.b),
            ("beta01", self.beta01),
            ("beta02", self.beta02),
            ("beta03", self.beta03),
            ("beta11", self.beta11),
            ("beta12", self.beta12),
        ] {
            require_non_negative(name, value)?;
        }
        for (name, value) in
            [("alpha1", self.alpha1), ("alpha2", self.alpha2), ("alpha11", self.alpha11), ("alpha12", self.alpha12)]
        {
            if !(value.is_finite() && value > 0.0 && value <= 2.0) {
                return Err(ParamError { name, value, expected: "an exponent in (0, 2]" });
            }
        }
        require_voltage_limit(self.voltage_limit)
    }
}

impl Default for AdrcParams {
    /// Table 3 at the paper's sample time of 1 ms.
    fn default() -> Self {
        Self::for_sample_time(0.001)
    }
}

/// Tracking differentiator: v1 follows the setpoint along a time-optimal transient, v2 = v1'.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingDifferentiator<F = f64> {
    /// Tracked setpoint v1 \[m\].
    pub v1: F,
    /// Its derivative v2 \[m/s\].
    pub v2: F,
}

impl<F: Real> TrackingDifferentiator<F> {
    /// `fh = fhan(v1 - v0, v2, r0, h0); v1 += h*v2; v2 += h*fh`.
    pub fn update(&mut self, setpoint: F, r0: F, h0: F, h: F) {
        let fh = fhan(self.v1 - setpoint, self.v2, r0, h0);
        self.v1 += h * self.v2;
        self.v2 += h * fh;
    }
}

/// Third-order nonlinear ESO: z1 estimates the output, z2 its rate, z3 the total disturbance
/// (everything in y'' except b*u).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExtendedStateObserver<F = f64> {
    /// Estimated output z1 \[m\].
    pub z1: F,
    /// Estimated velocity z2 \[m/s\].
    pub z2: F,
    /// Estimated total disturbance z3 \[m/s2\].
    pub z3: F,
}

impl<F: Real> ExtendedStateObserver<F> {
    /// One sample with measurement `y` and the command `u_prev` applied since the last sample;
    /// all three estimates are updated from the old ones:
    ///
    /// ```text
    /// e = z1 - y;  z1 += h*(z2 - beta01*e);  z2 += h*(z3 - beta02*fal(e, alpha1, delta) + b*u)
    /// z3 += h*(-beta03*fal(e, alpha2, delta))
    /// ```
    ///
    /// The gains are rounded to `F` on every call; [`Adrc`] rounds them once.
    pub fn update(&mut self, y: F, u_prev: F, p: &AdrcParams, h: F) {
        let (fal1, fal2) = (Fal::new(p.alpha1, p.delta), Fal::new(p.alpha2, p.delta));
        self.update_with(y, u_prev, &Gains::of(p), &fal1, &fal2, h);
    }

    /// [`ExtendedStateObserver::update`] with the gains and the two `fal`s prepared (`alpha1`,
    /// `alpha2`).
    #[inline(always)]
    fn update_with(&mut self, y: F, u_prev: F, p: &Gains<F>, fal1: &Fal<F>, fal2: &Fal<F>, h: F) {
        let e = self.z1 - y;
        let fe = fal1.eval(e);
        let fe1 = fal2.eval(e);
        let Self { z1, z2, z3 } = *self;
        self.z1 = z1 + h * (z2 - p.beta01 * e);
        self.z2 = z2 + h * (z3 - p.beta02 * fe + p.b * u_prev);
        self.z3 = z3 + h * (-p.beta03 * fe1);
    }
}

/// Internal signals of the ADRC after a sample, for plotting and for the FMU's extra outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AdrcState<F = f64> {
    /// Tracking differentiator.
    pub td: TrackingDifferentiator<F>,
    /// Extended state observer.
    pub eso: ExtendedStateObserver<F>,
    /// Applied (possibly saturated) command of the latest sample \[V\].
    pub u_prev: F,
}

/// The gains of [`AdrcParams`] rounded to `F` (the exponents and zone widths are in the
/// [`Fal`]s): computed once, as a firmware's are offline.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Gains<F> {
    r0: F,
    h0: F,
    b: F,
    beta01: F,
    beta02: F,
    beta03: F,
    beta11: F,
    beta12: F,
    b0: F,
    voltage_limit: Option<F>,
}

impl<F: Real> Gains<F> {
    fn of(p: &AdrcParams) -> Self {
        let f = F::from_f64;
        Self {
            r0: f(p.r0),
            h0: f(p.h0),
            b: f(p.b),
            beta01: f(p.beta01),
            beta02: f(p.beta02),
            beta03: f(p.beta03),
            beta11: f(p.beta11),
            beta12: f(p.beta12),
            b0: f(p.b0),
            voltage_limit: p.voltage_limit.map(f),
        }
    }
}

/// Han's ADRC; all states start at zero.
///
/// `F` is the float type it computes in: `f64` by default, `f32` for a single-precision FPU
/// (built with [`Adrc::with_precision`], sampled with [`Adrc::sample`]).
#[derive(Clone, Debug)]
pub struct Adrc<F = f64> {
    params: AdrcParams,
    gains: Gains<F>,
    state: AdrcState<F>,
    /// fal of the ESO (alpha1, alpha2 with delta) and of the NLSEF (alpha11, alpha12 with delta1).
    fals: [Fal<F>; 4],
}

impl Adrc {
    /// A controller at rest, in `f64`; rejects invalid parameters.
    pub fn new(params: AdrcParams) -> Result<Self, ParamError> {
        Self::with_precision(params)
    }

    /// The same with `powf` for every exponent ([`fal`] itself): the reference the fast powers
    /// of [`Fal`] are tested against in closed loop.
    #[cfg(all(test, feature = "alloc"))] // its tests run the closed loop, which needs `alloc`
    pub(crate) fn with_powf(params: AdrcParams) -> Result<Self, ParamError> {
        Self::with_fals(params, Fal::with_powf)
    }
}

impl<F: Real> Adrc<F> {
    /// A controller at rest computing in `F` (`Adrc::<f32>::with_precision(params)`); the
    /// parameters are validated in `f64` and rounded to `F` once. ([`Adrc::new`] is this for
    /// `f64`: a separate name, so that `Adrc::new` alone needs no type annotation.)
    pub fn with_precision(params: AdrcParams) -> Result<Self, ParamError> {
        Self::with_fals(params, Fal::new)
    }

    fn with_fals(params: AdrcParams, fal: fn(f64, f64) -> Fal<F>) -> Result<Self, ParamError> {
        params.validate()?;
        let fals = [
            fal(params.alpha1, params.delta),
            fal(params.alpha2, params.delta),
            fal(params.alpha11, params.delta1),
            fal(params.alpha12, params.delta1),
        ];
        Ok(Self { params, gains: Gains::of(&params), state: AdrcState::default(), fals })
    }

    /// The parameters.
    pub fn params(&self) -> &AdrcParams {
        &self.params
    }

    /// TD, ESO and last command after the latest sample.
    pub fn state(&self) -> &AdrcState<F> {
        &self.state
    }

    /// The same, writable: to restore a saved run.
    pub fn state_mut(&mut self) -> &mut AdrcState<F> {
        &mut self.state
    }

    /// One sample in `F`: TD, ESO (driven by the previous applied command), then the NLSEF on
    /// the updated estimates, `u = (beta11*fal(v1 - z1, alpha11, delta1)
    /// + beta12*fal(v2 - z2, alpha12, delta1) - z3)/b0`; returns the applied command.
    #[inline]
    pub fn sample(&mut self, setpoint: F, measurement: F, h: F) -> F {
        let p = &self.gains;
        let s = &mut self.state;
        let [fal1, fal2, fal11, fal12] = &self.fals;
        s.td.update(setpoint, p.r0, p.h0, h);
        s.eso.update_with(measurement, s.u_prev, p, fal1, fal2, h);
        let e1 = s.td.v1 - s.eso.z1;
        let e2 = s.td.v2 - s.eso.z2;
        let u0 = p.beta11 * fal11.eval(e1) + p.beta12 * fal12.eval(e2);
        let u = saturate((u0 - s.eso.z3) / p.b0, p.voltage_limit);
        s.u_prev = u;
        u
    }
}

impl<F: Real> Controller for Adrc<F> {
    /// [`Adrc::sample`] with the inputs rounded to `F` (as an ADC reading would be) and the
    /// command back in `f64`; for `F = f64` both conversions are the identity.
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64 {
        self.sample(F::from_f64(setpoint), F::from_f64(measurement), F::from_f64(h)).to_f64()
    }

    fn reset(&mut self) {
        self.state = AdrcState::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With `powf`, the prepared fal is the formula itself, bit for bit, in and out of the linear
    /// zone; so is the fast one for an exponent without a square-root form.
    #[test]
    fn prepared_fal_is_the_formula_bit_for_bit() {
        let cases = [(0.5, 0.005), (0.25, 0.005), (0.75, 0.005), (1.5, 0.005), (0.3, 0.02)];
        let prepared = cases.map(|(alpha, delta)| (alpha, delta, Fal::with_powf(alpha, delta)));
        for (alpha, delta, prepared) in prepared.into_iter().chain([(0.3, 0.02, Fal::new(0.3, 0.02))]) {
            for k in -400..=400 {
                let e = k as f64 * 1.3e-4 + 1e-7;
                // The crate's powf, so that the libm build is checked against itself too.
                let formula =
                    if e.abs() <= delta { e / powf(delta, 1.0 - alpha) } else { powf(e.abs(), alpha) * e.signum() };
                assert_eq!(prepared.eval(e).to_bits(), formula.to_bits(), "alpha {alpha}, e {e}");
            }
        }
    }

    /// Distance in units in the last place between two finite doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// The square-root forms against `powf` (glibc's `pow` with std, libm's without), over
    /// |e| from 1e-12 to 1e3 (a linear zone below that, so that `eval` takes the power; inside
    /// the zone both are the same division).
    #[test]
    fn fast_powers_are_within_two_ulps_of_powf() {
        const N: u32 = 200_000;
        for (alpha, power) in
            [(0.5, Power::Half), (0.25, Power::Quarter), (0.75, Power::ThreeQuarters), (1.5, Power::ThreeHalves)]
        {
            let (fast, reference) = (Fal::new(alpha, 1e-13), Fal::with_powf(alpha, 1e-13));
            assert_eq!((fast.power, reference.power), (power, Power::General));
            let (mut worst, mut differing) = (0, 0);
            for k in 0..=N {
                // Log-spaced from 1e-12 to 1e3, off the powers of two by an irrational factor.
                let x = 1e-12 * powf(1e15, k as f64 / N as f64) * 1.000_000_123_456_789;
                let d = ulps(fast.power(x), reference.power(x));
                worst = worst.max(d);
                differing += (d != 0) as u32;
                for e in [x, -x] {
                    let (f, r) = (fast.eval(e), reference.eval(e));
                    assert!(ulps(f, r) == d && f.signum() == r.signum(), "alpha {alpha}, e {e}: {f} vs {r}");
                }
            }
            std::println!("alpha {alpha}: at most {worst} ulps, {differing} of {} arguments differ", N + 1);
            assert!(worst <= 2, "alpha {alpha}: {worst} ulps");
        }
    }

    #[test]
    fn default_eso_gains_follow_the_sample_time_rule() {
        let p = AdrcParams::default();
        assert!((p.beta01 - 1000.0).abs() < 1e-9);
        assert!((p.beta02 - 1.0 / (1.6 * 0.001f64.powf(1.5))).abs() < 1e-6);
        assert!((p.beta03 - 1.0 / (8.6 * 0.001f64.powf(2.2))).abs() < 1e-3);
        assert!(p.validate().is_ok());
    }

    #[test]
    fn automatic_eso_gains_follow_the_rule_and_given_ones_are_kept() {
        let automatic = AdrcParams { beta01: 0.0, beta02: 0.0, beta03: 0.0, ..AdrcParams::default() };
        // Bit-identical to the paper's parameters at 1 ms ...
        assert_eq!(automatic.with_automatic_eso_gains(0.001), AdrcParams::for_sample_time(0.001));
        // ... and Han's rule at any other sample time.
        for h in [0.0005, 0.002] {
            let p = automatic.with_automatic_eso_gains(h);
            assert_eq!((p.beta01, p.beta02, p.beta03), AdrcParams::eso_gains(h));
            assert_eq!(p, AdrcParams::for_sample_time(h));
        }
        let given = AdrcParams { beta01: 800.0, beta03: -1.0, ..automatic }.with_automatic_eso_gains(0.002);
        assert_eq!((given.beta01, given.beta02, given.beta03), (800.0, AdrcParams::eso_gains(0.002).1, -1.0));
        assert_eq!(given.validate().unwrap_err().name, "beta03");
    }

    #[test]
    fn invalid_parameters_are_named() {
        let p = AdrcParams { delta: 0.0, ..AdrcParams::default() };
        assert_eq!(Adrc::new(p).unwrap_err().name, "delta");
        let p = AdrcParams { alpha12: f64::NAN, ..AdrcParams::default() };
        assert_eq!(Adrc::new(p).unwrap_err().name, "alpha12");
        let p = AdrcParams { voltage_limit: Some(-1.0), ..AdrcParams::default() };
        assert_eq!(Adrc::new(p).unwrap_err().name, "voltage_limit");
    }

    #[test]
    fn saturation_limits_the_command_and_feeds_the_observer() {
        let p = AdrcParams { voltage_limit: Some(24.0), ..AdrcParams::default() };
        let mut adrc = Adrc::new(p).unwrap();
        for _ in 0..50 {
            let u = adrc.step(0.02, 0.0, 0.001);
            assert!(u.abs() <= 24.0);
            assert_eq!(adrc.state().u_prev, u);
        }
    }
}
