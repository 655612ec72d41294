//! Dormand–Prince 5(4): the explicit embedded Runge–Kutta pair of Dormand & Prince (1980), as in
//! Hairer, Nørsett & Wanner, Solving ODEs I, §II.5, Table 5.2 (the `DOPRI5` code), with the
//! PI step-size controller of Gustafsson (ibid. §IV.2, eq. 2.43c; `β = 0.04`).
//!
//! ```text
//! y₁ = y₀ + h·Σ b_i k_i            (5th order, local extrapolation)
//! e  = h·Σ (b_i − b̂_i) k_i          (difference to the embedded 4th-order solution)
//! fac = err^(0.2 − 0.75β) / err_prev^β,   h_new = h / clamp(fac/0.9, 1/10, 5)
//! ```
//!
//! First-same-as-last: the stage `k7 = f(t + h, y₁)` of an accepted step is `k1` of the next one,
//! so a step costs six evaluations. Each [`Integrator::integrate`] call starts fresh with
//! `k1 = f(t0, y)` (the right-hand side may have changed at the breakpoint), but keeps the step
//! size reached before, bounded by the new interval.
//!
//! Explicit: on a stiff problem the step is held at the stability limit (≈ 3.3/|λ_max|) whatever
//! the tolerance — use [`super::Rodas4`] there.

use super::{
    AdaptiveOptions, IntegrateError, Integrator, Stats, check_interval, check_len, error_norm, initial_step,
    next_attempt,
};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (= the last row of A, FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// b − b̂ (b̂ the 4th-order weights 5179/57600, 0, 7571/16695, 393/640, −92097/339200, 187/2100, 1/40).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
/// Smallest `h_old/h_new` (step grows at most ×10).
const FAC_MIN: f64 = 0.1;
/// Largest `h_old/h_new` (step shrinks at most ×5).
const FAC_MAX: f64 = 5.0;

/// The Dormand–Prince 5(4) solver with its scratch buffers (allocated once, by state length).
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5 {
    opts: AdaptiveOptions,
    k: [Vec<f64>; 7],
    y_stage: Vec<f64>,
    y_new: Vec<f64>,
    err: Vec<f64>,
    /// Step to try next, s (0: not chosen yet).
    h: f64,
    /// The previous accepted error (PI memory).
    err_prev: f64,
    stats: Stats,
}

impl Dopri5 {
    /// A solver for states of length `n`.
    pub fn new(n: usize, opts: AdaptiveOptions) -> Self {
        let z = vec![0.0; n];
        Self {
            opts,
            k: std::array::from_fn(|_| z.clone()),
            y_stage: z.clone(),
            y_new: z.clone(),
            err: z,
            h: 0.0,
            err_prev: 1e-4,
            stats: Stats::default(),
        }
    }

    /// The options.
    pub fn options(&self) -> &AdaptiveOptions {
        &self.opts
    }

    /// The step the solver would try next, s (0 before the first step).
    pub fn next_step(&self) -> f64 {
        self.h
    }

    /// Forgets the step size and controller memory (the next call chooses a first step again).
    pub fn reset(&mut self) {
        self.h = 0.0;
        self.err_prev = 1e-4;
    }

    /// `y_stage = y + h·Σ a_j k_j` over the first `a.len()` stages.
    fn stage(&mut self, y: &[f64], h: f64, a: &[f64]) {
        for (i, s) in self.y_stage.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (j, &aj) in a.iter().enumerate() {
                acc += aj * self.k[j][i];
            }
            *s = y[i] + h * acc;
        }
    }
}

impl Integrator for Dopri5 {
    fn len(&self) -> usize {
        self.y_new.len()
    }

