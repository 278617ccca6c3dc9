//! What every sampled controller in the library shares, the PID baseline, and the passive
//! (shorted-coil) reference.

use crate::math::Real;
use crate::plant::{ParamError, require_non_negative, require_positive, require_voltage_limit};

/// A discrete controller sampled every `h` seconds: at t_k it reads the setpoint and the
/// measured body displacement and returns the coil voltage held until t_k+1.
///
/// The interface is `f64` whatever the controller computes in; a controller in `f32` rounds
/// the inputs on the way in and widens the command on the way out (see [`Adrc::sample`],
/// [`Pid::sample`], [`Ladrc::sample`] for the single-precision calls themselves).
///
/// [`Adrc::sample`]: crate::adrc::Adrc::sample
/// [`Ladrc::sample`]: crate::ladrc::Ladrc::sample
pub trait Controller {
    /// One sample; returns the applied (possibly saturated) command \[V\].
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64;
    /// Back to the all-zero initial state.
    fn reset(&mut self);
}

/// Clamps `u` to `[-limit, limit]` when a limit is given.
pub fn saturate<F: Real>(u: F, limit: Option<F>) -> F {
    match limit {
        Some(limit) => u.clamp(-limit, limit),
        None => u,
    }
}

/// The saturation an `enabled` flag and a `limit` value describe (how the FMUs expose it):
/// `None` when disabled; the limit must be finite and > 0 either way, so a bad value is caught
/// before someone switches it on.
pub fn voltage_limit(enabled: bool, limit: f64) -> Result<Option<f64>, ParamError> {
    require_positive("voltage_limit", limit)?;
    Ok(enabled.then_some(limit))
}

/// Positional PID with per-sample gains (MODEL.md, "PID baseline"), derivative on the error.
///
/// The gains are those of the discrete law at one sample time. To get the same controller at
/// another sample time, derive them from continuous-time gains with
/// [`PidParams::from_continuous`] (what [`PidParams::for_sample_time`] and the `PidController`
/// FMU do).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidParams {
    /// Proportional gain \[V/m\].
    pub kp: f64,
    /// Integral gain per sample \[V/m\]; the continuous gain is ki/h.
    pub ki: f64,
    /// Derivative gain per sample \[V/m\]; the continuous gain is kd*h.
    pub kd: f64,
    /// Saturation of the voltage command \[V\], `None` for unsaturated.
    pub voltage_limit: Option<f64>,
    /// Conditional integration (anti-windup) while the command saturates: a sample whose
    /// unsaturated command lies beyond the limit does not add its error to the sum when that
    /// error has the command's sign (it would wind the integrator further into saturation).
    /// Off by default, the paper's PID; without a `voltage_limit` it never acts, so the PID is
    /// then the same bit for bit either way.
    pub anti_windup: bool,
}

impl Default for PidParams {
    /// The paper's gains at its sample time of 1 ms: 2000, 10, 60000 (exactly).
    fn default() -> Self {
        Self::for_sample_time(0.001)
    }
}

impl PidParams {
    /// The paper's proportional gain \[V/m\].
    pub const PAPER_KP: f64 = 2000.0;
    /// The paper's integral gain as a continuous-time gain \[V/(m s)\] (10 per sample at 1 ms).
    pub const PAPER_INTEGRAL_GAIN: f64 = 1e4;
    /// The paper's derivative gain as a continuous-time gain \[V s/m\] (60000 per sample at 1 ms).
    pub const PAPER_DERIVATIVE_GAIN: f64 = 60.0;

    /// The per-sample gains that realise the continuous-time PID
    /// `kp*e + integral_gain*int(e dt) + derivative_gain*de/dt` at sample time `h` \[s\], with
    /// the integral as a sum of rectangles and the derivative as a backward difference:
    ///
    /// ```text
    /// ki = integral_gain*h,   kd = derivative_gain/h
    /// ```
    ///
    /// So the same continuous gains give the same controller at any sample time (up to the
    /// discretisation). `h` must be finite and > 0; otherwise the gains are not finite or
    /// negative and [`PidParams::validate`] rejects them. No saturation.
    pub fn from_continuous(kp: f64, integral_gain: f64, derivative_gain: f64, h: f64) -> Self {
        Self { kp, ki: integral_gain * h, kd: derivative_gain / h, voltage_limit: None, anti_windup: false }
    }

