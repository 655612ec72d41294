//! The integration tests of `tractive`, one test binary for all of them.
//!
//! Each file here is a module of this one crate (`autotests = false` in Cargo.toml): one file per
//! binary used to link the whole library (arrow, parquet, nalgebra) some forty times per build
//! profile, which filled CI's disk and spent minutes linking. Run one file's tests with
//! `cargo test -p tractive --test integration <file>::`.

mod audit;
mod bad_input;
mod batch;
mod battery;
mod battery_limits;
mod bench;
mod closed_form;
mod control;
mod cosim;
mod cutoff;
mod cycles;
mod dc_machines;
mod drives;
mod dynamic;
mod dynamics_parts;
mod exp_midpoint;
mod fast_kernel;
mod fasthabits;
mod fit;
mod fuzz_corpus;
mod perf;
mod plant_parts;
mod pmsm;
mod preset_docs;
mod proptest_invariants;
mod recording;
mod rig;
mod rig_simulate;
mod snapshot;
mod speed_governor;
mod state_bytes;
mod sweep;
mod validate;
mod validation_cases;
mod xil_bench;
mod xil_scale;

/// A test file that is not declared in its crate's `tests/integration.rs` would never run: in
/// every crate of the workspace with such a binary, each `tests/*.rs` must be a module of it.
#[test]
fn every_test_file_is_a_module_of_its_crates_binary() {
    let crates = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut missing = Vec::new();
    for krate in std::fs::read_dir(&crates).unwrap() {
        let dir = krate.unwrap().path().join("tests");
        let Ok(root) = std::fs::read_to_string(dir.join("integration.rs")) else { continue };
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else { continue };
            if path.extension().is_some_and(|e| e == "rs")
                && stem != "integration"
                && !root.contains(&format!("\nmod {stem};\n"))
            {
                missing.push(path.display().to_string());
            }
        }
    }
    assert!(missing.is_empty(), "not declared in their tests/integration.rs: {missing:?}");
}
