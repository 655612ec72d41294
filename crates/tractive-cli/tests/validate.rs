//! `tractive validate` and `tractive fit efficiency-map` as a user runs them: the JSON keys per
//! signal, the example measurement's NRMSE at its noise level, run folders against each other,
//! bad measurements refused with exit code 2 and nothing written, and a fitted map that `run`
//! accepts.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tractive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().expect("the binary runs")
}

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn path(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn validate_json_gives_every_metric_per_signal() {
    let machine = path(&examples().join("validate/pm-dc-bench.toml"));
    let input = path(&examples().join("validate/pm-dc-bench-measured.csv"));
    let dir = tempfile::tempdir().unwrap();
    let (plot, out) = (dir.path().join("plots"), dir.path().join("res"));
    let v = json(&tractive(&[
        "validate",
        "--machine",
        &machine,
        "--input",
        &input,
        "--json",
        "--plot",
        &path(&plot),
        "--out",
        &path(&out),
    ]));
    let signals = v["signals"].as_object().unwrap();
    let names: Vec<&str> = signals.keys().map(String::as_str).collect();
    assert_eq!(names, ["armature_current_a", "speed_radps", "torque_nm"]);
    for (name, m) in signals {
        for key in ["nrmse", "rmse", "max_abs_error", "mean_abs_pct_error", "snr_db", "r2"] {
            assert!(m[key].as_f64().is_some_and(f64::is_finite), "{name}.{key}: {}", m[key]);
        }
        // The example's generator adds noise of σ = 1 % of each signal's range
        // (examples/validate/generate.py): a right model's NRMSE is that noise, ≈ 1 %.
        let nrmse = m["nrmse"].as_f64().unwrap();
        assert!((0.007..0.013).contains(&nrmse), "{name}: NRMSE {nrmse}");
    }
    for f in ["armature_current_a.svg", "speed_radps.png", "torque_nm.svg"] {
        assert!(plot.join(f).is_file(), "{f}");
    }
    let overlay = std::fs::read_to_string(out.join("overlay.csv")).unwrap();
    assert!(
        overlay.starts_with("time_s,armature_current_a_measured,armature_current_a_simulated"),
        "{}",
        &overlay[..80]
    );
    assert!(out.join("validation.json").is_file());
}

#[test]
fn two_bench_run_folders_compare_signal_by_signal() {
    let dir = tempfile::tempdir().unwrap();
    let machine = path(&examples().join("bench/pm-dc-rig-motor.toml"));
    let input = path(&examples().join("bench/voltage-step.csv"));
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (d, step) in [(&a, "1e-4"), (&b, "5e-4")] {
        let o = tractive(&[
            "bench",
            "--machine",
            &machine,
            "--input",
            &input,
            "--step",
            step,
            "--format",
            "csv",
            "--out",
            &path(d),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let v = json(&tractive(&[
        "validate",
        "--reference",
        &path(&a),
        "--candidate",
        &path(&b),
        "--signals",
        "armature_current_a,speed_radps",
        "--json",
    ]));
    assert_eq!(v["kind"], "runs");
    for name in ["armature_current_a", "speed_radps"] {
        let n = v["signals"][name]["nrmse"].as_f64().unwrap();
        // RK4 at 0.5 ms against 0.1 ms on a 6.7 ms electrical time constant (L/R): close, not equal.
        assert!(n > 0.0 && n < 0.01, "{name}: {n}");
    }
}

#[test]
fn bad_measurements_exit_2_naming_the_problem_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let machine = path(&examples().join("validate/pm-dc-bench.toml"));
    let cases = [
        ("missing.csv", "time_s,armature_voltage_v\n0,1\n0.001,1\n0.002,1\n", "missing column"),
        (
            "unit.csv",
            "time_s,armature_voltage_v,armature_current_furlong\n0,1,1\n0.001,1,2\n0.002,1,3\n",
            "unknown unit `furlong`",
        ),
        ("few.csv", "time_s,armature_voltage_v,armature_current_a\n0,1,1\n0.001,1,2\n", "too few points"),
        (
            "constant.csv",
            "time_s,armature_voltage_v,armature_current_a\n0,1,2\n0.001,1,2\n0.002,1,2\n",
            "constant",
        ),
        (
            "time.csv",
            "time_s,armature_voltage_v,armature_current_a\n0,1,1\n0.002,1,2\n0.001,1,3\n",
            "strictly increasing",
        ),
    ];
    for (file, text, why) in cases {
        let p = dir.path().join(file);
        std::fs::write(&p, text).unwrap();
        let out = dir.path().join(format!("out-{file}"));
        let o = tractive(&[
            "validate",
            "--machine",
            &machine,
            "--input",
            &path(&p),
            "--out",
            &path(&out),
            "--json",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{file}: {err}");
        assert!(err.contains(why) && err.contains(file), "{file}: {err}");
        assert!(o.stdout.is_empty() && !out.exists(), "{file}: partial output");
    }
}

#[test]
fn a_fitted_efficiency_map_runs_in_the_quasi_static_mode() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.toml");
    let o = tractive(&["fit", "efficiency-map", "--vehicle", "parcar", "-o", &path(&map)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let map_text = std::fs::read_to_string(&map).unwrap();
    assert!(map_text.contains("model = \"efficiency_map\"") && map_text.contains("[motor.regen_map]"));
    // The parcar's file with [motor] … [motor_controller] replaced by the fitted section.
    let preset = String::from_utf8(tractive(&["vehicles", "show", "parcar"]).stdout).unwrap();
    let (start, end) = (preset.find("\n[motor]\n").unwrap(), preset.find("\n[converter]\n").unwrap());
    let vehicle = format!("{}\n{map_text}\n{}", &preset[..start], &preset[end..]);
    let file = dir.path().join("parcar-map.toml");
    std::fs::write(&file, vehicle).unwrap();
    let net = |v: &str| {
        json(&tractive(&["run", "--vehicle", v, "--cycle", "euv-route", "--json"]))["battery_net_kwh"]
            .as_f64()
            .unwrap()
    };
    let (physical, mapped) = (net("parcar"), net(&path(&file)));
    // The map has no standing loss (the field's 300 W at a stop): less energy, the same order.
    assert!(mapped < physical && mapped > 0.9 * physical, "{mapped} vs {physical}");
    // A map cannot be tabulated from a map.
    let o = tractive(&[
        "fit",
        "efficiency-map",
        "--vehicle",
        &path(&file),
        "-o",
        &path(&dir.path().join("again.toml")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("already an efficiency model"));
}
