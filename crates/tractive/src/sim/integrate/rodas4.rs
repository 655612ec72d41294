//! RODAS4: the stiffly accurate, L-stable Rosenbrock method of order 4 with an embedded order-3
//! error estimate, six stages (Hairer & Wanner, Solving ODEs II, §IV.7, Table 7.2 and the code
//! `RODAS`; coefficients as in `rodas.f`, subroutine `RODAS4`, cross-checked against KPP's
//! `Rodas4` tableau).
//!
//! ```text
//! W = I/(h·γ) − J,   J = ∂f/∂y(t₀, y₀),   f_t = ∂f/∂t(t₀, y₀),   γ = 1/4
//! W·k_i = f(t₀ + α_i h, y₀ + Σ_{j<i} a_ij k_j) + Σ_{j<i} (c_ij/h)·k_j + h·d_i·f_t
//! y₁ = y₀ + Σ_{j<5} a_5j k_j + k₅ + k₆,      error estimate e = k₆
//! ```
//!
//! One Jacobian and one LU decomposition per step (a rejected step re-factors `W` with the new
//! `h` but keeps `J`); no Newton iteration, so there is no convergence failure to handle. Step
//! control: `fac = clamp(err^(1/4)/0.9, 1/6, 5)`, `h_new = h/fac`, with Gustafsson's predictive
//! correction after accepted steps (as `RODAS` does by default).
//!
//! The Jacobian is a forward difference, column by column, with `δ_j = √(ε·max(1e-5, |y_j|))`
//! (n extra evaluations), or the caller's ([`Rodas4::integrate_with_jacobian`]). `f_t` is a
//! forward difference too unless the system is declared autonomous
//! ([`Rodas4::with_autonomous`]); its probe never leaves the current interval. The linear solves
//! use a dense LU with partial pivoting in the solver's own buffers: fine for the few states of a
//! vehicle, O(n³) per step for large ones.
//!
//! Being a one-step method, it restarts at a breakpoint at no cost beyond the first step, which
//! suits segment-by-segment integration (drive-cycle samples, PWM edges).

use super::{
    AdaptiveOptions, IntegrateError, Integrator, Stats, check_interval, check_len, error_norm, initial_step,
    next_attempt,
};

const GAMMA: f64 = 0.25;
const ALPHA: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.036_200_000_000_000_23, 0.0, 0.0];
/// `a_ij`, row `i` (stages 2…6), `j < i`.
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [0.946_678_528_081_582_6, 0.255_701_169_898_328_4, 0.0, 0.0, 0.0],
    [3.314_825_187_068_521, 2.896_124_015_972_201, 0.998_641_913_997_781_7, 0.0, 0.0],
    [1.221_224_509_226_641, 6.019_134_481_288_629, 12.537_083_329_320_87, -0.687_886_036_105_895, 0.0],
    [1.221_224_509_226_641, 6.019_134_481_288_629, 12.537_083_329_320_87, -0.687_886_036_105_895, 1.0],
];
/// `c_ij`, row `i` (stages 2…6), `j < i`.
const C: [[f64; 5]; 6] = [
    [0.0; 5],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [-2.430_093_356_833_875, -0.206_359_915_709_191_5, 0.0, 0.0, 0.0],
    [-0.107_352_905_815_137_5, -9.594_562_251_023_355, -20.470_286_148_096_16, 0.0, 0.0],
    [7.496_443_313_967_647, -10.246_804_314_643_52, -33.999_903_528_199_05, 11.708_908_932_061_6, 0.0],
    [
        8.083_246_795_921_522,
        -7.981_132_988_064_893,
        -31.521_594_328_743_71,
        16.319_305_431_231_36,
        -6.058_818_238_834_054,
    ],
];

const SAFETY: f64 = 0.9;
/// Largest `h_old/h_new` (the step shrinks at most ×5).
const FAC1: f64 = 5.0;
/// Smallest `h_old/h_new` (the step grows at most ×6).
const FAC2: f64 = 1.0 / 6.0;

