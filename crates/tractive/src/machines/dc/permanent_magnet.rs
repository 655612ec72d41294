//! Permanent-magnet DC machine (002 §3.3 eq. 9–10, friction eq. 14–15 and Table 2).
//! Conventions: `docs/conventions.md`; keys: `docs/machines-dc.md`.
//!
//! State i; inputs the terminal voltage V and speed ω:
//!
//! - `V = R·i + L·di/dt + K·ω` (002 eq. 9), `T_e = K·i` (002 eq. 10, K_T = K_emf in SI);
//! - shaft torque `T_e − T_f(ω)` with 002's direction-dependent Coulomb + viscous friction
//!   (eq. 14; Table 2: forward `d_m = 8.362e-4`, `T_c = 0.1086`; reverse `7.397e-4`, `0.1350`).
//!
//! Power: `V·i = R·i² + T_f·ω + T_shaft·ω + d/dt(½·L·i²)`.
//!
//! Steady state `i = (V − K·ω)/R`; at constant V and load torque T_L the speed has the closed
//! form `ω = (K·V/R − T_L − T_c)/(b + K²/R)` (forward, ω ≫ ω_s). Quasi-static inverse:
//! `i = (T + T_f)/K`, `V = R·i + K·ω`.
//!
//! 002's rig motor: R = 0.46 Ω, L = 3.1 mH, K = 0.1286 V·s/rad, J_all = 0.006851 kg·m².
//! Assumptions: constant flux (no armature reaction, no temperature drift), no brush drop, no
//! cogging (002 sees a periodic torque it does not model).

use super::config::PermanentMagnetConfig;
use super::{
    DcInputs, DcLimits, DcOperatingPoint, DcOutputs, DcPowerBalance, SteadyWindings, friction::Friction,
};
use crate::params::{self, ParamError};

/// Validated parameters of a permanent-magnet DC machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PermanentMagnet {
    resistance_ohm: f64,
    inductance_h: f64,
    flux_constant: f64,
    friction: Friction,
    rotor_inertia_kgm2: f64,
}

/// The continuous state: the armature current, A.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PermanentMagnetState {
    /// Armature current, A.
    pub armature_current_a: f64,
}

impl PermanentMagnet {
    /// Validates a `[motor]` table of `model = "permanent_magnet_dc"`; `field` is its path.
    pub fn from_config(c: &PermanentMagnetConfig, field: &str) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        Ok(Self {
            resistance_ohm: params::positive(&key("armature_resistance_ohm"), c.armature_resistance_ohm)?,
            inductance_h: params::positive(&key("armature_inductance_h"), c.armature_inductance_h)?,
            flux_constant: params::positive(&key("flux_constant_v_s_per_rad"), c.flux_constant_v_s_per_rad)?,
            friction: Friction::from_config(&c.friction, &key("friction"))?,
            rotor_inertia_kgm2: params::non_negative(&key("rotor_inertia_kgm2"), c.rotor_inertia_kgm2)?,
        })
    }

    /// `d/dt` of the state (A/s).
    #[inline]
    pub fn derivatives(&self, x: &PermanentMagnetState, u: &DcInputs) -> PermanentMagnetState {
        let i = x.armature_current_a;
        PermanentMagnetState {
            armature_current_a: (u.voltage_v - self.resistance_ohm * i - self.flux_constant * u.speed_radps)
                / self.inductance_h,
        }
    }

    /// Torques, currents and the power balance at a state.
    #[inline]
    pub fn outputs(&self, x: &PermanentMagnetState, u: &DcInputs) -> DcOutputs {
        let (i, w) = (x.armature_current_a, u.speed_radps);
        let emf = self.flux_constant * w;
        let te = self.flux_constant * i;
        let tf = self.friction.torque_nm(w);
        let ts = te - tf;
        DcOutputs {
            electromagnetic_torque_nm: te,
            friction_torque_nm: tf,
            shaft_torque_nm: ts,
            back_emf_v: emf,
            armature_current_a: i,
            field_current_a: 0.0,
            terminal_current_a: i,
            power: DcPowerBalance {
                electrical_input_w: u.voltage_v * i,
                mechanical_output_w: ts * w,
                armature_copper_loss_w: self.resistance_ohm * i * i,
                field_copper_loss_w: 0.0,
                friction_loss_w: tf * w,
                magnetic_stored_rate_w: (u.voltage_v - self.resistance_ohm * i - emf) * i,
            },
        }
    }

    /// Magnetic energy `½·L·i²`, J (the magnet's own field energy is constant and left out).
    pub fn magnetic_energy_j(&self, x: &PermanentMagnetState) -> f64 {
        0.5 * self.inductance_h * x.armature_current_a * x.armature_current_a
    }

    /// The equilibrium current at constant voltage and speed.
    pub fn steady_state(&self, u: &DcInputs) -> Option<PermanentMagnetState> {
        let i = (u.voltage_v - self.flux_constant * u.speed_radps) / self.resistance_ohm;
        i.is_finite().then_some(PermanentMagnetState { armature_current_a: i })
    }

    /// The voltage and current for `torque_nm` at the shaft at `speed_radps`, or `None` beyond
    /// `limits` (current, `0 ≤ V ≤ V_max`).
    pub fn operating_point_for_torque(
        &self,
        torque_nm: f64,
        speed_radps: f64,
        limits: &DcLimits,
    ) -> Option<DcOperatingPoint> {
        if !limits.admit(torque_nm, speed_radps) {
            return None;
        }
        let w = speed_radps;
        let te = torque_nm + self.friction.torque_nm(w);
        let i = te / self.flux_constant;
        let v = self.resistance_ohm * i + self.flux_constant * w;
        if !(v >= 0.0 && v <= limits.max_voltage_v && i.abs() <= limits.max_armature_current_a) {
            return None;
        }
        let windings = SteadyWindings {
            armature_v_a: (v, i),
            field_v_a: (0.0, 0.0),
            copper_loss_w: (self.resistance_ohm * i * i, 0.0),
        };
        Some(DcOperatingPoint::steady(w, torque_nm, te, windings, self.friction.loss_w(w), false))
    }

    /// Armature resistance R, Ω.
    pub fn resistance_ohm(&self) -> f64 {
        self.resistance_ohm
    }

    /// Armature inductance L, H.
    pub fn inductance_h(&self) -> f64 {
        self.inductance_h
    }

    /// Flux constant K = K_emf = K_T, V·s/rad.
    pub fn flux_constant_v_s_per_rad(&self) -> f64 {
        self.flux_constant
    }

    /// The friction model.
    pub fn friction(&self) -> &Friction {
        &self.friction
    }

    /// Rotor inertia, kg·m².
    pub fn rotor_inertia_kgm2(&self) -> f64 {
        self.rotor_inertia_kgm2
    }
}
