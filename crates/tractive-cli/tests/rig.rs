//! `tractive rig plan` and `tractive rigs` as a user runs them: 002's restricted UDDS test within
//! the ±15 A driver and the full-scale one beyond it, the capability levels beside 002's figures,
//! the JSON keys, the output folder, and bad input refused with exit code 2 and nothing in `--out`.

use std::path::Path;
use std::process::{Command, Output};

fn tractive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().expect("the binary runs")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn plan(extra: &[&str]) -> Output {
    let mut args = vec!["rig", "plan", "--vehicle", "elba", "--rig", "elba-rig", "--cycle", "udds"];
    args.extend_from_slice(extra);
    tractive(&args)
}

#[test]
fn udds_at_a_third_with_100_kg_fits_the_15_a_driver_and_full_scale_230_kg_does_not() {
    let v = json(&plan(&["--speed-scale", "0.333333333333", "--mass", "100", "--json"]));
    for k in [
        "peak_force_n",
        "peak_current_a",
        "rms_current_a",
        "saturated_time_fraction",
        "recommended_continuous_a",
        "recommended_peak_a",
    ] {
        assert!(v[k].is_number(), "{k} missing: {v}");
    }
    assert_eq!(v["saturated_time_fraction"].as_f64().unwrap(), 0.0);
    assert!(v["peak_current_a"].as_f64().unwrap() < 15.0);
    let full = json(&plan(&["--mass", "230", "--json"]));
    assert!(full["saturated_time_fraction"].as_f64().unwrap() > 0.05);
    // UDDS's 1.48 m/s² peak with 230 kg: ≈ 340 N at the roller, beyond ±15 A's 63.29 N.
    let f = full["peak_force_n"].as_f64().unwrap();
    assert!(f > 63.29 * 5.0 && f < 230.0 * 1.48 * 1.05, "{f}");
}

