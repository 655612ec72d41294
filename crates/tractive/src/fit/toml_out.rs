//! Fitted values as vehicle-file TOML: a `[motor]` section in exactly the keys of
//! `model = "permanent_magnet_dc"` (`docs/machines-dc.md`), a `[road_load]` of
//! `model = "coast_down"`, a `[motor.flux]` table, or a `[calibration]` — each value followed by a
//! comment with its standard error, its 95 % interval and the data it came from. The text loads
//! unchanged wherever that section is read (`tractive bench`, `run`, `rig`).

use std::fmt::Write;

use super::calibration::CalibrationFit;
use super::coast_down::CoastDownFit;
use super::dc_motor::{DcMotorFit, Sourced};
use super::error::FitError;
use super::flux::FluxFit;
use super::stats::Estimate;

/// `17 significant digits`: the value round-trips exactly.
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn comment(e: &Estimate, source: &str) -> String {
    if e.dof == 0 {
        format!("given ({source})")
    } else {
        format!(
            "± {:.3e} (95 % CI {:.6e} … {:.6e}, {} dof); {source}",
            e.std_error, e.ci95[0], e.ci95[1], e.dof
        )
    }
}

fn line(out: &mut String, key: &str, s: &Sourced) {
    let _ = writeln!(out, "{key} = {}  # {}", num(s.estimate.value), comment(&s.estimate, &s.source));
}

fn required<'a>(s: &'a Option<Sourced>, key: &str) -> Result<&'a Sourced, FitError> {
    s.as_ref().ok_or_else(|| {
        FitError::invalid(
            key,
            f64::NAN,
            "neither measured nor given; a [motor] section needs every key (give its test or the value)",
        )
    })
}

/// The `[motor]` section (`model = "permanent_magnet_dc"`) of a fitted DC motor. `table` is the
/// table name (`motor`); every key must be known.
pub fn motor_section(f: &DcMotorFit, table: &str, header: &str) -> Result<String, FitError> {
    let r = required(&f.armature_resistance_ohm, "motor.armature_resistance_ohm")?;
    let l = required(&f.armature_inductance_h, "motor.armature_inductance_h")?;
    let k = required(&f.flux_constant_v_s_per_rad, "motor.flux_constant_v_s_per_rad")?;
    let j = required(&f.rotor_inertia_kgm2, "motor.rotor_inertia_kgm2")?;
    let tc = required(&f.friction.coulomb_torque_nm, "motor.friction.coulomb_torque_nm")?;
    let dm = required(&f.friction.viscous_nm_s_per_rad, "motor.friction.viscous_nm_s_per_rad")?;
    let mut out = String::new();
    for h in header.lines() {
        let _ = writeln!(out, "# {h}");
    }
    let _ = writeln!(out, "[{table}]");
    let _ =
        writeln!(out, "model = \"permanent_magnet_dc\"  # 002 eq. 9–10: U = L·di/dt + R·i + K·ω, T = K·i");
    line(&mut out, "rotor_inertia_kgm2", j);
    for other in f.inertia_estimates.iter().skip(1) {
        let _ = writeln!(
            out,
            "# also: rotor_inertia_kgm2 = {}  # {}",
            num(other.estimate.value),
            comment(&other.estimate, &other.source)
        );
    }
    line(&mut out, "armature_resistance_ohm", r);
    line(&mut out, "armature_inductance_h", l);
    line(&mut out, "flux_constant_v_s_per_rad", k);
    let _ = writeln!(
        out,
        "\n[{table}.friction]  # T_f = T_c·tanh(ω/ω_s) + d_m·ω, per direction (002 eq. 14, Table 2)"
    );
    line(&mut out, "coulomb_torque_nm", tc);
    line(&mut out, "viscous_nm_s_per_rad", dm);
    // The reverse pair goes in together or not at all (the file format's rule).
    if let (Some(rc), Some(rv)) =
        (&f.friction.reverse_coulomb_torque_nm, &f.friction.reverse_viscous_nm_s_per_rad)
    {
        line(&mut out, "reverse_coulomb_torque_nm", rc);
        line(&mut out, "reverse_viscous_nm_s_per_rad", rv);
    }
    Ok(out)
}

