//! The armature circuit of a wound-field DC machine: resistance R_a(I_a) and inductance L_a(I_a).
//!
//! - R_a is constant or a table of |I_a| (000 Table 1: 0.0602 Ω at 20.6 A … 0.02625 Ω at 160 A,
//!   measured as V_a/I_a with the field near zero, so it is a chord resistance that includes the
//!   brush drop). The voltage drop is `u_R = R_a(|i|)·i`, the loss `R_a(|i|)·i²`. The table must
//!   make the drop rise with current (checked), so the steady state has one current per voltage.
//! - L_a is constant or `L_a = τ_a·R_a(|i|)` (000: τ_a = 2.4 ms from a start-up transient).
//!   The circuit equation is `v = R_a(i)·i + L_a(i)·di/dt + E`, so L_a is an incremental
//!   inductance and the stored magnetic energy is `W(i) = ∫₀^|i| L_a(s)·s ds` (= ½·L_a·i² when
//!   constant); its rate `L_a(i)·i·di/dt` is the stored-power term of the balance.
//!
//! Validity: the table's range (000: 20.6–160 A); below and above it R_a is held at the end
//! values. No temperature dependence.

use super::config::{ArmatureInductanceConfig, ArmatureResistanceConfig};
use crate::params::{self, ParamError};
use crate::table::Table1;

/// Armature resistance, Ω.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmatureResistance {
    /// One value.
    Constant(f64),
    /// R_a(|I_a|), linear, clamped.
    Table(Table1),
}

/// Armature inductance, H.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmatureInductance {
    /// One value, H.
    Constant(f64),
    /// `L_a = τ_a·R_a(|I_a|)`; the time constant τ_a in s.
    TimeConstant(f64),
}

/// A validated armature circuit.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmatureCircuit {
    resistance: ArmatureResistance,
    inductance: ArmatureInductance,
    /// The largest incremental resistance `d(R_a(i)·i)/di` over all currents, Ω.
    max_incremental_ohm: f64,
}

