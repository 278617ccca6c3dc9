//! The ISO 8608 road through RoadProfile's C boundary, against a sum of the same harmonics
//! written here: fixed steps, another start time, variable steps, FMU states restored in the
//! same and in a fresh instance (also serialized), reset. The FMU reads the road through a
//! cursor that advances the harmonics step by step; the heights must be the definition's to
//! rounding whatever the master does.

use fmi_export::ffi::testing::{TestInstance, vr};
use fmi_export::ffi::*;
use road_profile::RoadProfile;
use vcm_adrc::road::{Iso8608, RandomRoad, RoadClass};

/// Largest difference accepted from the direct sum \[m\] (measured: below 1e-15 m on class C).
const TOLERANCE: f64 = 1e-12;
const H: f64 = 1e-3;

/// The road's parameters as the FMU gets them.
#[derive(Clone, Copy)]
struct Road {
    class: RoadClass,
    speed: f64,
    seed: u64,
}

const STUDIES: Road = Road { class: RoadClass::C, speed: 20.0, seed: 1 }; // robustness.toml's iso_c

impl Road {
    /// Sum of a*sin(w*t + phi) over the harmonics, less that at t = 0.
    fn direct(self, t: f64) -> f64 {
        let road = RandomRoad::new(&Iso8608 { class: self.class, speed: self.speed, seed: self.seed, harmonics: 200 })
            .expect("valid parameters");
        let sum = |t: f64| road.harmonics().map(|(a, w, phi)| a * (w * t + phi).sin()).sum::<f64>();
        sum(t) - sum(0.0)
    }

    /// An instance of RoadProfile on this road, initialised at `start`.
    fn instance(self, start: f64) -> TestInstance {
        TestInstance::initialized("road", start, |i| self.set(i))
    }

    fn set(self, i: &TestInstance) {
        let parameters = [("profile", 3), ("road_class", self.class as i32), ("seed", self.seed as i32)];
        for (name, value) in parameters {
            assert_eq!(i.set_integer(&[vr::<RoadProfile>(name)], &[value]), fmi2OK);
        }
        assert_eq!(i.set_real(&[vr::<RoadProfile>("vehicle_speed")], &[self.speed]), fmi2OK);
    }
}

fn height(i: &TestInstance) -> f64 {
    i.get_real(&[vr::<RoadProfile>("road_height")])[0]
}

/// Steps `i` from `t` by each of `steps`, reading the road after each; checks every height
/// against the direct sum and returns them with the share that differ from it in some bit (so
/// went through the cursor's rotations rather than the direct sum).
fn run(road: Road, i: &TestInstance, mut t: f64, steps: impl IntoIterator<Item = f64>) -> (Vec<f64>, f64) {
    let mut heights = Vec::new();
    let mut rotated = 0;
    for h in steps {
        assert_eq!(i.do_step(t, h), fmi2OK, "{:?}", i.log().last());
        t += h;
        let (x, exact) = (height(i), road.direct(t));
        assert!((x - exact).abs() <= TOLERANCE, "at {t} s: {x} against {exact}");
        rotated += usize::from(x != exact);
        heights.push(x);
    }
    let share = rotated as f64 / heights.len().max(1) as f64;
    (heights, share)
}

fn fixed(n: usize) -> impl Iterator<Item = f64> {
    std::iter::repeat_n(H, n)
}

#[test]
fn fixed_steps_follow_the_definition() {
    for road in
        [STUDIES, Road { class: RoadClass::H, speed: 40.0, seed: 7 }, Road { class: RoadClass::A, speed: 5.0, seed: 3 }]
    {
        // 2 s at 1 ms, from 0 and from another start time.
        for start in [0.0, 0.3] {
            let i = road.instance(start);
            assert!((height(&i) - road.direct(start)).abs() <= TOLERANCE);
            let (_, rotated) = run(road, &i, start, fixed(2000));
            assert!(rotated > 0.9, "only {rotated} of the heights went through the cursor");
        }
    }
}

#[test]
fn variable_steps_follow_the_definition() {
    // A new step every time, and runs of steps of a few sizes.
    let mut x: u64 = 30;
    let mut random = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let i = STUDIES.instance(0.0);
    let steps: Vec<f64> = (0..1000).map(|_| 1e-4 + 2e-3 * random()).collect();
    run(STUDIES, &i, 0.0, steps.iter().copied());
    let t: f64 = steps.iter().sum();
    let runs: Vec<f64> = (0..100).flat_map(|k| std::iter::repeat_n([1e-3, 5e-4, 2e-3][k % 3], 3 + k % 17)).collect();
    let (_, rotated) = run(STUDIES, &i, t, runs);
    assert!(rotated > 0.5, "only {rotated} of the heights went through the cursor");
}

#[test]
fn a_restored_state_continues_on_the_definition() {
    let road = STUDIES;
    let i = road.instance(0.0);
    run(road, &i, 0.0, fixed(250));
    let state = i.get_state().expect("a state");
    let blob = i.serialize(state).expect("its bytes");
    let (reference, _) = run(road, &i, 0.25, fixed(750));
    // Into the same instance, twice (the second time after running past the end), then from
    // the bytes into a fresh instance that was never initialised.
    for _ in 0..2 {
        assert_eq!(i.set_state(state), fmi2OK, "{:?}", i.log().last());
        assert!((height(&i) - road.direct(0.25)).abs() <= TOLERANCE);
        let (again, rotated) = run(road, &i, 0.25, fixed(750));
        assert!(rotated > 0.9, "only {rotated} of the heights went through the cursor");
        for (a, b) in again.iter().zip(&reference) {
            assert!((a - b).abs() <= TOLERANCE);
        }
    }
    let fresh = TestInstance::new("restored");
    let copy = fresh.deserialize(&blob).expect("the bytes");
    assert_eq!(fresh.set_state(copy), fmi2OK, "{:?}", fresh.log().last());
    assert!((height(&fresh) - road.direct(0.25)).abs() <= TOLERANCE);
    run(road, &fresh, 0.25, fixed(750));
    // Restored, then steps of another size: a master that rolls back and retries smaller.
    assert_eq!(i.set_state(state), fmi2OK);
    run(road, &i, 0.25, std::iter::repeat_n(H / 4.0, 400));
}

#[test]
fn a_reset_instance_reads_its_new_road() {
    let i = STUDIES.instance(0.0);
    run(STUDIES, &i, 0.0, fixed(300));
    assert_eq!(i.reset(), fmi2OK);
    let other = Road { seed: 99, ..STUDIES };
    // SAFETY: a live instance, just reset.
    assert_eq!(unsafe { fmi2SetupExperiment(i.component(), 0, 0.0, 0.0, 0, 0.0) }, fmi2OK);
    assert_eq!(i.enter_initialization_mode(), fmi2OK);
    other.set(&i);
    assert_eq!(i.exit_initialization_mode(), fmi2OK);
    run(other, &i, 0.0, fixed(300));
}
