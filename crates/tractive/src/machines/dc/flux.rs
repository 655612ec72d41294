//! The flux constant K(I_f) of a wound-field DC machine: `E_g = K(i_f)·ω`, `T_e = K(i_f)·i_a`
//! (000 eq. 6–7 with `K_v = K_t`; 001 eq. 3 and 8). One constant for the emf and the torque, so the
//! converted power `E_g·i_a` equals `T_e·ω` exactly.
//!
//! Three forms, `[motor.flux] model = …`:
//! - `table`: K at field currents from 0 A, linear in between, held at the last value beyond it;
//! - `polynomial`: `K = c₁·I_f + c₂·I_f² + … + c₅·I_f⁵` on `[0, I_max]`, held at `K(I_max)` beyond
//!   (000 eq. 2's cubic form; its printed coefficients make K negative for 0 < I_f < 43 A and
//!   are rejected — see `docs/machines-dc.md`; refit them from 000 Table 2's no-load data);
//! - `power_law`: `K = K_m·I_f^α` (001 eq. 3, α < 1 for saturation).
//!
//! Assumptions: no residual magnetism (K(0) = 0), odd in I_f (`K(−I) = −K(I)`), no armature
//! reaction, no hysteresis; saturation only through the shape of K. Holding K constant beyond the
//! fitted range is an assumption (full saturation), not data.

use super::config::FluxConfig;
use crate::numeric::root::find_root;
use crate::params::{self, ParamError};
use crate::table::Table1;

/// Most polynomial terms accepted.
pub const MAX_POLYNOMIAL_TERMS: usize = 5;

/// A validated flux constant K(I_f), V·s/rad: its form, and samples of it for the inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct FluxConstant {
    form: FluxForm,
    /// `max(K(0), …, K(j·h))` at `INVERSE_SAMPLES + 1` field currents `j·h` over the form's range
    /// (table, polynomial; empty for the power law, inverted in closed form).
    running_max: Vec<f64>,
    /// `K(j·h)` at the same currents.
    samples: Vec<f64>,
    /// The sample spacing h, A.
    sample_step_a: f64,
}

/// Samples of K(I_f) kept for [`FluxConstant::field_current_for`].
const INVERSE_SAMPLES: usize = 1024;

/// The forms K(I_f) may take.
#[derive(Debug, Clone, PartialEq)]
pub enum FluxForm {
    /// Table over field current ≥ 0, starting at (0, 0).
    Table(Table1),
    /// `Σ c_k·I^k`, k = 1..=len, on `[0, max_field_current_a]`.
    Polynomial {
        /// `c₁ … c_len`, unused entries zero.
        coefficients: [f64; MAX_POLYNOMIAL_TERMS],
        /// Upper end of the valid range, A.
        max_field_current_a: f64,
    },
    /// `K_m·I^α`.
    PowerLaw {
        /// K_m, V·s/rad per A^α.
        coefficient: f64,
        /// α.
        exponent: f64,
    },
}

/// Evaluates `Σ c_k·i^k` (k from 1) by Horner's rule.
#[inline]
fn polynomial(c: &[f64; MAX_POLYNOMIAL_TERMS], i: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| (acc + ck) * i)
}

impl FluxConstant {
    /// Validates `[<field>]` (e.g. `motor.flux`).
    pub fn from_config(c: &FluxConfig, field: &str) -> Result<Self, ParamError> {
        let form = FluxForm::from_config(c, field)?;
        let range_a = match &form {
            FluxForm::Table(t) => t.x()[t.x().len() - 1],
            FluxForm::Polynomial { max_field_current_a, .. } => *max_field_current_a,
            FluxForm::PowerLaw { .. } => 0.0,
        };
        let (samples, running_max, sample_step_a) = if range_a > 0.0 {
            let h = range_a / INVERSE_SAMPLES as f64;
            let samples: Vec<f64> = (0..=INVERSE_SAMPLES).map(|j| form.k(j as f64 * h)).collect();
            let running_max = samples
                .iter()
                .scan(f64::NEG_INFINITY, |m, &k| {
                    *m = m.max(k);
                    Some(*m)
                })
                .collect();
            (samples, running_max, h)
        } else {
            (Vec::new(), Vec::new(), 0.0)
        };
        Ok(Self { form, running_max, samples, sample_step_a })
    }

    /// The form.
    pub fn form(&self) -> &FluxForm {
        &self.form
    }

    /// K at field current `i_f` (A), V·s/rad; odd in `i_f`.
    #[inline(always)]
    pub fn k(&self, i_f: f64) -> f64 {
        self.form.k(i_f)
    }

