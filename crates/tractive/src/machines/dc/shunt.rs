//! Shunt-wound DC machine: the field winding (own R_f, L_f) across the armature supply.
//! Conventions: `docs/conventions.md`; keys: `docs/machines-dc.md` (the same keys as
//! `separately_excited_dc`).
//!
//! The separately excited equations ([`super::separately_excited`], 000 eq. 4–7) with
//! `V_f = V_a = V`: states i_a, i_f, inputs V and ω;
//! `V = R_f·i_f + L_f·di_f/dt`, `V = R_a(i_a)·i_a + L_a·di_a/dt + K(i_f)·ω`, `T_e = K(i_f)·i_a`.
//! The supply current is `i_a + i_f`; power `V·(i_a + i_f)` = losses + shaft + stored rate.
//!
//! Quasi-static inverse: the terminal voltage V in `(0, V_max]` with
//! `R_a(i_a)·i_a + K(V/R_f)·ω = V`, `i_a = T_e/K(V/R_f)`; several voltages may satisfy it where K
//! saturates, the lowest is taken (scan, then a bracketed root search). Field and armature cannot be set apart,
//! so there is no field weakening beyond what the supply voltage does.

use super::config::WoundFieldConfig;
use super::separately_excited::{SeparatelyExcited, SeparatelyExcitedInputs, SeparatelyExcitedState};
use super::{DcInputs, DcLimits, DcOperatingPoint, DcOutputs, SteadyWindings};
use crate::numeric::root::{find_root, first_sign_change};
use crate::params::ParamError;

/// Validated parameters of a shunt-wound DC machine.
#[derive(Debug, Clone, PartialEq)]
pub struct Shunt {
    machine: SeparatelyExcited,
}

/// The continuous states: armature and field current, as for the separately excited machine.
pub type ShuntState = SeparatelyExcitedState;

impl Shunt {
    /// Validates a `[motor]` table of `model = "shunt_dc"`; `field` is its path.
    pub fn from_config(c: &WoundFieldConfig, field: &str) -> Result<Self, ParamError> {
        Ok(Self { machine: SeparatelyExcited::from_config(c, field)? })
    }

    fn inputs(u: &DcInputs) -> SeparatelyExcitedInputs {
        SeparatelyExcitedInputs {
            armature_voltage_v: u.voltage_v,
            field_voltage_v: u.voltage_v,
            speed_radps: u.speed_radps,
        }
    }

    /// `d/dt` of the state (A/s).
    #[inline]
    pub fn derivatives(&self, x: &ShuntState, u: &DcInputs) -> ShuntState {
        self.machine.derivatives(x, &Self::inputs(u))
    }

    /// Torques, currents and the power balance at a state; `terminal_current_a = i_a + i_f`.
    #[inline]
    pub fn outputs(&self, x: &ShuntState, u: &DcInputs) -> DcOutputs {
        let mut o = self.machine.outputs(x, &Self::inputs(u));
        o.terminal_current_a = x.armature_current_a + x.field_current_a;
        o
    }

    /// Derivatives and outputs together (one look-up of each table).
    #[inline]
    pub fn evaluate(&self, x: &ShuntState, u: &DcInputs) -> (ShuntState, DcOutputs) {
        let (d, mut o) = self.machine.evaluate(x, &Self::inputs(u));
        o.terminal_current_a = x.armature_current_a + x.field_current_a;
        (d, o)
    }

    /// Magnetic energy in both windings, J.
    pub fn magnetic_energy_j(&self, x: &ShuntState) -> f64 {
        self.machine.magnetic_energy_j(x)
    }

    /// The equilibrium currents at constant voltage and speed.
    pub fn steady_state(&self, u: &DcInputs) -> Option<ShuntState> {
        self.machine.steady_state(&Self::inputs(u))
    }

    /// The terminal voltage and currents for `torque_nm` at the shaft at `speed_radps` (lowest
    /// voltage that gives it), or `None` beyond `limits` (voltage, armature current).
    pub fn operating_point_for_torque(
        &self,
        torque_nm: f64,
        speed_radps: f64,
        limits: &DcLimits,
    ) -> Option<DcOperatingPoint> {
        if !limits.admit(torque_nm, speed_radps) {
            return None;
        }
        let m = &self.machine;
        let w = speed_radps;
        let te = torque_nm + m.friction().torque_nm(w);
        let rf = m.field_resistance_ohm();
        let residual = |v: f64| {
            let k = m.flux().k(v / rf);
            m.armature().drop_v(te / k) + k * w - v
        };
        let vmax = limits.max_voltage_v;
        let (a, b) = first_sign_change(&residual, vmax * 1e-4, vmax, 400)?;
        let v = if a == b { a } else { find_root(residual, a, b) };
        let i_f = v / rf;
        let k = m.flux().k(i_f);
        let ia = te / k;
        if !(ia.abs() <= limits.max_armature_current_a && v <= vmax) {
            return None;
        }
        let drop = m.armature().drop_v(ia);
        // The armature voltage that balances the armature exactly at this field (equal to v to
        // the root search's resolution), so the power balance closes to rounding.
        let windings = SteadyWindings {
            armature_v_a: (drop + k * w, ia),
            field_v_a: (v, i_f),
            copper_loss_w: (drop * ia, v * i_f),
        };
        Some(DcOperatingPoint::steady(w, torque_nm, te, windings, m.friction().loss_w(w), false))
    }

    /// The separately excited machine this shunt machine is wired from.
    pub fn machine(&self) -> &SeparatelyExcited {
        &self.machine
    }

    /// Rotor inertia, kg·m².
    pub fn rotor_inertia_kgm2(&self) -> f64 {
        self.machine.rotor_inertia_kgm2()
    }
}
