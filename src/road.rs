//! Road height under the tyre, xr(t) \[m\] (MODEL.md, "Scenarios").

#[cfg(feature = "alloc")]
use alloc::{vec, vec::Vec};
use core::f64::consts::PI;
use core::fmt;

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

    /// Road height at time `t` \[m\]: the definition, the direct sum of the harmonics (one `sin`
    /// each). [`RoadCursor`] gives the same heights far cheaper along a run.
    pub fn height(&self, t: f64) -> f64 {
        self.raw(t) - self.offset
    }

    /// The harmonics as (amplitude \[m\], angular frequency \[rad/s\], phase \[rad\]):
    /// `height(t) = sum of a*sin(w*t + phi)`, less its value at t = 0.
    pub fn harmonics(&self) -> impl ExactSizeIterator<Item = (f64, f64, f64)> + '_ {
        self.amplitudes.iter().zip(&self.omegas).zip(&self.phases).map(|((&a, &w), &phi)| (a, w, phi))
    }
}

/// Exact evaluations of the phasors are at most this many rotations apart. A rotation rounds
/// each phasor by an ulp or two; with 128 a phasor's length stays within 9e-15 of its
/// amplitude over 10^5 steps, and the heights within the direct sum's own rounding of it
/// (`cursor_tests`: at most 2.4e-16 m on class C at 20 m/s over 2 s, 1.2e-14 m on class H at 40).
#[cfg(feature = "alloc")]
const ROTATIONS_PER_ANCHOR: u32 = 128;

/// Harmonics rotated side by side: four lanes, which the compiler maps to SIMD registers.
#[cfg(feature = "alloc")]
const LANES: usize = 4;

/// Steps whose rotations are kept. A master's times are rounded, so its steps of one size
/// differ in their last bits: two or three values at a time (they change as the time grows
/// past a power of two).
#[cfg(feature = "alloc")]
const STEPS: usize = 4;

/// `LANES` harmonics of the random road: their angular frequencies, amplitudes and phases,
/// their phasors times their amplitudes, `a*exp(i*(w*t + phi))`, at the cursor's last time,
/// and their rotations for the cursor's steps. The last block is padded with zero amplitudes.
#[cfg(feature = "alloc")]
#[derive(Clone, Copy, Debug, Default)]
struct Block {
    omega: [f64; LANES],
    amplitude: [f64; LANES],
    phase: [f64; LANES],
    re: [f64; LANES],
    im: [f64; LANES],
    rotation: [Rotation; STEPS],
}

/// `exp(i*w*step)` for the harmonics of one block.
#[cfg(feature = "alloc")]
#[derive(Clone, Copy, Debug, Default)]
struct Rotation {
    cos: [f64; LANES],
    sin: [f64; LANES],
}

/// The random road's harmonics as the cursor advances them.
#[cfg(feature = "alloc")]
#[derive(Clone, Debug, Default)]
struct Phasors {
    blocks: Vec<Block>,
    /// Whether the phasors hold the cursor's last time.
    live: bool,
    /// Rotations since they were last computed directly.
    rotations: u32,
    /// The steps with a rotation (NaN: none), exactly as the master took them; the next to be
    /// replaced.
    steps: [f64; STEPS],
    replace: usize,
}

#[cfg(feature = "alloc")]
impl Phasors {
    fn new(road: &RandomRoad) -> Self {
        let n = road.omegas.len().div_ceil(LANES);
        let mut blocks = vec![Block::default(); n];
        for (k, (a, w, phi)) in road.harmonics().enumerate() {
            let block = &mut blocks[k / LANES];
            (block.amplitude[k % LANES], block.omega[k % LANES], block.phase[k % LANES]) = (a, w, phi);
        }
        Self { blocks, live: false, rotations: 0, steps: [f64::NAN; STEPS], replace: 0 }
    }

