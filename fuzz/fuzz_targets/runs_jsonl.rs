//! Fuzz target: see `appraise_experiments::fuzzing::runs_jsonl`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    appraise_experiments::fuzzing::runs_jsonl(data);
});
