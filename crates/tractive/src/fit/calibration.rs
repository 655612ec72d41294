//! Polynomial sensor calibration (000 Appendix A, eq. A-1: throttle % from the potentiometer
//! voltage, `Y = 4.324469·X² + 25.015076·X − 2.218747`).
//!
//! `Y = c₀ + c₁·X + … + c_n·X^n` by linear least squares (SVD, columns scaled), with a 95 %
//! interval per coefficient. The two columns are named by the user (`potentiometer_v`,
//! `throttle_pct`); any known unit suffix is accepted and read in SI.

use serde::Serialize;

use super::data::TestData;
use super::error::FitError;
use super::stats::{Estimate, polynomial};

/// A fitted calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationFit {
    /// The input column (`potentiometer_v`).
    pub input: String,
    /// The output column (`throttle_pct`).
    pub output: String,
    /// `[c₀, c₁, …]`, constant first.
    pub coefficients: Vec<Estimate>,
    /// Residual standard deviation, output units.
    pub residual_std: f64,
    /// R².
    pub r2: f64,
    /// Points used.
    pub points: usize,
}

fn column<'a>(data: &'a TestData, name: &str) -> Result<&'a [f64], FitError> {
    data.columns.iter().find(|c| c.name == name).map(|c| c.values.as_slice()).ok_or_else(|| {
        FitError::MissingColumn {
            file: data.file.clone(),
            quantity: name.replace('_', " "),
            expected: name.to_owned(),
            available: data.columns.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(","),
        }
    })
}

/// Fits `output = Σ c_k·input^k`, `k = 0..=degree` (degree 1 to 6).
pub fn fit_calibration(
    data: &TestData,
    input: &str,
    output: &str,
    degree: usize,
) -> Result<CalibrationFit, FitError> {
    if !(1..=6).contains(&degree) {
        return Err(FitError::invalid("degree", degree as f64, "allowed 1 to 6"));
    }
    let x = column(data, input)?;
    let y = column(data, output)?;
    data.need_rows(degree + 2, "calibration points")?;
    let dim = data.columns.iter().find(|c| c.name == input).map(|c| c.dimension);
    if let Some(d) = dim {
        let q = input.rsplit_once('_').map_or(input, |p| p.0);
        data.need_varying(q, d, x)?;
    }
    let powers: Vec<i32> = (0..=degree as i32).collect();
    let f = polynomial(x, y, &powers).map_err(|e| FitError::NotConverged {
        file: data.file.clone(),
        routine: "calibration".into(),
        reason: format!("{e:?}: the input needs at least {} distinct values", degree + 1),
    })?;
    Ok(CalibrationFit {
        input: input.to_owned(),
        output: output.to_owned(),
        coefficients: f.coefficients,
        residual_std: f.residual_std,
        r2: f.r2,
        points: f.points,
    })
}
