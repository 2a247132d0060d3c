//! Fuzz target: see `appraise_experiments::fuzzing::config_json`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    appraise_experiments::fuzzing::config_json(data);
});
