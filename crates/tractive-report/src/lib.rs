//! # tractive-report — plots and self-contained HTML reports of tractive runs
//!
//! The building blocks, shared by every command that shows results:
//!
//! - [`Figure`] (`figure.rs`): a title, two [`Axis`]es with units and named [`Series`]; its
//!   display data ([`FigureData`]) is decimated for display (`decimate.rs`: min/max per pixel
//!   column, every kept point an original sample) and says which recorded column each series
//!   shows;
//! - [`plot`] (`plot.rs`): one function draws a figure with plotters, to SVG or PNG, with the
//!   bundled DejaVu Sans so no system font library is needed;
//! - [`EnergyFlow`] (`energy.rs`): the net energy from the cells to the road, interface by
//!   interface with each loss, from a summary, drawn as a waterfall;
//! - [`Report`] (`html.rs`): sections of paragraphs, tables, figures, energy flows and definition
//!   texts, written as one HTML file with the vendored uPlot inlined (`assets/`), which opens
//!   offline and checks itself after rendering (`<div id="selfcheck">`).
//!
//! - [`tables`], [`sections`]: the summary tables (one run, or several side by side with their
//!   difference), the cycle statistics, the definitions and "About this file", shared by every
//!   report.
//!
//! [`DisplayRecorder`] (`recorder.rs`) records a run for them in bounded memory: every pixel
//! column's first, last, lowest and highest row of every signal, and the operating points on a
//! grid, as whole original rows that keep their row numbers ([`Rows`]).
//!
//! For one run, [`RunView`] borrows what the run produced; [`write_plots`] writes an SVG and a
//! PNG per figure, [`render_report`]/[`write_report`] the HTML report (sections: summary, energy
//! flow, plots, cycle statistics, definitions, about). For `compare`, [`CompareView`] borrows
//! both modes' runs: [`write_compare_plots`], [`render_compare_report`]/[`write_compare_report`]
//! (`compare.rs`). For `bench`, [`BenchView`] borrows a bench run: [`write_bench_plots`],
//! [`render_bench_report`]/[`write_bench_report`] (`bench.rs`: one figure per unit of the
//! bench's recorded columns). A later command (`rig plan`, `validate`) builds its own [`Report`] from the
//! same blocks, reusing [`sections`] and [`run_figures::Columns`]. `tractive xil scale --plot`
//! draws 004 Fig. 10 ([`xil_scale`]).
#![deny(missing_docs)]

pub mod bench;
pub mod compare;
pub mod decimate;
pub mod energy;
pub mod figure;
pub mod html;
pub mod plot;
pub mod recorder;
pub mod run_figures;
pub mod sections;
pub mod tables;
pub mod validate;
pub mod xil_scale;

use std::path::{Path, PathBuf};

pub use bench::{
    BenchView, bench_figures, bench_report, render_bench_report, write_bench_plots, write_bench_report,
};
pub use compare::{
    CompareView, Differences, compare_figures, compare_report, render_compare_report, write_compare_plots,
    write_compare_report,
};
pub use energy::{EnergyFlow, FlowPanel};
pub use figure::{Axis, Figure, FigureData, Original, Scaled, Series, SeriesKind, Source};
pub use html::{Block, Report, Section, Table};
pub use recorder::{Display, DisplayRecorder, Rows, ScatterPoints};
pub use sections::{about_section, cycle_csv, cycle_statistics_section, definitions_section, plots_note};
pub use tables::{format_number, headline_table, key_table, keys_table, summary_table};
pub use validate::{validation_figures, write_validation_plots};
pub use xil_scale::{ImageFormat, write_xil_scale_plot, xil_scale_figure};

use plot::Drawable;
use tractive::cycle::{CycleStats, DriveCycle};
use tractive::machines::Envelope;
use tractive::sim::Summary;
use tractive::vehicle::VehicleConfig;

/// Anything that stops a plot or a report from being made or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// A column the plots need is not in the time series.
    #[error("the time series has no column `{0}`")]
    MissingColumn(String),
    /// The time series has no rows.
    #[error("the time series is empty: nothing to plot")]
    EmptySeries,
    /// plotters failed to draw.
    #[error("plot `{figure}`: {message}")]
    Plot {
        /// Figure id.
        figure: String,
        /// plotters' message.
        message: String,
    },
    /// The vehicle definition could not be printed as TOML.
    #[error("vehicle definition: {0}")]
    Toml(String),
    /// Embedded data could not be serialised.
    #[error("embedded data: {0}")]
    Json(String),
    /// A file or folder could not be written.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

/// Everything one run produced, borrowed for plotting and reporting.
#[derive(Debug, Clone, Copy)]
pub struct RunView<'a> {
    /// Report title, e.g. `BMW i3 on nedc`.
    pub title: &'a str,
    /// The run's summary.
    pub summary: &'a Summary,
    /// The recorded rows: every row, or what a [`DisplayRecorder`] kept (bounded memory).
    pub series: Rows<'a>,
    /// The vehicle file used (printed back as TOML).
    pub vehicle: &'a VehicleConfig,
    /// The drive cycle driven (after any scaling, repetition, resampling).
    pub cycle: &'a DriveCycle,
    /// Its statistics.
    pub cycle_stats: &'a CycleStats,
    /// The motor's torque–speed envelope, to draw under the operating points.
    pub envelope: Option<&'a Envelope>,
}