/// The RODAS4 solver with its scratch buffers (allocated once, by state length `n`: seven
/// vectors, two `n × n` matrices and a pivot vector).
#[derive(Debug, Clone, PartialEq)]
pub struct Rodas4 {
    opts: AdaptiveOptions,
    autonomous: bool,
    k: [Vec<f64>; 6],
    f0: Vec<f64>,
    ft: Vec<f64>,
    y_stage: Vec<f64>,
    f_stage: Vec<f64>,
    y_new: Vec<f64>,
    jac: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    h: f64,
    /// Gustafsson predictor memory: last accepted step and its error.
    h_acc: f64,
    err_acc: f64,
    stats: Stats,
}

impl Rodas4 {
    /// A solver for states of length `n`; the right-hand side is treated as time-dependent.
    pub fn new(n: usize, opts: AdaptiveOptions) -> Self {
        let z = vec![0.0; n];
        Self {
            opts,
            autonomous: false,
            k: std::array::from_fn(|_| z.clone()),
            f0: z.clone(),
            ft: z.clone(),
            y_stage: z.clone(),
            f_stage: z.clone(),
            y_new: z,
            jac: vec![0.0; n * n],
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            h: 0.0,
            h_acc: 0.0,
            err_acc: 0.0,
            stats: Stats::default(),
        }
    }

    /// Declares `f` independent of `t` within an interval (saves one evaluation per step).
    pub fn with_autonomous(mut self, autonomous: bool) -> Self {
        self.autonomous = autonomous;
        self
    }

    /// The options.
    pub fn options(&self) -> &AdaptiveOptions {
        &self.opts
    }

    /// Forgets the step size and controller memory.
    pub fn reset(&mut self) {
        self.h = 0.0;
        self.h_acc = 0.0;
        self.err_acc = 0.0;
    }

    /// As [`Integrator::integrate`], with the caller's Jacobian: `jac(t, y, m)` writes
    /// `m[i·n + j] = ∂f_i/∂y_j` (row-major, `n × n`).
    pub fn integrate_with_jacobian<F, G>(
        &mut self,
        rhs: &mut F,
        jac: &mut G,
        t0: f64,
        t1: f64,
        y: &mut [f64],
    ) -> Result<(), IntegrateError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
        G: FnMut(f64, &[f64], &mut [f64]),
    {
        self.run(rhs, Some(jac), t0, t1, y)
    }

