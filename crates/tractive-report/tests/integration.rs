//! The integration tests of `tractive-report`, one test binary for all of them.
//!
//! Each file here is a module of this one crate (`autotests = false` in Cargo.toml): one file per
//! binary used to link the whole library (arrow, parquet, nalgebra) some forty times per build
//! profile, which filled CI's disk and spent minutes linking. A test in
//! `crates/tractive/tests/integration.rs` fails when a file here is not declared below. Run one
//! file's tests with
//! `cargo test -p tractive-report --test integration <file>::`.

mod bench;
mod browser;
mod common;
mod compare;
mod long_run;
mod recorder;
mod report;
