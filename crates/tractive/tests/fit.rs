//! Acceptance tests of the identification routines (issue 10). Synthetic records are generated
//! here, from the documents' parameters through closed forms (or, for the voltage step, this
//! file's own fine-step integration of 002 eq. 9–10), with a seeded generator's Gaussian noise;
//! the expected values are the documents' figures, never the code's.

use std::fmt::Write;

use tractive::bench::Bench;
use tractive::fit::FitError;
use tractive::fit::calibration::fit_calibration;
use tractive::fit::coast_down::{CoastDownOptions, fit_coast_down};
use tractive::fit::data::{SteadyOptions, TestData};
use tractive::fit::dc_motor::{DcMotorOptions, DcMotorTests, Given, fit_dc_motor};
use tractive::fit::flux::{ArmatureResistance, fit_flux};
use tractive::fit::inductance::{CircuitDrive, InductanceOptions, PiGains, fit_inductance};
use tractive::fit::inertia::{MotorConstants, inertia_from_coast_down, inertia_from_voltage_step};
use tractive::fit::resistance::fit_resistance_table;
use tractive::fit::toml_out::{motor_section, road_load_section};
use tractive::table::Table1;

// 002's identified rig motor (§4.1, Table 2; the figure sheet).
const R: f64 = 0.46;
const L: f64 = 3.1e-3;
const K: f64 = 0.1286;
const DM: f64 = 8.362e-4;
const TC: f64 = 0.1086;
const DM_REV: f64 = 7.397e-4;
const TC_REV: f64 = 0.1350;
const J: f64 = 6.032e-3;

/// xorshift64* with Box–Muller: a fixed-seed Gaussian source independent of the code under test.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// Adds Gaussian noise of 1 % of each column's largest magnitude (time left exact).
fn csv(header: &str, cols: &[Vec<f64>], noisy_from: usize, seed: u64) -> String {
    let mut n = Noise(seed);
    let scale: Vec<f64> = cols.iter().map(|c| c.iter().fold(0.0_f64, |m, v| m.max(v.abs()))).collect();
    let mut s = format!("{header}\n");
    for k in 0..cols[0].len() {
        let row: Vec<String> = cols
            .iter()
            .enumerate()
            .map(|(j, c)| {
                let v = if j >= noisy_from { c[k] + 0.01 * scale[j] * n.gauss() } else { c[k] };
                format!("{v:.9e}")
            })
            .collect();
        let _ = writeln!(s, "{}", row.join(","));
    }
    s
}

fn within(name: &str, got: f64, want: f64, frac: f64) {
    let e = (got - want).abs() / want.abs();
    assert!(
        e <= frac,
        "{name}: fitted {got:.6e}, document {want:.6e}: {:.2} % off (allowed {:.0} %)",
        100.0 * e,
        100.0 * frac
    );
}

/// Locked rotor: a trapezoidal voltage (002 §4.1.2 uses a trapezoid), the current from the exact
/// solution of L·di/dt = v − R·i for a ramp input: i = i_p + (i_a − i_p(t_a))·e^{−(t−t_a)R/L},
/// i_p = (v − s·L/R)/R, on each piece.
///
/// The 1 % noise is on the measured current; the voltage that drives the model is quantised to
/// 5 mV (a 12-bit ±10 V channel) but not noisy: noise on the model's input biases an
/// output-error fit (an errors-in-variables effect; see `fit/inductance.rs`).
fn locked_rotor(seed: u64) -> String {
    // (time s, voltage V) corners, linear between.
    let corners = [
        (0.0, 0.0),
        (0.02, 0.0),
        (0.04, 3.0),
        (0.24, 3.0),
        (0.26, 6.0),
        (0.46, 6.0),
        (0.49, 1.5),
        (0.69, 1.5),
    ];
    let dt = 1e-3;
    let (mut t, mut v, mut i) = (Vec::new(), Vec::new(), Vec::new());
    let mut i_start = 0.0;
    for w in corners.windows(2) {
        let ((ta, va), (tb, vb)) = (w[0], w[1]);
        let s = (vb - va) / (tb - ta);
        let ip = |x: f64| (va + s * (x - ta) - s * L / R) / R;
        let n = ((tb - ta) / dt).round() as usize;
        for k in 0..n {
            let x = ta + k as f64 * dt;
            t.push(x);
            v.push(((va + s * (x - ta)) / 0.005).round() * 0.005);
            i.push(ip(x) + (i_start - ip(ta)) * (-(x - ta) * R / L).exp());
        }
        i_start = ip(tb) + (i_start - ip(ta)) * (-(tb - ta) * R / L).exp();
    }
    csv("time_s,armature_voltage_v,armature_current_a", &[t, v, i], 2, seed)
}

