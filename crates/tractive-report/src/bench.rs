//! The report and plots of a bench run (`tractive bench --report`, `--plot`): a machine on its
//! shaft driven by a profile. The same blocks as a vehicle run's report — summary, energy, plots,
//! definitions, about — built from the bench's own recorded columns: one figure per unit (speeds,
//! currents, voltages, torques, powers, duties), every series one recorded column with its
//! [`Source`], so its numbers can be checked against `timeseries.csv`.

use std::path::{Path, PathBuf};

use tractive::bench::{BenchConfig, BenchRun, BenchSummary, Profile};

use crate::figure::{Axis, Figure, Scaled, Series, Source};
use crate::html::{Block, Report, Section, Table};
use crate::sections::{RECORDING_RULE, plots_note};
use crate::tables::{format_number, key_table};
use crate::{ReportError, write_html, write_plot_files};

/// Everything a bench run produced, borrowed for plotting and reporting.
#[derive(Debug, Clone, Copy)]
pub struct BenchView<'a> {
    /// Report title, e.g. `002 rig motor on voltage-step.csv`.
    pub title: &'a str,
    /// The run: its columns, their units and kinds, the summary.
    pub run: &'a BenchRun,
    /// The bench file as read (printed back as TOML).
    pub bench: &'a BenchConfig,
    /// The input profile.
    pub profile: &'a Profile,
}

/// The figures of a bench run, one per unit of its recorded columns, in this order (a unit with
/// no column is left out): speed (rad/s), current (A), voltage (V), torque (N·m), power (W),
/// duty (1).
const FIGURES: [(&str, &str, &str, &str); 6] = [
    ("speed", "Speed", "speed", "rad/s"),
    ("current", "Currents", "current", "A"),
    ("voltage", "Voltages", "voltage", "V"),
    ("torque", "Torques", "torque", "N·m"),
    ("power", "Powers (means over each row's interval)", "power", "W"),
    ("duty", "Converter duties and modulation", "duty", "1"),
];

/// The figures of a bench run over time (s): every recorded column of a figure's unit.
pub fn bench_figures<'a>(v: &BenchView<'a>) -> Result<Vec<Figure<'a>>, ReportError> {
    let r = v.run;
    let at = |name: &str| r.names.iter().position(|n| n == name);
    let t = at("time_s").ok_or_else(|| ReportError::MissingColumn("time_s".into()))?;
    if r.columns[t].is_empty() {
        return Err(ReportError::EmptySeries);
    }
    let time = &r.columns[t][..];
    let scaled = |column: &str| Scaled { column: column.into(), factor: 1.0 };
    let mut figures = Vec::new();
    for (id, title, label, unit) in FIGURES {
        let mut f = Figure::new(id, title, Axis::new("time", "s"), Axis::new(label, unit));
        for (k, name) in r.names.iter().enumerate() {
            if r.units[k] == unit && name != "time_s" {
                f = f.with(Series::line(name.as_str(), time, &r.columns[k][..]).with_source(Source {
                    run: None,
                    x: scaled("time_s"),
                    y: scaled(name),
                }));
            }
        }
        if !f.series.is_empty() {
            figures.push(f);
        }
    }
    Ok(figures)
}

/// Writes `<id>.svg` and `<id>.png` for every figure of the bench run into `dir` (created if
/// missing). Returns the paths written.
pub fn write_bench_plots(v: &BenchView<'_>, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    write_plot_files(dir, &bench_figures(v)?, &[])
}

/// The energy ledger of a bench run: each part's channels, kWh and J, and the audit.
fn energy_table(s: &BenchSummary) -> Table {
    let mut t = Table::new(&["part.channel", "energy (kWh)", "energy (J)"]);
    let j = |kwh: f64| kwh * tractive::units::J_PER_KWH;
    let mut row = |name: &str, kwh: f64| {
        t.rows.push(vec![name.to_owned(), format_number(kwh), format_number(j(kwh))]);
    };
    row("electrical input (the supplies)", s.electrical_input_kwh);
    for (k, e) in &s.energy_kwh {
        row(k, *e);
    }
    row("stored (kinetic + magnetic) change", s.stored_delta_kwh);
    t
}

