//! Rotor (and rig) inertia, three ways.
//!
//! 1. **Voltage-step response** (002 §3.3.4, §4.1.5, eq. 16–18, 25): the speed after a voltage
//!    step is fitted by `f(t) = K·(1 − e^{−(t − t₀ − δ)/τ})` (eq. 25, with a small lag δ fitted
//!    too and the first `5·L/R` after the step left out, so that the electrical pole of eq. 16
//!    does not bias τ). Then `J = τ·(d_m·R + K_T·K_emf)/R` (eq. 18) when L is neglected; with L
//!    given, J is the value that puts the slow root of eq. 16's denominator at `−1/τ`:
//!    `J = τ·(c − d_m·L/τ)/(R − L/τ)`, `c = d_m·R + K_T·K_emf` (eq. 18 as L → 0). Coulomb friction
//!    shifts the final speed, not τ.
//! 2. **Initial acceleration of a current step** (002 eq. 26): at ω = 0 only the motor torque,
//!    the Coulomb friction and the inertia act, `J = (K_T·i − T_c)/acc`. acc is the slope at the
//!    step of a quadratic fitted to ω(t) over the first part of the run (the quadratic term
//!    absorbs the viscous torque's growing share), i the mean current there.
//! 3. **Coast-down** (000 §III.A.1, eq. 3): unpowered, `J·dω/dt = −T_c − b·ω`, so
//!    `ω(t) = (ω₀ + T_c/b)·e^{−t/τ} − T_c/b` with `τ = J/b`; 000 neglects T_c
//!    (`V = v₀·e^{−(b/J)t}`, eq. 3, reading the open-circuit armature voltage as the speed).
//!    ω₀ and τ are fitted over the samples above 2 % of the initial speed, and `J = b·τ`.
//!
//! The standard error of J carries that of the fitted time constant or acceleration; the other
//! parameters are taken as given (their own intervals are in their fits).

use serde::Serialize;

use super::data::{Dimension, TestData};
use super::error::FitError;
use super::optimize::minimise;
use super::stats::{Estimate, polynomial};

/// The motor parameters an inertia fit needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorConstants {
    /// R, Ω.
    pub armature_resistance_ohm: f64,
    /// L, H (0 to neglect it, as eq. 18 does).
    pub armature_inductance_h: f64,
    /// K_T = K_emf, V·s/rad.
    pub flux_constant_v_s_per_rad: f64,
    /// T_c, N·m.
    pub coulomb_torque_nm: f64,
    /// d_m, N·m·s/rad.
    pub viscous_nm_s_per_rad: f64,
}

/// An inertia fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InertiaFit {
    /// J, kg·m².
    pub rotor_inertia_kgm2: Estimate,
    /// Method: `voltage_step` (eq. 18), `current_step` (eq. 26) or `coast_down` (000 eq. 3).
    pub method: &'static str,
    /// τ (voltage step, coast-down), s, or the initial acceleration (current step), rad/s².
    pub intermediate: Estimate,
    /// Samples used.
    pub samples: usize,
}

fn not_converged(data: &TestData, routine: &str, reason: impl Into<String>) -> FitError {
    FitError::NotConverged { file: data.file.clone(), routine: routine.into(), reason: reason.into() }
}

/// The first sample where `x` exceeds half its largest magnitude (the step), if any.
fn step_index(x: &[f64]) -> Option<usize> {
    let peak = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    x.iter().position(|v| v.abs() > 0.5 * peak)
}

fn check(m: &MotorConstants) -> Result<(), FitError> {
    super::error::within("armature_resistance_ohm", m.armature_resistance_ohm, 1e-9, 1e6)?;
    super::error::within("armature_inductance_h", m.armature_inductance_h, 0.0, 1e3)?;
    super::error::within("flux_constant_v_s_per_rad", m.flux_constant_v_s_per_rad, 1e-9, 1e3)?;
    super::error::within("friction.coulomb_torque_nm", m.coulomb_torque_nm, 0.0, 1e5)?;
    super::error::within("friction.viscous_nm_s_per_rad", m.viscous_nm_s_per_rad, 0.0, 1e5)?;
    Ok(())
}

