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

mod efficiency_map {
    use tractive::cycle::DriveCycle;
    use tractive::machines::{MapGrid, MotorConfig, efficiency_map_of};
    use tractive::sim::{RunOptions, run_dynamic, run_quasi_static};
    use tractive::vehicle::Vehicle;

    /// The parcar with its physical DC machine replaced by its tabulated map (no controller).
    fn mapped(v: &Vehicle, grid: MapGrid) -> Vehicle {
        let mut c = v.config.clone();
        c.motor = MotorConfig::EfficiencyMap(efficiency_map_of(&v.machine, grid).unwrap());
        c.motor_controller = None;
        Vehicle::from_config(&c, None).unwrap()
    }

    /// Quasi-static runs of the parcar on 001's route: physical model and its map, with series.
    fn both_on_the_route(grid: MapGrid) -> (Vehicle, tractive::sim::TimeSeries, tractive::sim::TimeSeries) {
        let v = Vehicle::load("parcar").unwrap();
        let cycle = DriveCycle::builtin("euv-route").unwrap();
        let o = RunOptions { record: true, ..RunOptions::default() };
        let a = run_quasi_static(&v, &cycle, &o).unwrap().series.unwrap();
        let b = run_quasi_static(&mapped(&v, grid), &cycle, &o).unwrap().series.unwrap();
        (v, a, b)
    }

    #[test]
    fn the_tabulated_map_reproduces_the_physical_quasi_static_energy() {
        let (v, a, b) = both_on_the_route(MapGrid::default());
        assert!(v.machine.losses != mapped(&v, MapGrid::default()).machine.losses);
        let t = a.column("time_s").unwrap();
        let (pe_a, pm_a, pe_b) = (
            a.column("power_motor_electrical_w").unwrap(),
            a.column("power_motor_shaft_w").unwrap(),
            b.column("power_motor_electrical_w").unwrap(),
        );
        let (mut moving, mut e_phys, mut e_map, mut idle_s) = (0.0, 0.0, 0.0, 0.0);
        for k in 1..t.len() {
            let dt = t[k] - t[k - 1];
            e_phys += pe_a[k] * dt;
            e_map += pe_b[k] * dt;
            if pm_a[k] == 0.0 {
                idle_s += dt;
            } else {
                moving += pe_a[k] * dt;
            }
        }
        // Where the shaft gives or takes power the map holds the machine's losses: its energy
        // within 0.5 % of the physical model's (measured: −0.16 % on the 41 × 41 grid).
        let rel = e_map / moving - 1.0;
        eprintln!(
            "map {e_map:.0} J, physical {e_phys:.0} J ({moving:.0} J moving, {idle_s} s idle), map vs moving {:+.3} %",
            100.0 * rel
        );
        assert!(rel.abs() < 0.005, "{:+.3} %", 100.0 * rel);
        // What the map cannot hold is the standing loss: the parcar's field, R_f·I_f² = 3.0 Ω ×
        // (10 A)² = 300 W (the preset's field_resistance_ohm and max_field_current_a) whenever
        // the shaft is idle. The physical energy is the map's plus that, within 0.5 %.
        let standing = 300.0 * idle_s;
        let closed = (e_map + standing) / e_phys - 1.0;
        assert!(closed.abs() < 0.005, "{:+.3} %", 100.0 * closed);
        // A coarse grid is worse: the bound is the grid's, not the model's.
        let (_, a, c) = both_on_the_route(MapGrid { speeds: 11, torques: 11 });
        let e = |s: &tractive::sim::TimeSeries| {
            let (t, p) = (s.column("time_s").unwrap(), s.column("power_motor_electrical_w").unwrap());
            (1..t.len()).map(|k| p[k] * (t[k] - t[k - 1])).sum::<f64>()
        };
        assert!(((e(&c) + standing) / e(&a) - 1.0).abs() > closed.abs());
    }