    /// [`PidParams::from_continuous`] for gains someone typed in: rejects a negative or
    /// non-finite gain or a sample time that is not finite and > 0 under its own name (`kp`,
    /// `integral_gain`, `derivative_gain`, `sample_time`, as the `PidController` FMU calls
    /// them), then validates the per-sample result.
    pub fn try_from_continuous(kp: f64, integral_gain: f64, derivative_gain: f64, h: f64) -> Result<Self, ParamError> {
        require_non_negative("kp", kp)?;
        require_non_negative("integral_gain", integral_gain)?;
        require_non_negative("derivative_gain", derivative_gain)?;
        require_positive("sample_time", h)?;
        let params = Self::from_continuous(kp, integral_gain, derivative_gain, h);
        params.validate()?;
        Ok(params)
    }

    /// The paper's PID (2000 V/m, 1e4 V/(m s), 60 V s/m) at sample time `h`. At h = 0.001 the
    /// per-sample gains are exactly the paper's 2000, 10 and 60000 (1e4*0.001 and 60/0.001
    /// round to them in f64).
    pub fn for_sample_time(h: f64) -> Self {
        Self::from_continuous(Self::PAPER_KP, Self::PAPER_INTEGRAL_GAIN, Self::PAPER_DERIVATIVE_GAIN, h)
    }

    /// Rejects negative or non-finite gains and non-positive limits.
    pub fn validate(&self) -> Result<(), ParamError> {
        require_non_negative("kp", self.kp)?;
        require_non_negative("ki", self.ki)?;
        require_non_negative("kd", self.kd)?;
        require_voltage_limit(self.voltage_limit)
    }
}

/// `u_k = kp*e_k + ki*sum_{j<=k} e_j + kd*(e_k - e_{k-1})`, `e = setpoint - measurement`,
/// `e_{-1} = 0`. The gains are per sample, so `h` does not enter: they belong to the sample
/// time they were derived for (see [`PidParams::from_continuous`]).
///
/// With [`PidParams::anti_windup`] and a voltage limit, a sample whose unsaturated command
/// `u_k` exceeds the limit and whose error `e_k` has the sign of `u_k` keeps the previous sum
/// (conditional integration): `u_k = kp*e_k + ki*sum_{j<k} e_j + kd*(e_k - e_{k-1})`.
///
/// `F` is the float type it computes in (`f64` by default; [`Pid::with_precision`] for another).
#[derive(Clone, Debug)]
pub struct Pid<F = f64> {
    params: PidParams,
    /// kp, ki, kd and the limit rounded to `F` once.
    gains: [F; 3],
    voltage_limit: Option<F>,
    state: PidState<F>,
}

/// What a [`Pid`] remembers between samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PidState<F = f64> {
    /// Sum of the errors so far, sum_{j<=k} e_j \[m\].
    pub error_sum: F,
    /// The previous sample's error e_{k-1} \[m\].
    pub previous_error: F,
}

impl Pid {
    /// A PID at rest, in `f64`; rejects invalid gains.
    pub fn new(params: PidParams) -> Result<Self, ParamError> {
        Self::with_precision(params)
    }
}

impl<F: Real> Pid<F> {
    /// A PID at rest computing in `F` (`Pid::<f32>::with_precision(params)`): the gains
    /// validated in `f64` and rounded to `F` once.
    pub fn with_precision(params: PidParams) -> Result<Self, ParamError> {
        params.validate()?;
        let gains = [params.kp, params.ki, params.kd].map(F::from_f64);
        let voltage_limit = params.voltage_limit.map(F::from_f64);
        Ok(Self { params, gains, voltage_limit, state: PidState::default() })
    }

    /// The gains.
    pub fn params(&self) -> &PidParams {
        &self.params
    }

    /// Error sum and previous error after the latest sample.
    pub fn state(&self) -> &PidState<F> {
        &self.state
    }

    /// The same, writable: to restore a saved run.
    pub fn state_mut(&mut self) -> &mut PidState<F> {
        &mut self.state
    }

