//! PidController at scale through its C boundary: 1000 instances stepped from 8 threads, freed in a
//! shuffled order (see `fmi_export::ffi::testing::checks::a_thousand_instances_on_eight_threads`),
//! alone in this test binary because it counts the whole process's heap.

fmi_export::scale_check!(pid_controller::PidController);
