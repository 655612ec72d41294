//! The integration tests of `tractive-cli`, one test binary for all of them.
//!
//! Each file here is a module of this one crate (`autotests = false` in Cargo.toml): one file per
//! binary used to link the whole library (arrow, parquet, nalgebra) some forty times per build
//! profile, which filled CI's disk and spent minutes linking. Run one file's tests with
//! `cargo test -p tractive-cli --test integration <file>::`.

mod bad_input;
mod bad_input_more;
mod bench;
mod cli;
mod fit;
mod fmu;
mod hardening;
mod perf;
mod report;
mod rig;
mod signals;
mod sweep;
mod validate;
mod xil;
mod xil_run;
mod xil_slave;

/// A test file that is not declared above would never run: every `tests/*.rs` must be a module here.
#[test]
fn every_test_file_is_a_module_of_this_binary() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let root = std::fs::read_to_string(dir.join("integration.rs")).unwrap();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else { continue };
        if path.extension().is_some_and(|e| e == "rs")
            && stem != "integration"
            && !root.contains(&format!("\nmod {stem};\n"))
        {
            missing.push(stem.to_string());
        }
    }
    assert!(missing.is_empty(), "tests/integration.rs does not declare: {missing:?}");
}