    fn integrate<F>(&mut self, rhs: &mut F, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), IntegrateError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        check_interval(t0, t1)?;
        check_len(self.len(), y.len())?;
        if t1 == t0 {
            return Ok(());
        }
        let expo1 = 0.2 - BETA * 0.75;
        let mut t = t0;
        rhs(t, y, &mut self.k[0]);
        self.stats.rhs_evals += 1;
        if self.h <= 0.0 {
            self.h = match self.opts.h_initial {
                Some(h0) => h0,
                None => {
                    let (a, b) = self.k.split_at_mut(1);
                    self.stats.rhs_evals += 1;
                    initial_step(rhs, t, y, &a[0], 5, &self.opts, t1 - t0, &mut self.y_stage, &mut b[0])
                }
            };
        }
        let mut h = self.h.min(self.opts.h_max);
        let mut last_rejected = false;
        let mut attempts = 0usize;
        loop {
            let last;
            (h, last) = next_attempt(&mut attempts, self.opts.max_steps, t, t1, h)?;
            self.stage(y, h, &[A21]);
            rhs(t + C2 * h, &self.y_stage, &mut self.k[1]);
            self.stage(y, h, &[A31, A32]);
            rhs(t + C3 * h, &self.y_stage, &mut self.k[2]);
            self.stage(y, h, &[A41, A42, A43]);
            rhs(t + C4 * h, &self.y_stage, &mut self.k[3]);
            self.stage(y, h, &[A51, A52, A53, A54]);
            rhs(t + C5 * h, &self.y_stage, &mut self.k[4]);
            self.stage(y, h, &[A61, A62, A63, A64, A65]);
            let t_new = if last { t1 } else { t + h };
            rhs(t_new, &self.y_stage, &mut self.k[5]);
            for i in 0..y.len() {
                let k = &self.k;
                self.y_new[i] =
                    y[i] + h * (B1 * k[0][i] + B3 * k[2][i] + B4 * k[3][i] + B5 * k[4][i] + B6 * k[5][i]);
            }
            rhs(t_new, &self.y_new, &mut self.k[6]);
            self.stats.rhs_evals += 6;
            for i in 0..y.len() {
                let k = &self.k;
                self.err[i] = h
                    * (E1 * k[0][i]
                        + E3 * k[2][i]
                        + E4 * k[3][i]
                        + E5 * k[4][i]
                        + E6 * k[5][i]
                        + E7 * k[6][i]);
            }
            let err = error_norm(&self.err, y, &self.y_new, self.opts.rtol, self.opts.atol);
            if !err.is_finite() {
                // A non-finite stage: shrink hard and retry.
                self.stats.rejected += 1;
                h *= 0.1;
                last_rejected = true;
                continue;
            }
            let fac11 = err.powf(expo1);
            if err <= 1.0 {
                let fac = (fac11 / self.err_prev.powf(BETA) / SAFETY).clamp(FAC_MIN, FAC_MAX);
                let mut h_new = h / fac;
                self.err_prev = err.max(1e-4);
                self.stats.steps += 1;
                y.copy_from_slice(&self.y_new);
                let (first, rest) = self.k.split_at_mut(1);
                first[0].copy_from_slice(&rest[5]);
                t = t_new;
                if last_rejected {
                    h_new = h_new.min(h);
                }
                last_rejected = false;
                if last {
                    // Keep the controller's proposal for the next interval (not the clipped step).
                    self.h = h_new.min(self.opts.h_max);
                    return Ok(());
                }
                h = h_new.min(self.opts.h_max);
            } else {
                self.stats.rejected += 1;
                h /= (fac11 / SAFETY).min(FAC_MAX);
                last_rejected = true;
            }
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tableau_is_consistent() {
        // Row sums equal the nodes; both weight sets sum to 1.
        assert!((A21 - C2).abs() < 1e-16);
        assert!((A31 + A32 - C3).abs() < 1e-15);
        assert!((A41 + A42 + A43 - C4).abs() < 1e-15);
        assert!((A51 + A52 + A53 + A54 - C5).abs() < 1e-14);
        assert!((A61 + A62 + A63 + A64 + A65 - 1.0).abs() < 1e-14);
        assert!((B1 + B3 + B4 + B5 + B6 - 1.0).abs() < 1e-15);
        assert!((E1 + E3 + E4 + E5 + E6 + E7).abs() < 1e-16);
    }

    #[test]
    fn exponential_decay_meets_the_tolerance() {
        let opts = AdaptiveOptions::new(1e-10, 1e-12).unwrap();
        let mut s = Dopri5::new(1, opts);
        let mut y = [1.0];
        s.integrate(&mut |_, y: &[f64], dy: &mut [f64]| dy[0] = -y[0], 0.0, 2.0, &mut y).unwrap();
        assert!((y[0] - (-2.0f64).exp()).abs() < 1e-10, "{}", y[0]);
        let st = s.stats();
        assert!(st.steps > 10 && st.steps < 200, "{st:?}");
        assert_eq!(st.rhs_evals, 2 + 6 * (st.steps + st.rejected));
    }
}