/// J from a voltage-step response (`time_s`, `speed_radps`|`speed_rpm`, optional
/// `armature_voltage_v` to locate the step; without it the step is at the first row).
pub fn inertia_from_voltage_step(data: &TestData, m: &MotorConstants) -> Result<InertiaFit, FitError> {
    check(m)?;
    let t = data.require("time", Dimension::Time)?;
    let w = data.require("speed", Dimension::AngularSpeed)?;
    data.need_rows(10, "samples of the step response")?;
    data.need_varying("speed", Dimension::AngularSpeed, w)?;
    let k0 = data.find("armature_voltage", Dimension::Voltage).and_then(step_index).unwrap_or(0);
    let t0 = t[k0];
    let skip = 5.0 * m.armature_inductance_h / m.armature_resistance_ohm;
    let idx: Vec<usize> = (k0..t.len()).filter(|&k| t[k] - t0 >= skip).collect();
    if idx.len() < 10 {
        return Err(FitError::TooFewPoints {
            file: data.file.clone(),
            what: "samples after the step (and 5·L/R)".into(),
            found: idx.len(),
            needed: 10,
        });
    }
    let tail = &w[w.len() - (w.len() / 10).max(1)..];
    let k_guess = tail.iter().sum::<f64>() / tail.len() as f64;
    let tau_guess = idx
        .iter()
        .find(|&&k| w[k].abs() >= 0.632 * k_guess.abs())
        .map_or(0.2 * (t[t.len() - 1] - t0), |&k| (t[k] - t0).max(1e-6));
    let fit = minimise(
        |p, r| {
            for (r, &k) in r.iter_mut().zip(&idx) {
                *r = p[0] * (1.0 - (-(t[k] - t0 - p[2]) / p[1]).exp()) - w[k];
            }
            p[1] > 0.0
        },
        &[k_guess, tau_guess, 0.0],
        idx.len(),
    )
    .map_err(|e| not_converged(data, "voltage-step inertia", e.0))?;
    let tau = fit.params[1];
    let c = m.viscous_nm_s_per_rad * m.armature_resistance_ohm + m.flux_constant_v_s_per_rad.powi(2);
    let (r, l, d) = (m.armature_resistance_ohm, m.armature_inductance_h, m.viscous_nm_s_per_rad);
    let j_of = |tau: f64| tau * (c - d * l / tau) / (r - l / tau);
    if r - l / tau.value <= 0.0 {
        return Err(not_converged(
            data,
            "voltage-step inertia",
            format!("τ = {:.4e} s is not slower than the electrical L/R = {:.4e} s", tau.value, l / r),
        ));
    }
    Ok(InertiaFit {
        rotor_inertia_kgm2: tau.map(j_of),
        method: "voltage_step",
        intermediate: tau,
        samples: idx.len(),
    })
}

/// How much of a current-step run the initial-acceleration fit uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentStepOptions {
    /// The window after the step ends when the speed reaches this fraction of its largest value.
    pub speed_fraction: f64,
}

impl Default for CurrentStepOptions {
    fn default() -> Self {
        Self { speed_fraction: 0.3 }
    }
}

