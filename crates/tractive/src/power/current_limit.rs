//! Controller current limits with time ratings, through a first-order thermal budget.
//!
//! Motor controllers are rated by the currents they carry for given times from cold: the Alltrax
//! DC-X 600 of 000 (§ "Controller") delivers 600 A for 2 min, 350 A for 5 min and 250 A for 1 h.
//! The model is one normalised thermal state θ (0 = cold, 1 = the limit) heated by the loss:
//!
//! ```text
//! θ' = ((|I|/I_c)^n − θ)/τ                       I_c continuous current, τ thermal time constant
//! θ(t + Δt) = x + (θ(t) − x)·e^(−Δt/τ),  x = (|I|/I_c)^n     (exact for I constant over the step)
//! ```
//!
//! The loss is taken ∝ |I|^n: n = 2 is pure conduction (I²R, the classic I²t budget); n < 2 when
//! part of the loss grows only in proportion to the current (switching, diode drops). Charging
//! (regeneration) heats like discharging: the sign of I does not matter.
//!
//! **Allowed current.** The highest constant current that can be held for the next foldback time
//! h without θ passing 1, at most the peak (the highest rating) and never below I_c:
//!
//! ```text
//! x_a = (1 − θ·e^(−h/τ))/(1 − e^(−h/τ)),   I_allowed = clamp(I_c·x_a^(1/n), I_c, I_peak)
//! ```
//!
//! So the limit folds back from the peak to I_c over the last ≈ h of the budget instead of
//! dropping in one step, and held at I_c the state stays at θ = 1. From cold, a constant current
//! I_c < I ≤ I_peak is allowed for
//!
//! ```text
//! t(I) = −τ·ln(1 − (I_c/I)^n) − h.
//! ```
//!
//! **Fit.** `model = "time_ratings"` fits (I_c, τ) — and n, when it is not given — to the ratings
//! by least squares in ln(t + h): for given (I_c, n) the best ln τ is the mean of
//! ln(t_k + h) − ln(−ln(1 − (I_c/I_k)^n)), and the spread about it is minimised over I_c (and n).
//! Three ratings fix all three exactly when they are consistent with the law. The DC-X 600
//! (h = 1 s): n = 1.14, I_c = 250.0 A (the 1 h rating is 14 τ, in effect continuous), τ = 263 s
//! reproduce all three ratings to < 0.01 %; with n = 2 fixed the best fit (I_c = 249.9 A,
//! τ = 518 s) misses them by −19 % (600 A: 98 s), +23 % (350 A: 368 s) and 0.0 % (1 h), because the
//! ratings fall more slowly than 1/I² (600²·120 > 350²·300 A²·s). `docs/control.md` has the table.
//!
//! Validity: one lumped thermal mass, ambient fixed (the ratings' own), no temperature dependence
//! of the loss. Signs: `docs/conventions.md`.

use serde::{Deserialize, Serialize};

use crate::numeric::golden::golden_min;
use crate::params::{self, ParamError};

/// `[current_limit]`: the controller's current rating.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum CurrentLimitConfig {
    /// Fitted to the currents the data sheet allows for given times from cold.
    TimeRatings {
        /// At least two (current, duration) pairs; three when `loss_exponent` is left out.
        ratings: Vec<CurrentRating>,
        /// n in loss ∝ |I|^n; left out, it is fitted too (needs three ratings).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        loss_exponent: Option<f64>,
        /// h, s: the limit folds back from the peak to the continuous current over about this time.
        foldback_s: f64,
    },
    /// The thermal model's parameters given directly.
    Thermal {
        /// Highest current at any time (cold), A.
        peak_current_a: f64,
        /// I_c, A: the current that can be carried for ever.
        continuous_current_a: f64,
        /// τ, s.
        time_constant_s: f64,
        /// n in loss ∝ |I|^n.
        loss_exponent: f64,
        /// h, s.
        foldback_s: f64,
    },
}

/// One rating: `current_a` may be carried for `duration_s` from cold.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentRating {
    /// A, > 0.
    pub current_a: f64,
    /// s, > 0.
    pub duration_s: f64,
}

/// Validated thermal current limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentLimit {
    peak_current_a: f64,
    continuous_current_a: f64,
    time_constant_s: f64,
    loss_exponent: f64,
    foldback_s: f64,
    /// e^(−h/τ).
    foldback_decay: f64,
}

/// The thermal state: θ, 0 when cold, 1 at the limit.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CurrentLimitState {
    /// θ, dimensionless.
    pub thermal_load: f64,
}

const FIELD: &str = "current_limit";

