//! Fuzz target: `tractive::fuzzing::cycle_csv` (see its documentation and docs/fuzzing.md).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| tractive::fuzzing::cycle_csv(data));
