//! The exponential midpoint rule (`--solver exp-midpoint`): the plant's windings integrated with
//! their linear R-L decay in closed form, everything else by the explicit midpoint rule.
//!
//! A winding (000 eq. 4–6, 001 eq. 3–5) is `L·di/dt = v − e − R·i`; behind a chopper on a bus of
//! Thevenin source `V = a − b·I` it sees `v = D·V`, so its current decays at
//! `λ = −(R + D²·b/η)/L` ([`crate::drive::Drive::winding_rates_per_s`]). With `v` and the back-EMF
//! `e` held over a step `h`, the step is exact:
//!
//! ```text
//!   i(h) = i_∞ + (i₀ − i_∞)·e^{λh},   i_∞ = (v − e)/R          (the R-L step response)
//!        = i₀ + h·φ₁(λh)·f(i₀),        φ₁(z) = (e^z − 1)/z,  f = di/dt
//! ```
//!
//! The second form is the exponential Euler step, exact for this linear equation whatever `h·λ`
//! (`rl_step` below and its test). The plant is not linear — `R_a(i_a)`, the field's `K(i_f)`,
//! the speed under the back-EMF, the bus's sag — so the rest, `N(x) = f(x) − λ·x`, is sampled at
//! the midpoint, as the two-stage exponential Runge–Kutta method of order 2 (Hochbruck &
//! Ostermann, "Exponential integrators", Acta Numerica 19, 2010, §2.3, with `c₂ = ½`):
//!
//! ```text
//!   y   = x₀ + (h/2)·φ₁(λh/2)·f(x₀)                      (windings; other states: φ₁ = 1)
//!   x₁  = x₀ + h·φ₁(λh)·(f(y) − λ·(y − x₀))               (windings)
//!   x₁  = x₀ + h·f(y)                                     (speed, SOC, RC voltages, energies)
//! ```
//!
//! States without a decay rate (the mechanical node, the store, every energy channel) take the
//! classical explicit midpoint rule — order 2, like the exponential part — and so does a winding
//! slow against the step (`|λh| < 0.01`, e.g. 000's field winding, `τ_f = 0.29 s`), for which
//! it is as accurate. `φ₁(λh/2)` and `φ₁(λh)` come from one `exp_m1` per winding and step. Two right-hand sides per
//! step against RK4's four, and no stability limit from the windings: the largest useful step is
//! set by the current loops (which run once per step) and by the accuracy wanted. Its error
//! against a tight reference, beside RK4, DOPRI5 and RODAS4, is BENCHMARKS.md's work-precision
//! figure. The energy channels are integrated by the same midpoint rule as the speed and the SOC,
//! so the audit closes to the method's order, as with RK4 (`tests/exp_midpoint.rs`).

use super::eval::{Eval, Rhs, State};

/// A winding's slot in the state vector and its decay rate `λ < 0`, 1/s, held over a step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Winding {
    /// The state slot of the winding current.
    pub slot: usize,
    /// `λ = −R/L` (with the bus seen through its chopper), 1/s.
    pub rate_per_s: f64,
}

/// `φ₁(z) = (e^z − 1)/z` (1 at z = 0), by `exp_m1` (no cancellation near 0).
#[inline]
pub fn phi1(z: f64) -> f64 {
    if z.abs() < 1e-8 { 1.0 + 0.5 * z } else { z.exp_m1() / z }
}

/// `(φ₁(z/2), φ₁(z))` from one `exp_m1(z/2)` (`e^z − 1 = (e^{z/2} − 1)·(e^{z/2} + 1)`, no
/// cancellation).
#[inline]
pub fn phi1_half_and_whole(z: f64) -> (f64, f64) {
    if z.abs() < 1e-8 {
        return (1.0 + 0.25 * z, 1.0 + 0.5 * z);
    }
    let em = (0.5 * z).exp_m1();
    (em / (0.5 * z), em * (em + 2.0) / z)
}

/// The exact step of `L·di/dt = v − e − R·i` over `h_s` with `v − e` (V), `R` (Ω) and `L` (H)
/// held, as the exponential Euler form `i₀ + h·φ₁(−hR/L)·(v − e − R·i₀)/L` computes it, A.
pub fn rl_step(i0_a: f64, v_minus_e_v: f64, r_ohm: f64, l_h: f64, h_s: f64) -> f64 {
    let rate = -r_ohm / l_h;
    i0_a + h_s * phi1(rate * h_s) * (v_minus_e_v - r_ohm * i0_a) / l_h
}

