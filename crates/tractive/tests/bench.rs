//! A machine on a test bench (the open plant with a shaft instead of a vehicle): 002's PM DC rig
//! motor under a voltage step against the closed form, 000's separately excited motor on Table
//! 2's no-load runs, 004's two PMSMs on one compliant shaft, and the stepping API (named inputs
//! and outputs, errors as values, clones that stay identical).

use std::path::PathBuf;

use tractive::bench::{Bench, BenchOptions, Profile, run_bench};
use tractive::mechanics::{CompliantCoupling, Shaft};
use tractive::plant::{DriveMode, Initial, Plant, PlantBuilder, PlantError, Store};
use tractive::vehicle::Auxiliaries;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/bench")
}

/// 002's parameters, as the example file holds them (the test states them again, so that the
/// expected values do not come from the code under test).
const R: f64 = 0.46;
const L: f64 = 3.1e-3;
const K: f64 = 0.1286;
const D_M: f64 = 8.362e-4;
const T_C: f64 = 0.1086;
const J: f64 = 6.03e-3;

#[test]
fn pm_dc_voltage_step_follows_the_closed_form_first_order_response() {
    let bench = Bench::from_path(&examples().join("pm-dc-rig-motor.toml")).unwrap();
    let v = 12.0;
    let profile =
        Profile::from_csv_str(&format!("time_s,armature_voltage_v\n0,{v}\n2.0,{v}\n"), "step.csv").unwrap();
    let run =
        run_bench(&bench, &profile, &BenchOptions { step_s: Some(1e-4), ..BenchOptions::default() }).unwrap();
    let col = |name: &str| &run.columns[run.names.iter().position(|n| n == name).unwrap()];
    let (t, w, i) = (col("time_s"), col("speed_radps"), col("armature_current_a"));

    // 002 eq. 15–18: K_s = (K·V/R − T_c)/(d_m + K_T·K_emf/R), τ = J·R/(d_m·R + K_T·K_emf).
    let k_s = (K * v / R - T_C) / (D_M + K * K / R);
    let tau = J * R / (D_M * R + K * K);
    // The exact solution with the inductance kept (for ω > 0 the Coulomb term is constant):
    // x' = A·x + b, x = x_ss + e^{At}(x0 − x_ss), e^{At} by Sylvester's formula (real eigenvalues).
    let a = [[-R / L, -K / L], [K / J, -D_M / J]];
    let (tr, det) = (a[0][0] + a[1][1], a[0][0] * a[1][1] - a[0][1] * a[1][0]);
    let disc = (tr * tr / 4.0 - det).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, tr / 2.0 - disc);
    let i_ss = (D_M * k_s + T_C) / K;
    let exact = |t: f64| {
        let (e1, e2) = ((l1 * t).exp(), (l2 * t).exp());
        // e^{At} = [(A − λ2)e^{λ1 t} − (A − λ1)e^{λ2 t}]/(λ1 − λ2); x0 − x_ss = (−i_ss, −k_s).
        let m = |r: usize, c: usize| {
            let id = if r == c { 1.0 } else { 0.0 };
            ((a[r][c] - l2 * id) * e1 - (a[r][c] - l1 * id) * e2) / (l1 - l2)
        };
        k_s + m(1, 0) * (-i_ss) + m(1, 1) * (-k_s)
    };
    let (mut worst_exact, mut worst_first_late, mut worst_first) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..t.len() {
        let first = k_s * (1.0 - (-t[k] / tau).exp());
        worst_exact = worst_exact.max((w[k] - exact(t[k])).abs() / k_s);
        worst_first = worst_first.max((w[k] - first).abs() / k_s);
        if t[k] >= 3.0 * tau {
            worst_first_late = worst_first_late.max((w[k] - first).abs() / k_s);
        }
    }
    let w_end = *w.last().unwrap();
    eprintln!(
        "002 step: K_s {k_s:.4} rad/s (end {w_end:.4}), τ {tau:.5} s; worst vs the exact 2nd-order {worst_exact:.2e}, \
         vs the first-order curve {worst_first:.2e} (t ≥ 3τ: {worst_first_late:.2e}) of K_s"
    );
    // Within 0.5 % of K_s: the steady speed, and the first-order curve once the electrical
    // transient (τ_e = L/R = 6.7 ms, which 002's first-order model neglects) has died out.
    assert!((w_end - k_s).abs() / k_s < 0.005, "steady speed {w_end} vs {k_s}");
    assert!(worst_first_late < 0.005, "first order, t ≥ 3τ: {worst_first_late}");
    // Before that the neglected inductance delays the response by about τ_e: the gap to the first-
    // order curve stays below τ_e/(τ − τ_e) of K_s, its closed-form bound.
    let tau_e = L / R;
    assert!(worst_first < tau_e / (tau - tau_e), "first order: {worst_first}");
    // With the inductance the closed form holds everywhere.
    assert!(worst_exact < 0.005, "exact: {worst_exact}");
    // The steady current carries the friction: K·i = d_m·ω + T_c.
    assert!((i.last().unwrap() - i_ss).abs() / i_ss < 0.005);
    // The energy ledger closes: supply = copper + friction + kinetic + magnetic.
    assert!(run.summary.audit_residual_fraction < 1e-6, "audit {}", run.summary.audit_residual_fraction);
}

