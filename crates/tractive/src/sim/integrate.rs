//! ODE integrators for the dynamic (causal) mode: a fixed-step RK4 for real-time and co-simulation
//! stepping, and two adaptive solvers for accuracy runs — an explicit Dormand–Prince 5(4)
//! ([`Dopri5`], `integrate/dopri5.rs`) and a linearly implicit, L-stable Rosenbrock method of
//! order 4(3) ([`Rodas4`], `integrate/rodas4.rs`) for stiff systems. Why these and not a crate:
//! `docs/adr/0005-ode-solvers.md`.
//!
//! All three work on a flat state `y: &mut [f64]` (ADR 0004: the simulation packs the typed
//! component states into it) and a right-hand side `rhs(t, y, dy)` that writes `dy = f(t, y)`.
//! Scratch buffers are allocated once, by state length, when the solver is made; no step
//! allocates. Every solver is deterministic: the same inputs give bit-identical outputs.
//!
//! ```text
//! RK4 (classical):  k1 = f(t, y)            k2 = f(t + h/2, y + h/2·k1)
//!                   k3 = f(t + h/2, y + h/2·k2)   k4 = f(t + h, y + h·k3)
//!                   y ← y + h/6·(k1 + 2k2 + 2k3 + k4)           global error O(h⁴)
//! ```
//!
//! [`Integrator::integrate`] advances `y` from `t0` to exactly `t1` (the last step is shortened to
//! land on `t1`; RK4 takes `⌈(t1 − t0)/h_max⌉` equal steps). **Discontinuities** — drive-cycle
//! samples, PWM carrier edges, a changed duty — are handled by the caller stopping at them:
//! integrate segment by segment ([`integrate_segments`]), so that no step straddles a kink and the
//! right-hand side is never evaluated outside the segment it belongs to. A step that straddles a
//! kink costs rejected steps in the adaptive solvers and an O(h) error in RK4.
//!
//! The adaptive solvers measure the local error in the weighted RMS norm of Hairer, Nørsett and
//! Wanner (Solving ODEs I, §II.4, eq. 4.11):
//! `err = √(1/n·Σ (e_i / (atol + rtol·max(|y_i|, |y_new_i|)))²)`, and accept a step when
//! `err ≤ 1`. The tolerances bound the local error per step, not the global error.

mod dopri5;
mod rodas4;

pub use dopri5::Dopri5;
pub use rodas4::Rodas4;

use thiserror::Error;

use crate::numeric::rk4;

/// Why an integration stopped before reaching its end time. `y` then holds the last accepted
/// state (at the time named in the error, where there is one).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IntegrateError {
    /// The state slice does not have the length the solver was made for.
    #[error("state has {found} elements; the solver was made for {expected}")]
    LengthMismatch {
        /// Length the solver was made for.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// `t0`, `t1` or a breakpoint is not finite, or time runs backwards.
    #[error("invalid interval [{t0}, {t1}]: both ends must be finite and t1 >= t0")]
    InvalidInterval {
        /// Start time, s.
        t0: f64,
        /// End time, s.
        t1: f64,
    },
    /// A solver option is out of range (tolerances, step limits).
    #[error("invalid solver option `{option}` = {value}; allowed: {allowed}")]
    InvalidOption {
        /// The option, e.g. `rtol`.
        option: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },
    /// The step size fell below the round-off limit `16·ε·|t|`: the problem is singular or
    /// discontinuous at `t` (a breakpoint the caller did not give?).
    #[error("step size {h} s at t = {t} s is below the round-off limit")]
    StepTooSmall {
        /// Time reached, s.
        t: f64,
        /// The step size that was too small, s.
        h: f64,
    },
    /// The step budget ([`AdaptiveOptions::max_steps`]) ran out; for an explicit solver this
    /// usually means the problem is stiff.
    #[error("gave up after {steps} steps at t = {t} s (max_steps)")]
    TooManySteps {
        /// Time reached, s.
        t: f64,
        /// Steps taken (accepted and rejected).
        steps: usize,
    },
    /// The right-hand side returned NaN or infinity at `t` for every step size tried.
    #[error("the right-hand side is not finite at t = {t} s")]
    NotFinite {
        /// Time, s.
        t: f64,
    },
    /// The Rosenbrock iteration matrix `I/(hγ) − J` stayed singular as the step was halved.
    #[error("singular iteration matrix at t = {t} s")]
    SingularMatrix {
        /// Time, s.
        t: f64,
    },
}

