//! Validation by replay (issue 10): the metrics against hand-computed examples, a model against
//! its own output, and a machine against an independent simulator of the same equations.

use std::fmt::Write as _;
use std::path::PathBuf;

use tractive::bench::{Bench, BenchInput, BenchOptions, Profile, run_bench};
use tractive::validate::{Measured, Metrics, Model, RunFolder, compare_runs, replay};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn bench() -> Bench {
    Bench::from_path(&root().join("examples/validate/pm-dc-bench.toml")).unwrap()
}

#[test]
fn metrics_agree_with_hand_computed_examples() {
    // y = [0, 1, 2, 3], ŷ = [0, 1, 2, 4]: e = [0, 0, 0, −1]; Σe² = 1, RMSE = √(1/4) = 0.5;
    // range 3 → NRMSE = 1/6; Σy² = 14 → SNR = 10·log10(14) = 11.46128 dB; ȳ = 1.5,
    // Σ(y − ȳ)² = 5 → R² = 0.8; Σ|e|/Σ|y| = 1/6 → 16.667 %.
    let m = Metrics::of(&[0.0, 1.0, 2.0, 3.0], &[0.0, 1.0, 2.0, 4.0]).unwrap();
    assert!((m.rmse - 0.5).abs() < 1e-15);
    assert!((m.nrmse - 1.0 / 6.0).abs() < 1e-15);
    assert!((m.snr_db - 11.461_280_356_782_38).abs() < 1e-12, "{}", m.snr_db);
    assert!((m.r2 - 0.8).abs() < 1e-15);
    assert!((m.max_abs_error - 1.0).abs() < 1e-15);
    assert!((m.mean_abs_pct_error - 100.0 / 6.0).abs() < 1e-12);
    // y = [2, 4, 6], ŷ = [1, 5, 6]: Σe² = 2 → RMSE = √(2/3) = 0.816497, NRMSE = 0.816497/4 =
    // 0.204124; Σy² = 56 → SNR = 10·log10(28) = 14.47158 dB; Σ(y − ȳ)² = 8 → R² = 0.75.
    let m = Metrics::of(&[2.0, 4.0, 6.0], &[1.0, 5.0, 6.0]).unwrap();
    assert!((m.nrmse - 0.204_124_145_231_931_5).abs() < 1e-12, "{}", m.nrmse);
    assert!((m.snr_db - 14.471_580_313_422_19).abs() < 1e-12, "{}", m.snr_db);
    assert!((m.r2 - 0.75).abs() < 1e-15);
}

/// The test's input profile at 1 kHz: armature voltage 0 → 6 V → 12 V → −4 V (a reversal through
/// the friction's standstill band), a load torque step of 0.3 N·m at 0.3 s.
fn inputs(t: f64) -> (f64, f64) {
    let v = if t < 0.02 {
        0.0
    } else if t < 0.2 {
        6.0
    } else if t < 0.45 {
        12.0
    } else {
        -4.0
    };
    (v, if t >= 0.3 { 0.3 } else { 0.0 })
}

const PERIOD_S: f64 = 1e-3;
const ROWS: usize = 701;

/// An independent simulator of 002's PM DC motor on the bench (written here from 002 eq. 9–10,
/// 14 and docs/machines-dc.md's smoothed friction, not from the library): RK4 at 1 µs with the
/// inputs held over each 1 ms sample period, sampled at the period.
fn independent() -> String {
    let (r, l, k, j) = (0.46, 3.1e-3, 0.1286, 6.03e-3);
    let friction = |w: f64| {
        let (tc, b) = if w >= 0.0 { (0.1086, 8.362e-4) } else { (0.1350, 7.397e-4) };
        tc * (w / 0.01).tanh() + b * w
    };
    let c1 = 0.002;
    let f = |x: [f64; 2], v: f64, tl: f64| {
        let (i, w) = (x[0], x[1]);
        [(v - r * i - k * w) / l, (k * i - friction(w) - tl - c1 * w) / j]
    };
    let mut x = [0.0, 0.0];
    let mut csv =
        String::from("time_s,armature_voltage_v,load_torque_nm,armature_current_a,speed_radps,torque_nm\n");
    let sub = 1000;
    let h = PERIOD_S / sub as f64;
    for n in 0..ROWS {
        let t = n as f64 * PERIOD_S;
        let (v, tl) = inputs(t);
        writeln!(csv, "{t:.6},{v},{tl},{:.9},{:.9},{:.9}", x[0], x[1], k * x[0]).unwrap();
        for _ in 0..sub {
            let k1 = f(x, v, tl);
            let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]], v, tl);
            let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]], v, tl);
            let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]], v, tl);
            for s in 0..2 {
                x[s] += h / 6.0 * (k1[s] + 2.0 * k2[s] + 2.0 * k3[s] + k4[s]);
            }
        }
    }
    csv
}

