//! Coulomb + viscous friction from steady-state points, per direction (002 §3.3.3, §4.1.4,
//! eq. 14–15, Table 2).
//!
//! At a steady speed the motor torque balances the friction: `K_T·I = T_c + d_m·ω` for ω > 0 and
//! `K_T·I = −(T_c' + d_m'·|ω|)` for ω < 0. A straight line through the points of each direction
//! gives `d_m` (slope) and `T_c` (intercept), with 95 % intervals. When the file has no
//! current column, the current is inferred from the voltage as 002 does it,
//! `I = (V − K_emf·ω)/R` (eq. 9 at steady state), which needs R and K from the earlier tests.
//! The points are one per row: the steady speed and its current (or voltage).

use serde::Serialize;

use super::data::{Dimension, TestData};
use super::error::FitError;
use super::stats::{Estimate, line};

/// Friction of one direction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DirectionFit {
    /// T_c, N·m (≥ 0 when physical).
    pub coulomb_torque_nm: Estimate,
    /// d_m, N·m·s/rad.
    pub viscous_nm_s_per_rad: Estimate,
    /// Points used.
    pub points: usize,
}

/// Friction in both directions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrictionFit {
    /// ω > 0.
    pub forward: DirectionFit,
    /// ω < 0, when the file has at least three such points.
    pub reverse: Option<DirectionFit>,
}

/// What the friction fit needs besides the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionInputs {
    /// K_T = K_emf, V·s/rad.
    pub flux_constant_v_s_per_rad: f64,
    /// R, Ω: only used when the file has no current column.
    pub armature_resistance_ohm: Option<f64>,
}

/// Fits `T_c`, `d_m` per direction from steady points (`speed_radps` or `speed_rpm`, and
/// `armature_current_a` or `armature_voltage_v`).
pub fn fit_friction(data: &TestData, inputs: &FrictionInputs) -> Result<FrictionFit, FitError> {
    let k = inputs.flux_constant_v_s_per_rad;
    if !(k.is_finite() && k > 0.0) {
        return Err(FitError::invalid("flux_constant_v_s_per_rad", k, "must be > 0"));
    }
    let w = data.require("speed", Dimension::AngularSpeed)?;
    let torque: Vec<f64> = match data.find("armature_current", Dimension::Current) {
        Some(i) => i.iter().map(|i| k * i).collect(),
        None => {
            let v = data.require("armature_voltage", Dimension::Voltage).map_err(|_| {
                FitError::MissingColumn {
                    file: data.file.clone(),
                    quantity: "armature current (or voltage)".into(),
                    expected: "armature_current_a or armature_voltage_v".into(),
                    available: data.columns.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(","),
                }
            })?;
            let Some(r) = inputs.armature_resistance_ohm else {
                return Err(FitError::invalid(
                    "armature_resistance_ohm",
                    f64::NAN,
                    "needed to infer the current from the voltage (the file has no armature_current_a)",
                ));
            };
            v.iter().zip(w).map(|(v, w)| k * (v - k * w) / r).collect()
        }
    };
    data.need_varying("speed", Dimension::AngularSpeed, w)?;
    let direction = |sign: f64| -> Result<Option<DirectionFit>, FitError> {
        let (x, y): (Vec<f64>, Vec<f64>) =
            w.iter().zip(&torque).filter(|(w, _)| **w * sign > 0.0).map(|(w, t)| (w.abs(), t * sign)).unzip();
        if x.len() < 3 {
            return Ok(None);
        }
        let f = line(&x, &y).map_err(|_| FitError::ConstantSignal {
            file: data.file.clone(),
            column: data.name_of("speed", Dimension::AngularSpeed),
            value: x[0],
        })?;
        Ok(Some(DirectionFit {
            coulomb_torque_nm: f.coefficients[0],
            viscous_nm_s_per_rad: f.coefficients[1],
            points: x.len(),
        }))
    };
    let forward = direction(1.0)?.ok_or_else(|| FitError::TooFewPoints {
        file: data.file.clone(),
        what: "steady points at positive speed".into(),
        found: w.iter().filter(|w| **w > 0.0).count(),
        needed: 3,
    })?;
    Ok(FrictionFit { forward, reverse: direction(-1.0)? })
}
