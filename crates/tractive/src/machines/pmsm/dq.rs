//! The permanent-magnet synchronous machine in the rotor (dq) frame. 004 gives the bench
//! machine's parameters (Table 1) and ratings (Table 2) and its friction law (eq. 5), not its
//! equations; these are the standard dq equations of a sinusoidal PMSM:
//!
//! ```text
//! v_d = R_s·i_d + L_d·di_d/dt − ω_e·L_q·i_q                        ω_e = p·ω_m
//! v_q = R_s·i_q + L_q·di_q/dt + ω_e·(L_d·i_d + ψ)
//! T_em = 1.5·p·(ψ·i_q + (L_d − L_q)·i_d·i_q)                      amplitude-invariant Park
//! P_in = 1.5·(v_d·i_d + v_q·i_q)  = P_cu + dW/dt + T_em·ω_m
//! P_cu = 1.5·R_s·(i_d² + i_q²),   W = ½·1.5·(L_d·i_d² + L_q·i_q²)
//! P_fe = 1.5·ω_e²·(λ_d² + λ_q²)/R_fe,  λ_d = L_d·i_d + ψ, λ_q = L_q·i_q   (optional)
//! τ_f  = sign(ω_m)·(τ_f0 + K_f·|ω_m|)                             004 eq. 5 (machines/dc/friction.rs)
//! T_shaft = T_em − P_fe/ω_m − τ_f,   P_shaft = T_shaft·ω_m = T_em·ω_m − P_fe − τ_f·ω_m
//! ```
//!
//! Scaling: amplitude-invariant, so `|i_dq|`, `|v_dq|` are peak phase quantities and the
//! three-phase power carries the factor 1.5 ([`dq_to_abc`], [`abc_to_dq`]); ψ is the peak phase
//! flux linkage, taken from 004's `K_t` (see [`super::flux`]). Motor (load) convention: power
//! into the terminals positive; motoring torque positive.
//!
//! The iron loss is the voltage behind the stator resistance, `ω_e·|λ|`, across an equivalent
//! resistance `R_fe` per phase; it is taken from the shaft as a drag torque `P_fe/ω_m` (which is
//! `1.5·p·ω_e·|λ|²/R_fe`, finite at standstill) rather than by a parallel branch that would add
//! currents, so the terminal equations above stay exact and both modes share it. The friction is
//! the DC machines' `[motor.friction]` model (same keys), whose Coulomb part fades in along a
//! tanh band around standstill so the ODE does not chatter; it is zero at `ω_m = 0`.
//!
//! Assumptions and validity: sinusoidal back-EMF and winding distribution, constant `L_d`,
//! `L_q`, `ψ`, `R_s` (no saturation, no cross-saturation, no temperature or skin effect), no
//! zero-sequence current (star point floating), no cogging torque. Valid up to the current limit
//! the machine was rated for and the speed where the magnets are not demagnetised.

use super::flux;
use crate::machines::dc::Friction;

/// A validated PMSM ([`Pmsm::from_config`](super::Pmsm::from_config) from `[motor]`). SI units, `Copy`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pmsm {
    /// Pole pairs p.
    pub pole_pairs: u32,
    /// Stator resistance per phase R_s, Ω.
    pub stator_resistance_ohm: f64,
    /// d-axis inductance L_d, H.
    pub d_inductance_h: f64,
    /// q-axis inductance L_q, H.
    pub q_inductance_h: f64,
    /// Magnet flux linkage ψ, Wb (peak phase, amplitude-invariant dq).
    pub flux_linkage_wb: f64,
    /// Largest current amplitude `|i_dq|` (peak phase current), A.
    pub max_current_a: f64,
    /// Top mechanical speed, rad/s.
    pub max_speed_radps: f64,
    /// Rotor inertia, kg·m² (used by the simulation's shaft equation, not here).
    pub rotor_inertia_kgm2: f64,
    /// Equivalent iron-loss resistance per phase R_fe, Ω; `None`: no iron loss.
    pub iron_loss_resistance_ohm: Option<f64>,
    /// Shaft friction, 004 eq. 5 (`[motor.friction]`, shared with the DC machines).
    pub friction: Friction,
    /// Current-loop bandwidth of the controller's dq loops (`control/dq_current.rs`), Hz, if given.
    pub current_loop_bandwidth_hz: Option<f64>,
}

/// The continuous states: the dq stator currents (peak phase scaling), A.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PmsmState {
    /// i_d, A.
    pub d_current_a: f64,
    /// i_q, A.
    pub q_current_a: f64,
}

/// The inputs: terminal voltages in the dq frame (peak phase scaling) and the shaft speed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PmsmInputs {
    /// v_d, V.
    pub d_voltage_v: f64,
    /// v_q, V.
    pub q_voltage_v: f64,
    /// Mechanical speed ω_m, rad/s.
    pub speed_radps: f64,
}

