//! Separately excited DC machine (000 §III.A eq. 4–7; 001 §II.B eq. 3–8, field weakening
//! eq. 15–18). Conventions: `docs/conventions.md`; keys and validation: `docs/machines-dc.md`.
//!
//! States i_a, i_f; inputs V_a, V_f (averaged converter outputs) and the shaft speed ω:
//!
//! - field (000 eq. 4): `V_f = R_f·i_f + L_f·di_f/dt`
//! - armature (000 eq. 5–6): `V_a = R_a(i_a)·i_a + L_a(i_a)·di_a/dt + K(i_f)·ω`, with R_a from
//!   000 Table 1 and `L_a = τ_a·R_a` ([`super::resistance`])
//! - torque (000 eq. 7 with K_t = K_v): `T_e = K(i_f)·i_a`; shaft torque `T_e − T_f(ω)`
//!   ([`super::friction`]); K(i_f) from [`super::flux`] (table, polynomial or 001's `K_m·I_f^α`).
//!
//! Power: `V_a·i_a + V_f·i_f = R_a·i_a² + R_f·i_f² + T_f·ω + T_shaft·ω + d/dt(W_a(i_a) + ½·L_f·i_f²)`.
//!
//! Steady state: `i_f = V_f/R_f`, `R_a(i_a)·i_a = V_a − K(i_f)·ω`.
//!
//! Quasi-static inverse (001 eq. 15–18): below base speed the field is held at
//! `limits.max_field_current_a` (001: 10 A) and `i_a = (T + T_f)/K`. Above the controller's base
//! speed ω_b (`limits.base_speed_radps`; 001: 2000 rpm) the field is weakened to hold the back-EMF
//! at its base-speed value, `K(i_f)·ω = K_max·ω_b`, so `K = K_max·ω_b/ω` and `i_f = K⁻¹(K)` (for
//! 001's `K = K_m·I_f^α`: `i_f = I_f,max·(ω_b/ω)^(1/α)`), which makes the constant-power region of
//! 001 Fig. 3 (`P_max = K_max·ω_b·I_a,max`). Where even that field needs `V_a > limits.max_voltage_v`
//! (no base speed given, or a sagging supply) the field is weakened further, to the strongest field
//! meeting the voltage limit: `R_a(T_e/K)·T_e/K + K·ω = V_max` (001 eq. 18 is this with constant
//! R_a, the larger root in K), then `i_f = K⁻¹(K)`.
//!
//! Assumptions: linear field inductance (000 gives one L_f although K(i_f) saturates), no armature
//! reaction, no iron loss, no stiction; the field converter is separate (its current is not in
//! `terminal_current_a`).

use super::config::WoundFieldConfig;
use super::{
    DcLimits, DcOperatingPoint, DcOutputs, DcPowerBalance, SteadyWindings, flux::FluxConstant,
    friction::Friction, resistance::ArmatureCircuit,
};
use crate::numeric::root::{find_root, first_sign_change};
use crate::params::{self, ParamError};

/// Validated parameters of a separately excited DC machine.
#[derive(Debug, Clone, PartialEq)]
pub struct SeparatelyExcited {
    armature: ArmatureCircuit,
    field_resistance_ohm: f64,
    field_inductance_h: f64,
    flux: FluxConstant,
    friction: Friction,
    rotor_inertia_kgm2: f64,
}

/// The continuous states: winding currents, A.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SeparatelyExcitedState {
    /// Armature current i_a, A (motoring positive).
    pub armature_current_a: f64,
    /// Field current i_f, A.
    pub field_current_a: f64,
}

/// Inputs: the two terminal voltages and the shaft speed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SeparatelyExcitedInputs {
    /// Armature terminal voltage V_a, V.
    pub armature_voltage_v: f64,
    /// Field terminal voltage V_f, V.
    pub field_voltage_v: f64,
    /// Shaft speed ω, rad/s.
    pub speed_radps: f64,
}

