//! Coulomb + viscous friction of a machine shaft, direction dependent, smoothed at standstill.
//!
//! The documents' model is `T_f = sign(ω)·(T_c + b·|ω|)` (000 eq. 1 and 7, 002 eq. 14 and
//! Table 2, 004's bench friction). The sign function would make the ODE chatter around ω = 0, so
//! the Coulomb part fades in along a tanh band of width ω_s:
//!
//! `T_f(ω) = T_c±·tanh(ω/ω_s) + b±·ω`, with `(T_c+, b+)` for ω ≥ 0 and `(T_c−, b−)` for ω < 0.
//!
//! T_f is continuous (zero at ω = 0), odd when both directions are equal, and opposes motion, so
//! the friction loss `T_f·ω` is never negative. At |ω| ≥ 8·ω_s the tanh differs from ±1 by less
//! than 2.3e-7 of T_c. Assumptions: no stiction (breakaway torque), no temperature dependence;
//! 002 identified `(T_c, b)` in each direction from steady states between −15 V and 15 V.

use super::config::{DEFAULT_SMOOTHING_SPEED_RADPS, FrictionConfig};
use crate::params::{self, ParamError};

/// Validated friction parameters (all SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    forward_coulomb_nm: f64,
    forward_viscous_nm_s_per_rad: f64,
    reverse_coulomb_nm: f64,
    reverse_viscous_nm_s_per_rad: f64,
    smoothing_speed_radps: f64,
}

impl Friction {
    /// Validates `[<field>]` (e.g. `motor.friction`): torques and coefficients ≥ 0, the two
    /// reverse keys both given or both left out, `smoothing_speed_radps > 0`.
    pub fn from_config(c: &FrictionConfig, field: &str) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        let forward_coulomb_nm = params::non_negative(&key("coulomb_torque_nm"), c.coulomb_torque_nm)?;
        let forward_viscous_nm_s_per_rad =
            params::non_negative(&key("viscous_nm_s_per_rad"), c.viscous_nm_s_per_rad)?;
        let (reverse_coulomb_nm, reverse_viscous_nm_s_per_rad) =
            match (c.reverse_coulomb_torque_nm, c.reverse_viscous_nm_s_per_rad) {
                (None, None) => (forward_coulomb_nm, forward_viscous_nm_s_per_rad),
                (Some(t), Some(b)) => (
                    params::non_negative(&key("reverse_coulomb_torque_nm"), t)?,
                    params::non_negative(&key("reverse_viscous_nm_s_per_rad"), b)?,
                ),
                (Some(_), None) => {
                    return Err(ParamError::invalid(
                        key("reverse_viscous_nm_s_per_rad"),
                        "required with reverse_coulomb_torque_nm (give both reverse keys or neither)",
                    ));
                }
                (None, Some(_)) => {
                    return Err(ParamError::invalid(
                        key("reverse_coulomb_torque_nm"),
                        "required with reverse_viscous_nm_s_per_rad (give both reverse keys or neither)",
                    ));
                }
            };
        let smoothing_speed_radps = params::positive(
            &key("smoothing_speed_radps"),
            c.smoothing_speed_radps.unwrap_or(DEFAULT_SMOOTHING_SPEED_RADPS),
        )?;
        Ok(Self {
            forward_coulomb_nm,
            forward_viscous_nm_s_per_rad,
            reverse_coulomb_nm,
            reverse_viscous_nm_s_per_rad,
            smoothing_speed_radps,
        })
    }

    /// Friction torque at shaft speed `speed_radps`, N·m, positive when it opposes positive speed.
    #[inline(always)]
    pub fn torque_nm(&self, speed_radps: f64) -> f64 {
        let (tc, b) = if speed_radps >= 0.0 {
            (self.forward_coulomb_nm, self.forward_viscous_nm_s_per_rad)
        } else {
            (self.reverse_coulomb_nm, self.reverse_viscous_nm_s_per_rad)
        };
        tc * saturating_tanh(speed_radps / self.smoothing_speed_radps) + b * speed_radps
    }

    /// Friction loss `T_f·ω`, W, ≥ 0.
    #[inline]
    pub fn loss_w(&self, speed_radps: f64) -> f64 {
        self.torque_nm(speed_radps) * speed_radps
    }

    /// `(T_c, b)` of the direction of `speed_radps` (forward for ω ≥ 0).
    pub fn coefficients(&self, speed_radps: f64) -> (f64, f64) {
        if speed_radps >= 0.0 {
            (self.forward_coulomb_nm, self.forward_viscous_nm_s_per_rad)
        } else {
            (self.reverse_coulomb_nm, self.reverse_viscous_nm_s_per_rad)
        }
    }

    /// The tanh band width ω_s, rad/s.
    pub fn smoothing_speed_radps(&self) -> f64 {
        self.smoothing_speed_radps
    }
}

