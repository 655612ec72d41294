//! Field-oriented current references for a torque request: maximum torque per ampere (MTPA)
//! below base speed, field weakening on the voltage limit above it, and the current limit —
//! and the torque envelope those limits leave at a speed and bus voltage.
//!
//! ```text
//! limits (steady state, dq.rs voltages):   i_d² + i_q² ≤ I_max²
//!                                          |v(i)|² = (R·i_d − ω_e·L_q·i_q)² + (R·i_q + ω_e·(L_d·i_d + ψ))² ≤ V_max²
//!                                          V_max = V_dc/√3      (SVPWM linear range, power/inverter.rs)
//! MTPA at |i| = I:   i_d = −2·ΔL·I²/(ψ + √(ψ² + 8·ΔL²·I²)),  ΔL = L_q − L_d   (i_d = 0 for L_d = L_q)
//! field weakening:   on T(i) = T*, the point closest to MTPA with |v| = V_max
//! envelope:          T_max(ω, V_dc) = max T(i) over both limits
//! ```
//!
//! The request is met on the MTPA curve while its voltage fits; otherwise along the constant-
//! torque curve towards negative `i_d` to the voltage limit (the least current that meets the
//! request within it); if the request exceeds the envelope, the envelope point is returned and
//! the reference says so ([`FocRegion::Limited`]). Generating requests (`T* < 0`) are mirrored
//! (`i_q < 0`); with `R_s > 0` their voltage limit is slacker than motoring's.
//!
//! Method: the voltage-feasible set is an ellipse (the voltage is affine in the currents), the
//! current-feasible set a disk; their intersection is convex, so the largest feasible `|i_q|` at
//! each `i_d` is concave in `i_d` and `T = 1.5·p·(ψ + (L_d − L_q)·i_d)·|i_q|` is log-concave along
//! it. The envelope is therefore found by golden-section search over `i_d` inside the interval
//! where the intersection is non-empty (itself from a golden-section and two bisections), field
//! weakening by a bisection on the constant-torque curve. A fixed number of iterations, no
//! allocation; the returned point satisfies both limits (the bisections keep the feasible end),
//! to rounding, except in [`FocRegion::Uncontrollable`], where none can. Assumes `ψ + (L_d − L_q)·i_d > 0` over the current disk (true for every
//! magnet machine with `ψ > (L_d − L_q)·I_max`); does not model overmodulation or the voltage
//! margin a real drive keeps for its current loops.

use super::dq::Pmsm;
use crate::numeric::bisect::bisect;
use crate::numeric::golden::golden_max;
use crate::power::inverter::linear_modulation_limit_v;

const GOLDEN_STEPS: usize = 90;
const BISECTION_STEPS: usize = 64;

/// Which limit shaped a current reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FocRegion {
    /// On the MTPA curve: the request is met with the least current.
    Mtpa,
    /// On the voltage limit with extra negative `i_d`: the request is met.
    FieldWeakening,
    /// The request exceeds the envelope: the envelope point (most torque of that sign) instead.
    Limited,
    /// No current within `I_max` keeps the voltage within `V_max` (back-EMF beyond the bus even
    /// with full field weakening): the reference holds `i_q = 0` and the most negative useful `i_d`.
    Uncontrollable,
}

/// Current references and the electromagnetic torque they produce in steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentReference {
    /// i_d*, A (peak phase scaling).
    pub d_current_a: f64,
    /// i_q*, A.
    pub q_current_a: f64,
    /// `T_em(i_d*, i_q*)`, N·m — the request unless `region` is `Limited` or `Uncontrollable`.
    pub torque_nm: f64,
    /// The limit that shaped the reference.
    pub region: FocRegion,
}

/// The operating conditions of one search: speeds, limits and the sign of the torque.
#[derive(Debug, Clone, Copy)]
struct Frame {
    speed_radps: f64,
    we: f64,
    v_max: f64,
    i_max: f64,
    sign: f64,
}

impl Pmsm {
    fn frame(&self, speed_radps: f64, dc_voltage_v: f64, sign: f64) -> Frame {
        Frame {
            speed_radps,
            we: self.electrical_speed_radps(speed_radps),
            v_max: linear_modulation_limit_v(dc_voltage_v),
            i_max: self.max_current_a,
            sign,
        }
    }