#[test]
fn separately_excited_motor_reproduces_table_2_no_load_speeds_within_10_percent() {
    let bench = Bench::from_path(&examples().join("muev-motor.toml")).unwrap();
    let profile = Profile::from_path(&examples().join("table2-no-load.csv")).unwrap();
    let run = run_bench(&bench, &profile, &BenchOptions { sample_s: Some(0.01), ..BenchOptions::default() })
        .unwrap();
    let col = |name: &str| &run.columns[run.names.iter().position(|n| n == name).unwrap()];
    let (t, w) = (col("time_s"), col("speed_radps"));
    // 000 Table 2 (measured), from the validation data.
    let table = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/dc/000-table2-no-load/table2.csv"),
    )
    .unwrap();
    for (level, line) in table.lines().skip(1).enumerate() {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let rpm_measured = f[4];
        // The end of the level's 2 s hold.
        let t_end = 2.0 * (level + 1) as f64 - 0.01;
        let k = t.iter().position(|&x| x >= t_end - 1e-9).unwrap();
        let rpm = w[k] * 60.0 / (2.0 * std::f64::consts::PI);
        let err = (rpm - rpm_measured) / rpm_measured;
        eprintln!("{} V: {rpm:.0} rpm vs {rpm_measured} ({:+.1} %)", f[0], 100.0 * err);
        assert!(err.abs() < 0.10, "{} V: {rpm} vs {rpm_measured}", f[0]);
    }
    assert!(run.summary.audit_residual_fraction < 1e-4, "audit {}", run.summary.audit_residual_fraction);
}

/// 004's bench PMSM (p = 4, K_e = 4.75 V/krpm, R_s = 0.36 Ω, L = 0.201 mH, J_r = 7 kg·mm², 6 krpm)
/// with its inverter limits, on a 37.3 V bus.
fn bench_pmsm() -> Bench {
    let text = r#"
name = "004 bench PMSM"
[motor]
model = "pmsm"
pole_pairs = 4
stator_resistance_ohm = 0.36
d_axis_inductance_h = 0.201e-3
q_axis_inductance_h = 0.201e-3
back_emf_line_rms_v_per_krpm = 4.75
max_phase_current_peak_a = 8.0
max_speed_rpm = 6000.0
rotor_inertia_kgm2 = 7e-6
[motor.friction]
coulomb_torque_nm = 0.004
viscous_nm_s_per_rad = 2e-5
[motor_controller]
max_armature_current_a = 8.0
max_speed_rpm = 6000.0
current_loop_bandwidth_hz = 500.0
[bench]
load_inertia_kgm2 = 0.0
supply_voltage_v = 37.3
"#;
    Bench::from_toml_str(text, "004 bench", None).unwrap()
}

/// 004's topology: the motor under test in torque mode and the load machine in speed mode on one
/// compliant (spider) coupling, both inverters on a 37.3 V supply.
fn two_pmsm_bench() -> Plant {
    let m = bench_pmsm();
    let (drive, v, r) = m.controlled.clone().unwrap();
    let pi = tractive::control::Pi::new("speed_loop", 1e-3, 0.02, -0.3, 0.3).unwrap();
    let mut b = PlantBuilder::new()
        .bus("supply", Store::Ideal { voltage_v: v, resistance_ohm: r }, Auxiliaries::none())
        .unwrap();
    let a = b.shaft("mut_shaft", Shaft::new("j", m.inertia_kgm2, None).unwrap(), None).unwrap();
    let l = b.shaft("load_shaft", Shaft::new("j", m.inertia_kgm2, None).unwrap(), None).unwrap();
    b.coupling("spider", CompliantCoupling { stiffness_nm_per_rad: 20.0, damping_nm_s_per_rad: 1e-3 }, a, l)
        .unwrap();
    b.drive("mut", drive.clone(), a, DriveMode::Torque).unwrap();
    b.drive("load", drive, l, DriveMode::Speed { pi }).unwrap();
    b.build(&Initial::default()).unwrap()
}

