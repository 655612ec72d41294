//! `--plot DIR` and `--report FILE.html` of `tractive rig plan` and `tractive rig simulate`
//! (issue 9, item 5): the plan's force by cause with the capability levels as bands and its current
//! against the driver limit; the simulation's rig-vs-road speed and battery-energy overlays and its
//! current against the limit. Built from `tractive-report`'s figures and report blocks, written
//! the way `run` writes its own.

use std::path::Path;

use tractive::rig::{Plan, Rig, Simulation};
use tractive_report::{
    Axis, Block, Figure, Report, ReportError, Section, Series, Table, write_html, write_plot_files,
};

use super::report_args::{ReportArgs, ReportSlots};
use crate::CliError;
use crate::outputs::Outputs;

fn column<'a>(names: &[&str], columns: &'a [Vec<f64>], name: &str) -> Result<&'a [f64], CliError> {
    names
        .iter()
        .position(|n| *n == name)
        .map(|k| columns[k].as_slice())
        .ok_or_else(|| CliError::Other(format!("the time series has no column `{name}`")))
}

/// A constant line at `y` over the time axis `t` (a capability level).
fn level<'a>(name: String, t: &[f64], y: f64) -> Series<'a> {
    Series::line(name, vec![t[0], t[t.len() - 1]], vec![y, y]).as_reference()
}

fn levels<'a>(mut f: Figure<'a>, t: &[f64], rig: &Rig, unit_per_a: f64, unit: &str) -> Figure<'a> {
    let bands = [
        ("driver limit", rig.driver.current_limit_a),
        ("motor rated", rig.rated_current_a),
        ("overload", rig.overload_factor * rig.rated_current_a),
    ];
    for (name, i) in bands {
        let y = i * unit_per_a;
        f = f.with(level(format!("{name} +{y:.1} {unit}"), t, y));
        f = f.with(level(format!("{name} −{y:.1} {unit}"), t, -y));
    }
    f
}

/// The plan's figures.
pub fn plan_figures<'a>(p: &'a Plan, rig: &Rig) -> Result<Vec<Figure<'a>>, CliError> {
    let (n, c) = (&p.series.names, &p.series.columns);
    let t = column(n, c, "time_s")?;
    let time = || Axis::new("time", "s");
    let mut force = Figure::new(
        "rig_force_by_cause",
        "Force the rig motor must resist, by cause",
        time(),
        Axis::new("force", "N"),
    );
    for (col, name) in [
        ("rolling_n", "rolling"),
        ("aero_n", "aerodynamic drag"),
        ("grade_n", "grade"),
        ("inertia_n", "vehicle inertia"),
        ("rig_inertia_n", "rig inertia"),
        ("rig_friction_n", "rig friction"),
        ("motor_force_n", "motor (sum)"),
    ] {
        force = force.with(Series::line(name, t, column(n, c, col)?));
    }
    // Resisting force is −K_T·i/r_eq: the levels are symmetric.
    let force = levels(force, t, rig, rig.force_for_current_n(1.0), "N");
    let current = Figure::new(
        "rig_current",
        "Current demand and reference against the driver limit",
        time(),
        Axis::new("current", "A"),
    )
    .with(Series::line("demand", t, column(n, c, "current_demand_a")?))
    .with(Series::line("reference (clamped)", t, column(n, c, "current_ref_a")?));
    let current = levels(current, t, rig, 1.0, "A");
    Ok(vec![force, current])
}

/// The simulation's figures.
pub fn simulation_figures(s: &Simulation) -> Result<Vec<Figure<'_>>, CliError> {
    let (n, c) = (&s.names, &s.columns);
    let t = column(n, c, "time_s")?;
    let time = || Axis::new("time", "s");
    let speed = Figure::new("rig_speed", "Speed: cycle, road, rig", time(), Axis::new("speed", "m/s"))
        .with(Series::line("cycle", t, column(n, c, "cycle_speed_mps")?).as_reference())
        .with(Series::line("road", t, column(n, c, "road_speed_mps")?))
        .with(Series::line("rig (roller surface)", t, column(n, c, "rig_speed_mps")?))
        .with(Series::line("rig, as the sensor reads it", t, column(n, c, "measured_speed_mps")?));
    let wh = |col: &str| -> Result<Vec<f64>, CliError> {
        Ok(column(n, c, col)?.iter().map(|j| j / 3600.0).collect())
    };
    let energy =
        Figure::new("rig_energy", "Vehicle battery energy: road and rig", time(), Axis::new("energy", "Wh"))
            .with(Series::line("road", t, wh("energy_road_j")?))
            .with(Series::line("rig", t, wh("energy_rig_j")?));
    let current = Figure::new(
        "rig_current",
        "Rig motor current against the driver limit",
        time(),
        Axis::new("current", "A"),
    )
    .with(Series::line("demand", t, column(n, c, "current_demand_a")?))
    .with(Series::line("reference (clamped)", t, column(n, c, "current_ref_a")?))
    .with(Series::line("armature", t, column(n, c, "current_a")?));
    let limit = s.summary.current_limit_a;
    let current = current.with(level(format!("driver limit +{limit:.1} A"), t, limit)).with(level(
        format!("driver limit −{limit:.1} A"),
        t,
        -limit,
    ));
    let force = Figure::new(
        "rig_force",
        "Force at the roller: demanded and applied",
        time(),
        Axis::new("force", "N"),
    )
    .with(Series::line("demanded (resisting +)", t, column(n, c, "force_demand_n")?))
    .with(Series::line("applied (resisting +)", t, column(n, c, "force_applied_n")?));
    Ok(vec![speed, energy, current, force])
}

fn report_error(e: ReportError) -> CliError {
    CliError::Other(e.to_string())
}

/// Writes the plots and the report asked for; one line per output for the user.
pub fn emit(
    args: &ReportArgs,
    outs: &mut Outputs,
    slots: &ReportSlots,
    title: &str,
    summary_rows: Vec<(String, String)>,
    figures: Vec<Figure<'_>>,
) -> Result<Vec<String>, CliError> {
    let mut lines = Vec::new();
    if let (Some(dir), Some(slot)) = (&args.plot, slots.plot) {
        let written = write_plot_files(&outs.path(slot)?, &figures, &[]).map_err(report_error)?;
        lines.push(format!("wrote {} plot files to {}", written.len(), dir.display()));
    }
    if let (Some(path), Some(slot)) = (&args.report, slots.report) {
        let mut table = Table::new(&["figure", "value"]);
        for (k, v) in summary_rows {
            table = table.row(vec![k, v]);
        }
        let mut plots = Section::new("plots", "Plots");
        for f in figures {
            plots = plots.with(Block::Figure(f));
        }
        let report = Report::new(title, "tractive rig")
            .with(Section::new("summary", "Summary").with(Block::Table(table)))
            .with(plots);
        write_html(&report.to_html().map_err(report_error)?, &outs.path(slot)?).map_err(report_error)?;
        lines.push(format!("wrote report {}", Path::new(path).display()));
    }
    Ok(lines)
}
