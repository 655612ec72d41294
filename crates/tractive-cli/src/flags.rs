//! Flag values, checked before anything runs, with errors that name the flag the user typed
//! (`--scale`, not the library's `factor`; `--soc0`, not `battery.soc_initial`) and its allowed
//! range. Exit code 2.

use tractive::cycle::{CycleError, DriveCycle};
use tractive::params::{self, ParamError};
use tractive::sim::dynamic::VEHICLE_CONTROL_PERIOD_S;
use tractive::sim::{DEFAULT_SAMPLE_S, DynamicOptions, Solver};

use crate::CliError;

/// A resampled quasi-static cycle whose distance differs from the original's by more than this
/// fraction is refused: the step skips over the trace (NEDC at `--dt 500` drives 6.6 of 11.0 km).
pub const RESAMPLE_REFUSE_FRACTION: f64 = 0.01;

/// … and by more than this fraction, a warning on stderr.
pub const RESAMPLE_WARN_FRACTION: f64 = 0.001;

/// The default relative tolerance of the adaptive solvers.
pub const DEFAULT_RTOL: f64 = 1e-6;

/// A library range error about a flag's value, named after the flag. `note` (may be empty) says
/// where the range comes from.
pub fn param(flag: &str, e: ParamError, note: &str) -> CliError {
    let field = flag.to_owned();
    let e = match e {
        ParamError::OutOfRange { value, allowed, .. } => {
            let allowed = if note.is_empty() { allowed } else { format!("{allowed} ({note})") };
            ParamError::OutOfRange { field, value, allowed }
        }
        ParamError::NotFinite { .. } => ParamError::NotFinite { field },
        ParamError::Invalid { message, .. } => ParamError::Invalid { field, message },
    };
    CliError::Input(e.to_string())
}

/// A cycle transform's argument error (`factor`, `n`, `dt_s`), named after the flag; any other
/// cycle error as it is.
pub fn cycle_argument(flag: &str, e: CycleError) -> CliError {
    match e {
        CycleError::InvalidArgument { argument, value, allowed, .. } => {
            let value = value.parse::<f64>().map_or(value, |v| params::Number(v).to_string());
            CliError::Input(format!(
                "`{flag}` = {value} is out of range; allowed: {}",
                replace_word(&allowed, argument, flag)
            ))
        }
        other => CliError::Input(other.to_string()),
    }
}

/// `text` with every whole-word `word` (not inside a longer name: `n` but not the `n` of `len`)
/// replaced by `with`.
fn replace_word(text: &str, word: &str, with: &str) -> String {
    let is_name = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(word) {
        let (before, after) = (&rest[..i], &rest[i + word.len()..]);
        let whole = !before.ends_with(is_name) && !after.starts_with(is_name);
        out.push_str(before);
        out.push_str(if whole { with } else { word });
        rest = after;
    }
    out.push_str(rest);
    out
}

/// The largest `--scale`: a hundred times a cycle's speed is already far beyond any vehicle.
pub const MAX_SCALE: f64 = 100.0;

/// `--scale`: in `(0, MAX_SCALE]`.
pub fn scale(f: f64) -> Result<f64, CliError> {
    let field = "--scale".to_owned();
    let e = if !f.is_finite() {
        ParamError::NotFinite { field }
    } else if f > 0.0 && f <= MAX_SCALE {
        return Ok(f);
    } else {
        ParamError::OutOfRange { field, value: f, allowed: format!("(0, {MAX_SCALE}]") }
    };
    Err(CliError::Input(e.to_string()))
}

/// The dynamic mode's `--dt` and `--sample`, checked with the library's own ranges
/// ([`DynamicOptions::new`]) before anything runs; a missing flag takes the library's default.
pub fn dynamic(dt_s: Option<f64>, sample_s: Option<f64>) -> Result<(), CliError> {
    // Without --dt the run takes the drive's own step, always valid; any valid step stands in.
    let dt = dt_s.unwrap_or(VEHICLE_CONTROL_PERIOD_S);
    DynamicOptions::new(dt, sample_s.unwrap_or(DEFAULT_SAMPLE_S)).map_err(named)?;
    Ok(())
}

/// `--solver` and `--rtol`: only the adaptive solvers take a tolerance, checked with the
/// library's range ([`DynamicOptions::with_solver`]); RK4 given one is an error rather than a
/// tolerance silently ignored.
pub fn solver(solver: Solver, rtol_given: bool) -> Result<Solver, CliError> {
    if matches!(solver, Solver::Rk4 | Solver::ExpMidpoint) && rtol_given {
        return Err(CliError::Input(format!(
            "`--rtol` applies to --solver dopri5 and rodas4 only ({} takes fixed steps)",
            solver.name()
        )));
    }
    DynamicOptions::new(VEHICLE_CONTROL_PERIOD_S, DEFAULT_SAMPLE_S)
        .and_then(|o| o.with_solver(solver))
        .map_err(named)?;
    Ok(solver)
}

/// A library error whose field is already the flag's name (`--dt`, `--sample`, `--rtol`).
fn named(e: ParamError) -> CliError {
    CliError::Input(e.to_string())
}

/// The quasi-static `--dt`: the cycle resampled to it. The step must keep the cycle's distance
/// within [`RESAMPLE_REFUSE_FRACTION`] (else exit 2); a change above [`RESAMPLE_WARN_FRACTION`]
/// is a warning on stderr. A cycle that never moves has no distance to lose.
pub fn resample(cycle: &DriveCycle, dt_s: f64) -> Result<DriveCycle, CliError> {
    params::positive("--dt", dt_s).map_err(|e| param("--dt", e, ""))?;
    let resampled = cycle.resampled(dt_s).map_err(|e| cycle_argument("--dt", e))?;
    let (before, after) = (cycle.stats().distance_m, resampled.stats().distance_m);
    if before > 0.0 {
        let change = (after - before) / before;
        let what = || {
            format!(
                "--dt {dt_s} resamples {} to {} points and changes its distance from {:.3} km to {:.3} km ({:+.2} %)",
                cycle.name(),
                resampled.len(),
                before / 1000.0,
                after / 1000.0,
                100.0 * change
            )
        };
        if change.abs() > RESAMPLE_REFUSE_FRACTION {
            let spacing = cycle.time_s().windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
            return Err(CliError::Input(format!(
                "{}; allowed: a step that keeps the distance within {} % (the cycle's samples are {spacing} s apart)",
                what(),
                100.0 * RESAMPLE_REFUSE_FRACTION
            )));
        }
        if change.abs() > RESAMPLE_WARN_FRACTION {
            crate::print::note(&format!("warning: {}", what()));
        }
    }
    Ok(resampled)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_words_only() {
        assert_eq!(replace_word("n·len <= 10 (len = 3)", "n", "--repeat"), "--repeat·len <= 10 (len = 3)");
        assert_eq!(replace_word("duration/dt_s < 10", "dt_s", "--dt"), "duration/--dt < 10");
        assert_eq!(replace_word("finite and > 0", "factor", "--scale"), "finite and > 0");
    }
}
