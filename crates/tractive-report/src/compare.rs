//! The report of `tractive compare`: one vehicle over one cycle in the quasi-static and the
//! dynamic mode, side by side.
//!
//! Sections: the summary (the differences `compare --json` prints, then both modes' headline
//! quantities side by side with their difference, then every `summary.json` key of both), the
//! energy flow of each mode (one waterfall per mode, one table side by side), the plots overlaying
//! the modes (speed against the reference, battery current and voltage, SOC, motor torque, power,
//! operating points), the dynamic mode's own signals (pedals, winding currents, duties), the cycle
//! statistics, the definitions and "About this file".
//!
//! Every plotted series names its recorded time series ([`crate::Source::run`]: the summary's
//! `mode`, `quasi_static` or `dynamic`, which is also its folder under `compare --out`), so its
//! numbers can be checked against that file.

use std::path::{Path, PathBuf};

use serde::Serialize;
use tractive::cycle::{CycleStats, DriveCycle};
use tractive::machines::Envelope;
use tractive::sim::Summary;
use tractive::units::KMH_PER_MPS;
use tractive::vehicle::VehicleConfig;

use crate::energy::FlowPanel;
use crate::figure::{Axis, Figure};
use crate::html::{Block, Report, Section, Table};
use crate::plot::tick_label;
use crate::recorder::Rows;
use crate::run_figures::{Columns, dynamic_figures, operating_points, overlay_figure, unresolved_note};
use crate::sections::{about_section, cycle_statistics_section, definitions_section, plots_note};
use crate::tables::{keys_table, summary_table};
use crate::{ReportError, write_html, write_plot_files};

/// Both runs of a comparison, borrowed for plotting and reporting.
#[derive(Debug, Clone, Copy)]
pub struct CompareView<'a> {
    /// Report title, e.g. `BMW i3 on nedc: quasi-static vs dynamic`.
    pub title: &'a str,
    /// The quasi-static run's summary.
    pub quasi_static: &'a Summary,
    /// Its recorded rows (every row, or what a [`crate::DisplayRecorder`] kept).
    pub quasi_static_series: Rows<'a>,
    /// The dynamic run's summary.
    pub dynamic: &'a Summary,
    /// Its recorded rows (with `tractive::sim::DYNAMIC_SIGNALS`).
    pub dynamic_series: Rows<'a>,
    /// The dynamic integration step taken, s.
    pub dynamic_dt_s: f64,
    /// The dynamic recording interval, s.
    pub dynamic_sample_s: f64,
    /// The vehicle file used by both (printed back as TOML).
    pub vehicle: &'a VehicleConfig,
    /// The drive cycle both drove.
    pub cycle: &'a DriveCycle,
    /// Its statistics.
    pub cycle_stats: &'a CycleStats,
    /// The motor's torque–speed envelope, to draw under the operating points.
    pub envelope: Option<&'a Envelope>,
}

/// How far the dynamic run lands from the quasi-static one (the keys `compare --json` prints).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Differences {
    /// Dynamic − quasi-static final SOC.
    pub soc_final_difference: f64,
    /// (dynamic − quasi-static)/quasi-static net Wh/km; 0 when the quasi-static run used none.
    pub wh_per_km_difference_fraction: f64,
    /// The dynamic run's RMS speed error against the trace, m/s (0 if it has none).
    pub speed_rms_error_mps: f64,
    /// The dynamic driver's throttle ↔ brake changes per minute (0 if it has none).
    pub pedal_reversals_per_min: f64,
}

impl Differences {
    /// The differences between a quasi-static and a dynamic run of the same case.
    pub fn between(quasi_static: &Summary, dynamic: &Summary) -> Self {
        let (q, d) = (quasi_static, dynamic);
        Self {
            soc_final_difference: d.soc_final - q.soc_final,
            wh_per_km_difference_fraction: if q.battery_net_wh_per_km != 0.0 {
                (d.battery_net_wh_per_km - q.battery_net_wh_per_km) / q.battery_net_wh_per_km
            } else {
                0.0
            },
            speed_rms_error_mps: d.speed_rms_error_mps.unwrap_or(0.0),
            pedal_reversals_per_min: d.pedal_reversals_per_min.unwrap_or(0.0),
        }
    }

