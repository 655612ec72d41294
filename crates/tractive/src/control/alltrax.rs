//! 000's empirical model of the Alltrax DC-X 600 separately-excited controller (000 §III.B,
//! Tables 4–6, Figure 11). Keys and validation results: `docs/machines-dc.md`.
//!
//! The controller turns a throttle position into two PWM duties at 18 kHz; here they are
//! averaged (the windings see `duty·V_battery`):
//!
//! - **armature duty** = look-up of the throttle (000: "the armature reacts only to the throttle
//!   position based on a look-up table from the test data" — Table 5), linear, clamped;
//! - **field duty** = a polynomial in the armature current, `d_f = c₀ + c₁·|I_a| + c₂·|I_a|² + …`,
//!   one per throttle band (000: fitted to the dynamometer Table 6, bands 55, 62, 83, 92 and
//!   100 %). Below the lowest band the lowest band's polynomial is used (000: "the lowest throttle
//!   position's equation is applied to all of the lower end throttle positions"), above the
//!   highest the highest's. Between bands, `band_selection` chooses: `"interpolate"` blends the two
//!   neighbouring polynomials linearly in throttle (continuous), `"lower_band"` takes the band at
//!   or below the throttle (000's wording; steps at each band edge).
//!
//! Both duties are clamped to [0, 1]; the field polynomial is fitted for 10–137 A (Table 6) and
//! extrapolated outside it. Regeneration (000's parallel controller path at zero throttle) and the
//! PWM ripple are not modelled.
//!
//! **Limits** ([`limit_duties`]). The duty law alone knows no limit: at full throttle from rest
//! it drew 554.6 A from 000's 300 A pack and drove 22.2 A into a field rated 17.4 A. The DC-X
//! limits its currents as any chopper controller does, so here the law's duties are only upper
//! bounds: every control step a current-limit loop lowers each duty to the largest one that keeps
//! its limited quantity within its limit at the end of the held step, predicted from the measured
//! currents with the winding's first-order response (`L·di/dt = d·V_bus − R·i − E`, R, L, E and
//! V_bus held over the step: i(Δt) = i·a + (1 − a)·(d·V_bus − E)/R, a = e^(−Δt·R/L)):
//!
//! - field current ≤ its limit (`motor_controller.max_field_current_a`);
//! - armature current ≤ the controller's (`motor_controller.max_armature_current_a`, or its time
//!   rating, `[motor_controller.current_limit]`);
//! - the choppers' bus current `d_a·i_a + d_f·i_f` ≤ what the battery can deliver now (its power
//!   limit at the bus voltage: current, voltage and SOC limits alike), the field served first.
//!
//! The prediction is exact for a linear winding at constant speed, field and bus voltage; R_a(i_a)
//! and the battery's sag make it approximate, and the next step's measurement corrects it (the
//! loop is a one-step-ahead, deadbeat limiter). Which limit bound is reported, so the run flags
//! battery- and motor-limited time.

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};
use crate::power::Topology;
use crate::table::Table1;

/// Most polynomial coefficients per band.
pub const MAX_FIELD_DUTY_TERMS: usize = 6;

/// `[controller]` of 000's empirical Alltrax model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlltraxConfig {
    /// `[controller.armature_duty]`: duty vs throttle (000 Table 5).
    pub armature_duty: ArmatureDutyConfig,
    /// `[[controller.field_duty_bands]]`: one field-duty polynomial per throttle band (000 Table 6),
    /// throttle strictly increasing.
    pub field_duty_bands: Vec<FieldDutyBandConfig>,
    /// How a throttle between two bands picks its polynomial.
    pub band_selection: BandSelection,
}

/// `[controller.armature_duty]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmatureDutyConfig {
    /// Throttle positions, fractions in [0, 1], strictly increasing.
    pub throttle_fraction: Vec<f64>,
    /// Armature duty at those positions, fractions in [0, 1].
    pub duty_fraction: Vec<f64>,
}

/// One `[[controller.field_duty_bands]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldDutyBandConfig {
    /// The band's throttle position, fraction in [0, 1].
    pub throttle_fraction: f64,
    /// `[c₀, c₁, …]` of `d_f = Σ c_k·|I_a|^k` (I_a in A; duty as a fraction), 1 to 6 terms.
    pub coefficients: Vec<f64>,
}

