//! `tractive compare`: the same vehicle and cycle in both modes, and how far apart they land.

use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use tractive::sim::{RunOptions, Summary};
use tractive_report::plot::tick_label;
use tractive_report::{Differences, DisplayRecorder};

use super::report_args::{CompareRuns, ReportArgs};
use super::run::{
    CaseArgs, Format, SolverArg, dynamic_step, finish_outputs, run_dynamic, run_quasi_static, series_writer,
};
use crate::outputs::{COMPARE_FOLDER, Outputs, Spec};
use crate::table::render;
use crate::{CliError, flags};
use crate::{out, outln};

/// The default dynamic step of `compare`, s (shortened to what the drive's windings allow).
pub const DEFAULT_DYNAMIC_DT_S: f64 = 0.01;

/// Arguments of `tractive compare`.
#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Dynamic integration step, s, 1e-7 to 1 (shortened to what the drive's windings allow).
    #[arg(long, default_value_t = DEFAULT_DYNAMIC_DT_S, allow_negative_numbers = true)]
    dt: f64,
    /// Dynamic recording interval, s, 0 to 3600 (0: every step).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    sample: f64,
    /// Dynamic mode: the integrator.
    #[arg(long, value_enum, ignore_case = true, default_value = "rk4")]
    solver: SolverArg,
    /// Dynamic mode, --solver dopri5 or rodas4: relative tolerance, 1e-12 to 1e-2 (default 1e-6).
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Folder for both runs' time series and summaries (`quasi_static/`, `dynamic/`, `compare.json`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the comparison as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    report: ReportArgs,
}

/// The comparison, as `compare --json` prints it.
#[derive(Debug, Serialize)]
pub struct Comparison {
    /// The quasi-static run.
    pub quasi_static: Summary,
    /// The dynamic run.
    pub dynamic: Summary,
    /// Dynamic − quasi-static final SOC.
    pub soc_final_difference: f64,
    /// (dynamic − quasi-static)/quasi-static net Wh/km.
    pub wh_per_km_difference_fraction: f64,
    /// The dynamic run's RMS speed error against the trace, m/s.
    pub speed_rms_error_mps: f64,
}

