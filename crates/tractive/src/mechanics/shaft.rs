//! A rigid shaft: the inertia of everything fastened to it (the machine's rotor, a flywheel or
//! dynamometer rotor, a load), with optional bearing friction of its own.
//!
//! `J·dω/dt = T − T_f(ω) − T_L(ω, t)` (002 eq. 13: `J·dω/dt = K_T·i − d_m·ω − T_c·sign(ω) − T_L`),
//! where the machine's own friction is inside its shaft torque `T` ([`crate::machines::dc::Friction`]),
//! and `T_f` is the bearing friction of the rest of the shaft, the same Coulomb + viscous law per
//! direction. Stored energy `½·J·ω²`.

use crate::machines::dc::Friction;
use crate::params::{self, ParamError};

/// A rigid shaft's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaft {
    /// Total inertia on the shaft, kg·m² (> 0).
    pub inertia_kgm2: f64,
    /// Bearing friction beyond the machine's own (none: frictionless).
    pub friction: Option<Friction>,
}

impl Shaft {
    /// A shaft of inertia `J` (kg·m², > 0; `field` names the key in errors).
    pub fn new(field: &str, inertia_kgm2: f64, friction: Option<Friction>) -> Result<Self, ParamError> {
        Ok(Self { inertia_kgm2: params::within(field, inertia_kgm2, 1e-12, 1e6)?, friction })
    }

    /// Bearing friction torque at ω, N·m (opposing positive speed).
    #[inline]
    pub fn friction_torque_nm(&self, speed_radps: f64) -> f64 {
        self.friction.map_or(0.0, |f| f.torque_nm(speed_radps))
    }

    /// Kinetic energy `½·J·ω²`, J.
    #[inline]
    pub fn kinetic_energy_j(&self, speed_radps: f64) -> f64 {
        0.5 * self.inertia_kgm2 * speed_radps * speed_radps
    }
}
