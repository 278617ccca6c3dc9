//! VcmQuarterCar through its own C boundary, as an importer calls it: threads, a thousand
//! instances, instantiate/free cycles and a long run (see `fmi_export::ffi::testing::checks`).

use fmi_export::ffi::testing::vr;

type M = vcm_quarter_car::VcmQuarterCar;

fmi_export::boundary_checks! {
    model: vcm_quarter_car::VcmQuarterCar,
    outputs: ["body_displacement", "body_velocity", "body_acceleration", "wheel_displacement", "suspension_deflection", "tire_deflection", "coil_current"],
    long_run: 1_000_000,
    parameter: "body_mass",
    drive: |i, k| {
        let (voltage, road) = (vr::<M>("voltage"), vr::<M>("road_height"));
        i.set_real(&[voltage, road], &[5.0 * (k as f64 * 0.05).sin(), 0.01 * (k as f64 * 0.01).sin()]);
    },
}
