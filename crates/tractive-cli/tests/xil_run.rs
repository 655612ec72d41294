//! `tractive xil run` as a user runs it: 004's closed loop on a short hill (a cycle file, a 1 kHz
//! master so a debug build finishes), the JSON keys the issue names, the run folder and report,
//! and bad input refused with exit code 2 and nothing written.

use std::process::{Command, Output};

fn tractive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().expect("the binary runs")
}

/// A 0 → 20 km/h → 0 hill over 16 s.
fn hill(dir: &std::path::Path) -> String {
    let p = dir.join("hill.csv");
    std::fs::write(&p, "time_s,speed_kmh\n0,0\n2,0\n7,20\n10,20\n15,0\n16,0\n").unwrap();
    p.display().to_string()
}

fn run(cycle: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "xil",
        "run",
        "--vehicle",
        "bmw-i3",
        "--bench",
        "bench-pmsm",
        "--cycle",
        cycle,
        "--master-step",
        "1e-3",
    ];
    args.extend_from_slice(extra);
    tractive(&args)
}

#[test]
fn json_has_the_issue_keys_and_the_loop_follows_the_hill() {
    let tmp = tempfile::tempdir().unwrap();
    let cycle = hill(tmp.path());
    let out = tmp.path().join("run");
    let report = tmp.path().join("r.html");
    let o = run(&cycle, &["--json", "--out", out.to_str().unwrap(), "--report", report.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["overruns", "master_step_s", "speed_rms_error_kmh", "bench_energy_wh", "upscaled_wh_per_km"] {
        assert!(v[k].is_number(), "{k} missing: {v}");
    }
    // Offline: no jitter to report, but the key is there.
    assert!(v["jitter_p99_s"].is_null(), "{v}");
    assert_eq!(v["overruns"].as_u64(), Some(0));
    assert_eq!(v["master_step_s"].as_f64(), Some(1e-3));
    assert_eq!(v["exchanges"].as_u64(), Some(16_000));
    assert!(v["speed_rms_error_kmh"].as_f64().unwrap() < 1.0, "{v}");
    assert!(v["bench_energy_wh"].as_f64().unwrap() > 0.0);
    assert!(v["bench_ledger"]["residual_fraction"].as_f64().unwrap() < 5e-3);
    // 004 Table 2 without friction: 279 mN·m / 270 N·m and 6 / 11.6 krpm.
    assert!((v["torque_scale"].as_f64().unwrap() - 0.279 / 270.0).abs() < 1e-3 * 0.279 / 270.0);
    assert!((v["speed_scale"].as_f64().unwrap() - 6.0 / 11.6).abs() < 1e-3 * 6.0 / 11.6);
    assert_eq!(v["document_bench_wh_per_km"].as_f64(), Some(168.0));
    for f in ["timeseries.csv", "summary.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(csv.lines().next().unwrap().starts_with("time_s,speed_ref_mps,speed_mps"), "{}", &csv[..80]);
    assert!(csv.lines().count() > 150, "rows every 0.1 s over 16 s");
    let html = std::fs::read_to_string(&report).unwrap();
    for id in ["xil_speed", "xil_torque_vehicle", "xil_torque_bench", "xil_bench_energy"] {
        assert!(html.contains(id), "report lacks {id}");
    }
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let cycle = hill(tmp.path());
    let out = tmp.path().join("run");
    let o_str = out.to_str().unwrap();
    let bad_bench = tmp.path().join("bad.toml");
    std::fs::write(&bad_bench, "name = \"x\"\n[motor]\nmodel = \"pmsm\"\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--master-step", "0"], "master_step_s"),
        (vec!["--master-step=-1e-4"], "master_step_s"),
        (vec!["--master-step", "1"], "master_step_s"),
        (vec!["--sample", "0"], "sample_s"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["xil", "run", "--vehicle", "bmw-i3", "--bench", "bench-pmsm", "--cycle", &cycle];
        args.extend_from_slice(&extra);
        args.extend_from_slice(&["--out", o_str]);
        let o = tractive(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
    for (flag, value, needle) in [
        ("--bench", "no-such-bench", "no-such-bench"),
        ("--bench", bad_bench.to_str().unwrap(), "bad.toml"),
        ("--vehicle", "no-such-car", "no-such-car"),
        ("--cycle", "no-such-cycle", "no-such-cycle"),
    ] {
        let mut args = vec!["xil", "run", "--vehicle", "bmw-i3", "--bench", "bench-pmsm", "--cycle", &cycle];
        let k = args.iter().position(|a| *a == flag).unwrap();
        args[k + 1] = value;
        args.extend_from_slice(&["--out", o_str]);
        let o = tractive(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(needle), "{flag} {value}: {err}");
        assert!(!out.exists());
    }
}