    /// 001 §III, Fig. 8: the causal DC model (here the dynamic mode: the driver, the field and
    /// armature current loops, the machine's ODEs) against the efficiency-map model (the
    /// quasi-static mode with the map tabulated from the same machine) after one lap of the EUV
    /// route: 001 finds about 0.75 % SOC apart.
    #[test]
    fn parcar_causal_dc_model_against_its_efficiency_map_after_one_lap() {
        let v = Vehicle::load("parcar").unwrap();
        let cycle = DriveCycle::builtin("euv-route").unwrap();
        let o = RunOptions::default();
        let causal = run_dynamic(&v, &cycle, &o).unwrap().summary;
        let map = run_quasi_static(&mapped(&v, MapGrid::default()), &cycle, &o).unwrap().summary;
        let used = |s0: f64, s1: f64| 100.0 * (s0 - s1);
        let (u_causal, u_map) =
            (used(causal.soc_initial, causal.soc_final), used(map.soc_initial, map.soc_final));
        let points = u_causal - u_map;
        let relative = 100.0 * points / u_causal;
        eprintln!(
            "SOC used: causal {u_causal:.4} %, map {u_map:.4} %: {points:.4} SOC points apart ({relative:.2} % of the causal model's use); 001: ≈ 0.75 %"
        );
        // Both drive one lap on the same battery: the same order of SOC use, the causal model
        // using more (it carries the field's standing loss and its transients).
        assert!(u_causal > 0.5 && u_map > 0.5, "{u_causal} {u_map}");
        assert!(points > 0.0 && relative < 15.0, "{points} points, {relative} %");
    }

    /// 003 §5 compares its PSIM (switched chopper) and Simulink (averaged) models of the golf cart
    /// by the SNR of i_a, ω_m and τ_e: 15.17, 18.72, 21.61 dB. Here the same vehicle with its
    /// armature chopper switched at 1 kHz (003 §3) against the averaged one, over a 10 s start to
    /// 15 km/h; the switched run is the reference (the signal).
    #[test]
    fn golf_cart_switched_against_averaged_chopper_by_snr() {
        use tractive::power::{ChopperConfig, ChopperModel, Topology};
        use tractive::validate::{RunFolder, compare_runs};
        let v = Vehicle::load("golf-cart").unwrap();
        let t: Vec<f64> = (0..=10).map(f64::from).collect();
        let speed: Vec<f64> = t.iter().map(|t| (t / 6.0).min(1.0) * 15.0 / 3.6).collect();
        let cycle = DriveCycle::flat("start to 15 km/h", t, speed).unwrap();
        let signals = ["winding_current_1_a", "motor_speed_radps", "motor_torque_nm"];
        let averaged_columns = std::cell::RefCell::new(Vec::new());
        let run = |model| {
            let mut c = v.config.clone();
            c.motor_controller.as_mut().unwrap().armature_chopper = Some(ChopperConfig {
                model,
                topology: Topology::OneQuadrant,
                switching_frequency_hz: Some(1000.0),
                switch_resistance_ohm: 0.0,
                switch_threshold_v: 0.0,
                diode_resistance_ohm: 0.0,
                diode_forward_v: 0.0,
            });
            let veh = Vehicle::from_config(&c, None).unwrap();
            let o =
                RunOptions { record: true, sample_s: Some(1e-4), dt_s: Some(5e-6), ..RunOptions::default() };
            let s = run_dynamic(&veh, &cycle, &o).unwrap().series.unwrap();
            if model == ChopperModel::Averaged {
                *averaged_columns.borrow_mut() = ["winding_current_1_a", "duty_1", "battery_voltage_v"]
                    .iter()
                    .map(|n| s.column(n).unwrap().to_vec())
                    .collect();
            }
            RunFolder {
                source: format!("{model:?}"),
                time_s: s.column("time_s").unwrap().to_vec(),
                columns: signals.iter().map(|n| (n.to_string(), s.column(n).unwrap().to_vec())).collect(),
            }
        };
        let r = compare_runs(&run(ChopperModel::Switched), &run(ChopperModel::Averaged), &[]).unwrap();
        for (name, paper) in signals.iter().zip([15.17, 18.72, 21.61]) {
            let m = r.signals[*name];
            eprintln!("{name}: SNR {:.2} dB (003: {paper} dB), NRMSE {:.3} %", m.snr_db, 100.0 * m.nrmse);
            // 003's figures compare two models that also differ in their friction terms (003
            // Table 4), so they bound nothing here; the two chopper models of one vehicle agree far
            // better than 003's pair.
            assert!(m.snr_db > paper, "{name}: {}", m.snr_db);
        }
        // A ceiling on the current's SNR in closed form: the switched current carries the CCM
        // ripple the averaged one lacks, a triangle of Δi = V·D(1 − D)/(f·L) peak to peak
        // (chopper.rs, T ≪ τ = 496 ms) whose mean square is Δi²/12, L = L_A + L_S = 58 mH (003
        // Table 3); the error is at least that, so SNR ≤ 10·log10(Σi²/Σ(Δi²/12)) over the rows
        // (0.2 dB for sampling the triangle at ten fixed phases). Today the ripple is ≈ 1/6 of
        // the error power (67.0 dB ceiling, 59.5 dB): the rest is the duty's once-per-period
        // sampling and the start, which have no closed form here.
        let c = averaged_columns.borrow();
        let (i, d, v_bus) = (&c[0], &c[1], &c[2]);
        let l = 0.033 + 0.025;
        let (mut signal, mut noise) = (0.0, 0.0);
        for k in 0..i.len() {
            let ripple = v_bus[k] * d[k] * (1.0 - d[k]) / (1000.0 * l);
            signal += i[k] * i[k];
            noise += ripple * ripple / 12.0;
        }
        let closed = 10.0 * (signal / noise).log10();
        let got = r.signals["winding_current_1_a"].snr_db;
        eprintln!("winding_current_1_a: SNR {got:.2} dB, ripple-only ceiling {closed:.2} dB");
        assert!(got <= closed + 0.2, "{got} vs {closed}");
    }
}