    /// The differences as a table: what, value, unit, the `compare.json` key.
    pub fn table(&self) -> Table {
        let mut t = Table::new(&["difference", "value", "unit", "compare.json key"]);
        let rows = [
            [
                "final SOC, dynamic − quasi-static".to_owned(),
                format!("{:+.6}", self.soc_final_difference),
                "".into(),
                "soc_final_difference".into(),
            ],
            [
                "net Wh/km, (dynamic − quasi-static) / quasi-static".into(),
                format!("{:+.3}", 100.0 * self.wh_per_km_difference_fraction),
                "%".into(),
                "wh_per_km_difference_fraction (× 100)".into(),
            ],
            [
                "speed RMS error against the trace, dynamic".into(),
                format!("{:.4}", self.speed_rms_error_mps),
                "m/s".into(),
                "speed_rms_error_mps".into(),
            ],
            [
                "pedal reversals (throttle ↔ brake), dynamic".into(),
                format!("{:.3}", self.pedal_reversals_per_min),
                "per min".into(),
                "dynamic.pedal_reversals_per_min".into(),
            ],
        ];
        t.rows = rows.into_iter().map(Vec::from).collect();
        t
    }
}

impl CompareView<'_> {
    /// The differences between the two runs.
    pub fn differences(&self) -> Differences {
        Differences::between(self.quasi_static, self.dynamic)
    }

    fn check(&self) -> Result<(), ReportError> {
        if self.quasi_static_series.is_empty() || self.dynamic_series.is_empty() {
            return Err(ReportError::EmptySeries);
        }
        Ok(())
    }
}

/// Legends of the two modes.
const QUASI_STATIC: &str = "quasi-static";
const DYNAMIC: &str = "dynamic";

/// Both runs' columns on one time axis, each naming its time series.
fn columns<'a>(v: &CompareView<'a>) -> Result<(Columns<'a>, Columns<'a>), ReportError> {
    v.check()?;
    let q = Columns::new(v.quasi_static_series)?.of_run(v.quasi_static.mode);
    let d = Columns::on_time_axis_of(v.dynamic_series, &q)?.of_run(v.dynamic.mode);
    Ok((q, d))
}

/// The figures overlaying the two modes, in report order.
fn overlay_figures<'a>(
    q: &Columns<'a>,
    d: &Columns<'a>,
    v: &CompareView<'a>,
) -> Result<Vec<Figure<'a>>, ReportError> {
    let both = [(QUASI_STATIC, q), (DYNAMIC, d)];
    let speed = Figure::new(
        "speed",
        "Vehicle speed against the cycle, both modes",
        q.time_axis.clone(),
        Axis::new("speed", "km/h"),
    )
    .with(q.line("reference (cycle)", "speed_ref_mps", KMH_PER_MPS)?.as_reference())
    .with(q.line(QUASI_STATIC, "speed_mps", KMH_PER_MPS)?)
    .with(d.line(DYNAMIC, "speed_mps", KMH_PER_MPS)?);
    Ok(vec![
        speed,
        overlay_figure(
            "motor_torque",
            "Motor shaft torque",
            Axis::new("torque", "N·m"),
            &both,
            &[("motor torque", "motor_torque_nm", 1.0)],
        )?,
        operating_points(&both, v.envelope)?,
        overlay_figure(
            "battery_current",
            "Battery current (discharge positive)",
            Axis::new("current", "A"),
            &both,
            &[("terminal current", "battery_current_a", 1.0)],
        )?,
        overlay_figure(
            "battery_voltage",
            "Battery terminal voltage",
            Axis::new("voltage", "V"),
            &both,
            &[("terminal voltage", "battery_voltage_v", 1.0)],
        )?,
        overlay_figure("soc", "State of charge", Axis::new("SOC", "%"), &both, &[("SOC", "soc", 100.0)])?,
        overlay_figure(
            "power",
            "Power at the battery terminals and the motor shaft (traction positive)",
            Axis::new("power", "kW"),
            &both,
            &[("battery terminals", "power_battery_w", 1e-3), ("motor shaft", "power_motor_shaft_w", 1e-3)],
        )?,
    ])
}

/// The figures of a comparison: the overlays of both modes, then the dynamic mode's own signals.
pub fn compare_figures<'a>(v: &CompareView<'a>) -> Result<Vec<Figure<'a>>, ReportError> {
    let (q, d) = columns(v)?;
    let mut figures = overlay_figures(&q, &d, v)?;
    figures.extend(dynamic_figures(&d)?);
    Ok(figures)
}

/// The energy flows of both modes.
fn flows(v: &CompareView<'_>) -> Vec<FlowPanel> {
    vec![FlowPanel::of_mode(v.quasi_static), FlowPanel::of_mode(v.dynamic)]
}

