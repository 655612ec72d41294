//! Back-EMF constant from (ω, V) pairs at zero armature current (002 §4.1.3).
//!
//! With no current the terminal voltage is the back-EMF alone, `V = K_emf·ω` (002 eq. 9 with
//! i = 0), so K_emf is the least-squares slope through the origin, `Σωv/Σω²`, with its 95 %
//! interval from Student's t (002 fits `f(x) = K_emf·x` in MATLAB: 0.1286, CI 0.1284–0.1288).
//! K_T = K_emf in SI units (002 §3.3), the one `flux_constant_v_s_per_rad` of the machine file.

use serde::Serialize;

use super::data::{Dimension, TestData};
use super::error::FitError;
use super::stats::{Estimate, through_origin};

/// A fitted back-EMF constant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BackEmfFit {
    /// K_emf, V·s/rad.
    pub flux_constant_v_s_per_rad: Estimate,
    /// Points used.
    pub points: usize,
    /// R² of the fit.
    pub r2: f64,
}

/// K_emf from a file with `speed_radps` (or `speed_rpm`) and `armature_voltage_v`.
pub fn fit_back_emf(data: &TestData) -> Result<BackEmfFit, FitError> {
    let w = data.require("speed", Dimension::AngularSpeed)?;
    let v = data.require("armature_voltage", Dimension::Voltage)?;
    data.need_rows(3, "(speed, voltage) pairs")?;
    data.need_varying("speed", Dimension::AngularSpeed, w)?;
    let fit = through_origin(w, v).map_err(|_| FitError::TooFewPoints {
        file: data.file.clone(),
        what: "(speed, voltage) pairs".into(),
        found: w.len(),
        needed: 3,
    })?;
    let k = fit.coefficients[0];
    if k.value <= 0.0 {
        return Err(FitError::NotConverged {
            file: data.file.clone(),
            routine: "back-EMF".into(),
            reason: format!("K_emf = {:.4e} is not positive: voltage and speed have opposite signs", k.value),
        });
    }
    Ok(BackEmfFit { flux_constant_v_s_per_rad: k, points: fit.points, r2: fit.r2 })
}