/// Work counters of a solver, accumulated over its calls until [`Stats::default`] replaces them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error test failed, or a non-finite right-hand side).
    pub rejected: usize,
    /// Right-hand side evaluations (including those for finite-difference Jacobians).
    pub rhs_evals: usize,
    /// Jacobian evaluations (analytic or finite-difference).
    pub jacobian_evals: usize,
    /// LU decompositions of the iteration matrix.
    pub decompositions: usize,
}

/// Options of the adaptive solvers. Build with [`AdaptiveOptions::new`] and the `with_*` methods,
/// which validate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance, in [1e-14, 1).
    pub rtol: f64,
    /// Absolute tolerance, in the state's units, > 0 (one value for all components).
    pub atol: f64,
    /// Largest step, s, > 0 (default ∞).
    pub h_max: f64,
    /// First step, s; `None`: chosen from the right-hand side (Hairer's starting-step algorithm).
    pub h_initial: Option<f64>,
    /// Budget of steps (accepted + rejected) for one [`Integrator::integrate`] call.
    pub max_steps: usize,
}

impl AdaptiveOptions {
    /// Tolerances `rtol` and `atol`; `h_max = ∞`, automatic first step, 1 000 000 steps.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, IntegrateError> {
        if !(1e-14..1.0).contains(&rtol) {
            return Err(IntegrateError::InvalidOption { option: "rtol", value: rtol, allowed: "[1e-14, 1)" });
        }
        if !(atol > 0.0 && atol.is_finite()) {
            return Err(IntegrateError::InvalidOption { option: "atol", value: atol, allowed: "> 0" });
        }
        Ok(Self { rtol, atol, h_max: f64::INFINITY, h_initial: None, max_steps: 1_000_000 })
    }

    /// The largest step, s (> 0; ∞ allowed).
    pub fn with_max_step(mut self, h_max: f64) -> Result<Self, IntegrateError> {
        if h_max.is_nan() || h_max <= 0.0 {
            return Err(IntegrateError::InvalidOption { option: "h_max", value: h_max, allowed: "> 0" });
        }
        self.h_max = h_max;
        Ok(self)
    }

    /// The first step, s (finite, > 0).
    pub fn with_initial_step(mut self, h0: f64) -> Result<Self, IntegrateError> {
        if !(h0 > 0.0 && h0.is_finite()) {
            return Err(IntegrateError::InvalidOption { option: "h_initial", value: h0, allowed: "> 0" });
        }
        self.h_initial = Some(h0);
        Ok(self)
    }

    /// The step budget per call (≥ 1).
    pub fn with_max_steps(mut self, max_steps: usize) -> Result<Self, IntegrateError> {
        if max_steps == 0 {
            return Err(IntegrateError::InvalidOption { option: "max_steps", value: 0.0, allowed: ">= 1" });
        }
        self.max_steps = max_steps;
        Ok(self)
    }
}

/// A solver that advances a flat state over an interval. The right-hand side `rhs(t, y, dy)`
/// writes `dy = dy/dt` at `(t, y)`; it is only evaluated at times within `[t0, t1]`.
pub trait Integrator {
    /// The state length the solver was made for.
    fn len(&self) -> usize;

    /// Whether the solver is for an empty state.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Advances `y` from `t0` to exactly `t1`. On error `y` holds the last accepted state.
    fn integrate<F>(&mut self, rhs: &mut F, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), IntegrateError>
    where
        F: FnMut(f64, &[f64], &mut [f64]);

