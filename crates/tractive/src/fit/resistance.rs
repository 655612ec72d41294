//! Armature resistance from a locked-rotor test (002 §4.1.2; 000 §III.A.1).
//!
//! With the rotor held, ω = 0 and the back-EMF vanishes, so on every steady segment
//! `V = R·I` (the inductive drop `L·di/dt` is zero where the current is steady). R is the least-
//! squares slope through the origin over every steady sample with current (|I| > 5 % of the
//! largest), with its 95 % interval; the steady segments are those where both V and I hold
//! (see [`super::data::steady_segments`]).
//!
//! The table form `R_a(I_a)` (000 Table 1) takes one point per steady segment (or per row when
//! the file has no `time_s` — a file of measured points), `R = V̄/Ī`, sorted by |I|, as the
//! `[motor.armature_resistance] model = "table"` keys want. Brush drop and heating make R fall
//! with current (000: 0.0602 Ω at 20.6 A to 0.02625 Ω at 160 A); a table keeps that, a single R
//! does not.

use serde::Serialize;

use super::data::{Dimension, SteadyOptions, TestData, steady_in_all};
use super::error::FitError;
use super::stats::{Estimate, through_origin};

/// A fitted resistance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResistanceFit {
    /// R, Ω.
    pub resistance_ohm: Estimate,
    /// Steady segments used.
    pub segments: usize,
    /// Samples used.
    pub samples: usize,
}

/// R = V/I on the steady segments of a locked-rotor record (`time_s`, `armature_voltage_v`,
/// `armature_current_a`).
pub fn fit_resistance(data: &TestData, steady: &SteadyOptions) -> Result<ResistanceFit, FitError> {
    data.require("time", Dimension::Time)?;
    let v = data.require("armature_voltage", Dimension::Voltage)?;
    let i = data.require("armature_current", Dimension::Current)?;
    data.need_rows(2 * steady.window + steady.min_length, "rows for steady segments")?;
    data.need_varying("armature_current", Dimension::Current, i)?;
    let imax = i.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let segments: Vec<_> = steady_in_all(&[v, i], steady)
        .into_iter()
        .filter(|r| {
            let mean = i[r.clone()].iter().sum::<f64>() / r.len() as f64;
            mean.abs() > 0.05 * imax
        })
        .collect();
    if segments.is_empty() {
        return Err(FitError::TooFewPoints {
            file: data.file.clone(),
            what: "steady segments with current (both V and I held, |I| > 5 % of its peak)".into(),
            found: 0,
            needed: 1,
        });
    }
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for r in &segments {
        xs.extend_from_slice(&i[r.clone()]);
        ys.extend_from_slice(&v[r.clone()]);
    }
    let fit = through_origin(&xs, &ys).map_err(|_| FitError::TooFewPoints {
        file: data.file.clone(),
        what: "steady samples".into(),
        found: xs.len(),
        needed: 2,
    })?;
    let r = fit.coefficients[0];
    if r.value <= 0.0 {
        return Err(FitError::NotConverged {
            file: data.file.clone(),
            routine: "resistance".into(),
            reason: format!(
                "R = {:.4e} Ω is not positive: check the signs of the voltage and current",
                r.value
            ),
        });
    }
    Ok(ResistanceFit { resistance_ohm: r, segments: segments.len(), samples: xs.len() })
}

/// `R_a(I_a)` as a table: `(|I|, R)` points sorted by current.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResistanceTable {
    /// |I_a| at each point, A, increasing.
    pub current_a: Vec<f64>,
    /// R_a there, Ω.
    pub resistance_ohm: Vec<f64>,
}

/// R_a(I_a) from a multi-current test: one point per steady segment, or per row without `time_s`.
pub fn fit_resistance_table(data: &TestData, steady: &SteadyOptions) -> Result<ResistanceTable, FitError> {
    let v = data.require("armature_voltage", Dimension::Voltage)?;
    let i = data.require("armature_current", Dimension::Current)?;
    let mut points: Vec<(f64, f64)> = if data.find("time", Dimension::Time).is_some() {
        steady_in_all(&[v, i], steady)
            .into_iter()
            .map(|r| {
                let n = r.len() as f64;
                (i[r.clone()].iter().sum::<f64>() / n, v[r].iter().sum::<f64>() / n)
            })
            .collect()
    } else {
        i.iter().copied().zip(v.iter().copied()).collect()
    };
    points.retain(|(i, _)| i.abs() > 0.0);
    if points.len() < 2 {
        return Err(FitError::TooFewPoints {
            file: data.file.clone(),
            what: "points with current for an R_a(I_a) table".into(),
            found: points.len(),
            needed: 2,
        });
    }
    points.sort_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
    if let Some(w) = points.windows(2).find(|w| w[1].0.abs() <= w[0].0.abs()) {
        return Err(FitError::invalid(
            "armature_current_a",
            w[1].0,
            "two points at the same current; a table needs distinct currents (average them first)",
        ));
    }
    Ok(ResistanceTable {
        current_a: points.iter().map(|p| p.0.abs()).collect(),
        resistance_ohm: points.iter().map(|p| (p.1 / p.0).abs()).collect(),
    })
}
