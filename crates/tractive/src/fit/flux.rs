//! The separately excited machine's flux constant K(I_f) from no-load runs (000 §III.A, Table 2).
//!
//! At no load and steady speed the armature voltage balances the resistive drop and the back-EMF,
//! `V_a = R_a(I_a)·I_a + K(I_f)·ω` (000 eq. 5–6), so every run gives one point
//! `K = (V_a − R_a(I_a)·I_a)/ω` at its field current. Three forms, each as the
//! `[motor.flux]` keys want it:
//! - a table `(I_f, K)` sorted by field current, starting at (0, 0) (no residual flux);
//! - a polynomial `K = c₁·I_f + c₂·I_f² + …` with no constant term (000 eq. 2's form, whose
//!   printed signs are wrong — it is negative for every positive I_f; the fit replaces it), held
//!   beyond the largest measured I_f;
//! - a power law `K = K_m·I_f^α` (001 eq. 3), fitted as a line in `(ln I_f, ln K)`.

use serde::Serialize;

use super::data::{Dimension, TestData};
use super::error::FitError;
use super::stats::{Estimate, least_squares, polynomial};
use crate::table::Table1;

/// R_a as the flux fit uses it.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmatureResistance {
    /// One value, Ω.
    Constant(f64),
    /// R_a(|I_a|), Ω, linear between points and clamped (000 Table 1).
    Table(Table1),
}

impl ArmatureResistance {
    /// R_a at current `i` (A), Ω.
    pub fn at(&self, i: f64) -> f64 {
        match self {
            Self::Constant(r) => *r,
            Self::Table(t) => t.eval(i.abs()),
        }
    }
}

/// The fitted K(I_f).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FluxFit {
    /// Table breakpoints I_f, A, from 0.
    pub field_current_a: Vec<f64>,
    /// K at those currents, V·s/rad, from 0.
    pub flux_constant_v_s_per_rad: Vec<f64>,
    /// Polynomial `[c₁, c₂, …]`, V·s/rad per A^k.
    pub coefficients_v_s_per_rad: Vec<Estimate>,
    /// Largest field current measured, A (the polynomial's `max_field_current_a`).
    pub max_field_current_a: f64,
    /// Power law K_m, V·s/rad per A^α.
    pub power_law_coefficient_v_s_per_rad: Estimate,
    /// Power law α.
    pub power_law_exponent: Estimate,
}

/// Fits K(I_f) to no-load runs (`armature_voltage_v`, `armature_current_a`, `field_current_a`,
/// `speed_rpm`|`speed_radps`, one row per run) with a polynomial of `degree` terms (1 to 5).
pub fn fit_flux(data: &TestData, ra: &ArmatureResistance, degree: usize) -> Result<FluxFit, FitError> {
    if !(1..=5).contains(&degree) {
        return Err(FitError::invalid("degree", degree as f64, "a flux polynomial has 1 to 5 terms"));
    }
    let v = data.require("armature_voltage", Dimension::Voltage)?;
    let i = data.require("armature_current", Dimension::Current)?;
    let f = data.require("field_current", Dimension::Current)?;
    let w = data.require("speed", Dimension::AngularSpeed)?;
    data.need_rows(degree + 2, "no-load runs")?;
    data.need_varying("field_current", Dimension::Current, f)?;
    let mut pts: Vec<(f64, f64)> = Vec::with_capacity(v.len());
    for k in 0..v.len() {
        if w[k].abs() <= 0.0 || f[k] <= 0.0 {
            return Err(FitError::invalid(
                "speed, field_current",
                w[k],
                format!("run {} has no speed or no positive field current; K = E/ω needs both", k + 1),
            ));
        }
        pts.push((f[k], (v[k] - ra.at(i[k]) * i[k]) / w[k]));
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    if let Some(p) = pts.iter().find(|p| p.1 <= 0.0) {
        return Err(FitError::NotConverged {
            file: data.file.clone(),
            routine: "flux".into(),
            reason: format!("K = {:.4e} ≤ 0 at I_f = {} A: the resistive drop exceeds the voltage", p.1, p.0),
        });
    }
    let powers: Vec<i32> = (1..=degree as i32).collect();
    let poly = polynomial(&x, &y, &powers).map_err(|e| FitError::NotConverged {
        file: data.file.clone(),
        routine: "flux polynomial".into(),
        reason: format!("{e:?}"),
    })?;
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let pl = least_squares(&[vec![1.0; lx.len()], lx], &ly).map_err(|e| FitError::NotConverged {
        file: data.file.clone(),
        routine: "flux power law".into(),
        reason: format!("{e:?}"),
    })?;
    let mut table_x = vec![0.0];
    let mut table_y = vec![0.0];
    for (a, b) in pts {
        if a <= table_x[table_x.len() - 1] {
            // Two runs at one field current: keep their mean.
            let n = table_y.len() - 1;
            table_y[n] = 0.5 * (table_y[n] + b);
        } else {
            table_x.push(a);
            table_y.push(b);
        }
    }
    Ok(FluxFit {
        max_field_current_a: x[x.len() - 1],
        field_current_a: table_x,
        flux_constant_v_s_per_rad: table_y,
        coefficients_v_s_per_rad: poly.coefficients,
        power_law_coefficient_v_s_per_rad: pl.coefficients[0].map(f64::exp),
        power_law_exponent: pl.coefficients[1],
    })
}
