//! Validation of the DC machines and 000's Alltrax controller (issue 3) against the documents'
//! tables and against closed forms. The cases are data with provenance in `validation/dc/<case>/`
//! (the document's table as CSV, the model as a `[motor]` TOML, tolerances and sources in
//! `case.toml`). Run with `--nocapture` to see every row, model vs document with the error.
//!
//! Integration is a local fixed-step RK4 of the machine's currents plus the shaft equation
//! `J·dω/dt = T_shaft − T_load(ω)`; energies are trapezoids of the sampled powers.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use tractive::control::alltrax::{Alltrax, AlltraxConfig, BandSelection};
use tractive::machines::dc::{
    DcInputs, DcLimits, DcMachine, DcMachineConfig, DcOutputs, FluxConfig, FluxConstant, PermanentMagnet,
    PermanentMagnetState, SeparatelyExcited, SeparatelyExcitedInputs, SeparatelyExcitedState, Series,
    SeriesState, Shunt, series::mutual_inductance_from_rated_point,
};
use tractive::units::{radps_to_rpm, rpm_to_radps};

// ---------------------------------------------------------------- harness

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/dc").join(name)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn csv_rows<T: for<'de> Deserialize<'de>>(path: &Path) -> Vec<T> {
    csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .deserialize()
        .map(|r| r.unwrap())
        .collect()
}

