//! The entry points the fuzz targets (`fuzz/fuzz_targets/`, cargo-fuzz on nightly) and the
//! stable corpus test (`tests/fuzz_corpus.rs`) share: each takes arbitrary bytes as the contents
//! of one kind of input file and runs them through the library's loader exactly as a file read
//! from disk would be, then renders any error as a user would see it. The only property checked
//! is that none of this panics and that every error says something; `docs/fuzzing.md` tells how
//! to run the campaigns and what they found.
//!
//! Inputs that name a device or a kernel file (`/dev/…`, `/proc/…`, `/sys/…`, e.g. as a motor
//! map's `file`) are skipped: reading `/dev/zero` or `/dev/stdin` would hang the fuzzer, not
//! find a bug in a parser.

use std::path::Path;

use crate::bench::{Bench, Profile};
use crate::control::driver::OpenLoop;
use crate::cycle::{DriveCycle, GradeProfile};
use crate::rig::Rig;
use crate::vehicle::Vehicle;
use crate::xil::XilBench;

/// A fuzz target's entry point: runs one input.
pub type Entry = fn(&[u8]);

/// The fuzz targets, by name: the name of the folder of each one's corpus and the function
/// that runs one input.
pub const TARGETS: [(&str, Entry); 6] = [
    ("vehicle_toml", vehicle_toml),
    ("cycle_csv", cycle_csv),
    ("measurement_csv", measurement_csv),
    ("bench_toml", bench_toml),
    ("rig_toml", rig_toml),
    ("xil_bench_toml", xil_bench_toml),
];

/// Whether the input names a special file that reading would block on or never finish.
fn names_special_file(data: &[u8]) -> bool {
    [&b"/dev"[..], b"/proc", b"/sys"].iter().any(|p| data.windows(p.len()).any(|w| w == *p))
}

/// Renders an error and checks it says something.
fn rendered(e: &dyn std::fmt::Display) {
    let message = e.to_string();
    assert!(!message.trim().is_empty(), "an error with an empty message");
}

/// A TOML file's text as the loaders read it (`error::read_toml_text`): `None` if it is not UTF-8,
/// which the loaders report as a read error before parsing.
fn toml_text(data: &[u8]) -> Option<&str> {
    if names_special_file(data) {
        return None;
    }
    std::str::from_utf8(data).ok()
}

/// A vehicle file (`Vehicle::from_toml_str`, as `Vehicle::from_path` calls it).
pub fn vehicle_toml(data: &[u8]) {
    let Some(text) = toml_text(data) else { return };
    if let Err(e) = Vehicle::from_toml_str(text, "fuzz.toml", Some(Path::new("fuzz-no-such-dir"))) {
        rendered(&e);
    }
}

/// A drive-cycle CSV (`DriveCycle::from_csv_reader`) and the same bytes as a grade profile
/// (`GradeProfile::from_csv_reader`); a cycle that loads is also summarised (`stats`).
pub fn cycle_csv(data: &[u8]) {
    match DriveCycle::from_csv_reader("fuzz", "fuzz.csv", data) {
        Ok(c) => {
            let _ = c.stats();
        }
        Err(e) => rendered(&e),
    }
    if let Err(e) = GradeProfile::from_csv_reader("fuzz.csv", data) {
        rendered(&e);
    }
}

/// A measurement CSV: an open-loop driver's pedal record (`OpenLoop::from_csv_reader`) and a
/// bench's input profile (`Profile::from_csv_str`, after the UTF-8 check `Profile::from_path`
/// makes).
pub fn measurement_csv(data: &[u8]) {
    match OpenLoop::from_csv_reader("fuzz.csv", data) {
        Ok(p) => {
            let t = p.time_s();
            let _ = p.at(0.5 * (t[0] + t[t.len() - 1]));
        }
        Err(e) => rendered(&e),
    }
    if let Ok(text) = std::str::from_utf8(data) {
        match Profile::from_csv_str(text, "fuzz.csv") {
            Ok(p) => {
                let mut cursor = 0;
                let _ = p.row_at(p.time_s[p.time_s.len() - 1], &mut cursor);
                let _ = p.min_interval_s();
            }
            Err(e) => rendered(&e),
        }
    }
}

/// A bench file (`Bench::from_toml_str`).
pub fn bench_toml(data: &[u8]) {
    let Some(text) = toml_text(data) else { return };
    if let Err(e) = Bench::from_toml_str(text, "fuzz.toml", Some(Path::new("fuzz-no-such-dir"))) {
        rendered(&e);
    }
}

/// An XiL bench file (`XilBench::from_toml_str`, as `XilBench::from_path` calls it).
pub fn xil_bench_toml(data: &[u8]) {
    let Some(text) = toml_text(data) else { return };
    if let Err(e) = XilBench::from_toml_str(text, "fuzz.toml", Some(Path::new("fuzz-no-such-dir"))) {
        rendered(&e);
    }
}

/// A rig file (`Rig::from_toml_str`).
pub fn rig_toml(data: &[u8]) {
    let Some(text) = toml_text(data) else { return };
    if let Err(e) = Rig::from_toml_str(text, "fuzz.toml") {
        rendered(&e);
    }
}