    /// The work done so far.
    fn stats(&self) -> Stats;
}

/// Integrates over consecutive segments `[breakpoints[k], breakpoints[k+1]]`, stopping exactly at
/// each breakpoint. `rhs(k, t, y, dy)` is told the segment `k` it is evaluated in, so an input
/// that jumps at a breakpoint (a duty cycle, a cycle sample's acceleration) is unambiguous there;
/// `observe(k, t, y)` is called at every breakpoint, first with `k = 0` at `breakpoints[0]`, then
/// with the segment just finished. The breakpoints must be finite and non-decreasing (an empty
/// segment is skipped).
pub fn integrate_segments<I, F, O>(
    solver: &mut I,
    rhs: &mut F,
    breakpoints: &[f64],
    y: &mut [f64],
    mut observe: O,
) -> Result<(), IntegrateError>
where
    I: Integrator,
    F: FnMut(usize, f64, &[f64], &mut [f64]),
    O: FnMut(usize, f64, &[f64]),
{
    if let Some(&t) = breakpoints.first() {
        if !t.is_finite() {
            return Err(IntegrateError::InvalidInterval { t0: t, t1: t });
        }
        observe(0, t, y);
    }
    for (k, w) in breakpoints.windows(2).enumerate() {
        let mut seg = |t: f64, y: &[f64], dy: &mut [f64]| rhs(k, t, y, dy);
        solver.integrate(&mut seg, w[0], w[1], y)?;
        observe(k, w[1], y);
    }
    Ok(())
}

/// Classical fixed-step fourth-order Runge–Kutta. Scratch `k1…k4` and `tmp` are allocated once by
/// state length; [`Rk4::step`] and [`Integrator::integrate`] allocate nothing. The stage and update
/// formulas are the crate's one RK4 (`numeric::rk4`), shared with the plant's own step
/// (`plant::eval::rk4_step`), which keeps its loop for its fixed, blocked state.
#[derive(Debug, Clone, PartialEq)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    h_max: f64,
    stats: Stats,
}

impl Rk4 {
    /// An RK4 for states of length `n` whose [`Integrator::integrate`] takes equal steps of at
    /// most `h_max` seconds (finite, > 0).
    pub fn new(n: usize, h_max: f64) -> Result<Self, IntegrateError> {
        if !(h_max > 0.0 && h_max.is_finite()) {
            return Err(IntegrateError::InvalidOption {
                option: "h_max",
                value: h_max,
                allowed: "finite, > 0",
            });
        }
        let z = vec![0.0; n];
        Ok(Self {
            k1: z.clone(),
            k2: z.clone(),
            k3: z.clone(),
            k4: z.clone(),
            tmp: z,
            h_max,
            stats: Stats::default(),
        })
    }

    /// The step bound, s.
    pub fn max_step(&self) -> f64 {
        self.h_max
    }

    /// One step of size `h` from `(t, y)`; `y` is overwritten with the state at `t + h`.
    pub fn step<F>(&mut self, rhs: &mut F, t: f64, h: f64, y: &mut [f64]) -> Result<(), IntegrateError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        check_len(self.k1.len(), y.len())?;
        let half = 0.5 * h;
        rhs(t, y, &mut self.k1);
        for ((s, &yi), &k) in self.tmp.iter_mut().zip(y.iter()).zip(&self.k1) {
            *s = rk4::stage(yi, half, k);
        }
        rhs(t + half, &self.tmp, &mut self.k2);
        for ((s, &yi), &k) in self.tmp.iter_mut().zip(y.iter()).zip(&self.k2) {
            *s = rk4::stage(yi, half, k);
        }
        rhs(t + half, &self.tmp, &mut self.k3);
        for ((s, &yi), &k) in self.tmp.iter_mut().zip(y.iter()).zip(&self.k3) {
            *s = rk4::stage(yi, h, k);
        }
        rhs(t + h, &self.tmp, &mut self.k4);
        let sixth = h / 6.0;
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = rk4::update(*yi, sixth, self.k1[i], self.k2[i], self.k3[i], self.k4[i]);
        }
        self.stats.steps += 1;
        self.stats.rhs_evals += 4;
        Ok(())
    }
}

