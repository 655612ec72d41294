//! The adhesion (traction) limit: the most longitudinal force the driven wheels' tyres can pass
//! to the road before they spin or lock.
//!
//! ```text
//! F_adh = μ·φ·m·g·cos θ
//! ```
//!
//! with `μ` the tyre–road friction coefficient (peak), `φ` the share of the test mass `m` on the
//! driven axle (static: no load transfer under acceleration), θ the grade (`cos θ` as the road
//! load's grade form gives it, 1 in the small-angle form). The same limit bounds the regenerative
//! braking force (the driven axle brakes the car when the machine regenerates); the friction
//! brakes act on every wheel and take the rest. FASTSim's `wheel_coef_of_fric` and
//! `drive_axle_weight_frac` (its default μ = 1.0 is dry asphalt's typical peak).
//!
//! Where it binds: the quasi-static step (`sim/step.rs`) saturates the powertrain's wheel force
//! at `F_adh` and flags [`crate::sim::Limits::ADHESION`], the vehicle falling behind the trace; the
//! dynamic mode holds the drive's torque limits at `F_adh·r_w/(N·η)` (a traction controller: the
//! model has no wheel-slip state) and flags the same bit when the request reaches them.

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};

/// `[adhesion]` in the vehicle file (optional: without it the tyres never slip).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AdhesionConfig {
    /// Tyre–road friction coefficient μ, in (0, 2].
    pub friction_coefficient: f64,
    /// Share φ of the test mass on the driven axle (or axles), in (0, 1].
    pub driven_axle_mass_fraction: f64,
}

/// The validated adhesion limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adhesion {
    /// `μ·φ·m·g`, N: the limit on the flat.
    flat_limit_n: f64,
}

impl Adhesion {
    /// Validates `[adhesion]` for a vehicle of test mass `mass_kg` under gravity `gravity_mps2`.
    pub fn from_config(c: &AdhesionConfig, mass_kg: f64, gravity_mps2: f64) -> Result<Self, ParamError> {
        let mu = params::within("adhesion.friction_coefficient", c.friction_coefficient, 0.0, 2.0)?;
        let phi =
            params::fraction_open_closed("adhesion.driven_axle_mass_fraction", c.driven_axle_mass_fraction)?;
        if mu <= 0.0 {
            return Err(ParamError::OutOfRange {
                field: "adhesion.friction_coefficient".to_owned(),
                value: mu,
                allowed: "(0, 2]".to_owned(),
            });
        }
        Ok(Self { flat_limit_n: mu * phi * mass_kg * gravity_mps2 })
    }

    /// The most force the driven wheels pass to the road, N (≥ 0), with `cos θ` of the grade.
    #[inline]
    pub fn max_force_n(&self, grade_cos: f64) -> f64 {
        self.flat_limit_n * grade_cos
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_is_mu_share_m_g() {
        let a = Adhesion::from_config(
            &AdhesionConfig { friction_coefficient: 0.3, driven_axle_mass_fraction: 0.5 },
            1000.0,
            9.81,
        )
        .unwrap();
        assert!((a.max_force_n(1.0) - 0.3 * 0.5 * 1000.0 * 9.81).abs() < 1e-9);
        let c = 1.0 / 1.01_f64.sqrt(); // 10 % grade
        assert!((a.max_force_n(c) - 1471.5 * c).abs() < 1e-9);
    }

    #[test]
    fn bad_keys_are_named() {
        let bad = |mu, phi| {
            Adhesion::from_config(
                &AdhesionConfig { friction_coefficient: mu, driven_axle_mass_fraction: phi },
                1000.0,
                9.81,
            )
            .unwrap_err()
            .field()
            .to_owned()
        };
        assert_eq!(bad(0.0, 0.5), "adhesion.friction_coefficient");
        assert_eq!(bad(f64::NAN, 0.5), "adhesion.friction_coefficient");
        assert_eq!(bad(0.8, 0.0), "adhesion.driven_axle_mass_fraction");
        assert_eq!(bad(0.8, 1.5), "adhesion.driven_axle_mass_fraction");
    }
}