    /// The smallest field current in `[0, max_field_current_a]` with `K(I_f) = k` (K is
    /// continuous with K(0) = 0), or `None` when `k` lies outside `[0, K(max_field_current_a)]`.
    /// Where K is not monotone (a fitted polynomial may dip) the smallest is the one with the
    /// least field loss. The first sample at or above `k` brackets it (to the samples'
    /// resolution, range/1024), a few root-finder steps finish it; the power law inverts in
    /// closed form.
    pub fn field_current_for(&self, k: f64, max_field_current_a: f64) -> Option<f64> {
        if !(k.is_finite() && max_field_current_a.is_finite() && max_field_current_a >= 0.0 && k >= 0.0) {
            return None;
        }
        let k_max = self.k(max_field_current_a);
        if k > k_max * (1.0 + 1e-12) {
            return None;
        }
        if k >= k_max {
            return Some(max_field_current_a);
        }
        if k == 0.0 {
            return Some(0.0);
        }
        if let FluxForm::PowerLaw { coefficient, exponent } = self.form {
            return Some(((k / coefficient).powf(1.0 / exponent)).min(max_field_current_a));
        }
        let f = |i: f64| self.k(i) - k;
        let j = self.running_max.partition_point(|&m| m < k);
        if j == 0 || j == self.running_max.len() || (j - 1) as f64 * self.sample_step_a >= max_field_current_a
        {
            // Beyond the samples, or a crossing between two of them: search the whole range.
            return Some(find_root(f, 0.0, max_field_current_a));
        }
        // K(lo) < k ≤ K(hi): interpolate between the samples, then refine by false position in
        // the bracket (one or two steps from a 1/1024 interpolation reach 10⁻¹³; a table's
        // breakpoint inside the interval costs one more). Not `numeric::root::find_root`: this is
        // a warm start that stops at a relative residual and gives up after six steps (then that
        // routine takes the bracket), where `find_root` always runs to adjacent doubles; this is in the
        // hot loop of every wound-field drive.
        let h = self.sample_step_a;
        let (mut lo, mut hi) = ((j - 1) as f64 * h, (j as f64 * h).min(max_field_current_a));
        let (mut f_lo, mut f_hi) = (self.samples[j - 1] - k, f(hi));
        for _ in 0..6 {
            if f_hi == 0.0 {
                return Some(hi);
            }
            let i = lo + (hi - lo) * (-f_lo / (f_hi - f_lo));
            if !(i > lo && i < hi) {
                // The bracket is down to rounding.
                return Some(if f_hi.abs() <= f_lo.abs() { hi } else { lo });
            }
            let fi = f(i);
            if fi == 0.0 {
                return Some(i);
            }
            if fi > 0.0 {
                (hi, f_hi) = (i, fi);
            } else {
                (lo, f_lo) = (i, fi);
            }
            // 10⁻¹³ of K: ~10⁻¹² A of field current, far below anything the drive resolves.
            if fi.abs() <= 1e-13 * k {
                return Some(i);
            }
        }
        Some(find_root(f, lo, hi))
    }
}