/// Back-EMF: V = K·ω at 25 speeds.
fn back_emf(seed: u64) -> String {
    let w: Vec<f64> = (1..=25).map(|k| 12.0 * k as f64).collect();
    let v: Vec<f64> = w.iter().map(|w| K * w).collect();
    csv("speed_radps,armature_voltage_v", &[w, v], 0, seed)
}

/// Steady states, 40 per direction (9 rad/s apart): K·I = ±(T_c + d_m·|ω|) (002 eq. 14–15).
fn steady_states(seed: u64) -> String {
    let mut w: Vec<f64> = (1..=40).map(|k| 9.0 * k as f64).collect();
    w.extend((1..=40).map(|k| -9.0 * k as f64));
    let i: Vec<f64> = w
        .iter()
        .map(|w| if *w > 0.0 { (TC + DM * w) / K } else { -(TC_REV + DM_REV * w.abs()) / K })
        .collect();
    // Noise on the current only (the speed of a steady state is averaged long).
    let mut n = Noise(seed);
    let imax = i.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut s = "speed_radps,armature_current_a\n".to_owned();
    for (w, i) in w.iter().zip(&i) {
        let _ = writeln!(s, "{w},{:.9e}", i + 0.01 * imax * n.gauss());
    }
    s
}

/// A current step of 1.35 A (002 §4.1.5): J·ω' = K·i − T_c − d_m·ω from rest, so
/// ω = ω∞·(1 − e^{−t·d_m/J}), ω∞ = (K·i − T_c)/d_m.
fn current_step(seed: u64) -> String {
    let i0 = 1.35;
    let winf = (K * i0 - TC) / DM;
    let t: Vec<f64> = (0..400).map(|k| k as f64 * 0.01).collect();
    let i: Vec<f64> = t.iter().map(|_| i0).collect();
    let w: Vec<f64> = t.iter().map(|t| winf * (1.0 - (-t * DM / J).exp())).collect();
    csv("time_s,armature_current_a,speed_radps", &[t, i, w], 1, seed)
}

#[test]
fn fits_recover_002s_motor_from_noisy_synthetic_tests() {
    let read = |text: String, name: &str| TestData::from_csv_str(&text, name).unwrap();
    let tests = DcMotorTests {
        locked_rotor: Some(read(locked_rotor(1), "locked.csv")),
        back_emf: Some(read(back_emf(2), "emf.csv")),
        steady_state: Some(read(steady_states(3), "steady.csv")),
        current_step: Some(read(current_step(4), "istep.csv")),
        step: Some(read(voltage_step(5.0, 5), "vstep.csv")),
        ..DcMotorTests::default()
    };
    let f = fit_dc_motor(&tests, &Given::default(), &DcMotorOptions::default()).unwrap();
    // Both inertia estimates are made; the file takes the one with the smaller standard error.
    assert_eq!(f.inertia_estimates.len(), 2);
    let smallest = f.inertia_estimates.iter().map(|e| e.estimate.std_error).fold(f64::INFINITY, f64::min);
    assert_eq!(f.rotor_inertia_kgm2.as_ref().unwrap().estimate.std_error, smallest);
    let check = |name: &str, s: &Option<tractive::fit::dc_motor::Sourced>, want: f64, frac: f64| {
        let e = s.as_ref().unwrap().estimate;
        within(name, e.value, want, frac);
        assert!(e.contains(want), "{name}: 95 % CI {:?} does not contain {want}", e.ci95);
    };
    check("R", &f.armature_resistance_ohm, R, 0.03);
    check("L", &f.armature_inductance_h, L, 0.05);
    check("K_emf", &f.flux_constant_v_s_per_rad, K, 0.03);
    check("d_m", &f.friction.viscous_nm_s_per_rad, DM, 0.05);
    check("T_c", &f.friction.coulomb_torque_nm, TC, 0.03);
    check("d_m reverse", &f.friction.reverse_viscous_nm_s_per_rad, DM_REV, 0.05);
    check("T_c reverse", &f.friction.reverse_coulomb_torque_nm, TC_REV, 0.03);
    check("J", &f.rotor_inertia_kgm2, J, 0.03);
    // The inductance fit is judged by NRMSE as 002 does (0.56 % on its measurement); with 1 %
    // noise on the current the residual is the noise: ≈ 1 % of the peak over a ≈ 1.0 range.
    assert!(f.inductance_nrmse.unwrap() < 0.015, "{:?}", f.inductance_nrmse);

    // The written section loads unchanged as a bench's and a rig's [motor], and in a vehicle.
    let section = motor_section(&f, "motor", "fitted in tests/fit.rs").unwrap();
    let bench = format!("name = \"fitted\"\n\n{section}\n[bench]\nload_inertia_kgm2 = 0.0\n");
    let b = Bench::from_toml_str(&bench, "bench.toml", None).unwrap();
    assert!((b.inertia_kgm2 - J).abs() < 0.03 * J);
    let mut rig: toml::Table = toml::from_str(tractive::presets::rig_toml("elba-rig").unwrap()).unwrap();
    let motor: toml::Table = toml::from_str(&section).unwrap();
    rig.insert("motor".into(), motor["motor"].clone());
    tractive::rig::Rig::from_toml_str(&toml::to_string(&rig).unwrap(), "rig.toml").unwrap();
    let mut car: toml::Table = toml::from_str(tractive::presets::vehicle_toml("golf-cart").unwrap()).unwrap();
    car.insert("motor".into(), motor["motor"].clone());
    tractive::vehicle::Vehicle::from_toml_str(&toml::to_string(&car).unwrap(), "car.toml", None).unwrap();
}

