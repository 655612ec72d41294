//! Armature inductance (and resistance) from a locked-rotor current transient (002 §4.1.2,
//! Figures 18–19).
//!
//! With the rotor held the armature is an R-L circuit, `L·di/dt = v − R·i` (002 eq. 9 with
//! ω = 0). The fit simulates it against the record and lets Levenberg–Marquardt
//! ([`super::optimize`]) minimise the squared error over `(ln R, ln L, i₀)`; NRMSE (002 eq. 24) of
//! the result is reported. Two ways to drive the model:
//!
//! - [`CircuitDrive::Voltage`]: the measured `armature_voltage_v` drives the circuit and the
//!   simulated current is compared with `armature_current_a`. Between samples the voltage is taken
//!   as linear (first-order hold), for which the step solution is exact:
//!   `i(t+h) = i_p(t+h) + (i(t) − i_p(t))·e^{−hR/L}`, `i_p = (v − s·L/R)/R` with `s = dv/dt`.
//! - [`CircuitDrive::CurrentLoop`]: as 002 did it, the circuit sits inside the driver's PI current
//!   loop (`v = k_p·e + k_i·∫e`, `e = i_ref − i`), driven by `current_reference_a`; the simulated
//!   voltage is compared with `armature_voltage_v`. The loop is integrated by RK4 with 20 steps
//!   per sample and the reference linear between samples.
//!
//! Assumptions: no saturation (L constant), rotor locked (no back-EMF), the loop gains known.
//!
//! Noise on the *input* biases an output-error fit: the simulated current then carries the
//! input noise low-passed by the circuit, and a larger L filters it more, so the optimum moves
//! up. Measured on 002's motor sampled at 1 kHz (`tests/fit.rs`' trapezoid): noise-free data give
//! L to 1e-11, 1 % noise on the current alone 3.091 mH (−0.3 %), 1 % noise on the voltage as well
//! 3.163 mH (+2.0 %, outside its own 95 % interval). Average or filter a noisy voltage before the
//! fit, or use the current-loop form, whose input (the reference) is clean.

use serde::Serialize;

use super::data::{Dimension, TestData, min_max};
use super::error::FitError;
use super::optimize::minimise;
use super::stats::Estimate;

/// The driver's PI current loop, as configured in the driver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiGains {
    /// k_p, V/A.
    pub kp_v_per_a: f64,
    /// k_i, V/(A·s).
    pub ki_v_per_a_s: f64,
}

/// What drives the simulated circuit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CircuitDrive {
    /// The measured voltage; the current is compared.
    Voltage,
    /// The current reference through the driver's PI loop; the voltage is compared.
    CurrentLoop(PiGains),
}

/// Options of the inductance fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InductanceOptions {
    /// How the model is driven.
    pub drive: CircuitDrive,
    /// R held at this value (Ω) instead of fitted, e.g. from [`super::resistance`].
    pub fixed_resistance_ohm: Option<f64>,
    /// Starting guess for L, H (default: 1/20 of the record's duration times R).
    pub initial_inductance_h: Option<f64>,
}

/// A fitted inductance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InductanceFit {
    /// L, H.
    pub inductance_h: Estimate,
    /// R, Ω (fitted, or the fixed value with no uncertainty).
    pub resistance_ohm: Estimate,
    /// NRMSE of the compared signal (002 eq. 24), fraction.
    pub nrmse: f64,
    /// Residual evaluations.
    pub evaluations: usize,
    /// Samples compared.
    pub samples: usize,
}

/// Simulates the voltage-driven circuit: the current at every sample from `i0`.
fn simulate_voltage(t: &[f64], v: &[f64], r: f64, l: f64, i0: f64, out: &mut [f64]) {
    out[0] = i0;
    for k in 0..t.len() - 1 {
        let h = t[k + 1] - t[k];
        let s = (v[k + 1] - v[k]) / h;
        let ip = |v: f64| (v - s * l / r) / r;
        out[k + 1] = ip(v[k + 1]) + (out[k] - ip(v[k])) * (-h * r / l).exp();
    }
}

/// Simulates the PI loop: the voltage at every sample, from rest at the first reference.
fn simulate_loop(t: &[f64], iref: &[f64], g: PiGains, r: f64, l: f64, i0: f64, out: &mut [f64]) {
    const SUB: usize = 20;
    // States: i (A) and z = ∫e dt (A·s).
    let f = |i: f64, z: f64, iref: f64| {
        let v = g.kp_v_per_a * (iref - i) + g.ki_v_per_a_s * z;
        ((v - r * i) / l, iref - i)
    };
    let (mut i, mut z) = (i0, (r * i0 - g.kp_v_per_a * (iref[0] - i0)) / g.ki_v_per_a_s);
    out[0] = g.kp_v_per_a * (iref[0] - i) + g.ki_v_per_a_s * z;
    for k in 0..t.len() - 1 {
        let h = (t[k + 1] - t[k]) / SUB as f64;
        for n in 0..SUB {
            let a = n as f64 / SUB as f64;
            let at = |x: f64| iref[k] + (iref[k + 1] - iref[k]) * x;
            let (r0, r1, r2) = (at(a), at(a + 0.5 / SUB as f64), at(a + 1.0 / SUB as f64));
            let (k1i, k1z) = f(i, z, r0);
            let (k2i, k2z) = f(i + 0.5 * h * k1i, z + 0.5 * h * k1z, r1);
            let (k3i, k3z) = f(i + 0.5 * h * k2i, z + 0.5 * h * k2z, r1);
            let (k4i, k4z) = f(i + h * k3i, z + h * k3z, r2);
            i += h / 6.0 * (k1i + 2.0 * k2i + 2.0 * k3i + k4i);
            z += h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
        }
        out[k + 1] = g.kp_v_per_a * (iref[k + 1] - i) + g.ki_v_per_a_s * z;
    }
}