impl SeparatelyExcited {
    /// Validates a `[motor]` table of `model = "separately_excited_dc"`; `field` is its path.
    pub fn from_config(c: &WoundFieldConfig, field: &str) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        Ok(Self {
            armature: ArmatureCircuit::from_config(&c.armature_resistance, &c.armature_inductance, field)?,
            field_resistance_ohm: params::positive(&key("field_resistance_ohm"), c.field_resistance_ohm)?,
            field_inductance_h: params::positive(&key("field_inductance_h"), c.field_inductance_h)?,
            flux: FluxConstant::from_config(&c.flux, &key("flux"))?,
            friction: Friction::from_config(&c.friction, &key("friction"))?,
            rotor_inertia_kgm2: params::non_negative(&key("rotor_inertia_kgm2"), c.rotor_inertia_kgm2)?,
        })
    }

    /// `d/dt` of the state (A/s).
    #[inline]
    pub fn derivatives(
        &self,
        x: &SeparatelyExcitedState,
        u: &SeparatelyExcitedInputs,
    ) -> SeparatelyExcitedState {
        self.evaluate(x, u).0
    }

    /// Torques, currents and the power balance at a state.
    #[inline]
    pub fn outputs(&self, x: &SeparatelyExcitedState, u: &SeparatelyExcitedInputs) -> DcOutputs {
        self.evaluate(x, u).1
    }

    /// Derivatives and outputs together, with one look-up of R_a(i_a) and of K(i_f) (the dynamic
    /// mode's right-hand side).
    #[inline(always)]
    pub fn evaluate(
        &self,
        x: &SeparatelyExcitedState,
        u: &SeparatelyExcitedInputs,
    ) -> (SeparatelyExcitedState, DcOutputs) {
        let (ia, i_f, w) = (x.armature_current_a, x.field_current_a, u.speed_radps);
        let k = self.flux.k(i_f);
        let (r_a, l_a) = self.armature.resistance_inductance(ia);
        let emf = k * w;
        let drop = r_a * ia;
        let te = k * ia;
        let tf = self.friction.torque_nm(w);
        let ts = te - tf;
        let field_drop = self.field_resistance_ohm * i_f;
        // The voltages across the inductances, L·di/dt.
        let (v_la, v_lf) = (u.armature_voltage_v - drop - emf, u.field_voltage_v - field_drop);
        let d = SeparatelyExcitedState {
            armature_current_a: v_la / l_a,
            field_current_a: v_lf / self.field_inductance_h,
        };
        let o = DcOutputs {
            electromagnetic_torque_nm: te,
            friction_torque_nm: tf,
            shaft_torque_nm: ts,
            back_emf_v: emf,
            armature_current_a: ia,
            field_current_a: i_f,
            terminal_current_a: ia,
            power: DcPowerBalance {
                electrical_input_w: u.armature_voltage_v * ia + u.field_voltage_v * i_f,
                mechanical_output_w: ts * w,
                armature_copper_loss_w: drop * ia,
                field_copper_loss_w: field_drop * i_f,
                friction_loss_w: tf * w,
                // L·i·di/dt of each winding, from the circuit equations without dividing by L.
                magnetic_stored_rate_w: v_la * ia + v_lf * i_f,
            },
        };
        (d, o)
    }

    /// Magnetic energy in the winding inductances, J: `∫L_a(s)·s ds + ½·L_f·i_f²`.
    pub fn magnetic_energy_j(&self, x: &SeparatelyExcitedState) -> f64 {
        self.armature.stored_energy_j(x.armature_current_a)
            + 0.5 * self.field_inductance_h * x.field_current_a * x.field_current_a
    }

    /// The equilibrium currents at constant voltages and speed (always exists: the armature drop
    /// rises strictly with current).
    pub fn steady_state(&self, u: &SeparatelyExcitedInputs) -> Option<SeparatelyExcitedState> {
        let i_f = u.field_voltage_v / self.field_resistance_ohm;
        let ia = self.armature.current_for_drop(u.armature_voltage_v - self.flux.k(i_f) * u.speed_radps);
        ia.is_finite().then_some(SeparatelyExcitedState { armature_current_a: ia, field_current_a: i_f })
    }

    /// The voltages and currents for `torque_nm` at the shaft at `speed_radps` (001 eq. 15–18,
    /// see the module header), or `None` beyond the limits (armature current, `0 ≤ V_a ≤ V_max`,
    /// no field weak enough).
    pub fn operating_point_for_torque(
        &self,
        torque_nm: f64,
        speed_radps: f64,
        limits: &DcLimits,
    ) -> Option<DcOperatingPoint> {
        if !(limits.admit(torque_nm, speed_radps) && limits.max_field_current_a > 0.0) {
            return None;
        }
        let w = speed_radps;
        let te = torque_nm + self.friction.torque_nm(w);
        let i_f_full = limits.max_field_current_a.min(limits.max_voltage_v / self.field_resistance_ohm);
        let k_full = self.flux.k(i_f_full);
        // Above base speed: the field that holds the back-EMF at K_max·ω_b.
        let (k_top, i_f_top) = if w > limits.base_speed_radps {
            let k = k_full * limits.base_speed_radps / w;
            (k, self.flux.field_current_for(k, i_f_full)?)
        } else {
            (k_full, i_f_full)
        };
        let excess = |k: f64| self.armature.drop_v(te / k) + k * w - limits.max_voltage_v;
        let (k, i_f) = if excess(k_top) <= 0.0 {
            (k_top, i_f_top)
        } else {
            let k = self.weakened_flux(te, w, limits.max_voltage_v, k_top, &excess)?;
            (k, self.flux.field_current_for(k, i_f_full)?)
        };
        let ia = te / k;
        let va = self.armature.drop_v(ia) + k * w;
        if !(va >= 0.0 && ia.abs() <= limits.max_armature_current_a) {
            return None;
        }
        let vf = self.field_resistance_ohm * i_f;
        let windings = SteadyWindings {
            armature_v_a: (va, ia),
            field_v_a: (vf, i_f),
            copper_loss_w: (self.armature.drop_v(ia) * ia, vf * i_f),
        };
        Some(DcOperatingPoint::steady(w, torque_nm, te, windings, self.friction.loss_w(w), k < k_full))
    }

    /// The strongest field `K ≤ k_full` at which the armature voltage for electromagnetic torque
    /// `te` at ω meets `v_max`: the largest root of `excess(K) = R_a(te/K)·te/K + K·ω − V_max`
    /// below `k_full` (where `excess(k_full) > 0`), or `None` when no field is weak enough.
    ///
    /// The drop lies between `R_min·I` and `R_max·I` ([`ArmatureCircuit::resistance_range_ohm`]),
    /// so `excess` lies between two constant-R curves `R·te/K + K·ω − V_max` whose roots are 001
    /// eq. 18's closed form `K = (V ± √(V² − 4ωR·te))/(2ω)`; those roots bound the answer. Where
    /// `excess` provably rises over the bound (above `√(D·te/ω)`, D the largest incremental
    /// resistance) a few root-finder steps finish it; elsewhere a short scan from the top first
    /// finds the largest root's bracket.
    fn weakened_flux(
        &self,
        te: f64,
        w: f64,
        v_max: f64,
        k_full: f64,
        excess: &impl Fn(f64) -> f64,
    ) -> Option<f64> {
        if w <= 0.0 || w.is_nan() {
            return None;
        }
        let roots = |r: f64| {
            let disc = v_max * v_max - 4.0 * w * r * te;
            (disc >= 0.0).then(|| {
                let q = disc.sqrt();
                ((v_max - q) / (2.0 * w), (v_max + q) / (2.0 * w))
            })
        };
        if te <= 0.0 {
            // Generating (or no torque): `excess` rises with K from −∞, one root below k_full.
            let tiny = k_full * 1e-9;
            return (excess(tiny) <= 0.0).then(|| find_root(excess, k_full, tiny));
        }
        let (r_min, r_max) = self.armature.resistance_range_ohm();
        // Above the R_min curve's larger root `excess` is positive; below the R_max curve's larger
        // root (when it has one) it is not: the largest root lies between the two.
        // (Both widened by 1 ppb, so a root on a bound — constant R — stays inside.)
        let (low_min, high_min) = roots(r_min)?;
        let top = (high_min * (1.0 + 1e-9)).min(k_full);
        let bottom = match roots(r_max) {
            Some((_, high_max)) if high_max > 0.0 => high_max * (1.0 - 1e-9),
            // The torque is near the most this speed allows: `excess` can be negative only
            // between the R_min curve's roots.
            _ => (low_min * (1.0 - 1e-9)).max(k_full * 1e-4),
        };
        if bottom >= top || bottom.is_nan() || top.is_nan() {
            return None;
        }
        // d(excess)/dK = ω − (te/K²)·d(drop)/dI ≥ ω − te·D/K² with D the largest incremental
        // resistance: above K = √(D·te/ω) `excess` rises, so the bracket holds one root.
        let rising_from = (self.armature.max_incremental_resistance_ohm() * te / w).sqrt();
        if bottom >= rising_from {
            return (excess(bottom) <= 0.0).then(|| find_root(excess, top, bottom));
        }
        let (a, b) = first_sign_change(excess, top, bottom, 16)?;
        Some(find_root(excess, a, b))
    }

    /// The flux constant K(I_f).
    pub fn flux(&self) -> &FluxConstant {
        &self.flux
    }

    /// The armature circuit R_a, L_a.
    pub fn armature(&self) -> &ArmatureCircuit {
        &self.armature
    }

    /// The friction model.
    pub fn friction(&self) -> &Friction {
        &self.friction
    }

    /// Field resistance R_f, Ω.
    pub fn field_resistance_ohm(&self) -> f64 {
        self.field_resistance_ohm
    }

    /// Field inductance L_f, H.
    pub fn field_inductance_h(&self) -> f64 {
        self.field_inductance_h
    }

    /// Rotor inertia, kg·m².
    pub fn rotor_inertia_kgm2(&self) -> f64 {
        self.rotor_inertia_kgm2
    }
}