impl CurrentLimit {
    /// Validated parameters: `0 < I_c < I_peak`, `τ > 0`, `0.5 ≤ n ≤ 4`, `h ≥ 0`.
    pub fn new(
        peak_current_a: f64,
        continuous_current_a: f64,
        time_constant_s: f64,
        loss_exponent: f64,
        foldback_s: f64,
    ) -> Result<Self, ParamError> {
        let peak = params::positive(&format!("{FIELD}.peak_current_a"), peak_current_a)?;
        let ic_field = format!("{FIELD}.continuous_current_a");
        let ic = params::positive(&ic_field, continuous_current_a)?;
        if ic >= peak {
            return Err(ParamError::OutOfRange {
                field: ic_field,
                value: ic,
                allowed: format!("(0, {peak}) (below peak_current_a)"),
            });
        }
        let tau = params::positive(&format!("{FIELD}.time_constant_s"), time_constant_s)?;
        let n = params::within(&format!("{FIELD}.loss_exponent"), loss_exponent, 0.5, 4.0)?;
        let h = params::non_negative(&format!("{FIELD}.foldback_s"), foldback_s)?;
        Ok(Self {
            peak_current_a: peak,
            continuous_current_a: ic,
            time_constant_s: tau,
            loss_exponent: n,
            foldback_s: h,
            foldback_decay: (-h / tau).exp(),
        })
    }

    /// Validates `[current_limit]`, fitting the ratings where given.
    pub fn from_config(c: &CurrentLimitConfig) -> Result<Self, ParamError> {
        match c {
            CurrentLimitConfig::TimeRatings { ratings, loss_exponent, foldback_s } => {
                Self::fit(ratings, *loss_exponent, *foldback_s)
            }
            CurrentLimitConfig::Thermal {
                peak_current_a,
                continuous_current_a,
                time_constant_s,
                loss_exponent,
                foldback_s,
            } => Self::new(
                *peak_current_a,
                *continuous_current_a,
                *time_constant_s,
                *loss_exponent,
                *foldback_s,
            ),
        }
    }

    /// Fits I_c, τ (and n when `loss_exponent` is `None`) to `ratings`; the peak is the highest
    /// rated current. Ratings must have durations falling as the current rises.
    pub fn fit(
        ratings: &[CurrentRating],
        loss_exponent: Option<f64>,
        foldback_s: f64,
    ) -> Result<Self, ParamError> {
        let field = format!("{FIELD}.ratings");
        let h = params::non_negative(&format!("{FIELD}.foldback_s"), foldback_s)?;
        let needed = if loss_exponent.is_some() { 2 } else { 3 };
        if ratings.len() < needed {
            return Err(ParamError::invalid(
                &field,
                format!(
                    "{} rating(s) given; need at least {needed} ({})",
                    ratings.len(),
                    if needed == 3 { "or give loss_exponent" } else { "to fit I_c and τ" }
                ),
            ));
        }
        let mut sorted = [CurrentRating { current_a: 0.0, duration_s: 0.0 }; 16];
        if ratings.len() > sorted.len() {
            return Err(ParamError::invalid(&field, format!("{} ratings; at most 16", ratings.len())));
        }
        for (k, r) in ratings.iter().enumerate() {
            params::positive(&format!("{field}[{k}].current_a"), r.current_a)?;
            params::positive(&format!("{field}[{k}].duration_s"), r.duration_s)?;
            sorted[k] = *r;
        }
        let sorted = &mut sorted[..ratings.len()];
        sorted.sort_by(|a, b| a.current_a.total_cmp(&b.current_a));
        for w in sorted.windows(2) {
            if !(w[1].current_a > w[0].current_a && w[1].duration_s < w[0].duration_s) {
                return Err(ParamError::invalid(
                    &field,
                    format!(
                        "a higher current must have a shorter duration and currents must differ: {} A for {} s vs {} A for {} s",
                        w[0].current_a, w[0].duration_s, w[1].current_a, w[1].duration_s
                    ),
                ));
            }
        }
        let fit = Fit { ratings: sorted, foldback_s: h };
        let (n, w) = match loss_exponent {
            Some(n) => (params::within(&format!("{FIELD}.loss_exponent"), n, 0.5, 4.0)?, fit.best_w(n).0),
            None => {
                let (n, _) = minimise(|n| fit.best_w(n).1, N_RANGE.0, N_RANGE.1, false);
                if n <= N_RANGE.0 * 1.001 || n >= N_RANGE.1 * 0.999 {
                    return Err(ParamError::invalid(
                        &field,
                        format!("no loss exponent in [{}, {}] fits these ratings", N_RANGE.0, N_RANGE.1),
                    ));
                }
                (n, fit.best_w(n).0)
            }
        };
        if w < 100.0 * W_RANGE.0 {
            // I_c under 0.01 % of the lowest rating: the optimum runs into I_c → 0.
            return Err(ParamError::invalid(
                &field,
                format!(
                    "the durations fall more slowly than 1/I^{n:.3} (as I_c → 0): no continuous current fits; \
                     leave loss_exponent out or lower it"
                ),
            ));
        }
        let i_min = sorted[0].current_a;
        let ic = i_min * fit.ic_fraction(w);
        let tau = fit.ln_tau(n, w).0.exp();
        Self::new(sorted[sorted.len() - 1].current_a, ic, tau, n, h)
    }