fn machine(path: &Path) -> DcMachine {
    let c: DcMachineConfig =
        toml::from_str(&read(path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    DcMachine::from_config(&c, "motor").unwrap()
}

fn separately_excited(path: &Path) -> SeparatelyExcited {
    match machine(path) {
        DcMachine::SeparatelyExcited(m) => m,
        other => panic!("{}: not separately excited: {other:?}", path.display()),
    }
}

/// The file's `[motor]` re-read with `model` replaced (same keys for separately excited and shunt).
fn shunt_from(path: &Path) -> Shunt {
    let text = read(path).replace("model = \"separately_excited_dc\"", "model = \"shunt_dc\"");
    match DcMachine::from_config(&toml::from_str(&text).unwrap(), "motor").unwrap() {
        DcMachine::Shunt(m) => m,
        _ => unreachable!(),
    }
}

fn rk4<const N: usize>(x: [f64; N], dt: f64, f: &impl Fn(&[f64; N]) -> [f64; N]) -> [f64; N] {
    let add = |a: &[f64; N], b: &[f64; N], h: f64| std::array::from_fn(|i| a[i] + h * b[i]);
    let k1 = f(&x);
    let k2 = f(&add(&x, &k1, dt / 2.0));
    let k3 = f(&add(&x, &k2, dt / 2.0));
    let k4 = f(&add(&x, &k3, dt));
    std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

fn run<const N: usize>(mut x: [f64; N], dt: f64, t_end: f64, f: &impl Fn(&[f64; N]) -> [f64; N]) -> [f64; N] {
    for _ in 0..(t_end / dt).round() as usize {
        x = rk4(x, dt, f);
    }
    x
}

fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let neg_lo = f(lo) < 0.0;
    assert_ne!(neg_lo, f(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if (f(mid) < 0.0) == neg_lo { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// Least squares `rows·c ≈ y` by the normal equations (small, well-scaled problems only).
fn lstsq(rows: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    let n = rows[0].len();
    let mut a = vec![vec![0.0; n + 1]; n];
    for (r, &yv) in rows.iter().zip(y) {
        for i in 0..n {
            for j in 0..n {
                a[i][j] += r[i] * r[j];
            }
            a[i][n] += r[i] * yv;
        }
    }
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap();
        a.swap(c, p);
        let pivot = a[c].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != c {
                let f = row[c] / pivot[c];
                for (x, p) in row.iter_mut().zip(&pivot).skip(c) {
                    *x -= f * p;
                }
            }
        }
    }
    (0..n).map(|i| a[i][n] / a[i][i]).collect()
}

fn err_pct(model: f64, reference: f64) -> f64 {
    100.0 * (model / reference - 1.0)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

// ---------------------------------------------------------------- 000: the MUEV motor

#[derive(Deserialize)]
struct Table1Row {
    armature_voltage_v: f64,
    armature_current_a: f64,
    armature_resistance_ohm: f64,
}

#[derive(Deserialize, Clone, Copy)]
struct NoLoadRow {
    armature_voltage_v: f64,
    field_voltage_v: f64,
    armature_current_a: f64,
    field_current_a: f64,
    speed_rpm: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table2Case {
    #[allow(dead_code)]
    source: String,
    motor: String,
    tolerance: Table2Tolerance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table2Tolerance {
    speed_fraction: f64,
}

fn motor_000() -> PathBuf {
    case("000-muev-motor/motor.toml")
}

fn table2() -> Vec<NoLoadRow> {
    csv_rows(&case("000-table2-no-load/table2.csv"))
}

/// K = E_g/ω = (V_a − R_a(I_a)·I_a)/ω of each Table 2 row, with the model's R_a (000 Table 1).
fn table2_flux_points(m: &SeparatelyExcited) -> Vec<(f64, f64)> {
    table2()
        .iter()
        .map(|r| {
            let e = r.armature_voltage_v - m.armature().drop_v(r.armature_current_a);
            (r.field_current_a, e / rpm_to_radps(r.speed_rpm))
        })
        .collect()
}

#[test]
fn motor_file_resistances_are_000_table_1() {
    let m = separately_excited(&motor_000());
    for r in csv_rows::<Table1Row>(&case("000-muev-motor/table1.csv")) {
        let r_doc = r.armature_voltage_v / r.armature_current_a;
        assert!(
            rel(r.armature_resistance_ohm, r_doc) < 1e-7,
            "printed R vs V/I at {} A",
            r.armature_current_a
        );
        assert!(rel(m.armature().resistance_ohm(r.armature_current_a), r_doc) < 1e-9);
        assert!(rel(m.armature().drop_v(r.armature_current_a), r.armature_voltage_v) < 1e-9);
    }
    // τ_a = 2.4 ms: L_a = τ_a·R_a; 000's locked-rotor value 0.081 Ω at 15.5 A lies below the table.
    assert!(rel(m.armature().inductance_h(100.0), 2.4e-3 * 0.0335) < 1e-12);
    assert!(rel(m.armature().resistance_ohm(15.5), 1.24 / 20.6) < 1e-9);
}

#[test]
fn printed_flux_polynomial_of_000_eq_2_has_lost_a_sign() {
    let printed = |i: f64| 1.16e-4 * i.powi(3) - 0.00396 * i * i - 0.0455 * i;
    let m = separately_excited(&motor_000());
    let data = table2_flux_points(&m);
    println!("\n000 eq. 2 as printed vs K = E_g/ω of Table 2");
    println!("{:>6} {:>10} {:>10} {:>16}", "I_f A", "K data", "K printed", "K sign-flipped c1");
    for &(i_f, k) in &data {
        let flipped = printed(i_f) + 2.0 * 0.0455 * i_f;
        println!(
            "{i_f:>6.1} {k:>10.5} {:>10.5} {flipped:>10.5} ({:+.1} %)",
            printed(i_f),
            err_pct(flipped, k)
        );
        assert!(printed(i_f) < 0.0 && k > 0.0, "at {i_f} A");
    }
    // The numbers: −0.735 V·s/rad at 10 A as printed; Table 2 rises from 0.0970 to 0.1639.
    assert!((printed(10.0) - (0.116 - 0.396 - 0.455)).abs() < 1e-12);
    assert!((data[0].1 - 0.09698).abs() < 1e-4 && (data[12].1 - 0.16387).abs() < 1e-4);
    // K = I·(1.16e-4·I² − 0.00396·I − 0.0455) is negative from 0 up to its positive root, 43.2 A:
    // over every field current this motor sees (Table 2 ≤ 17.4 A; 36 V/1.35 Ω = 26.7 A).
    let (a, b, c): (f64, f64, f64) = (1.16e-4, -0.00396, -0.0455);
    let i_pos_root = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    assert!((i_pos_root - 43.2).abs() < 0.05, "{i_pos_root}");
    // The model refuses it, naming the key.
    let c = FluxConfig::Polynomial {
        coefficients_v_s_per_rad: vec![-0.0455, -0.00396, 1.16e-4],
        max_field_current_a: 17.4,
    };
    let e = FluxConstant::from_config(&c, "motor.flux").unwrap_err();
    assert_eq!(e.field(), "motor.flux.coefficients_v_s_per_rad");
}

#[test]
fn flux_polynomial_in_the_motor_file_is_the_least_squares_fit_of_table_2() {
    let m = separately_excited(&motor_000());
    let data = table2_flux_points(&m);
    let rows: Vec<Vec<f64>> = data.iter().map(|&(i, _)| vec![i, i * i, i * i * i]).collect();
    let y: Vec<f64> = data.iter().map(|&(_, k)| k).collect();
    let c = lstsq(&rows, &y);
    println!("\nK(I_f) = {:.10e}·I + {:.10e}·I² + {:.10e}·I³ (least squares, Table 2)", c[0], c[1], c[2]);
    let mut worst: f64 = 0.0;
    for &(i, k) in &data {
        let fit = c[0] * i + c[1] * i * i + c[2] * i * i * i;
        assert!(rel(m.flux().k(i), fit) < 1e-8, "motor.toml vs refit at {i} A");
        worst = worst.max(rel(fit, k));
    }
    println!("largest fit residual {:.2} % of K", 100.0 * worst);
    // The cubic is the motor block's K: 000 §II.B.2's ±10 % for a block's outputs bounds its
    // residual at every Table 2 row (4.03 % today; the bound was once 4.5 %, this run's own).
    assert!(worst < 0.10, "{worst}");
    // Consistent with 000 Table 6 below Table 2's range: at 100 % throttle, 0.75 lb, 4840 rpm,
    // I_f = 2.28 A, K = (37 − R_a·18.63)/ω = 0.0708; the fit extrapolates to 0.0718 (+1.41 %).
    // Table 6 prints that armature voltage to the volt, ±0.5 V: ±1.39 % of K by itself, so the
    // row cannot check the extrapolation more finely than that; asserted within 000's ±10 %.
    let k6 = (37.0 - m.armature().drop_v(18.63)) / rpm_to_radps(4840.0);
    let rounding = 0.5 / (37.0 - m.armature().drop_v(18.63));
    println!(
        "K(2.28 A) {:.5} vs Table 6 {k6:.5}; Table 6's 37 V to the volt: ±{:.2} %",
        m.flux().k(2.28),
        100.0 * rounding
    );
    assert!(rel(m.flux().k(2.28), k6) < 0.10, "{} vs {k6}", m.flux().k(2.28));
}

/// The no-load steady state at `V_a`, `V_f`: the speed where the shaft torque of the steady
/// currents vanishes (the machine's `steady_state` plus a bisection on ω).
fn no_load_steady(m: &SeparatelyExcited, va: f64, vf: f64) -> (f64, SeparatelyExcitedState) {
    let u = |w: f64| SeparatelyExcitedInputs { armature_voltage_v: va, field_voltage_v: vf, speed_radps: w };
    let torque = |w: f64| m.outputs(&m.steady_state(&u(w)).unwrap(), &u(w)).shaft_torque_nm;
    let k = m.flux().k(vf / m.field_resistance_ohm());
    let w = bisect(torque, 0.0, 1.5 * va / k);
    (w, m.steady_state(&u(w)).unwrap())
}

/// The ODE from rest: states [i_a, i_f, ω], no load.
fn no_load_ode(m: &SeparatelyExcited, va: f64, vf: f64, t_end: f64) -> [f64; 3] {
    let f = |x: &[f64; 3]| {
        let s = SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
        let u = SeparatelyExcitedInputs { armature_voltage_v: va, field_voltage_v: vf, speed_radps: x[2] };
        let d = m.derivatives(&s, &u);
        [d.armature_current_a, d.field_current_a, m.outputs(&s, &u).shaft_torque_nm / m.rotor_inertia_kgm2()]
    };
    run([0.0; 3], 5e-5, t_end, &f)
}

#[test]
fn table2_no_load_speeds_and_currents_within_the_documents_tolerance() {
    let c: Table2Case = toml::from_str(&read(&case("000-table2-no-load/case.toml"))).unwrap();
    let m = separately_excited(&case("000-table2-no-load").join(&c.motor));
    let doc_sim: Vec<NoLoadRow> = csv_rows(&case("000-table2-no-load/table3.csv"));
    // Friction refitted from Table 2 itself: K·I_a = T_c + b·ω.
    let data = table2_flux_points(&m);
    let rows: Vec<Vec<f64>> = table2().iter().map(|r| vec![1.0, rpm_to_radps(r.speed_rpm)]).collect();
    let y: Vec<f64> =
        table2().iter().zip(&data).map(|(r, &(i_f, _))| m.flux().k(i_f) * r.armature_current_a).collect();
    let fr = lstsq(&rows, &y);
    let refit_text = read(&motor_000())
        .replace("coulomb_torque_nm = 0.746694", &format!("coulomb_torque_nm = {}", fr[0]))
        .replace("viscous_nm_s_per_rad = 0.00589", &format!("viscous_nm_s_per_rad = {}", fr[1]));
    let DcMachine::SeparatelyExcited(m_refit) =
        DcMachine::from_config(&toml::from_str(&refit_text).unwrap(), "motor").unwrap()
    else {
        unreachable!()
    };
    println!("\n000 Table 2, no load, V_a = V_f (model: 000's R_f, T_CF, b; K fitted to Table 2)");
    println!(
        "friction refitted from Table 2: T_c = {:.4} N·m, b = {:.5} N·m·s/rad (000: 0.7467, 0.00589)",
        fr[0], fr[1]
    );
    println!(
        "   V |    rpm  model   err %  000sim |   I_a  model  err % |   I_f  model   err % | I_a rf   err %"
    );
    let tol = &c.tolerance;
    for (r, s) in table2().iter().zip(&doc_sim) {
        let (va, vf) = (r.armature_voltage_v, r.field_voltage_v);
        let (w, x) = no_load_steady(&m, va, vf);
        // One ODE run from rest agrees with the steady state.
        let ode = no_load_ode(&m, va, vf, 4.0);
        assert!(rel(ode[2], w) < 1e-4, "{va} V: ODE {} vs steady {w}", ode[2]);
        assert!(rel(ode[0], x.armature_current_a) < 1e-4 && rel(ode[1], x.field_current_a) < 1e-4);
        let (_, xr) = no_load_steady(&m_refit, va, vf);
        let n = radps_to_rpm(w);
        let (e_n, e_ia, e_if) = (
            err_pct(n, r.speed_rpm),
            err_pct(x.armature_current_a, r.armature_current_a),
            err_pct(x.field_current_a, r.field_current_a),
        );
        let e_ia_rf = err_pct(xr.armature_current_a, r.armature_current_a);
        println!(
            "{va:>4} | {:>6} {n:>6.0} {e_n:>+7.1} {:>+7.1} | {:>5} {:>6.2} {e_ia:>+6.0} | {:>5} {:>6.2} {e_if:>+7.0} | {:>6.2} {e_ia_rf:>+7.0}",
            r.speed_rpm,
            err_pct(s.speed_rpm, r.speed_rpm),
            r.armature_current_a,
            x.armature_current_a,
            r.field_current_a,
            x.field_current_a,
            xr.armature_current_a
        );
        assert!(e_n.abs() <= 100.0 * tol.speed_fraction, "{va} V speed {e_n:+.1} %");
        // The currents are not reproduced within 000's ±10 % (the explained case
        // `validation/figures/000-table2-currents`, docs/validation.md); their errors here are
        // the closed forms' (bounds once taken from this run's own 28 %/49 %/15 % are gone).
        // Field: resistive at steady state, I_f = V_f/R_f, so the error is Table 2's own
        // V_f/I_f against 000's R_f = 1.35 Ω (the winding heating over the sweep).
        let r_f = m.field_resistance_ohm();
        let e_if_closed = 100.0 * (vf / (r_f * r.field_current_a) - 1.0);
        assert!(
            (e_if - e_if_closed).abs() < 1e-6,
            "{va} V field current {e_if:+.4} % vs {e_if_closed:+.4} %"
        );
        // Armature, no load: K(I_f)·I_a = T_c + b·ω at the model's speed and field, with 000's
        // friction (eq. 1) and with the refit one.
        for (mm, (t_c, b), xx) in [(&m, (0.746694, 0.00589), &x), (&m_refit, (fr[0], fr[1]), &xr)] {
            let (w_m, _) = no_load_steady(mm, va, vf);
            let closed = (t_c + b * w_m) / mm.flux().k(xx.field_current_a);
            assert!(
                rel(xx.armature_current_a, closed) < 1e-6,
                "{va} V: I_a {} vs {closed}",
                xx.armature_current_a
            );
        }
    }
}

// ---------------------------------------------------------------- 000: the Alltrax controller

#[derive(Deserialize)]
struct Table4Row {
    throttle_percent: f64,
    measured_speed_rpm: f64,
    simulink_speed_rpm: f64,
}

#[derive(Deserialize)]
#[allow(dead_code)]
struct Table5Row {
    throttle_percent: f64,
    battery_voltage_v: f64,
    armature_current_a: f64,
    field_current_a: f64,
    armature_duty_percent: f64,
    field_duty_percent: f64,
}

#[derive(Deserialize)]
#[allow(dead_code)]
struct Table6Row {
    throttle_percent: f64,
    force_lb: f64,
    speed_rpm: f64,
    armature_current_a: f64,
    field_current_a: f64,
    armature_voltage_v: f64,
    field_voltage_v: f64,
    battery_voltage_v: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Case {
    #[allow(dead_code)]
    source: String,
    motor: String,
    controller: String,
    battery_voltage_v: f64,
    tolerance: Table4Tolerance,
    low_row: Vec<LowRow>,
    low_row_tolerance: LowRowTolerance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Tolerance {
    speed_fraction: f64,
    min_throttle_percent: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LowRow {
    throttle_percent: f64,
    expected_error_percent: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LowRowTolerance {
    percent_points: f64,
}

fn controller_config(c: &Table4Case) -> AlltraxConfig {
    toml::from_str(&read(&case("000-table4-controller").join(&c.controller))).unwrap()
}

/// Motor + controller from rest, no load, fixed battery voltage: states [i_a, i_f, ω]; the duties
/// are evaluated from the armature-current state at every stage.
fn controller_speed(m: &SeparatelyExcited, ctl: &Alltrax, throttle: f64, v_batt: f64) -> [f64; 3] {
    let f = |x: &[f64; 3]| {
        let (da, df) = ctl.duties(throttle, x[0]);
        let s = SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
        let u = SeparatelyExcitedInputs {
            armature_voltage_v: da * v_batt,
            field_voltage_v: df * v_batt,
            speed_radps: x[2],
        };
        let d = m.derivatives(&s, &u);
        [d.armature_current_a, d.field_current_a, m.outputs(&s, &u).shaft_torque_nm / m.rotor_inertia_kgm2()]
    };
    let x = run([0.0; 3], 5e-5, 3.5, &f);
    let y = run(x, 5e-5, 0.5, &f);
    assert!(rel(y[2], x[2]) < 1e-5, "throttle {throttle}: not settled, {} → {}", x[2], y[2]);
    y
}

#[test]
fn controller_file_is_000_tables_5_and_6() {
    let c: Table4Case = toml::from_str(&read(&case("000-table4-controller/case.toml"))).unwrap();
    let ctl = Alltrax::from_config(&controller_config(&c), "controller").unwrap();
    for r in csv_rows::<Table5Row>(&case("000-table4-controller/table5.csv")) {
        let d = ctl.armature_duty(r.throttle_percent / 100.0);
        assert!((d - r.armature_duty_percent / 100.0).abs() < 1e-12, "throttle {}", r.throttle_percent);
    }
    let t6: Vec<Table6Row> = csv_rows(&case("000-table4-controller/table6.csv"));
    let mut bands: Vec<f64> = t6.iter().map(|r| r.throttle_percent).collect();
    bands.dedup();
    println!("\nfield duty d_f = c0 + c1·I_a + c2·I_a² per throttle band (least squares, 000 Table 6)");
    for b in bands {
        let rows: Vec<&Table6Row> = t6.iter().filter(|r| r.throttle_percent == b).collect();
        let x: Vec<Vec<f64>> =
            rows.iter().map(|r| vec![1.0, r.armature_current_a, r.armature_current_a.powi(2)]).collect();
        let y: Vec<f64> = rows.iter().map(|r| r.field_voltage_v / r.battery_voltage_v).collect();
        let p = lstsq(&x, &y);
        println!("{b:>5} %: [{:.10e}, {:.10e}, {:.10e}]", p[0], p[1], p[2]);
        let mut worst: f64 = 0.0;
        for (r, &d) in rows.iter().zip(&y) {
            let i = r.armature_current_a;
            let fit = p[0] + p[1] * i + p[2] * i * i;
            assert!((ctl.field_duty(b / 100.0, i) - fit).abs() < 1e-9, "band {b} at {i} A");
            worst = worst.max((fit - d).abs());
        }
        // The fits are within 0.55 duty points of every dynamometer row.
        assert!(worst < 0.0055, "band {b}: {worst}");
    }
}

#[test]
fn table4_throttle_to_no_load_speed_with_the_alltrax_controller() {
    let c: Table4Case = toml::from_str(&read(&case("000-table4-controller/case.toml"))).unwrap();
    let m = separately_excited(&case("000-table4-controller").join(&c.motor));
    let cfg = controller_config(&c);
    let ctl = Alltrax::from_config(&cfg, "controller").unwrap();
    let mut lower_cfg = cfg.clone();
    lower_cfg.band_selection = BandSelection::LowerBand;
    let lower = Alltrax::from_config(&lower_cfg, "controller").unwrap();
    let t5: Vec<Table5Row> = csv_rows(&case("000-table4-controller/table5.csv"));
    let vb = c.battery_voltage_v;
    println!("\n000 Table 4, motor + Alltrax controller, no load, battery {vb} V");
    println!(
        "thr % |   meas | 000sim   err % |  model   err %   I_a   I_f  d_f %  T5 d_f |   lower   err % |    36 V  37.5 V"
    );
    for r in csv_rows::<Table4Row>(&case("000-table4-controller/table4.csv")) {
        let th = r.throttle_percent / 100.0;
        let x = controller_speed(&m, &ctl, th, vb);
        let n = radps_to_rpm(x[2]);
        let e = err_pct(n, r.measured_speed_rpm);
        let n_lower = radps_to_rpm(controller_speed(&m, &lower, th, vb)[2]);
        let e36 = err_pct(radps_to_rpm(controller_speed(&m, &ctl, th, 36.0)[2]), r.measured_speed_rpm);
        let e375 = err_pct(radps_to_rpm(controller_speed(&m, &ctl, th, 37.5)[2]), r.measured_speed_rpm);
        let t5_df = t5
            .iter()
            .find(|t| t.throttle_percent == r.throttle_percent)
            .map_or(f64::NAN, |t| t.field_duty_percent);
        println!(
            "{:>5} | {:>6} | {:>6} {:>+7.1} | {n:>6.0} {e:>+7.1} {:>5.1} {:>5.2} {:>6.2} {t5_df:>7.2} | {n_lower:>7.0} {:>+7.1} | {e36:>+7.1} {e375:>+7.1}",
            r.throttle_percent,
            r.measured_speed_rpm,
            r.simulink_speed_rpm,
            err_pct(r.simulink_speed_rpm, r.measured_speed_rpm),
            x[0],
            x[1],
            100.0 * ctl.field_duty(th, x[0]),
            err_pct(n_lower, r.measured_speed_rpm),
        );
        if r.throttle_percent >= c.tolerance.min_throttle_percent {
            // Within ±10 % at the assumed battery voltage and at 36 V and 37.5 V around it.
            for (v, e) in [(vb, e), (36.0, e36), (37.5, e375)] {
                assert!(
                    e.abs() <= 100.0 * c.tolerance.speed_fraction,
                    "throttle {} %, {v} V: {e:+.1} %",
                    r.throttle_percent
                );
            }
        } else {
            let pinned =
                c.low_row.iter().find(|l| l.throttle_percent == r.throttle_percent).unwrap_or_else(|| {
                    panic!(
                        "throttle {} % below the asserted range has no pinned error in case.toml",
                        r.throttle_percent
                    )
                });
            assert!(
                (e - pinned.expected_error_percent).abs() <= c.low_row_tolerance.percent_points,
                "throttle {} %: {e:+.2} % vs pinned {:+.2} %",
                r.throttle_percent,
                pinned.expected_error_percent
            );
        }
    }
}

// ---------------------------------------------------------------- 003: the series motor

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SeriesCase {
    #[allow(dead_code)]
    source: String,
    motor: String,
    rated: Rated,
    road_load: GolfCartLoad,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Rated {
    voltage_v: f64,
    current_a: f64,
    speed_rpm: f64,
    efficiency: f64,
    tolerance: RatedTolerance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RatedTolerance {
    speed_fraction: f64,
    shaft_power_fraction: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GolfCartLoad {
    mass_kg: f64,
    gravity_mps2: f64,
    rolling_coefficient: f64,
    drag_coefficient: f64,
    frontal_area_m2: f64,
    air_density_kg_m3: f64,
    gear_ratio: f64,
    gearbox_efficiency: f64,
    wheel_radius_m: f64,
    constant_torque_nm: f64,
}

impl GolfCartLoad {
    fn speed_mps(&self, w: f64) -> f64 {
        w * self.wheel_radius_m / self.gear_ratio
    }
    /// Road load at the motor shaft, N·m.
    fn torque_nm(&self, w: f64) -> f64 {
        let v = self.speed_mps(w);
        let f = self.mass_kg * self.gravity_mps2 * self.rolling_coefficient
            + 0.5 * self.air_density_kg_m3 * self.drag_coefficient * self.frontal_area_m2 * v * v;
        f * self.wheel_radius_m / (self.gear_ratio * self.gearbox_efficiency)
    }
}

/// From rest at constant voltage: states [i, ω]. A series motor's torque falls slowly with speed,
/// so the mechanical time constant is seconds (J·(R + L_af·ω)/(2·L_af·T)): dt = 1 ms, long runs.
fn series_ode(m: &Series, v: f64, j: f64, load: &impl Fn(f64) -> f64, t_end: f64) -> [f64; 2] {
    let f = |x: &[f64; 2]| {
        let u = DcInputs { voltage_v: v, speed_radps: x[1] };
        let s = SeriesState { current_a: x[0] };
        [m.derivatives(&s, &u).current_a, (m.outputs(&s, &u).shaft_torque_nm - load(x[1])) / j]
    };
    run([0.0, 0.0], 1e-3, t_end, &f)
}

#[test]
fn series_003_rated_point_and_full_voltage_speed_on_road_load() {
    let c: SeriesCase = toml::from_str(&read(&case("003-series-rated/case.toml"))).unwrap();
    let DcMachine::Series(m) = machine(&case("003-series-rated").join(&c.motor)) else {
        panic!("not series")
    };
    let r = &c.rated;
    let w_rated = rpm_to_radps(r.speed_rpm);
    let laf = mutual_inductance_from_rated_point(r.voltage_v, r.current_a, w_rated, m.total_resistance_ohm());
    assert!(rel(m.mutual_inductance_h(), laf) < 1e-9, "{} vs {laf}", m.mutual_inductance_h());
    assert!((laf - 1.66e-3).abs() < 0.01e-3);
    // Load + gearbox inertia referred to the motor: J_M + J_L/n².
    let j = m.rotor_inertia_kgm2() + 9.08 / c.road_load.gear_ratio.powi(2);
    let t_rated = laf * r.current_a.powi(2);
    let x = series_ode(&m, r.voltage_v, j, &|_| t_rated, 100.0);
    let o =
        m.outputs(&SeriesState { current_a: x[0] }, &DcInputs { voltage_v: r.voltage_v, speed_radps: x[1] });
    let p_doc = r.efficiency * r.voltage_v * r.current_a;
    println!("\n003 rated point: 36 V, torque L_af·I² = {t_rated:.4} N·m (L_af = {laf:.6e} H)");
    println!(
        "speed {:.1} rpm (003: {} rpm, {:+.3} %), current {:.3} A, shaft power {:.1} W (83.33 % × 36 V × 52 A = {p_doc:.1} W, {:+.2} %), η = {:.2} %",
        radps_to_rpm(x[1]),
        r.speed_rpm,
        err_pct(radps_to_rpm(x[1]), r.speed_rpm),
        x[0],
        o.power.mechanical_output_w,
        err_pct(o.power.mechanical_output_w, p_doc),
        100.0 * o.power.mechanical_output_w / o.power.electrical_input_w
    );
    assert!(rel(x[1], w_rated) <= r.tolerance.speed_fraction);
    assert!(rel(o.power.mechanical_output_w, p_doc) <= r.tolerance.shaft_power_fraction);
    assert!(rel(x[0], r.current_a) < 1e-6);

    // Full voltage with only a road load: (a) the figure sheet's constant 2.5 N·m, closed form
    // i = √(T/L_af), ω = (V − R·i)/(L_af·i); (b) the speed-dependent road load of 003 Table 1.
    let rl = &c.road_load;
    let i = (rl.constant_torque_nm / laf).sqrt();
    let w_closed = (r.voltage_v - m.total_resistance_ohm() * i) / (laf * i);
    let xa = series_ode(&m, r.voltage_v, j, &|_| rl.constant_torque_nm, 200.0);
    assert!(rel(xa[1], w_closed) < 1e-6, "{} vs {w_closed}", xa[1]);
    let xb = series_ode(&m, r.voltage_v, j, &|w| rl.torque_nm(w), 200.0);
    let w_b = bisect(
        |w| {
            let u = DcInputs { voltage_v: r.voltage_v, speed_radps: w };
            m.outputs(&m.steady_state(&u).unwrap(), &u).shaft_torque_nm - rl.torque_nm(w)
        },
        10.0,
        2000.0,
    );
    assert!(rel(xb[1], w_b) < 1e-6, "{} vs {w_b}", xb[1]);
    for (name, w, ia, t) in [
        ("constant 2.5 N·m", xa[1], xa[0], rl.constant_torque_nm),
        ("road load (003 Table 1)", xb[1], xb[0], rl.torque_nm(xb[1])),
    ] {
        println!(
            "full 36 V, {name}: {:.0} rpm ({:+.1} % above rated), {:.2} km/h, {ia:.1} A, load {t:.3} N·m",
            radps_to_rpm(w),
            err_pct(w, w_rated),
            3.6 * rl.speed_mps(w)
        );
    }
    assert!(xb[1] > 1.3 * w_rated && xa[1] > 1.3 * w_rated);
    // The rated speed is 003's maximum-speed reference: 3300 rpm → 21.398 km/h.
    assert!((3.6 * rl.speed_mps(w_rated) - 21.398).abs() < 5e-4);
}

// ---------------------------------------------------------------- 002: the PM motor

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PmCase {
    #[allow(dead_code)]
    source: String,
    motor: String,
    steady: Vec<PmSteady>,
    closed_form: ClosedForm,
    time_constant: PmTimeConstant,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PmSteady {
    voltage_v: f64,
    load_torque_nm: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ClosedForm {
    relative_tolerance: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PmTimeConstant {
    voltage_v: f64,
    inertia_kgm2: f64,
    time_constant_s: f64,
}

fn pm_case() -> (PmCase, PermanentMagnet) {
    let c: PmCase = toml::from_str(&read(&case("002-pm-rig/case.toml"))).unwrap();
    let DcMachine::PermanentMagnet(m) = machine(&case("002-pm-rig").join(&c.motor)) else { panic!("not PM") };
    (c, m)
}

fn pm_ode(m: &PermanentMagnet, v: f64, j: f64, t_load: f64, dt: f64, t_end: f64) -> [f64; 2] {
    let f = |x: &[f64; 2]| {
        let u = DcInputs { voltage_v: v, speed_radps: x[1] };
        let s = PermanentMagnetState { armature_current_a: x[0] };
        [m.derivatives(&s, &u).armature_current_a, (m.outputs(&s, &u).shaft_torque_nm - t_load) / j]
    };
    run([0.0, 0.0], dt, t_end, &f)
}

#[test]
fn pm_002_steady_speed_and_current_equal_the_linear_closed_form() {
    let (c, m) = pm_case();
    let (r, k) = (m.resistance_ohm(), m.flux_constant_v_s_per_rad());
    println!("\n002 PM DC, steady state at constant V and load (closed form vs ODE)");
    for s in &c.steady {
        // Direction from the sign of the no-friction speed; (T_c, b) of that direction.
        let dir = (k * s.voltage_v / r - s.load_torque_nm).signum();
        let (tc, b) = m.friction().coefficients(dir);
        let w = (k * s.voltage_v / r - s.load_torque_nm - dir * tc) / (b + k * k / r);
        let i = (s.voltage_v - k * w) / r;
        let x = pm_ode(&m, s.voltage_v, m.rotor_inertia_kgm2(), s.load_torque_nm, 1e-4, 5.0);
        println!(
            "{:>6} V, {:>4} N·m: ω = {w:.6} rad/s ({:.1} rpm), i = {i:.6} A; ODE {:.6}, {:.6}",
            s.voltage_v,
            s.load_torque_nm,
            radps_to_rpm(w),
            x[1],
            x[0]
        );
        assert!(rel(x[1], w) < c.closed_form.relative_tolerance, "{} vs {w}", x[1]);
        assert!(rel(x[0], i) < c.closed_form.relative_tolerance, "{} vs {i}", x[0]);
        let ss = m.steady_state(&DcInputs { voltage_v: s.voltage_v, speed_radps: w }).unwrap();
        assert!(rel(ss.armature_current_a, i) < 1e-12);
    }
}

#[test]
fn pm_002_step_response_time_constant_is_the_documents() {
    let (c, m) = pm_case();
    let tc = &c.time_constant;
    let dt = 1e-5;
    let (r, k) = (m.resistance_ohm(), m.flux_constant_v_s_per_rad());
    let (t_c, b) = m.friction().coefficients(1.0);
    let w_end = (k * tc.voltage_v / r - t_c) / (b + k * k / r);
    let f = |x: &[f64; 2]| {
        let u = DcInputs { voltage_v: tc.voltage_v, speed_radps: x[1] };
        let s = PermanentMagnetState { armature_current_a: x[0] };
        [m.derivatives(&s, &u).armature_current_a, m.outputs(&s, &u).shaft_torque_nm / tc.inertia_kgm2]
    };
    let (mut x, mut t) = ([0.0, 0.0], 0.0);
    while x[1] < (1.0 - (-1f64).exp()) * w_end {
        x = rk4(x, dt, &f);
        t += dt;
    }
    // 002 eq. 18 (first order, L neglected): τ = J·R/(R·d_m + K²).
    let tau_first_order = tc.inertia_kgm2 * r / (r * b + k * k);
    println!(
        "\n002 1 V step, J = {} kg·m²: 63.2 % of {w_end:.4} rad/s at {t:.4} s; 002: {} s ({:+.2} %); first-order formula {tau_first_order:.4} s",
        tc.inertia_kgm2,
        tc.time_constant_s,
        err_pct(t, tc.time_constant_s)
    );
    assert!(rel(tau_first_order, tc.time_constant_s) < 2e-3);
    // The model keeps L, which 002's first-order fit neglects: with the poles apart (τ_e = L/R ≪
    // τ), the step response reaches 63.2 % later by at most τ_e, so the closed-form bound is
    // τ_e/τ (3.97 %; the bound was once a round 5 %).
    let tau_e = m.inductance_h() / r;
    let bound = tau_e / tc.time_constant_s;
    println!("bound τ_e/τ = {:.2} %", 100.0 * bound);
    assert!(t >= tc.time_constant_s * (1.0 - 2e-3) && rel(t, tc.time_constant_s) <= bound, "{t} vs {bound}");
}

// ---------------------------------------------------------------- closed forms, all models

#[test]
fn locked_rotor_current_rise_is_the_rl_closed_form() {
    // i(t) = V/R·(1 − e^{−t·R/L}) at ω = 0, for each circuit with constant R and L.
    let check = |name: &str, v: f64, r: f64, l: f64, f: &dyn Fn(f64) -> f64| {
        let tau = l / r;
        let dt = tau / 2000.0;
        let mut i = 0.0;
        for n in 1..=(5 * 2000) {
            i = rk4([i], dt, &|x: &[f64; 1]| [f(x[0])])[0];
            if n % 2000 == 0 {
                let t = n as f64 * dt;
                let exact = v / r * (1.0 - (-t / tau).exp());
                assert!(rel(i, exact) < 1e-6, "{name} at t = {t}: {i} vs {exact}");
            }
        }
        println!("{name}: τ = {:.4} ms, i(5τ) = {i:.6} A", 1e3 * tau);
    };
    let (_, pm) = pm_case();
    let u = DcInputs { voltage_v: 1.0, speed_radps: 0.0 };
    check("PM 002 armature", 1.0, 0.46, 3.1e-3, &|i| {
        pm.derivatives(&PermanentMagnetState { armature_current_a: i }, &u).armature_current_a
    });
    let DcMachine::Series(se) = machine(&case("003-series-rated/motor.toml")) else { unreachable!() };
    let u = DcInputs { voltage_v: 5.0, speed_radps: 0.0 };
    check("series 003", 5.0, 0.117, 0.058, &|i| se.derivatives(&SeriesState { current_a: i }, &u).current_a);
    // 000 motor with a constant R_a and L_a; and its field circuit (R_f = 1.35 Ω, L_f = 0.396 H).
    let text = read(&motor_000());
    let start = text.find("[armature_resistance]").unwrap();
    let end = text.find("[flux]").unwrap();
    let constant = format!(
        "{}[armature_resistance]\nmodel = \"constant\"\nresistance_ohm = 0.05\n[armature_inductance]\nmodel = \"constant\"\ninductance_h = 1.2e-4\n{}",
        &text[..start],
        &text[end..]
    );
    let DcMachine::SeparatelyExcited(sx) =
        DcMachine::from_config(&toml::from_str(&constant).unwrap(), "motor").unwrap()
    else {
        unreachable!()
    };
    let u = SeparatelyExcitedInputs { armature_voltage_v: 2.0, field_voltage_v: 12.0, speed_radps: 0.0 };
    check("separately excited 000 armature (constant R_a)", 2.0, 0.05, 1.2e-4, &|i| {
        sx.derivatives(&SeparatelyExcitedState { armature_current_a: i, field_current_a: 5.0 }, &u)
            .armature_current_a
    });
    check("separately excited 000 field", 12.0, 1.35, 0.396, &|i| {
        sx.derivatives(&SeparatelyExcitedState { armature_current_a: 0.0, field_current_a: i }, &u)
            .field_current_a
    });

    // The separately excited machine at constant field: with the field at V_f/R_f the speed at
    // constant V_a and load has the linear closed form ω = (K·V/R − T_L − T_c)/(b + K²/R).
    let (va, vf, tl) = (24.0, 12.0, 0.5);
    let k = sx.flux().k(vf / 1.35);
    let w = (k * va / 0.05 - tl - 0.746694) / (0.00589 + k * k / 0.05);
    let ia = (va - k * w) / 0.05;
    let f = |x: &[f64; 3]| {
        let s = SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
        let u = SeparatelyExcitedInputs { armature_voltage_v: va, field_voltage_v: vf, speed_radps: x[2] };
        let d = sx.derivatives(&s, &u);
        [
            d.armature_current_a,
            d.field_current_a,
            (sx.outputs(&s, &u).shaft_torque_nm - tl) / sx.rotor_inertia_kgm2(),
        ]
    };
    let x = run([0.0, vf / 1.35, 0.0], 2e-5, 0.5, &f);
    println!(
        "separately excited at constant field: ω = {w:.6} rad/s, i_a = {ia:.6} A; ODE {:.6}, {:.6}",
        x[2], x[0]
    );
    assert!(rel(x[2], w) < 1e-6 && rel(x[0], ia) < 1e-6, "{x:?}");
}

// ---------------------------------------------------------------- energy balance, all models

/// Integrates a transient and returns (∫P_in, ∫losses, ∫P_shaft, ΔE_magnetic, residual) in J.
/// `step` advances the state by dt; `sample` gives the outputs and magnetic energy of a state.
fn energy_audit<const N: usize>(
    x0: [f64; N],
    dt: f64,
    steps: usize,
    f: &impl Fn(&[f64; N]) -> [f64; N],
    sample: &impl Fn(&[f64; N]) -> (DcOutputs, f64),
) -> [f64; 5] {
    let (mut x, mut acc) = (x0, [0.0; 3]);
    let (mut prev, e0) = sample(&x);
    for _ in 0..steps {
        x = rk4(x, dt, f);
        let (o, _) = sample(&x);
        assert!(o.power.residual_w().abs() <= 1e-9 * o.power.electrical_input_w.abs().max(1.0));
        for (a, (p0, p1)) in acc.iter_mut().zip([
            (prev.power.electrical_input_w, o.power.electrical_input_w),
            (prev.power.losses_w(), o.power.losses_w()),
            (prev.power.mechanical_output_w, o.power.mechanical_output_w),
        ]) {
            *a += 0.5 * dt * (p0 + p1);
        }
        prev = o;
    }
    let de = sample(&x).1 - e0;
    [acc[0], acc[1], acc[2], de, acc[0] - acc[1] - acc[2] - de]
}

#[test]
fn energy_balances_close_along_transients_for_every_model() {
    let report = |name: &str, e: [f64; 5]| {
        println!(
            "{name:<40} ∫P_in {:>10.3} J = losses {:>10.3} + shaft {:>10.3} + ΔE_mag {:>8.4}; residual {:.2e} of input",
            e[0],
            e[1],
            e[2],
            e[3],
            e[4] / e[0]
        );
        assert!(e[4].abs() <= 1e-6 * e[0].abs(), "{name}: {e:?}");
        assert!(e[3].abs() > 1e-4 * e[0].abs(), "{name}: the transient must store some energy");
    };
    println!();
    // Separately excited (000: R_a(I_a) table, L_a = τ_a·R_a): field stepped 5 A → 12 V/R_f,
    // armature 0 → 24 V, viscous load 0.01·ω, J = 20× the rotor's.
    let m = separately_excited(&motor_000());
    let j = 20.0 * m.rotor_inertia_kgm2();
    let u =
        |w: f64| SeparatelyExcitedInputs { armature_voltage_v: 24.0, field_voltage_v: 12.0, speed_radps: w };
    let s = |x: &[f64; 3]| SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
    let f = |x: &[f64; 3]| {
        let d = m.derivatives(&s(x), &u(x[2]));
        [
            d.armature_current_a,
            d.field_current_a,
            (m.outputs(&s(x), &u(x[2])).shaft_torque_nm - 0.01 * x[2]) / j,
        ]
    };
    let sample = |x: &[f64; 3]| (m.outputs(&s(x), &u(x[2])), m.magnetic_energy_j(&s(x)));
    report(
        "separately excited 000 (table R_a, τ_a)",
        energy_audit([0.0, 5.0, 0.0], 2e-6, 150_000, &f, &sample),
    );

    // Shunt: the 000 motor wired shunt on 24 V from rest.
    let sh = shunt_from(&motor_000());
    let us = |w: f64| DcInputs { voltage_v: 24.0, speed_radps: w };
    let f = |x: &[f64; 3]| {
        let d = sh.derivatives(&s(x), &us(x[2]));
        [
            d.armature_current_a,
            d.field_current_a,
            (sh.outputs(&s(x), &us(x[2])).shaft_torque_nm - 0.01 * x[2]) / j,
        ]
    };
    let sample = |x: &[f64; 3]| (sh.outputs(&s(x), &us(x[2])), sh.magnetic_energy_j(&s(x)));
    report("shunt (000 motor)", energy_audit([0.0, 0.0, 0.0], 2e-6, 150_000, &f, &sample));

    // Series 003 at 36 V from rest against its road load.
    let c: SeriesCase = toml::from_str(&read(&case("003-series-rated/case.toml"))).unwrap();
    let DcMachine::Series(se) = machine(&case("003-series-rated/motor.toml")) else { unreachable!() };
    let js = se.rotor_inertia_kgm2() + 9.08 / 12.5f64.powi(2);
    let useries = |w: f64| DcInputs { voltage_v: 36.0, speed_radps: w };
    let f = |x: &[f64; 2]| {
        let st = SeriesState { current_a: x[0] };
        let u = useries(x[1]);
        [
            se.derivatives(&st, &u).current_a,
            (se.outputs(&st, &u).shaft_torque_nm - c.road_load.torque_nm(x[1])) / js,
        ]
    };
    let sample = |x: &[f64; 2]| {
        let st = SeriesState { current_a: x[0] };
        (se.outputs(&st, &useries(x[1])), se.magnetic_energy_j(&st))
    };
    report("series 003 (road load)", energy_audit([0.0, 0.0], 1e-5, 100_000, &f, &sample));

    // PM 002 at 12 V from rest with 0.5 N·m, J_all, direction-dependent friction.
    let (_, pm) = pm_case();
    let upm = |w: f64| DcInputs { voltage_v: 12.0, speed_radps: w };
    let f = |x: &[f64; 2]| {
        let st = PermanentMagnetState { armature_current_a: x[0] };
        let u = upm(x[1]);
        [
            pm.derivatives(&st, &u).armature_current_a,
            (pm.outputs(&st, &u).shaft_torque_nm - 0.5) / pm.rotor_inertia_kgm2(),
        ]
    };
    let sample = |x: &[f64; 2]| {
        let st = PermanentMagnetState { armature_current_a: x[0] };
        (pm.outputs(&st, &upm(x[1])), pm.magnetic_energy_j(&st))
    };
    report("permanent magnet 002", energy_audit([0.0, 0.0], 1e-5, 50_000, &f, &sample));
}

// ---------------------------------------------------------------- both modes, one model

#[test]
fn quasi_static_operating_points_equal_the_dynamic_steady_state_at_their_voltages() {
    // The dynamic model held at constant speed and at the voltages the quasi-static inverse asks
    // for settles on the same currents, shaft torque and electrical power.
    let check = |name: &str, p: tractive::machines::dc::DcOperatingPoint, o: DcOutputs| {
        println!(
            "{name:<44} T {:>6.2} N·m at {:>5.0} rpm: V_a {:>6.2} V, I_a {:>7.2} A, I_f {:>5.2} A{}, P_e {:>8.1} W, η {:.3}",
            p.shaft_torque_nm,
            radps_to_rpm(p.speed_radps),
            p.armature_voltage_v,
            p.armature_current_a,
            p.field_current_a,
            if p.field_weakened { " (weakened)" } else { "" },
            p.power.electrical_input_w,
            p.power.mechanical_output_w / p.power.electrical_input_w
        );
        assert!(p.power.residual_w().abs() < 1e-9 * p.power.electrical_input_w.abs());
        assert!(
            rel(o.shaft_torque_nm, p.shaft_torque_nm) < 1e-6,
            "{name}: {} vs {}",
            o.shaft_torque_nm,
            p.shaft_torque_nm
        );
        assert!(rel(o.armature_current_a, p.armature_current_a) < 1e-6);
        assert!(rel(o.power.electrical_input_w, p.power.electrical_input_w) < 1e-6);
        assert!(o.power.magnetic_stored_rate_w.abs() < 1e-6 * o.power.electrical_input_w.abs());
    };
    println!();
    // Separately excited 000 motor, 36 V, 10 A field below base speed (001's strategy).
    let m = separately_excited(&motor_000());
    let lim = DcLimits {
        max_voltage_v: 36.0,
        max_armature_current_a: 600.0,
        max_field_current_a: 10.0,
        base_speed_radps: f64::INFINITY,
    };
    for (t, w) in [(10.0, 100.0), (5.0, 200.0), (2.0, 400.0), (-5.0, 150.0)] {
        let p = m.operating_point_for_torque(t, w, &lim).unwrap();
        let u = SeparatelyExcitedInputs {
            armature_voltage_v: p.armature_voltage_v,
            field_voltage_v: p.field_voltage_v,
            speed_radps: w,
        };
        let f = |x: &[f64; 2]| {
            let d = m
                .derivatives(&SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] }, &u);
            [d.armature_current_a, d.field_current_a]
        };
        let x = run([0.0, 0.0], 1e-4, 8.0, &f);
        let o = m.outputs(&SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] }, &u);
        assert!(rel(x[1], p.field_current_a) < 1e-6);
        check("separately excited 000, 36 V, I_f ≤ 10 A", p, o);
        assert_eq!(p.field_weakened, w >= 400.0);
    }
    // Shunt (000 motor wired shunt), 36 V.
    let sh = shunt_from(&motor_000());
    for (t, w) in [(3.0, 150.0), (1.5, 200.0)] {
        let p = sh.operating_point_for_torque(t, w, &lim).unwrap();
        let u = DcInputs { voltage_v: p.field_voltage_v, speed_radps: w };
        let f = |x: &[f64; 2]| {
            let d = sh
                .derivatives(&SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] }, &u);
            [d.armature_current_a, d.field_current_a]
        };
        let x = run([0.0, 0.0], 1e-4, 8.0, &f);
        check(
            "shunt (000 motor), 36 V",
            p,
            sh.outputs(&SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] }, &u),
        );
    }
    // Series 003 and PM 002.
    let DcMachine::Series(se) = machine(&case("003-series-rated/motor.toml")) else { unreachable!() };
    let p = se.operating_point_for_torque(3.0, 350.0, &DcLimits { max_voltage_v: 36.0, ..lim }).unwrap();
    let u = DcInputs { voltage_v: p.armature_voltage_v, speed_radps: 350.0 };
    let x = run([0.0], 1e-4, 8.0, &|x: &[f64; 1]| {
        [se.derivatives(&SeriesState { current_a: x[0] }, &u).current_a]
    });
    check("series 003, 36 V", p, se.outputs(&SeriesState { current_a: x[0] }, &u));
    let (_, pm) = pm_case();
    let p = pm
        .operating_point_for_torque(
            1.0,
            100.0,
            &DcLimits {
                max_voltage_v: 24.0,
                max_armature_current_a: 30.0,
                max_field_current_a: 0.0,
                base_speed_radps: f64::INFINITY,
            },
        )
        .unwrap();
    let u = DcInputs { voltage_v: p.armature_voltage_v, speed_radps: 100.0 };
    let x = run([0.0], 1e-5, 0.2, &|x: &[f64; 1]| {
        [pm.derivatives(&PermanentMagnetState { armature_current_a: x[0] }, &u).armature_current_a]
    });
    check(
        "permanent magnet 002, 24 V",
        p,
        pm.outputs(&PermanentMagnetState { armature_current_a: x[0] }, &u),
    );
    // Limits: 000's 600 A, the PM driver's ±15 A (002).
    assert!(m.operating_point_for_torque(150.0, 10.0, &lim).is_none());
    let esc = DcLimits {
        max_voltage_v: 24.0,
        max_armature_current_a: 15.0,
        max_field_current_a: 0.0,
        base_speed_radps: f64::INFINITY,
    };
    assert!(pm.operating_point_for_torque(0.1286 * 15.0, 10.0, &esc).is_none());
    assert!(pm.operating_point_for_torque(0.1286 * 14.0 - 0.2, 10.0, &esc).is_some());
}

// ---------------------------------------------------------------- zero torque, standstill

/// A separately excited machine with round parameters (constant R_a, K = K_m·I_f^α, explicit
/// friction smoothing) under a 48 V, 10 A field controller, as the quasi-static mode sees it.
const ZERO_TORQUE_MOTOR: &str = r#"
[motor]
model = "separately_excited_dc"
rotor_inertia_kgm2 = 0.1
field_resistance_ohm = 3.0
field_inductance_h = 0.6
[motor.armature_resistance]
model = "constant"
resistance_ohm = 0.025
[motor.armature_inductance]
model = "constant"
inductance_h = 7.5e-5
[motor.flux]
model = "power_law"
coefficient_v_s_per_rad = 0.0307
exponent = 0.7
[motor.friction]
coulomb_torque_nm = 0.3
viscous_nm_s_per_rad = 0.001
smoothing_speed_radps = 1.0
[motor_controller]
max_armature_current_a = 400.0
max_field_current_a = 10.0
max_speed_rpm = 4000.0
"#;

#[test]
fn zero_torque_and_standstill_book_the_field_copper_and_friction_losses() {
    #[derive(Deserialize)]
    struct File {
        motor: tractive::machines::MotorConfig,
        motor_controller: tractive::control::MotorControllerConfig,
    }
    let f: File = toml::from_str(ZERO_TORQUE_MOTOR).unwrap();
    let (m, _) =
        tractive::control::machine_and_controller(&f.motor, Some(&f.motor_controller), 48.0, None).unwrap();
    // By hand: the field at its 10 A (below base speed), K = 0.0307·10^0.7; shaft torque T means
    // the armature carries T + T_f, i_a = (T + T_f)/K, T_f = 0.3·tanh(ω/1) + 0.001·ω; the
    // terminals take R_f·I_f² + R_a·i_a² + K·ω·i_a (the last = (T + T_f)·ω).
    let (r_f, i_f, r_a) = (3.0, 10.0, 0.025);
    let k = 0.0307 * 10f64.powf(0.7);
    let expected = |w: f64, t: f64| {
        let i_a = (t + 0.3 * w.tanh() + 0.001 * w) / k;
        r_f * i_f * i_f + r_a * i_a * i_a + k * w * i_a
    };
    for rpm in [100.0, 1000.0, 1800.0] {
        let w = rpm_to_radps(rpm);
        let (p, want) = (m.electrical_power_w(w, 0.0), expected(w, 0.0));
        eprintln!("T = 0 at {rpm} rpm: P_e {p:.6} W, by hand {want:.6} W (field {} W)", r_f * i_f * i_f);
        assert!((p - want).abs() < 1e-9 * want, "{rpm} rpm: {p} vs {want}");
    }
    // Standstill (T·ω = 0, was booked as 0 W): the field stays on. The quasi-static look-up
    // evaluates standstill at 10⁻³ rad/s (`TabulatedEnvelope::power_near_envelope`), where friction
    // adds < 10⁻⁶ W to the field's 300 W; with a torque, the copper loss of the current holding it.
    for t in [0.0, 10.0] {
        let (p, want) = (m.electrical_power_w(0.0, t), expected(1e-3, t));
        eprintln!("T = {t} N·m at standstill: P_e {p:.6} W, by hand {want:.6} W");
        assert!((p - want).abs() < 1e-9 * want, "{t} N·m: {p} vs {want}");
    }
    assert!((m.electrical_power_w(0.0, 0.0) - 300.0).abs() < 1e-6);
}

#[test]
fn quasi_static_standstill_books_the_parcar_field_loss() {
    // The parcar preset parked for 60 s: its field stays at 10 A (001 §II.C) through R_f = 3 Ω
    // (the preset's estimate), 300 W, as the dynamic mode's drive holds it; the quasi-static mode
    // booked nothing at standstill.
    let v = tractive::vehicle::Vehicle::load("parcar").unwrap();
    let t: Vec<f64> = (0..=60).map(f64::from).collect();
    let n = t.len();
    let parked = tractive::cycle::DriveCycle::new("parked", t, vec![0.0; n], vec![0.0; n]).unwrap();
    let s =
        tractive::sim::run_quasi_static(&v, &parked, &tractive::sim::RunOptions::default()).unwrap().summary;
    let want_kwh = 3.0 * 10.0 * 10.0 * 60.0 / 3.6e6;
    eprintln!("parcar parked 60 s: motor loss {:.6e} kWh, by hand {want_kwh:.6e} kWh", s.losses_kwh["motor"]);
    assert!((s.losses_kwh["motor"] - want_kwh).abs() < 1e-6 * want_kwh, "{}", s.losses_kwh["motor"]);
    assert!(s.audit_residual_fraction < 1e-9, "audit {}", s.audit_residual_fraction);
}

// ---------------------------------------------------------------- 001's base speed

/// The parcar preset's separately excited machine and its quasi-static limits.
fn parcar_machine(v: &tractive::vehicle::Vehicle) -> (&SeparatelyExcited, DcLimits) {
    let tractive::machines::LossModel::Dc(q) = &v.machine.losses else { panic!("parcar is a DC machine") };
    let DcMachine::SeparatelyExcited(m) = &q.machine else { panic!("separately excited") };
    (m, q.limits)
}

#[test]
fn parcar_field_is_weakened_above_001s_2000_rpm_base_speed() {
    // 001 §II.C: below the 2000 rpm base speed the field is fixed at 10 A; above it the field is
    // weakened (Fig. 3: constant power). The controller holds the back-EMF at its base-speed
    // value, K(I_f)·ω = K(10 A)·ω_b, so with 001's K = K_m·I_f^α (eq. 3; the preset's K_m =
    // 0.03098, α = 0.7) I_f = 10 A·(2000 rpm/n)^(1/0.7), whatever the torque, and
    // i_a = (T + T_f)/K. Before the correction the field stayed at 10 A up to ≈ 2500 rpm.
    let v = tractive::vehicle::Vehicle::load("parcar").unwrap();
    let (m, lim) = parcar_machine(&v);
    assert!((radps_to_rpm(lim.base_speed_radps) - 2000.0).abs() < 1e-9);
    let k = |i_f: f64| 0.03098 * i_f.powf(0.7);
    let friction = |w: f64| 0.3 * w.tanh() + 0.001 * w;
    let mut last = f64::INFINITY;
    for rpm in [1500.0, 2000.0, 2100.0, 2200.0, 2500.0, 3000.0, 3500.0, 4000.0] {
        let w = rpm_to_radps(rpm);
        let i_f = if rpm <= 2000.0 { 10.0 } else { 10.0 * (2000.0 / rpm).powf(1.0 / 0.7) };
        for t in [5.0, 20.0, 40.0] {
            let Some(p) = m.operating_point_for_torque(t, w, &lim) else {
                // Beyond the constant-power envelope (400 A·K(10 A)·ω_b = 12.9 kW).
                assert!(t * w > 0.95 * 400.0 * k(10.0) * rpm_to_radps(2000.0), "{t} N·m at {rpm} rpm");
                continue;
            };
            let i_a = (t + friction(w)) / k(i_f);
            eprintln!(
                "{rpm} rpm, {t} N·m: I_f {:.4} A (closed form {i_f:.4}), I_a {:.2} A ({i_a:.2}), V_a {:.2} V",
                p.field_current_a, p.armature_current_a, p.armature_voltage_v
            );
            assert!((p.field_current_a - i_f).abs() < 1e-9 * i_f, "{rpm} rpm {t} N·m: {}", p.field_current_a);
            assert!((p.armature_current_a - i_a).abs() < 1e-9 * i_a, "{rpm} rpm {t} N·m");
            // The back-EMF V_a − R_a·i_a holds at K(10 A)·ω_b above base speed.
            let emf = p.armature_voltage_v - 0.025 * p.armature_current_a;
            assert!((emf - k(10.0) * rpm_to_radps(rpm.min(2000.0))).abs() < 1e-9, "{emf} V");
            assert_eq!(p.field_weakened, rpm > 2000.0);
        }
        // The field falls with speed above base speed.
        assert!(i_f < last || rpm <= 2000.0);
        last = i_f;
    }
    // The envelope above base speed is 001 Fig. 3's constant power: 400 A at K = K(10 A)·ω_b/ω,
    // less friction.
    for rpm in [2500.0, 3500.0] {
        let w = rpm_to_radps(rpm);
        let t_max = 400.0 * k(10.0) * 2000.0 / rpm - friction(w);
        let got = v.machine.max_motoring_torque_nm(w);
        assert!((got - t_max).abs() < 0.01 * t_max, "{rpm} rpm: {got} vs {t_max}");
    }

    // The key is checked: range (0, max_speed_rpm], separately excited only.
    let text = tractive::presets::vehicle_toml("parcar").unwrap();
    let load = |t: &str| tractive::vehicle::Vehicle::from_toml_str(t, "parcar", None);
    for bad in ["base_speed_rpm = 5000.0", "base_speed_rpm = 0.0", "base_speed_rpm = -1.0"] {
        let e = load(&text.replace("base_speed_rpm = 2000.0", bad)).unwrap_err().to_string();
        assert!(
            e.contains("motor_controller.base_speed_rpm") && e.contains("(0, max_speed_rpm = 4430]"),
            "{e}"
        );
    }
    let golf = tractive::presets::vehicle_toml("golf-cart").unwrap();
    let series = golf.replacen("[motor_controller]\n", "[motor_controller]\nbase_speed_rpm = 1000.0\n", 1);
    assert_ne!(series, golf);
    let e = load(&series).unwrap_err().to_string();
    assert!(e.contains("motor_controller.base_speed_rpm") && e.contains("separately excited"), "{e}");
    let i3 = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/bmw-i3-pmsm.toml"),
    )
    .unwrap();
    let at = i3.find("[motor_controller]").unwrap();
    let line_end = at + i3[at..].find('\n').unwrap() + 1;
    let pmsm = format!("{}base_speed_rpm = 4000.0\n{}", &i3[..line_end], &i3[line_end..]);
    let e = load(&pmsm).unwrap_err().to_string();
    assert!(e.contains("motor_controller.base_speed_rpm"), "{e}");
}