/// How a throttle between two bands picks its field-duty polynomial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BandSelection {
    /// Linear blend of the two neighbouring bands' duties (continuous in throttle).
    Interpolate,
    /// The band at or below the throttle (000's reading; a step at each band).
    LowerBand,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct FieldBand {
    throttle: f64,
    coefficients: [f64; MAX_FIELD_DUTY_TERMS],
}

impl FieldBand {
    #[inline]
    fn duty(&self, current_a: f64) -> f64 {
        self.coefficients.iter().rev().fold(0.0, |acc, &c| acc * current_a + c)
    }
}

/// The validated controller: throttle and armature current in, two duties out.
#[derive(Debug, Clone, PartialEq)]
pub struct Alltrax {
    armature_duty: Table1,
    bands: Vec<FieldBand>,
    selection: BandSelection,
}

impl Alltrax {
    /// Validates `[<field>]` (e.g. `controller`).
    pub fn from_config(c: &AlltraxConfig, field: &str) -> Result<Self, ParamError> {
        let akey = format!("{field}.armature_duty");
        let t = Table1::new(
            &akey,
            c.armature_duty.throttle_fraction.clone(),
            c.armature_duty.duty_fraction.clone(),
        )?;
        for (i, (&x, &y)) in t.x().iter().zip(t.y()).enumerate() {
            params::unit_interval(&format!("{akey}.throttle_fraction[{i}]"), x)?;
            params::unit_interval(&format!("{akey}.duty_fraction[{i}]"), y)?;
        }
        let bkey = format!("{field}.field_duty_bands");
        if c.field_duty_bands.is_empty() {
            return Err(ParamError::invalid(&bkey, "give at least one band"));
        }
        let mut bands = Vec::with_capacity(c.field_duty_bands.len());
        for (i, b) in c.field_duty_bands.iter().enumerate() {
            let key = format!("{bkey}[{i}]");
            let throttle = params::unit_interval(&format!("{key}.throttle_fraction"), b.throttle_fraction)?;
            if let Some(prev) = bands.last().map(|p: &FieldBand| p.throttle)
                && throttle <= prev
            {
                return Err(ParamError::invalid(
                    format!("{key}.throttle_fraction"),
                    format!("bands must be in strictly increasing throttle order, {throttle} after {prev}"),
                ));
            }
            if b.coefficients.is_empty() || b.coefficients.len() > MAX_FIELD_DUTY_TERMS {
                return Err(ParamError::invalid(
                    format!("{key}.coefficients"),
                    format!("give 1 to {MAX_FIELD_DUTY_TERMS} coefficients [c0, c1, ...]"),
                ));
            }
            let mut coefficients = [0.0; MAX_FIELD_DUTY_TERMS];
            for (k, &v) in b.coefficients.iter().enumerate() {
                if !v.is_finite() {
                    return Err(ParamError::NotFinite { field: format!("{key}.coefficients[{k}]") });
                }
                coefficients[k] = v;
            }
            bands.push(FieldBand { throttle, coefficients });
        }
        Ok(Self { armature_duty: t, bands, selection: c.band_selection })
    }

    /// Armature duty (fraction) at `throttle` (fraction, clamped to [0, 1]).
    #[inline]
    pub fn armature_duty(&self, throttle: f64) -> f64 {
        self.armature_duty.eval(throttle.clamp(0.0, 1.0)).clamp(0.0, 1.0)
    }

    /// Field duty (fraction) at `throttle` with armature current `armature_current_a` (A; its
    /// magnitude is used).
    #[inline]
    pub fn field_duty(&self, throttle: f64, armature_current_a: f64) -> f64 {
        let th = throttle.clamp(0.0, 1.0);
        let ia = armature_current_a.abs();
        let n = self.bands.len();
        // The first band above the throttle (n when none).
        let j = self.bands.iter().position(|b| b.throttle > th).unwrap_or(n);
        let d = if j == 0 {
            self.bands[0].duty(ia)
        } else if j == n {
            self.bands[n - 1].duty(ia)
        } else {
            let (lo, hi) = (&self.bands[j - 1], &self.bands[j]);
            match self.selection {
                BandSelection::LowerBand => lo.duty(ia),
                BandSelection::Interpolate => {
                    let f = (th - lo.throttle) / (hi.throttle - lo.throttle);
                    lo.duty(ia) + f * (hi.duty(ia) - lo.duty(ia))
                }
            }
        };
        d.clamp(0.0, 1.0)
    }

