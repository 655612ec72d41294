//! The report sections every command shares: the plots' reading note, the cycle statistics, the
//! definitions (vehicle file and cycle, re-runnable) and "About this file".

use tractive::cycle::{CycleStats, DriveCycle};
use tractive::sim::TimeSeries;
use tractive::vehicle::VehicleConfig;

use crate::ReportError;
use crate::html::{Block, Section, Table};
use crate::tables::key_table;

/// The recording rule, for the column table of an "About this file" section.
pub const RECORDING_RULE: &str = "A row at time t_k describes the interval since the previous row. \
     state: the value at t_k; mean: the interval's mean (powers: their sum times the interval is the \
     energy ledger); flow: the step's operating point (quasi-static) or the instant t_k (dynamic, \
     bench); held: a command or input held over the last step (docs/timeseries.md).";

/// How to read the interactive plots, for the top of a plots section.
pub fn plots_note() -> Block<'static> {
    Block::Paragraph(
        "Line plots: drag to zoom, double-click to reset; the legend shows the values under the cursor. \
         Long runs are decimated for display (first, last, lowest and highest sample per pixel column); \
         the full data is in the time-series file."
            .into(),
    )
}

/// The cycle's samples, span and statistics.
pub fn cycle_statistics_section<'a>(c: &DriveCycle, stats: &CycleStats) -> Result<Section<'a>, ReportError> {
    Ok(Section::new("cycle-statistics", "Cycle statistics")
        .with(Block::Paragraph(format!(
            "Cycle {}: {} samples from {} s to {} s (definitions in docs/cycles.md).",
            c.name(),
            c.len(),
            c.time_s().first().copied().unwrap_or(0.0),
            c.time_s().last().copied().unwrap_or(0.0)
        )))
        .with(Block::Table(key_table(stats, "statistic (unit in the name)")?)))
}

/// The vehicle file and the drive cycle exactly as simulated; `settings` adds a paragraph on how
/// else the run was set up (e.g. the dynamic step).
pub fn definitions_section<'a>(
    vehicle: &VehicleConfig,
    c: &DriveCycle,
    settings: Option<String>,
) -> Result<Section<'a>, ReportError> {
    let vehicle_toml = toml::to_string(vehicle).map_err(|e| ReportError::Toml(e.to_string()))?;
    let mut s = Section::new("definitions", "Definitions").with(Block::Paragraph(
        "The vehicle file and the drive cycle exactly as simulated; save either text to a file to rerun it."
            .into(),
    ));
    if let Some(text) = settings {
        s = s.with(Block::Paragraph(text));
    }
    s = s.with(Block::Text { title: "vehicle file (TOML)".into(), text: vehicle_toml, open: true });
    if c.len() > MAX_EMBEDDED_CYCLE_ROWS {
        return Ok(s.with(Block::Paragraph(format!(
            "The drive cycle {} has {} rows, more than the {MAX_EMBEDDED_CYCLE_ROWS} this report embeds \
             (about 30 bytes each): rebuild it from its name and the command's --scale, --repeat and \
             --dt, or read it from the time series' time_s and speed_ref_mps columns.",
            c.name(),
            c.len()
        ))));
    }
    Ok(s.with(Block::Text {
        title: format!("drive cycle {} (CSV, {} rows)", c.name(), c.len()),
        text: cycle_csv(c),
        open: false,
    }))
}

/// The longest cycle a report embeds as CSV, rows (about 6 MB of text); a longer one is named,
/// so a report's size and memory stay bounded however long the run.
pub const MAX_EMBEDDED_CYCLE_ROWS: usize = 200_000;

/// The "About this file" section: generator, the recorded columns of `series` with their units,
/// kinds (the recording rule) and meanings, and the vendored licences.
pub fn about_section<'a>(series: &TimeSeries) -> Section<'a> {
    let mut signals = Table::new(&["column", "unit", "kind", "meaning"]);
    for (s, _) in series.columns() {
        signals.rows.push(vec![s.name.into(), s.unit.into(), s.kind.name().into(), s.description.into()]);
    }
    Section::new("about", "About this file")
        .with(Block::Paragraph(RECORDING_RULE.into()))
        .with(Block::Paragraph(format!(
            "Written by tractive-report {}. Self-contained: it loads nothing from the network. \
             Plots drawn with uPlot 1.6.32 (MIT licence, © 2022 Leon Sorokin), embedded in this file; \
             static figures with plotters and the DejaVu Sans font (Bitstream Vera licence).",
            env!("CARGO_PKG_VERSION")
        )))
        .with(Block::Table(signals))
}

/// The cycle as CSV (`time_s,speed_mps,grade_rad`, full precision), re-readable by `--cycle`.
pub fn cycle_csv(c: &DriveCycle) -> String {
    use std::fmt::Write;
    let mut s = String::with_capacity(c.len() * 24 + 32);
    s.push_str("time_s,speed_mps,grade_rad\n");
    for ((t, v), g) in c.time_s().iter().zip(c.speed_mps()).zip(c.grade_rad()) {
        let _ = writeln!(s, "{t},{v},{g}");
    }
    s
}
