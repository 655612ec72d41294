//! A compliant coupling between two shafts: a torsion spring with damping, as 004's spider
//! (jaw) coupling between the motor under test and the load machine.
//!
//! With twist `θ = ∫(ω_a − ω_b) dt` (rad): `T_c = k·θ + c·(ω_a − ω_b)` acts as `−T_c` on shaft
//! `a` and `+T_c` on shaft `b`. Stored energy `½·k·θ²`; loss `c·(ω_a − ω_b)²` ≥ 0. At steady
//! state `ω_a = ω_b` and the spring carries the torque the shafts exchange.

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};

/// `[coupling]` as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CompliantCouplingConfig {
    /// Torsional stiffness k, N·m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Torsional damping c, N·m·s/rad.
    pub damping_nm_s_per_rad: f64,
}

/// A validated compliant coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompliantCoupling {
    /// k, N·m/rad (> 0).
    pub stiffness_nm_per_rad: f64,
    /// c, N·m·s/rad (≥ 0).
    pub damping_nm_s_per_rad: f64,
}

impl CompliantCoupling {
    /// Validates `[<field>]`.
    pub fn from_config(c: &CompliantCouplingConfig, field: &str) -> Result<Self, ParamError> {
        Ok(Self {
            stiffness_nm_per_rad: params::within(
                &format!("{field}.stiffness_nm_per_rad"),
                c.stiffness_nm_per_rad,
                1e-9,
                1e9,
            )?,
            damping_nm_s_per_rad: params::within(
                &format!("{field}.damping_nm_s_per_rad"),
                c.damping_nm_s_per_rad,
                0.0,
                1e6,
            )?,
        })
    }

    /// The torque shaft `a` passes to shaft `b`, N·m.
    #[inline]
    pub fn torque_nm(&self, twist_rad: f64, speed_a_radps: f64, speed_b_radps: f64) -> f64 {
        self.stiffness_nm_per_rad * twist_rad + self.damping_nm_s_per_rad * (speed_a_radps - speed_b_radps)
    }

    /// Damping loss, W.
    #[inline]
    pub fn loss_w(&self, speed_a_radps: f64, speed_b_radps: f64) -> f64 {
        let d = speed_a_radps - speed_b_radps;
        self.damping_nm_s_per_rad * d * d
    }

    /// Spring energy `½·k·θ²`, J.
    #[inline]
    pub fn stored_energy_j(&self, twist_rad: f64) -> f64 {
        0.5 * self.stiffness_nm_per_rad * twist_rad * twist_rad
    }
}
