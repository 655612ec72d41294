//! Regression snapshot: the summary of every preset on every built-in cycle, in both modes, as
//! the CLI runs them by default (quasi-static with the range estimate; dynamic with the drive's
//! recommended RK4 step, recorded every second). `tests/snapshots/summaries.json` holds the
//! figures as they were committed; every numeric figure must match to 1e-9 relative (1e-12
//! absolute near zero). A commit that moves a figure on purpose regenerates the file with
//! `TRACTIVE_UPDATE_SNAPSHOT=1 cargo test --release -p tractive --test integration snapshot::` and says in its
//! message which correction moved it and why.
//!
//! The dynamic half takes minutes in a debug build, so debug builds check the quasi-static half
//! and say so; release builds check everything, and that every dynamic run the preset can drive
//! closes its energy audit.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde_json::Value;
use tractive::cycle::DriveCycle;
use tractive::presets::VEHICLES;
use tractive::sim::{Dynamic, DynamicOptions, RunOptions, Summary, run_quasi_static};
use tractive::vehicle::Vehicle;

const RELATIVE: f64 = 1e-9;
const ABSOLUTE: f64 = 1e-12;

fn snapshot_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/summaries.json")
}

fn dynamic(vehicle: &Vehicle, cycle: &DriveCycle) -> Summary {
    let parts = vehicle.dynamic_parts().unwrap();
    let mut sim = Dynamic::new(vehicle.clone(), parts, None).unwrap();
    let dt = sim.recommended_dt_s();
    sim.run(cycle, &DynamicOptions::new(dt, 1.0).unwrap(), &mut ()).unwrap();
    sim.summary(cycle)
}

/// Every case's summary, keyed `preset/cycle/mode`; the dynamic ones only if `with_dynamic`.
fn current(with_dynamic: bool) -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    for p in VEHICLES {
        let v = Vehicle::load(p.name).unwrap();
        for c in DriveCycle::builtins() {
            let cycle = DriveCycle::builtin(c.name).unwrap();
            let q = run_quasi_static(&v, &cycle, &RunOptions { range: true, ..RunOptions::default() })
                .unwrap()
                .summary;
            out.insert(format!("{}/{}/quasi_static", p.name, c.name), serde_json::to_value(&q).unwrap());
            if with_dynamic {
                let d = dynamic(&v, &cycle);
                out.insert(format!("{}/{}/dynamic", p.name, c.name), serde_json::to_value(&d).unwrap());
            }
        }
    }
    out
}

/// The differences between `want` and `got` beyond the tolerance, as `path: want → got`.
fn differences(path: &str, want: &Value, got: &Value, out: &mut Vec<String>) {
    match (want, got) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (a - b).abs() > (RELATIVE * a.abs().max(b.abs())).max(ABSOLUTE) {
                out.push(format!("{path}: {a:e} → {b:e} ({:+.3e} relative)", (b - a) / a.abs().max(1e-300)));
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            for (k, va) in a {
                match b.get(k) {
                    Some(vb) => differences(&format!("{path}.{k}"), va, vb, out),
                    None => out.push(format!("{path}.{k}: missing now")),
                }
            }
            for k in b.keys().filter(|k| !a.contains_key(*k)) {
                out.push(format!("{path}.{k}: new (not in the snapshot)"));
            }
        }
        (a, b) if a != b => out.push(format!("{path}: {a} → {b}")),
        _ => {}
    }
}

/// The dynamic runs' energy audit closes within 0.5 % on every preset and cycle the preset can
/// drive: one whose quasi-static run follows the trace for at least 95 % of the time.
fn audits_close(got: &BTreeMap<String, Value>) {
    let mut checked = 0;
    for (key, d) in got.iter().filter(|(k, _)| k.ends_with("/dynamic")) {
        let q = &got[&key.replace("/dynamic", "/quasi_static")];
        let (miss, duration) = (q["trace_miss_s"].as_f64().unwrap(), q["duration_s"].as_f64().unwrap());
        if miss > 0.05 * duration {
            eprintln!("{key}: quasi-static trace miss {miss:.0} s of {duration:.0} s, audit not held");
            continue;
        }
        let audit = d["audit_residual_fraction"].as_f64().unwrap();
        assert!(audit < 5e-3, "{key}: audit {audit}");
        checked += 1;
    }
    assert!(checked >= VEHICLES.len(), "only {checked} dynamic audits held");
}

#[test]
fn every_preset_and_cycle_matches_the_committed_snapshot() {
    let with_dynamic = !cfg!(debug_assertions);
    let got = current(with_dynamic);
    if with_dynamic {
        audits_close(&got);
    }
    if std::env::var_os("TRACTIVE_UPDATE_SNAPSHOT").is_some() {
        assert!(with_dynamic, "regenerate the snapshot with a release build (it holds the dynamic runs)");
        let text = serde_json::to_string_pretty(&got).unwrap();
        std::fs::write(snapshot_path(), text + "\n").unwrap();
        eprintln!("wrote {}", snapshot_path().display());
        return;
    }
    let want: BTreeMap<String, Value> =
        serde_json::from_str(&std::fs::read_to_string(snapshot_path()).unwrap()).unwrap();
    if !with_dynamic {
        eprintln!("snapshot: debug build, the dynamic cases are checked by `cargo test --release` only");
    }
    let mut diffs = Vec::new();
    for (key, w) in &want {
        if key.ends_with("/dynamic") && !with_dynamic {
            continue;
        }
        match got.get(key) {
            Some(g) => differences(key, w, g, &mut diffs),
            None => diffs.push(format!("{key}: case missing now")),
        }
    }
    for key in got.keys().filter(|k| !want.contains_key(*k)) {
        diffs.push(format!("{key}: new case (not in the snapshot)"));
    }
    assert!(diffs.is_empty(), "{} figures moved:\n{}", diffs.len(), diffs.join("\n"));
    eprintln!("snapshot: {} cases match", got.len());
}
