//! libFuzzer's entry: see `fmu_fuzz::calls`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fmu_fuzz::calls::run(data));