#[test]
fn inductance_inside_the_drivers_pi_loop_is_recovered() {
    // 002 §4.1.2 fits L with the ESCON's PI current loop in the model. Data: the loop simulated
    // here by explicit Euler at 1 µs (independent of the fit's RK4), a trapezoidal reference,
    // the voltage sampled every 0.5 ms with 1 % noise.
    let (kp, ki) = (2.0, 600.0);
    let iref = |t: f64| {
        let ramp = |a: f64, b: f64, x: f64| ((x - a) / (b - a)).clamp(0.0, 1.0);
        5.0 * ramp(0.01, 0.03, t) - 3.0 * ramp(0.08, 0.09, t)
    };
    let (mut i, mut z) = (0.0_f64, 0.0_f64);
    let h = 1e-6;
    let (mut ts, mut rs, mut vs) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=150_000_usize {
        let t = k as f64 * h;
        let e = iref(t) - i;
        let v = kp * e + ki * z;
        if k % 500 == 0 {
            ts.push(t);
            rs.push(iref(t));
            vs.push(v);
        }
        i += h * (v - R * i) / L;
        z += h * e;
    }
    let text = csv("time_s,current_reference_a,armature_voltage_v", &[ts, rs, vs], 2, 7);
    let d = TestData::from_csv_str(&text, "pi.csv").unwrap();
    let drive = CircuitDrive::CurrentLoop(PiGains { kp_v_per_a: kp, ki_v_per_a_s: ki });
    let f = fit_inductance(
        &d,
        &InductanceOptions { drive, fixed_resistance_ohm: None, initial_inductance_h: None },
    )
    .unwrap();
    within("L (PI loop)", f.inductance_h.value, L, 0.05);
    within("R (PI loop)", f.resistance_ohm.value, R, 0.03);
    assert!(f.inductance_h.contains(L), "{:?}", f.inductance_h);
}

/// The voltage-step response of 002 eq. 9–10 and 14, integrated here by RK4 at 10 µs with the
/// rotor held until K·i exceeds T_c; sampled every 5 ms.
fn voltage_step(u: f64, seed: u64) -> String {
    let f = |i: f64, w: f64| {
        let di = (u - R * i - K * w) / L;
        let t_net = K * i - TC - DM * w;
        let dw = if w <= 0.0 && t_net <= 0.0 { 0.0 } else { t_net / J };
        (di, dw)
    };
    let (mut i, mut w) = (0.0_f64, 0.0_f64);
    let h = 1e-5;
    let (mut ts, mut us, mut ws) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=120_000_usize {
        if k % 500 == 0 {
            ts.push(k as f64 * h);
            us.push(u);
            ws.push(w);
        }
        let (a1, b1) = f(i, w);
        let (a2, b2) = f(i + 0.5 * h * a1, w + 0.5 * h * b1);
        let (a3, b3) = f(i + 0.5 * h * a2, w + 0.5 * h * b2);
        let (a4, b4) = f(i + h * a3, w + h * b3);
        i += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        w = (w + h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)).max(0.0);
    }
    csv("time_s,armature_voltage_v,speed_radps", &[ts, us, ws], 2, seed)
}

