//! The bench's displacement measurement (MODEL.md: a laser sensor with 20 um resolution and a
//! +-50 mm range, read through a 16-bit DAQ at +-10 V), as an option between the plant's body
//! displacement and the controller: every part off by default, and then a reading is the
//! displacement itself, bit for bit.
//!
//! A reading of the true displacement `x` at time `t`, in this order:
//! 1. white noise: `x + noise_std * n_k`, `n_k` a standard normal drawn for the noise interval
//!    `k = floor((t - start)/noise_interval)` the reading falls in (held over the interval, as a
//!    sampled measurement is; from seed and `k` alone, so any master, step or restore reads
//!    the same noise at the same time);
//! 2. the sensor's range: clipped to `[-range, range]`;
//! 3. the sensor's resolution: rounded to the nearest multiple of `resolution`;
//! 4. the DAQ: the sensor's voltage `gain*y` clipped to its span `[-span, span]`, converted by a
//!    `bits`-bit converter (codes `-2^(bits-1) ..= 2^(bits-1) - 1` of `2*span/2^bits` volts
//!    each, rounded to the nearest) and converted back to metres.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::math::{cos, floor, ln, round, sqrt};
use crate::plant::{ParamError, require_non_negative, require_positive};

/// The measurement's settings; [`SensorParams::IDEAL`] (the default) reads the displacement
/// itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorParams {
    /// Resolution \[m\]: the reading is rounded to a multiple of it; 0: none.
    pub resolution: f64,
    /// Range \[m\]: the reading is clipped to +-range; 0: unlimited.
    pub range: f64,
    /// Standard deviation of the additive white noise \[m\]; 0: none.
    pub noise_std: f64,
    /// The interval over which one noise value holds \[s\] (the sampling of the measurement).
    pub noise_interval: f64,
    /// Seed of the noise: the same seed gives the same noise on every platform (ChaCha8).
    pub noise_seed: u64,
    /// Resolution of the DAQ's converter \[bits\]; 0: no DAQ.
    pub daq_bits: u32,
    /// The DAQ's input span \[V\]: it converts -span to +span.
    pub daq_span: f64,
    /// The sensor's output per metre \[V/m\] (the bench's: 10 V over 50 mm).
    pub gain: f64,
}

impl SensorParams {
    /// Every part off: a reading is the displacement.
    pub const IDEAL: Self = Self {
        resolution: 0.0,
        range: 0.0,
        noise_std: 0.0,
        noise_interval: 0.001,
        noise_seed: 0,
        daq_bits: 0,
        daq_span: 10.0,
        gain: 200.0,
    };

    /// The paper's bench (MODEL.md): 20 um resolution, +-50 mm range, a 16-bit DAQ at +-10 V
    /// fed 10 V per 50 mm; no noise (the paper gives none).
    pub const BENCH: Self = Self { resolution: 20e-6, range: 0.05, daq_bits: 16, ..Self::IDEAL };

    /// Checks the settings (names as the plant FMU's variables).
    pub fn validate(&self) -> Result<Sensor, ParamError> {
        require_non_negative("sensor_resolution", self.resolution)?;
        require_non_negative("sensor_range", self.range)?;
        require_non_negative("sensor_noise", self.noise_std)?;
        require_positive("sensor_noise_interval", self.noise_interval)?;
        if self.daq_bits > 32 {
            let value = f64::from(self.daq_bits);
            return Err(ParamError { name: "daq_bits", value, expected: "0 (no DAQ) to 32 bits" });
        }
        if self.daq_bits > 0 {
            require_positive("daq_span", self.daq_span)?;
            require_positive("sensor_gain", self.gain)?;
        }
        Ok(Sensor { params: *self })
    }

    /// Whether every part is off.
    pub fn is_ideal(&self) -> bool {
        self.resolution == 0.0 && self.range == 0.0 && self.noise_std == 0.0 && self.daq_bits == 0
    }
}

impl Default for SensorParams {
    fn default() -> Self {
        Self::IDEAL
    }
}

/// A validated measurement ([`SensorParams::validate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensor {
    params: SensorParams,
}

