//! Fuzz target: `tractive::fuzzing::xil_bench_toml` (see its documentation and docs/fuzzing.md).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| tractive::fuzzing::xil_bench_toml(data));
