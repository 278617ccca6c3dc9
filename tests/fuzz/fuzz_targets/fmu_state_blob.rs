//! libFuzzer's entry: see `fmu_fuzz::blob`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fmu_fuzz::blob::run(data));