/// A vehicle's pedals replayed through the open-loop driver reproduce its own run: the muev
/// driven by a throttle/brake record, its speed and battery current recorded, then replayed.
#[test]
fn a_vehicle_replayed_with_its_own_pedals_agrees_to_1e_9() {
    use tractive::control::DriverConfig;
    use tractive::control::driver::OpenLoopConfig;
    use tractive::cycle::DriveCycle;
    use tractive::sim::{RunOptions, run_dynamic};
    use tractive::vehicle::Vehicle;
    let dir = tempfile::tempdir().unwrap();
    let pedals = dir.path().join("pedals.csv");
    let mut text = String::from("time_s,throttle,brake\n");
    for k in 0..=200 {
        let t = f64::from(k) * 0.1;
        let (th, br) = if t < 8.0 {
            (0.6, 0.0)
        } else if t < 14.0 {
            (0.2, 0.0)
        } else if t < 16.0 {
            (0.0, 0.1)
        } else {
            (0.3, 0.0)
        };
        writeln!(text, "{t:.1},{th},{br}").unwrap();
    }
    std::fs::write(&pedals, &text).unwrap();
    let base = Vehicle::load("muev").unwrap();
    let mut c = base.config.clone();
    c.driver = Some(DriverConfig::OpenLoop(OpenLoopConfig { file: pedals.clone() }));
    let v = Vehicle::from_config(&c, None).unwrap();
    let time: Vec<f64> = (0..=200).map(|k| f64::from(k) * 0.1).collect();
    let cycle = DriveCycle::flat("pedals", time.clone(), vec![0.0; time.len()]).unwrap();
    // The step the replay takes: the drive's allowed step shortened to divide 0.1 s.
    let allowed =
        tractive::sim::Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap().recommended_dt_s();
    let dt = 0.1 / (0.1 / allowed).ceil();
    let o = RunOptions { record: true, sample_s: Some(0.1), dt_s: Some(dt), ..RunOptions::default() };
    let s = run_dynamic(&v, &cycle, &o).unwrap().series.unwrap();
    let (t, speed, current) =
        (s.column("time_s").unwrap(), s.column("speed_mps").unwrap(), s.column("battery_current_a").unwrap());
    let mut csv = String::from("time_s,throttle,brake,speed_mps,battery_current_a\n");
    for (k, line) in text.lines().skip(1).enumerate() {
        // The recorded row at this sample's time (the recorder may add a last row at the end).
        let r = t
            .iter()
            .position(|x| (x - time[k]).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no row at {}: {:?} … {:?}", time[k], &t[..4], &t[t.len() - 3..]));
        writeln!(csv, "{line},{:?},{:?}", speed[r], current[r]).unwrap();
    }
    let measured_path = dir.path().join("measured.csv");
    std::fs::write(&measured_path, csv).unwrap();
    let measured = Measured::from_path(&measured_path).unwrap();
    let r = replay(&Model::Vehicle(Box::new(base)), &measured).unwrap();
    assert_eq!(r.inputs, ["throttle", "brake"]);
    assert!(speed.iter().cloned().fold(0.0, f64::max) > 3.0, "the pedals move the kart");
    for (name, m) in &r.signals {
        assert!(m.nrmse < 1e-9, "{name}: {:e}", m.nrmse);
    }
    assert_eq!(r.signals.len(), 2);
}

/// A vehicle on the roller rig replayed against its own simulated rig run: ELBA on its rig, the
/// driver following a measured speed trace, the rig's speed and motor current compared.
#[test]
fn a_rig_replayed_against_its_own_run_agrees_to_1e_8() {
    use tractive::cycle::DriveCycle;
    use tractive::rig::Rig;
    use tractive::rig::simulate::{SimulateOptions, simulate};
    use tractive::vehicle::Vehicle;
    let vehicle = Vehicle::load("elba").unwrap();
    let rig = Rig::load("elba-rig").unwrap();
    let t: Vec<f64> = (0..=30).map(f64::from).collect();
    let v: Vec<f64> = t
        .iter()
        .map(|t| {
            if *t < 10.0 {
                0.4 * t
            } else if *t < 20.0 {
                4.0
            } else {
                4.0 - 0.4 * (t - 20.0)
            }
        })
        .collect();
    let cycle = DriveCycle::flat("trace", t, v).unwrap();
    let sim = simulate(
        &vehicle,
        &rig,
        &cycle,
        &SimulateOptions { causes: false, record: true, ..SimulateOptions::default() },
    )
    .unwrap();
    let col = |n: &str| &sim.columns[sim.names.iter().position(|c| *c == n).unwrap()];
    let (time, speed, rig_speed, current) =
        (col("time_s"), col("cycle_speed_mps"), col("rig_speed_mps"), col("current_a"));
    let mut csv = String::from("time_s,speed_mps,rig_speed_mps,current_a\n");
    for k in 0..time.len() {
        // Times as a logger prints them (the record's 29.900000000000002 as 29.9).
        writeln!(csv, "{:.6},{:?},{:?},{:?}", time[k], speed[k], rig_speed[k], current[k]).unwrap();
    }
    let measured = Measured::from_csv_str(&csv, "rig.csv").unwrap();
    let r = replay(&Model::Rig(Box::new(vehicle), Box::new(rig)), &measured).unwrap();
    assert_eq!(r.inputs, ["speed_mps"]);
    assert_eq!(r.signals.len(), 2);
    // The trace rebuilt from the 0.1 s record is the cycle's own piecewise-linear trace up to the
    // rounding of the recorded times.
    for (name, m) in &r.signals {
        assert!(m.nrmse < 1e-8, "{name}: {:e}", m.nrmse);
    }
}
