//! A gear or chain stage between a drive's shaft and a node: a fixed speed ratio with a
//! per-direction efficiency (002's 24/11 chain from the rig's load motor to its roller; a vehicle's
//! final drive on a roller rig).
//!
//! With ratio `n` (drive revolutions per node revolution) the drive turns at `ω_d = n·ω`. Its shaft
//! torque `T` reaches the node as
//!
//! - motoring (power from the drive to the node, `T·sign(ω_d) ≥ 0`): `T_n = T·n·η_m`,
//! - generating (power from the node into the drive): `T_n = T·n/η_g`,
//!
//! and the stage dissipates `P_loss = T·ω_d − T_n·ω ≥ 0` (motoring `(1 − η_m)·T·ω_d`, generating
//! `(1/η_g − 1)·|T·ω_d|`). The stage is rigid and massless: its inertia belongs to the node it turns
//! (as `n²·J` on the node for inertia on the drive side). At standstill (`ω = 0`) a forward torque
//! counts as motoring, as a vehicle's driveline does ([`crate::plant`]'s vehicle node).

use crate::params::{self, ParamError};

/// A validated gear or chain stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gear {
    /// `n`, drive revolutions per node revolution (> 0).
    pub ratio: f64,
    /// η_m, motoring, in (0, 1].
    pub efficiency_motoring: f64,
    /// η_g, generating, in (0, 1].
    pub efficiency_generating: f64,
}

impl Gear {
    /// A stage of ratio `n` (0.001 … 1000) and efficiencies in (0, 1]; `field` names the keys in
    /// errors (`<field>.ratio`, `<field>.efficiency_motoring`, `<field>.efficiency_generating`).
    pub fn new(
        field: &str,
        ratio: f64,
        efficiency_motoring: f64,
        efficiency_generating: f64,
    ) -> Result<Self, ParamError> {
        let eff = |k: &str, x: f64| params::within(&format!("{field}.{k}"), x, 1e-3, 1.0);
        Ok(Self {
            ratio: params::within(&format!("{field}.ratio"), ratio, 1e-3, 1e3)?,
            efficiency_motoring: eff("efficiency_motoring", efficiency_motoring)?,
            efficiency_generating: eff("efficiency_generating", efficiency_generating)?,
        })
    }

    /// A lossless stage of ratio `n`.
    pub fn ideal(field: &str, ratio: f64) -> Result<Self, ParamError> {
        Self::new(field, ratio, 1.0, 1.0)
    }

    /// The torque at the node for drive torque `T` (N·m) at node speed `ω` (rad/s): `T·n·η_m`
    /// motoring, `T·n/η_g` generating.
    #[inline]
    pub fn node_torque_nm(&self, drive_torque_nm: f64, node_speed_radps: f64) -> f64 {
        if drive_torque_nm * node_speed_radps.signum() >= 0.0 {
            drive_torque_nm * self.ratio * self.efficiency_motoring
        } else {
            drive_torque_nm * self.ratio / self.efficiency_generating
        }
    }

    /// The stage's loss `T·ω_d − T_n·ω` (W, ≥ 0) for drive torque `T` at node speed `ω`.
    #[inline]
    pub fn loss_w(&self, drive_torque_nm: f64, node_speed_radps: f64) -> f64 {
        let t_n = self.node_torque_nm(drive_torque_nm, node_speed_radps);
        (drive_torque_nm * self.ratio - t_n) * node_speed_radps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motoring_and_generating_follow_the_closed_form() {
        let g = Gear::new("chain", 24.0 / 11.0, 0.95, 0.9).unwrap();
        // Motoring: 2 N·m at the drive, node at 10 rad/s (drive at 21.82 rad/s).
        assert!((g.node_torque_nm(2.0, 10.0) - 2.0 * 24.0 / 11.0 * 0.95).abs() < 1e-12);
        assert!((g.loss_w(2.0, 10.0) - 0.05 * 2.0 * 24.0 / 11.0 * 10.0).abs() < 1e-12);
        // Generating: the node drives the motor against −2 N·m.
        assert!((g.node_torque_nm(-2.0, 10.0) + 2.0 * 24.0 / 11.0 / 0.9).abs() < 1e-12);
        assert!((g.loss_w(-2.0, 10.0) - (1.0 / 0.9 - 1.0) * 2.0 * 24.0 / 11.0 * 10.0).abs() < 1e-12);
        // Reverse motoring: power still flows from the drive.
        assert!((g.node_torque_nm(-2.0, -10.0) + 2.0 * 24.0 / 11.0 * 0.95).abs() < 1e-12);
        assert!(g.loss_w(-2.0, -10.0) > 0.0);
    }

    #[test]
    fn bad_values_are_named() {
        assert_eq!(Gear::new("chain", 0.0, 1.0, 1.0).unwrap_err().field(), "chain.ratio");
        assert_eq!(Gear::new("chain", 2.0, 1.2, 1.0).unwrap_err().field(), "chain.efficiency_motoring");
        assert_eq!(Gear::new("chain", 2.0, 1.0, 0.0).unwrap_err().field(), "chain.efficiency_generating");
    }
}
