//! Nonlinear least squares for the simulation-based fits (inductance, step response, coast-down):
//! the `levenberg-marquardt` crate (MINPACK's trust-region LM) on a residual closure, with a
//! central-difference Jacobian, and the parameter covariance `s²·(JᵀJ)⁻¹` at the optimum
//! (`s² = SSR/(m − n)`) from which every standard error and 95 % interval comes.
//!
//! The residual closure writes `m` residuals for a parameter vector and returns `false` when the
//! parameters make no physical sense (the optimiser then reports a user termination).

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra034::{DMatrix, DVector, Dyn, Owned};

use super::stats::Estimate;

/// The result of a nonlinear fit.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearFit {
    /// The parameters with their uncertainty.
    pub params: Vec<Estimate>,
    /// Root-mean-square residual.
    pub rms_residual: f64,
    /// Residual evaluations the optimiser made.
    pub evaluations: usize,
}

/// Why a nonlinear fit failed: the optimiser's termination, in words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotConverged(pub String);

struct Problem<F> {
    residuals: F,
    p: DVector<f64>,
    m: usize,
}

impl<F: Fn(&[f64], &mut [f64]) -> bool> Problem<F> {
    fn eval(&self, p: &[f64]) -> Option<DVector<f64>> {
        let mut r = DVector::zeros(self.m);
        ((self.residuals)(p, r.as_mut_slice()) && r.iter().all(|v| v.is_finite())).then_some(r)
    }
}

impl<F: Fn(&[f64], &mut [f64]) -> bool> LeastSquaresProblem<f64, Dyn, Dyn> for Problem<F> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.p.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.eval(self.p.as_slice())
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        jacobian(|p| self.eval(p), self.p.as_slice(), self.m)
    }
}

fn jacobian(eval: impl Fn(&[f64]) -> Option<DVector<f64>>, p: &[f64], m: usize) -> Option<DMatrix<f64>> {
    let n = p.len();
    let mut j = DMatrix::zeros(m, n);
    let mut q = p.to_vec();
    for k in 0..n {
        let h = 1e-6 * p[k].abs().max(1e-3);
        q[k] = p[k] + h;
        let up = eval(&q)?;
        q[k] = p[k] - h;
        let down = eval(&q)?;
        q[k] = p[k];
        j.set_column(k, &((up - down) / (2.0 * h)));
    }
    Some(j)
}

/// Minimises `Σ r_i(p)²` over `p` from `initial`; `m` residuals.
pub fn minimise(
    residuals: impl Fn(&[f64], &mut [f64]) -> bool,
    initial: &[f64],
    m: usize,
) -> Result<NonlinearFit, NotConverged> {
    let n = initial.len();
    if m <= n {
        return Err(NotConverged(format!("{m} residuals for {n} parameters: no degree of freedom left")));
    }
    let problem = Problem { residuals, p: DVector::from_column_slice(initial), m };
    if problem.residuals().is_none() {
        return Err(NotConverged("the initial guess gives no finite residuals".into()));
    }
    let (problem, report) = LevenbergMarquardt::new().with_patience(400).minimize(problem);
    if !report.termination.was_successful() {
        return Err(NotConverged(format!(
            "{:?} after {} evaluations (objective {:.3e})",
            report.termination, report.number_of_evaluations, report.objective_function
        )));
    }
    let p = problem.p.clone();
    let r = problem.residuals().ok_or_else(|| NotConverged("no residuals at the optimum".into()))?;
    let j = problem.jacobian().ok_or_else(|| NotConverged("no Jacobian at the optimum".into()))?;
    let dof = m - n;
    let ssr = r.norm_squared();
    let s2 = ssr / dof as f64;
    let jtj = j.transpose() * &j;
    let cov = jtj.try_inverse().ok_or_else(|| {
        NotConverged("the parameters are not identifiable from these data (JᵀJ is singular)".into())
    })?;
    let params = (0..n)
        .map(|k| {
            let var = s2 * cov[(k, k)];
            if var.is_finite() && var >= 0.0 {
                Ok(Estimate::new(p[k], var.sqrt(), dof))
            } else {
                Err(NotConverged(format!("parameter {k}: no finite variance at the optimum")))
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(NonlinearFit {
        params,
        rms_residual: (ssr / m as f64).sqrt(),
        evaluations: report.number_of_evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exponential_rise() {
        // y = 2·(1 − e^{−t/0.3}) exactly: the fit returns (2, 0.3) to rounding.
        let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.02).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (1.0 - (-t / 0.3).exp())).collect();
        let f = minimise(
            |p, r| {
                for ((r, t), y) in r.iter_mut().zip(&t).zip(&y) {
                    *r = p[0] * (1.0 - (-t / p[1]).exp()) - y;
                }
                p[1] > 0.0
            },
            &[1.0, 0.1],
            t.len(),
        )
        .unwrap();
        assert!((f.params[0].value - 2.0).abs() < 1e-8 && (f.params[1].value - 0.3).abs() < 1e-8);
    }
}