const MOTOR: MotorConstants = MotorConstants {
    armature_resistance_ohm: R,
    armature_inductance_h: L,
    flux_constant_v_s_per_rad: K,
    coulomb_torque_nm: TC,
    viscous_nm_s_per_rad: DM,
};

#[test]
fn inertia_from_the_voltage_step_time_constant() {
    // 002 eq. 18 with the eq. 16 correction for L; the 5 V step of 002 Figure 21.
    let d = TestData::from_csv_str(&voltage_step(5.0, 11), "vstep.csv").unwrap();
    let f = inertia_from_voltage_step(&d, &MOTOR).unwrap();
    within("J (voltage step)", f.rotor_inertia_kgm2.value, J, 0.03);
    assert!(f.rotor_inertia_kgm2.contains(J) || (f.rotor_inertia_kgm2.value - J).abs() < 0.01 * J);
    // With L neglected, eq. 18's first-order τ = J·R/(d_m·R + K²) = 0.1640 s for 002's values.
    within("τ", f.intermediate.value, J * R / (DM * R + K * K), 0.05);
}

#[test]
fn inertia_from_a_coast_down() {
    // 000 eq. 3 with the Coulomb term: ω = (ω₀ + T_c/b)·e^{−t·b/J} − T_c/b, from 300 rad/s.
    let t: Vec<f64> = (0..800).map(|k| k as f64 * 0.01).collect();
    let w: Vec<f64> = t.iter().map(|t| (300.0 + TC / DM) * (-t * DM / J).exp() - TC / DM).collect();
    let d = TestData::from_csv_str(&csv("time_s,speed_radps", &[t, w], 1, 12), "coast.csv").unwrap();
    let f = inertia_from_coast_down(&d, &MOTOR).unwrap();
    within("J (coast-down)", f.rotor_inertia_kgm2.value, J, 0.03);
    assert!(f.rotor_inertia_kgm2.contains(J), "{:?}", f.rotor_inertia_kgm2);
}

fn validation_csv(name: &str) -> TestData {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/dc").join(name);
    TestData::from_path(&path).unwrap()
}