/// Where the terminal power goes, W. `input = copper + stored_rate + air_gap` and
/// `air_gap = iron + friction + output`, exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PmsmPowerBalance {
    /// Electrical power into the terminals, `1.5·(v_d·i_d + v_q·i_q)`.
    pub input_w: f64,
    /// Stator copper loss, `1.5·R_s·(i_d² + i_q²)`.
    pub copper_loss_w: f64,
    /// Rate of change of the magnetic energy, `1.5·(L_d·i_d·di_d/dt + L_q·i_q·di_q/dt)`.
    pub stored_rate_w: f64,
    /// Electromagnetic (air-gap) power `T_em·ω_m`.
    pub air_gap_w: f64,
    /// Iron loss (zero without `iron_loss_resistance_ohm`).
    pub iron_loss_w: f64,
    /// Friction loss `τ_f·ω_m`.
    pub friction_loss_w: f64,
    /// Shaft power `T_shaft·ω_m`.
    pub output_w: f64,
}

/// Torques and the power balance at a state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PmsmOutputs {
    /// Electromagnetic torque T_em, N·m.
    pub electromagnetic_torque_nm: f64,
    /// Shaft torque after iron-loss drag and friction, N·m.
    pub shaft_torque_nm: f64,
    /// The power balance.
    pub power: PmsmPowerBalance,
}

impl Pmsm {
    /// Electrical speed ω_e = p·ω_m, rad/s.
    #[inline]
    pub fn electrical_speed_radps(&self, speed_radps: f64) -> f64 {
        f64::from(self.pole_pairs) * speed_radps
    }

    /// The torque constant `1.5·p·ψ`, N·m per A of i_q.
    #[inline]
    pub fn torque_constant_nm_per_a(&self) -> f64 {
        flux::torque_constant_from_flux_linkage(self.flux_linkage_wb, self.pole_pairs)
    }

    /// Flux linkages `(λ_d, λ_q) = (L_d·i_d + ψ, L_q·i_q)`, Wb.
    #[inline]
    pub fn flux_linkages_wb(&self, d_current_a: f64, q_current_a: f64) -> (f64, f64) {
        (self.d_inductance_h * d_current_a + self.flux_linkage_wb, self.q_inductance_h * q_current_a)
    }

    /// `T_em = 1.5·p·(ψ·i_q + (L_d − L_q)·i_d·i_q)`, N·m.
    #[inline]
    pub fn electromagnetic_torque_nm(&self, d_current_a: f64, q_current_a: f64) -> f64 {
        let saliency = self.d_inductance_h - self.q_inductance_h;
        1.5 * f64::from(self.pole_pairs) * (self.flux_linkage_wb + saliency * d_current_a) * q_current_a
    }

    /// The steady-state terminal voltages `(v_d, v_q)` that hold the currents at speed ω_m, V.
    #[inline]
    pub fn steady_voltages_v(&self, d_current_a: f64, q_current_a: f64, speed_radps: f64) -> (f64, f64) {
        let we = self.electrical_speed_radps(speed_radps);
        let (ld, lq) = self.flux_linkages_wb(d_current_a, q_current_a);
        (
            self.stator_resistance_ohm * d_current_a - we * lq,
            self.stator_resistance_ohm * q_current_a + we * ld,
        )
    }

    /// Iron loss at the currents and speed, W (zero without `R_fe`).
    #[inline]
    pub fn iron_loss_w(&self, d_current_a: f64, q_current_a: f64, speed_radps: f64) -> f64 {
        match self.iron_loss_resistance_ohm {
            Some(r_fe) => {
                let we = self.electrical_speed_radps(speed_radps);
                let (ld, lq) = self.flux_linkages_wb(d_current_a, q_current_a);
                1.5 * we * we * (ld * ld + lq * lq) / r_fe
            }
            None => 0.0,
        }
    }

    /// The drag torque of the iron loss, `P_fe/ω_m = 1.5·p·ω_e·|λ|²/R_fe`, N·m (zero at standstill).
    #[inline]
    pub fn iron_loss_torque_nm(&self, d_current_a: f64, q_current_a: f64, speed_radps: f64) -> f64 {
        match self.iron_loss_resistance_ohm {
            Some(r_fe) => {
                let we = self.electrical_speed_radps(speed_radps);
                let (ld, lq) = self.flux_linkages_wb(d_current_a, q_current_a);
                1.5 * f64::from(self.pole_pairs) * we * (ld * ld + lq * lq) / r_fe
            }
            None => 0.0,
        }
    }