    /// `road`'s height at `t`, reached by `step` from the last time, which was reached by
    /// `last_step` (NaN where there was none).
    fn advance(&mut self, road: &RandomRoad, t: f64, step: f64, last_step: f64) -> f64 {
        // Only a master that repeats its step (to rounding) makes a rotation worth its cost.
        // The first reads, a changed step and times out of order (a Model Exchange solver's)
        // get the definition itself.
        let repeats = (step - last_step).abs() <= 1e-9 * step.abs(); // false with a NaN
        if !repeats {
            self.live = false;
            return road.height(t);
        }
        if !self.live || self.rotations >= ROTATIONS_PER_ANCHOR {
            return self.anchor(t) - road.offset;
        }
        // `step`, t less the last time, is exact (two close doubles of one sign), so the phasors
        // follow t. A step not seen recently costs a new rotation, about one and a half direct
        // sums.
        let slot = match self.steps.iter().position(|&s| s == step) {
            Some(slot) => slot,
            None => self.set_step(step),
        };
        self.rotate(slot) - road.offset
    }

    /// The phasors computed directly at `t`; the sum of the harmonics there.
    fn anchor(&mut self, t: f64) -> f64 {
        (self.live, self.rotations) = (true, 0);
        let mut sum = 0.0;
        for b in &mut self.blocks {
            for l in 0..LANES {
                let phase = b.omega[l] * t + b.phase[l];
                (b.re[l], b.im[l]) = (b.amplitude[l] * cos(phase), b.amplitude[l] * sin(phase));
                sum += b.im[l];
            }
        }
        sum
    }

    /// Computes the rotation for `step` in place of the oldest; its slot.
    fn set_step(&mut self, step: f64) -> usize {
        let slot = self.replace;
        self.replace = (slot + 1) % STEPS;
        for b in &mut self.blocks {
            let r = &mut b.rotation[slot];
            for l in 0..LANES {
                (r.cos[l], r.sin[l]) = (cos(b.omega[l] * step), sin(b.omega[l] * step));
            }
        }
        self.steps[slot] = step;
        slot
    }

    /// The phasors rotated by the step of `slot`; the sum of the harmonics there. Each lane is
    /// summed apart, so that the compiler can use SIMD (the order of a single sum forbids it).
    fn rotate(&mut self, slot: usize) -> f64 {
        self.rotations += 1;
        let mut sums = [0.0; LANES];
        for b in &mut self.blocks {
            let r = b.rotation[slot];
            for (l, sum) in sums.iter_mut().enumerate() {
                let (re, im) = (b.re[l], b.im[l]);
                (b.re[l], b.im[l]) = (re * r.cos[l] - im * r.sin[l], im * r.cos[l] + re * r.sin[l]);
                *sum += b.im[l];
            }
        }
        sums.iter().sum()
    }
}

/// A road read along a run, the way a master reads it: `height(t)` is
/// [`RoadProfile::height`] at `t`, to rounding, for any sequence of times (tested against the
/// direct sum to 1e-12 m); it is what makes the random road cheap. A run at a fixed step (to
/// rounding) advances the random road's harmonics by a rotation each step, one complex product
/// instead of a `sin`, and computes them directly again every 128 steps so that rounding cannot
/// drift; any other time (the first reads, a new step size, times out of order) is the direct
/// sum, and a time equal to the last returns the last height. The cache only makes reads
/// cheaper: a new cursor at any point of a run continues with the same heights to rounding.
/// The other roads cost a few operations and are evaluated directly.
#[derive(Clone, Debug)]
pub struct RoadCursor {
    road: RoadProfile,
    /// The random road's last time read (NaN: none yet), its height, and the step that
    /// reached it.
    time: f64,
    height: f64,
    #[cfg(feature = "alloc")]
    step: f64,
    #[cfg(feature = "alloc")]
    phasors: Phasors,
}

impl RoadCursor {
    /// A cursor on `road` that has read nothing yet.
    pub fn new(road: RoadProfile) -> Self {
        Self {
            #[cfg(feature = "alloc")]
            phasors: match &road {
                RoadProfile::Random(r) => Phasors::new(r),
                _ => Phasors::default(),
            },
            road,
            time: f64::NAN,
            height: f64::NAN,
            #[cfg(feature = "alloc")]
            step: f64::NAN,
        }
    }

    /// The road it reads.
    pub fn road(&self) -> &RoadProfile {
        &self.road
    }

    /// Road height at time `t` \[m\]; the cursor moves to `t`.
    pub fn height(&mut self, t: f64) -> f64 {
        self.move_to(t);
        self.peek(t)
    }

