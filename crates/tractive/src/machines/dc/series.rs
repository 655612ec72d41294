//! Series-wound DC machine (003 §2.1.3 eq. 9, Table 3 parameters, Table 4 equations).
//! Conventions: `docs/conventions.md`; keys: `docs/machines-dc.md`.
//!
//! One current i through armature and series field; inputs the terminal voltage V and speed ω:
//!
//! - `V = (R_A + R_S)·i + (L_A + L_S)·di/dt + L_af·i·ω` (003 eq. 9 with `E_A = L_af·i_f·ω`, i_f = i)
//! - `T_e = L_af·i²` (003 Table 4: `τ_em = L_af·i_f·i_a`); shaft torque `T_e − T_f(ω)`.
//!
//! Power: `V·i = R_A·i² + R_S·i² + T_f·ω + T_shaft·ω + d/dt(½·(L_A + L_S)·i²)`.
//!
//! Steady state: `i = V/(R_A + R_S + L_af·ω)` (none when `R + L_af·ω ≤ 0`: driven backwards the
//! machine self-excites). Quasi-static inverse: `i = √(T_e/L_af)`, `V = (R + L_af·ω)·i`; a series
//! machine cannot brake electrically without reconnecting its field (T_e = L_af·i² ≥ 0), so
//! negative electromagnetic torque has no operating point, and there is no field weakening.
//!
//! 003's motor: 36 V, 3300 rpm, 52 A → `L_af = (V − I·(R_A + R_S))/(I·ω) ≈ 1.66e-3 H`
//! ([`mutual_inductance_from_rated_point`]). Assumptions: linear magnetics (no saturation — T ∝ i²
//! overstates torque at high current), no brush drop, no iron loss.

use super::config::SeriesConfig;
use super::{
    DcInputs, DcLimits, DcOperatingPoint, DcOutputs, DcPowerBalance, SteadyWindings, friction::Friction,
};
use crate::params::{self, ParamError};

/// `L_af = (V − I·R)/(I·ω)` from a rated point: voltage V, current I, speed ω (rad/s) and the
/// total circuit resistance R = R_A + R_S, H.
pub fn mutual_inductance_from_rated_point(
    voltage_v: f64,
    current_a: f64,
    speed_radps: f64,
    resistance_ohm: f64,
) -> f64 {
    (voltage_v - current_a * resistance_ohm) / (current_a * speed_radps)
}

/// Validated parameters of a series-wound DC machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Series {
    armature_resistance_ohm: f64,
    field_resistance_ohm: f64,
    inductance_h: f64,
    mutual_inductance_h: f64,
    friction: Friction,
    rotor_inertia_kgm2: f64,
}

/// The continuous state: the one winding current, A.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SeriesState {
    /// Current through armature and field, A.
    pub current_a: f64,
}