/// Writes `<id>.svg` and `<id>.png` for every figure of the comparison and both energy flows
/// (`energy_flow_quasi_static`, `energy_flow_dynamic`) into `dir`. Returns the paths written.
pub fn write_compare_plots(v: &CompareView<'_>, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    write_plot_files(dir, &compare_figures(v)?, &flows(v))
}

/// The report of a comparison.
pub fn compare_report<'a>(v: &CompareView<'a>) -> Result<Report<'a>, ReportError> {
    let (qs, dy) = (v.quasi_static, v.dynamic);
    let diff = v.differences();
    let step = tick_label(&v.dynamic_dt_s);
    let summary = Section::new("summary", "Summary")
        .with(Block::Paragraph(format!(
            "{} on {}, simulated quasi-statically (backward: the cycle prescribes the speed) and dynamically \
             (forward: a driver model follows the cycle; step {} s). Net consumption {:.2} Wh/km against \
             {:.2} Wh/km ({:+.2} %); final SOC {:.5} against {:.5}; the dynamic run follows the trace \
             within {:.3} m/s RMS with {:.2} pedal reversals per minute.",
            qs.vehicle,
            qs.cycle,
            step,
            qs.battery_net_wh_per_km,
            dy.battery_net_wh_per_km,
            100.0 * diff.wh_per_km_difference_fraction,
            qs.soc_final,
            dy.soc_final,
            diff.speed_rms_error_mps,
            diff.pedal_reversals_per_min
        )))
        .with(Block::Table(diff.table()))
        .with(Block::Table(summary_table(&[(QUASI_STATIC, qs), (DYNAMIC, dy)])))
        .with(Block::Details {
            title: "every summary.json key of both modes".into(),
            open: false,
            blocks: vec![Block::Table(keys_table(
                &[qs, dy],
                &["key (unit in the name)", QUASI_STATIC, DYNAMIC],
            )?)],
        });
    let energy = Section::new("energy-flow", "Energy flow")
        .with(Block::Paragraph(
            "Each mode's net energy from the cells to the road, interface by interface with each loss; \
             the table sets them side by side."
                .into(),
        ))
        .with(Block::EnergyFlow(flows(v)));
    let (q, d) = columns(v)?;
    let mut plots = Section::new("plots", "Plots, both modes").with(plots_note());
    for f in overlay_figures(&q, &d, v)? {
        plots = plots.with(Block::Figure(f));
    }
    const DYNAMIC_ONLY: &str = "Signals only the dynamic (forward) mode has: the driver's pedals, the \
        machine's winding currents and the converter's duty cycles.";
    let mut dynamic = Section::new("dynamic-signals", "Dynamic mode: pedals, winding currents, duties")
        .with(Block::Paragraph(DYNAMIC_ONLY.into()));
    if let Some(note) = unresolved_note(v.dynamic_series.series()) {
        dynamic = dynamic.with(Block::Paragraph(note));
    }
    for f in dynamic_figures(&d)? {
        dynamic = dynamic.with(Block::Figure(f));
    }
    let settings = format!(
        "Both modes start at SOC {:.4}. The quasi-static mode steps through the cycle's own samples; the \
         dynamic mode integrates with a fixed step of {} s and records every {} s. To rerun: \
         tractive compare --vehicle vehicle.toml --cycle cycle.csv --soc0 {} --dt {} --sample {}",
        qs.soc_initial,
        step,
        tick_label(&v.dynamic_sample_s),
        qs.soc_initial,
        v.dynamic_dt_s,
        v.dynamic_sample_s
    );
    Ok(Report::new(
        v.title,
        format!("{} · {} · quasi-static and dynamic modes (dynamic step {step} s)", qs.vehicle, qs.cycle),
    )
    .with(summary)
    .with(energy)
    .with(plots)
    .with(dynamic)
    .with(cycle_statistics_section(v.cycle, v.cycle_stats)?)
    .with(definitions_section(v.vehicle, v.cycle, Some(settings))?)
    .with(about_section(v.dynamic_series.series())))
}

/// The report of a comparison as one self-contained HTML string.
pub fn render_compare_report(v: &CompareView<'_>) -> Result<String, ReportError> {
    compare_report(v)?.to_html()
}

/// Writes the report of a comparison to `path` atomically.
pub fn write_compare_report(v: &CompareView<'_>, path: &Path) -> Result<(), ReportError> {
    let html = render_compare_report(v)?;
    write_html(&html, path)
}
