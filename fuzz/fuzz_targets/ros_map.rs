//! Fuzz target: see `appraise_experiments::fuzzing::ros_map`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    appraise_experiments::fuzzing::ros_map(data);
});