#[cfg(test)]
mod tests {
    use super::super::DcMachineConfig;
    use super::*;
    use crate::numeric::bisect::bisect;

    const PARCAR_LIKE: &str = r#"
model = "separately_excited_dc"
rotor_inertia_kgm2 = 0.05
field_resistance_ohm = 2.0
field_inductance_h = 0.2
[armature_resistance]
model = "constant"
resistance_ohm = 0.02
[armature_inductance]
model = "constant"
inductance_h = 2e-4
[flux]
model = "power_law"
coefficient_v_s_per_rad = 0.05
exponent = 0.6
[friction]
coulomb_torque_nm = 0.5
viscous_nm_s_per_rad = 0.002
"#;

    fn machine() -> SeparatelyExcited {
        let c: DcMachineConfig = toml::from_str(PARCAR_LIKE).unwrap();
        match c {
            DcMachineConfig::SeparatelyExcitedDc(w) => SeparatelyExcited::from_config(&w, "motor").unwrap(),
            _ => unreachable!(),
        }
    }

    #[test]
    fn unknown_keys_and_bad_values_are_rejected_with_the_key() {
        let typo = PARCAR_LIKE.replace("field_inductance_h", "field_inductance_mh");
        let e = toml::from_str::<DcMachineConfig>(&typo).unwrap_err().to_string();
        assert!(e.contains("field_inductance_mh"), "{e}");
        let typo = PARCAR_LIKE.replace("exponent = 0.6", "exponent = 0.6\nalpha = 1");
        assert!(toml::from_str::<DcMachineConfig>(&typo).is_err());
        let bad = PARCAR_LIKE.replace("field_resistance_ohm = 2.0", "field_resistance_ohm = -2.0");
        let DcMachineConfig::SeparatelyExcitedDc(w) = toml::from_str(&bad).unwrap() else { unreachable!() };
        let e = SeparatelyExcited::from_config(&w, "motor").unwrap_err();
        assert_eq!(e.field(), "motor.field_resistance_ohm");
    }