    /// The finite-difference Jacobian at `(t, y)` into `self.jac`, using `self.f0 = f(t, y)`.
    fn fd_jacobian<F>(&mut self, rhs: &mut F, t: f64, y: &[f64])
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let n = y.len();
        self.y_stage.copy_from_slice(y);
        for (j, &yj) in y.iter().enumerate() {
            let delta = (f64::EPSILON * yj.abs().max(1e-5)).sqrt();
            self.y_stage[j] = yj + delta;
            rhs(t, &self.y_stage, &mut self.f_stage);
            self.y_stage[j] = yj;
            let inv = 1.0 / ((yj + delta) - yj);
            for (i, (&fi, &f0)) in self.f_stage.iter().zip(&self.f0).enumerate() {
                self.jac[i * n + j] = (fi - f0) * inv;
            }
        }
        self.stats.rhs_evals += n;
    }

    fn run<F, G>(
        &mut self,
        rhs: &mut F,
        mut jac: Option<&mut G>,
        t0: f64,
        t1: f64,
        y: &mut [f64],
    ) -> Result<(), IntegrateError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
        G: FnMut(f64, &[f64], &mut [f64]),
    {
        check_interval(t0, t1)?;
        let n = self.f0.len();
        check_len(n, y.len())?;
        if t1 == t0 {
            return Ok(());
        }
        let mut t = t0;
        rhs(t, y, &mut self.f0);
        self.stats.rhs_evals += 1;
        if self.h <= 0.0 {
            self.h = match self.opts.h_initial {
                Some(h0) => h0,
                None => {
                    self.stats.rhs_evals += 1;
                    initial_step(
                        rhs,
                        t,
                        y,
                        &self.f0,
                        4,
                        &self.opts,
                        t1 - t0,
                        &mut self.y_stage,
                        &mut self.f_stage,
                    )
                }
            };
        }
        let mut h = self.h.min(self.opts.h_max);
        let mut attempts = 0usize;
        let mut first_step = true;
        let mut last_rejected = false;
        let mut singular = 0u32;
        let mut need_jacobian = true;
        loop {
            let last;
            (h, last) = next_attempt(&mut attempts, self.opts.max_steps, t, t1, h)?;
            let remaining = t1 - t;
            if need_jacobian {
                match jac.as_mut() {
                    Some(g) => g(t, y, &mut self.jac),
                    None => self.fd_jacobian(rhs, t, y),
                }
                self.stats.jacobian_evals += 1;
                if self.autonomous {
                    self.ft.fill(0.0);
                } else {
                    // Forward difference in t, kept inside [t, t1].
                    let dt = (f64::EPSILON * t.abs().max(1e-5)).sqrt().min(0.5 * remaining);
                    let dt = (t + dt) - t;
                    if dt > 0.0 {
                        rhs(t + dt, y, &mut self.f_stage);
                        self.stats.rhs_evals += 1;
                        for i in 0..n {
                            self.ft[i] = (self.f_stage[i] - self.f0[i]) / dt;
                        }
                    } else {
                        // An interval below round-off of t: no room to probe; f_t is negligible.
                        self.ft.fill(0.0);
                    }
                }
                need_jacobian = false;
            }
            // W = I/(hγ) − J, factored in place.
            let diag = 1.0 / (h * GAMMA);
            for (w, &j) in self.lu.iter_mut().zip(&self.jac) {
                *w = -j;
            }
            for i in 0..n {
                self.lu[i * n + i] += diag;
            }
            self.stats.decompositions += 1;
            if !lu_factor(&mut self.lu, &mut self.piv, n) {
                singular += 1;
                if singular > 5 {
                    return Err(IntegrateError::SingularMatrix { t });
                }
                self.stats.rejected += 1;
                h *= 0.5;
                continue;
            }
            let t_end = if last { t1 } else { t + h };
            let ok = self.stages(rhs, t, t_end, h, y);
            if !ok {
                self.stats.rejected += 1;
                h *= 0.1;
                last_rejected = true;
                continue;
            }
            // y_new = y_stage(6) + k6 (stiffly accurate); the error estimate is k6.
            let err = error_norm(&self.k[5], y, &self.y_new, self.opts.rtol, self.opts.atol);
            if !err.is_finite() {
                self.stats.rejected += 1;
                h *= 0.1;
                last_rejected = true;
                continue;
            }
            let mut fac = (err.powf(0.25) / SAFETY).clamp(FAC2, FAC1);
            if err <= 1.0 {
                if self.h_acc > 0.0 {
                    let gus = (self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / SAFETY;
                    fac = fac.max(gus.clamp(FAC2, FAC1));
                }
                self.h_acc = h;
                self.err_acc = err.max(1e-2);
                let mut h_new = h / fac;
                if last_rejected {
                    h_new = h_new.min(h);
                }
                self.stats.steps += 1;
                y.copy_from_slice(&self.y_new);
                t = t_end;
                first_step = false;
                last_rejected = false;
                if last {
                    self.h = h_new.min(self.opts.h_max);
                    return Ok(());
                }
                rhs(t, y, &mut self.f0);
                self.stats.rhs_evals += 1;
                need_jacobian = true;
                h = h_new.min(self.opts.h_max);
            } else {
                self.stats.rejected += 1;
                h = if first_step { h * 0.1 } else { h / fac };
                last_rejected = true;
            }
        }
    }

    /// The six stages from `(t, y)` with step `h` and the factored `W`; writes `self.k` and
    /// `self.y_new`. `false` if a stage was not finite. `t_end` is used for the last two nodes
    /// (α = 1) so that the right-hand side is evaluated exactly at the interval end.
    fn stages<F>(&mut self, rhs: &mut F, t: f64, t_end: f64, h: f64, y: &[f64]) -> bool
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let n = y.len();
        for s in 0..6 {
            if s == 0 {
                self.f_stage.copy_from_slice(&self.f0);
            } else {
                for (i, (ys, &yi)) in self.y_stage.iter_mut().zip(y).enumerate() {
                    let mut acc = yi;
                    for (a, kj) in A[s][..s].iter().zip(&self.k[..s]) {
                        acc += a * kj[i];
                    }
                    *ys = acc;
                }
                let ts = if ALPHA[s] == 1.0 { t_end } else { t + ALPHA[s] * h };
                rhs(ts, &self.y_stage, &mut self.f_stage);
                self.stats.rhs_evals += 1;
            }
            let (done, rest) = self.k.split_at_mut(s);
            let ks = &mut rest[0];
            for i in 0..n {
                let mut acc = self.f_stage[i] + h * D[s] * self.ft[i];
                for (j, kj) in done.iter().enumerate() {
                    acc += C[s][j] / h * kj[i];
                }
                ks[i] = acc;
            }
            lu_solve(&self.lu, &self.piv, n, ks);
            if !ks.iter().all(|v| v.is_finite()) {
                return false;
            }
        }
        for i in 0..n {
            self.y_new[i] = self.y_stage[i] + self.k[5][i];
        }
        true
    }
}

