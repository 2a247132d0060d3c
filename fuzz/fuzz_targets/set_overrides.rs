//! Fuzz target: see `appraise_experiments::fuzzing::set_overrides`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    appraise_experiments::fuzzing::set_overrides(data);
});
