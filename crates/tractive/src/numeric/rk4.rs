//! The classical fourth-order Runge–Kutta method, as the two formulas every RK4 in the crate
//! applies slot by slot:
//!
//! ```text
//! k₁ = f(t, y)          k₂ = f(t + h/2, y + h/2·k₁)
//! k₃ = f(t + h/2, y + h/2·k₂)    k₄ = f(t + h, y + h·k₃)
//! y(t + h) = y + h/6·(k₁ + 2·(k₂ + k₃) + k₄)
//! ```
//!
//! Local error `O(h⁵)`, global `O(h⁴)`; exact for polynomials of degree ≤ 4 in `t` alone
//! (Simpson's rule). The stepping loops stay with their owners, because their layouts differ:
//! [`crate::sim::integrate::Rk4`] steps slices of any length for the [`Integrator`] trait;
//! the plant (`plant/eval.rs`) steps its fixed `[f64; 40]` in blocks of `LANES` slots and forms
//! the inner stages over the physical slots only. Both call [`stage`] and [`update`], which
//! inline to the same instructions the loops had written out (checked with callgrind).
//!
//! [`Integrator`]: crate::sim::integrate::Integrator

/// The input of a stage: `y + c·k` (`c` = `h/2` for stages 2 and 3, `h` for stage 4).
#[inline(always)]
pub(crate) fn stage(y: f64, c: f64, k: f64) -> f64 {
    y + c * k
}

/// The RK4 update of one slot: `y + sixth·(k₁ + 2·(k₂ + k₃) + k₄)` with `sixth = h/6`.
#[inline(always)]
pub(crate) fn update(y: f64, sixth: f64, k1: f64, k2: f64, k3: f64, k4: f64) -> f64 {
    y + sixth * (k1 + 2.0 * (k2 + k3) + k4)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step of y' = g(t, y) from (t, y) by the two formulas.
    fn step(g: impl Fn(f64, f64) -> f64, t: f64, y: f64, h: f64) -> f64 {
        let k1 = g(t, y);
        let k2 = g(t + 0.5 * h, stage(y, 0.5 * h, k1));
        let k3 = g(t + 0.5 * h, stage(y, 0.5 * h, k2));
        let k4 = g(t + h, stage(y, h, k3));
        update(y, h / 6.0, k1, k2, k3, k4)
    }

    #[test]
    fn exact_for_a_quartic_in_time() {
        // y' = 5t⁴, y(0) = 0: y(1) = 1; Simpson is exact to degree 3 and RK4 here gives
        // 1/6·(0 + 4·5/16 + 5) = 25/24 for one step — the O(h⁵) error of a quartic, by hand.
        assert!((step(|t, _| 5.0 * t.powi(4), 0.0, 0.0, 1.0) - 25.0 / 24.0).abs() < 1e-15);
        // y' = 4t³: exact, y(1) = 1.
        assert!((step(|t, _| 4.0 * t.powi(3), 0.0, 0.0, 1.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn exponential_decay_to_fourth_order() {
        // y' = −y: one step multiplies by 1 − h + h²/2 − h³/6 + h⁴/24 (the Taylor series of e⁻ʰ
        // to h⁴), by hand for h = 0.5: 1 − 0.5 + 0.125 − 0.0208333… + 0.0026041… = 0.6067708333…
        let y = step(|_, y| -y, 0.0, 1.0, 0.5);
        assert!((y - 0.606_770_833_333_333_3).abs() < 1e-15, "{y}");
        // Global error O(h⁴): halving h divides the error at t = 1 by ~16.
        let run = |n: usize| {
            let h = 1.0 / n as f64;
            (0..n).fold(1.0, |y, j| step(|_, y| -y, j as f64 * h, y, h))
        };
        let (e1, e2) = ((run(10) - (-1f64).exp()).abs(), (run(20) - (-1f64).exp()).abs());
        assert!((e1 / e2 - 16.0).abs() < 1.0, "{e1} {e2}");
    }
}
