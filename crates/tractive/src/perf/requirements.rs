//! Each requirement of `[requirements]` against the figure that answers it: pass or fail, with
//! the margin `achieved − required` for a least value (top speed, range, grade) and
//! `required − achieved` for a most value (an acceleration time), so a positive margin always
//! passes, and the relative margin `margin/required` that `optimize` uses as its constraint.
//! A figure that could not be had (a speed never reached, no range) fails with no margin.

use serde::Serialize;

use super::Performance;
use crate::units::mps_to_kmh;

/// One requirement checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// What is required, e.g. `top speed`, `0–50 km/h`, `grade at 20 km/h`, `range on udds`.
    pub name: String,
    /// The unit of `required` and `achieved` (`km/h`, `km`, `s`, `%`).
    pub unit: &'static str,
    /// `min` (at least) or `max` (at most).
    pub bound: &'static str,
    /// The required value.
    pub required: f64,
    /// The achieved value (`None`: not achieved at all).
    pub achieved: Option<f64>,
    /// `achieved − required` (`min`) or `required − achieved` (`max`); ≥ 0 passes.
    pub margin: Option<f64>,
    /// Whether it holds.
    pub pass: bool,
}

impl Check {
    fn new(name: String, unit: &'static str, at_least: bool, required: f64, achieved: Option<f64>) -> Self {
        let margin = achieved.map(|a| if at_least { a - required } else { required - a });
        Self {
            name,
            unit,
            bound: if at_least { "min" } else { "max" },
            required,
            achieved,
            margin,
            pass: margin.is_some_and(|m| m >= 0.0),
        }
    }

    /// The shortfall as a fraction of the requirement (0 when it passes, 1 when nothing was
    /// achieved): the constraint violation `optimize` penalises.
    pub fn violation(&self) -> f64 {
        match self.margin {
            None => 1.0,
            Some(m) if m >= 0.0 => 0.0,
            Some(m) => (-m / self.required.abs().max(1e-9)).min(1.0),
        }
    }
}

/// The checks of `perf`'s requirements, in the file's order: top speed, range, accelerations,
/// gradeabilities.
pub fn check(perf: &Performance) -> Vec<Check> {
    let req = &perf.requirements_stated;
    let mut out = Vec::new();
    if let Some(v) = req.top_speed_mps_min {
        out.push(Check::new(
            "top speed".into(),
            "km/h",
            true,
            mps_to_kmh(v),
            Some(mps_to_kmh(perf.top_speed.speed_mps)),
        ));
    }
    if let (Some(r), Some(fig)) = (&req.range, &perf.range) {
        out.push(Check::new(
            format!("range on {} to SOC {}", fig.cycle, crate::params::Number(fig.soc_cutoff)),
            "km",
            true,
            r.range_m_min / 1000.0,
            fig.range_m.map(|m| m / 1000.0),
        ));
    }
    for a in &req.acceleration {
        let t = perf
            .acceleration
            .iter()
            .find(|x| x.from_mps == a.from_mps && x.to_mps == a.to_mps)
            .and_then(|x| x.time_s);
        out.push(Check::new(a.label(), "s", false, a.time_s_max, t));
    }
    for g in &req.gradeability {
        let achieved =
            perf.gradeability.iter().find(|x| x.speed_mps == g.speed_mps).and_then(|x| x.grade_pct());
        out.push(Check::new(
            format!("grade at {} km/h", crate::params::Number(mps_to_kmh(g.speed_mps))),
            "%",
            true,
            100.0 * g.grade_min,
            achieved,
        ));
    }
    out
}
