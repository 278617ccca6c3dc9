//! The controllers in `f32` against `f64` in the closed loop with the `f64` plant, at the
//! paper's 1 ms, on every scenario (the table of `src/bin/single_precision.rs`, whose rows these
//! tests assert on), and why Han's ADRC with Table 3's gains holds up in single precision.

#![cfg(feature = "alloc")]

// The table's code, shared with the bin that prints it (its `main` is unused here).
#[allow(dead_code)]
#[path = "../src/bin/single_precision.rs"]
mod table;

use vcm_adrc::adrc::{Adrc, AdrcParams, AdrcState, Fal};
use vcm_adrc::control::Controller;
use vcm_adrc::plant::PlantParams;
use vcm_adrc::simulate::{Scenario, simulate};

use table::H;

/// A relative difference, 0 for 0 against 0.
fn relative(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / a.abs().max(b.abs()) }
}

/// Every controller's f32 run stays next to its f64 one: the figures within 1e-5 (relative; the
/// largest measured is 1.1e-6, ADRC's peak voltage on the step), the same settling times, and at
/// every sample within 100 nm of body displacement (measured at most 28 nm, LADRC's step; the
/// bench sensor resolves 20 um) and 2 mV of command (measured at most 0.84 mV, ADRC's step,
/// under 3 LSB of the bench's 16-bit +-10 V output). The traces do differ, which they would not
/// if the `f32` controllers computed in `f64`.
#[test]
fn f32_controllers_stay_within_rounding_of_f64_on_every_scenario() {
    let rows = table::rows().expect("no run diverges in either precision");
    std::println!("{}", table::markdown(&rows));
    assert_eq!(rows.len(), 12);
    for r in &rows {
        let name = format!("{} {}", r.controller.name(), r.scenario);
        let (a, b) = (&r.f64, &r.f32);
        for (what, x, y) in [
            ("peak body displacement", a.peak_body_displacement, b.peak_body_displacement),
            ("peak voltage", a.peak_voltage, b.peak_voltage),
            ("rms body acceleration", a.rms_body_acceleration, b.rms_body_acceleration),
        ] {
            assert!(relative(x, y) <= 1e-5, "{name}: {what} {x} (f64) vs {y} (f32)");
        }
        assert_eq!(a.settling_time_2, b.settling_time_2, "{name}");
        assert_eq!(a.settling_time_5, b.settling_time_5, "{name}");
        assert!(r.body_difference <= 1e-7, "{name}: body {:e} m", r.body_difference);
        assert!(r.voltage_difference <= 2e-3, "{name}: voltage {:e} V", r.voltage_difference);
        assert!(r.body_difference > 0.0 && r.voltage_difference > 0.0, "{name}: f32 identical to f64");
    }
}

/// What each sample of an ADRC sees and keeps: the innovation e = z1 - y (from the old z1) and
/// the state after the sample.
struct Recorded<F: vcm_adrc::math::Real> {
    adrc: Adrc<F>,
    log: Vec<(F, AdrcState<F>)>,
}

impl<F: vcm_adrc::math::Real> Controller for Recorded<F> {
    fn step(&mut self, setpoint: f64, measurement: f64, h: f64) -> f64 {
        let e = self.adrc.state().eso.z1 - F::from_f64(measurement);
        let u = self.adrc.step(setpoint, measurement, h);
        self.log.push((e, *self.adrc.state()));
        u
    }

    fn reset(&mut self) {}
}

fn recorded<F: vcm_adrc::math::Real>(scenario: &Scenario) -> Vec<(F, AdrcState<F>)> {
    let params = AdrcParams { voltage_limit: scenario.voltage_limit, ..AdrcParams::for_sample_time(H) };
    let mut adrc = Recorded { adrc: Adrc::<F>::with_precision(params).unwrap(), log: Vec::new() };
    simulate(&PlantParams::default(), &mut adrc, scenario, H).unwrap();
    adrc.log
}