    /// `1.5·p·(ψ + (L_d − L_q)·i_d)`: torque per unit `i_q` at this `i_d`, N·m/A.
    #[inline]
    fn torque_per_q_amp(&self, d_current_a: f64) -> f64 {
        1.5 * f64::from(self.pole_pairs)
            * (self.flux_linkage_wb + (self.d_inductance_h - self.q_inductance_h) * d_current_a)
    }

    #[inline]
    fn voltage_sq(&self, f: &Frame, d_current_a: f64, q_current_a: f64) -> f64 {
        let (vd, vq) = self.steady_voltages_v(d_current_a, q_current_a, f.speed_radps);
        vd * vd + vq * vq
    }

    /// The `i_d` range of the voltage ellipse intersected with `[−I_max, I_max]`.
    fn d_range(&self, f: &Frame) -> (f64, f64) {
        let (r, lq, we) = (self.stator_resistance_ohm, self.q_inductance_h, f.we);
        let det = r * r + we * we * self.d_inductance_h * lq;
        let centre = -we * we * lq * self.flux_linkage_wb / det;
        let half = f.v_max * (r * r + we * we * lq * lq).sqrt() / det;
        ((centre - half).max(-f.i_max), (centre + half).min(f.i_max))
    }

    /// At `i_d`, the feasible `|i_q|` interval `[max(lo_v, 0), min(hi_v, √(I² − i_d²))]`, where
    /// `lo_v..hi_v` solves `|v|² ≤ V_max²` for `i_q = sign·j`. May be empty (`lo > hi`).
    fn q_window(&self, f: &Frame, d_current_a: f64) -> (f64, f64) {
        let (r, we) = (self.stator_resistance_ohm, f.we);
        let lambda_d = self.d_inductance_h * d_current_a + self.flux_linkage_wb;
        let a = r * r + we * we * self.q_inductance_h * self.q_inductance_h;
        let b = f.sign
            * r
            * we
            * (self.flux_linkage_wb + (self.d_inductance_h - self.q_inductance_h) * d_current_a);
        let c = r * r * d_current_a * d_current_a + we * we * lambda_d * lambda_d;
        let root = (b * b - a * (c - f.v_max * f.v_max)).max(0.0).sqrt();
        let disk = (f.i_max * f.i_max - d_current_a * d_current_a).max(0.0).sqrt();
        (((-b - root) / a).max(0.0), ((-b + root) / a).min(disk))
    }

    /// MTPA currents `(i_d, i_q ≥ 0)` at current amplitude `I`, A.
    #[inline]
    fn mtpa_at_current(&self, current_a: f64) -> (f64, f64) {
        let dl = self.q_inductance_h - self.d_inductance_h;
        let psi = self.flux_linkage_wb;
        let i2 = current_a * current_a;
        let id = -2.0 * dl * i2 / (psi + (psi * psi + 8.0 * dl * dl * i2).sqrt());
        (id, (i2 - id * id).max(0.0).sqrt())
    }

    /// MTPA currents `(i_d, i_q)` for an electromagnetic torque (any sign; no limits), A.
    pub fn mtpa_currents(&self, torque_nm: f64) -> (f64, f64) {
        let t = torque_nm.abs();
        let kt = self.torque_constant_nm_per_a();
        let (id, iq) = if self.d_inductance_h == self.q_inductance_h {
            (0.0, t / kt)
        } else {
            // T_MTPA(I) is increasing and ≥ k_t·I, so I lies in [0, t/k_t].
            let below = |i: f64| {
                let (d, q) = self.mtpa_at_current(i);
                self.torque_per_q_amp(d) * q < t
            };
            let (_, hi) = bisect(below, 0.0, t / kt, BISECTION_STEPS);
            let (d, _) = self.mtpa_at_current(hi);
            (d, t / self.torque_per_q_amp(d))
        };
        (id, iq.copysign(if torque_nm < 0.0 { -1.0 } else { 1.0 }))
    }

