//! A load torque on a shaft: a prescribed input (a dynamometer in torque mode, a measured load)
//! plus an optional speed-dependent law
//!
//! `T_L(ω) = sign(ω)·(c0 + c1·|ω| + c2·ω²)`
//!
//! (a fan or a propeller: c2; a brake with viscous drag: c1; dry friction: c0). The sign is
//! smoothed over a band of `SIGN_BAND_RADPS` like the machines' Coulomb friction, so the ODE does
//! not chatter at standstill; outside it the law is exact. `T_L` opposes positive motion (load
//! convention); the work the shaft does on the load, `∫T_L·ω dt`, leaves the plant.

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};

/// Width of the band over which the law's `sign(ω)` fades in, rad/s (as the machines' default
/// friction smoothing).
pub const SIGN_BAND_RADPS: f64 = 0.1;

/// `[bench.load]` as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, tag = "model", rename_all = "snake_case")]
pub enum LoadTorqueConfig {
    /// `T_L = sign(ω)·(c0 + c1·|ω| + c2·ω²)`.
    Polynomial {
        /// `[c0 N·m, c1 N·m·s/rad, c2 N·m·s²/rad²]`, each ≥ 0.
        coefficients: [f64; 3],
    },
}

/// A validated speed-dependent load law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadTorque {
    /// `c0, c1, c2` (N·m, N·m·s/rad, N·m·s²/rad²).
    pub coefficients: [f64; 3],
}

impl LoadTorque {
    /// Validates `[<field>]`: every coefficient finite and ≥ 0 (a load never drives the shaft).
    pub fn from_config(c: &LoadTorqueConfig, field: &str) -> Result<Self, ParamError> {
        match c {
            LoadTorqueConfig::Polynomial { coefficients } => {
                let mut k = [0.0; 3];
                for (i, c) in coefficients.iter().enumerate() {
                    k[i] = params::non_negative(&format!("{field}.coefficients[{i}]"), *c)?;
                }
                Ok(Self { coefficients: k })
            }
        }
    }

    /// `T_L(ω)`, N·m, opposing positive speed.
    #[inline]
    pub fn torque_nm(&self, speed_radps: f64) -> f64 {
        let [c0, c1, c2] = self.coefficients;
        let a = speed_radps.abs();
        let s = speed_radps / SIGN_BAND_RADPS;
        let sign = if s.abs() >= 19.0 { s.signum() } else { s.tanh() };
        sign * c0 + speed_radps * (c1 + c2 * a)
    }
}