#[test]
fn two_pmsms_on_a_compliant_shaft_balance_their_torques_and_close_the_ledger() {
    let mut p = two_pmsm_bench();
    let h = 2e-5;
    let w_ref = 2000.0 * std::f64::consts::PI / 30.0;
    p.set_input("load.speed_ref_radps", w_ref).unwrap();
    p.set_input("mut.torque_ref_nm", 0.15).unwrap();
    for _ in 0..(1.0 / h) as usize {
        p.step(h).unwrap();
    }
    let o = |n: &str| p.output(n).unwrap();
    let (t_mut, t_load, t_c) = (o("mut.shaft_torque_nm"), o("load.shaft_torque_nm"), o("spider.torque_nm"));
    let (w_a, w_b) = (o("mut_shaft.speed_radps"), o("load_shaft.speed_radps"));
    let audit = p.audit();
    eprintln!(
        "004 bench: ω {w_a:.3}/{w_b:.3} rad/s (ref {w_ref:.3}); torques mut {t_mut:.6}, coupling {t_c:.6}, load {t_load:.6} N·m; audit {:.2e} (in {:.3} J)",
        audit.residual_fraction, audit.input_j
    );
    assert!((w_b - w_ref).abs() / w_ref < 1e-3, "speed loop: {w_b} vs {w_ref}");
    assert!((w_a - w_b).abs() / w_ref < 1e-4);
    // Steady state: what the motor under test gives, the coupling carries and the load takes.
    assert!((t_mut - t_c).abs() < 1e-4 * t_mut.abs().max(1e-3), "{t_mut} vs {t_c}");
    assert!((t_load + t_c).abs() < 1e-4 * t_mut.abs().max(1e-3), "{t_load} vs {t_c}");
    // The motor under test follows its shaft-torque reference (its controller's operating point
    // covers its own friction).
    assert!((t_mut - 0.15).abs() < 1e-3 * 0.15, "{t_mut}");
    assert!(audit.residual_fraction < 1e-3, "ledger residual {}", audit.residual_fraction);
}

#[test]
fn a_plant_is_stepped_by_name_cloned_mid_run_and_reports_errors_as_values() {
    fn is_send<T: Send + Sync + Clone>() {}
    is_send::<Plant>();
    let mut p = two_pmsm_bench();
    p.set_input("load.speed_ref_radps", 150.0).unwrap();
    p.set_input("mut.torque_ref_nm", 0.1).unwrap();
    for _ in 0..5000 {
        p.step(2e-5).unwrap();
    }
    let mut twin = p.clone();
    let worker = std::thread::spawn(move || {
        for _ in 0..5000 {
            twin.step(2e-5).unwrap();
        }
        twin
    });
    for _ in 0..5000 {
        p.step(2e-5).unwrap();
    }
    let twin = worker.join().unwrap();
    assert_eq!(p.state(), twin.state(), "a clone stepped on another thread stays identical");
    assert_eq!(p.ledger(), twin.ledger());

    assert!(matches!(p.set_input("mut.nonsense", 1.0), Err(PlantError::UnknownInput { .. })));
    assert!(matches!(p.set_input("mut.torque_ref_nm", f64::NAN), Err(PlantError::NonFiniteInput { .. })));
    assert!(matches!(p.output("warp_factor"), Err(PlantError::UnknownOutput { .. })));
    assert!(matches!(p.step(0.0), Err(PlantError::BadStep { .. })));
    assert!(matches!(p.step(f64::NAN), Err(PlantError::BadStep { .. })));
    // A bare name works where it is unique, and names the same input as the full one.
    assert_eq!(p.input("speed_ref_radps").unwrap(), p.input("load.speed_ref_radps").unwrap());
    assert!(p.input("torque_ref_nm").is_ok());
    // Unique state names, one per state.
    assert_eq!(p.state_names().len(), p.parts().nodes.len() + 2 * p.parts().drives.len() + 1);
    assert_eq!(p.state().len() - p.ledger().len(), p.state_names().len());
}