impl Series {
    /// Validates a `[motor]` table of `model = "series_dc"`; `field` is its path.
    pub fn from_config(c: &SeriesConfig, field: &str) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        let ra = params::non_negative(&key("armature_resistance_ohm"), c.armature_resistance_ohm)?;
        let rs = params::non_negative(&key("field_resistance_ohm"), c.field_resistance_ohm)?;
        let la = params::non_negative(&key("armature_inductance_h"), c.armature_inductance_h)?;
        let ls = params::non_negative(&key("field_inductance_h"), c.field_inductance_h)?;
        if ra + rs <= 0.0 {
            return Err(ParamError::invalid(
                key("armature_resistance_ohm"),
                "armature + field resistance must be > 0",
            ));
        }
        if la + ls <= 0.0 {
            return Err(ParamError::invalid(
                key("armature_inductance_h"),
                "armature + field inductance must be > 0",
            ));
        }
        Ok(Self {
            armature_resistance_ohm: ra,
            field_resistance_ohm: rs,
            inductance_h: la + ls,
            mutual_inductance_h: params::positive(&key("mutual_inductance_h"), c.mutual_inductance_h)?,
            friction: Friction::from_config(&c.friction, &key("friction"))?,
            rotor_inertia_kgm2: params::non_negative(&key("rotor_inertia_kgm2"), c.rotor_inertia_kgm2)?,
        })
    }

    fn resistance_ohm(&self) -> f64 {
        self.armature_resistance_ohm + self.field_resistance_ohm
    }

    /// `d/dt` of the state (A/s).
    #[inline]
    pub fn derivatives(&self, x: &SeriesState, u: &DcInputs) -> SeriesState {
        let i = x.current_a;
        SeriesState {
            current_a: (u.voltage_v - (self.resistance_ohm() + self.mutual_inductance_h * u.speed_radps) * i)
                / self.inductance_h,
        }
    }

    /// Torques, currents and the power balance at a state.
    #[inline]
    pub fn outputs(&self, x: &SeriesState, u: &DcInputs) -> DcOutputs {
        let (i, w) = (x.current_a, u.speed_radps);
        let emf = self.mutual_inductance_h * i * w;
        let te = self.mutual_inductance_h * i * i;
        let tf = self.friction.torque_nm(w);
        let ts = te - tf;
        DcOutputs {
            electromagnetic_torque_nm: te,
            friction_torque_nm: tf,
            shaft_torque_nm: ts,
            back_emf_v: emf,
            armature_current_a: i,
            field_current_a: i,
            terminal_current_a: i,
            power: DcPowerBalance {
                electrical_input_w: u.voltage_v * i,
                mechanical_output_w: ts * w,
                armature_copper_loss_w: self.armature_resistance_ohm * i * i,
                field_copper_loss_w: self.field_resistance_ohm * i * i,
                friction_loss_w: tf * w,
                magnetic_stored_rate_w: (u.voltage_v - self.resistance_ohm() * i - emf) * i,
            },
        }
    }

    /// Magnetic energy `½·(L_A + L_S)·i²`, J.
    pub fn magnetic_energy_j(&self, x: &SeriesState) -> f64 {
        0.5 * self.inductance_h * x.current_a * x.current_a
    }

    /// The equilibrium current at constant voltage and speed; `None` when `R + L_af·ω ≤ 0`.
    pub fn steady_state(&self, u: &DcInputs) -> Option<SeriesState> {
        let z = self.resistance_ohm() + self.mutual_inductance_h * u.speed_radps;
        (z > 0.0).then(|| SeriesState { current_a: u.voltage_v / z })
    }

    /// The voltage and current for `torque_nm` at the shaft at `speed_radps`, or `None` when the
    /// electromagnetic torque would be negative or the limits (current, `0 ≤ V ≤ V_max`) are passed.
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
        if te < 0.0 {
            return None;
        }
        let i = (te / self.mutual_inductance_h).sqrt();
        let v = (self.resistance_ohm() + self.mutual_inductance_h * w) * i;
        if !(v >= 0.0 && v <= limits.max_voltage_v && i <= limits.max_armature_current_a) {
            return None;
        }
        let windings = SteadyWindings {
            armature_v_a: (v, i),
            // The field winding's drop, for reporting: its current is the armature's, so the
            // terminal power V·I already includes it (no separate field supply).
            field_v_a: (self.field_resistance_ohm * i, 0.0),
            copper_loss_w: (self.armature_resistance_ohm * i * i, self.field_resistance_ohm * i * i),
        };
        let mut op = DcOperatingPoint::steady(w, torque_nm, te, windings, self.friction.loss_w(w), false);
        op.field_current_a = i;
        Some(op)
    }

    /// Armature–field mutual inductance L_af, H.
    pub fn mutual_inductance_h(&self) -> f64 {
        self.mutual_inductance_h
    }

    /// Total circuit resistance R_A + R_S, Ω.
    pub fn total_resistance_ohm(&self) -> f64 {
        self.resistance_ohm()
    }

    /// Total inductance L_A + L_S, H.
    pub fn total_inductance_h(&self) -> f64 {
        self.inductance_h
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

#[cfg(test)]
mod tests {
    use super::super::FrictionConfig;
    use super::*;

    #[test]
    fn braking_torque_has_no_operating_point_and_the_inverse_round_trips() {
        let c = SeriesConfig {
            rotor_inertia_kgm2: 0.0079,
            armature_resistance_ohm: 0.085,
            field_resistance_ohm: 0.032,
            armature_inductance_h: 0.033,
            field_inductance_h: 0.025,
            mutual_inductance_h: 1.66e-3,
            friction: FrictionConfig {
                coulomb_torque_nm: 0.0,
                viscous_nm_s_per_rad: 0.0,
                reverse_coulomb_torque_nm: None,
                reverse_viscous_nm_s_per_rad: None,
                smoothing_speed_radps: None,
            },
        };
        let m = Series::from_config(&c, "motor").unwrap();
        let lim = DcLimits {
            max_voltage_v: 36.0,
            max_armature_current_a: 300.0,
            max_field_current_a: 0.0,
            base_speed_radps: f64::INFINITY,
        };
        assert!(m.operating_point_for_torque(-1.0, 100.0, &lim).is_none());
        let p = m.operating_point_for_torque(4.0, 300.0, &lim).unwrap();
        let u = DcInputs { voltage_v: p.armature_voltage_v, speed_radps: 300.0 };
        let x = m.steady_state(&u).unwrap();
        assert!((m.outputs(&x, &u).shaft_torque_nm - 4.0).abs() < 1e-12);
        assert!(m.steady_state(&DcInputs { voltage_v: 10.0, speed_radps: -100.0 }).is_none());
        let mut bad = c.clone();
        bad.armature_resistance_ohm = 0.0;
        bad.field_resistance_ohm = 0.0;
        assert_eq!(Series::from_config(&bad, "motor").unwrap_err().field(), "motor.armature_resistance_ohm");
    }
}