    /// The peak current, A.
    pub fn peak_current_a(&self) -> f64 {
        self.peak_current_a
    }

    /// I_c, A.
    pub fn continuous_current_a(&self) -> f64 {
        self.continuous_current_a
    }

    /// τ, s.
    pub fn time_constant_s(&self) -> f64 {
        self.time_constant_s
    }

    /// n.
    pub fn loss_exponent(&self) -> f64 {
        self.loss_exponent
    }

    /// h, s.
    pub fn foldback_s(&self) -> f64 {
        self.foldback_s
    }

    /// (|I|/I_c)^n: the thermal load that current `current_a` settles to.
    #[inline]
    fn load(&self, current_a: f64) -> f64 {
        (current_a.abs() / self.continuous_current_a).powf(self.loss_exponent)
    }

    /// The current the controller allows now, A (`I_c ≤ I ≤ I_peak`).
    #[inline]
    pub fn allowed_current_a(&self, s: &CurrentLimitState) -> f64 {
        let d = self.foldback_decay;
        let x = if d < 1.0 { (1.0 - s.thermal_load * d) / (1.0 - d) } else { 1.0 };
        if x <= 1.0 {
            return self.continuous_current_a;
        }
        (self.continuous_current_a * x.powf(1.0 / self.loss_exponent))
            .clamp(self.continuous_current_a, self.peak_current_a)
    }

    /// One step of `dt_s` carrying `current_a` (either sign): the new state and the current
    /// allowed from it, A. Exact for a current constant over the step.
    #[inline]
    pub fn update(&self, s: &CurrentLimitState, current_a: f64, dt_s: f64) -> (CurrentLimitState, f64) {
        let x = self.load(current_a);
        let next = CurrentLimitState {
            thermal_load: x + (s.thermal_load - x) * (-dt_s / self.time_constant_s).exp(),
        };
        (next, self.allowed_current_a(&next))
    }

    /// dθ/dt while carrying `current_a`.
    #[inline]
    pub fn derivatives(&self, s: &CurrentLimitState, current_a: f64) -> CurrentLimitState {
        CurrentLimitState { thermal_load: (self.load(current_a) - s.thermal_load) / self.time_constant_s }
    }

    /// The state a constant `current_a` settles to.
    pub fn steady_state(&self, current_a: f64) -> CurrentLimitState {
        CurrentLimitState { thermal_load: self.load(current_a) }
    }

    /// How long a constant `current_a` is allowed from cold, s: infinite up to I_c, zero above
    /// the peak, else `−τ·ln(1 − (I_c/I)^n) − h` (at least 0).
    pub fn time_allowed_from_cold_s(&self, current_a: f64) -> f64 {
        let i = current_a.abs();
        if i <= self.continuous_current_a {
            return f64::INFINITY;
        }
        if i > self.peak_current_a {
            return 0.0;
        }
        let a = self.loss_exponent * (self.continuous_current_a / i).ln();
        (self.time_constant_s * neg_ln_one_minus_exp(a) - self.foldback_s).max(0.0)
    }
}

/// −ln(1 − e^a) for a < 0, accurate both for e^a → 0 and for e^a → 1.
fn neg_ln_one_minus_exp(a: f64) -> f64 {
    if a < -std::f64::consts::LN_2 { -(-a.exp()).ln_1p() } else { -(-a.exp_m1()).ln() }
}

/// Search range of the loss exponent.
const N_RANGE: (f64, f64) = (0.5, 4.0);
/// Search range of w, where I_c = I_min·(1 − e^(−w)).
const W_RANGE: (f64, f64) = (1e-6, 40.0);

/// The least-squares problem of [`CurrentLimit::fit`]; I_c is parametrised by
/// w = −ln(1 − I_c/I_min) so the search resolves I_c close to the lowest rated current.
struct Fit<'a> {
    ratings: &'a [CurrentRating],
    foldback_s: f64,
}