/// The figures of a run, in report order (then the energy flow, drawn separately).
pub fn figures<'a>(run: &RunView<'a>) -> Result<Vec<Figure<'a>>, ReportError> {
    if run.series.is_empty() {
        return Err(ReportError::EmptySeries);
    }
    run_figures::run_figures(run.series, run.envelope)
}

/// Writes `<id>.svg` and `<id>.png` for every figure of the run and for the energy flow into
/// `dir` (created if missing; each file written atomically). Returns the paths written.
pub fn write_plots(run: &RunView<'_>, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    write_plot_files(dir, &figures(run)?, &[FlowPanel::of_run(run.summary)])
}

/// Writes `<id>.svg` and `<id>.png` for every figure and energy flow into `dir` (created if
/// missing; each file written atomically). Returns the paths written.
pub fn write_plot_files(
    dir: &Path,
    figures: &[Figure<'_>],
    flows: &[FlowPanel],
) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| ReportError::Io { path: dir.display().to_string(), message: e.to_string() })?;
    let mut written = Vec::with_capacity(2 * (figures.len() + flows.len()));
    for f in figures {
        write_svg_and_png(f, dir, &mut written)?;
    }
    for f in flows {
        write_svg_and_png(f, dir, &mut written)?;
    }
    Ok(written)
}

fn write_svg_and_png(d: &impl Drawable, dir: &Path, written: &mut Vec<PathBuf>) -> Result<(), ReportError> {
    let svg = dir.join(format!("{}.svg", d.id()));
    plot::write_svg(d, &svg)?;
    written.push(svg);
    let png = dir.join(format!("{}.png", d.id()));
    plot::write_png(d, &png)?;
    written.push(png);
    Ok(())
}

/// The sections of a run's report: summary, energy flow, plots, cycle statistics, definitions.
pub fn run_sections<'a>(run: &RunView<'a>) -> Result<Vec<Section<'a>>, ReportError> {
    let s = run.summary;
    let summary = Section::new("summary", "Summary")
        .with(Block::Paragraph(format!(
            "{} on {} ({}): {:.3} km in {:.0} s, {:.1} Wh/km net at the battery terminals; SOC {:.4} → {:.4}; \
             energy audit residual {:.2e} of the battery energy.",
            s.vehicle,
            s.cycle,
            s.mode.replace('_', "-"),
            s.distance_km,
            s.duration_s,
            s.battery_net_wh_per_km,
            s.soc_initial,
            s.soc_final,
            s.audit_residual_fraction
        )))
        .with(Block::Table(headline_table(s)))
        .with(Block::Details {
            title: "every summary.json key".into(),
            open: false,
            blocks: vec![Block::Table(key_table(s, "key (unit in the name)")?)],
        });
    let energy =
        Section::new("energy-flow", "Energy flow").with(Block::EnergyFlow(vec![FlowPanel::of_run(s)]));
    let mut plots = Section::new("plots", "Plots").with(plots_note());
    if let Some(note) = run_figures::unresolved_note(run.series.series()) {
        plots = plots.with(Block::Paragraph(note));
    }
    for f in figures(run)? {
        plots = plots.with(Block::Figure(f));
    }
    let stats = cycle_statistics_section(run.cycle, run.cycle_stats)?;
    let definitions = definitions_section(run.vehicle, run.cycle, None)?;
    Ok(vec![summary, energy, plots, stats, definitions])
}

/// The report of a run.
pub fn run_report<'a>(run: &RunView<'a>) -> Result<Report<'a>, ReportError> {
    let s = run.summary;
    let mut r =
        Report::new(run.title, format!("{} · {} · {} mode", s.vehicle, s.cycle, s.mode.replace('_', "-")));
    for sec in run_sections(run)? {
        r = r.with(sec);
    }
    Ok(r.with(about_section(run.series.series())))
}

/// The report of a run as one self-contained HTML string.
pub fn render_report(run: &RunView<'_>) -> Result<String, ReportError> {
    run_report(run)?.to_html()
}

/// Writes the report of a run to `path` atomically (temporary file beside it, then renamed).
pub fn write_report(run: &RunView<'_>, path: &Path) -> Result<(), ReportError> {
    let html = render_report(run)?;
    write_html(&html, path)
}

/// Writes an HTML string to `path` atomically.
pub fn write_html(html: &str, path: &Path) -> Result<(), ReportError> {
    tractive::output::write_atomically(path, |w| {
        use std::io::Write;
        w.write_all(html.as_bytes()).map_err(|e| e.to_string())
    })
    .map_err(|e| ReportError::Io { path: e.path, message: e.message })
}