#[test]
fn bench_errors_name_the_file_line_and_column() {
    let bench = Bench::from_path(&examples().join("pm-dc-rig-motor.toml")).unwrap();
    let bad = |csv: &str| Profile::from_csv_str(csv, "p.csv").unwrap_err().to_string();
    assert!(
        bad("time_s,armature_voltage_v,flux_capacitor_v\n0,1,2\n1,1,2\n")
            .contains("p.csv:1, column `flux_capacitor_v`: unknown column")
    );
    assert!(bad("time_s,armature_voltage_v\n0,1\n0,1\n").contains("p.csv:3, column `time_s`"));
    assert!(bad("time_s,armature_voltage_v\n0,1\n1,NaN\n").contains("p.csv:3, column `armature_voltage_v`"));
    assert!(bad("time_s,armature_voltage_v\n0,1\n1,x\n").contains("`x` is not a number"));
    assert!(bad("time_s\n0\n1\n").contains("no input column"));
    // A column the machine does not take, and no column for the machine at all.
    let p = Profile::from_csv_str("time_s,field_voltage_v\n0,1\n1,1\n", "f.csv").unwrap();
    let e = run_bench(&bench, &p, &BenchOptions::default()).unwrap_err().to_string();
    assert!(e.contains("field_voltage_v") && e.contains("armature_voltage_v"), "{e}");
    let p = Profile::from_csv_str("time_s,load_torque_nm\n0,1\n1,1\n", "l.csv").unwrap();
    let e = run_bench(&bench, &p, &BenchOptions::default()).unwrap_err().to_string();
    assert!(e.contains("no input column for the machine"), "{e}");
    // A bad bench file: the key and its line.
    let e = Bench::from_toml_str(
        "name = \"x\"\n[motor]\nmodel = \"constant_efficiency\"\nefficiency = 0.9\n[bench]\nload_inertia_kgm2 = 1.0\n",
        "b.toml",
        None,
    );
    assert!(e.is_err());
    let e = Bench::from_toml_str(
        &std::fs::read_to_string(examples().join("pm-dc-rig-motor.toml"))
            .unwrap()
            .replace("load_inertia_kgm2 = 0.0", "load_inertia_kgm2 = -1.0"),
        "b.toml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("b.toml:") && e.contains("bench.load_inertia_kgm2"), "{e}");
}

#[test]
fn a_bad_solver_choice_is_an_error_not_a_silent_fallback() {
    use tractive::plant::Solver;
    let mut p = two_pmsm_bench();
    // A tolerance the adaptive solvers refuse: reported, and the plant keeps its integrator.
    let e = p.set_solver(Solver::Dopri5 { rtol: 2.0 }, 1e-4).unwrap_err();
    assert!(matches!(e, PlantError::Solver { .. }), "{e}");
    assert!(e.to_string().contains("rtol"), "{e}");
    assert!(p.set_solver(Solver::Rodas4 { rtol: 1e-6 }, 1e-4).is_ok());
    p.set_input("load.speed_ref_radps", 100.0).unwrap();
    for _ in 0..10 {
        p.step(1e-4).unwrap();
    }
    // The vehicle run refuses it the same way.
    let v = tractive::vehicle::Vehicle::load("bmw-i3").unwrap();
    let mut sim = tractive::sim::Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    assert!(sim.set_solver(Solver::Rodas4 { rtol: f64::NAN }, 0.01).is_err());
}

/// 002's PM DC motor through a current-controlled chopper of `chopper` (TOML lines), on a 36 V
/// supply, its speed imposed.
fn chopper_bench(chopper: &str) -> Bench {
    let text = format!(
        r#"
name = "PM DC on a chopper"
[motor]
model = "permanent_magnet_dc"
rotor_inertia_kgm2 = 6.03e-3
armature_resistance_ohm = 0.46
armature_inductance_h = 3.1e-3
flux_constant_v_s_per_rad = 0.1286
[motor.friction]
coulomb_torque_nm = 0.1086
viscous_nm_s_per_rad = 8.362e-4
[motor_controller]
max_armature_current_a = 40.0
max_speed_rpm = 3000.0
[motor_controller.armature_chopper]
{chopper}
[bench]
load_inertia_kgm2 = 0.0
supply_voltage_v = 36.0
"#
    );
    Bench::from_toml_str(&text, "chopper bench", None).unwrap()
}

#[test]
fn a_switched_chopper_from_the_file_ripples_as_the_closed_form_says() {
    let f_sw = 1000.0;
    let bench = chopper_bench(&format!(
        "model = \"switched\"\ntopology = \"two_quadrant\"\nswitching_frequency_hz = {f_sw}\nswitch_resistance_ohm = 0.0\nswitch_threshold_v = 0.0\ndiode_resistance_ohm = 0.0\ndiode_forward_v = 0.0"
    ));
    let w = 100.0;
    let profile = Profile::from_csv_str(
        &format!("time_s,speed_radps,torque_ref_nm\n0,{w},1.0\n0.4,{w},1.0\n"),
        "p.csv",
    )
    .unwrap();
    let run = run_bench(&bench, &profile, &BenchOptions::default()).unwrap();
    let col = |name: &str| &run.columns[run.names.iter().position(|n| n == name).unwrap()];
    let (t, i) = (col("time_s"), col("armature_current_a"));
    assert!((run.summary.step_s - 1.0 / f_sw / 200.0).abs() < 1e-12, "step {}", run.summary.step_s);
    // The last 20 carrier periods, at steady state (the recording starts on a period boundary:
    // 200 steps a period). Each period's duty is its share of gate-on steps (the current rises
    // exactly while the gate is on); its peak-to-peak ripple must be the CCM closed form of an
    // ideal chopper on an R-L(-E) load (chopper.rs):
    // Δi = (V/R)(1 − e^{−DT/τ})(1 − e^{−(1−D)T/τ})/(1 − e^{−T/τ}).
    let (r, l, v) = (0.46, 3.1e-3, 36.0);
    let (tp, tau) = (1.0 / f_sw, l / r);
    let closed = |d: f64| {
        (v / r) * (1.0 - (-d * tp / tau).exp()) * (1.0 - (-(1.0 - d) * tp / tau).exp())
            / (1.0 - (-tp / tau).exp())
    };
    let from = t.iter().position(|&x| x >= 0.38 - 1e-9).unwrap();
    let mut worst = 0.0f64;
    for p in 0..20 {
        let seg = &i[from + p * 200..=from + (p + 1) * 200];
        let (lo, hi) = seg.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let d = seg.windows(2).filter(|w| w[1] > w[0]).count() as f64 / 200.0;
        let err = ((hi - lo) - closed(d)).abs() / closed(d);
        worst = worst.max(err);
        if p < 2 {
            eprintln!(
                "switched chopper, period {p}: D {d:.3}, ripple {:.4} A vs closed form {:.4} A",
                hi - lo,
                closed(d)
            );
        }
    }
    assert!(worst < 0.005, "ripple off the closed form by {worst}");
    let mean = i[from..].iter().sum::<f64>() / (i.len() - from) as f64;
    // The energy ledger still closes with the current switching.
    assert!(run.summary.audit_residual_fraction < 1e-6, "audit {}", run.summary.audit_residual_fraction);
    // The averaged chopper of the same file has no ripple and the same mean.
    let averaged = chopper_bench(
        "model = \"averaged\"\ntopology = \"two_quadrant\"\nswitching_frequency_hz = 1000.0\nswitch_resistance_ohm = 0.0\nswitch_threshold_v = 0.0\ndiode_resistance_ohm = 0.0\ndiode_forward_v = 0.0",
    );
    let a = run_bench(&averaged, &profile, &BenchOptions { step_s: Some(5e-6), ..BenchOptions::default() })
        .unwrap();
    let ia = &a.columns[a.names.iter().position(|n| n == "armature_current_a").unwrap()];
    let (alo, ahi) =
        ia[from..].iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(x, y), &c| (x.min(c), y.max(c)));
    assert!(ahi - alo < 1e-6 * ahi, "averaged ripple {}", ahi - alo);
    assert!((ia[ia.len() - 1] - mean).abs() / mean < 0.01, "{} vs {mean}", ia[ia.len() - 1]);
}