/// J from the initial acceleration of a current step (`time_s`, `armature_current_a`,
/// `speed_radps`|`speed_rpm`), 002 eq. 26.
pub fn inertia_from_current_step(
    data: &TestData,
    m: &MotorConstants,
    opts: &CurrentStepOptions,
) -> Result<InertiaFit, FitError> {
    check(m)?;
    super::error::within("speed_fraction", opts.speed_fraction, 0.01, 1.0)?;
    let t = data.require("time", Dimension::Time)?;
    let i = data.require("armature_current", Dimension::Current)?;
    let w = data.require("speed", Dimension::AngularSpeed)?;
    data.need_rows(10, "samples of the current step")?;
    data.need_varying("speed", Dimension::AngularSpeed, w)?;
    data.need_varying("armature_current", Dimension::Current, i)?;
    let k0 = step_index(i).unwrap_or(0);
    let wmax = w.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let end = (k0..w.len()).find(|&k| w[k].abs() > opts.speed_fraction * wmax).unwrap_or(w.len());
    if end - k0 < 8 {
        return Err(FitError::TooFewPoints {
            file: data.file.clone(),
            what: "samples between the current step and the end of the initial-acceleration window".into(),
            found: end - k0,
            needed: 8,
        });
    }
    let x: Vec<f64> = t[k0..end].iter().map(|v| v - t[k0]).collect();
    let fit = polynomial(&x, &w[k0..end], &[0, 1, 2])
        .map_err(|e| not_converged(data, "current-step inertia", format!("{e:?}")))?;
    let acc = fit.coefficients[1];
    let i_mean = i[k0..end].iter().sum::<f64>() / (end - k0) as f64;
    let drive = m.flux_constant_v_s_per_rad * i_mean.abs() - m.coulomb_torque_nm;
    if drive <= 0.0 || acc.value.abs() <= 0.0 {
        return Err(not_converged(
            data,
            "current-step inertia",
            format!("K_T·i − T_c = {drive:.4e} N·m: the step does not overcome the Coulomb friction"),
        ));
    }
    Ok(InertiaFit {
        rotor_inertia_kgm2: acc.map(|a| drive / a.abs()),
        method: "current_step",
        intermediate: acc,
        samples: end - k0,
    })
}

/// J from an unpowered coast-down (`time_s` and `speed_radps`|`speed_rpm`, or the open-circuit
/// `armature_voltage_v` divided by K), 000 eq. 3 with the Coulomb term.
pub fn inertia_from_coast_down(data: &TestData, m: &MotorConstants) -> Result<InertiaFit, FitError> {
    check(m)?;
    let b = m.viscous_nm_s_per_rad;
    if b <= 0.0 {
        return Err(FitError::invalid(
            "friction.viscous_nm_s_per_rad",
            b,
            "a coast-down gives J = b·τ: b must be > 0",
        ));
    }
    let t = data.require("time", Dimension::Time)?;
    let w: Vec<f64> = match data.find("speed", Dimension::AngularSpeed) {
        Some(w) => w.to_vec(),
        None => data
            .require("armature_voltage", Dimension::Voltage)
            .map_err(|_| FitError::MissingColumn {
                file: data.file.clone(),
                quantity: "speed (or open-circuit armature voltage)".into(),
                expected: "speed_radps, speed_rpm or armature_voltage_v".into(),
                available: data.columns.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(","),
            })?
            .iter()
            .map(|v| v / m.flux_constant_v_s_per_rad)
            .collect(),
    };
    data.need_rows(10, "samples of the coast-down")?;
    data.need_varying("speed", Dimension::AngularSpeed, &w)?;
    let w0 = w[0];
    let idx: Vec<usize> = (0..w.len()).filter(|&k| w[k].abs() > 0.02 * w0.abs()).collect();
    if idx.len() < 10 {
        return Err(FitError::TooFewPoints {
            file: data.file.clone(),
            what: "coast-down samples above 2 % of the initial speed".into(),
            found: idx.len(),
            needed: 10,
        });
    }
    let s = w0.signum();
    let off = m.coulomb_torque_nm / b;
    let tau_guess = idx
        .iter()
        .find(|&&k| w[k].abs() < 0.368 * w0.abs())
        .map_or(t[t.len() - 1] - t[0], |&k| (t[k] - t[0]).max(1e-6));
    let fit = minimise(
        |p, r| {
            for (r, &k) in r.iter_mut().zip(&idx) {
                *r = s * ((p[0] + off) * (-(t[k] - t[0]) / p[1]).exp() - off) - w[k];
            }
            p[1] > 0.0
        },
        &[w0.abs(), tau_guess],
        idx.len(),
    )
    .map_err(|e| not_converged(data, "coast-down inertia", e.0))?;
    let tau = fit.params[1];
    Ok(InertiaFit {
        rotor_inertia_kgm2: tau.map(|tau| b * tau),
        method: "coast_down",
        intermediate: tau,
        samples: idx.len(),
    })
}
