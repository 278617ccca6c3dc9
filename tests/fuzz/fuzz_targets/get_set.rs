//! libFuzzer's entry: see `fmu_fuzz::get_set`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fmu_fuzz::get_set::run(data));