/// The `[road_load]` section (`model = "coast_down"`) of a coast-down fit.
pub fn road_load_section(f: &CoastDownFit, header: &str) -> String {
    let mut out = String::new();
    for h in header.lines() {
        let _ = writeln!(out, "# {h}");
    }
    let _ = writeln!(out, "[road_load]");
    let _ = writeln!(out, "model = \"coast_down\"  # F = f0 + f1·v + f2·v², m_e·dv/dt = −F while coasting");
    let src = format!(
        "simulated coast-down fitted by Levenberg-Marquardt, {} samples, RMS residual {:.3e} m/s",
        f.samples, f.rms_residual_mps
    );
    for (k, e) in [("f0_n", &f.f0_n), ("f1_n_per_mps", &f.f1_n_per_mps), ("f2_n_per_mps2", &f.f2_n_per_mps2)]
    {
        let _ = writeln!(out, "{k} = {}  # {}", num(e.value), comment(e, &src));
    }
    out
}

/// The `[motor.flux]` table (`model = "polynomial"` or `"table"`) of a flux fit.
pub fn flux_section(f: &FluxFit, table: &str, polynomial: bool, header: &str) -> String {
    let mut out = String::new();
    for h in header.lines() {
        let _ = writeln!(out, "# {h}");
    }
    let _ = writeln!(out, "[{table}]");
    if polynomial {
        let _ = writeln!(
            out,
            "model = \"polynomial\"  # K = c₁·I_f + c₂·I_f² + …, held beyond max_field_current_a"
        );
        let cs: Vec<String> = f.coefficients_v_s_per_rad.iter().map(|c| num(c.value)).collect();
        let _ = writeln!(out, "coefficients_v_s_per_rad = [{}]", cs.join(", "));
        for (k, c) in f.coefficients_v_s_per_rad.iter().enumerate() {
            let _ = writeln!(out, "# c{} {}", k + 1, comment(c, "least squares on K = (V_a − R_a·I_a)/ω"));
        }
        let _ = writeln!(out, "max_field_current_a = {}", num(f.max_field_current_a));
    } else {
        let _ = writeln!(out, "model = \"table\"  # K = (V_a − R_a(I_a)·I_a)/ω per no-load run");
        let xs: Vec<String> = f.field_current_a.iter().map(|v| num(*v)).collect();
        let ys: Vec<String> = f.flux_constant_v_s_per_rad.iter().map(|v| num(*v)).collect();
        let _ = writeln!(out, "field_current_a = [{}]", xs.join(", "));
        let _ = writeln!(out, "flux_constant_v_s_per_rad = [{}]", ys.join(", "));
    }
    let _ = writeln!(
        out,
        "# power law (001 eq. 3): K = {} · I_f^{}  # K_m {}; α {}",
        num(f.power_law_coefficient_v_s_per_rad.value),
        num(f.power_law_exponent.value),
        comment(&f.power_law_coefficient_v_s_per_rad, "ln K = ln K_m + α·ln I_f"),
        comment(&f.power_law_exponent, "same fit")
    );
    out
}

/// A `[calibration]` table: `output = Σ c_k·input^k`.
pub fn calibration_section(f: &CalibrationFit, header: &str) -> String {
    let mut out = String::new();
    for h in header.lines() {
        let _ = writeln!(out, "# {h}");
    }
    let _ = writeln!(out, "[calibration]  # {} = Σ c_k·{}^k (000 eq. A-1's form)", f.output, f.input);
    let _ = writeln!(out, "input = \"{}\"", f.input);
    let _ = writeln!(out, "output = \"{}\"", f.output);
    let cs: Vec<String> = f.coefficients.iter().map(|c| num(c.value)).collect();
    let _ = writeln!(out, "coefficients = [{}]  # c0 first", cs.join(", "));
    for (k, c) in f.coefficients.iter().enumerate() {
        let _ = writeln!(out, "# c{k} {}", comment(c, "least squares"));
    }
    let _ = writeln!(out, "# {} points, residual std {:.3e}, R² {:.8}", f.points, f.residual_std, f.r2);
    out
}