#[test]
fn k_of_if_from_000_table2_replays_the_no_load_speeds_within_10_percent() {
    // R_a(I_a) from 000 Table 1 (V_a, I_a pairs, one row per point).
    let t1 = validation_csv("000-muev-motor/table1.csv");
    let ra = fit_resistance_table(&t1, &SteadyOptions::default()).unwrap();
    // Every point equals 000 Table 1's printed resistance column (to its 9 printed digits).
    let printed = t1.require("armature_resistance", tractive::fit::data::Dimension::Resistance).unwrap();
    for (got, want) in ra.resistance_ohm.iter().zip(printed) {
        assert!((got - want).abs() < 1e-8, "R_a {got} vs 000 Table 1's {want}");
    }
    let ra = ArmatureResistance::Table(Table1::new("ra", ra.current_a, ra.resistance_ohm).unwrap());
    let t2 = validation_csv("000-table2-no-load/table2.csv");
    let flux = fit_flux(&t2, &ra, 3).unwrap();
    let c: Vec<f64> = flux.coefficients_v_s_per_rad.iter().map(|c| c.value).collect();
    let k_of = |i_f: f64| {
        let x = i_f.min(flux.max_field_current_a);
        c[0] * x + c[1] * x * x + c[2] * x * x * x
    };
    // 000 §III.A: K rises from ≈ 0.097 at 3.2 A to ≈ 0.164 V·s/rad at 17.4 A (the figure sheet).
    within("K(3.2 A)", k_of(3.2), 0.097, 0.05);
    within("K(17.4 A)", k_of(17.4), 0.164, 0.05);
    // Both written forms load as the [motor.flux] of 000's motor on a bench.
    let motor_text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/dc/000-muev-motor/motor.toml"),
    )
    .unwrap();
    for polynomial in [true, false] {
        let flux_toml: toml::Table =
            toml::from_str(&tractive::fit::toml_out::flux_section(&flux, "motor.flux", polynomial, "test"))
                .unwrap();
        let mut motor: toml::Table = toml::from_str(&motor_text).unwrap();
        motor.insert("flux".into(), flux_toml["motor"]["flux"].clone());
        let mut bench = toml::Table::new();
        bench.insert("name".into(), "muev".into());
        bench.insert("motor".into(), motor.into());
        bench
            .insert("bench".into(), toml::from_str::<toml::Table>("load_inertia_kgm2 = 0.0").unwrap().into());
        Bench::from_toml_str(&toml::to_string(&bench).unwrap(), "bench.toml", None).unwrap();
    }
    // Replay (000 eq. 4–7 at steady state, no load): V_a = V_f = V, I_f = V/R_f (R_f = 1.35 Ω),
    // K·I_a = T_CF + b·ω (000: T_CF = 0.746694, b = 0.00589), V = R_a(I_a)·I_a + K·ω. Solve I_a by
    // bisection on the voltage balance (its left side rises with I_a).
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/dc/000-table2-no-load/table2.csv"),
    )
    .unwrap();
    for row in text.lines().skip(1) {
        let x: Vec<f64> = row.split(',').map(|s| s.parse().unwrap()).collect();
        let (v, rpm) = (x[0], x[4]);
        let k = k_of(v / 1.35);
        let balance = |ia: f64| ra.at(ia) * ia + k * (k * ia - 0.746694) / 0.00589 - v;
        let (mut lo, mut hi) = (0.746694 / k, 500.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if balance(mid) > 0.0 { hi = mid } else { lo = mid }
        }
        let ia = 0.5 * (lo + hi);
        let w = (k * ia - 0.746694) / 0.00589;
        within(&format!("speed at {v} V"), w * 30.0 / std::f64::consts::PI, rpm, 0.10);
    }
}

#[test]
fn the_potentiometer_calibration_recovers_eq_a1() {
    // 000 eq. A-1: Y = 4.324469·X² + 25.015076·X − 2.218747, sampled at 21 voltages 0 … 5 V.
    let mut s = "potentiometer_v,throttle_pct\n".to_owned();
    for k in 0..=20 {
        let x = 0.25 * k as f64;
        let _ = writeln!(s, "{x},{:?}", 4.324469 * x * x + 25.015076 * x - 2.218747);
    }
    let d = TestData::from_csv_str(&s, "pot.csv").unwrap();
    let f = fit_calibration(&d, "potentiometer_v", "throttle_pct", 2).unwrap();
    for (c, want) in f.coefficients.iter().zip([-2.218747, 25.015076, 4.324469]) {
        assert!((c.value - want).abs() < 1e-6, "{} vs {want}", c.value);
    }
}

#[test]
fn a_coast_down_recovers_known_road_load_coefficients() {
    // m·dv/dt = −(A + B·v + C·v²) with B² < 4AC has the closed form
    // v(t) = q·tan(atan((v₀ + p)/q) − q·C·t/m) − p, p = B/(2C), q = √(A/C − p²).
    let (a, b, c, m, v0): (f64, f64, f64, f64, f64) = (150.0, 4.0, 0.42, 1200.0, 30.0);
    let p = b / (2.0 * c);
    let q = (a / c - p * p).sqrt();
    let t: Vec<f64> = (0..1500).map(|k| k as f64 * 0.1).collect();
    let v: Vec<f64> = t.iter().map(|t| q * (((v0 + p) / q).atan() - q * c * t / m).tan() - p).collect();
    let end = v.iter().position(|v| *v < 1.0).unwrap();
    // 0.02 m/s noise and 0.01 m/s quantisation, a GPS logger's.
    let mut n = Noise(21);
    let mut s = "time_s,speed_mps\n".to_owned();
    for k in 0..end {
        let _ = writeln!(s, "{},{:.2}", t[k], v[k] + 0.02 * n.gauss());
    }
    let d = TestData::from_csv_str(&s, "coast.csv").unwrap();
    let f = fit_coast_down(&d, &CoastDownOptions { mass_kg: m, min_speed_mps: 1.0 }).unwrap();
    within("f0", f.f0_n.value, a, 0.02);
    within("f1", f.f1_n_per_mps.value, b, 0.02);
    within("f2", f.f2_n_per_mps2.value, c, 0.02);
    // The section loads as a vehicle's [road_load].
    let section: toml::Table = toml::from_str(&road_load_section(&f, "test")).unwrap();
    let mut car: toml::Table = toml::from_str(tractive::presets::vehicle_toml("golf-cart").unwrap()).unwrap();
    car.insert("road_load".into(), section["road_load"].clone());
    tractive::vehicle::Vehicle::from_toml_str(&toml::to_string(&car).unwrap(), "car.toml", None).unwrap();
}

