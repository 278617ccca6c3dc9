//! Road height under the tyre, xr(t) \[m\] (MODEL.md, "Scenarios").

#[cfg(feature = "alloc")]
use alloc::{vec, vec::Vec};
use core::f64::consts::PI;

#[cfg(feature = "alloc")]
use rand_chacha::ChaCha8Rng;
#[cfg(feature = "alloc")]
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::math::{cos, powi, sin};
#[cfg(feature = "alloc")]
use crate::math::{powf, sqrt};
use crate::plant::{ParamError, require_non_negative, require_positive};

/// One half period of a sine: `height*sin(frequency*(t - start))` for
/// `start <= t < start + pi/frequency`, zero elsewhere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSineBump {
    /// Amplitude \[m\] (0.02 in the paper).
    pub height: f64,
    /// Angular frequency \[rad/s\] (10 in the paper).
    pub frequency: f64,
    /// Start time t0 \[s\].
    pub start: f64,
}

impl Default for HalfSineBump {
    fn default() -> Self {
        Self { height: 0.02, frequency: 10.0, start: 0.1 }
    }
}

/// The bench's cam, an assumption: the paper gives only its speed (50 rpm). We model an
/// eccentric disc under a flat follower, which lifts the tyre sinusoidally,
/// `xr = lift/2*(1 - cos(2*pi*speed/60*t))`, starting at its lowest point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cam {
    /// Peak-to-peak lift (twice the eccentricity) \[m\]; assumed 10 mm.
    pub lift: f64,
    /// Rotational speed \[rpm\] (50 on the bench).
    pub speed_rpm: f64,
}

impl Default for Cam {
    fn default() -> Self {
        Self { lift: 0.01, speed_rpm: 50.0 }
    }
}

/// ISO 8608 road roughness classes A (very good) to H (very poor).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl RoadClass {
    /// All classes, best first.
    pub const ALL: [RoadClass; 8] = [Self::A, Self::B, Self::C, Self::D, Self::E, Self::F, Self::G, Self::H];

    /// The class with index 0 (A) to 7 (H).
    pub fn from_index(index: i32) -> Option<Self> {
        usize::try_from(index).ok().and_then(|i| Self::ALL.get(i).copied())
    }

    /// Geometric-mean displacement PSD at n0 = 0.1 cycle/m, Gd(n0) \[m^3\]: 16e-6 for class A,
    /// four times more per class.
    pub fn reference_psd(self) -> f64 {
        16e-6 * powi(4.0, self as i32)
    }
}

/// Parameters of an ISO 8608 random road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iso8608 {
    /// Roughness class.
    pub class: RoadClass,
    /// Vehicle speed \[m/s\].
    pub speed: f64,
    /// Seed of the phases: the same seed gives the same road on every platform (ChaCha8).
    pub seed: u64,
    /// Number of harmonics in the sum.
    pub harmonics: u32,
}

impl Default for Iso8608 {
    fn default() -> Self {
        Self { class: RoadClass::C, speed: 20.0, seed: 1, harmonics: 200 }
    }
}

/// A road realised from [`Iso8608`] as a sum of harmonics with random phases:
/// `Gd(n) = Gd(n0)*(n/n0)^-2` over 0.011 to 2.83 cycle/m (ISO 8608's band), split into bands
/// of equal ratio, each a sine at the band's geometric centre n_i with amplitude
/// `sqrt(2*Gd(n_i)*dn_i)`. For the n^-2 spectrum that makes the realised variance equal the
/// integral of Gd over the band exactly. The sum is shifted so that xr(0) = 0 and the car starts
/// in equilibrium. (Needs the `alloc` feature: the harmonics live on the heap.)
#[cfg(feature = "alloc")]
#[derive(Clone, Debug, PartialEq)]
pub struct RandomRoad {
    omegas: Vec<f64>,
    amplitudes: Vec<f64>,
    phases: Vec<f64>,
    offset: f64,
}

/// More harmonics than this add nothing but memory.
pub const MAX_HARMONICS: u32 = 100_000;

/// ISO 8608's spatial-frequency band \[cycle/m\].
#[cfg(feature = "alloc")]
const ISO_BAND: (f64, f64) = (0.011, 2.83);