#[test]
fn the_table_prints_each_level_beside_002s_figures_and_the_recommendation_beside_30_and_55_a() {
    let o = plan(&["--speed-scale", "0.333333333333", "--mass", "100"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let line = |start: &str| {
        text.lines().find(|l| l.starts_with(start)).unwrap_or_else(|| panic!("{start}: {text}")).to_owned()
    };
    // From the rig file: 15 A, 26.7 A and 53.4 A through K_T·n_m2r/r = 4.219 N/A; 002's own figures.
    let l = line("driver limit");
    assert!(l.contains("63.29  ") && l.matches("63.29").count() == 2, "{l}");
    let l = line("motor rated current");
    assert!(l.contains("112.65") && l.contains("122.65"), "{l}");
    let l = line("2× overload");
    assert!(l.contains("225.31") && l.contains("245.30"), "{l}");
    let l = line("continuous");
    assert!(l.trim_end().ends_with("30"), "{l}");
    let l = line("peak (peak");
    assert!(l.trim_end().ends_with("55"), "{l}");
}

#[test]
fn rigs_lists_the_preset_and_show_prints_a_file_that_plans_the_same() {
    let o = tractive(&["rigs"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.lines().any(|l| l.starts_with("elba-rig") && l.contains("63.29")), "{text}");
    let shown = tractive(&["rigs", "show", "elba-rig"]);
    assert!(shown.status.success());
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("rig.toml");
    std::fs::write(&file, &shown.stdout).unwrap();
    let a = json(&plan(&["--json"]));
    let file_s = file.to_string_lossy().into_owned();
    let b =
        json(&tractive(&["rig", "plan", "--vehicle", "elba", "--rig", &file_s, "--cycle", "udds", "--json"]));
    assert_eq!(a["peak_current_a"], b["peak_current_a"]);
    assert_eq!(a["rms_current_a"], b["rms_current_a"]);
    let o = tractive(&["rigs", "show", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("elba-rig"));
}

#[test]
fn out_holds_the_time_series_and_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan");
    let out_s = out.to_string_lossy().into_owned();
    let o = plan(&["--speed-scale", "0.5", "--out", &out_s]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["summary.json", "timeseries.csv"]);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in [
        "time_s",
        "inertia_n",
        "rig_friction_n",
        "current_demand_a",
        "current_ref_a",
        "pwm_duty",
        "saturated",
    ] {
        assert!(header.split(',').any(|h| h == c), "{c}: {header}");
    }
    // UDDS has 1370 samples: one row per interval.
    assert_eq!(csv.lines().count(), 1 + 1369);
    // Nothing left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

fn refused(args: &[&str], out: &Path, wants: &[&str]) {
    let o = tractive(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for w in wants {
        assert!(err.contains(w), "`{w}` not in: {err}");
    }
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn bad_input_exits_2_naming_what_and_where_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let out_s = out.to_string_lossy().into_owned();
    let text = tractive::presets::rig_toml("elba-rig").unwrap();
    let bad = dir.path().join("bad-rig.toml");
    std::fs::write(&bad, text.replace("sample_period_s = 0.1", "sample_period_s = 0.0")).unwrap();
    let line = text.lines().position(|l| l.starts_with("sample_period_s")).unwrap() + 1;
    let bad_s = bad.to_string_lossy().into_owned();
    let at = format!("bad-rig.toml:{line}:");
    refused(
        &["rig", "plan", "--vehicle", "elba", "--rig", &bad_s, "--cycle", "udds", "--out", &out_s],
        &out,
        &[&at, "`speed_sensor.sample_period_s` = 0", "allowed: [0.00001, 10]"],
    );
    let unknown = dir.path().join("unknown-key.toml");
    std::fs::write(&unknown, text.replace("[roller]\n", "[roller]\nwidth_m = 0.2\n")).unwrap();
    let unknown_s = unknown.to_string_lossy().into_owned();
    refused(
        &["rig", "plan", "--vehicle", "elba", "--rig", &unknown_s, "--cycle", "udds", "--out", &out_s],
        &out,
        &["unknown-key.toml:", "width_m"],
    );
    refused(
        &["rig", "plan", "--vehicle", "elba", "--rig", "no-such-rig", "--cycle", "udds", "--out", &out_s],
        &out,
        &["elba-rig"],
    );
    refused(
        &[
            "rig",
            "plan",
            "--vehicle",
            "elba",
            "--rig",
            "elba-rig",
            "--cycle",
            "udds",
            "--mass",
            "-5",
            "--out",
            &out_s,
        ],
        &out,
        &["--mass", "-5", "allowed"],
    );
    refused(
        &[
            "rig",
            "plan",
            "--vehicle",
            "elba",
            "--rig",
            "elba-rig",
            "--cycle",
            "udds",
            "--speed-scale",
            "0",
            "--out",
            &out_s,
        ],
        &out,
        &["--speed-scale", "> 0"],
    );
    refused(
        &[
            "rig",
            "plan",
            "--vehicle",
            "elba",
            "--rig",
            "elba-rig",
            "--cycle",
            "udds",
            "--margin",
            "-1",
            "--out",
            &out_s,
        ],
        &out,
        &["--margin", "allowed: [0, 10]"],
    );
}

fn simulate(extra: &[&str]) -> Output {
    let mut args = vec!["rig", "simulate", "--vehicle", "elba", "--rig", "elba-rig"];
    args.extend_from_slice(extra);
    tractive(&args)
}

/// A short cycle (a 20 s ramp to 3 m/s and 10 s at it) so the debug binary runs it in seconds.
fn short_cycle(dir: &Path) -> String {
    let path = dir.join("ramp.csv");
    std::fs::write(&path, "time_s,speed_mps\n0,0\n20,3\n30,3\n").unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn simulate_prints_the_json_keys_and_writes_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let cycle = short_cycle(dir.path());
    let out = dir.path().join("sim");
    let out_s = out.to_string_lossy().into_owned();
    let v = json(&simulate(&["--cycle", &cycle, "--mass", "100", "--json", "--out", &out_s]));
    for k in ["energy_rig_kwh", "energy_road_kwh", "energy_difference_fraction", "saturated_time_fraction"] {
        assert!(v[k].is_number(), "{k}: {v}");
    }
    assert!(v["causes"]["sampling_kwh"].is_number(), "{v}");
    assert!(v["energy_road_kwh"].as_f64().unwrap() > 0.0);
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["summary.json", "timeseries.csv"]);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in ["time_s", "road_speed_mps", "rig_speed_mps", "current_ref_a", "saturated", "energy_rig_j"] {
        assert!(header.split(',').any(|h| h == c), "{c}: {header}");
    }
    // One row every 0.1 s over 30 s.
    assert_eq!(csv.lines().count(), 1 + 300);
    // The tables name the causes.
    let o = simulate(&["--cycle", &cycle, "--mass", "100", "--no-causes"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("rig vs road"));
}

#[test]
fn simulate_refuses_bad_input_with_exit_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cycle = short_cycle(dir.path());
    let out = dir.path().join("never");
    let out_s = out.to_string_lossy().into_owned();
    let text = tractive::presets::rig_toml("elba-rig").unwrap();
    let bad = dir.path().join("bad-rig.toml");
    std::fs::write(&bad, text.replace("current_limit_a = 15.0", "current_limit_a = -15.0")).unwrap();
    let bad_s = bad.to_string_lossy().into_owned();
    let base = ["rig", "simulate", "--vehicle", "elba", "--cycle", cycle.as_str(), "--out", out_s.as_str()];
    let with = |extra: &[&'static str]| -> Vec<String> {
        base.iter().map(|s| s.to_string()).chain(extra.iter().map(|s| s.to_string())).collect()
    };
    let run = |args: Vec<String>, wants: &[&str]| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&a, &out, wants);
    };
    let mut a = with(&[]);
    a.extend(["--rig".to_string(), bad_s.clone()]);
    run(a, &["bad-rig.toml:", "driver.current_limit_a"]);
    run(with(&["--rig", "elba-rig", "--mass", "40"]), &["mass", "rotating parts"]);
    run(with(&["--rig", "elba-rig", "--current-limit", "0"]), &["--current-limit"]);
    run(with(&["--rig", "elba-rig", "--friction-error", "-1"]), &["--friction-error"]);
    run(with(&["--rig", "no-such-rig"]), &["elba-rig"]);
}

#[test]
fn plan_and_simulate_write_their_plots_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let cycle = short_cycle(dir.path());
    let (plots, report) = (dir.path().join("plan-plots"), dir.path().join("plan.html"));
    let o = plan(&[
        "--speed-scale",
        "0.5",
        "--plot",
        &plots.to_string_lossy(),
        "--report",
        &report.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["rig_force_by_cause.svg", "rig_force_by_cause.png", "rig_current.svg", "rig_current.png"] {
        assert!(plots.join(f).is_file(), "{f}");
    }
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.contains("Force the rig motor must resist, by cause") && html.contains("driver limit"));
    let (plots, report) = (dir.path().join("sim-plots"), dir.path().join("sim.html"));
    let o = simulate(&[
        "--cycle",
        &cycle,
        "--mass",
        "100",
        "--no-causes",
        "--plot",
        &plots.to_string_lossy(),
        "--report",
        &report.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["rig_speed", "rig_energy", "rig_current", "rig_force"] {
        assert!(plots.join(format!("{f}.svg")).is_file() && plots.join(format!("{f}.png")).is_file(), "{f}");
    }
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.contains("Vehicle battery energy: road and rig") && html.contains("rig − road %"));
}
