//! `measured_displacement` through the C boundary: with every sensor option off it is
//! `body_displacement` bit for bit; with the bench's sensor it is that displacement read by
//! `vcm_adrc::sensor` at the communication point's time; a bad setting fails initialisation
//! with its name; noise survives a save and restore.

use fmi_export::ffi::testing::{TestInstance, vr};
use fmi_export::ffi::types::{fmi2Error, fmi2OK};
use vcm_adrc::sensor::SensorParams;

type M = vcm_quarter_car::VcmQuarterCar;

fn set(i: &TestInstance, name: &str, value: f64) {
    assert_eq!(i.set_real(&[vr::<M>(name)], &[value]), fmi2OK, "{name}");
}

/// 300 steps of a 1 kHz-ish voltage ripple and a road bump; (true, measured) after each.
fn run(i: &TestInstance) -> Vec<(f64, f64)> {
    let (x, y) = (vr::<M>("body_displacement"), vr::<M>("measured_displacement"));
    (0..300)
        .map(|k| {
            let t = k as f64 * 1e-3;
            set(i, "voltage", 20.0 * (37.0 * t).sin());
            set(i, "road_height", if t > 0.1 { 0.01 } else { 0.0 });
            assert_eq!(i.do_step(t, 1e-3), fmi2OK);
            (i.get_real(&[x])[0], i.get_real(&[y])[0])
        })
        .collect()
}

#[test]
fn the_ideal_sensor_reads_the_body_displacement_bit_for_bit() {
    let i = TestInstance::initialized("ideal", 0.0, |_| {});
    let trace = run(&i);
    assert!(trace.iter().all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(trace.iter().any(|(x, _)| x.abs() > 1e-4), "the body moved");
}

#[test]
fn the_bench_sensor_reads_as_the_library_defines_it() {
    let noise = SensorParams { noise_std: 5e-6, noise_seed: 3, ..SensorParams::BENCH };
    let i = TestInstance::initialized("bench", 0.0, |i| {
        set(i, "sensor_resolution", noise.resolution);
        set(i, "sensor_range", noise.range);
        set(i, "sensor_noise", noise.noise_std);
        assert_eq!(i.set_integer(&[vr::<M>("sensor_seed"), vr::<M>("daq_bits")], &[3, 16]), fmi2OK);
    });
    let sensor = noise.validate().unwrap();
    let trace = run(&i);
    for (k, &(x, y)) in trace.iter().enumerate() {
        let t = (k + 1) as f64 * 1e-3;
        assert_eq!(y.to_bits(), sensor.read(x, t, 0.0).to_bits(), "step {k}");
        assert!((y - x).abs() < 10e-6 + 6.0 * 5e-6 + sensor.daq_step(), "step {k}: {x} read as {y}");
    }
    assert!(trace.iter().filter(|(x, y)| x != y).count() > 250, "the sensor changes readings");
}

#[test]
fn a_bad_sensor_setting_fails_initialisation_with_its_name() {
    let i = TestInstance::new("bad");
    set(&i, "sensor_resolution", -1e-6);
    assert_eq!(i.enter_initialization_mode(), fmi2OK);
    assert_eq!(i.exit_initialization_mode(), fmi2Error);
    let message = i.log().last().unwrap_or_default();
    assert!(message.contains("parameter sensor_resolution = -0.000001 is invalid"), "{message}");
}

/// Found by the get/set fuzz target: a negative `daq_bits` read back as -1 and was reported at
/// initialisation as 4294967295. It reads back as set and is refused as set.
#[test]
fn a_negative_daq_bits_reads_back_as_set_and_fails_initialisation() {
    let i = TestInstance::new("negative");
    let daq_bits = vr::<M>("daq_bits");
    assert_eq!(i.enter_initialization_mode(), fmi2OK);
    for bits in [-2090785242, -1, 0, 16, 33] {
        assert_eq!(i.set_integer(&[daq_bits], &[bits]), fmi2OK);
        let mut back = [0];
        assert_eq!(i.get_integer_into(&[daq_bits], &mut back), fmi2OK);
        assert_eq!(back[0], bits);
    }
    assert_eq!(i.set_integer(&[daq_bits], &[-5]), fmi2OK);
    assert_eq!(i.exit_initialization_mode(), fmi2Error);
    let message = i.log().last().unwrap_or_default();
    assert!(message.contains("parameter daq_bits = -5 is invalid: expected 0 (no DAQ) to 32 bits"), "{message}");
}

#[test]
fn noisy_readings_continue_after_a_restore() {
    let setup = |i: &TestInstance| {
        set(i, "sensor_noise", 2e-6);
        assert_eq!(i.set_integer(&[vr::<M>("sensor_seed")], &[11]), fmi2OK);
    };
    let a = TestInstance::initialized("a", 0.0, setup);
    let y = vr::<M>("measured_displacement");
    for k in 0..50 {
        assert_eq!(a.do_step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    let bytes = a.serialize(a.get_state().unwrap()).unwrap();
    let b = TestInstance::new("b");
    assert_eq!(b.set_state(b.deserialize(&bytes).unwrap()), fmi2OK);
    assert_eq!(b.get_real(&[y]), a.get_real(&[y]));
    for k in 50..60 {
        assert_eq!(a.do_step(k as f64 * 1e-3, 1e-3), fmi2OK);
        assert_eq!(b.do_step(k as f64 * 1e-3, 1e-3), fmi2OK);
        assert_eq!(b.get_real(&[y]), a.get_real(&[y]), "step {k}");
    }
}