#[cfg(feature = "alloc")]
impl RandomRoad {
    /// Realises the road; rejects a non-positive speed or zero harmonics.
    pub fn new(p: &Iso8608) -> Result<Self, ParamError> {
        require_positive("vehicle_speed", p.speed)?;
        if !(1..=MAX_HARMONICS).contains(&p.harmonics) {
            return Err(ParamError {
                name: "harmonics",
                value: f64::from(p.harmonics),
                expected: "1 to 100000 harmonics",
            });
        }
        let n = p.harmonics as usize;
        let ratio = ISO_BAND.1 / ISO_BAND.0;
        let edge = |j: usize| ISO_BAND.0 * powf(ratio, j as f64 / n as f64);
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
        let mut road = Self { omegas: vec![], amplitudes: vec![], phases: vec![], offset: 0.0 };
        for i in 0..n {
            let (low, high) = (edge(i), edge(i + 1));
            let spatial = sqrt(low * high);
            let dn = high - low;
            let psd = p.class.reference_psd() * powi(spatial / 0.1, -2);
            road.omegas.push(2.0 * PI * spatial * p.speed);
            road.amplitudes.push(sqrt(2.0 * psd * dn));
            // 53 random bits -> a uniform phase in [0, 2*pi).
            road.phases.push((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * PI);
        }
        road.offset = road.raw(0.0);
        Ok(road)
    }

    fn raw(&self, t: f64) -> f64 {
        let terms = self.omegas.iter().zip(&self.amplitudes).zip(&self.phases);
        terms.map(|((w, a), phi)| a * sin(w * t + phi)).sum()
    }

    /// Road height at time `t` \[m\].
    pub fn height(&self, t: f64) -> f64 {
        self.raw(t) - self.offset
    }
}

/// The road a scenario drives on.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum RoadProfile {
    /// xr = 0.
    #[default]
    Flat,
    /// The paper's bump.
    HalfSineBump(HalfSineBump),
    /// The bench cam (assumed eccentric).
    Cam(Cam),
    /// An ISO 8608 random road.
    #[cfg(feature = "alloc")]
    Random(RandomRoad),
}

impl RoadProfile {
    /// Checks the bump and cam parameters (the random road checks its own in `RandomRoad::new`).
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            RoadProfile::Flat => Ok(()),
            #[cfg(feature = "alloc")]
            RoadProfile::Random(_) => Ok(()),
            RoadProfile::HalfSineBump(b) => {
                if !b.height.is_finite() {
                    return Err(ParamError { name: "bump_height", value: b.height, expected: "a finite value" });
                }
                require_positive("bump_frequency", b.frequency)?;
                require_non_negative("bump_start", b.start).map(|_| ())
            }
            RoadProfile::Cam(c) => {
                require_non_negative("cam_lift", c.lift)?;
                require_positive("cam_speed", c.speed_rpm).map(|_| ())
            }
        }
    }

    /// Road height at time `t` \[m\].
    pub fn height(&self, t: f64) -> f64 {
        match self {
            RoadProfile::Flat => 0.0,
            RoadProfile::HalfSineBump(b) => {
                let phase = b.frequency * (t - b.start);
                if (0.0..PI).contains(&phase) { b.height * sin(phase) } else { 0.0 }
            }
            RoadProfile::Cam(c) => 0.5 * c.lift * (1.0 - cos(2.0 * PI * c.speed_rpm / 60.0 * t)),
            #[cfg(feature = "alloc")]
            RoadProfile::Random(r) => r.height(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bump_is_one_half_sine() {
        let road = RoadProfile::HalfSineBump(HalfSineBump::default());
        assert_eq!(road.height(0.099), 0.0);
        assert!((road.height(0.1 + PI / 20.0) - 0.02).abs() < 1e-15);
        assert_eq!(road.height(0.1 + PI / 10.0 + 1e-9), 0.0);
    }

    #[test]
    fn cam_period_matches_its_speed() {
        let road = RoadProfile::Cam(Cam::default());
        assert_eq!(road.height(0.0), 0.0);
        assert!((road.height(0.6) - 0.01).abs() < 1e-12); // half a turn at 50 rpm
        assert!(road.height(1.2).abs() < 1e-12);
    }

    #[cfg(feature = "alloc")]
    #[test]
    fn random_road_is_reproducible_from_its_seed() {
        let p = Iso8608::default();
        let a = RandomRoad::new(&p).unwrap();
        let b = RandomRoad::new(&p).unwrap();
        let c = RandomRoad::new(&Iso8608 { seed: 2, ..p }).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.height(1.0), c.height(1.0));
        assert_eq!(a.height(0.0), 0.0);
        for harmonics in [0, MAX_HARMONICS + 1] {
            assert!(RandomRoad::new(&Iso8608 { harmonics, ..p }).is_err());
        }
    }

    #[cfg(feature = "alloc")]
    #[test]
    fn random_road_variance_matches_the_class_psd() {
        // Variance of the sum = sum of a_i^2/2 = integral of Gd over the band
        //                     = Gd(n0)*n0^2*(1/n_min - 1/n_max).
        for class in [RoadClass::A, RoadClass::D] {
            let p = Iso8608 { class, ..Iso8608::default() };
            let road = RandomRoad::new(&p).unwrap();
            let variance: f64 = road.amplitudes.iter().map(|a| a * a / 2.0).sum();
            let expected = class.reference_psd() * 0.01 * (1.0 / ISO_BAND.0 - 1.0 / ISO_BAND.1);
            assert!((variance / expected - 1.0).abs() < 1e-9, "{variance} vs {expected}");
            // ... and the signal realises it: its mean square over a long drive (the cross terms
            // of distinct harmonics average out).
            let samples = 50_000;
            let mean_square: f64 =
                (0..samples).map(|k| (road.raw(k as f64 * 0.01)).powi(2)).sum::<f64>() / samples as f64;
            assert!((mean_square / expected - 1.0).abs() < 0.1, "{mean_square} vs {expected}");
        }
    }
}