impl Integrator for Rk4 {
    fn len(&self) -> usize {
        self.k1.len()
    }

    /// `⌈(t1 − t0)/h_max⌉` equal steps (a ratio within round-off of an integer counts as that
    /// integer, so `h_max = (t1 − t0)/n` gives exactly `n` steps); step `j` starts at
    /// `t0 + j·(t1 − t0)/n` (computed, not accumulated, so the last step ends exactly at `t1`).
    fn integrate<F>(&mut self, rhs: &mut F, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), IntegrateError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        check_interval(t0, t1)?;
        check_len(self.k1.len(), y.len())?;
        let span = t1 - t0;
        if span == 0.0 {
            return Ok(());
        }
        // Round-off in `t1 − t0` (a few ulps of the end times) must not add a step.
        let slack = 4.0 * f64::EPSILON * t0.abs().max(t1.abs());
        let n = ((span - slack) / self.h_max * (1.0 - 4.0 * f64::EPSILON)).ceil().max(1.0);
        let count = n as u64;
        for j in 0..count {
            let ta = t0 + span * (j as f64 / n);
            let tb = if j + 1 == count { t1 } else { t0 + span * ((j + 1) as f64 / n) };
            self.step(rhs, ta, tb - ta, y)?;
        }
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

/// `Ok` when `found == expected`.
/// One more attempt of an adaptive step from `t` towards `t1` with proposed size `h`: counts it
/// against `max_steps`, lands exactly on `t1` (no sliver shorter than 1 % of a step is left), and
/// refuses a step too small to advance `t`. Returns `(h, last)`.
pub(crate) fn next_attempt(
    attempts: &mut usize,
    max_steps: usize,
    t: f64,
    t1: f64,
    h: f64,
) -> Result<(f64, bool), IntegrateError> {
    if *attempts >= max_steps {
        return Err(IntegrateError::TooManySteps { t, steps: *attempts });
    }
    *attempts += 1;
    let remaining = t1 - t;
    let last = h >= remaining * 0.99;
    let h = if last { remaining } else { h };
    if h < 16.0 * f64::EPSILON * t.abs().max(1e-300) || h <= 0.0 {
        return Err(IntegrateError::StepTooSmall { t, h });
    }
    Ok((h, last))
}

pub(crate) fn check_len(expected: usize, found: usize) -> Result<(), IntegrateError> {
    if expected == found { Ok(()) } else { Err(IntegrateError::LengthMismatch { expected, found }) }
}

/// `Ok` when both ends are finite and `t1 ≥ t0`.
pub(crate) fn check_interval(t0: f64, t1: f64) -> Result<(), IntegrateError> {
    if t0.is_finite() && t1.is_finite() && t1 >= t0 {
        Ok(())
    } else {
        Err(IntegrateError::InvalidInterval { t0, t1 })
    }
}

/// The weighted RMS norm of an error estimate `e` against the states before (`y0`) and after
/// (`y1`) a step: `√(1/n·Σ (e_i/(atol + rtol·max(|y0_i|, |y1_i|)))²)` (NaN propagates).
pub(crate) fn error_norm(e: &[f64], y0: &[f64], y1: &[f64], rtol: f64, atol: f64) -> f64 {
    if e.is_empty() {
        return 0.0;
    }
    let mut sum = 0.0;
    for ((&ei, &a), &b) in e.iter().zip(y0).zip(y1) {
        let sc = atol + rtol * a.abs().max(b.abs());
        let r = ei / sc;
        sum += r * r;
    }
    (sum / e.len() as f64).sqrt()
}

/// The weighted RMS norm of `v` with weights `atol + rtol·|y|`.
pub(crate) fn scaled_norm(v: &[f64], y: &[f64], rtol: f64, atol: f64) -> f64 {
    error_norm(v, y, y, rtol, atol)
}

/// Hairer's starting step (Solving ODEs I, §II.4, "starting step size"): from `f0 = f(t, y)` and
/// one Euler trial step, `h = min(100·h0, (0.01/max(d1, d2))^(1/(order+1)))`, bounded by
/// `h_max` and by the interval. Uses `y1`/`f1` as scratch; costs one right-hand-side evaluation.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<F>(
    rhs: &mut F,
    t: f64,
    y: &[f64],
    f0: &[f64],
    order: i32,
    opts: &AdaptiveOptions,
    span: f64,
    y1: &mut [f64],
    f1: &mut [f64],
) -> f64
where
    F: FnMut(f64, &[f64], &mut [f64]),
{
    let (rtol, atol) = (opts.rtol, opts.atol);
    let d0 = scaled_norm(y, y, rtol, atol);
    let d1 = scaled_norm(f0, y, rtol, atol);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    h0 = h0.min(opts.h_max).min(span);
    for ((a, &yi), &fi) in y1.iter_mut().zip(y).zip(f0) {
        *a = yi + h0 * fi;
    }
    rhs(t + h0, y1, f1);
    for (a, &b) in f1.iter_mut().zip(f0) {
        *a -= b;
    }
    let d2 = scaled_norm(f1, y, rtol, atol) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / f64::from(order + 1))
    };
    let h = (100.0 * h0).min(h1).min(opts.h_max).min(span);
    if h.is_finite() && h > 0.0 { h } else { span.min(1e-6) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_lands_on_the_end_and_counts_its_work() {
        let mut rk = Rk4::new(1, 0.3).unwrap();
        let mut y = [1.0];
        let mut last_t = 0.0;
        let mut f = |t: f64, _y: &[f64], dy: &mut [f64]| {
            last_t = t;
            dy[0] = 1.0;
        };
        rk.integrate(&mut f, 0.0, 1.0, &mut y).unwrap();
        assert_eq!(last_t, 1.0);
        assert!((y[0] - 2.0).abs() < 1e-15);
        assert_eq!(rk.stats().steps, 4);
        assert_eq!(rk.stats().rhs_evals, 16);
        assert_eq!(
            rk.integrate(&mut |_, _, _| {}, 0.0, 1.0, &mut [0.0, 1.0]),
            Err(IntegrateError::LengthMismatch { expected: 1, found: 2 })
        );
        assert!(matches!(
            rk.integrate(&mut |_, _, _| {}, 1.0, 0.0, &mut y),
            Err(IntegrateError::InvalidInterval { .. })
        ));
        assert!(Rk4::new(1, 0.0).is_err());
        assert!(Rk4::new(1, f64::INFINITY).is_err());
    }

    #[test]
    fn options_validate() {
        assert!(AdaptiveOptions::new(0.0, 1e-6).is_err());
        assert!(AdaptiveOptions::new(1e-6, 0.0).is_err());
        let o = AdaptiveOptions::new(1e-6, 1e-9).unwrap();
        assert!(o.with_max_step(-1.0).is_err());
        assert!(o.with_initial_step(f64::NAN).is_err());
        assert!(o.with_max_steps(0).is_err());
        assert_eq!(o.with_max_steps(7).unwrap().max_steps, 7);
    }

    #[test]
    fn error_norm_is_the_weighted_rms() {
        let e = [1e-6, -2e-6];
        let y = [1.0, 0.0];
        let n = error_norm(&e, &y, &y, 1e-3, 1e-3);
        let want = (((1e-6 / 2e-3_f64).powi(2) + (2e-6 / 1e-3_f64).powi(2)) / 2.0).sqrt();
        assert!((n - want).abs() < 1e-15 * want.max(1.0));
    }
}
