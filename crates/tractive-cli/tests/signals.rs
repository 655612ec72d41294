//! SIGINT and SIGTERM against a release build (issue 15): killed during the simulation and during
//! the writes of long runs, `tractive run` leaves `--out` as it was (an earlier run's folder,
//! whole), no staging or temporary file beside it, exits 130 or 143 and says where it stopped.
//!
//! Release only — a debug build's runs are too slow to hit both phases in seconds
//! (`hardening.rs` has the debug-build variant): `cargo test --release -p tractive-cli --test integration signals::`.
#![cfg(unix)]

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tractive"))
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The staging folder of a run into `res`, once it exists.
/// From the last stderr line `stopped by SIGINT at t = 412.3 s of 1369 s (…), during the
/// simulation: nothing written, any earlier outputs as they were` (or `…: nothing written` before
/// any output was staged): the time and the span, s.
pub fn stopped_at(stderr: &str, signal: &str) -> Option<(f64, f64)> {
    let line = stderr.lines().last()?;
    let rest = line.strip_prefix(&format!("stopped by SIG{signal} at t = "))?;
    let (t, rest) = rest.split_once(" s of ")?;
    let (span, rest) = rest.split_once(" s (")?;
    let whole = [
        "), during the simulation: nothing written",
        "), during the simulation: nothing written, any earlier outputs as they were",
    ];
    whole.iter().any(|w| rest.ends_with(w)).then(|| Some((t.parse().ok()?, span.parse().ok()?)))?
}

fn staging(d: &Path) -> Option<std::path::PathBuf> {
    names(d).into_iter().find(|n| n.starts_with(".res.tractive-")).map(|n| d.join(n))
}

/// Bytes written into the staging so far.
fn staged_bytes(d: &Path) -> u64 {
    staging(d)
        .and_then(|s| std::fs::read_dir(s).ok())
        .map(|entries| entries.filter_map(|e| e.ok()?.metadata().ok()).map(|m| m.len()).sum())
        .unwrap_or(0)
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release build only: cargo test --release -p tractive-cli --test integration signals::"
)]
fn sigint_and_sigterm_during_the_simulation_and_the_writes_leave_nothing_partial() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // An earlier run's folder, which every interrupted run must leave exactly as it was.
    let o = bin().current_dir(d).args(["run", "--no-range", "--out", "res"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = ["summary.json", "timeseries.csv", "timeseries.parquet"];
    assert_eq!(names(&d.join("res")), files);
    let earlier: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(d.join("res").join(f)).unwrap()).collect();

    // (phase, command): the MUEV's whole-UDDS dynamic run takes seconds of simulation (13.7 M
    // steps, a row a second); 3000 UDDS laps quasi-statically are 4.1 M rows, written as they come.
    let dynamic: &[&str] =
        &["run", "--mode", "dynamic", "--vehicle", "muev", "--cycle", "udds", "--out", "res"];
    // The i3 with 2000 strings: one string would be empty after 13 laps and stop the run.
    let big = tractive::presets::vehicle_toml("bmw-i3").unwrap().replacen(
        "strings_in_parallel = 1",
        "strings_in_parallel = 2000",
        1,
    );
    let files_dir = tempfile::tempdir().unwrap();
    let big_path = files_dir.path().join("big.toml");
    std::fs::write(&big_path, big).unwrap();
    let big_path = big_path.to_string_lossy().into_owned();
    let long_write: &[&str] =
        &["run", "--no-range", "--vehicle", &big_path, "--cycle", "udds", "--repeat", "3000", "--out", "res"];
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        for (phase, args) in [("simulation", dynamic), ("writes", long_write)] {
            let mut child =
                bin().current_dir(d).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
            let started = Instant::now();
            match phase {
                // Well inside the simulation: the staging is there, a few rows in it.
                "simulation" => std::thread::sleep(Duration::from_millis(1500)),
                // Once megabytes of rows have reached the staged files.
                _ => {
                    while staged_bytes(d) < 20_000_000 {
                        if let Some(status) = child.try_wait().unwrap() {
                            let o = child.wait_with_output().unwrap();
                            panic!("the run ended first ({status}): {}", String::from_utf8_lossy(&o.stderr));
                        }
                        assert!(started.elapsed() < Duration::from_secs(120), "no rows were written");
                        std::thread::sleep(Duration::from_millis(10));
                    }
                }
            }
            let pid = child.id().to_string();
            assert!(Command::new("kill").args([&format!("-{signal}"), &pid]).status().unwrap().success());
            let o = child.wait_with_output().unwrap();
            let e = String::from_utf8_lossy(&o.stderr);
            let case = format!("SIG{signal} during the {phase}");
            assert_eq!(o.status.code(), Some(code), "{case}: {e}");
            // Where it stopped: the simulated time reached, within the cycle's span.
            let (t, span) = stopped_at(&e, signal).unwrap_or_else(|| panic!("{case}: no time said: {e}"));
            assert!((0.0..=span).contains(&t), "{case}: t = {t} of {span}: {e}");
            if phase == "simulation" {
                assert_eq!(span, 1369.0, "{case}: {e}");
            }
            assert!(!e.contains("panicked"), "{case}: {e}");
            // Nothing partial or mixed: no staging, no temporary file, the earlier folder whole.
            assert_eq!(names(d), ["res"], "{case}");
            assert_eq!(names(&d.join("res")), files, "{case}");
            for (f, bytes) in files.iter().zip(&earlier) {
                assert!(std::fs::read(d.join("res").join(f)).unwrap() == *bytes, "{case}: {f} changed");
            }
        }
    }
}
