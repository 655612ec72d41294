//! The fuzz corpora on stable: every committed corpus input and crash reproducer
//! (`fuzz/corpus/<target>/`, `fuzz/regressions/<target>/`) goes through the same entry point its
//! fuzz target calls (`tractive::fuzzing`), and none may panic. This is the fuzzing smoke run CI
//! executes; the campaigns themselves need nightly (`fuzz/run-all.sh`, docs/fuzzing.md).

use std::path::{Path, PathBuf};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut v: Vec<PathBuf> =
        entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
    v.sort();
    v
}

#[test]
fn every_corpus_and_crash_input_loads_without_a_panic() {
    for (name, run) in tractive::fuzzing::TARGETS {
        let corpus = files(&fuzz_dir().join("corpus").join(name));
        assert!(corpus.len() >= 5, "fuzz/corpus/{name} holds {} inputs; the seeds are missing", corpus.len());
        let crashes = files(&fuzz_dir().join("regressions").join(name));
        for path in corpus.iter().chain(&crashes) {
            let data = std::fs::read(path).unwrap();
            let outcome = std::panic::catch_unwind(|| run(&data));
            assert!(outcome.is_ok(), "{name}: {} panics", path.display());
        }
    }
}

#[test]
fn every_target_has_a_fuzz_binary() {
    for (name, _) in tractive::fuzzing::TARGETS {
        let target = fuzz_dir().join("fuzz_targets").join(format!("{name}.rs"));
        let text = std::fs::read_to_string(&target).unwrap();
        assert!(text.contains(&format!("tractive::fuzzing::{name}(data)")), "{}", target.display());
    }
}