impl Integrator for Rodas4 {
    fn len(&self) -> usize {
        self.f0.len()
    }

    /// With a finite-difference Jacobian.
    fn integrate<F>(&mut self, rhs: &mut F, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), IntegrateError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        self.run::<F, fn(f64, &[f64], &mut [f64])>(rhs, None, t0, t1, y)
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

/// LU decomposition with partial pivoting of the row-major `n × n` matrix `a`, in place
/// (`L` unit lower below the diagonal, `U` on and above). `false` if a pivot is zero or not finite.
fn lu_factor(a: &mut [f64], piv: &mut [usize], n: usize) -> bool {
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let m = a[i * n + k] * inv;
            a[i * n + k] = m;
            if m != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= m * a[k * n + j];
                }
            }
        }
    }
    true
}

/// Solves `A·x = b` in place with the factors from [`lu_factor`].
fn lu_solve(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    for (k, &p) in piv.iter().enumerate().take(n) {
        b.swap(k, p);
    }
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= lu[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= lu[i * n + j] * b[j];
        }
        b[i] = s / lu[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system() {
        // A zero leading pivot forces a row exchange; checked by the residual.
        let m = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let mut lu = m;
        let mut piv = [0; 3];
        assert!(lu_factor(&mut lu, &mut piv, 3));
        let b = [5.0, 3.0, 6.0];
        let mut x = b;
        lu_solve(&lu, &piv, 3, &mut x);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| m[i * 3 + j] * x[j]).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-14, "{x:?}");
        }
        let mut sing = [1.0, 2.0, 2.0, 4.0];
        assert!(!lu_factor(&mut sing, &mut [0; 2], 2));
    }

    #[test]
    fn tableau_is_stiffly_accurate() {
        // The last two nodes are 1 and the sixth row of A is the fifth plus k5: y₁ = Y₆ + k₆.
        assert_eq!(A[4][..4], A[5][..4]);
        assert_eq!(A[5][4], 1.0);
        assert_eq!(ALPHA[4], 1.0);
        assert_eq!(ALPHA[5], 1.0);
    }
}