    #[test]
    fn operating_points_hold_the_field_below_base_speed_and_weaken_it_above() {
        let m = machine();
        let lim = DcLimits {
            max_voltage_v: 48.0,
            max_armature_current_a: 400.0,
            max_field_current_a: 10.0,
            base_speed_radps: f64::INFINITY,
        };
        let k10 = m.flux().k(10.0);
        // Below base speed: full field, i_a = (T + T_f)/K, and the steady state at those voltages
        // gives back the same currents and shaft torque.
        for (t, w) in [(20.0, 50.0), (5.0, 150.0), (-10.0, 100.0)] {
            let p = m.operating_point_for_torque(t, w, &lim).unwrap();
            assert!(!p.field_weakened);
            assert!((p.field_current_a - 10.0).abs() < 1e-12);
            let te = t + m.friction().torque_nm(w);
            assert!((p.armature_current_a - te / k10).abs() < 1e-9);
            let u = SeparatelyExcitedInputs {
                armature_voltage_v: p.armature_voltage_v,
                field_voltage_v: p.field_voltage_v,
                speed_radps: w,
            };
            let x = m.steady_state(&u).unwrap();
            let o = m.outputs(&x, &u);
            assert!((o.shaft_torque_nm - t).abs() < 1e-9, "{} vs {t}", o.shaft_torque_nm);
            assert!((o.power.electrical_input_w - p.power.electrical_input_w).abs() < 1e-6);
            assert!(p.power.residual_w().abs() < 1e-9 && o.power.residual_w().abs() < 1e-9);
            assert!(o.power.magnetic_stored_rate_w.abs() < 1e-9);
        }
        // Base speed at 20 N·m: V_a(full field) = V_max.
        let te = |w: f64| 20.0 + m.friction().torque_nm(w);
        let w_base = find_root(|w| 0.02 * te(w) / k10 + k10 * w - 48.0, 1.0, 1000.0);
        let below = m.operating_point_for_torque(20.0, w_base * 0.999, &lim).unwrap();
        let above = m.operating_point_for_torque(20.0, w_base * 1.3, &lim).unwrap();
        assert!(!below.field_weakened && above.field_weakened);
        assert!((above.armature_voltage_v - 48.0).abs() < 1e-9);
        assert!(above.field_current_a < 10.0 && above.field_current_a > 1.0);
        // 001 eq. 18 with constant R_a: ω·K² − V·K + R·T_e = 0, larger root.
        let (w, t) = (w_base * 1.3, te(w_base * 1.3));
        let k = (48.0 + (48.0f64.powi(2) - 4.0 * w * 0.02 * t).sqrt()) / (2.0 * w);
        assert!((m.flux().k(above.field_current_a) - k).abs() < 1e-9 * k);
        // Too much torque at too high a speed has no operating point; so has too much current.
        assert!(m.operating_point_for_torque(200.0, 2000.0, &lim).is_none());
        assert!(m.operating_point_for_torque(500.0, 10.0, &lim).is_none());
    }