    /// One sample in `F`; `h` does not enter (the gains are per sample).
    #[inline] // a few multiply-adds: into the sampler that calls it every sample
    pub fn sample(&mut self, setpoint: F, measurement: F, _h: F) -> F {
        let [kp, ki, kd] = self.gains;
        let s = &mut self.state;
        let e = setpoint - measurement;
        let law = |error_sum: F| kp * e + ki * error_sum + kd * (e - s.previous_error);
        let integrated = s.error_sum + e;
        let mut u = law(integrated);
        let winding_up = |limit: F| u.abs() > limit && e * u > F::ZERO;
        if self.params.anti_windup && self.voltage_limit.is_some_and(winding_up) {
            // Conditional integration: this sample's error is left out of the sum.
            u = law(s.error_sum);
        } else {
            s.error_sum = integrated;
        }
        s.previous_error = e;
        saturate(u, self.voltage_limit)
    }
}

impl<F: Real> Controller for Pid<F> {
    /// [`Pid::sample`] with the inputs rounded to `F` and the command back in `f64` (the
    /// identity for `f64`).
    #[inline]
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64 {
        self.sample(F::from_f64(setpoint), F::from_f64(measurement), F::from_f64(h)).to_f64()
    }

    fn reset(&mut self) {
        self.state = PidState::default();
    }
}

/// No control: the coil terminals held at 0 V (a shorted coil, which still damps through the
/// back-EMF).
#[derive(Clone, Copy, Debug, Default)]
pub struct Passive;

impl Controller for Passive {
    fn step(&mut self, _setpoint: f64, _measurement: f64, _h: f64) -> f64 {
        0.0
    }

