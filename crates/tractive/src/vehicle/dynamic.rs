//! `[dynamic]` of a vehicle file: how the dynamic mode integrates this vehicle when the command
//! line does not say (`--solver`, `--rtol` and `--dt` win over it; `docs/vehicle-file.md`).
//!
//! ```toml
//! [dynamic]
//! solver = "exp-midpoint"   # rk4 (default) | dopri5 | rodas4 | exp-midpoint
//! step_s = 0.5e-3           # optional: the control and integration step, s
//! ```
//!
//! `rtol` (1e-12 to 1e-2, default 1e-6) applies to `dopri5` and `rodas4` only.

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};
use crate::plant::Solver;

/// The dynamic mode's integrators, by their file and command-line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverName {
    /// Fixed-step RK4.
    Rk4,
    /// Dormand–Prince 5(4), adaptive inside each control step.
    Dopri5,
    /// RODAS4, adaptive inside each control step.
    Rodas4,
    /// The exponential midpoint rule ([`crate::plant::exponential`]).
    ExpMidpoint,
}

/// `[dynamic]`, as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicConfig {
    /// The integrator.
    pub solver: SolverName,
    /// Relative tolerance of an adaptive solver (default 1e-6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// The control and integration step, s (default: the drive's own, as without the section).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_s: Option<f64>,
}

/// `[dynamic]`, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicSettings {
    /// The integrator.
    pub solver: Solver,
    /// The step, s, if the file gives one.
    pub step_s: Option<f64>,
}

/// The default relative tolerance of the adaptive solvers.
pub const DEFAULT_RTOL: f64 = 1e-6;

impl DynamicSettings {
    /// Validates `[dynamic]`: a tolerance only for an adaptive solver, within 1e-12…1e-2; a step
    /// within 1e-7…1 s (the range of `--dt`).
    pub fn from_config(c: &DynamicConfig) -> Result<Self, ParamError> {
        let rtol = || params::within("dynamic.rtol", c.rtol.unwrap_or(DEFAULT_RTOL), 1e-12, 1e-2);
        let solver = match c.solver {
            SolverName::Dopri5 => Solver::Dopri5 { rtol: rtol()? },
            SolverName::Rodas4 => Solver::Rodas4 { rtol: rtol()? },
            fixed => {
                if c.rtol.is_some() {
                    return Err(ParamError::invalid(
                        "dynamic.rtol",
                        "applies to solver = \"dopri5\" and \"rodas4\" only (rk4 and exp-midpoint take fixed steps)",
                    ));
                }
                if fixed == SolverName::Rk4 { Solver::Rk4 } else { Solver::ExpMidpoint }
            }
        };
        let step_s = c.step_s.map(|s| params::within("dynamic.step_s", s, 1e-7, 1.0)).transpose()?;
        Ok(Self { solver, step_s })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<DynamicSettings, ParamError> {
        let c: DynamicConfig = toml::from_str(text).unwrap();
        DynamicSettings::from_config(&c)
    }

    #[test]
    fn names_tolerances_and_steps() {
        assert_eq!(parse("solver = \"exp-midpoint\"").unwrap().solver, Solver::ExpMidpoint);
        assert_eq!(parse("solver = \"rodas4\"").unwrap().solver, Solver::Rodas4 { rtol: 1e-6 });
        assert_eq!(parse("solver = \"dopri5\"\nrtol = 1e-8").unwrap().solver, Solver::Dopri5 { rtol: 1e-8 });
        assert_eq!(parse("solver = \"rk4\"\nstep_s = 1e-4").unwrap().step_s, Some(1e-4));
        let e = parse("solver = \"rk4\"\nrtol = 1e-6").unwrap_err().to_string();
        assert!(e.contains("dynamic.rtol") && e.contains("dopri5"), "{e}");
        let e = parse("solver = \"rodas4\"\nrtol = 0.5").unwrap_err().to_string();
        assert!(e.contains("dynamic.rtol"), "{e}");
        let e = parse("solver = \"exp-midpoint\"\nstep_s = 2.0").unwrap_err().to_string();
        assert!(e.contains("dynamic.step_s"), "{e}");
        assert!(toml::from_str::<DynamicConfig>("solver = \"euler\"").is_err());
    }
}