/// Fits L (and R) to a locked-rotor transient; see the module header for the columns.
pub fn fit_inductance(data: &TestData, opts: &InductanceOptions) -> Result<InductanceFit, FitError> {
    let t = data.require("time", Dimension::Time)?;
    let v = data.require("armature_voltage", Dimension::Voltage)?;
    let (input, measured) = match opts.drive {
        CircuitDrive::Voltage => (v, data.require("armature_current", Dimension::Current)?),
        CircuitDrive::CurrentLoop(g) => {
            super::error::within("current_loop.kp_v_per_a", g.kp_v_per_a, 0.0, 1e6)?;
            super::error::within("current_loop.ki_v_per_a_s", g.ki_v_per_a_s, 1e-9, 1e9)?;
            (data.require("current_reference", Dimension::Current)?, v)
        }
    };
    data.need_rows(20, "samples of the transient")?;
    data.need_varying(
        if matches!(opts.drive, CircuitDrive::Voltage) { "armature_current" } else { "armature_voltage" },
        if matches!(opts.drive, CircuitDrive::Voltage) { Dimension::Current } else { Dimension::Voltage },
        measured,
    )?;
    // Starting point: R from Σvi/Σi² (steady parts dominate), L from a time constant of 1/20
    // of the record.
    let i_meas = data.find("armature_current", Dimension::Current).unwrap_or(input);
    let num: f64 = v.iter().zip(i_meas).map(|(v, i)| v * i).sum();
    let den: f64 = i_meas.iter().map(|i| i * i).sum();
    let r_guess = match opts.fixed_resistance_ohm {
        Some(r) => super::error::within("armature_resistance_ohm", r, 1e-9, 1e6)?,
        None if num > 0.0 && den > 0.0 => num / den,
        None => 1.0,
    };
    let l_guess = match opts.initial_inductance_h {
        Some(l) => super::error::within("initial_inductance_h", l, 1e-12, 1e3)?,
        None => r_guess * (t[t.len() - 1] - t[0]) / 20.0,
    };
    let i0 = i_meas[0];
    let fixed_r = opts.fixed_resistance_ohm;
    let n = t.len();
    let sim = std::cell::RefCell::new(vec![0.0; n]);
    let unpack = |p: &[f64]| {
        let (r, l, i0) = match fixed_r {
            Some(r) => (r, p[0].exp(), p[1]),
            None => (p[0].exp(), p[1].exp(), p[2]),
        };
        (r, l, i0)
    };
    let run = |r: f64, l: f64, i0: f64, out: &mut [f64]| match opts.drive {
        CircuitDrive::Voltage => simulate_voltage(t, input, r, l, i0, out),
        CircuitDrive::CurrentLoop(g) => simulate_loop(t, input, g, r, l, i0, out),
    };
    let initial: Vec<f64> = match fixed_r {
        Some(_) => vec![l_guess.ln(), i0],
        None => vec![r_guess.ln(), l_guess.ln(), i0],
    };
    let fit = minimise(
        |p, res| {
            let (r, l, i0) = unpack(p);
            let mut s = sim.borrow_mut();
            run(r, l, i0, &mut s);
            for ((res, s), m) in res.iter_mut().zip(s.iter()).zip(measured) {
                *res = s - m;
            }
            true
        },
        &initial,
        n,
    )
    .map_err(|e| FitError::NotConverged {
        file: data.file.clone(),
        routine: "inductance".into(),
        reason: e.0,
    })?;
    let p: Vec<f64> = fit.params.iter().map(|e| e.value).collect();
    let (r, l, i0) = unpack(&p);
    let mut s = vec![0.0; n];
    run(r, l, i0, &mut s);
    let (lo, hi) = min_max(measured);
    let rmse = (s.iter().zip(measured).map(|(s, m)| (s - m).powi(2)).sum::<f64>() / n as f64).sqrt();
    let (resistance_ohm, inductance_h) = match fixed_r {
        Some(r) => (Estimate::given(r), fit.params[0].map(f64::exp)),
        None => (fit.params[0].map(f64::exp), fit.params[1].map(f64::exp)),
    };
    Ok(InductanceFit {
        inductance_h,
        resistance_ohm,
        nrmse: rmse / (hi - lo),
        evaluations: fit.evaluations,
        samples: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_voltage_driven_step_solution_matches_the_closed_form() {
        // A step of 2 V at t = 0 into R = 0.5 Ω, L = 1 mH: i = 4·(1 − e^{−500 t}).
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-4).collect();
        let v = vec![2.0; 100];
        let mut i = vec![0.0; 100];
        simulate_voltage(&t, &v, 0.5, 1e-3, 0.0, &mut i);
        for (t, i) in t.iter().zip(&i) {
            assert!((i - 4.0 * (1.0 - (-500.0 * t).exp())).abs() < 1e-12);
        }
    }
}
