//! The overlay plots of a validation (`tractive validate --plot DIR`): one figure per compared
//! signal, the measured (or reference) trace and the simulated (or candidate) one over time, the
//! signal's NRMSE and SNR in the title.

use std::path::{Path, PathBuf};

use tractive::validate::Validation;

use crate::figure::{Axis, Figure, Series};
use crate::{ReportError, write_plot_files};

/// The unit of a column from its name's suffix (`_a` → A), for the axis.
fn unit_of(name: &str) -> &'static str {
    match name.rsplit_once('_').map(|(_, u)| u) {
        Some("a") => "A",
        Some("v") => "V",
        Some("nm") => "N·m",
        Some("radps") => "rad/s",
        Some("mps") => "m/s",
        Some("w") => "W",
        Some("n") => "N",
        Some("m") => "m",
        _ => "1",
    }
}

/// One figure per compared signal (`<column>.svg/.png`).
pub fn validation_figures<'a>(
    v: &'a Validation,
    measured: &str,
    simulated: &str,
) -> Result<Vec<Figure<'a>>, ReportError> {
    if v.time_s.is_empty() {
        return Err(ReportError::EmptySeries);
    }
    Ok(v.traces
        .iter()
        .map(|t| {
            let snr = if t.metrics.snr_db.is_finite() {
                format!("{:.2} dB", t.metrics.snr_db)
            } else {
                "∞".into()
            };
            Figure::new(
                t.name.as_str(),
                format!(
                    "{}: NRMSE {:.3} %, SNR {snr}, R² {:.4}",
                    t.name,
                    100.0 * t.metrics.nrmse,
                    t.metrics.r2
                ),
                Axis::new("time", "s"),
                Axis::new(t.name.as_str(), unit_of(&t.name)),
            )
            .with(Series::line(measured, &v.time_s[..], &t.measured[..]).as_reference())
            .with(Series::line(simulated, &v.time_s[..], &t.simulated[..]))
        })
        .collect())
}

/// Writes an SVG and a PNG of every overlay into `dir`; returns the paths written.
pub fn write_validation_plots(
    v: &Validation,
    dir: &Path,
    measured: &str,
    simulated: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    write_plot_files(dir, &validation_figures(v, measured, simulated)?, &[])
}
