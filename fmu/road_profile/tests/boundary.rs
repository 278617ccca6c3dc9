//! RoadProfile through its own C boundary, as an importer calls it: threads, a thousand
//! instances, instantiate/free cycles and a long run (see `fmi_export::ffi::testing::checks`).

fmi_export::boundary_checks! {
    model: road_profile::RoadProfile,
    outputs: ["road_height"],
    long_run: 10_000_000,
    parameter: "bump_height",
    // No inputs: nothing to set.
    drive: |_, _| {},
}