impl Fit<'_> {
    fn ic_fraction(&self, w: f64) -> f64 {
        -(-w).exp_m1()
    }

    /// The best ln τ for (n, w) and the sum of squared residuals in ln(t + h).
    fn ln_tau(&self, n: f64, w: f64) -> (f64, f64) {
        let i_min = self.ratings[0].current_a;
        let ln_frac = (-(-w).exp()).ln_1p();
        let mut y = [0.0; 16];
        for (k, r) in self.ratings.iter().enumerate() {
            let a = n * ((i_min / r.current_a).ln() + ln_frac); // ln (I_c/I_k)^n < 0
            y[k] = (r.duration_s + self.foldback_s).ln() - neg_ln_one_minus_exp(a).ln();
        }
        let y = &y[..self.ratings.len()];
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let cost: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
        (mean, if cost.is_finite() { cost } else { f64::INFINITY })
    }

    /// The best w for exponent n and its cost.
    fn best_w(&self, n: f64) -> (f64, f64) {
        minimise(|w| self.ln_tau(n, w).1, W_RANGE.0, W_RANGE.1, true)
    }
}

/// Minimises `f` on [lo, hi]: a grid scan (logarithmic when `log`), then golden-section search
/// in the bracket around the best grid point. Returns (x, f(x)).
fn minimise(f: impl Fn(f64) -> f64, lo: f64, hi: f64, log: bool) -> (f64, f64) {
    const GRID: usize = 120;
    let map = |x: f64| if log { x.ln() } else { x };
    let unmap = |u: f64| if log { u.exp() } else { u };
    let (a, b) = (map(lo), map(hi));
    let at = |k: usize| a + (b - a) * k as f64 / GRID as f64;
    let g = |u: f64| f(unmap(u));
    let best = (0..=GRID).map(|k| (k, g(at(k)))).min_by(|p, q| p.1.total_cmp(&q.1)).map_or(0, |p| p.0);
    let u = golden_min(g, at(best.saturating_sub(1)), at((best + 1).min(GRID)), 100);
    (unmap(u), g(u))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thermal_parameters_are_validated() {
        assert!(CurrentLimit::new(600.0, 250.0, 263.0, 1.14, 1.0).is_ok());
        let e = CurrentLimit::new(600.0, 700.0, 263.0, 2.0, 1.0).unwrap_err();
        assert_eq!(e.field(), "current_limit.continuous_current_a");
        let e = CurrentLimit::new(600.0, 250.0, 0.0, 2.0, 1.0).unwrap_err();
        assert_eq!(e.field(), "current_limit.time_constant_s");
        let e = CurrentLimit::new(600.0, 250.0, 10.0, 9.0, 1.0).unwrap_err();
        assert_eq!(e.field(), "current_limit.loss_exponent");
    }

    #[test]
    fn ratings_are_validated() {
        let r = |current_a, duration_s| CurrentRating { current_a, duration_s };
        let e = CurrentLimit::fit(&[r(600.0, 120.0), r(350.0, 300.0)], None, 1.0).unwrap_err();
        assert!(e.to_string().contains("need at least 3"), "{e}");
        let e = CurrentLimit::fit(&[r(600.0, 120.0), r(350.0, 100.0)], Some(2.0), 1.0).unwrap_err();
        assert!(e.to_string().contains("shorter duration"), "{e}");
        let e = CurrentLimit::fit(&[r(600.0, 120.0), r(-1.0, 100.0)], Some(2.0), 1.0).unwrap_err();
        assert_eq!(e.field(), "current_limit.ratings[1].current_a");
        // Durations falling more slowly than 1/I²: 2× the current for 1/3.2 of the time.
        let e = CurrentLimit::fit(&[r(200.0, 200.0), r(100.0, 640.0)], Some(2.0), 0.0).unwrap_err();
        assert!(e.to_string().contains("fall more slowly"), "{e}");
    }

    #[test]
    fn two_ratings_and_a_fixed_exponent_are_met_exactly() {
        let r = |current_a, duration_s| CurrentRating { current_a, duration_s };
        let lim = CurrentLimit::fit(&[r(400.0, 60.0), r(200.0, 600.0)], Some(2.0), 0.0).unwrap();
        assert!((lim.time_allowed_from_cold_s(400.0) / 60.0 - 1.0).abs() < 1e-6);
        assert!((lim.time_allowed_from_cold_s(200.0) / 600.0 - 1.0).abs() < 1e-6);
        // Closed form for n = 2, h = 0: 1 − (I_c/I)² = e^(−t/τ) at both ratings.
        let (ic, tau) = (lim.continuous_current_a(), lim.time_constant_s());
        assert!(((1.0 - (ic / 400.0).powi(2)).ln() + 60.0 / tau).abs() < 1e-6);
    }
}
