//! The plot of `tractive xil scale --plot`: 004 Fig. 10 — the torque–speed envelopes of the
//! vehicle's motor and of the bench's motor under test (without and with the bench's friction) on
//! normalised axes `π1 = ω/ω_max`, `π2 = τ/τ_max`, with each cycle's operating points and the
//! overload points marked.

use std::path::Path;

use tractive::xil::Scaling;

use crate::ReportError;
use crate::figure::{Axis, Figure, Series};
use crate::plot::{write_png, write_svg};

/// The image format of the plot file, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// `.svg`.
    Svg,
    /// `.png`.
    Png,
}

impl ImageFormat {
    /// The format a path's extension names (case-insensitive), if it is `.svg` or `.png`.
    pub fn of(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "svg" => Some(Self::Svg),
            "png" => Some(Self::Png),
            _ => None,
        }
    }
}

/// The figure: three envelopes (lines) and, per cycle, its operating points and its overload
/// points (markers).
pub fn xil_scale_figure(s: &Scaling) -> Figure<'_> {
    let e = &s.envelopes;
    let mut f = Figure::new(
        "xil_scale",
        format!("{} on {}: normalised torque–speed envelopes (004 Fig. 10)", s.vehicle, s.bench),
        Axis::new("π1 = ω/ω_max", ""),
        Axis::new("π2 = τ/τ_max", ""),
    )
    .with(Series::line("EV motor", &e.pi1[..], &e.vehicle[..]))
    .with(Series::line("bench motor (w/o friction)", &e.pi1[..], &e.bench[..]))
    .with(Series::line("bench motor (w/ friction)", &e.pi1[..], &e.bench_with_friction[..]));
    for c in &s.cycles {
        let x: Vec<f64> = c.mapped.iter().map(|p| p.pi1).collect();
        let y: Vec<f64> = c.mapped.iter().map(|p| p.pi2).collect();
        f = f.with(Series::points(c.cycle.to_uppercase(), x, y));
        if !c.overload.is_empty() {
            let x: Vec<f64> = c.overload.iter().map(|p| p.pi1).collect();
            let y: Vec<f64> = c.overload.iter().map(|p| p.pi2).collect();
            f = f.with(Series::points(format!("{} bench overload", c.cycle.to_uppercase()), x, y));
        }
    }
    f
}

/// Writes the figure to `path` in `format` (atomically).
pub fn write_xil_scale_plot(s: &Scaling, path: &Path, format: ImageFormat) -> Result<(), ReportError> {
    let f = xil_scale_figure(s);
    match format {
        ImageFormat::Svg => write_svg(&f, path),
        ImageFormat::Png => write_png(&f, path),
    }
}