/// The report of a bench run.
pub fn bench_report<'a>(v: &BenchView<'a>) -> Result<Report<'a>, ReportError> {
    let s = &v.run.summary;
    let summary = Section::new("summary", "Summary")
        .with(Block::Paragraph(format!(
            "{} on the bench, driven by {}: {:.4} s in {} steps of {:.3e} s; final speed {:.3} rad/s; \
             energy audit residual {:.2e}.",
            s.bench,
            s.profile,
            s.duration_s,
            s.steps,
            s.step_s,
            s.speed_final_radps,
            s.audit_residual_fraction
        )))
        .with(Block::Table(key_table(s, "key (unit in the name)")?));
    let energy = Section::new("energy", "Energy ledger")
        .with(Block::Paragraph(
            "What each part's energy channels integrated over the run (docs/bench-file.md); the audit \
             closes input − losses − outputs − Δstored."
                .into(),
        ))
        .with(Block::Table(energy_table(s)));
    let mut plots = Section::new("plots", "Plots").with(plots_note());
    for f in bench_figures(v)? {
        plots = plots.with(Block::Figure(f));
    }
    let bench_toml = toml::to_string(v.bench).map_err(|e| ReportError::Toml(e.to_string()))?;
    let definitions = Section::new("definitions", "Definitions")
        .with(Block::Paragraph(
            "The bench file and the input profile exactly as simulated; save either text to a file to rerun it."
                .into(),
        ))
        .with(Block::Text { title: "bench file (TOML)".into(), text: bench_toml, open: true })
        .with(Block::Text {
            title: format!("input profile {} (CSV, {} rows)", v.profile.source, v.profile.time_s.len()),
            text: profile_csv(v.profile),
            open: false,
        });
    let mut columns = Table::new(&["column", "unit", "kind"]);
    for ((name, unit), kind) in v.run.names.iter().zip(&v.run.units).zip(&v.run.kinds) {
        columns.rows.push(vec![name.clone(), (*unit).to_owned(), kind.name().to_owned()]);
    }
    let about = Section::new("about", "About this file")
        .with(Block::Paragraph(format!(
            "Written by tractive-report {}. Self-contained: it loads nothing from the network. \
             Plots drawn with uPlot 1.6.32 (MIT licence, © 2022 Leon Sorokin), embedded in this file; \
             static figures with plotters and the DejaVu Sans font (Bitstream Vera licence).",
            env!("CARGO_PKG_VERSION")
        )))
        .with(Block::Paragraph(RECORDING_RULE.into()))
        .with(Block::Table(columns));
    Ok(Report::new(v.title, format!("{} · {} · bench", s.bench, s.profile))
        .with(summary)
        .with(energy)
        .with(plots)
        .with(definitions)
        .with(about))
}

/// The report of a bench run as one self-contained HTML string.
pub fn render_bench_report(v: &BenchView<'_>) -> Result<String, ReportError> {
    bench_report(v)?.to_html()
}

/// Writes the report of a bench run to `path` atomically.
pub fn write_bench_report(v: &BenchView<'_>, path: &Path) -> Result<(), ReportError> {
    write_html(&render_bench_report(v)?, path)
}

/// The profile as CSV (its header, full precision), re-readable by `--input`.
pub fn profile_csv(p: &Profile) -> String {
    use std::fmt::Write;
    let mut s = String::from("time_s");
    for (k, _) in &p.columns {
        s.push(',');
        s.push_str(k.name());
    }
    s.push('\n');
    for (row, t) in p.time_s.iter().enumerate() {
        let _ = write!(s, "{t}");
        for (_, c) in &p.columns {
            let _ = write!(s, ",{}", c[row]);
        }
        s.push('\n');
    }
    s
}
