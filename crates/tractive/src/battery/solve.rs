//! Terminal power → current, for a pack that at a given state is `V(I) = a − b·I` (both models
//! here are: Rint with `a = V_OC(z)`, `b = R`, 003 eq. 7; Shepherd with `a = E₀ − K·f·it`,
//! `b = K·f + R`, `f = Q/(Q − it)`, 000 eq. 19; scaled to the pack by `a·s`, `b·s/p`).
//!
//! ```text
//! P = V·I = a·I − b·I²   ⇒   b·I² − a·I + P = 0
//! I = 2P / (a + √(a² − 4bP))              the root of smaller |I|, stable also at b = 0
//! P_peak = a²/(4b)  at  I_peak = a/(2b)   (beyond it more current gives less power)
//! ```
//!
//! Discharge (`P > 0`) is bounded by the current limit, `I_peak`, and the voltage floor
//! (`I_v = (a − V_min)/b`); `P(I)` rises monotonically up to the smallest of these, so the most
//! power is `P` at that current, and the demand is met exactly below it and limited (flagged) above.
//! Charge (`P < 0`) is bounded by the charge current limit (or the smaller current at which the
//! SOC taper's power limit is reached, `limits.rs`): `|P| = J·(a + b·J)` with `J = −I`,
//! solved as `J = 2|P|/(a + √(a² + 4b|P|))` (or `(−a + √…)/(2b)` when `a < 0`).
//!
//! Models that are not affine in current would need a bracketed root finder
//! (`numeric::root::find_root_checked`). Neither model here needs it in the time loop
//! (Peukert's law changes only the charge counted, `peukert.rs`), so the pack uses the closed
//! form; `Pack::solve_power_iterative` runs the same limits through that root finder on the cell
//! equations themselves, and the tests check that the two agree.

use super::{BatteryLimit, PowerSolution};

/// A pack at one state, `V = ocv − resistance·I`, with its limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Affine {
    /// `a`, V.
    pub(crate) ocv_v: f64,
    /// `b ≥ 0`, Ω.
    pub(crate) resistance_ohm: f64,
    /// Discharge current limit, A, > 0.
    pub(crate) max_discharge_current_a: f64,
    /// Charge current limit (magnitude), A, ≥ 0: the configured one, or less where the SOC
    /// taper's power limit binds first.
    pub(crate) max_charge_current_a: f64,
    /// What `max_charge_current_a` stands for (`ChargeCurrent` or `ChargePower`).
    pub(crate) charge_limit: BatteryLimit,
    /// Terminal voltage floor, V (`−∞`: none).
    pub(crate) min_voltage_v: f64,
    /// `false` when the cells are empty (SOC ≤ 0): no discharge at all.
    pub(crate) can_discharge: bool,
}

impl Affine {
    /// The largest discharge current allowed now, the power there, and what sets it.
    pub(crate) fn discharge_capability(&self) -> (f64, f64, BatteryLimit) {
        let (a, b) = (self.ocv_v, self.resistance_ohm);
        if !self.can_discharge {
            return (0.0, 0.0, BatteryLimit::Depleted);
        }
        if a <= self.min_voltage_v {
            return (0.0, 0.0, BatteryLimit::MinVoltage);
        }
        if a <= 0.0 {
            return (0.0, 0.0, BatteryLimit::Depleted);
        }
        let mut i = self.max_discharge_current_a;
        let mut limit = BatteryLimit::DischargeCurrent;
        if b > 0.0 {
            let i_peak = a / (2.0 * b);
            if i_peak < i {
                i = i_peak;
                limit = BatteryLimit::MaxPower;
            }
            let i_v = (a - self.min_voltage_v) / b;
            if i_v < i {
                i = i_v;
                limit = BatteryLimit::MinVoltage;
            }
        }
        (i, i * (a - b * i), limit)
    }

    /// The most power that can be put in now (magnitude), W.
    pub(crate) fn charge_capability_w(&self) -> f64 {
        let j = self.max_charge_current_a;
        (j * (self.ocv_v + self.resistance_ohm * j)).max(0.0)
    }