#[test]
fn a_lossy_chopper_from_the_file_books_its_conduction_loss() {
    let lossy = chopper_bench(
        "topology = \"two_quadrant\"\nswitching_frequency_hz = 18000.0\nswitch_resistance_ohm = 0.02\nswitch_threshold_v = 0.0\ndiode_resistance_ohm = 0.02\ndiode_forward_v = 0.0",
    );
    let profile =
        Profile::from_csv_str("time_s,speed_radps,torque_ref_nm\n0,100,1.0\n0.3,100,1.0\n", "p.csv").unwrap();
    let run = run_bench(&lossy, &profile, &BenchOptions::default()).unwrap();
    let conv = run.summary.energy_kwh["motor.converter_loss"] * 3.6e6;
    // r_s = r_d = 0.02 Ω: the devices dissipate 0.02·i² whichever conducts; i ≈ 9.3 A at steady
    // state, so about 1.7 W over most of the 0.3 s.
    let i = run.columns[run.names.iter().position(|n| n == "armature_current_a").unwrap()]
        .last()
        .copied()
        .unwrap();
    let expected = 0.02 * i * i * 0.3;
    eprintln!("lossy chopper: converter loss {conv:.4} J (steady {expected:.4} J over 0.3 s)");
    assert!(conv > 0.8 * expected && conv < 1.05 * expected, "{conv} vs {expected}");
}