    /// `(armature duty, field duty)`, fractions in [0, 1], for `throttle` (fraction) and the
    /// measured armature current (A).
    #[inline]
    pub fn duties(&self, throttle: f64, armature_current_a: f64) -> (f64, f64) {
        (self.armature_duty(throttle), self.field_duty(throttle, armature_current_a))
    }
}

/// One winding over one held control step, as the current-limit loop predicts it:
/// `L·di/dt = d·V_bus − R·i − E` with R, L, E and V_bus held at their values at the step's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindingPrediction {
    /// Measured current at the step's start, A (≥ 0: one-quadrant chopper).
    pub current_a: f64,
    /// Resistance at that current, Ω (> 0).
    pub resistance_ohm: f64,
    /// Time constant L/R, s (> 0).
    pub time_constant_s: f64,
    /// Counter-EMF, V (the armature's K(i_f)·ω; 0 for a field winding).
    pub back_emf_v: f64,
    /// The winding's converter: a chopper draws `d·i` from the bus, a linear stage `i`
    /// ([`Topology::bus_ratio`]).
    pub topology: Topology,
}

impl WindingPrediction {
    /// `(a, (1 − a)·V_bus/R, (1 − a)·E/R)` of `i(Δt) = i·a + d·(1 − a)·V_bus/R − (1 − a)·E/R`.
    #[inline]
    fn response(&self, bus_voltage_v: f64, dt_s: f64) -> (f64, f64, f64) {
        let a = (-dt_s / self.time_constant_s).exp();
        let g = -(-dt_s / self.time_constant_s).exp_m1() / self.resistance_ohm;
        (a, g * bus_voltage_v, g * self.back_emf_v)
    }

    /// The current at the end of a step of `dt_s` with `duty` (fraction) of `bus_voltage_v`, A.
    #[inline]
    pub fn current_after(&self, duty: f64, bus_voltage_v: f64, dt_s: f64) -> f64 {
        let (a, gv, ge) = self.response(bus_voltage_v, dt_s);
        self.current_a * a + duty * gv - ge
    }

    /// The largest duty in [0, 1] whose current at the step's end is at most `max_current_a`.
    #[inline]
    pub fn max_duty_for_current(&self, max_current_a: f64, bus_voltage_v: f64, dt_s: f64) -> f64 {
        let (a, gv, ge) = self.response(bus_voltage_v, dt_s);
        ((max_current_a - self.current_a * a + ge) / gv).clamp(0.0, 1.0)
    }

    /// The bus current at the end of a step of `dt_s` with `duty`, A: `d·i(Δt)` (a linear
    /// stage: `i(Δt)`).
    #[inline]
    pub fn bus_current_after(&self, duty: f64, bus_voltage_v: f64, dt_s: f64) -> f64 {
        self.topology.bus_ratio(duty) * self.current_after(duty, bus_voltage_v, dt_s)
    }

    /// The largest duty `d` in [0, 1] whose bus current at the step's end, `d·i(Δt)`, is at most
    /// `max_bus_current_a`: the positive root of `d²·g_V + d·(i·a − g_E) = I_max` (a linear
    /// stage, whose bus current is `i(Δt)`: [`Self::max_duty_for_current`]).
    #[inline]
    pub fn max_duty_for_bus_current(&self, max_bus_current_a: f64, bus_voltage_v: f64, dt_s: f64) -> f64 {
        if max_bus_current_a <= 0.0 {
            return 0.0;
        }
        if self.topology == Topology::Linear {
            return self.max_duty_for_current(max_bus_current_a, bus_voltage_v, dt_s);
        }
        let (a, gv, ge) = self.response(bus_voltage_v, dt_s);
        let b = self.current_a * a - ge;
        // 2c/(b + √(b² + 4ac)) is the positive root without cancellation for b > 0; for b ≤ 0
        // the textbook form is the stable one.
        let disc = (b * b + 4.0 * gv * max_bus_current_a).sqrt();
        let d = if b > 0.0 { 2.0 * max_bus_current_a / (b + disc) } else { (disc - b) / (2.0 * gv) };
        d.clamp(0.0, 1.0)
    }