    /// The solution at current `i`.
    #[inline]
    pub(crate) fn at_current(&self, i: f64, limit: Option<BatteryLimit>) -> PowerSolution {
        let v = self.ocv_v - self.resistance_ohm * i;
        PowerSolution {
            current_a: i,
            voltage_v: v,
            power_w: v * i,
            open_circuit_voltage_v: self.ocv_v,
            loss_w: (self.ocv_v - v) * i,
            limit,
        }
    }

    /// Closed-form solve of `V(I)·I = power_w` within the limits.
    pub(crate) fn solve(&self, power_w: f64) -> PowerSolution {
        let (a, b) = (self.ocv_v, self.resistance_ohm);
        if power_w.is_nan() {
            return self.at_current(0.0, Some(BatteryLimit::InvalidDemand));
        }
        if power_w == 0.0 {
            return self.at_current(0.0, None);
        }
        if power_w > 0.0 {
            let (i_max, p_max, limit) = self.discharge_capability();
            if power_w > p_max {
                return self.at_current(i_max, Some(limit));
            }
            if power_w == p_max {
                // At the peak of P(I) the root is double and the formula below only good to
                // √ε in current; the answer is known.
                return self.at_current(i_max, None);
            }
            let disc = (a * a - 4.0 * b * power_w).max(0.0);
            let i = 2.0 * power_w / (a + disc.sqrt());
            return self.at_current(i.min(i_max), None);
        }
        let p = -power_w;
        let j_max = self.max_charge_current_a;
        let p_max = self.charge_capability_w();
        if p_max <= 0.0 {
            // The terminal voltage at the charge limit is not positive (a Shepherd pack far past
            // empty): no current can put power in.
            return self.at_current(0.0, Some(self.charge_limit));
        }
        if p > p_max {
            return self.at_current(-j_max, Some(self.charge_limit));
        }
        let root = (a * a + 4.0 * b * p).sqrt();
        // With a < 0, p_max > 0 implies b > 0, and −a + root has no cancellation.
        let j = if a >= 0.0 { 2.0 * p / (a + root) } else { (root - a) / (2.0 * b) };
        self.at_current(-j.min(j_max), None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pack(a: f64, b: f64) -> Affine {
        Affine {
            ocv_v: a,
            resistance_ohm: b,
            max_discharge_current_a: 300.0,
            max_charge_current_a: 100.0,
            charge_limit: BatteryLimit::ChargeCurrent,
            min_voltage_v: f64::NEG_INFINITY,
            can_discharge: true,
        }
    }

    #[test]
    fn closed_form_inverts_power_and_respects_the_peak() {
        let p = pack(36.0, 0.04);
        for demand in [1.0, 100.0, 1000.0, 5000.0, 7199.0, -1.0, -3000.0, -3999.0] {
            let s = p.solve(demand);
            assert_eq!(s.limit, None, "{demand}");
            assert!((s.power_w - demand).abs() <= 1e-12 * demand.abs(), "{demand}: {s:?}");
            assert!(s.loss_w >= 0.0);
        }
        let s = p.solve(1e9);
        assert_eq!((s.current_a, s.limit), (300.0, Some(BatteryLimit::DischargeCurrent)));
        assert_eq!(p.solve(-1e9).limit, Some(BatteryLimit::ChargeCurrent));
        let s = pack(36.0, 0.1).solve(1e9);
        assert_eq!((s.current_a, s.limit), (180.0, Some(BatteryLimit::MaxPower)));
        assert!((s.power_w - 36.0 * 36.0 / 0.4).abs() < 1e-9);
    }

    #[test]
    fn ideal_source_and_negative_ocv_are_handled() {
        let s = pack(36.0, 0.0).solve(3600.0);
        assert_eq!(s.current_a, 100.0);
        assert_eq!(s.loss_w, 0.0);
        let s = pack(-5.0, 0.1).solve(100.0);
        assert_eq!((s.current_a, s.limit), (0.0, Some(BatteryLimit::Depleted)));
        let s = pack(-5.0, 0.1).solve(-100.0);
        assert!(s.current_a < 0.0 && (s.power_w + 100.0).abs() < 1e-9, "{s:?}");
        let s = pack(-5.0, 0.0).solve(-100.0);
        assert!(s.current_a == 0.0 && s.limit.is_some());
        let s = pack(36.0, 0.04).solve(f64::NAN);
        assert_eq!((s.current_a, s.limit), (0.0, Some(BatteryLimit::InvalidDemand)));
    }
}