/// `tanh(s)`, with the libm call skipped where it is ±1 in double precision (|s| ≥ 19.1; the
/// friction is then evaluated at the cost of a comparison, away from standstill).
#[inline]
fn saturating_tanh(s: f64) -> f64 {
    if s.abs() >= 20.0 { s.signum() } else { s.tanh() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig() -> Friction {
        // 002 Table 2.
        let c = FrictionConfig {
            coulomb_torque_nm: 0.1086,
            viscous_nm_s_per_rad: 8.362e-4,
            reverse_coulomb_torque_nm: Some(0.1350),
            reverse_viscous_nm_s_per_rad: Some(7.397e-4),
            smoothing_speed_radps: Some(0.5),
        };
        Friction::from_config(&c, "motor.friction").unwrap()
    }

    #[test]
    fn matches_the_documents_model_away_from_standstill_in_both_directions() {
        let f = rig();
        // |ω| = 100 rad/s ≫ ω_s: tanh = ±1 to double precision.
        assert!((f.torque_nm(100.0) - (0.1086 + 8.362e-4 * 100.0)).abs() < 1e-15);
        assert!((f.torque_nm(-100.0) + (0.1350 + 7.397e-4 * 100.0)).abs() < 1e-15);
        // Inside the band it is the tanh: at ω = ω_s, T_c·tanh(1) + b·ω_s.
        assert!((f.torque_nm(0.5) - (0.1086 * 1f64.tanh() + 8.362e-4 * 0.5)).abs() < 1e-15);
        assert_eq!(f.torque_nm(0.0), 0.0);
        // Continuous through zero and the loss never negative.
        let eps = 1e-9;
        assert!(f.torque_nm(eps).abs() < 1e-9 && f.torque_nm(-eps).abs() < 1e-9);
        for k in -200..=200 {
            let w = k as f64 * 0.05;
            assert!(f.loss_w(w) >= 0.0, "{w}");
        }
    }

    #[test]
    fn the_shortcut_tanh_is_the_tanh() {
        for s in [19.0, 19.5, 20.0, 20.5, 25.0, 100.0, 1e6, f64::INFINITY] {
            assert_eq!(saturating_tanh(s), s.tanh(), "{s}");
            assert_eq!(saturating_tanh(-s), (-s).tanh(), "{s}");
        }
    }

    #[test]
    fn validation_names_the_key() {
        let mut c = FrictionConfig {
            coulomb_torque_nm: -0.1,
            viscous_nm_s_per_rad: 0.0,
            reverse_coulomb_torque_nm: None,
            reverse_viscous_nm_s_per_rad: None,
            smoothing_speed_radps: None,
        };
        let e = Friction::from_config(&c, "motor.friction").unwrap_err();
        assert_eq!(e.field(), "motor.friction.coulomb_torque_nm");
        c.coulomb_torque_nm = 0.1;
        c.reverse_coulomb_torque_nm = Some(0.2);
        let e = Friction::from_config(&c, "motor.friction").unwrap_err();
        assert_eq!(e.field(), "motor.friction.reverse_viscous_nm_s_per_rad");
        c.reverse_viscous_nm_s_per_rad = Some(1e-3);
        c.smoothing_speed_radps = Some(0.0);
        let e = Friction::from_config(&c, "motor.friction").unwrap_err();
        assert_eq!(e.field(), "motor.friction.smoothing_speed_radps");
        c.smoothing_speed_radps = None;
        let f = Friction::from_config(&c, "motor.friction").unwrap();
        assert_eq!(f.smoothing_speed_radps(), DEFAULT_SMOOTHING_SPEED_RADPS);
        assert_eq!(f.coefficients(-1.0), (0.2, 1e-3));
    }
}