/// The two stages over `n_physical` inner slots and `n` updated slots, the slots in `windings`
/// exponentially; returns whether every physical state stayed finite. `k[0]`, `k[1]` hold the
/// stages' derivatives and `k[2]` the midpoint state.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn exp_midpoint_with<R: Rhs>(
    f: &R,
    windings: &[Winding],
    (n_physical, n): (usize, usize),
    x: &mut State,
    k: &mut [State; 5],
    dt: f64,
    start: &mut Eval,
    scratch: &mut Eval,
) -> bool {
    let [k1, k2, y, ..] = k;
    let (m, n) = (n_physical.min(x.len()), n.min(x.len()));
    f.eval::<true>(x, k1, start);
    for i in 0..m {
        y[i] = x[i] + 0.5 * dt * k1[i];
    }
    // φ₁(λh/2) and φ₁(λh) from one `exp_m1`: e^{λh} − 1 = (e^{λh/2} − 1)·(e^{λh/2} + 1).
    let mut phi = [(1.0, 1.0); 8];
    debug_assert!(windings.len() <= phi.len());
    for (w, p) in windings.iter().zip(phi.iter_mut()) {
        *p = phi1_half_and_whole(w.rate_per_s * dt);
        let o = w.slot;
        y[o] = x[o] + 0.5 * dt * p.0 * k1[o];
    }
    f.eval::<false>(y, k2, scratch);
    // The windings' effective slope over the step: φ₁(λh)·(f(y) − λ·(y − x₀)).
    for (w, p) in windings.iter().zip(phi.iter()) {
        let o = w.slot;
        k2[o] = p.1 * (k2[o] - w.rate_per_s * (y[o] - x[o]));
    }
    let mut finite = true;
    for i in 0..m {
        x[i] += dt * k2[i];
        finite &= x[i].is_finite();
    }
    for i in m..n {
        x[i] += dt * k2[i];
    }
    finite
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exponential step against the closed form of an R-L step response,
    /// `i(t) = i_∞ + (i₀ − i_∞)·e^{−tR/L}`, for steps from far below to far beyond the time
    /// constant (where explicit RK4 diverges: `h·R/L > 2.79`).
    #[test]
    fn rl_step_is_the_closed_form_step_response() {
        // 000's MUEV armature: R_a = 0.0335 Ω at 100 A, τ_a = 2.4 ms (L_a = τ_a·R_a); 20 V across.
        let (r, tau, i0, v): (f64, f64, f64, f64) = (0.0335, 2.4e-3, 40.0, 20.0);
        let l = tau * r;
        for h in [1e-7, 1e-5, 1e-4, 1e-3, 2.4e-3, 1e-2, 0.1] {
            let closed = v / r + (i0 - v / r) * (-h / tau).exp();
            let got = rl_step(i0, v, r, l, h);
            assert!((got - closed).abs() <= 1e-12 * closed.abs(), "h = {h}: {got} vs {closed}");
        }
        // Two half steps are one whole step (the held-input solution is a flow).
        let half = rl_step(rl_step(i0, v, r, l, 5e-4), v, r, l, 5e-4);
        assert!((half - rl_step(i0, v, r, l, 1e-3)).abs() < 1e-10);
    }

    /// φ₁ near and away from zero: its series `1 + z/2 + z²/6 + z³/24` and `(e^z − 1)/z`; the pair
    /// `(φ₁(z/2), φ₁(z))` from one `exp_m1` equals the two evaluated apart.
    #[test]
    fn phi1_matches_its_series_and_its_definition() {
        for z in [-60.0, -3.0, -0.7, -1e-3, -1e-9, 0.0, 2e-9, 0.4] {
            let (half, whole) = phi1_half_and_whole(z);
            assert!((half - phi1(0.5 * z)).abs() < 1e-14 * half.abs(), "{z}");
            assert!((whole - phi1(z)).abs() < 1e-14 * whole.abs(), "{z}");
        }
        for z in [0.0, 1e-12, -1e-9, 1e-6, -1e-4] {
            let series = 1.0 + z / 2.0 + z * z / 6.0 + z * z * z / 24.0;
            assert!((phi1(z) - series).abs() < 1e-15, "{z}");
        }
        for z in [-50.0, -2.0, -0.5, 0.3] {
            let def = (f64::exp(z) - 1.0) / z;
            assert!((phi1(z) - def).abs() < 1e-14 * def.abs(), "{z}");
        }
    }
}
