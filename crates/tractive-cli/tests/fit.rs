//! `tractive fit …` end to end on the example records of `examples/fit/` (written by
//! `cargo run -p tractive --example make_fit_data`): the documents' values come back within the
//! records' noise, the written sections load through the library's loaders, `--json` carries
//! every value with its uncertainty, and bad input exits 2 with nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tractive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().expect("the binary runs")
}

fn example(name: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/fit").join(name);
    p.display().to_string()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

fn near(got: f64, want: f64, frac: f64, what: &str) {
    assert!((got - want).abs() <= frac * want.abs(), "{what}: {got} vs {want} (±{} %)", 100.0 * frac);
}

#[test]
fn dc_motor_writes_a_motor_section_that_loads_and_json_with_intervals() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("motor.toml");
    let files = [
        "--locked-rotor",
        &example("locked_rotor.csv"),
        "--back-emf",
        &example("back_emf.csv"),
        "--steady-state",
        &example("steady_state.csv"),
        "--current-step",
        &example("current_step.csv"),
        "--coast-down",
        &example("motor_coast_down.csv"),
    ]
    .map(str::to_owned);
    let mut args: Vec<&str> = vec!["fit", "dc-motor"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["-o", out.to_str().unwrap(), "--json"]);
    let j = json(&tractive(&args));
    let m = &j["motor"];
    // 002 §4.1: R = 0.46, L = 3.1 mH, K = 0.1286, T_c = 0.1086, d_m = 8.362e-4, J = 6.032e-3.
    for (key, want, frac) in [
        ("armature_resistance_ohm", 0.46, 0.03),
        ("armature_inductance_h", 3.1e-3, 0.05),
        ("flux_constant_v_s_per_rad", 0.1286, 0.03),
        ("rotor_inertia_kgm2", 6.032e-3, 0.05),
    ] {
        let v = &m[key];
        near(v["value"].as_f64().unwrap(), want, frac, key);
        // Within three standard errors: one example file may sit 2 se out (back_emf.csv's K does,
        // at 2.1 se); the intervals' coverage is tested over 400 draws in crates/tractive/tests/fit.rs.
        let se = v["std_error"].as_f64().unwrap();
        assert!(se > 0.0 && (v["value"].as_f64().unwrap() - want).abs() < 3.0 * se, "{key}: {v} vs {want}");
        let ci = v["ci95"].as_array().unwrap();
        assert!(
            ci[0].as_f64().unwrap() < v["value"].as_f64().unwrap()
                && v["value"].as_f64().unwrap() < ci[1].as_f64().unwrap()
        );
    }
    near(m["friction"]["coulomb_torque_nm"]["value"].as_f64().unwrap(), 0.1086, 0.03, "T_c");
    near(m["friction"]["viscous_nm_s_per_rad"]["value"].as_f64().unwrap(), 8.362e-4, 0.05, "d_m");
    near(m["friction"]["reverse_coulomb_torque_nm"]["value"].as_f64().unwrap(), 0.1350, 0.03, "T_c reverse");
    // The file is a [motor] section a bench loads unchanged.
    let section = std::fs::read_to_string(&out).unwrap();
    assert!(
        section.contains("# ± ") && section.contains("locked_rotor.csv"),
        "uncertainty and provenance as comments"
    );
    let bench = format!("name = \"fitted\"\n{section}\n[bench]\nload_inertia_kgm2 = 0.0\n");
    tractive::bench::Bench::from_toml_str(&bench, "bench.toml", None).unwrap();
}

#[test]
fn the_written_section_runs_on_tractive_bench() {
    let dir = tempfile::tempdir().unwrap();
    let motor = dir.path().join("motor.toml");
    let o = tractive(&[
        "fit",
        "dc-motor",
        "--locked-rotor",
        &example("locked_rotor.csv"),
        "--back-emf",
        &example("back_emf.csv"),
        "--steady-state",
        &example("steady_state.csv"),
        "--current-step",
        &example("current_step.csv"),
        "-o",
        motor.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bench = dir.path().join("bench.toml");
    let text = format!(
        "name = \"fitted\"\n{}\n[bench]\nload_inertia_kgm2 = 0.0\n",
        std::fs::read_to_string(&motor).unwrap()
    );
    std::fs::write(&bench, text).unwrap();
    let profile = dir.path().join("profile.csv");
    std::fs::write(&profile, "time_s,armature_voltage_v\n0,12\n2,12\n").unwrap();
    let o = tractive(&[
        "bench",
        "--machine",
        bench.to_str().unwrap(),
        "--input",
        profile.to_str().unwrap(),
        "--json",
    ]);
    let j = json(&o);
    // Steady state of 002 eq. 9–10, 14 at 12 V: ω = (K·V − R·T_c)/(K² + d_m·R) ≈ 88 rad/s with
    // 002's values (90.1 with T_c = 0.1086, d_m = 8.362e-4 → 88.2); the fitted motor lands near it.
    near(j["speed_final_radps"].as_f64().unwrap(), 88.2, 0.05, "final bench speed");
}

#[test]
fn coast_down_calibration_and_flux_print_their_sections() {
    let j = json(&tractive(&[
        "fit",
        "coast-down",
        "--input",
        &example("vehicle_coast_down.csv"),
        "--mass-kg",
        "230",
        "--json",
    ]));
    // The example's road load: f0 = 0.002·178·9.81 = 3.492 N, f1 = 0.5, f2 = ½·1.2·0.30·1.0 = 0.18.
    near(j["road_load"]["f0_n"]["value"].as_f64().unwrap(), 3.492, 0.03, "f0");
    near(j["road_load"]["f2_n_per_mps2"]["value"].as_f64().unwrap(), 0.18, 0.03, "f2");
    let o = tractive(&[
        "fit",
        "calibration",
        "--input",
        &example("potentiometer.csv"),
        "--x",
        "potentiometer_v",
        "--y",
        "throttle_pct",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("[calibration]"));
    let j = json(&tractive(&[
        "fit",
        "flux",
        "--no-load",
        &example("no_load.csv"),
        "--armature-resistance-table",
        &example("armature_resistance.csv"),
        "--json",
    ]));
    let c = j["motor"]["flux"]["coefficients_v_s_per_rad"].as_array().unwrap();
    // K(3.2 A) ≈ 0.097 V·s/rad from 000 Table 2's first row (the figure sheet).
    let k = |x: f64| (0..3).map(|i| c[i]["value"].as_f64().unwrap() * x.powi(i as i32 + 1)).sum::<f64>();
    near(k(3.2), 0.097, 0.05, "K(3.2 A)");
}

#[test]
fn a_bad_file_exits_2_naming_it_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("emf.csv");
    std::fs::write(&bad, "speed_radps,armature_voltage_parsecs\n1,2\n").unwrap();
    let out = dir.path().join("motor.toml");
    let o = tractive(&["fit", "dc-motor", "--back-emf", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("emf.csv:1: column 2 `armature_voltage_parsecs`: unknown unit `parsecs`"), "{e}");
    assert!(!out.exists());
    // A section with keys neither measured nor given is refused by key.
    let o =
        tractive(&["fit", "dc-motor", "--back-emf", &example("back_emf.csv"), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("motor.armature_resistance_ohm"));
    assert!(!out.exists());
}