#[test]
fn bad_files_are_refused_with_file_line_and_problem() {
    let err = |text: &str| TestData::from_csv_str(text, "bad.csv").map(|_| ()).unwrap_err().to_string();
    assert!(
        err("time_s,speed_bananas\n0,1\n")
            .contains("bad.csv:1: column 2 `speed_bananas`: unknown unit `bananas`")
    );
    assert!(err("time_s,speed_radps\n0,1\n0,2\n").contains("bad.csv:3: `time_s` = 0 does not exceed"));
    // Missing column.
    let d = TestData::from_csv_str("speed_radps\n1\n2\n3\n", "emf.csv").unwrap();
    let e = tractive::fit::back_emf::fit_back_emf(&d).unwrap_err();
    assert!(matches!(e, FitError::MissingColumn { .. }));
    assert!(e.to_string().contains("emf.csv: no column for armature voltage (armature_voltage_v)"), "{e}");
    // Too few points.
    let d = TestData::from_csv_str("speed_radps,armature_voltage_v\n1,0.1\n2,0.2\n", "emf.csv").unwrap();
    let e = tractive::fit::back_emf::fit_back_emf(&d).unwrap_err();
    assert_eq!(e.to_string(), "emf.csv: (speed, voltage) pairs: 2 usable points, at least 3 needed");
    // Constant signal.
    let d =
        TestData::from_csv_str("speed_radps,armature_voltage_v\n5,0.6\n5,0.7\n5,0.6\n", "emf.csv").unwrap();
    let e = tractive::fit::back_emf::fit_back_emf(&d).unwrap_err();
    assert_eq!(e.to_string(), "emf.csv: column `speed_radps` is constant (5); the fit needs it to vary");
}

#[test]
fn a_fit_that_cannot_converge_says_why() {
    // A "coast-down" that speeds up: no positive road load fits it.
    let mut s = "time_s,speed_mps\n".to_owned();
    for k in 0..100 {
        let _ = writeln!(s, "{},{}", k as f64 * 0.1, 10.0 + 0.05 * k as f64);
    }
    let d = TestData::from_csv_str(&s, "up.csv").unwrap();
    let e = fit_coast_down(&d, &CoastDownOptions { mass_kg: 1000.0, min_speed_mps: 1.0 }).unwrap_err();
    assert!(matches!(e, FitError::NotConverged { .. }), "{e}");
    assert!(e.to_string().starts_with("up.csv: the coast-down fit did not converge: "), "{e}");
    // A voltage step whose motor constants leave τ faster than L/R.
    let d = TestData::from_csv_str(&voltage_step(5.0, 3), "vstep.csv").unwrap();
    let slow = MotorConstants { armature_inductance_h: 0.09, ..MOTOR };
    let e = inertia_from_voltage_step(&d, &slow).unwrap_err();
    assert!(e.to_string().contains("did not converge"), "{e}");
}

#[test]
fn the_back_emf_interval_covers_the_true_value_95_percent_of_the_time() {
    // 400 independent records: a 95 % interval should miss about 20 of them (binomial sd 4.4).
    let misses = (0..400_u64)
        .filter(|seed| {
            let d = TestData::from_csv_str(&back_emf(1000 + seed), "emf.csv").unwrap();
            !tractive::fit::back_emf::fit_back_emf(&d).unwrap().flux_constant_v_s_per_rad.contains(K)
        })
        .count();
    assert!((8..=32).contains(&misses), "{misses} of 400 intervals miss K");
}

