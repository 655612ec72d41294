//! The integration tests of `tractive-cli`, one test binary for all of them.
//!
//! Each file here is a module of this one crate (`autotests = false` in Cargo.toml): one file per
//! binary used to link the whole library (arrow, parquet, nalgebra) some forty times per build
//! profile, which filled CI's disk and spent minutes linking. A test in
//! `crates/tractive/tests/integration.rs` fails when a file here is not declared below. Run one
//! file's tests with
//! `cargo test -p tractive-cli --test integration <file>::`.

mod bad_input;
mod bad_input_more;
mod bad_input_newer;
mod bench;
mod cli;
mod fit;
mod fmu;
mod hardening;
mod perf;
mod python;
mod report;
mod rig;
mod signals;
mod sweep;
mod validate;
mod xil;
mod xil_run;
mod xil_slave;