    /// The envelope point for the frame's torque sign: `(i_d, i_q, T_em)`, or `None` when no
    /// current satisfies both limits.
    fn envelope_point(&self, f: &Frame) -> Option<(f64, f64, f64)> {
        let (id, j) = self.mtpa_at_current(f.i_max);
        if self.voltage_sq(f, id, f.sign * j) <= f.v_max * f.v_max {
            return Some((id, f.sign * j, f.sign * self.torque_per_q_amp(id) * j));
        }
        let (lo, hi) = self.d_range(f);
        if lo > hi {
            return None;
        }
        let gap = |x: f64| {
            let (a, b) = self.q_window(f, x);
            b - a
        };
        let widest = golden_max(gap, lo, hi, GOLDEN_STEPS);
        if gap(widest) < 0.0 {
            return None;
        }
        let feasible = |x: f64| gap(x) >= 0.0;
        let left = if feasible(lo) { lo } else { bisect(feasible, widest, lo, BISECTION_STEPS).0 };
        let right = if feasible(hi) { hi } else { bisect(feasible, widest, hi, BISECTION_STEPS).0 };
        let torque = |x: f64| self.torque_per_q_amp(x) * self.q_window(f, x).1;
        let best = [golden_max(torque, left, right, GOLDEN_STEPS), left, right]
            .into_iter()
            .fold(widest, |b, x| if torque(x) > torque(b) { x } else { b });
        let j = self.q_window(f, best).1;
        Some((best, f.sign * j, f.sign * self.torque_per_q_amp(best) * j))
    }

    /// The most motoring electromagnetic torque at mechanical speed ω_m and bus voltage V_dc
    /// within the current and voltage limits, N·m (0 where no current is feasible).
    pub fn max_torque_nm(&self, speed_radps: f64, dc_voltage_v: f64) -> f64 {
        self.envelope_point(&self.frame(speed_radps, dc_voltage_v, 1.0)).map_or(0.0, |e| e.2)
    }

    /// The most generating electromagnetic torque (magnitude) at ω_m and V_dc, N·m.
    pub fn max_regen_torque_nm(&self, speed_radps: f64, dc_voltage_v: f64) -> f64 {
        self.envelope_point(&self.frame(speed_radps, dc_voltage_v, -1.0)).map_or(0.0, |e| -e.2)
    }

    /// Current references for an electromagnetic torque request at ω_m on a bus V_dc.
    pub fn current_reference(&self, torque_nm: f64, speed_radps: f64, dc_voltage_v: f64) -> CurrentReference {
        let sign = if torque_nm < 0.0 { -1.0 } else { 1.0 };
        let f = self.frame(speed_radps, dc_voltage_v, sign);
        let t = torque_nm.abs();
        let Some((ed, eq, et)) = self.envelope_point(&f) else {
            // The i_d (with i_q = 0) of least voltage: minimises (R·i_d)² + ω_e²·(L_d·i_d + ψ)².
            let (r, ld, we) = (self.stator_resistance_ohm, self.d_inductance_h, f.we);
            let id =
                (-we * we * ld * self.flux_linkage_wb / (r * r + we * we * ld * ld)).clamp(-f.i_max, f.i_max);
            return CurrentReference {
                d_current_a: id,
                q_current_a: 0.0,
                torque_nm: 0.0,
                region: FocRegion::Uncontrollable,
            };
        };
        let limited =
            CurrentReference { d_current_a: ed, q_current_a: eq, torque_nm: et, region: FocRegion::Limited };
        if t >= et.abs() {
            return limited;
        }
        let (id_m, iq_m) = self.mtpa_currents(torque_nm);
        let v2 = f.v_max * f.v_max;
        if self.voltage_sq(&f, id_m, iq_m) <= v2 {
            return CurrentReference {
                d_current_a: id_m,
                q_current_a: iq_m,
                torque_nm: self.electromagnetic_torque_nm(id_m, iq_m),
                region: FocRegion::Mtpa,
            };
        }
        // Along T = T*: i_q(i_d) = T*/(1.5·p·(ψ + (L_d − L_q)·i_d)); excess voltage h(i_d).
        let iq_of = |x: f64| torque_nm / self.torque_per_q_amp(x);
        let excess = |x: f64| self.voltage_sq(&f, x, iq_of(x)) - v2;
        let (lo, _) = self.d_range(&f);
        let lo = lo.min(id_m);
        let deepest = golden_max(|x| -excess(x), lo, id_m, GOLDEN_STEPS);
        if excess(deepest) > 0.0 {
            return limited;
        }
        let id = bisect(|x| excess(x) <= 0.0, deepest, id_m, BISECTION_STEPS).0;
        let iq = iq_of(id);
        if id * id + iq * iq > f.i_max * f.i_max * (1.0 + 1e-12) {
            return limited;
        }
        CurrentReference {
            d_current_a: id,
            q_current_a: iq,
            torque_nm: self.electromagnetic_torque_nm(id, iq),
            region: FocRegion::FieldWeakening,
        }
    }
}
