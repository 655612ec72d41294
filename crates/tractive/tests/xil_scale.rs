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
