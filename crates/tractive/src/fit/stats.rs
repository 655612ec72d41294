//! Least squares and the uncertainty of what it fits: standard errors from the residual variance
//! and `(AᵀA)⁻¹`, and 95 % confidence intervals `x̂ ± t₀.₉₇₅(ν)·se` with Student's t at
//! `ν = n − p` degrees of freedom (the interval MATLAB's `fit`/`confint` print, which 002 §4.1.3
//! quotes: K_emf = 0.1286, CI 0.1284–0.1288).
//!
//! The linear solve is nalgebra's SVD (rank-checked), so a polynomial in badly scaled inputs
//! still solves to rounding; the t quantile is statrs's `StudentsT`.

use nalgebra034::{DMatrix, DVector};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A fitted value with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The fitted value (SI).
    pub value: f64,
    /// Its standard error (SI; 0 for a value given rather than fitted).
    pub std_error: f64,
    /// The 95 % confidence interval `[low, high]`.
    pub ci95: [f64; 2],
    /// Degrees of freedom of the interval (0 for a given value).
    pub dof: usize,
}

impl Estimate {
    /// A value with standard error `se` at `dof` degrees of freedom.
    pub fn new(value: f64, se: f64, dof: usize) -> Self {
        let h = t_975(dof) * se;
        Self { value, std_error: se, ci95: [value - h, value + h], dof }
    }

    /// A value given by the user (no uncertainty).
    pub fn given(value: f64) -> Self {
        Self { value, std_error: 0.0, ci95: [value, value], dof: 0 }
    }

    /// `f(self)` with the standard error propagated to first order (`|f'|·se`).
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        let h = 1e-6 * self.value.abs().max(1e-300);
        let d = (f(self.value + h) - f(self.value - h)) / (2.0 * h);
        let v = f(self.value);
        if self.dof == 0 { Self::given(v) } else { Self::new(v, d.abs() * self.std_error, self.dof) }
    }

    /// Whether `x` lies in the 95 % interval.
    pub fn contains(&self, x: f64) -> bool {
        x >= self.ci95[0] && x <= self.ci95[1]
    }
}

/// The 97.5 % quantile of Student's t with `dof` degrees of freedom (1.96 as `dof` → ∞);
/// 0 for `dof = 0`.
pub fn t_975(dof: usize) -> f64 {
    if dof == 0 {
        return 0.0;
    }
    StudentsT::new(0.0, 1.0, dof as f64).map_or(1.959_963_984_540_054, |t| t.inverse_cdf(0.975))
}

/// A linear least-squares fit `y ≈ A·x`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearFit {
    /// The coefficients with their uncertainty, in the order of the design columns.
    pub coefficients: Vec<Estimate>,
    /// Residual standard deviation `√(SSR/ν)`.
    pub residual_std: f64,
    /// Coefficient of determination R² (1 − SSR/SST about the mean of y).
    pub r2: f64,
    /// Number of points.
    pub points: usize,
}

/// Why a linear fit failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearFailure {
    /// Fewer points than coefficients + 1 (no residual degree of freedom).
    TooFewPoints {
        /// Points needed.
        needed: usize,
    },
    /// The design columns are linearly dependent (e.g. a regressor that does not vary).
    RankDeficient,
}

/// Least squares on design `columns` (each of length n) and observations `y`.
pub fn least_squares(columns: &[Vec<f64>], y: &[f64]) -> Result<LinearFit, LinearFailure> {
    let n = y.len();
    let p = columns.len();
    if n < p + 1 {
        return Err(LinearFailure::TooFewPoints { needed: p + 1 });
    }
    // Column scaling keeps the SVD's rank test meaningful for powers of a large regressor.
    let scale: Vec<f64> = columns
        .iter()
        .map(|c| c.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE))
        .collect();
    let a = DMatrix::from_fn(n, p, |i, j| columns[j][i] / scale[j]);
    let b = DVector::from_column_slice(y);
    let svd = a.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if smin.is_nan() || smin <= 1e-12 * smax {
        return Err(LinearFailure::RankDeficient);
    }
    let x = svd.solve(&b, 0.0).map_err(|_| LinearFailure::RankDeficient)?;
    let r = &b - &a * &x;
    let ssr = r.norm_squared();
    let dof = n - p;
    let s2 = ssr / dof as f64;
    // (AᵀA)⁻¹ = V·Σ⁻²·Vᵀ.
    let v_t = svd.v_t.as_ref().ok_or(LinearFailure::RankDeficient)?;
    let mean = y.iter().sum::<f64>() / n as f64;
    let sst: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let coefficients = (0..p)
        .map(|j| {
            let var: f64 = (0..p).map(|k| (v_t[(k, j)] / svd.singular_values[k]).powi(2)).sum();
            Estimate::new(x[j] / scale[j], (s2 * var).sqrt() / scale[j], dof)
        })
        .collect();
    Ok(LinearFit {
        coefficients,
        residual_std: s2.sqrt(),
        r2: if sst > 0.0 { 1.0 - ssr / sst } else { f64::NAN },
        points: n,
    })
}

/// `y ≈ k·x` (a line through the origin): `k = Σxy/Σx²`.
pub fn through_origin(x: &[f64], y: &[f64]) -> Result<LinearFit, LinearFailure> {
    least_squares(&[x.to_vec()], y)
}

/// `y ≈ a + b·x`: coefficients `[a, b]`.
pub fn line(x: &[f64], y: &[f64]) -> Result<LinearFit, LinearFailure> {
    least_squares(&[vec![1.0; x.len()], x.to_vec()], y)
}

/// `y ≈ Σ c_k·x^k` for `k` in `powers`: coefficients in the order of `powers`.
pub fn polynomial(x: &[f64], y: &[f64], powers: &[i32]) -> Result<LinearFit, LinearFailure> {
    let cols: Vec<Vec<f64>> = powers.iter().map(|&k| x.iter().map(|v| v.powi(k)).collect()).collect();
    least_squares(&cols, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // Standard t tables: t₀.₉₇₅(1) = 12.706, (10) = 2.228, (30) = 2.042.
        assert!((t_975(1) - 12.706).abs() < 1e-3);
        assert!((t_975(10) - 2.228).abs() < 1e-3);
        assert!((t_975(30) - 2.042).abs() < 1e-3);
    }

    #[test]
    fn a_line_through_four_points_matches_the_hand_solution() {
        // x = 0..3, y = 1, 3, 4, 6: b = Sxy/Sxx = 8/5 = 1.6, a = 3.5 − 1.6·1.5 = 1.1;
        // residuals −0.1, 0.3, −0.3, 0.1 → SSR = 0.2, s² = 0.1, se(b) = √(0.1/5) = 0.141421.
        let f = line(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 4.0, 6.0]).unwrap();
        assert!((f.coefficients[1].value - 1.6).abs() < 1e-12);
        assert!((f.coefficients[0].value - 1.1).abs() < 1e-12);
        assert!((f.coefficients[1].std_error - 0.141_421_356).abs() < 1e-8);
    }

    #[test]
    fn a_constant_regressor_is_rank_deficient() {
        assert_eq!(line(&[2.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0]), Err(LinearFailure::RankDeficient));
    }
}