#[test]
fn the_calibration_intervals_cover_eq_a1_95_percent_of_the_time() {
    // 400 noisy draws of eq. A-1 (σ = 0.2 % throttle): each coefficient's interval should miss
    // about 20 of them.
    let want = [-2.218747, 25.015076, 4.324469];
    let mut misses = [0_usize; 3];
    for seed in 0..400_u64 {
        let mut n = Noise(5000 + seed);
        let mut s = "potentiometer_v,throttle_pct\n".to_owned();
        for k in 0..=20 {
            let x = 0.2 * k as f64;
            let _ = writeln!(s, "{x},{:?}", 4.324469 * x * x + 25.015076 * x - 2.218747 + 0.2 * n.gauss());
        }
        let d = TestData::from_csv_str(&s, "pot.csv").unwrap();
        let f = fit_calibration(&d, "potentiometer_v", "throttle_pct", 2).unwrap();
        for j in 0..3 {
            misses[j] += usize::from(!f.coefficients[j].contains(want[j]));
        }
    }
    assert!(misses.iter().all(|m| (8..=32).contains(m)), "misses of 400: {misses:?}");
}

/// 002's motor as the eight values the file takes, in the order of [`fitted_eight`].
const TRUE_EIGHT: [(&str, f64, f64); 8] = [
    ("R", R, 0.03),
    ("L", L, 0.05),
    ("K_emf", K, 0.03),
    ("d_m", DM, 0.05),
    ("T_c", TC, 0.03),
    ("d_m reverse", DM_REV, 0.05),
    ("T_c reverse", TC_REV, 0.03),
    ("J", J, 0.03),
];

fn fitted_eight(f: &tractive::fit::dc_motor::DcMotorFit) -> [tractive::fit::stats::Estimate; 8] {
    [
        &f.armature_resistance_ohm,
        &f.armature_inductance_h,
        &f.flux_constant_v_s_per_rad,
        &f.friction.viscous_nm_s_per_rad,
        &f.friction.coulomb_torque_nm,
        &f.friction.reverse_viscous_nm_s_per_rad,
        &f.friction.reverse_coulomb_torque_nm,
        &f.rotor_inertia_kgm2,
    ]
    .map(|s| s.as_ref().unwrap().estimate)
}

#[test]
fn forty_independent_draws_recover_002s_motor_within_tolerance_with_honest_intervals() {
    // One draw passing could be luck: every one of 40 draws (fresh noise on every record) must
    // land within the acceptance tolerance, and each 95 % interval must contain the true value in
    // at least 80 % of them (an honest interval misses ≈ 2 of 40; P(≥ 9 misses) ≈ 1e-3). Before
    // the constants' uncertainty was carried into J, the coast-down's interval missed 27 of 40,
    // and the current-step J alone was outside 3 % in 21 of 40 (T_c's error, amplified by the
    // small K·i − T_c, is in it): the file now takes the most precise J.
    let read = |text: String, name: &str| TestData::from_csv_str(&text, name).unwrap();
    let draws = 40;
    let mut outside = [0; 8];
    let mut missed = [0; 8];
    for d in 0..draws {
        let s = 1000 + 10 * d;
        let tests = DcMotorTests {
            locked_rotor: Some(read(locked_rotor(s + 1), "locked.csv")),
            back_emf: Some(read(back_emf(s + 2), "emf.csv")),
            steady_state: Some(read(steady_states(s + 3), "steady.csv")),
            current_step: Some(read(current_step(s + 4), "istep.csv")),
            step: Some(read(voltage_step(5.0, s + 5), "vstep.csv")),
            ..DcMotorTests::default()
        };
        let f = fit_dc_motor(&tests, &Given::default(), &DcMotorOptions::default()).unwrap();
        for (k, (e, (_, want, frac))) in fitted_eight(&f).iter().zip(TRUE_EIGHT).enumerate() {
            outside[k] += usize::from((e.value - want).abs() > frac * want);
            missed[k] += usize::from(!e.contains(want));
        }
    }
    for (k, (name, _, frac)) in TRUE_EIGHT.iter().enumerate() {
        assert_eq!(outside[k], 0, "{name}: outside {:.0} % in {} of {draws} draws", frac * 100.0, outside[k]);
        assert!(
            missed[k] <= 8,
            "{name}: the 95 % interval missed the true value in {} of {draws} draws",
            missed[k]
        );
    }
}
