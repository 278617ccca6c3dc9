//! PidController through its own C boundary, as an importer calls it: threads, a thousand
//! instances, instantiate/free cycles and a long run (see `fmi_export::ffi::testing::checks`).

use fmi_export::ffi::testing::vr;

type M = pid_controller::PidController;

fmi_export::boundary_checks! {
    model: pid_controller::PidController,
    outputs: ["voltage"],
    long_run: 10_000_000,
    parameter: "sample_time",
    drive: |i, k| {
        // A measurement that settles on the reference, so the controller stays bounded.
        let (reference, measured) = (vr::<M>("reference"), vr::<M>("measured_displacement"));
        i.set_real(&[reference, measured], &[0.02, 0.02 * (1.0 - (-(k as f64) * 0.01).exp())]);
    },
}
