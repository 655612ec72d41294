//! `tractive xil scale` and `tractive xil benches` as a user runs them (issue 11): 004 Table 2's
//! scale factors in the JSON, every cycle's overload share, bad bench files refused with exit 2
//! and no plot written, the plot written whole.

use std::process::{Command, Output};

fn tractive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().expect("the binary runs")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn scale(extra: &[&str]) -> Output {
    let mut args = vec!["xil", "scale", "--vehicle", "bmw-i3"];
    args.extend_from_slice(extra);
    tractive(&args)
}

#[test]
fn json_has_004s_scale_factors_and_each_cycles_overload() {
    let v = json(&scale(&["--bench", "bench-pmsm", "--cycle", "nedc,wltc3b", "--json"]));
    // 004 §5 / Table 2: 1.03e-3 and 0.517, within ±1 %.
    let k_t = v["torque_scale"].as_f64().unwrap();
    let k_w = v["speed_scale"].as_f64().unwrap();
    assert!((k_t / 1.03e-3 - 1.0).abs() < 0.01, "{k_t}");
    assert!((k_w / 0.517 - 1.0).abs() < 0.01, "{k_w}");
    assert!((v["power_scale"].as_f64().unwrap() / (k_t * k_w) - 1.0).abs() < 1e-12);
    assert_eq!(v["points_outside_envelope_fraction"].as_f64(), Some(0.0));
    let cycles = v["cycles"].as_array().unwrap();
    let names: Vec<&str> = cycles.iter().map(|c| c["cycle"].as_str().unwrap()).collect();
    assert_eq!(names, ["nedc", "wltc3b"]);
    for c in cycles {
        for k in ["points_outside_envelope_fraction", "time_outside_envelope_fraction", "min_margin_pi2"] {
            assert!(c[k].is_number(), "{k} missing: {c}");
        }
        // 004 §5: no NEDC or WLTC point in overload.
        assert_eq!(c["overload"].as_array().unwrap().len(), 0);
    }
    // NEDC: 1181 samples, 1180 steps.
    assert_eq!(cycles[0]["points"].as_u64(), Some(1180));
}

#[test]
fn the_table_prints_the_factors_beside_004s() {
    let o = scale(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let line = |start: &str| text.lines().find(|l| l.starts_with(start)).unwrap_or_else(|| panic!("{text}"));
    assert!(line("torque").contains("1.0333e-3") && line("torque").contains("1.03e-3"), "{text}");
    assert!(line("speed").contains("0.5172") && line("speed").contains("0.517"), "{text}");
    assert!(line("nedc").contains("1180"), "{text}");
}

#[test]
fn benches_lists_and_shows_the_preset() {
    let o = tractive(&["xil", "benches"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("bench-pmsm"));
    let o = tractive(&["xil", "benches", "show", "BENCH-PMSM"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("torque_constant_nm_per_a = 0.04533"));
    let o = tractive(&["xil", "benches", "show", "nope"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_bad_bench_file_exits_2_naming_file_line_and_key_and_writes_no_plot() {
    let dir = tempfile::tempdir().unwrap();
    let text = tractive::presets::xil_bench("bench-pmsm").unwrap().toml;
    let (bad, line) = {
        let from = "stiffness_nm_per_rad = 30.0";
        let at = text.find(from).unwrap();
        (text.replacen(from, "stiffness_nm_per_rad = -30.0", 1), text[..at].matches('\n').count() + 1)
    };
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, bad).unwrap();
    let plot = dir.path().join("fig.svg");
    let o = scale(&["--bench", file.to_str().unwrap(), "--plot", plot.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("bad.toml:{line}: `coupling.stiffness_nm_per_rad` = -30 is out of range")),
        "{err}"
    );
    assert!(o.stdout.is_empty());
    assert!(!plot.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "only the bench file");
    // An unknown preset, a bad cycle and a plot file of unknown kind: exit 2, before anything runs.
    let o = tractive(&["xil", "scale", "--bench", "no-such-bench"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("XiL bench presets: bench-pmsm"));
    assert_eq!(scale(&["--cycle", "no-such-cycle"]).status.code(), Some(2));
    let o = scale(&["--plot", dir.path().join("fig.txt").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".svg or .png"));
}

#[test]
fn the_plot_is_written() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["fig10.svg", "fig10.png"] {
        let plot = dir.path().join(name);
        let o = scale(&["--cycle", "nedc,wltc3b", "--plot", plot.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&plot).unwrap();
        assert!(bytes.len() > 10_000, "{name}: {} bytes", bytes.len());
        if name.ends_with(".svg") {
            let svg = String::from_utf8(bytes).unwrap();
            for legend in
                ["EV motor", "bench motor (w/o friction)", "bench motor (w/ friction)", "NEDC", "WLTC3B"]
            {
                assert!(svg.contains(legend), "{legend}");
            }
        } else {
            assert!(bytes.starts_with(b"\x89PNG"));
        }
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "no staging left behind");
}