    fn reset(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pid_matches_the_positional_formula() {
        let mut pid = Pid::new(PidParams::default()).unwrap();
        // e_0 = 0.02: 2000*0.02 + 10*0.02 + 60000*0.02
        assert!((pid.step(0.02, 0.0, 1e-3) - 1240.2).abs() < 1e-9);
        // e_1 = 0.01: 2000*0.01 + 10*0.03 + 60000*(0.01 - 0.02)
        assert!((pid.step(0.02, 0.01, 1e-3) - (20.0 + 0.3 - 600.0)).abs() < 1e-9);
        pid.reset();
        assert!((pid.step(0.02, 0.0, 1e-3) - 1240.2).abs() < 1e-9);
    }

    #[test]
    fn continuous_gains_give_the_papers_per_sample_gains_exactly_at_1_ms() {
        let paper = PidParams { kp: 2000.0, ki: 10.0, kd: 60_000.0, voltage_limit: None, anti_windup: false };
        assert_eq!(PidParams::for_sample_time(0.001), paper);
        assert_eq!(PidParams::from_continuous(2000.0, 1e4, 60.0, 0.001), paper);
        assert_eq!(PidParams::default(), paper);
    }

    #[test]
    fn per_sample_gains_scale_with_the_sample_time() {
        for h in [0.0005, 0.002, 0.01] {
            let p = PidParams::from_continuous(2000.0, 1e4, 60.0, h);
            assert_eq!(p.kp, 2000.0);
            assert!((p.ki / h - 1e4).abs() < 1e-9, "{h}: ki = {}", p.ki);
            assert!((p.kd * h - 60.0).abs() < 1e-12, "{h}: kd = {}", p.kd);
            assert!(p.validate().is_ok());
        }
        // A sample time that is not > 0 gives gains validate rejects.
        assert_eq!(PidParams::for_sample_time(0.0).validate().unwrap_err().name, "kd");
        assert_eq!(PidParams::for_sample_time(-1e-3).validate().unwrap_err().name, "ki");
    }

    #[test]
    fn continuous_gains_are_checked_under_their_own_names() {
        let ok = PidParams::try_from_continuous(2000.0, 1e4, 60.0, 0.002);
        assert_eq!(ok, Ok(PidParams::for_sample_time(0.002)));
        let name = |kp, ki, kd, h| PidParams::try_from_continuous(kp, ki, kd, h).unwrap_err().name;
        assert_eq!(name(-1.0, 1e4, 60.0, 1e-3), "kp");
        assert_eq!(name(2000.0, -1e4, 60.0, 1e-3), "integral_gain");
        assert_eq!(name(2000.0, 1e4, f64::NAN, 1e-3), "derivative_gain");
        assert_eq!(name(2000.0, 1e4, 60.0, 0.0), "sample_time");
        // A finite derivative gain can still overflow per sample.
        assert_eq!(name(2000.0, 1e4, 1e300, 1e-10), "kd");
    }

    #[test]
    fn voltage_limit_is_checked_even_when_disabled() {
        assert_eq!(voltage_limit(false, 24.0), Ok(None));
        assert_eq!(voltage_limit(true, 24.0), Ok(Some(24.0)));
        assert_eq!(voltage_limit(false, -1.0).unwrap_err().name, "voltage_limit");
        assert!(voltage_limit(true, f64::NAN).is_err());
    }

    #[test]
    fn pid_saturates_and_rejects_bad_gains() {
        let p = PidParams { voltage_limit: Some(24.0), ..PidParams::default() };
        assert_eq!(Pid::new(p).unwrap().step(0.02, 0.0, 1e-3), 24.0);
        assert_eq!(Pid::new(PidParams { kd: -1.0, ..p }).unwrap_err().name, "kd");
    }

    /// A PID step against a first-order lag plant y' = (g*u - y)/tau, sampled at 1 ms:
    /// (setpoints, error sums, commands) for `params`.
    fn lag_loop(params: PidParams, samples: usize, setpoint: impl Fn(usize) -> f64) -> (Vec<f64>, Vec<f64>) {
        let mut pid = Pid::new(params).unwrap();
        let (h, tau, g) = (1e-3, 0.05, 1e-4);
        let mut y = 0.0;
        let (mut sums, mut commands) = (Vec::new(), Vec::new());
        for k in 0..samples {
            let u = pid.step(setpoint(k), y, h);
            y += h * (g * u - y) / tau;
            sums.push(pid.state().error_sum);
            commands.push(u);
        }
        (sums, commands)
    }

    #[test]
    fn anti_windup_off_is_the_papers_pid_bit_for_bit() {
        let step = |k: usize| if k < 300 { 0.02 } else { -0.01 };
        let paper = PidParams::default();
        for limit in [None, Some(24.0)] {
            let off = lag_loop(PidParams { voltage_limit: limit, ..paper }, 600, step);
            // The same law written out, as before anti-windup existed.
            let (mut sum, mut prev, mut y) = (0.0, 0.0, 0.0);
            for k in 0..600 {
                let e = step(k) - y;
                sum += e;
                let u = saturate(2000.0 * e + 10.0 * sum + 60_000.0 * (e - prev), limit);
                prev = e;
                y += 1e-3 * (1e-4 * u - y) / 0.05;
                assert_eq!(off.1[k].to_bits(), u.to_bits(), "sample {k}");
                assert_eq!(off.0[k].to_bits(), sum.to_bits(), "sample {k}");
            }
        }
        // Without a limit, switching anti-windup on changes nothing.
        let on = lag_loop(PidParams { anti_windup: true, ..paper }, 600, step);
        assert_eq!(on, lag_loop(paper, 600, step));
        assert!(!PidParams::default().anti_windup);
    }

    #[test]
    fn anti_windup_stops_the_integrator_winding_up_under_saturation() {
        // The plant cannot follow at 24 V: the command saturates for the whole run.
        let saturated = PidParams { voltage_limit: Some(24.0), ..PidParams::default() };
        let (wound, _) = lag_loop(saturated, 2000, |_| 0.02);
        let (held, commands) = lag_loop(PidParams { anti_windup: true, ..saturated }, 2000, |_| 0.02);
        assert!(commands.iter().all(|&u| u == 24.0));
        // Without anti-windup the sum grows by about e every sample; with it, it never moves.
        assert!(wound[1999] > 30.0, "{}", wound[1999]);
        assert_eq!(held[1999], 0.0);
        // Once the error changes sign the integrator is free again: it integrates the new error.
        let (sums, _) =
            lag_loop(PidParams { anti_windup: true, ..saturated }, 400, |k| if k < 200 { 0.02 } else { 0.0 });
        assert!(sums[399] < 0.0, "{}", sums[399]);
    }
}