impl FluxForm {
    fn from_config(c: &FluxConfig, field: &str) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        match c {
            FluxConfig::Table { field_current_a, flux_constant_v_s_per_rad } => {
                let t = Table1::new(field, field_current_a.clone(), flux_constant_v_s_per_rad.clone())?;
                if t.x()[0] != 0.0 || t.y()[0] != 0.0 {
                    return Err(ParamError::invalid(
                        field,
                        "the table must start at field_current_a = 0 with flux_constant_v_s_per_rad = 0 \
                         (no residual flux)",
                    ));
                }
                if let Some(i) = t.y().iter().position(|&k| k < 0.0) {
                    return Err(ParamError::OutOfRange {
                        field: format!("{}[{i}]", key("flux_constant_v_s_per_rad")),
                        value: t.y()[i],
                        allowed: ">= 0".into(),
                    });
                }
                Ok(Self::Table(t))
            }
            FluxConfig::Polynomial { coefficients_v_s_per_rad: cs, max_field_current_a } => {
                let ckey = key("coefficients_v_s_per_rad");
                if cs.is_empty() || cs.len() > MAX_POLYNOMIAL_TERMS {
                    return Err(ParamError::invalid(
                        &ckey,
                        format!(
                            "give 1 to {MAX_POLYNOMIAL_TERMS} coefficients [c1, c2, ...], got {}",
                            cs.len()
                        ),
                    ));
                }
                let max = params::positive(&key("max_field_current_a"), *max_field_current_a)?;
                let mut coefficients = [0.0; MAX_POLYNOMIAL_TERMS];
                for (k, &v) in cs.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(ParamError::NotFinite { field: format!("{ckey}[{k}]") });
                    }
                    coefficients[k] = v;
                }
                // K must be positive on (0, max]: sample densely (a cubic cannot hide a sign change
                // between 256 samples unless it is within rounding of zero there).
                for s in 1..=256 {
                    let i = max * s as f64 / 256.0;
                    let k = polynomial(&coefficients, i);
                    if k <= 0.0 {
                        return Err(ParamError::invalid(
                            &ckey,
                            format!(
                                "K(I_f) must be > 0 on (0, {max}] A, but K({i:.4} A) = {k:.6} V·s/rad \
                                 (000 eq. 2 as printed has lost a sign: fit K from no-load data)"
                            ),
                        ));
                    }
                }
                Ok(Self::Polynomial { coefficients, max_field_current_a: max })
            }
            FluxConfig::PowerLaw { coefficient_v_s_per_rad, exponent } => Ok(Self::PowerLaw {
                coefficient: params::positive(&key("coefficient_v_s_per_rad"), *coefficient_v_s_per_rad)?,
                exponent: {
                    let a = params::positive(&key("exponent"), *exponent)?;
                    params::within(&key("exponent"), a, 0.0, 2.0)?
                },
            }),
        }
    }

    /// K at field current `i_f` (A), V·s/rad; odd in `i_f`.
    #[inline(always)]
    pub fn k(&self, i_f: f64) -> f64 {
        let i = i_f.abs();
        let k = match self {
            Self::Table(t) => t.eval(i),
            Self::Polynomial { coefficients, max_field_current_a } => {
                polynomial(coefficients, i.min(*max_field_current_a))
            }
            Self::PowerLaw { coefficient, exponent } => coefficient * i.powf(*exponent),
        };
        if i_f < 0.0 { -k } else { k }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_printed_polynomial_of_000_eq_2_is_rejected_with_the_key() {
        // 000 eq. 2 as printed: K = 1.16e-4·I³ − 0.00396·I² − 0.0455·I.
        let c = FluxConfig::Polynomial {
            coefficients_v_s_per_rad: vec![-0.0455, -0.00396, 1.16e-4],
            max_field_current_a: 17.4,
        };
        let e = FluxConstant::from_config(&c, "motor.flux").unwrap_err();
        assert_eq!(e.field(), "motor.flux.coefficients_v_s_per_rad");
        assert!(e.to_string().contains("lost a sign"), "{e}");
    }

    #[test]
    fn forms_evaluate_and_invert() {
        let p = FluxConstant::from_config(
            &FluxConfig::Polynomial {
                coefficients_v_s_per_rad: vec![0.04, -0.001],
                max_field_current_a: 10.0,
            },
            "f",
        )
        .unwrap();
        assert!((p.k(5.0) - (0.2 - 0.025)).abs() < 1e-15);
        assert!((p.k(-5.0) + 0.175).abs() < 1e-15);
        assert_eq!(p.k(12.0), p.k(10.0)); // held beyond the range
        let i = p.field_current_for(0.175, 10.0).unwrap();
        assert!((i - 5.0).abs() < 1e-12, "{i}");
        assert!(p.field_current_for(0.31, 10.0).is_none());

        let pl = FluxConstant::from_config(
            &FluxConfig::PowerLaw { coefficient_v_s_per_rad: 0.05, exponent: 0.5 },
            "f",
        )
        .unwrap();
        assert!((pl.k(4.0) - 0.1).abs() < 1e-15);
        assert!((pl.field_current_for(0.1, 10.0).unwrap() - 4.0).abs() < 1e-12);

        let t = FluxConstant::from_config(
            &FluxConfig::Table {
                field_current_a: vec![0.0, 2.0, 4.0],
                flux_constant_v_s_per_rad: vec![0.0, 0.1, 0.15],
            },
            "f",
        )
        .unwrap();
        assert!((t.k(3.0) - 0.125).abs() < 1e-15);
        assert_eq!(t.k(9.0), 0.15);
        assert!((t.field_current_for(0.05, 4.0).unwrap() - 1.0).abs() < 1e-12);
        let bad =
            FluxConfig::Table { field_current_a: vec![1.0, 2.0], flux_constant_v_s_per_rad: vec![0.0, 0.1] };
        assert_eq!(FluxConstant::from_config(&bad, "motor.flux").unwrap_err().field(), "motor.flux");
        let bad = FluxConfig::PowerLaw { coefficient_v_s_per_rad: 0.05, exponent: 2.5 };
        assert_eq!(FluxConstant::from_config(&bad, "motor.flux").unwrap_err().field(), "motor.flux.exponent");
    }

    #[test]
    fn the_inverse_is_the_smallest_root_where_a_fitted_polynomial_dips() {
        // 000's MUEV fit (presets/muev.toml) falls slightly between ≈ 11.6 and 13.2 A.
        let p = FluxConstant::from_config(
            &FluxConfig::Polynomial {
                coefficients_v_s_per_rad: vec![0.03817300844, -0.003109346549, 8.427656399e-05],
                max_field_current_a: 17.4,
            },
            "f",
        )
        .unwrap();
        let k_max = p.k(17.4);
        for n in 1..400 {
            let k = k_max * f64::from(n) / 400.0;
            let i = p.field_current_for(k, 17.4).unwrap();
            assert!((p.k(i) - k).abs() < 1e-13, "K({i}) = {} vs {k}", p.k(i));
            // No smaller current reaches k (scanned at 1 mA).
            let below = (0..(i * 1000.0) as usize).map(|m| m as f64 * 1e-3).find(|&j| p.k(j) >= k + 1e-12);
            assert!(below.is_none(), "K({below:?}) ≥ {k} below {i}");
        }
        // Within a narrower limit the answer stays inside it.
        let i = p.field_current_for(p.k(5.0) * 0.999, 5.0).unwrap();
        assert!(i < 5.0 && (p.k(i) - p.k(5.0) * 0.999).abs() < 1e-13);
    }
}
