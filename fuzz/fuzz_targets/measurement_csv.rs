//! Fuzz target: `tractive::fuzzing::measurement_csv` (see its documentation and docs/fuzzing.md).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| tractive::fuzzing::measurement_csv(data));