#[test]
fn a_linear_stage_draws_the_winding_current_and_books_what_it_does_not_pass() {
    // 002's PM DC motor at an imposed 100 rad/s on a 36 V supply, 1 N·m requested, through a
    // linear (series-pass) stage with a 0.01 Ω pass element (chopper.rs): at steady state
    // I = (T + T_c + d_m·ω)/K, the winding sees V_a = R·I + K·ω, the supply gives I (not D·I) and
    // the stage dissipates (V_s − V_a)·I.
    let bench = chopper_bench(
        "topology = \"linear\"\nswitch_resistance_ohm = 0.01\nswitch_threshold_v = 0.0\ndiode_resistance_ohm = 0.0\ndiode_forward_v = 0.0",
    );
    let (w, t_end) = (100.0, 0.4);
    let profile = Profile::from_csv_str(
        &format!("time_s,speed_radps,torque_ref_nm\n0,{w},1.0\n{t_end},{w},1.0\n"),
        "p.csv",
    )
    .unwrap();
    let run = run_bench(&bench, &profile, &BenchOptions::default()).unwrap();
    let col = |name: &str| {
        let k = run.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("{name}: {:?}", run.names));
        *run.columns[k].last().unwrap()
    };
    let (r, k, v_s) = (0.46, 0.1286, 36.0);
    let i = (1.0 + 0.1086 + 8.362e-4 * w) / k;
    let v_a = r * i + k * w;
    eprintln!(
        "linear stage: I_a {:.4} A (closed form {i:.4}), supply {:.4} A, V_a {:.4} V ({v_a:.4})",
        col("armature_current_a"),
        col("current_a"),
        col("armature_voltage_v")
    );
    assert!((col("armature_current_a") - i).abs() < 1e-3 * i);
    assert!((col("current_a") - i).abs() < 1e-3 * i, "the supply gives the winding current");
    assert!((col("armature_voltage_v") - v_a).abs() < 1e-3 * v_a);
    // The ledger: the stage's loss is the supply's energy less what reached the winding, and the
    // audit closes with it.
    let e = |name: &str| run.summary.energy_kwh[name] * 3.6e6;
    let pass = e("motor.converter_loss");
    let steady = (v_s - v_a) * i;
    eprintln!("linear stage: converter loss {pass:.3} J, steady (V_s − V_a)·I {steady:.3} W");
    assert!(pass > 0.9 * steady * t_end && pass < steady * t_end * 1.001, "{pass} vs {}", steady * t_end);
    assert!(run.summary.audit_residual_fraction < 1e-6, "audit {}", run.summary.audit_residual_fraction);
}

/// 002's PM DC motor behind a current-controlled chopper on a 24 V supply (the default ideal
/// two-quadrant chopper, 200 Hz current loop): `examples/bench/pm-dc-current-loop.toml`.
fn current_controlled_pm_dc() -> Bench {
    Bench::from_path(&examples().join("pm-dc-current-loop.toml")).unwrap()
}