impl Sensor {
    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    /// The reading of displacement `x` at time `t` of a run that started at `start`.
    pub fn read(&self, x: f64, t: f64, start: f64) -> f64 {
        let p = &self.params;
        let mut y = x;
        if p.noise_std > 0.0 {
            y += p.noise_std * self.noise((t - start) / p.noise_interval);
        }
        if p.range > 0.0 {
            y = y.clamp(-p.range, p.range);
        }
        if p.resolution > 0.0 {
            y = round(y / p.resolution) * p.resolution;
        }
        if p.daq_bits > 0 {
            y = self.convert(y);
        }
        y
    }

    /// The DAQ's size of one code \[m\] (0 without a DAQ).
    pub fn daq_step(&self) -> f64 {
        let p = &self.params;
        if p.daq_bits == 0 { 0.0 } else { 2.0 * p.daq_span / exp2(p.daq_bits) / p.gain }
    }

    fn convert(&self, y: f64) -> f64 {
        let p = &self.params;
        let volt = 2.0 * p.daq_span / exp2(p.daq_bits);
        let top = exp2(p.daq_bits - 1);
        let code = round((p.gain * y).clamp(-p.daq_span, p.daq_span) / volt).clamp(-top, top - 1.0);
        code * volt / p.gain
    }

    /// The standard normal of noise interval `floor(intervals)` (an interval within 1e-9 of its
    /// start counts as started: a master's k*h is not always exactly the start + k*h).
    fn noise(&self, intervals: f64) -> f64 {
        let k = floor(intervals + 1e-9).max(0.0) as u64;
        // One ChaCha stream per interval: independent values, each from the seed and k alone.
        let mut rng = ChaCha8Rng::seed_from_u64(self.params.noise_seed);
        rng.set_stream(k);
        // Box-Muller: u1 in (0, 1], u2 in [0, 1), 53 random bits each.
        let unit = |bits: u64| (bits >> 11) as f64 / (1u64 << 53) as f64;
        let u1 = 1.0 - unit(rng.next_u64());
        let u2 = unit(rng.next_u64());
        sqrt(-2.0 * ln(u1)) * cos(2.0 * core::f64::consts::PI * u2)
    }
}

