//! The computed outputs (the accelerations and the coil's rate) through the C boundary, by the
//! one-value fast path and by the many-value path: before initialisation they follow the
//! parameters as they are set, and at rest they are `B u`.

use fmi_export::ffi::testing::{TestInstance, vr};
use fmi_export::ffi::types::fmi2OK;

type M = vcm_quarter_car::VcmQuarterCar;

const RATES: [&str; 3] = ["body_acceleration", "wheel_acceleration", "coil_current_rate"];

/// The rates read one at a time and all at once; both must agree.
fn rates(i: &TestInstance) -> [f64; 3] {
    let one_by_one = RATES.map(|name| i.get_real(&[vr::<M>(name)])[0]);
    let together = i.get_real(&RATES.map(vr::<M>));
    assert_eq!(one_by_one.map(f64::to_bits).to_vec(), together.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    one_by_one
}

/// At rest the rates are `B u`: no body acceleration, `Kt/mw xr` at the wheel, `va/La` in the coil.
fn at_rest(kt: f64, mw: f64, la: f64, va: f64, xr: f64) -> [f64; 3] {
    [0.0, kt / mw * xr, 1.0 / la * va]
}

#[test]
fn rates_before_initialisation_follow_the_parameters_as_they_are_set() {
    let (va, xr, kt) = (3.0, 0.01, 48000.0); // tire_stiffness keeps its start value
    let set = |i: &TestInstance, name: &str, value: f64| assert_eq!(i.set_real(&[vr::<M>(name)], &[value]), fmi2OK);
    let mut seen = Vec::new();
    let i = TestInstance::initialized("rates", 0.0, |i| {
        set(i, "voltage", va);
        set(i, "road_height", xr);
        seen.push((rates(i), at_rest(kt, 1.6, 4.2e-3, va, xr)));
        // A fixed parameter goes through the table's path; the rates must see it at once.
        set(i, "wheel_mass", 2.5);
        set(i, "coil_inductance", 0.04);
        seen.push((rates(i), at_rest(kt, 2.5, 0.04, va, xr)));
    });
    // Initialised, still at rest: the plant's own matrices, the same numbers.
    seen.push((rates(&i), at_rest(kt, 2.5, 0.04, va, xr)));
    for (k, (got, expected)) in seen.iter().enumerate() {
        assert_eq!(got, expected, "reading {k}");
    }
    assert_ne!(seen[0].0, seen[1].0, "setting the parameters changed the rates");
}

#[test]
fn after_a_step_a_rate_is_its_row_of_the_derivative() {
    // The wheel's rate is the derivative of its velocity: over a short step the change of the
    // velocity divided by the step approaches the mean of the rates at both ends.
    let i = TestInstance::initialized("rates", 0.0, |_| {});
    let (v, a) = (vr::<M>("wheel_velocity"), vr::<M>("wheel_acceleration"));
    assert_eq!(i.set_real(&[vr::<M>("road_height")], &[0.01]), fmi2OK);
    let h = 1e-6;
    let (v0, a0) = (i.get_real(&[v])[0], i.get_real(&[a])[0]);
    assert_eq!(i.do_step(0.0, h), fmi2OK);
    let (v1, a1) = (i.get_real(&[v])[0], i.get_real(&[a])[0]);
    let mean = 0.5 * (a0 + a1);
    assert!(((v1 - v0) / h - mean).abs() <= 1e-6 * mean.abs(), "{} vs {mean}", (v1 - v0) / h);
}
