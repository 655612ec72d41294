//! `tractive perf` and `tractive optimize` as a user runs them: the JSON keys, 003's 21.398 km/h,
//! a failed requirement as a result (exit 0, said plainly), bad input exit 2 with nothing on
//! stdout, and an optimum known in closed form (the golf cart's largest gear ratio that still
//! reaches its governed top speed: N = 3300 rpm·r_w/21.398 km/h = 12.5).

use std::process::{Command, Output};

fn tractive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().expect("the binary runs")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn refused(args: &[&str], says: &str) {
    let o = tractive(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?}: no partial output");
    assert!(err.contains(says), "{args:?}: {err}");
}

#[test]
fn perf_json_gives_every_figure_and_the_checks() {
    let v =
        json(&tractive(&["perf", "--vehicle", "golf-cart", "--json", "--grade-at", "5", "--accel", "0:15"]));
    assert!((v["top_speed_kmh"].as_f64().unwrap() - 21.398).abs() < 1e-3, "{v}");
    assert_eq!(v["top_speed_limited_by"][0], "motor_speed");
    let speeds: Vec<f64> =
        v["gradeability"].as_array().unwrap().iter().map(|g| g["speed_kmh"].as_f64().unwrap()).collect();
    let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
    assert!(
        speeds.len() == 4 && speeds.iter().zip([0.0, 5.0, 10.0, 20.0]).all(|(&a, b)| near(a, b)),
        "{speeds:?}"
    );
    assert!(v["gradeability"].as_array().unwrap().iter().all(|g| g["grade_pct"].as_f64().unwrap() > 0.0));
    let accel = v["accel"].as_array().unwrap();
    let pair = |a: &serde_json::Value, from: f64, to: f64| {
        near(a["from_kmh"].as_f64().unwrap(), from) && near(a["to_kmh"].as_f64().unwrap(), to)
    };
    assert!(accel.iter().any(|a| pair(a, 0.0, 15.0) && a["time_s"].as_f64().unwrap() > 1.0));
    // 0–50 km/h is beyond a 21 km/h cart: no time, not a number made up.
    assert!(accel.iter().any(|a| pair(a, 0.0, 50.0) && a["time_s"].is_null()));
    assert_eq!(v["requirements"][0]["name"], "top speed");
    assert_eq!(v["requirements"][0]["pass"], true);
    assert_eq!(v["requirements_pass"], true);
    assert!(v["range_km"].is_null() && v["payload_kg"] == 150.0);
}

#[test]
fn a_failed_requirement_is_a_result_said_plainly() {
    let o = tractive(&["perf", "--vehicle", "muev"]);
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("REQUIREMENTS NOT MET: 2 of 2"), "{out}");
    assert!(out.contains("FAIL") && out.contains("top speed") && out.contains("range on udds"), "{out}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("requirements not met"));
    let v = json(&tractive(&["perf", "--vehicle", "muev", "--json"]));
    assert_eq!(v["requirements_pass"], false);
    assert!(v["range_km"].as_f64().unwrap() > 5.0 && v["range"]["cycle"] == "udds");
}

#[test]
fn perf_refuses_bad_input_with_exit_2() {
    refused(&["perf", "--vehicle", "nope"], "nope");
    refused(&["perf", "--vehicle", "muev", "--accel", "50:20"], "--accel");
    refused(&["perf", "--vehicle", "muev", "--accel", "fast"], "--accel");
    refused(&["perf", "--vehicle", "muev", "--grade-at", "-5"], "--grade-at");
    refused(&["perf", "--vehicle", "muev", "--cycle", "hwfet"], "range_cycle");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("cart.toml");
    let text =
        tractive::presets::vehicle("golf-cart").unwrap().toml.replace("top_speed_kmh_min", "top_speed_kmh");
    std::fs::write(&file, text).unwrap();
    refused(&["perf", "--vehicle", file.to_str().unwrap()], "top_speed_kmh");
    let text = tractive::presets::vehicle("golf-cart")
        .unwrap()
        .toml
        .replace("top_speed_kmh_min = 21.398", "top_speed_kmh_min = -3");
    std::fs::write(&file, text).unwrap();
    refused(&["perf", "--vehicle", file.to_str().unwrap()], "requirements.top_speed_kmh_min");
}

#[test]
fn optimize_finds_the_largest_gear_ratio_that_keeps_the_top_speed() {
    let v = json(&tractive(&[
        "optimize",
        "--vehicle",
        "golf-cart",
        "--vary",
        "driveline.gear_ratio=8:16",
        "--minimize",
        "cost",
        "--cost",
        "driveline.gear_ratio=-1",
        "--method",
        "nelder-mead",
        "--json",
    ]));
    // v_top = ω_max·r_w/N ≥ 21.398 km/h ⇔ N ≤ 3300·π/30·0.215/(21.398/3.6) = 12.500009.
    let n = v["best"]["values"][0].as_f64().unwrap();
    let n_max = 3300.0 * std::f64::consts::PI / 30.0 * 0.215 / (21.398 / 3.6);
    assert!(n <= n_max && n > n_max * (1.0 - 1e-4), "{n} vs {n_max}");
    assert_eq!(v["best"]["feasible"], true);
    assert_eq!(v["objective"], "cost");
    assert!(v["evaluations"].as_u64().unwrap() >= 5);
}

#[test]
fn optimize_refuses_bad_input_with_exit_2() {
    let base = ["optimize", "--vehicle", "golf-cart", "--minimize", "cost"];
    let with =
        |extra: &[&'static str]| base.iter().copied().chain(extra.iter().copied()).collect::<Vec<&str>>();
    refused(&with(&["--vary", "driveline.gear=1:2", "--cost", "driveline.gear=1"]), "driveline.gear");
    refused(&with(&["--vary", "driveline.gear_ratio=3", "--cost", "driveline.gear_ratio=1"]), "--vary");
    refused(&with(&["--vary", "driveline.gear_ratio=9:3", "--cost", "driveline.gear_ratio=1"]), "--vary");
    refused(&with(&["--vary", "driveline.gear_ratio=3:9"]), "--cost");
    refused(
        &with(&["--vary", "driveline.gear_ratio=3:9", "--cost", "motor.mutual_inductance_h=1"]),
        "not varied",
    );
    refused(
        &[
            "optimize",
            "--vehicle",
            "golf-cart",
            "--minimize",
            "wh_per_km",
            "--vary",
            "driveline.gear_ratio=3:9",
        ],
        "--cycle",
    );
}