/// The critical case, the step's steady state at 20 mm: the f64 observer's innovation
/// e = z1 - y is below the spacing of f32 numbers there (2^-29 m = 1.9e-9 m; median 9e-10 m in
/// the first second, exactly 0 later, where the f64 observer has converged to the bit), so
/// the f32 cancellation z1 - y leaves nothing: e is exactly 0 in most samples and otherwise a
/// few ulps, all rounding. The observer is blind there, but not lost: it is a stable loop, so
/// the rounding stays bounded (no drift over 10 s), and z3's increments never fall below z3's
/// own ulp, because the large beta03 makes even the smallest one, h*beta03*fal(1 ulp of y),
/// about 48 ulps of z3 (no swamping until |z3| reaches 2^24 times that, 770 m/s2).
#[test]
fn adrc_f32_observer_is_blind_in_the_steps_steady_state_but_bounded() {
    let scenario = Scenario { duration: 10.0, ..Scenario::step() };
    let (double, single) = (recorded::<f64>(&scenario), recorded::<f32>(&scenario));
    let ulp_y = f64::from(0.02f32.next_up() - 0.02f32);
    assert_eq!(ulp_y, 2f64.powi(-29));
    // After the transient (0.5 s on), the f64 innovation is below f32's resolution ...
    let settled = 500..double.len();
    let mut e64: Vec<f64> = settled.clone().map(|k| double[k].0.abs()).collect();
    e64.sort_by(f64::total_cmp);
    let median = e64[e64.len() / 2];
    // ... and the f32 one is zero in most samples.
    let zero = settled.clone().filter(|&k| single[k].0 == 0.0).count() as f64 / settled.len() as f64;
    std::println!("steady state: median |e| in f64 {median:e} m (f32 ulp of y {ulp_y:e} m); e = 0 in f32 in {zero:.3}");
    assert!(median < ulp_y, "{median:e}");
    assert!(zero > 0.5, "{zero}");
    // The estimates stay close all the same, and as close after 10 s as after 1 s.
    let z_difference = |range: core::ops::Range<usize>| {
        let mut worst = [0.0f64; 3];
        for k in range {
            let (a, b) = (double[k].1.eso, single[k].1.eso);
            for (w, d) in worst.iter_mut().zip([a.z1 - b.z1 as f64, a.z2 - b.z2 as f64, a.z3 - b.z3 as f64]) {
                *w = w.max(d.abs());
            }
        }
        worst
    };
    let (first, rest) = (z_difference(0..1001), z_difference(1001..double.len()));
    std::println!("|z_f32 - z_f64| (z1 [m], z2 [m/s], z3 [m/s2]): first second {first:?}, the next 9 s {rest:?}");
    // Measured: 1.8e-8 m, 1.1e-6 m/s, 1.0e-4 m/s2 (of an |z3| up to 11 m/s2) in the first second.
    for (w, bound) in first.iter().zip([5e-8, 5e-6, 5e-4]) {
        assert!(*w <= bound, "{first:?}");
    }
    for (later, early) in rest.iter().zip(&first) {
        assert!(later <= &(2.0 * early), "drift: {rest:?} after {first:?}");
    }
    // No swamping: the smallest nonzero z3 increment against z3's ulp at its largest.
    let p = AdrcParams::for_sample_time(H);
    let fal2 = Fal::<f32>::new(p.alpha2, p.delta);
    let smallest = (H as f32) * (p.beta03 as f32) * fal2.eval(ulp_y as f32);
    let z3_max = single.iter().map(|(_, s)| s.eso.z3.abs()).fold(0.0f32, f32::max);
    let ulp_z3 = z3_max.next_up() - z3_max;
    std::println!("smallest z3 increment {smallest:e} m/s2, ulp of z3 at {z3_max} m/s2: {ulp_z3:e}");
    assert!(smallest > 16.0 * ulp_z3, "{smallest:e} vs {ulp_z3:e}");
}