    /// Moves the cursor to `t`, where [`RoadCursor::peek`] then reads the random road's height
    /// without computing it again.
    #[inline]
    pub fn move_to(&mut self, t: f64) {
        #[cfg(feature = "alloc")]
        if let RoadProfile::Random(r) = &self.road {
            if t != self.time {
                let step = t - self.time;
                self.height = self.phasors.advance(r, t, step, self.step);
                (self.time, self.step) = (t, step);
            }
        }
        #[cfg(not(feature = "alloc"))]
        let _ = t;
    }

    /// Road height at time `t` \[m\] without moving the cursor: the random road's height at
    /// the cursor's time, else the direct evaluation.
    #[inline]
    pub fn peek(&self, t: f64) -> f64 {
        if t == self.time { self.height } else { self.road.height(t) }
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

/// The road's parameters as the `RoadProfile` FMU (and the sweep driver, which mirrors it)
/// take them: the integers as given, before their ranges are checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadParams {
    /// 0 flat, 1 half-sine bump, 2 bench cam, 3 ISO 8608 random road.
    pub profile: i64,
    /// The bump (profile 1).
    pub bump: HalfSineBump,
    /// The cam (profile 2).
    pub cam: Cam,
    /// ISO 8608 class 0 (A) to 7 (H) (profile 3).
    pub road_class: i64,
    /// Vehicle speed over the random road \[m/s\] (profile 3).
    pub vehicle_speed: f64,
    /// Seed of the random road's phases, >= 0 (profile 3).
    pub seed: i64,
    /// Number of harmonics of the random road, 1 to [`MAX_HARMONICS`] (profile 3).
    pub harmonics: i64,
}

impl Default for RoadParams {
    /// The FMU's defaults: the half-sine bump, and the default [`Iso8608`] road's integers.
    fn default() -> Self {
        let iso = Iso8608::default();
        Self {
            profile: 1,
            bump: HalfSineBump::default(),
            cam: Cam::default(),
            road_class: iso.class as i64,
            vehicle_speed: iso.speed,
            seed: iso.seed as i64,
            harmonics: iso.harmonics.into(),
        }
    }
}

/// Why [`RoadProfile::from_params`] rejected a parameter set.
#[derive(Clone, Debug, PartialEq)]
pub enum RoadParamError {
    /// An integer parameter out of its range.
    Integer {
        /// Name of the parameter (as in the FMU variable names).
        name: &'static str,
        /// The rejected value.
        value: i64,
        /// What was expected.
        expected: &'static str,
    },
    /// A real parameter rejected by [`RoadProfile::validate`] or [`RandomRoad::new`].
    Param(ParamError),
}

impl fmt::Display for RoadParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Integer { name, value, expected } => {
                write!(f, "parameter {name} = {value} is invalid: expected {expected}")
            }
            Self::Param(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for RoadParamError {}

impl From<ParamError> for RoadParamError {
    fn from(e: ParamError) -> Self {
        Self::Param(e)
    }
}

#[cfg(feature = "alloc")]
impl RoadProfile {
    /// The road of `p`, validated: the mapping of the `RoadProfile` FMU's parameters, with its
    /// messages for invalid ones (the integers' checked here, the reals' by
    /// [`RandomRoad::new`] and [`RoadProfile::validate`]).
    pub fn from_params(p: &RoadParams) -> Result<Self, RoadParamError> {
        let invalid = |name, value, expected| RoadParamError::Integer { name, value, expected };
        let road = match p.profile {
            0 => RoadProfile::Flat,
            1 => RoadProfile::HalfSineBump(p.bump),
            2 => RoadProfile::Cam(p.cam),
            3 => {
                let class = i32::try_from(p.road_class)
                    .ok()
                    .and_then(RoadClass::from_index)
                    .ok_or_else(|| invalid("road_class", p.road_class, "0 (A) to 7 (H)"))?;
                let seed = u64::try_from(p.seed).map_err(|_| invalid("seed", p.seed, "a value >= 0"))?;
                let harmonics =
                    u32::try_from(p.harmonics).map_err(|_| invalid("harmonics", p.harmonics, "1 to 100000"))?;
                let iso = Iso8608 { class, speed: p.vehicle_speed, seed, harmonics };
                RoadProfile::Random(RandomRoad::new(&iso)?)
            }
            other => return Err(invalid("profile", other, "0 flat, 1 bump, 2 cam or 3 random")),
        };
        road.validate()?;
        Ok(road)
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
    fn from_params_maps_the_fmu_parameters_and_names_the_invalid_one() {
        use alloc::string::ToString;
        let iso = Iso8608::default();
        let p = RoadParams { profile: 3, ..RoadParams::default() };
        assert_eq!(RoadProfile::from_params(&p), Ok(RoadProfile::Random(RandomRoad::new(&iso).unwrap())));
        assert_eq!(RoadProfile::from_params(&RoadParams { profile: 0, ..p }), Ok(RoadProfile::Flat));
        assert_eq!(
            RoadProfile::from_params(&RoadParams { profile: 1, ..p }),
            Ok(RoadProfile::HalfSineBump(HalfSineBump::default()))
        );
        assert_eq!(RoadProfile::from_params(&RoadParams { profile: 2, ..p }), Ok(RoadProfile::Cam(Cam::default())));
        let message = |q: RoadParams| RoadProfile::from_params(&q).unwrap_err().to_string();
        assert_eq!(
            message(RoadParams { profile: 4, ..p }),
            "parameter profile = 4 is invalid: expected 0 flat, 1 bump, 2 cam or 3 random"
        );
        assert_eq!(
            message(RoadParams { road_class: 8, ..p }),
            "parameter road_class = 8 is invalid: expected 0 (A) to 7 (H)"
        );
        assert_eq!(message(RoadParams { seed: -1, ..p }), "parameter seed = -1 is invalid: expected a value >= 0");
        assert_eq!(
            message(RoadParams { harmonics: -1, ..p }),
            "parameter harmonics = -1 is invalid: expected 1 to 100000"
        );
        let speed = RandomRoad::new(&Iso8608 { speed: 0.0, ..iso }).unwrap_err().to_string();
        assert_eq!(message(RoadParams { vehicle_speed: 0.0, ..p }), speed);
        let frequency = RoadProfile::HalfSineBump(HalfSineBump { frequency: 0.0, ..HalfSineBump::default() });
        let frequency = frequency.validate().unwrap_err().to_string();
        let bump = HalfSineBump { frequency: 0.0, ..HalfSineBump::default() };
        assert_eq!(message(RoadParams { profile: 1, bump, ..p }), frequency);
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

/// [`RoadCursor`] against the definition: a sum of the same harmonics written out here, for
/// the times a master reads the road at.
#[cfg(all(test, feature = "alloc"))]
mod cursor_tests {
    use super::*;
    use alloc::vec::Vec;

    /// Largest difference accepted from the direct sum \[m\].
    const TOLERANCE: f64 = 1e-12;
    const H: f64 = 1e-3;
    const K: usize = 2000; // 2 s at 1 ms

    /// The definition, independently of `RandomRoad`: sum of a*sin(w*t + phi), less that at t = 0.
    fn direct(road: &RandomRoad, t: f64) -> f64 {
        let sum = |t: f64| road.harmonics().map(|(a, w, phi)| a * (w * t + phi).sin()).sum::<f64>();
        sum(t) - sum(0.0)
    }

    /// A worst-case bound of the direct sum's own rounding error at `t` \[m\]: each argument
    /// `w*t + phi` rounded twice, `sin` and the product to an ulp, and the sums of n terms (here
    /// and at t = 0) to (n - 1) ulps of the sum of the amplitudes. A height within it of the
    /// direct sum is as good as the direct sum. Well under TOLERANCE on these roads (class C:
    /// 1.3e-14 m at 2 s).
    fn rounding_bound(road: &RandomRoad, t: f64) -> f64 {
        let u = f64::EPSILON / 2.0;
        let n = road.harmonics().len() as f64;
        let terms: f64 = road.harmonics().map(|(a, w, phi)| a * (2.0 * (w * t).abs() + phi.abs() + 2.0)).sum();
        let amplitudes: f64 = road.harmonics().map(|(a, _, _)| a).sum();
        u * (terms + 2.0 * (n - 1.0) * amplitudes)
    }

    fn random_road(class: RoadClass, speed: f64, seed: u64) -> RandomRoad {
        RandomRoad::new(&Iso8608 { class, speed, seed, harmonics: 200 }).unwrap()
    }

    /// Reads `road` at `times` through one cursor, checking each height against the direct sum:
    /// within TOLERANCE and within the direct sum's own rounding bound. Returns the largest
    /// difference and the share of reads that differ from the direct sum in some bit (rotated,
    /// not evaluated directly).
    fn compare(road: &RandomRoad, times: impl IntoIterator<Item = f64>) -> (f64, f64) {
        let mut cursor = RoadCursor::new(RoadProfile::Random(road.clone()));
        let (mut worst, mut rotated, mut n) = (0.0_f64, 0, 0);
        for t in times {
            let (fast, exact) = (cursor.height(t), direct(road, t));
            let difference = (fast - exact).abs();
            assert!(difference <= TOLERANCE.min(rounding_bound(road, t)), "at {t} s: {fast} vs {exact}");
            worst = worst.max(difference);
            rotated += usize::from(fast != exact);
            n += 1;
        }
        (worst, rotated as f64 / n as f64)
    }

    /// Times a fixed-step master reads: k*h (the native loop), t + h summed (a master that adds
    /// its steps) and the FMU's current time + step (cosim_master's).
    fn fixed_steps() -> [Vec<f64>; 3] {
        let multiples = (0..=K).map(|k| k as f64 * H).collect();
        let summed = (0..=K).scan(0.0, |t, _| Some(core::mem::replace(t, *t + H))).collect();
        let after_step = (0..=K).map(|k| if k == 0 { 0.0 } else { (k - 1) as f64 * H + H }).collect();
        [multiples, summed, after_step]
    }

    /// Reads `road` at each of [`fixed_steps`]' series of times through a fresh cursor: all on
    /// the definition, and most reads rotations (otherwise this would test the direct sum
    /// against itself). `what` names the road in the failure messages.
    fn assert_fixed_steps_rotate_on_the_definition(road: &RandomRoad, what: core::fmt::Arguments<'_>) {
        for times in fixed_steps() {
            let (worst, rotated) = compare(road, times);
            assert!(worst <= TOLERANCE, "{what}: {worst:e} m");
            assert!(rotated > 0.9, "{what}: only {rotated} of the reads were rotated");
        }
    }

    fn rng() -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(30)
    }

    fn uniform(rng: &mut ChaCha8Rng, low: f64, high: f64) -> f64 {
        low + (high - low) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    #[test]
    fn fixed_steps_rotate_and_stay_on_the_definition() {
        let road = random_road(RoadClass::C, 20.0, 1);
        assert_fixed_steps_rotate_on_the_definition(&road, format_args!("class C, 20 m/s, seed 1"));
    }

    #[test]
    fn a_long_run_does_not_drift() {
        // 100 s at 1 ms: 10^5 reads, the phasors computed directly again every 128.
        let road = random_road(RoadClass::C, 20.0, 1);
        let (_, rotated) = compare(&road, (0..=100_000).map(|k| k as f64 * H));
        assert!(rotated > 0.9, "only {rotated} of the reads were rotated");
        // Where drift would show first: each rotation rounds a phasor's length by an ulp or
        // two, and after 10^5 rotations without a direct evaluation it would be ~1e-11 off.
        let mut cursor = RoadCursor::new(RoadProfile::Random(road.clone()));
        let mut worst = 0.0_f64;
        for k in 0..=100_000 {
            cursor.height(k as f64 * H);
            for b in cursor.phasors.blocks.iter().filter(|_| cursor.phasors.live) {
                for l in (0..LANES).filter(|&l| b.amplitude[l] > 0.0) {
                    worst = worst.max(((b.re[l] * b.re[l] + b.im[l] * b.im[l]).sqrt() / b.amplitude[l] - 1.0).abs());
                }
            }
        }
        assert!(worst < 1e-13, "a phasor's length drifted by {worst:e}");
    }

    #[test]
    fn every_class_and_speed_stays_on_the_definition() {
        // The studies' random road is class C at 20 m/s (robustness.toml's iso_c, docs/sweeps.md's
        // figure); every class, and slower and faster, for margin.
        for class in RoadClass::ALL {
            for speed in [5.0, 20.0, 40.0] {
                for seed in [1, 7] {
                    let road = random_road(class, speed, seed);
                    let what = format_args!("class {class:?}, {speed} m/s, seed {seed}");
                    assert_fixed_steps_rotate_on_the_definition(&road, what);
                }
            }
        }
    }

    #[test]
    fn random_times_out_of_order_are_the_definition() {
        let road = random_road(RoadClass::C, 20.0, 1);
        let mut rng = rng();
        let times: Vec<f64> = (0..K).map(|_| uniform(&mut rng, 0.0, 2.0)).collect();
        let (worst, _) = compare(&road, times.iter().copied());
        assert!(worst <= TOLERANCE, "{worst:e} m");
        // A Model Exchange solver's pattern: forward in small steps, back to retry, the same
        // time twice.
        let mut t = 0.0;
        let mut probes = Vec::new();
        for _ in 0..K {
            let h = uniform(&mut rng, 1e-5, 2e-3);
            probes.extend([t + h, t + h / 2.0, t + h, t + 0.3 * h]);
            t += h;
        }
        let (worst, _) = compare(&road, probes);
        assert!(worst <= TOLERANCE, "{worst:e} m");
    }

    #[test]
    fn variable_steps_are_the_definition() {
        let road = random_road(RoadClass::C, 20.0, 1);
        let mut rng = rng();
        // A new step every time.
        let times: Vec<f64> =
            (0..K).scan(0.0, |t, _| Some(core::mem::replace(t, *t + uniform(&mut rng, 1e-4, 2e-3)))).collect();
        let (worst, _) = compare(&road, times);
        assert!(worst <= TOLERANCE, "{worst:e} m");
        // Runs of a few steps of one size among three (a rotation each, computed when the size
        // changes), and of a size that differs from the last in its last bits.
        let mut times = vec![0.0];
        let mut t: f64 = 0.0;
        while times.len() < K {
            let h = [1e-3, 5e-4, 2.5e-3][(rng.next_u64() % 3) as usize];
            for _ in 0..(2 + rng.next_u64() % 20) {
                t += if rng.next_u64() % 2 == 0 { h } else { h * (1.0 + 4.0 * f64::EPSILON) };
                times.push(t);
            }
        }
        let (worst, rotated) = compare(&road, times);
        assert!(worst <= TOLERANCE, "{worst:e} m");
        assert!(rotated > 0.5, "only {rotated} of the reads were rotated");
    }

    #[test]
    fn a_cursor_started_mid_run_continues_on_the_definition() {
        // What an FMU restored from a state does: a fresh cursor from t1 on, the same steps.
        let road = random_road(RoadClass::C, 20.0, 1);
        let mut whole = RoadCursor::new(RoadProfile::Random(road.clone()));
        let heights: Vec<f64> = (0..=K).map(|k| whole.height(k as f64 * H)).collect();
        for start in [1, 250, 777, 1999] {
            let mut resumed = RoadCursor::new(RoadProfile::Random(road.clone()));
            for (k, &h) in heights.iter().enumerate().skip(start) {
                let t = k as f64 * H;
                let height = resumed.height(t);
                assert!((height - direct(&road, t)).abs() <= TOLERANCE, "from {start}: at {t} s");
                assert!((height - h).abs() <= TOLERANCE, "from {start}: at {t} s");
            }
        }
    }

    #[test]
    fn a_repeated_time_and_a_peek_return_the_last_height() {
        let road = random_road(RoadClass::C, 20.0, 1);
        let mut cursor = RoadCursor::new(RoadProfile::Random(road.clone()));
        for k in 0..300 {
            let t = k as f64 * H;
            let height = cursor.height(t);
            assert_eq!(cursor.height(t), height);
            assert_eq!(cursor.peek(t), height);
            // Elsewhere a peek is the definition and does not move the cursor.
            assert_eq!(cursor.peek(t + 0.5), road.height(t + 0.5));
        }
        assert_eq!(cursor.height(0.0), road.height(0.0));
    }

    #[test]
    fn the_other_roads_read_through_a_cursor_as_defined() {
        for road in
            [RoadProfile::Flat, RoadProfile::HalfSineBump(HalfSineBump::default()), RoadProfile::Cam(Cam::default())]
        {
            let mut cursor = RoadCursor::new(road.clone());
            for k in 0..=K {
                let t = k as f64 * H;
                assert_eq!(cursor.height(t).to_bits(), road.height(t).to_bits());
            }
        }
    }
}