    /// The most current a regenerating winding (on a chopper, `I_bus = d·i`) may return so that
    /// its steady-state bus current stays within `max_charge_current_a`: with the duty that
    /// holds a current `i`, `d(i) = (E + R·i)/V_bus`, the bus current is `d(i)·i`, and
    /// `R·i² + E·i + I_max·V_bus = 0` has the root nearest zero,
    /// `i₊ = 2·I_max·V_bus/(−E − √(E² − 4·R·I_max·V_bus))` (negative); `None` when `E² < 4·R·I_max·V`
    /// (no current returns that much: the winding's most, `E²/4R`, is below the limit's power).
    /// Held there, the winding's bus current is at the limit both at the step's start and its
    /// end, so the duty does not have to jump (a bound on `d·i(Δt)` alone let the next step's
    /// duty, raised with the current still high, exceed it at its start).
    #[inline]
    pub fn charge_limited_current_a(&self, max_charge_current_a: f64, bus_voltage_v: f64) -> Option<f64> {
        let (e, r, iv) =
            (self.back_emf_v, self.resistance_ohm, max_charge_current_a.max(0.0) * bus_voltage_v);
        let disc = e * e - 4.0 * r * iv;
        (e > 0.0 && disc >= 0.0).then(|| -2.0 * iv / (e + disc.sqrt()))
    }

    /// The smallest duty in [0, 1] whose current at the step's end is at least `min_current_a`.
    #[inline]
    pub fn min_duty_for_current(&self, min_current_a: f64, bus_voltage_v: f64, dt_s: f64) -> f64 {
        let (a, gv, ge) = self.response(bus_voltage_v, dt_s);
        ((min_current_a - self.current_a * a + ge) / gv).clamp(0.0, 1.0)
    }
}

/// The limits one control step must respect.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DutyLimits {
    /// Armature current the controller allows now, A.
    pub max_armature_current_a: f64,
    /// Field current limit, A.
    pub max_field_current_a: f64,
    /// Bus current the two choppers together may draw, A (the battery's deliverable power at the
    /// bus voltage, through the converter's efficiency).
    pub max_chopper_bus_current_a: f64,
}

/// The duties after the limits, and which limit bound.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LimitedDuties {
    /// Armature duty, fraction.
    pub armature: f64,
    /// Field duty, fraction.
    pub field: f64,
    /// The bus-current (battery) limit lowered a duty.
    pub battery_limited: bool,
    /// The armature- or field-current limit lowered a duty.
    pub motor_limited: bool,
}