#[test]
fn an_armature_current_reference_on_a_locked_shaft_reaches_its_current_and_k_t_i() {
    let bench = current_controlled_pm_dc();
    let i_ref = 5.0;
    // The shaft held at standstill (a locked rotor: speed imposed at 0).
    let profile = Profile::from_csv_str(
        &format!("time_s,armature_current_ref_a,speed_radps\n0,{i_ref},0\n0.1,{i_ref},0\n"),
        "locked.csv",
    )
    .unwrap();
    let h = 1e-5;
    let run =
        run_bench(&bench, &profile, &BenchOptions { step_s: Some(h), ..BenchOptions::default() }).unwrap();
    let col = |name: &str| &run.columns[run.names.iter().position(|n| n == name).unwrap()];
    let (t, i, torque, v) =
        (col("time_s"), col("armature_current_a"), col("torque_nm"), col("armature_voltage_v"));
    // The loop's closed form: the plant L·di/dt = v − R·i (ω = 0) under the pole-cancelling PI
    // (k_p = L·ω_c, k_i = R·ω_c) with the steady-state feed-forward R·i* gives
    // I/I* = ((a + b)s + ab)/((s + a)(s + b)), a = R/L, b = ω_c, for a reference ramped to I* over
    // T_r = 1 ms (the controller's reference period): i(t) = I*·(Q(t) − Q(t − T_r))/T_r with Q the
    // integral of the step response S(t) = 1 − (b·e^{−bt} − a·e^{−at})/(b − a),
    // Q(t) = t − (e^{−at} − e^{−bt})/(b − a).
    let (a, b, t_r) = (R / L, 2.0 * std::f64::consts::PI * 200.0, 1e-3);
    let q = |t: f64| {
        if t <= 0.0 {
            return 0.0;
        }
        t - ((-a * t).exp() - (-b * t).exp()) / (b - a)
    };
    let closed = |t: f64| i_ref * (q(t) - q(t - t_r)) / t_r;
    let worst = (0..t.len()).map(|k| (i[k] - closed(t[k])).abs()).fold(0.0, f64::max);
    let (i_end, t_end, v_end) = (*i.last().unwrap(), *torque.last().unwrap(), *v.last().unwrap());
    eprintln!(
        "locked PM DC, i* = {i_ref} A: i(0.1 s) = {i_end:.9} A, T = {t_end:.9} N·m (K·i* = {:.9}), v = {v_end:.6} V (R·i* = {:.6}); \
         worst gap to the loop's closed form {worst:.2e} A",
        K * i_ref,
        R * i_ref
    );
    // At steady state: the commanded current, the torque K_T·I, the voltage R·I.
    assert!((i_end - i_ref).abs() < 1e-6 * i_ref, "{i_end}");
    assert!((t_end - K * i_ref).abs() < 1e-6 * K * i_ref, "{t_end}");
    assert!((v_end - R * i_ref).abs() < 1e-5 * R * i_ref, "{v_end}");
    // Along the way the sampled loop (h = 10 µs, ω_c·h = 0.013) follows the continuous closed form
    // within 1 % of the command.
    assert!(worst < 0.01 * i_ref, "worst {worst}");
    // The recorded torque is K·i at every row (electromagnetic, no field).
    for k in 0..t.len() {
        assert!((torque[k] - K * i[k]).abs() <= 1e-12 * K * i_ref, "row {k}");
    }
}

