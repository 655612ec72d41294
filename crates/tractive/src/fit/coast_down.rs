//! Road-load coefficients from a vehicle coast-down speed trace (the `[road_load]
//! model = "coast_down"` form, `F = f0 + f1·v + f2·v²`; 004's `F_r = ½ρC_xSv² + Mg(a + b·v)` is
//! the same polynomial).
//!
//! Coasting in neutral on a flat road with no wind, `m_e·dv/dt = −(f0 + f1·v + f2·v²)` with m_e
//! the equivalent (rotating-inclusive) mass. The fit simulates that ODE (RK4, four steps per
//! sample) from a fitted initial speed and lets Levenberg–Marquardt match the measured trace,
//! which uses every sample without differentiating noisy speeds; the starting point comes from
//! the differentiated trace by linear least squares. Samples below `min_speed_mps` (the last
//! metres, where the brakes or the gearbox take over and the law no longer holds) are left out.

use serde::Serialize;

use super::data::{Dimension, TestData};
use super::error::FitError;
use super::optimize::minimise;
use super::stats::{Estimate, polynomial};

/// Options of the coast-down fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoastDownOptions {
    /// Equivalent mass m_e, kg (test mass plus rotating inertia referred to the wheel).
    pub mass_kg: f64,
    /// Samples slower than this are left out, m/s.
    pub min_speed_mps: f64,
}

/// Fitted road-load coefficients.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoastDownFit {
    /// f0, N.
    pub f0_n: Estimate,
    /// f1, N/(m/s).
    pub f1_n_per_mps: Estimate,
    /// f2, N/(m/s)².
    pub f2_n_per_mps2: Estimate,
    /// RMS speed residual, m/s.
    pub rms_residual_mps: f64,
    /// Samples used.
    pub samples: usize,
}

/// Simulates `m·dv/dt = −(a + b·v + c·v²)` from `v0` at `t[0]`, writing v at every sample.
fn simulate(t: &[f64], m: f64, p: &[f64], out: &mut [f64]) {
    let f = |v: f64| -(p[0] + p[1] * v + p[2] * v * v) / m;
    let mut v = p[3];
    out[0] = v;
    for k in 0..t.len() - 1 {
        let h = (t[k + 1] - t[k]) / 4.0;
        for _ in 0..4 {
            let k1 = f(v);
            let k2 = f(v + 0.5 * h * k1);
            let k3 = f(v + 0.5 * h * k2);
            let k4 = f(v + h * k3);
            v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        out[k + 1] = v;
    }
}

/// Fits f0, f1, f2 to a coast-down (`time_s`, `speed_mps`|`speed_kmh`).
pub fn fit_coast_down(data: &TestData, opts: &CoastDownOptions) -> Result<CoastDownFit, FitError> {
    let m = super::error::within("mass_kg", opts.mass_kg, 1e-3, 1e7)?;
    super::error::within("min_speed_mps", opts.min_speed_mps, 0.0, 1e3)?;
    let t_all = data.require("time", Dimension::Time)?;
    let v_all = data.require("speed", Dimension::Speed)?;
    data.need_varying("speed", Dimension::Speed, v_all)?;
    // The coast: from the first sample to the first one below the floor.
    let end = v_all.iter().position(|v| *v < opts.min_speed_mps).unwrap_or(v_all.len());
    let (t, v) = (&t_all[..end], &v_all[..end]);
    if t.len() < 10 {
        return Err(FitError::TooFewPoints {
            file: data.file.clone(),
            what: format!("coast-down samples above {} m/s", opts.min_speed_mps),
            found: t.len(),
            needed: 10,
        });
    }
    // Starting point: F = −m·Δv/Δt against the mid speed, a quadratic by least squares.
    let step = (t.len() / 20).max(1);
    let (mut vm, mut fm) = (Vec::new(), Vec::new());
    for k in (0..t.len() - step).step_by(step) {
        vm.push(0.5 * (v[k] + v[k + step]));
        fm.push(-m * (v[k + step] - v[k]) / (t[k + step] - t[k]));
    }
    let guess =
        polynomial(&vm, &fm, &[0, 1, 2]).map(|f| f.coefficients.iter().map(|c| c.value).collect::<Vec<_>>());
    let g = match guess {
        Ok(g) => g,
        Err(_) => vec![fm.iter().sum::<f64>() / fm.len() as f64, 0.0, 0.0],
    };
    let sim = std::cell::RefCell::new(vec![0.0; t.len()]);
    let fit = minimise(
        |p, r| {
            let mut s = sim.borrow_mut();
            simulate(t, m, p, &mut s);
            for ((r, s), v) in r.iter_mut().zip(s.iter()).zip(v) {
                *r = s - v;
            }
            true
        },
        &[g[0], g[1], g[2], v[0]],
        t.len(),
    )
    .map_err(|e| FitError::NotConverged {
        file: data.file.clone(),
        routine: "coast-down".into(),
        reason: e.0,
    })?;
    if fit.params[0].value < 0.0 || fit.params[2].value < 0.0 {
        return Err(FitError::NotConverged {
            file: data.file.clone(),
            routine: "coast-down".into(),
            reason: format!(
                "non-physical result f0 = {:.4e} N, f2 = {:.4e} N/(m/s)² (both must be ≥ 0): is the trace a coast-down, with the right mass?",
                fit.params[0].value, fit.params[2].value
            ),
        });
    }
    Ok(CoastDownFit {
        f0_n: fit.params[0],
        f1_n_per_mps: fit.params[1],
        f2_n_per_mps2: fit.params[2],
        rms_residual_mps: fit.rms_residual,
        samples: t.len(),
    })
}
