//! The bench's friction and its feed-forward compensation (004 eq. 5).
//!
//! ```text
//! τ_f(ω) = sign(ω)·(τ_f0 + K_f·|ω|)                            004 eq. 5 (Fig. 5: identified at constant speed)
//! τ*_mut = τ_request + τ̂_f(ω_mut)                              feed-forward on the motor under test
//! ```
//!
//! The friction of the bench (bearings of both machines, the coupling) acts on the shaft as a
//! plant shaft friction ([`crate::mechanics::Shaft`]); 004 identifies it as the difference
//! between the two machines' torques at constant speed. The motor under test adds the same law,
//! evaluated at its measured speed, to the torque it is asked for, so that the torque it passes
//! on beyond the friction is the vehicle's request: the bench then emulates a machine without
//! the bench's friction, as the scaling to "PMSM without friction" (004 Table 2) assumes.
//!
//! `sign(ω)` is smoothed by `tanh(ω/ω_s)` (ω_s = 1 rad/s, ≈ 10 rpm: [`Friction`]) in both the
//! law and its compensation, so the plant's ODE does not chatter and the compensation matches
//! the friction exactly wherever the speeds agree; 004 notes that its unsmoothed compensation
//! jumps at 0 rpm.

use crate::machines::dc::{Friction, FrictionConfig};
use crate::params::ParamError;

/// The bench's friction: 004 eq. 5 on the shaft line (`[friction]`), plus whatever the two
/// machines' own `[*.friction]` hold (004's bench file gives them none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchFriction {
    /// The shaft line's law, with the standstill smoothing of the machines' friction.
    shaft: Friction,
    /// The motor under test's and the load machine's own friction (inside their shaft torques).
    machines: [Friction; 2],
    /// τ_f0 of the shaft line (forward), N·m.
    pub static_nm: f64,
    /// K_f of the shaft line (forward), N·m·s/rad.
    pub viscous_nm_s_per_rad: f64,
}

fn config(static_nm: f64, viscous_nm_s_per_rad: f64) -> FrictionConfig {
    FrictionConfig {
        coulomb_torque_nm: static_nm,
        viscous_nm_s_per_rad,
        reverse_coulomb_torque_nm: None,
        reverse_viscous_nm_s_per_rad: None,
        smoothing_speed_radps: None,
    }
}

impl BenchFriction {
    /// τ_f0 (N·m, ≥ 0) and K_f (N·m·s/rad, ≥ 0) of the shaft line, frictionless machines; `field`
    /// names the table in errors (`<field>.coulomb_torque_nm`, `<field>.viscous_nm_s_per_rad`).
    pub fn new(field: &str, static_nm: f64, viscous_nm_s_per_rad: f64) -> Result<Self, ParamError> {
        let none = Friction::from_config(&config(0.0, 0.0), field)?;
        let shaft = Friction::from_config(&config(static_nm, viscous_nm_s_per_rad), field)?;
        Ok(Self { shaft, machines: [none, none], static_nm, viscous_nm_s_per_rad })
    }

    /// The shaft line's law as written (`[friction]`, validated) and the machines' own.
    pub fn from_laws(
        shaft: &FrictionConfig,
        field: &str,
        machines: [Friction; 2],
    ) -> Result<Self, ParamError> {
        Ok(Self {
            shaft: Friction::from_config(shaft, field)?,
            machines,
            static_nm: shaft.coulomb_torque_nm,
            viscous_nm_s_per_rad: shaft.viscous_nm_s_per_rad,
        })
    }

    /// The shaft line's law, as a shaft's bearing friction.
    pub fn law(&self) -> Friction {
        self.shaft
    }

    /// The shaft line's τ_f(ω), N·m, opposing positive speed (smoothed at standstill).
    #[inline]
    pub fn torque_nm(&self, speed_radps: f64) -> f64 {
        self.shaft.torque_nm(speed_radps)
    }

    /// All the friction the motor under test must overcome to pass its request on at ω: the shaft
    /// line's and both machines' (the shafts turn together at steady state), N·m.
    #[inline]
    pub fn total_torque_nm(&self, speed_radps: f64) -> f64 {
        self.shaft.torque_nm(speed_radps)
            + self.machines[0].torque_nm(speed_radps)
            + self.machines[1].torque_nm(speed_radps)
    }

    /// 004 eq. 5 on the shaft line without the smoothing: `sign(ω)·(τ_f0 + K_f·|ω|)`, N·m.
    #[inline]
    pub fn unsmoothed_torque_nm(&self, speed_radps: f64) -> f64 {
        if speed_radps == 0.0 {
            return 0.0;
        }
        speed_radps.signum() * (self.static_nm + self.viscous_nm_s_per_rad * speed_radps.abs())
    }
}

/// Whether the motor under test's torque reference carries the friction feed-forward.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionCompensation {
    /// `τ* = τ_request + τ̂_f(ω)` (004).
    FeedForward,
    /// `τ* = τ_request`: the load sees the request less the friction.
    Off,
}

impl FrictionCompensation {
    /// The torque reference for a request at the measured speed, N·m.
    #[inline]
    pub fn reference_nm(self, friction: &BenchFriction, request_nm: f64, speed_radps: f64) -> f64 {
        match self {
            Self::FeedForward => request_nm + friction.total_torque_nm(speed_radps),
            Self::Off => request_nm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Away from standstill the smoothed law is 004 eq. 5 (tanh(20) = 1 − 8e-18).
    #[test]
    fn smoothed_law_equals_eq_5_away_from_standstill() {
        let f = BenchFriction::new("bench.friction", 0.016, 2.6e-5).unwrap();
        for w in [-600.0, -20.0, 20.0, 100.0, 628.0] {
            let exact = f64::signum(w) * (0.016 + 2.6e-5 * f64::abs(w));
            assert!((f.torque_nm(w) - exact).abs() < 1e-15, "{w}");
            assert!((f.unsmoothed_torque_nm(w) - exact).abs() < 1e-15, "{w}");
        }
        assert_eq!(f.torque_nm(0.0), 0.0);
        assert!(BenchFriction::new("bench.friction", -0.01, 0.0).is_err());
        let r = FrictionCompensation::FeedForward.reference_nm(&f, 0.1, 100.0);
        assert!((r - (0.1 + 0.016 + 2.6e-3)).abs() < 1e-15);
        assert_eq!(FrictionCompensation::Off.reference_nm(&f, 0.1, 100.0), 0.1);
    }
}