/// Runs the command.
pub fn run(a: CompareArgs) -> Result<(), CliError> {
    let (vehicle, cycle) = a.case.load()?;
    // From here a signal's line says where the run is (before the first row: at its start).
    let t = cycle.time_s();
    crate::position::start(&format!("{} on {}", vehicle.name, cycle.name()), t[0], t[t.len() - 1]);
    flags::dynamic(Some(a.dt), Some(a.sample))?;
    let solver = a.solver.solver(a.rtol)?;
    let mut specs = Vec::new();
    let out_slot = a.out.as_deref().map(|d| {
        specs.push(Spec::folder("--out", d, &COMPARE_FOLDER));
        specs.len() - 1
    });
    let report_slots = a.report.plan(&mut specs);
    let mut outs = Outputs::check(&specs)?;
    let dt = dynamic_step(&vehicle, a.case.soc0, solver, Some(a.dt))?;
    // Each mode's time series streams into the staging as its rows arrive (memory does not grow
    // with the run); only a report keeps the rows (docs: its memory bound).
    let out_dir = out_slot.map(|slot| outs.path(slot)).transpose()?;
    let mut sinks = match &out_dir {
        Some(dir) => {
            let sink = |mode: &str, dynamic: bool| {
                let d = dir.join(mode);
                std::fs::create_dir_all(&d).map_err(|e| CliError::Other(format!("{}: {e}", d.display())))?;
                series_writer(&d, Format::Both, dynamic)
            };
            Some((sink("quasi_static", false)?, sink("dynamic", true)?))
        }
        None => None,
    };
    // Plots and a report record the rows a display shows, in bounded memory.
    let mut displays = a
        .report
        .wants_series()
        .then(|| (DisplayRecorder::for_run(&cycle, false), DisplayRecorder::for_run(&cycle, true)));
    let qs = run_quasi_static(
        vehicle.clone(),
        &cycle,
        a.case.soc0,
        false,
        sinks.as_mut().map(|s| &mut s.0),
        displays.as_mut().map(|d| &mut d.0),
    )?;
    let dy = run_dynamic(
        vehicle.clone(),
        &cycle,
        &RunOptions {
            soc0: a.case.soc0,
            dt_s: Some(dt),
            sample_s: Some(a.sample),
            solver: Some(solver),
            ..RunOptions::default()
        },
        sinks.as_mut().map(|s| &mut s.1),
        displays.as_mut().map(|d| &mut d.1),
    )?;
    let displays = displays.map(|(q, d)| (q.finish(), d.finish()));
    let diff = Differences::between(&qs, &dy);
    let c = Comparison {
        soc_final_difference: diff.soc_final_difference,
        wh_per_km_difference_fraction: diff.wh_per_km_difference_fraction,
        speed_rms_error_mps: diff.speed_rms_error_mps,
        quasi_static: qs,
        dynamic: dy,
    };
    let json = serde_json::to_string_pretty(&c).map_err(|e| CliError::Other(e.to_string()))?;
    if let (Some(dir), Some((q, d))) = (&out_dir, sinks) {
        let js = |s: &Summary| serde_json::to_string_pretty(s).map_err(|e| CliError::Other(e.to_string()));
        finish_outputs(&dir.join("quasi_static"), q, &js(&c.quasi_static)?)?;
        finish_outputs(&dir.join("dynamic"), d, &js(&c.dynamic)?)?;
        tractive::output::write_atomically(&dir.join("compare.json"), |w| {
            use std::io::Write;
            writeln!(w, "{json}").map_err(|e| e.to_string())
        })
        .map_err(|e| CliError::Other(e.to_string()))?;
    }
    let runs = CompareRuns {
        quasi_static: &c.quasi_static,
        quasi_static_series: displays.as_ref().map(|d| &d.0),
        dynamic: &c.dynamic,
        dynamic_series: displays.as_ref().map(|d| &d.1),
        dt_s: dt,
        sample_s: a.sample,
    };
    let notes = a.report.emit_compare(&runs, &vehicle, &cycle, &mut outs, &report_slots)?;
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
        for n in &notes {
            crate::print::note(n);
        }
        return Ok(());
    }
    let (q, d) = (&c.quasi_static, &c.dynamic);
    outln!("{} on {}: quasi-static vs dynamic (dt {} s)", q.vehicle, q.cycle, tick_label(&dt))?;
    let row = |name: &str, x: f64, y: f64, unit: &str, dec: usize| {
        vec![
            name.to_owned(),
            format!("{x:.dec$}"),
            format!("{y:.dec$}"),
            format!("{:+.dec$}", y - x),
            unit.to_owned(),
        ]
    };
    let mut rows = vec![
        row("distance", q.distance_km, d.distance_km, "km", 3),
        row("battery energy, net", q.battery_net_wh_per_km, d.battery_net_wh_per_km, "Wh/km", 2),
        row("battery discharge", q.battery_discharge_kwh, d.battery_discharge_kwh, "kWh", 4),
        row("battery regen", q.battery_regen_kwh, d.battery_regen_kwh, "kWh", 4),
        row("final SOC", q.soc_final, d.soc_final, "", 5),
        row("peak battery current", q.peak_discharge_current_a, d.peak_discharge_current_a, "A", 1),
        row("trace miss", q.trace_miss_s, d.trace_miss_s, "s", 0),
        row("audit residual", q.audit_residual_fraction, d.audit_residual_fraction, "", 9),
    ];
    for (k, v) in &q.losses_kwh {
        rows.push(row(&format!("loss: {}", k.replace('_', " ")), *v, d.losses_kwh[k], "kWh", 4));
    }
    out!("{}", render(&["quantity", "quasi-static", "dynamic", "difference", "unit"], &rows))?;
    outln!(
        "SOC difference {:+.4} ({:+.2} % of SOC), Wh/km difference {:+.2} %, speed RMS error {:.3} m/s, pedal reversals {:.2}/min",
        c.soc_final_difference,
        100.0 * c.soc_final_difference,
        100.0 * c.wh_per_km_difference_fraction,
        c.speed_rms_error_mps,
        d.pedal_reversals_per_min.unwrap_or(0.0)
    )?;
    if let Some(dir) = &a.out {
        outln!("\nwrote {}", dir.display())?;
    }
    for n in &notes {
        outln!("{n}")?;
    }
    Ok(())
}