impl ArmatureCircuit {
    /// Validates `[<field>.armature_resistance]` and `[<field>.armature_inductance]`
    /// (`field` is e.g. `motor`).
    pub fn from_config(
        r: &ArmatureResistanceConfig,
        l: &ArmatureInductanceConfig,
        field: &str,
    ) -> Result<Self, ParamError> {
        let rkey = format!("{field}.armature_resistance");
        let resistance = match r {
            ArmatureResistanceConfig::Constant { resistance_ohm } => ArmatureResistance::Constant(
                params::positive(&format!("{rkey}.resistance_ohm"), *resistance_ohm)?,
            ),
            ArmatureResistanceConfig::Table { current_a, resistance_ohm } => {
                let t = Table1::new(&rkey, current_a.clone(), resistance_ohm.clone())?;
                if t.x()[0] < 0.0 {
                    return Err(ParamError::OutOfRange {
                        field: format!("{rkey}.current_a[0]"),
                        value: t.x()[0],
                        allowed: ">= 0".into(),
                    });
                }
                if let Some(i) = t.y().iter().position(|&v| v <= 0.0) {
                    return Err(ParamError::OutOfRange {
                        field: format!("{rkey}.resistance_ohm[{i}]"),
                        value: t.y()[i],
                        allowed: "> 0".into(),
                    });
                }
                // On a segment R = a + m·s, the drop's slope a + 2·m·s is smallest at an end.
                for k in 0..t.x().len().saturating_sub(1) {
                    let (x0, x1, y0, y1) = (t.x()[k], t.x()[k + 1], t.y()[k], t.y()[k + 1]);
                    let m = (y1 - y0) / (x1 - x0);
                    let a = y0 - m * x0;
                    if a + 2.0 * m * x0 <= 0.0 || a + 2.0 * m * x1 <= 0.0 {
                        return Err(ParamError::invalid(
                            &rkey,
                            format!(
                                "the drop R_a(I)·I must rise with current; it falls between {x0} A and {x1} A"
                            ),
                        ));
                    }
                }
                ArmatureResistance::Table(t)
            }
        };
        let lkey = format!("{field}.armature_inductance");
        let inductance = match l {
            ArmatureInductanceConfig::Constant { inductance_h } => ArmatureInductance::Constant(
                params::positive(&format!("{lkey}.inductance_h"), *inductance_h)?,
            ),
            ArmatureInductanceConfig::TimeConstant { time_constant_s } => ArmatureInductance::TimeConstant(
                params::positive(&format!("{lkey}.time_constant_s"), *time_constant_s)?,
            ),
        };
        let max_incremental_ohm = match &resistance {
            ArmatureResistance::Constant(r) => *r,
            // On a segment R = a + m·s the slope a + 2·m·s is largest at an end; beyond the table R
            // is held, the slope is R there.
            ArmatureResistance::Table(t) => {
                let (x, y) = (t.x(), t.y());
                let mut max = y[0].max(y[y.len() - 1]);
                for k in 0..x.len().saturating_sub(1) {
                    let m = (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
                    let a = y[k] - m * x[k];
                    max = max.max(a + 2.0 * m * x[k]).max(a + 2.0 * m * x[k + 1]);
                }
                max
            }
        };
        Ok(Self { resistance, inductance, max_incremental_ohm })
    }

    /// R_a at current `i` (A), Ω.
    #[inline]
    pub fn resistance_ohm(&self, i: f64) -> f64 {
        match &self.resistance {
            ArmatureResistance::Constant(r) => *r,
            ArmatureResistance::Table(t) => t.eval(i.abs()),
        }
    }

    /// `(R_a(|i|), L_a(|i|))` from one lookup.
    #[inline]
    pub fn resistance_inductance(&self, i: f64) -> (f64, f64) {
        let r = self.resistance_ohm(i);
        let l = match self.inductance {
            ArmatureInductance::Constant(l) => l,
            ArmatureInductance::TimeConstant(tau) => tau * r,
        };
        (r, l)
    }

    /// The smallest and largest R_a over all currents, Ω (a table holds its end values beyond
    /// its range): the drop lies between `R_min·|i|` and `R_max·|i|`.
    pub fn resistance_range_ohm(&self) -> (f64, f64) {
        match &self.resistance {
            ArmatureResistance::Constant(r) => (*r, *r),
            ArmatureResistance::Table(t) => t.value_range(),
        }
    }

    /// The largest incremental resistance `d(R_a(i)·i)/di` over all currents, Ω.
    pub fn max_incremental_resistance_ohm(&self) -> f64 {
        self.max_incremental_ohm
    }

    /// The resistive drop `R_a(|i|)·i`, V (odd in `i`).
    #[inline]
    pub fn drop_v(&self, i: f64) -> f64 {
        self.resistance_ohm(i) * i
    }

    /// L_a at current `i`, H.
    #[inline]
    pub fn inductance_h(&self, i: f64) -> f64 {
        match self.inductance {
            ArmatureInductance::Constant(l) => l,
            ArmatureInductance::TimeConstant(tau) => tau * self.resistance_ohm(i),
        }
    }

    /// Stored magnetic energy `∫₀^|i| L_a(s)·s ds`, J (exact for the piecewise-linear table).
    pub fn stored_energy_j(&self, i: f64) -> f64 {
        let i = i.abs();
        match self.inductance {
            ArmatureInductance::Constant(l) => 0.5 * l * i * i,
            ArmatureInductance::TimeConstant(tau) => tau * self.resistance_moment(i),
        }
    }

    /// `∫₀^i R_a(s)·s ds` for `i ≥ 0`.
    fn resistance_moment(&self, i: f64) -> f64 {
        match &self.resistance {
            ArmatureResistance::Constant(r) => 0.5 * r * i * i,
            ArmatureResistance::Table(t) => {
                let (x, y) = (t.x(), t.y());
                let n = x.len();
                // Held at y[0] below x[0].
                let mut acc = 0.5 * y[0] * x[0].min(i).powi(2);
                for k in 0..n - 1 {
                    if i <= x[k] {
                        return acc;
                    }
                    let (s1, s2) = (x[k], i.min(x[k + 1]));
                    let m = (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
                    let a = y[k] - m * x[k];
                    acc += 0.5 * a * (s2 * s2 - s1 * s1) + m * (s2.powi(3) - s1.powi(3)) / 3.0;
                }
                if i > x[n - 1] {
                    acc += 0.5 * y[n - 1] * (i * i - x[n - 1] * x[n - 1]);
                }
                acc
            }
        }
    }

    /// The current whose drop is `v`, A (odd; NaN for a non-finite `v`): exact, from the
    /// segment of the table the drop falls on (`R = a + m·s` there, so `m·i² + a·i = |v|`).
    pub fn current_for_drop(&self, v: f64) -> f64 {
        if let ArmatureResistance::Constant(r) = self.resistance {
            return v / r;
        }
        if !v.is_finite() {
            return f64::NAN;
        }
        let ArmatureResistance::Table(t) = &self.resistance else { unreachable!() };
        let (x, y) = (t.x(), t.y());
        let n = x.len();
        let u = v.abs();
        let i = if u <= y[0] * x[0] {
            u / y[0]
        } else if u >= y[n - 1] * x[n - 1] {
            u / y[n - 1]
        } else {
            // The drop rises with current (validated): the first breakpoint whose drop reaches u.
            let k = (1..n).find(|&k| y[k] * x[k] >= u).unwrap_or(n - 1) - 1;
            let m = (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
            let a = y[k] - m * x[k];
            // The root of m·i² + a·i − u = 0 with a + 2·m·i > 0, in the form that keeps its digits.
            2.0 * u / (a + (a * a + 4.0 * m * u).sqrt())
        };
        if v < 0.0 { -i } else { i }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table1() -> ArmatureCircuit {
        // 000 Table 1.
        let i = vec![20.6, 30.0, 40.0, 60.0, 70.0, 80.0, 90.0, 100.0, 147.0, 160.0];
        let v = [1.24, 1.575, 1.86, 2.3, 2.65, 2.8, 3.05, 3.35, 4.0, 4.2];
        let r = i.iter().zip(v).map(|(i, v)| v / i).collect();
        ArmatureCircuit::from_config(
            &ArmatureResistanceConfig::Table { current_a: i, resistance_ohm: r },
            &ArmatureInductanceConfig::TimeConstant { time_constant_s: 2.4e-3 },
            "motor",
        )
        .unwrap()
    }

    #[test]
    fn table_1_drop_inverse_and_stored_energy() {
        let a = table1();
        // The table's own points come back: 100 A → 3.35 V.
        assert!((a.drop_v(100.0) - 3.35).abs() < 1e-12);
        assert!((a.drop_v(-100.0) + 3.35).abs() < 1e-12);
        for v in [0.3, 1.24, 2.0, 3.35, 4.2, 6.0, -2.5] {
            assert!((a.drop_v(a.current_for_drop(v)) - v).abs() < 1e-12, "{v}");
        }
        assert!((a.inductance_h(100.0) - 2.4e-3 * 0.0335).abs() < 1e-15);
        // The stored energy against a fine midpoint quadrature of L(s)·s.
        for i in [10.0, 20.6, 55.0, 150.0, 200.0] {
            let n = 200_000;
            let h = i / n as f64;
            let q: f64 = (0..n).map(|k| (k as f64 + 0.5) * h).map(|s| a.inductance_h(s) * s * h).sum();
            assert!((a.stored_energy_j(i) - q).abs() < 1e-9 * q, "{i}: {} vs {q}", a.stored_energy_j(i));
        }
    }

    #[test]
    fn a_falling_drop_is_rejected() {
        let e = ArmatureCircuit::from_config(
            &ArmatureResistanceConfig::Table { current_a: vec![10.0, 20.0], resistance_ohm: vec![0.1, 0.01] },
            &ArmatureInductanceConfig::Constant { inductance_h: 1e-4 },
            "motor",
        )
        .unwrap_err();
        assert_eq!(e.field(), "motor.armature_resistance");
        let e = ArmatureCircuit::from_config(
            &ArmatureResistanceConfig::Constant { resistance_ohm: 0.1 },
            &ArmatureInductanceConfig::TimeConstant { time_constant_s: 0.0 },
            "motor",
        )
        .unwrap_err();
        assert_eq!(e.field(), "motor.armature_inductance.time_constant_s");
    }
}