#[test]
fn a_machine_replays_another_simulators_measurement_within_half_a_percent() {
    let measured = Measured::from_csv_str(&independent(), "independent.csv").unwrap();
    let v = replay(&Model::Machine(Box::new(bench())), &measured).unwrap();
    assert_eq!(v.inputs, ["armature_voltage_v", "load_torque_nm"]);
    let names: Vec<&str> = v.signals.keys().map(String::as_str).collect();
    assert_eq!(names, ["armature_current_a", "speed_radps", "torque_nm"]);
    for (name, m) in &v.signals {
        eprintln!("{name}: NRMSE {:.4} %, SNR {:.1} dB, R² {:.6}", 100.0 * m.nrmse, m.snr_db, m.r2);
        assert!(m.nrmse < 0.005, "{name}: NRMSE {:.4} %", 100.0 * m.nrmse);
        assert!(m.r2 > 0.999, "{name}: R² {}", m.r2);
        assert_eq!(m.samples, ROWS);
    }
}

#[test]
fn a_model_replayed_against_its_own_output_agrees_to_1e_9() {
    let b = bench();
    let time_s: Vec<f64> = (0..ROWS).map(|n| n as f64 * PERIOD_S).collect();
    let (v, tl): (Vec<f64>, Vec<f64>) = time_s.iter().map(|t| inputs(*t)).unzip();
    let profile = Profile {
        source: "profile".into(),
        time_s: time_s.clone(),
        columns: vec![(BenchInput::ArmatureVoltage, v.clone()), (BenchInput::LoadTorque, tl.clone())],
    };
    let run = run_bench(&b, &profile, &BenchOptions { sample_s: Some(PERIOD_S), ..BenchOptions::default() })
        .unwrap();
    let col = |n: &str| run.columns[run.names.iter().position(|c| c == n).unwrap()].clone();
    assert_eq!(col("time_s").len(), ROWS);
    let mut csv =
        String::from("time_s,armature_voltage_v,load_torque_nm,armature_current_a,speed_radps,torque_nm\n");
    let (i, w, t) = (col("armature_current_a"), col("speed_radps"), col("torque_nm"));
    for n in 0..ROWS {
        writeln!(csv, "{:?},{:?},{:?},{:?},{:?},{:?}", time_s[n], v[n], tl[n], i[n], w[n], t[n]).unwrap();
    }
    let measured = Measured::from_csv_str(&csv, "own.csv").unwrap();
    let r = replay(&Model::Machine(Box::new(b)), &measured).unwrap();
    assert_eq!(r.signals.len(), 3);
    for (name, m) in &r.signals {
        assert!(m.nrmse < 1e-9, "{name}: NRMSE {:e}", m.nrmse);
    }
}

#[test]
fn bad_measurements_name_the_problem() {
    let model = Model::Machine(Box::new(bench()));
    let err = |csv: &str| match Measured::from_csv_str(csv, "bad.csv") {
        Err(e) => e.to_string(),
        Ok(m) => replay(&model, &m).unwrap_err().to_string(),
    };
    // A column the model neither takes nor writes.
    let e = err("time_s,armature_voltage_v,winding_temperature_c\n0,1,20\n0.001,1,20\n0.002,1,20\n");
    assert!(e.contains("unknown unit `c`"), "{e}");
    let e = err("time_s,armature_voltage_v,rotor_flux_v\n0,1,2\n0.001,1,2\n0.002,1,3\n");
    assert!(e.contains("`rotor_flux_v`") && e.contains("missing column"), "{e}");
    // No output to compare.
    let e = err("time_s,armature_voltage_v\n0,1\n0.001,1\n0.002,1\n");
    assert!(e.contains("no measured output"), "{e}");
    // A constant measured signal.
    let e = err("time_s,armature_voltage_v,armature_current_a\n0,1,2\n0.001,1,2\n0.002,1,2\n");
    assert!(e.contains("armature_current_a") && e.contains("constant"), "{e}");
    // Too few points; time going back.
    assert!(
        err("time_s,armature_voltage_v,armature_current_a\n0,1,2\n0.001,1,3\n").contains("too few points")
    );
    let e = err("time_s,armature_voltage_v,armature_current_a\n0,1,2\n0.002,1,3\n0.001,1,4\n");
    assert!(e.contains("bad.csv:4") && e.contains("strictly increasing"), "{e}");
}

#[test]
fn two_runs_compare_column_by_column() {
    let a = RunFolder::from_csv_str("time_s,x_a,g_rad\n0,0,0\n1,1,0\n2,2,0\n3,3,0\n", "a").unwrap();
    // The candidate on another time base: x = t except 4 at t = 3.
    let b = RunFolder::from_csv_str("time_s,x_a,g_rad,y_v\n0,0,0,1\n1.5,1.5,0,2\n2,2,0,3\n3,4,0,4\n", "b")
        .unwrap();
    let v = compare_runs(&a, &b, &[]).unwrap();
    // Resampled onto 0, 1, 2, 3: [0, 1, 2, 4] — the first hand example.
    assert!((v.signals["x_a"].nrmse - 1.0 / 6.0).abs() < 1e-15);
    assert!(v.skipped["g_rad"].contains("constant"));
    assert!(v.skipped["y_v"].contains("not in the reference"));
    assert_eq!(v.signals.len(), 1);
}