    #[test]
    fn field_weakening_finds_the_strongest_field_an_exhaustive_scan_finds() {
        // 000's MUEV machine (R_a from Table 1, K(I_f) polynomial) against a fine scan from full
        // field down with bisection, over torques and speeds on both sides of the limit.
        let v = crate::vehicle::Vehicle::load("muev").unwrap();
        let crate::machines::LossModel::Dc(q) = &v.machine.losses else { panic!("muev is a DC machine") };
        let crate::machines::dc::DcMachine::SeparatelyExcited(m) = &q.machine else {
            panic!("separately excited")
        };
        let lim = q.limits;
        let (mut weakened, mut none) = (0, 0);
        for t in (-40..=60).map(|k| f64::from(k) * 0.5) {
            for w in (1..=60).map(|k| f64::from(k) * 10.0) {
                let te = t + m.friction().torque_nm(w);
                let v_max = lim.max_voltage_v;
                let i_f_full = lim.max_field_current_a.min(v_max / m.field_resistance_ohm());
                let k_full = m.flux().k(i_f_full);
                let excess = |k: f64| m.armature().drop_v(te / k) + k * w - v_max;
                let oracle = if excess(k_full) <= 0.0 {
                    Some(k_full)
                } else {
                    first_sign_change(&excess, k_full, k_full * 1e-4, 20_000)
                        .map(|(a, b)| bisect(|k| excess(k) > 0.0, a, b, 200).1)
                };
                let got = m.operating_point_for_torque(t, w, &lim);
                let within_current = |k: f64| (te / k).abs() <= lim.max_armature_current_a;
                match (
                    oracle.filter(|&k| within_current(k) && m.armature().drop_v(te / k) + k * w >= 0.0),
                    got,
                ) {
                    (Some(k), Some(p)) => {
                        let k_got = m.flux().k(p.field_current_a);
                        assert!((k_got - k).abs() < 1e-7 * k, "T {t} ω {w}: K {k_got} vs {k}");
                        weakened += usize::from(p.field_weakened);
                    }
                    (None, None) => none += 1,
                    (o, g) => panic!("T {t} ω {w}: scan {o:?}, solve {:?}", g.map(|p| p.field_current_a)),
                }
            }
        }
        assert!(weakened > 100 && none > 100, "{weakened} weakened, {none} infeasible");
    }
}