#[test]
fn a_pmsm_q_current_reference_gives_the_closed_form_torque_and_wrong_columns_are_named() {
    let bench = bench_pmsm();
    let iq = 4.0;
    let profile = Profile::from_csv_str(
        &format!("time_s,q_current_ref_a,speed_radps\n0,{iq},0\n0.05,{iq},0\n"),
        "q.csv",
    )
    .unwrap();
    let run = run_bench(&bench, &profile, &BenchOptions::default()).unwrap();
    let last = |name: &str| *run.columns[run.names.iter().position(|n| n == name).unwrap()].last().unwrap();
    // ψ from K_e = 4.75 V line-rms per krpm: a phase peak of 4.75·√2/√3 V at ω_e = 4·1000·2π/60.
    let psi = 4.75 * 2f64.sqrt() / 3f64.sqrt() / (4.0 * 1000.0 * 2.0 * std::f64::consts::PI / 60.0);
    let torque = 1.5 * 4.0 * psi * iq;
    eprintln!(
        "locked PMSM, i_q* = {iq} A: i_q {:.6} A, i_d {:.2e} A, T {:.6} N·m (1.5·p·ψ·i_q = {torque:.6})",
        last("q_current_a"),
        last("d_current_a"),
        last("torque_nm")
    );
    assert!((last("q_current_a") - iq).abs() < 1e-6 * iq);
    assert!(last("d_current_a").abs() < 1e-6 * iq);
    assert!((last("torque_nm") - torque).abs() < 1e-6 * torque);

    // A current reference the machine has no loop for is an error naming the column.
    let err = |bench: &Bench, csv: &str| {
        let p = Profile::from_csv_str(csv, "c.csv").unwrap();
        run_bench(bench, &p, &BenchOptions::default()).unwrap_err().to_string()
    };
    let e = err(&bench, "time_s,armature_current_ref_a\n0,1\n1,1\n");
    assert!(e.contains("armature_current_ref_a") && e.contains("q_current_ref_a"), "{e}");
    let dc = current_controlled_pm_dc();
    let e = err(&dc, "time_s,q_current_ref_a\n0,1\n1,1\n");
    assert!(e.contains("q_current_ref_a") && e.contains("armature_current_ref_a"), "{e}");
    let e = err(&dc, "time_s,field_current_ref_a\n0,1\n1,1\n");
    assert!(e.contains("field_current_ref_a") && e.contains("separately excited"), "{e}");
    let e = err(&dc, "time_s,armature_current_ref_a,torque_ref_nm\n0,1,1\n1,1,1\n");
    assert!(e.contains("armature_current_ref_a") && e.contains("not both"), "{e}");
    let bare = Bench::from_path(&examples().join("pm-dc-rig-motor.toml")).unwrap();
    let e = err(&bare, "time_s,armature_current_ref_a\n0,1\n1,1\n");
    assert!(e.contains("armature_current_ref_a") && e.contains("[motor_controller]"), "{e}");
}

#[test]
fn the_summary_and_the_columns_name_the_windings_as_an_engineer_does() {
    let keys = |run: &tractive::bench::BenchRun| -> Vec<String> {
        serde_json::to_value(&run.summary).unwrap().as_object().unwrap().keys().cloned().collect()
    };
    let short = |csv: &str| Profile::from_csv_str(csv, "p.csv").unwrap();
    let opts = BenchOptions { sample_s: Some(1e-3), ..BenchOptions::default() };
    // 000's separately excited motor at its terminals: armature and field.
    let se = Bench::from_path(&examples().join("muev-motor.toml")).unwrap();
    let run =
        run_bench(&se, &short("time_s,armature_voltage_v,field_voltage_v\n0,12,12\n0.05,12,12\n"), &opts)
            .unwrap();
    let k = keys(&run);
    assert!(
        k.contains(&"armature_current_peak_a".into()) && k.contains(&"field_current_peak_a".into()),
        "{k:?}"
    );
    assert!(!k.iter().any(|k| k.contains("current_1") || k.contains("current_2")), "{k:?}");
    let peak = run.summary.current_peaks_a["field_current_peak_a"];
    let field = &run.columns[run.names.iter().position(|n| n == "field_current_a").unwrap()];
    assert_eq!(peak, field.iter().fold(0.0f64, |m, x| m.max(x.abs())), "the peak is the column's");
    // 002's PM DC motor through its controller: one armature, one chopper duty.
    let run = run_bench(
        &current_controlled_pm_dc(),
        &short("time_s,armature_current_ref_a,speed_radps\n0,2,0\n0.01,2,0\n"),
        &opts,
    )
    .unwrap();
    assert_eq!(run.summary.current_peaks_a.keys().collect::<Vec<_>>(), ["armature_current_peak_a"]);
    assert!(run.names.contains(&"armature_duty".into()), "{:?}", run.names);
    assert!(!run.names.iter().any(|n| n.starts_with("duty_") || n.contains("field")), "{:?}", run.names);
    // A PMSM through its inverter: d and q, and the inverter's dq modulation.
    let run = run_bench(
        &bench_pmsm(),
        &short("time_s,torque_ref_nm,speed_radps\n0,0.1,100\n0.01,0.1,100\n"),
        &opts,
    )
    .unwrap();
    assert_eq!(
        run.summary.current_peaks_a.keys().collect::<Vec<_>>(),
        ["d_current_peak_a", "q_current_peak_a"]
    );
    for c in ["d_modulation", "q_modulation", "d_current_a", "q_current_a"] {
        assert!(run.names.contains(&c.into()), "{c}: {:?}", run.names);
    }
}