/// 2^n for n <= 32, exactly.
fn exp2(n: u32) -> f64 {
    (1u64 << n) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor(p: SensorParams) -> Sensor {
        p.validate().unwrap()
    }

    #[test]
    fn the_ideal_sensor_reads_the_displacement_bit_for_bit() {
        let s = sensor(SensorParams::IDEAL);
        for x in [0.0, -0.0, 1e-300, -3.2e-5, 0.0123456789, 7.0, f64::MAX] {
            assert_eq!(s.read(x, 0.37, 0.0).to_bits(), x.to_bits());
        }
        assert!(SensorParams::IDEAL.is_ideal() && !SensorParams::BENCH.is_ideal());
    }

    #[test]
    fn resolution_rounds_to_the_nearest_multiple() {
        let s = sensor(SensorParams { resolution: 20e-6, ..SensorParams::IDEAL });
        for i in 0..2000 {
            let x = (i as f64 - 1000.0) * 1.37e-6;
            let y = s.read(x, 0.0, 0.0);
            let multiple = y / 20e-6;
            assert!((multiple - multiple.round()).abs() < 1e-9, "{y} is not a multiple");
            assert!((y - x).abs() <= 10e-6 * (1.0 + 1e-9), "{x} read as {y}");
            assert_eq!(s.read(y, 0.0, 0.0), y, "a reading reads as itself");
        }
    }

    #[test]
    fn range_clips_and_leaves_the_inside_alone() {
        let s = sensor(SensorParams { range: 0.05, ..SensorParams::IDEAL });
        assert_eq!(s.read(0.07, 0.0, 0.0), 0.05);
        assert_eq!(s.read(-1.0, 0.0, 0.0), -0.05);
        assert_eq!(s.read(0.0499, 0.0, 0.0), 0.0499);
    }

    #[test]
    fn the_daq_reads_whole_codes_of_its_span_and_saturates() {
        let bench = sensor(SensorParams::BENCH);
        // 16 bits over +-10 V at 200 V/m: 20 V / 65536 / 200 V/m.
        assert_eq!(bench.daq_step(), 20.0 / 65536.0 / 200.0);
        let daq = sensor(SensorParams { daq_bits: 4, daq_span: 10.0, gain: 200.0, ..SensorParams::IDEAL });
        // 4 bits: codes -8..=7 of 1.25 V, i.e. 6.25 mm each.
        let metres = |code: f64| code * 1.25 / 200.0;
        assert_eq!(daq.read(0.01, 0.0, 0.0), metres(2.0)); // 2 V -> 1.6 codes -> 2
        assert_eq!(daq.read(1.0, 0.0, 0.0), metres(7.0)); // the top code
        assert_eq!(daq.read(-1.0, 0.0, 0.0), metres(-8.0)); // the bottom code
        // The bench's chain: the 20 um resolution first, then a DAQ step finer than it.
        let y = bench.read(0.012_345, 0.0, 0.0);
        assert!((y - 0.01234).abs() <= bench.daq_step() / 2.0 + 1e-15, "{y}");
    }

    #[test]
    fn noise_has_its_standard_deviation_holds_per_interval_and_repeats_with_its_seed() {
        let p = SensorParams { noise_std: 1e-5, noise_seed: 7, ..SensorParams::IDEAL };
        let s = sensor(p);
        let n = 20_000;
        let samples: Vec<f64> = (0..n).map(|k| s.read(0.0, k as f64 * 1e-3, 0.0)).collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let std = (samples.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        // 5 standard errors: a wrong distribution fails, this seed passes on every platform.
        assert!(mean.abs() < 5.0 * 1e-5 / (n as f64).sqrt(), "mean {mean}");
        assert!((std / 1e-5 - 1.0).abs() < 5.0 / (2.0 * n as f64).sqrt(), "std {std}");
        let lag1 = samples.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n as f64 * std * std);
        assert!(lag1.abs() < 5.0 / (n as f64).sqrt(), "successive intervals correlate: {lag1}");
        // Held over an interval; the same seed and time give the same value; another seed not.
        assert_eq!(s.read(0.0, 0.0101, 0.0), s.read(0.0, 0.0109, 0.0));
        assert_ne!(s.read(0.0, 0.0101, 0.0), s.read(0.0, 0.0111, 0.0));
        assert_eq!(sensor(p).read(0.0, 0.5, 0.0), s.read(0.0, 0.5, 0.0));
        let other = sensor(SensorParams { noise_seed: 8, ..p });
        assert_ne!(other.read(0.0, 0.5, 0.0), s.read(0.0, 0.5, 0.0));
        // A communication point a few ulps before an interval's start reads that interval.
        assert_eq!(s.read(0.0, 0.3 - 1e-16, 0.0), s.read(0.0, 0.3000001, 0.0));
    }

    #[test]
    fn invalid_settings_are_named() {
        let refused = |p: SensorParams| p.validate().unwrap_err().name;
        assert_eq!(refused(SensorParams { resolution: -1.0, ..SensorParams::IDEAL }), "sensor_resolution");
        assert_eq!(refused(SensorParams { range: f64::NAN, ..SensorParams::IDEAL }), "sensor_range");
        assert_eq!(refused(SensorParams { noise_std: -1e-6, ..SensorParams::IDEAL }), "sensor_noise");
        assert_eq!(refused(SensorParams { noise_interval: 0.0, ..SensorParams::IDEAL }), "sensor_noise_interval");
        assert_eq!(refused(SensorParams { daq_bits: 33, ..SensorParams::IDEAL }), "daq_bits");
        assert_eq!(refused(SensorParams { daq_bits: 16, daq_span: 0.0, ..SensorParams::IDEAL }), "daq_span");
        assert_eq!(refused(SensorParams { daq_bits: 16, gain: -1.0, ..SensorParams::IDEAL }), "sensor_gain");
        // Without a DAQ its settings are not used, so not checked.
        assert!(SensorParams { daq_span: 0.0, ..SensorParams::IDEAL }.validate().is_ok());
    }
}