/// The law's duties `law` (armature, field) lowered to the limits (module header): the field to
/// its current limit and to the battery's bus current, then the armature to its current limit and
/// to the bus current the field leaves. `dt_s`: the step the duties are held over.
pub fn limit_duties(
    law: (f64, f64),
    armature: &WindingPrediction,
    field: &WindingPrediction,
    limits: &DutyLimits,
    bus_voltage_v: f64,
    dt_s: f64,
) -> LimitedDuties {
    let (v, i_bus) = (bus_voltage_v, limits.max_chopper_bus_current_a);
    let field_for_current = field.max_duty_for_current(limits.max_field_current_a, v, dt_s);
    let field_for_bus = field.max_duty_for_bus_current(i_bus, v, dt_s);
    let df = law.1.min(field_for_current).min(field_for_bus);
    let left = i_bus - field.bus_current_after(df, v, dt_s);
    let armature_for_current = armature.max_duty_for_current(limits.max_armature_current_a, v, dt_s);
    let armature_for_bus = armature.max_duty_for_bus_current(left, v, dt_s);
    let da = law.0.min(armature_for_current).min(armature_for_bus);
    LimitedDuties {
        armature: da,
        field: df,
        battery_limited: (field_for_bus < law.1 && field_for_bus <= field_for_current)
            || (armature_for_bus < law.0 && armature_for_bus <= armature_for_current),
        motor_limited: (field_for_current < law.1 && field_for_current < field_for_bus)
            || (armature_for_current < law.0 && armature_for_current < armature_for_bus),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONFIG: &str = r#"
band_selection = "interpolate"
[armature_duty]
throttle_fraction = [0.0, 0.1, 1.0]
duty_fraction = [0.0, 0.0478, 1.0]
[[field_duty_bands]]
throttle_fraction = 0.55
coefficients = [0.14, 0.0, 1e-6]
[[field_duty_bands]]
throttle_fraction = 1.0
coefficients = [0.08, -3e-4, 8e-6]
"#;

    #[test]
    fn duties_follow_the_table_and_the_bands() {
        let c: AlltraxConfig = toml::from_str(CONFIG).unwrap();
        let a = Alltrax::from_config(&c, "controller").unwrap();
        assert!((a.armature_duty(0.1) - 0.0478).abs() < 1e-15);
        assert!((a.armature_duty(0.55) - (0.0478 + 0.5 * (1.0 - 0.0478))).abs() < 1e-15);
        assert_eq!(a.armature_duty(1.5), 1.0);
        // Below the lowest band: the lowest band's polynomial.
        let low = 0.14 + 1e-6 * 400.0;
        assert!((a.field_duty(0.2, 20.0) - low).abs() < 1e-15);
        assert!((a.field_duty(0.2, -20.0) - low).abs() < 1e-15);
        let high = 0.08 - 3e-4 * 20.0 + 8e-6 * 400.0;
        assert!((a.field_duty(1.0, 20.0) - high).abs() < 1e-15);
        // Halfway between the bands: the mean, or the lower band.
        assert!((a.field_duty(0.775, 20.0) - 0.5 * (low + high)).abs() < 1e-15);
        let mut c2 = c.clone();
        c2.band_selection = BandSelection::LowerBand;
        let b = Alltrax::from_config(&c2, "controller").unwrap();
        assert!((b.field_duty(0.775, 20.0) - low).abs() < 1e-15);
        assert_eq!(a.field_duty(1.0, 1e4), 1.0); // clamped
        assert_eq!(a.duties(0.1, 20.0), (a.armature_duty(0.1), a.field_duty(0.1, 20.0)));
    }

    #[test]
    fn the_limit_loop_predicts_the_winding_and_meets_each_limit_at_the_step_end() {
        // A winding of 0.03 Ω, τ = 2.4 ms, E = 6 V, 100 A now; 36 V bus, 0.3 ms step.
        let w = WindingPrediction {
            current_a: 100.0,
            resistance_ohm: 0.03,
            time_constant_s: 2.4e-3,
            back_emf_v: 6.0,
            topology: Topology::OneQuadrant,
        };
        let (v, dt) = (36.0, 3e-4);
        let a = (-dt / 2.4e-3f64).exp();
        let end = |d: f64| 100.0 * a + (1.0 - a) * (d * v - 6.0) / 0.03;
        assert!((w.current_after(0.7, v, dt) - end(0.7)).abs() < 1e-9);
        let d = w.max_duty_for_current(150.0, v, dt);
        assert!((end(d) - 150.0).abs() < 1e-9, "{}", end(d));
        let d = w.max_duty_for_bus_current(90.0, v, dt);
        assert!((d * end(d) - 90.0).abs() < 1e-9, "{}", d * end(d));
        assert_eq!(w.max_duty_for_bus_current(0.0, v, dt), 0.0);
        // A linear stage's bus current is the winding current itself, whatever the duty.
        let lw = WindingPrediction { topology: Topology::Linear, ..w };
        let d = lw.max_duty_for_bus_current(150.0, v, dt);
        assert!((end(d) - 150.0).abs() < 1e-9 && (lw.bus_current_after(d, v, dt) - 150.0).abs() < 1e-9);
        assert_eq!(w.max_duty_for_current(1e6, v, dt), 1.0);
        // A field (no EMF) at 10 A of 17.4 A, R_f = 1.35 Ω, τ_f = 0.293 s; armature as above.
        let f = WindingPrediction {
            current_a: 10.0,
            resistance_ohm: 1.35,
            time_constant_s: 0.293,
            back_emf_v: 0.0,
            topology: Topology::OneQuadrant,
        };
        let lim = DutyLimits {
            max_armature_current_a: 600.0,
            max_field_current_a: 17.4,
            max_chopper_bus_current_a: 80.0,
        };
        let l = limit_duties((1.0, 1.0), &w, &f, &lim, v, dt);
        let fe = f.current_after(l.field, v, dt);
        assert!(l.field == 1.0 && fe < 17.4);
        assert!((l.armature * end(l.armature) + l.field * fe - 80.0).abs() < 1e-9);
        assert!(l.battery_limited && !l.motor_limited);
        // Within every limit the law's duties pass unchanged.
        let l = limit_duties((0.2, 0.3), &w, &f, &lim, v, dt);
        assert_eq!((l.armature, l.field, l.battery_limited, l.motor_limited), (0.2, 0.3, false, false));
        // At the field limit the field duty is lowered to reach it exactly.
        let at = WindingPrediction { current_a: 17.4, ..f };
        let l = limit_duties((0.2, 1.0), &w, &at, &lim, v, dt);
        assert!((at.current_after(l.field, v, dt) - 17.4).abs() < 1e-9 && l.motor_limited);
    }

    #[test]
    fn the_charge_limit_holds_a_regenerating_winding_at_its_limit_current() {
        // A winding of 0.03 Ω, τ = 2.4 ms, E = 30 V on a 36 V bus, 0.3 ms step; charge limit
        // 40 A. The current whose holding duty (E + R·i)/V gives a bus current of −40 A:
        // 0.03·i² + 30·i + 1440 = 0, i = (−30 + √(900 − 172.8))/0.06 = −50.56 A.
        let (v, dt, lim) = (36.0, 3e-4, 40.0);
        let w = |i: f64| WindingPrediction {
            current_a: i,
            resistance_ohm: 0.03,
            time_constant_s: 2.4e-3,
            back_emf_v: 30.0,
            topology: Topology::TwoQuadrant,
        };
        let i_lim = w(-60.0).charge_limited_current_a(lim, v).unwrap();
        let closed = (-30.0 + (900.0f64 - 4.0 * 0.03 * 40.0 * 36.0).sqrt()) / 0.06;
        assert!((i_lim - closed).abs() < 1e-9, "{i_lim} vs {closed}");
        let hold = (30.0 + 0.03 * i_lim) / v;
        assert!((hold * i_lim + lim).abs() < 1e-9);
        // The duty that brings −60 A to it at the step's end: i(Δt) = i·a + (1 − a)·(d·V − E)/R.
        let a = (-dt / 2.4e-3f64).exp();
        let d = w(-60.0).min_duty_for_current(i_lim, v, dt);
        assert!((-60.0 * a + (1.0 - a) * (d * v - 30.0) / 0.03 - i_lim).abs() < 1e-9, "{d}");
        // No current returns 40 A at 36 V through 0.03 Ω when E² < 4·R·I·V (E = 10 V).
        assert!(
            WindingPrediction { back_emf_v: 10.0, ..w(-60.0) }.charge_limited_current_a(lim, v).is_none()
        );
    }

    #[test]
    fn bad_configs_name_the_key() {
        let c: AlltraxConfig = toml::from_str(&CONFIG.replace("0.0478", "1.2")).unwrap();
        let e = Alltrax::from_config(&c, "controller").unwrap_err();
        assert_eq!(e.field(), "controller.armature_duty.duty_fraction[1]");
        let c: AlltraxConfig =
            toml::from_str(&CONFIG.replace("throttle_fraction = 1.0", "throttle_fraction = 0.5")).unwrap();
        let e = Alltrax::from_config(&c, "controller").unwrap_err();
        assert_eq!(e.field(), "controller.field_duty_bands[1].throttle_fraction");
        assert!(toml::from_str::<AlltraxConfig>(&CONFIG.replace("band_selection", "band_choice")).is_err());
    }
}
