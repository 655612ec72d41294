//! The XiL bench file and 004's scaling (issue 11): the `bench-pmsm` preset against 004 Tables 1–2,
//! the flux convention, bad bench files refused by file, line, key and range.

use tractive::error::LoadError;
use tractive::xil::XilBench;

fn preset_text() -> String {
    tractive::presets::xil_bench("bench-pmsm").unwrap().toml.to_owned()
}

/// `text` with the first `from` replaced by `to`, and the 1-based line where `from` was.
fn edit(text: &str, from: &str, to: &str) -> (String, usize) {
    let at = text.find(from).unwrap_or_else(|| panic!("the text has `{from}`"));
    (text.replacen(from, to, 1), text[..at].matches('\n').count() + 1)
}

fn refused(text: &str) -> String {
    match XilBench::from_toml_str(text, "bench.toml", None) {
        Ok(_) => panic!("accepted a bad bench file"),
        Err(e) => e.to_string(),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn the_preset_holds_004s_bench() {
    let b = XilBench::load("BENCH-PMSM").unwrap();
    // 004 Table 1.
    let m = &b.motor.pmsm;
    assert_eq!(m.pole_pairs, 4);
    assert_eq!(m.stator_resistance_ohm, 0.36);
    assert_eq!(m.d_inductance_h, 0.201e-3);
    assert_eq!(m.q_inductance_h, 0.201e-3);
    assert_eq!(m.rotor_inertia_kgm2, 7.0e-6);
    // 004 Table 1's K_t per ampere of peak phase current: ψ = K_t/(1.5·p).
    assert!(rel(m.flux_linkage_wb, 0.04533 / 6.0) < 1e-12);
    // 004 Table 2 (without friction) and §3 (the bus).
    assert_eq!(b.rating.max_torque_nm, 0.279);
    assert_eq!(b.rating.max_power_w, 171.7);
    assert!(rel(b.rating.max_speed_radps, 6000.0 * std::f64::consts::PI / 30.0) < 1e-15);
    assert_eq!(b.dc_bus_voltage_v, 37.3);
    // 004 §3: the load machine is the same PMSM.
    assert_eq!(b.load.pmsm, b.motor.pmsm);
    assert!(b.coupling.stiffness_nm_per_rad > 0.0);
}

/// 004 Table 1's two constants are √(2/3) apart; the K_e reading cannot reach 004 Table 2's rated
/// point on the 37.3 V bus, and the file refuses it by the rating's key.
#[test]
fn flux_from_ke_and_kt_and_the_reading_table_2_supports() {
    let p = 4.0;
    let w_krpm = 1000.0 * std::f64::consts::PI / 30.0;
    // K_e = 4.75 V line-to-line RMS per krpm → peak phase ψ; then K_t = (3/2)·p·ψ.
    let psi_ke = (2.0f64 / 3.0).sqrt() * 4.75 / (p * w_krpm);
    assert!((psi_ke - 9.259e-3).abs() < 1e-6, "{psi_ke}");
    let kt_from_ke = 1.5 * p * psi_ke;
    assert!((kt_from_ke - 0.05555).abs() < 1e-4, "{kt_from_ke}");
    // The printed K_t is K_e in SI units (V·s/rad), not (3/2)·p·ψ_Ke.
    assert!(rel(0.04533, 4.75 / w_krpm) < 1e-3);
    assert!(rel(0.04533 / kt_from_ke, (2.0f64 / 3.0).sqrt()) < 1e-3);
    // The preset's reading: K_t per peak ampere; 279 mN·m at the current limit.
    let b = XilBench::load("bench-pmsm").unwrap();
    let kt = 1.5 * p * b.motor.pmsm.flux_linkage_wb;
    assert!(rel(kt * b.motor.pmsm.max_current_a, 0.279) < 1e-3);
    // The machine on its bus reaches Table 2's power at 6 krpm: 279 mN·m there (175.3 W ≥ 171.7 W).
    let w = b.rating.max_speed_radps;
    assert!(b.motor.machine.max_motoring_torque_nm(w) >= 171.7 / w);
    // The K_e reading of the same file is refused, by the rating's key and line.
    let (text, _) =
        edit(&preset_text(), "torque_constant_nm_per_a = 0.04533", "back_emf_line_rms_v_per_krpm = 4.75");
    let line = text.lines().position(|l| l.starts_with("max_power_w")).unwrap() + 1;
    let e = refused(&text);
    assert!(e.starts_with(&format!("bench.toml:{line}: `motor_rating.max_power_w`")), "{e}");
    assert!(e.contains("at 6000 rpm"), "{e}");
}

#[test]
fn the_fitted_friction_gives_table_2s_with_friction_column() {
    let b = XilBench::load("bench-pmsm").unwrap();
    let w_max = b.rating.max_speed_radps;
    // 004 Table 2, "with friction": 263 mN·m maximum torque (at low speed), 151.2 W at 6 krpm.
    let t_low = b.rating.torque_at_nm(1e-6) - b.friction_torque_nm(1e-6);
    assert!(rel(t_low, 0.263) < 1e-3, "{t_low}");
    let p_top = (b.rating.torque_at_nm(w_max) - b.friction_torque_nm(w_max)) * w_max;
    assert!(rel(p_top, 151.2) < 1e-3, "{p_top}");
    // 004 eq. 5 is odd in ω.
    assert_eq!(b.friction_torque_nm(-300.0), -b.friction_torque_nm(300.0));
    assert_eq!(b.friction_torque_nm(0.0), 0.0);
}

#[test]
fn bad_bench_files_name_file_line_key_and_range() {
    let t = preset_text();
    // Unknown key.
    let (text, line) = edit(&t, "stiffness_nm_per_rad = 30.0", "stiffness_nm_per_rad = 30.0\nstifness = 3.0");
    let e = refused(&text);
    assert!(e.starts_with(&format!("bench.toml:{}", line + 1)), "{e}");
    assert!(e.contains("stifness"), "{e}");
    // NaN.
    let (text, line) = edit(&t, "voltage_v = 37.3", "voltage_v = nan");
    let e = refused(&text);
    assert_eq!(e, format!("bench.toml:{line}: `dc_bus.voltage_v` is not a finite number"));
    // Negative inertia, in the load machine (its keys are named as its section).
    let from = "rotor_inertia_kgm2 = 7.0e-6             # 004 Table 1\n";
    let (text, line) = edit(&t, from, "rotor_inertia_kgm2 = -7.0e-6\n");
    let e = refused(&text);
    assert_eq!(
        e,
        format!("bench.toml:{line}: `load_motor.rotor_inertia_kgm2` = -7e-6 is out of range; allowed: >= 0")
    );
    // Out of range in the load machine's inverter.
    let from = "max_armature_current_a = 6.155          # derived: the machine's limit";
    let (text, line) = edit(&t, from, "max_armature_current_a = -1.0 # derived: the machine's limit");
    let e = refused(&text);
    assert!(
        e.starts_with(&format!("bench.toml:{line}: `load_motor_controller.max_armature_current_a` = -1")),
        "{e}"
    );
    // Missing section.
    let start = t.find("\n[coupling]").unwrap();
    let end = t.find("\n[friction]").unwrap();
    let text = format!("{}{}", &t[..start], &t[end..]);
    let e = refused(&text);
    assert!(e.starts_with("bench.toml"), "{e}");
    assert!(e.contains("coupling"), "{e}");
    // A rating above the machine's standstill torque.
    let (text, line) = edit(&t, "max_torque_nm = 0.279", "max_torque_nm = 0.4");
    let e = refused(&text);
    assert!(
        e.starts_with(&format!(
            "bench.toml:{line}: `motor_rating.max_torque_nm` = 0.4 is out of range; allowed: <= 0.279"
        )),
        "{e}"
    );
    // π3 > 1.
    let (text, line) = edit(&t, "max_power_w = 171.7", "max_power_w = 200.0");
    let e = refused(&text);
    assert!(
        e.starts_with(&format!("bench.toml:{line}: `motor_rating.max_power_w` = 200 is out of range")),
        "{e}"
    );
    assert!(e.contains("π3"), "{e}");
    // A DC machine where a PMSM belongs.
    let (text, line) = edit(&t, "model = \"pmsm\"", "model = \"constant_efficiency\"");
    let e = refused(&text);
    assert!(e.starts_with("bench.toml:"), "{e}");
    let _ = line;
    // Empty file, unknown preset.
    assert!(refused("  \n").contains("the file is empty"));
    match XilBench::load("no-such-bench") {
        Err(LoadError::Io { message, .. }) => assert!(message.contains("bench-pmsm"), "{message}"),
        other => panic!("{other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Scaling (004 §5, Table 2, Fig. 10)

use tractive::cycle::DriveCycle;
use tractive::vehicle::Vehicle;
use tractive::xil::scale::{self, ScaleFactors, bench_envelope_pi2, map_point, vehicle_envelope_pi2};

const RPM: f64 = std::f64::consts::PI / 30.0;
/// 004 Table 2, EV motor: 11.6 krpm, 270 N·m, 75 kW.
const EV: (f64, f64, f64) = (11_600.0 * RPM, 270.0, 75_000.0);
/// 004 Table 2, bench PMSM without friction: 6 krpm, 279 mN·m, 171.7 W.
const PMSM: (f64, f64, f64) = (6_000.0 * RPM, 0.279, 171.7);
/// 004 Table 2, bench PMSM with friction: 263 mN·m, 151.2 W.
const PMSM_F: (f64, f64) = (0.263, 151.2);

fn i3_and_bench() -> (Vehicle, XilBench) {
    (Vehicle::load("bmw-i3").unwrap(), XilBench::load("bench-pmsm").unwrap())
}

/// 004 §5: "τ̃_max/τ_max = 1.03 × 10⁻³ and ω̃_max/ω_max = 0.517", within ±1 %.
#[test]
fn table_2_scale_factors() {
    let (v, b) = i3_and_bench();
    let s = scale::scale(&v, &b, &[]).unwrap();
    assert!(rel(s.factors.torque_scale, 1.03e-3) < 0.01, "{}", s.factors.torque_scale);
    assert!(rel(s.factors.speed_scale, 0.517) < 0.01, "{}", s.factors.speed_scale);
    // The power of an operating point scales by both; the rated powers' ratio is another figure.
    assert!(rel(s.factors.power_scale, 1.03e-3 * 0.517) < 0.01, "{}", s.factors.power_scale);
    assert!(rel(s.factors.max_power_ratio, PMSM.2 / EV.2) < 1e-9);
    // π3 of both machines, from 004 Table 2's figures.
    assert!(rel(s.factors.vehicle_pi3, EV.2 / (EV.0 * EV.1)) < 1e-9);
    assert!(rel(s.factors.bench_pi3, PMSM.2 / (PMSM.0 * PMSM.1)) < 1e-9);
    // The with-friction column: 263 mN·m, and 151.2 W at the rated speed.
    assert!(rel(s.bench_with_friction.max_torque_nm, PMSM_F.0) < 0.01);
    assert!(rel(s.bench_with_friction.power_at_max_speed_w, PMSM_F.1) < 0.01);
    // Its largest power is at the base speed ω_b = 171.7 W/279 mN·m: 0.4 % above Table 2's 151.2 W.
    let w_b = PMSM.2 / PMSM.1;
    assert!(rel(s.bench_with_friction.max_power_speed_radps, w_b) < 1e-9);
    assert!(rel(s.bench_with_friction.max_power_w, PMSM_F.1) < 0.01);
}

/// Torque limit to the base speed π1 = π3, power limit `π2 = π3/π1` above (both machines);
/// with friction the bench's curve lies `τ_f(ω̃)/τ̃_max` lower.
#[test]
fn envelopes_in_closed_form() {
    let (v, b) = i3_and_bench();
    let (pi3_ev, pi3_b) = (EV.2 / (EV.0 * EV.1), PMSM.2 / (PMSM.0 * PMSM.1));
    for k in 0..=100 {
        let x = k as f64 / 100.0;
        let ev = if x <= pi3_ev { 1.0 } else { pi3_ev / x };
        assert!((vehicle_envelope_pi2(&v, x) - ev).abs() < 1e-9, "EV at π1 = {x}");
        let pm = if x <= pi3_b { 1.0 } else { pi3_b / x };
        assert!((bench_envelope_pi2(&b, x, false) - pm).abs() < 1e-9, "bench at π1 = {x}");
    }
    // With friction, at the two ends: Table 2's 263 mN·m over 279, and 151.2 W at ω̃_max.
    assert!((bench_envelope_pi2(&b, 1e-9, true) - PMSM_F.0 / PMSM.1).abs() < 1e-3);
    assert!((bench_envelope_pi2(&b, 1.0, true) - PMSM_F.1 / PMSM.0 / PMSM.1).abs() < 1e-3);
    // 004 §5: "a small area (at low speed and high torque) … where the curve of the surrogate
    // PMSM with friction is located below the one of the EV motor".
    assert!(bench_envelope_pi2(&b, 0.1, true) < vehicle_envelope_pi2(&v, 0.1));
    assert!(bench_envelope_pi2(&b, 0.5, true) > vehicle_envelope_pi2(&v, 0.5));
    // The sampled curves hold both base speeds.
    let e = scale::Envelopes::sample(&v, &b, 200);
    assert!(e.pi1.iter().any(|&x| (x - pi3_ev).abs() < 1e-12));
    assert!(e.pi1.iter().any(|&x| (x - pi3_b).abs() < 1e-12));
}

/// A point's overload, checked against 004's figures: the electromagnetic torque `τ̃ + τ̃_f` within
/// the rated torque (motoring, friction adds; braking, it helps).
#[test]
fn points_on_the_bench() {
    let (v, b) = i3_and_bench();
    let ev = scale::vehicle_rating(&v);
    let f = ScaleFactors::new(&ev, &b.rating);
    let w = 0.1 * EV.0;
    // Low speed, 97 % of 270 N·m: the bench with friction gives 263/279 = 94.3 %: overload.
    let p = map_point(&b, &f, &ev, w, 0.97 * EV.1);
    assert!(p.overload);
    assert!((p.pi1 - 0.1).abs() < 1e-12 && (p.pi2 - 0.97).abs() < 1e-12);
    assert!(rel(p.bench_speed_radps, 0.1 * PMSM.0) < 1e-9);
    assert!(rel(p.bench_torque_nm, 0.97 * PMSM.1) < 1e-9);
    assert!(!map_point(&b, &f, &ev, w, 0.90 * EV.1).overload);
    // Braking at 97 %: the friction takes part of it.
    assert!(!map_point(&b, &f, &ev, w, -0.97 * EV.1).overload);
    // Beyond the rated speed.
    assert!(map_point(&b, &f, &ev, 1.01 * EV.0, 0.0).overload);
}

/// 004's bench friction law (eq. 5) from Table 2's columns, computed here from the document.
fn friction_004(w: f64) -> f64 {
    let t0 = PMSM.1 - PMSM_F.0;
    let kf = ((PMSM.2 - PMSM_F.1) / PMSM.0 - t0) / PMSM.0;
    if w == 0.0 { 0.0 } else { w.signum() * (t0 + kf * w.abs()) }
}

/// Whether a vehicle operating point fits the bench, from 004's figures alone.
fn fits_004(w_ev: f64, t_ev: f64) -> bool {
    let (w, t) = (w_ev * PMSM.0 / EV.0, t_ev * PMSM.1 / EV.1);
    let limit = if w.abs() * PMSM.1 > PMSM.2 { PMSM.2 / w.abs() } else { PMSM.1 };
    w.abs() <= PMSM.0 * (1.0 + 1e-9) && (t + friction_004(w)).abs() <= limit * (1.0 + 1e-6)
}

/// Acceptance: every NEDC (and WLTC class 3b) point lies inside the scaled envelope or is listed
/// as overload; 004 §5 finds none in overload ("no point falls in that region and an important
/// margin can even be seen").
#[test]
fn every_cycle_point_is_inside_or_listed() {
    let (v, b) = i3_and_bench();
    let cycles = [DriveCycle::builtin("nedc").unwrap(), DriveCycle::builtin("wltc3b").unwrap()];
    let s = scale::scale(&v, &b, &cycles).unwrap();
    for c in &s.cycles {
        assert_eq!(c.points + 1, cycles.iter().find(|x| x.name() == c.cycle).unwrap().time_s().len());
        for p in &c.mapped {
            let listed = c.overload.iter().any(|o| o.time_s == p.time_s);
            assert!(fits_004(p.motor_speed_radps, p.motor_torque_nm) != listed, "{}: {p:?}", c.cycle);
        }
        assert_eq!(c.points_outside_envelope, 0, "{}", c.cycle);
        assert_eq!(c.points_outside_envelope_fraction, 0.0);
        assert!(c.min_margin_pi2 > 0.3, "{}: margin {}", c.cycle, c.min_margin_pi2);
        assert!(c.max_pi2 > 0.05 && c.min_pi2 < -0.05, "{c:?}");
    }
    assert_eq!(s.points_outside_envelope_fraction, 0.0);
}

/// A launch harder than the bench can follow: the overload steps are listed, with their share of
/// the points and of the time.
#[test]
fn overload_is_listed_with_its_share_of_points_and_time() {
    let (v, b) = i3_and_bench();
    // 0 → 40 km/h in 2 s (5.6 m/s², beyond the i3's 270 N·m at low speed), then cruise.
    let t: Vec<f64> = (0..=20).map(|k| 0.5 * f64::from(k)).collect();
    let speed: Vec<f64> = t.iter().map(|&t| (40.0 / 3.6) * (t / 2.0).min(1.0)).collect();
    let cycle = DriveCycle::flat("launch", t, speed).unwrap();
    let s = scale::scale(&v, &b, &[cycle]).unwrap();
    let c = &s.cycles[0];
    assert_eq!(c.points, 20);
    let expected: Vec<f64> = c
        .mapped
        .iter()
        .filter(|p| !fits_004(p.motor_speed_radps, p.motor_torque_nm))
        .map(|p| p.time_s)
        .collect();
    assert_eq!(expected, vec![0.5, 1.0, 1.5, 2.0], "{:?}", c.mapped);
    assert_eq!(c.overload.iter().map(|p| p.time_s).collect::<Vec<_>>(), expected);
    assert!(c.overload.iter().all(|p| p.pi2 > PMSM_F.0 / PMSM.1 && p.overload));
    assert!((c.points_outside_envelope_fraction - 4.0 / 20.0).abs() < 1e-12);
    assert!((c.time_outside_envelope_s - 2.0).abs() < 1e-12);
    assert!((c.time_outside_envelope_fraction - 2.0 / 10.0).abs() < 1e-12);
    assert!(c.min_margin_pi2 < 0.0);
}
