//! `tractive bench` as a user runs it: the README's two examples, the run folder, and bad bench
//! files and profiles refused with the file, line and column, exit code 2 and nothing in `--out`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tractive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().expect("the binary runs")
}

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/bench")
}

fn path(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

#[test]
fn the_002_step_writes_a_whole_run_folder_with_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("step");
    let machine = path(&examples().join("pm-dc-rig-motor.toml"));
    let input = path(&examples().join("voltage-step.csv"));
    let o = tractive(&["bench", "--machine", &machine, "--input", &input, "--out", &path(&out), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // 002 eq. 15: K_s = (K·V/R − T_c)/(d_m + K²/R) = 88.24 rad/s at 12 V; 2 s is 12 τ.
    let k_s = (0.1286 * 12.0 / 0.46 - 0.1086) / (8.362e-4 + 0.1286 * 0.1286 / 0.46);
    let w = v["speed_final_radps"].as_f64().unwrap();
    assert!((w - k_s).abs() / k_s < 1e-3, "{w} vs {k_s}");
    assert!(v["audit_residual_fraction"].as_f64().unwrap() < 1e-6);
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for f in ["timeseries.csv", "timeseries.parquet", "summary.json"] {
        assert!(names.iter().any(|n| n == f), "{f} missing: {names:?}");
    }
    assert_eq!(names.len(), 3, "nothing but the three files: {names:?}");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in [
        "time_s",
        "speed_radps",
        "armature_current_a",
        "torque_nm",
        "shaft_torque_nm",
        "friction_torque_nm",
        "power_electrical_w",
    ] {
        assert!(header.split(',').any(|h| h == c), "column {c} missing: {header}");
    }
    // Every 0.1 ms step of the 2 s profile, and the initial row.
    assert_eq!(csv.lines().count(), 1 + 20_001);
}

#[test]
fn the_000_table_2_example_runs_as_the_readme_shows() {
    let machine = path(&examples().join("muev-motor.toml"));
    let input = path(&examples().join("table2-no-load.csv"));
    let o = tractive(&["bench", "--machine", &machine, "--input", &input, "--sample", "0.01", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // 000 Table 2 at 30 V: 1717 rpm.
    let rpm = v["speed_final_radps"].as_f64().unwrap() * 30.0 / std::f64::consts::PI;
    assert!((rpm - 1717.0).abs() / 1717.0 < 0.10, "{rpm} rpm");
}

#[test]
fn the_locked_rotor_current_step_runs_as_the_readme_shows() {
    let machine = path(&examples().join("pm-dc-current-loop.toml"));
    let input = path(&examples().join("locked-current-step.csv"));
    let o = tractive(&["bench", "--machine", &machine, "--input", &input, "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The current loop's closed form (tests/bench.rs in the library derives it): the 5 A step,
    // ramped over 1 ms, overshoots to the peak of I*·(Q(t) − Q(t − T_r))/T_r,
    // Q(t) = t − (e^{−at} − e^{−bt})/(b − a), a = R/L, b = 2π·200 Hz.
    let (a, b, t_r) = (0.46 / 3.1e-3, 2.0 * std::f64::consts::PI * 200.0, 1e-3);
    let q = |t: f64| if t <= 0.0 { 0.0 } else { t - ((-a * t).exp() - (-b * t).exp()) / (b - a) };
    let closed_peak =
        (0..100_000).map(|k| 5.0 * (q(k as f64 * 1e-6) - q(k as f64 * 1e-6 - t_r)) / t_r).fold(0.0, f64::max);
    let peak = v["armature_current_peak_a"].as_f64().unwrap();
    assert!((peak - closed_peak).abs() < 0.01 * 5.0, "peak {peak} A vs closed form {closed_peak} A");
    assert!(v["audit_residual_fraction"].as_f64().unwrap() < 1e-6);
}

/// Runs `bench` with `--out` into a fresh folder; checks exit 2, a clean message and no output.
fn fails_cleanly(machine: &Path, input: &Path) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = tractive(&["bench", "--machine", &path(machine), "--input", &path(input), "--out", &path(&out)]);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "exit code 2 expected, stderr: {e}");
    assert!(e.starts_with("error: ") && !e.contains("panicked"), "{e}");
    assert!(!out.exists(), "nothing may be left in --out");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "no staging folder left");
    e
}

#[test]
fn bad_profiles_and_bench_files_name_the_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let machine = examples().join("pm-dc-rig-motor.toml");
    let csv = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let e = fails_cleanly(&machine, &csv("a.csv", "time_s,armature_voltage_v,warp_v\n0,1,2\n1,1,2\n"));
    assert!(e.contains("a.csv:1, column `warp_v`: unknown column"), "{e}");
    let e = fails_cleanly(&machine, &csv("b.csv", "time_s,load_torque_nm\n0,1\n1,1\n"));
    assert!(e.contains("no input column for the machine") && e.contains("armature_voltage_v"), "{e}");
    let e = fails_cleanly(&machine, &csv("c.csv", "time_s,armature_voltage_v\n0,1\n2,1\n1,1\n"));
    assert!(e.contains("c.csv:4, column `time_s`") && e.contains("strictly increasing"), "{e}");
    let e = fails_cleanly(&machine, &csv("d.csv", "time_s,armature_voltage_v\n0,1\n1,NaN\n"));
    assert!(e.contains("d.csv:3, column `armature_voltage_v`"), "{e}");
    let e = fails_cleanly(&machine, &csv("e.csv", ""));
    assert!(e.contains("e.csv") && e.contains("empty"), "{e}");
    // A bench file with an unknown key and one with a value out of range.
    let text = std::fs::read_to_string(&machine).unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        text.replace("load_inertia_kgm2 = 0.0", "load_inertia_kgm2 = 0.0\nflywheel_kg = 3.0"),
    )
    .unwrap();
    let e = fails_cleanly(&bad, &examples().join("voltage-step.csv"));
    assert!(e.contains("bad.toml:") && e.contains("flywheel_kg"), "{e}");
    std::fs::write(&bad, text.replace("armature_resistance_ohm = 0.46", "armature_resistance_ohm = -0.46"))
        .unwrap();
    let e = fails_cleanly(&bad, &examples().join("voltage-step.csv"));
    assert!(e.contains("bad.toml:") && e.contains("motor.armature_resistance_ohm"), "{e}");
}

#[test]
fn the_library_api_reproduces_the_cli_dynamic_run_bit_for_bit() {
    use tractive::cycle::DriveCycle;
    use tractive::sim::{RunOptions, run_dynamic};
    use tractive::vehicle::Vehicle;
    let dir = tempfile::tempdir().unwrap();
    // The first 60 s of UDDS as a cycle file.
    let udds = DriveCycle::builtin("udds").unwrap();
    let mut text = String::from("time_s,speed_mps\n");
    for k in 0..=60 {
        text.push_str(&format!("{},{}\n", udds.time_s()[k], udds.speed_mps()[k]));
    }
    let cycle_path = dir.path().join("udds60.csv");
    std::fs::write(&cycle_path, &text).unwrap();
    for vehicle in ["muev", "bmw-i3"] {
        let out = dir.path().join(vehicle);
        let o = tractive(&[
            "run",
            "--mode",
            "dynamic",
            "--vehicle",
            vehicle,
            "--cycle",
            &path(&cycle_path),
            "--json",
            "--format",
            "csv",
            "--out",
            &path(&out),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // The JSON text itself (serde_json's default float parser is not correctly rounded).
        let cli = String::from_utf8(o.stdout).unwrap();
        let v = Vehicle::load(vehicle).unwrap();
        let cycle = DriveCycle::load(&path(&cycle_path)).unwrap();
        let lib = run_dynamic(&v, &cycle, &RunOptions { record: true, ..RunOptions::default() }).unwrap();
        assert_eq!(
            serde_json::to_string_pretty(&lib.summary).unwrap().trim(),
            cli.trim(),
            "{vehicle}: summary"
        );
        let mut csv = Vec::new();
        tractive::output::csv::write_csv(lib.series.as_ref().unwrap(), &mut csv).unwrap();
        assert_eq!(
            String::from_utf8(csv).unwrap(),
            std::fs::read_to_string(out.join("timeseries.csv")).unwrap(),
            "{vehicle}: series"
        );
    }
}

#[test]
fn bench_writes_the_html_report_and_the_plots_of_its_signals() {
    let dir = tempfile::tempdir().unwrap();
    let (report, plots) = (dir.path().join("bench.html"), dir.path().join("plots"));
    let machine = path(&examples().join("pm-dc-rig-motor.toml"));
    let input = path(&examples().join("voltage-step.csv"));
    let o = tractive(&[
        "bench",
        "--machine",
        &machine,
        "--input",
        &input,
        "--sample",
        "0.001",
        "--report",
        &path(&report),
        "--plot",
        &path(&plots),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("wrote report") && stdout.contains("plot files"), "{stdout}");
    assert!(stdout.contains("peak armature current"), "windings by name: {stdout}");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") || html.starts_with("<!doctype html>"), "an HTML file");
    // The bench's signals, each plotted from its recorded column, and its summary keys.
    for column in
        ["speed_radps", "armature_current_a", "armature_voltage_v", "torque_nm", "power_electrical_w"]
    {
        assert!(html.contains(&format!("\"column\":\"{column}\"")), "{column} not plotted");
    }
    assert!(html.contains("armature_current_peak_a") && html.contains("audit_residual_fraction"));
    for f in ["speed", "current", "voltage", "torque", "power"] {
        for ext in ["svg", "png"] {
            assert!(plots.join(format!("{f}.{ext}")).exists(), "{f}.{ext}");
        }
    }
    // A report into a folder that does not exist: an output error before anything runs.
    let o =
        tractive(&["bench", "--machine", &machine, "--input", &input, "--report", "/nonexistent/x/r.html"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
}
