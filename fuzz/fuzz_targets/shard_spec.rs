//! Fuzz target: see `appraise_experiments::fuzzing::shard_spec`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    appraise_experiments::fuzzing::shard_spec(data);
});