    /// Magnetic energy `½·1.5·(L_d·i_d² + L_q·i_q²)`, J (the magnet's own energy is constant and left out).
    #[inline]
    pub fn stored_energy_j(&self, x: &PmsmState) -> f64 {
        0.75 * (self.d_inductance_h * x.d_current_a.powi(2) + self.q_inductance_h * x.q_current_a.powi(2))
    }

    /// `d(i_d, i_q)/dt` from the voltage equations, A/s.
    #[inline]
    pub fn derivatives(&self, x: &PmsmState, u: &PmsmInputs) -> PmsmState {
        let we = self.electrical_speed_radps(u.speed_radps);
        let (ld, lq) = self.flux_linkages_wb(x.d_current_a, x.q_current_a);
        let r = self.stator_resistance_ohm;
        PmsmState {
            d_current_a: (u.d_voltage_v - r * x.d_current_a + we * lq) / self.d_inductance_h,
            q_current_a: (u.q_voltage_v - r * x.q_current_a - we * ld) / self.q_inductance_h,
        }
    }

    /// Torques and the power balance at state `x` with inputs `u`.
    #[inline]
    pub fn outputs(&self, x: &PmsmState, u: &PmsmInputs) -> PmsmOutputs {
        let dx = self.derivatives(x, u);
        let (id, iq, w) = (x.d_current_a, x.q_current_a, u.speed_radps);
        let t_em = self.electromagnetic_torque_nm(id, iq);
        let t_fe = self.iron_loss_torque_nm(id, iq, w);
        let t_f = self.friction.torque_nm(w);
        let t_shaft = t_em - t_fe - t_f;
        PmsmOutputs {
            electromagnetic_torque_nm: t_em,
            shaft_torque_nm: t_shaft,
            power: PmsmPowerBalance {
                input_w: 1.5 * (u.d_voltage_v * id + u.q_voltage_v * iq),
                copper_loss_w: 1.5 * self.stator_resistance_ohm * (id * id + iq * iq),
                stored_rate_w: 1.5
                    * (self.d_inductance_h * id * dx.d_current_a + self.q_inductance_h * iq * dx.q_current_a),
                air_gap_w: t_em * w,
                iron_loss_w: self.iron_loss_w(id, iq, w),
                friction_loss_w: t_f * w,
                output_w: t_shaft * w,
            },
        }
    }

    /// The equilibrium currents for constant `v_d`, `v_q` at speed ω_m: the 2×2 linear system
    /// `[R, −ω_e·L_q; ω_e·L_d, R]·[i_d; i_q] = [v_d; v_q − ω_e·ψ]`, solved in closed form
    /// (its determinant `R² + ω_e²·L_d·L_q` is positive since `R_s > 0`).
    #[inline]
    pub fn steady_state(&self, d_voltage_v: f64, q_voltage_v: f64, speed_radps: f64) -> PmsmState {
        let we = self.electrical_speed_radps(speed_radps);
        let r = self.stator_resistance_ohm;
        let vq = q_voltage_v - we * self.flux_linkage_wb;
        let det = r * r + we * we * self.d_inductance_h * self.q_inductance_h;
        PmsmState {
            d_current_a: (r * d_voltage_v + we * self.q_inductance_h * vq) / det,
            q_current_a: (r * vq - we * self.d_inductance_h * d_voltage_v) / det,
        }
    }
}

/// Amplitude-invariant Park transform of phase quantities `[a, b, c]` at electrical angle θ_e
/// (d axis on the magnet's north pole, q leading by 90°): `x_d = ⅔·Σ x_k·cos(θ_e − k·2π/3)`,
/// `x_q = −⅔·Σ x_k·sin(θ_e − k·2π/3)`. Returns `(x_d, x_q)`.
pub fn abc_to_dq(abc: [f64; 3], electrical_angle_rad: f64) -> (f64, f64) {
    let mut d = 0.0;
    let mut q = 0.0;
    for (k, x) in abc.iter().enumerate() {
        let th = electrical_angle_rad - k as f64 * 2.0 * std::f64::consts::FRAC_PI_3;
        d += x * th.cos();
        q -= x * th.sin();
    }
    (2.0 / 3.0 * d, 2.0 / 3.0 * q)
}

/// The inverse of [`abc_to_dq`] (no zero sequence): `x_k = x_d·cos(θ_k) − x_q·sin(θ_k)` with
/// `θ_k = θ_e − k·2π/3`. The phase amplitude is `|x_dq|`.
pub fn dq_to_abc(d: f64, q: f64, electrical_angle_rad: f64) -> [f64; 3] {
    let mut abc = [0.0; 3];
    for (k, x) in abc.iter_mut().enumerate() {
        let th = electrical_angle_rad - k as f64 * 2.0 * std::f64::consts::FRAC_PI_3;
        *x = d * th.cos() - q * th.sin();
    }
    abc
}
