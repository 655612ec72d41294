//! `tractive xil run`: 004's closed loop over a whole cycle — the vehicle model and its driver/VCU
//! as co-simulation slaves, the motor on the virtual bench behind the scaling — offline or in
//! wall-clock time; the bench's energy upscaled to the vehicle beside tractive's own simulation
//! and 004's figures (issue 11, items 6–7).

use std::path::{Path, PathBuf};

use clap::Args;
use serde::Serialize;
use tractive::cosim::{Clock, OverrunPolicy, WallClockOptions};
use tractive::cycle::DriveCycle;
use tractive::output;
use tractive::sim::{RunOptions, run_quasi_static};
use tractive::vehicle::Vehicle;
use tractive::xil::XilBench;
use tractive::xil::closed_loop::{ClosedLoopError, ClosedLoopOptions, ClosedLoopRun, run_closed_loop};
use tractive::xil::scale::{ScaleFactors, vehicle_rating};
use tractive::xil::upscale::{CONVERTER_EFFICIENCY, EFFICIENCY_OFFSET};
use tractive_report::{Axis, Block, Figure, Report, Section, Series, Table, write_html, write_plot_files};

use super::report_args::ReportArgs;
use super::run::input;
use crate::CliError;
use crate::outputs::{Outputs, RUN_FOLDER, Spec};
use crate::table::render;
use crate::{out, outln};

/// 004 §6 / Fig. 17: the bench-estimated NEDC consumption, Wh/km.
pub const DOCUMENT_BENCH_WH_PER_KM: f64 = 168.0;
/// 004 §6: the i3's claimed consumption (BMW, 2017), Wh/km.
pub const DOCUMENT_CLAIMED_WH_PER_KM: f64 = 143.0;

/// Arguments of `tractive xil run`.
#[derive(Args)]
pub struct RunArgs {
    /// Vehicle preset name (see `tractive vehicles`) or vehicle TOML file.
    #[arg(long)]
    vehicle: String,
    /// XiL bench preset name (see `tractive xil benches`) or XiL bench TOML file (docs/xil.md).
    #[arg(long)]
    bench: String,
    /// Built-in cycle name (see `tractive cycles`) or cycle CSV file.
    #[arg(long)]
    cycle: String,
    /// The co-simulation master's step, s, in [1e-6, 1e-2] (1e-4: 10 kHz).
    #[arg(long, default_value_t = 1e-4, allow_negative_numbers = true)]
    master_step: f64,
    /// Run in wall-clock time (each exchange released at its deadline; SCHED_FIFO and CPU pinning
    /// when permitted), not offline as fast as possible.
    #[arg(long)]
    realtime: bool,
    /// What a wall-clock overrun does: skip (drop the missed releases), extend (shift the
    /// schedule) or abort.
    #[arg(long, default_value = "skip", value_parser = ["skip", "extend", "abort"])]
    overrun: String,
    /// The time series' sample period, s (the figures are integrated at every exchange).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    sample: f64,
    /// Print summary.json to stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// Folder for timeseries.csv and summary.json (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    report: ReportArgs,
}

/// The bench's energy ledger in summary.json, J.
#[derive(Debug, Serialize)]
struct LedgerJson {
    motor_dc_j: f64,
    load_dc_j: f64,
    motor_loss_j: f64,
    load_loss_j: f64,
    friction_loss_j: f64,
    coupling_loss_j: f64,
    stored_delta_j: f64,
    residual_j: f64,
    residual_fraction: f64,
}

/// summary.json of `tractive xil run`.
#[derive(Debug, Serialize)]
struct Summary {
    vehicle: String,
    bench: String,
    cycle: String,
    duration_s: f64,
    clock: &'static str,
    master_step_s: f64,
    exchanges: u64,
    overruns: u64,
    overrun_policy: Option<&'static str>,
    skipped_releases: u64,
    jitter_mean_s: Option<f64>,
    jitter_p99_s: Option<f64>,
    jitter_max_s: Option<f64>,
    jitter_histogram_10us: Vec<u64>,
    exchange_time_mean_s: f64,
    exchange_time_p99_s: f64,
    exchange_time_max_s: f64,
    wall_s: f64,
    realtime_warnings: Vec<String>,
    torque_scale: f64,
    speed_scale: f64,
    speed_rms_error_kmh: f64,
    speed_max_error_kmh: f64,
    distance_km: f64,
    bench_energy_wh: f64,
    bench_air_gap_wh: f64,
    bench_load_dc_wh: f64,
    bench_micro_step_s: f64,
    bench_saturated_micro_steps: u64,
    bench_ledger: LedgerJson,
    bench_plant_audit_residual_fraction: f64,
    upscaled_wh_per_km: f64,
    upscaled_battery_wh: f64,
    upscaled_shaft_wh: f64,
    upscale_efficiency_offset: f64,
    upscale_converter_efficiency: f64,
    upscale_capped_samples: u64,
    vehicle_model_wh_per_km: f64,
    tractive_quasi_static_wh_per_km: f64,
    document_bench_wh_per_km: f64,
    document_claimed_wh_per_km: f64,
}

/// Runs the command.
pub fn run(a: RunArgs) -> Result<(), CliError> {
    // Everything is read and checked before anything runs or is written.
    let vehicle = Vehicle::load(&a.vehicle).map_err(input)?;
    let bench = XilBench::load(&a.bench).map_err(input)?;
    let cycle = DriveCycle::load(&a.cycle).map_err(input)?;
    let clock = if a.realtime {
        let overrun = match a.overrun.as_str() {
            "extend" => OverrunPolicy::Extend,
            "abort" => OverrunPolicy::Abort,
            _ => OverrunPolicy::Skip,
        };
        Clock::WallClock(WallClockOptions { overrun, ..WallClockOptions::default() })
    } else {
        Clock::Offline
    };
    let opts = ClosedLoopOptions::new(a.master_step, clock, a.sample).map_err(|e| {
        let f = if e.to_string().contains("sample") { "sample" } else { "master-step" };
        CliError::Input(format!("--{f}: {e}"))
    })?;
    let k = ScaleFactors::new(&vehicle_rating(&vehicle), &bench.rating);
    let (torque_scale, speed_scale) = (k.torque_scale, k.speed_scale);
    let mut specs: Vec<Spec> = a.out.iter().map(|d| Spec::folder("--out", d, &RUN_FOLDER)).collect();
    let slots = a.report.plan(&mut specs);
    let mut outs = Outputs::check(&specs)?;
    let qs = run_quasi_static(&vehicle, &cycle, &RunOptions::default())
        .map_err(|e| CliError::Other(e.to_string()))?;
    let r = run_closed_loop(&vehicle, &bench, &cycle, torque_scale, speed_scale, &opts, &mut ()).map_err(
        |e| match e {
            ClosedLoopError::Param(p) => CliError::Input(p.to_string()),
            other => CliError::Other(other.to_string()),
        },
    )?;
    let s = summary(&vehicle, &bench, &cycle, &r, qs.summary.battery_net_wh_per_km);
    let json = serde_json::to_string_pretty(&s).map_err(|e| CliError::Other(e.to_string()))?;
    if a.out.is_some() {
        write(&outs.path(0)?, &r, &json)?;
    }
    let mut lines = Vec::new();
    if a.report.wants_series() {
        let figures = figures(&r, &s)?;
        lines = emit_report(&a.report, &mut outs, &slots, &s, figures)?;
    }
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
    } else {
        print(&s)?;
        if let Some(dir) = &a.out {
            outln!("\nwrote {}", dir.display())?;
        }
        for l in lines {
            outln!("{l}")?;
        }
    }
    Ok(())
}

fn summary(v: &Vehicle, b: &XilBench, c: &DriveCycle, r: &ClosedLoopRun, qs_wh_per_km: f64) -> Summary {
    let rep = &r.report;
    let l = &r.ledger;
    let f = &r.figures;
    Summary {
        vehicle: v.name.clone(),
        bench: b.name.clone(),
        cycle: c.name().to_owned(),
        duration_s: c.duration_s(),
        clock: if rep.wall_clock { "wall-clock" } else { "offline" },
        master_step_s: rep.step_s,
        exchanges: rep.exchanges,
        overruns: rep.overrun.overruns,
        overrun_policy: rep.wall_clock.then(|| rep.overrun.policy.name()),
        skipped_releases: rep.overrun.skipped_releases,
        jitter_mean_s: rep.jitter.map(|j| j.mean_s),
        jitter_p99_s: rep.jitter.map(|j| j.p99_s),
        jitter_max_s: rep.jitter.map(|j| j.max_s),
        jitter_histogram_10us: rep.jitter_histogram_10us.clone(),
        exchange_time_mean_s: rep.exchange_time.mean_s,
        exchange_time_p99_s: rep.exchange_time.p99_s,
        exchange_time_max_s: rep.exchange_time.max_s,
        wall_s: rep.wall_s,
        realtime_warnings: rep.warnings.clone(),
        torque_scale: r.scale.torque_scale,
        speed_scale: r.scale.speed_scale,
        speed_rms_error_kmh: 3.6 * f.speed_rms_error_mps,
        speed_max_error_kmh: 3.6 * f.speed_max_error_mps,
        distance_km: f.distance_m / 1000.0,
        bench_energy_wh: r.bench_energy_wh(),
        bench_air_gap_wh: r.bench_energy.motor_air_gap_j / 3600.0,
        bench_load_dc_wh: r.bench_energy.load_dc_j / 3600.0,
        bench_micro_step_s: r.bench_micro_step_s,
        bench_saturated_micro_steps: r.saturated_micro_steps,
        bench_ledger: LedgerJson {
            motor_dc_j: l.motor_dc_j,
            load_dc_j: l.load_dc_j,
            motor_loss_j: l.motor_loss_j,
            load_loss_j: l.load_loss_j,
            friction_loss_j: l.friction_loss_j,
            coupling_loss_j: l.coupling_loss_j,
            stored_delta_j: l.kinetic_delta_j + l.spring_delta_j + l.magnetic_delta_j,
            residual_j: l.residual_j,
            residual_fraction: l.residual_fraction,
        },
        bench_plant_audit_residual_fraction: r.plant_audit_residual_fraction,
        upscaled_wh_per_km: r.upscaled_wh_per_km(),
        upscaled_battery_wh: f.upscaled.battery_j / 3600.0,
        upscaled_shaft_wh: f.upscaled.shaft_j / 3600.0,
        upscale_efficiency_offset: EFFICIENCY_OFFSET,
        upscale_converter_efficiency: CONVERTER_EFFICIENCY,
        upscale_capped_samples: f.upscaled.capped_samples,
        vehicle_model_wh_per_km: r.vehicle_model_wh_per_km(),
        tractive_quasi_static_wh_per_km: qs_wh_per_km,
        document_bench_wh_per_km: DOCUMENT_BENCH_WH_PER_KM,
        document_claimed_wh_per_km: DOCUMENT_CLAIMED_WH_PER_KM,
    }
}

/// Writes the run folder's files into `dir` (its staging, [`Outputs`]).
fn write(dir: &Path, r: &ClosedLoopRun, json: &str) -> Result<(), CliError> {
    let other = |e: output::WriteError| CliError::Other(e.to_string());
    let cols: Vec<Vec<f64>> =
        (0..r.columns.len()).map(|k| r.rows.iter().map(|row| row[k]).collect()).collect();
    let named: Vec<(&str, &[f64])> =
        r.columns.iter().zip(&cols).map(|((n, _), c)| (*n, c.as_slice())).collect();
    output::write_atomically(&dir.join("timeseries.csv"), |w| output::csv::write_columns_csv(&named, w))
        .map_err(other)?;
    output::write_atomically(&dir.join("summary.json"), |w| {
        use std::io::Write;
        writeln!(w, "{json}").map_err(|e| e.to_string())
    })
    .map_err(other)
}

fn column(r: &ClosedLoopRun, name: &str) -> Result<Vec<f64>, CliError> {
    let k = r
        .columns
        .iter()
        .position(|(n, _)| *n == name)
        .ok_or_else(|| CliError::Other(format!("the time series has no column `{name}`")))?;
    Ok(r.rows.iter().map(|row| row[k]).collect())
}

/// Speed following, torques on both scales, the bench's electrical energy, the jitter histogram.
fn figures<'a>(r: &ClosedLoopRun, s: &Summary) -> Result<Vec<Figure<'a>>, CliError> {
    let t = column(r, "time_s")?;
    let time = || Axis::new("time", "s");
    let kmh = |c: &str| -> Result<Vec<f64>, CliError> { Ok(column(r, c)?.iter().map(|v| 3.6 * v).collect()) };
    let mnm = |c: &str| -> Result<Vec<f64>, CliError> { Ok(column(r, c)?.iter().map(|v| 1e3 * v).collect()) };
    let speed = Figure::new(
        "xil_speed",
        "Speed: cycle and vehicle model (closed loop)",
        time(),
        Axis::new("speed", "km/h"),
    )
    .with(Series::line("cycle", t.clone(), kmh("speed_ref_mps")?).as_reference())
    .with(Series::line("vehicle", t.clone(), kmh("speed_mps")?));
    let bench_speed = Figure::new(
        "xil_bench_speed",
        "Bench speed: load machine's reference and the motor under test",
        time(),
        Axis::new("speed", "rad/s"),
    )
    .with(
        Series::line("reference (k_ω·N/r_w·v)", t.clone(), column(r, "bench_speed_reference_radps")?)
            .as_reference(),
    )
    .with(Series::line("motor under test", t.clone(), column(r, "bench_motor_speed_radps")?));
    let ev_torque =
        Figure::new("xil_torque_vehicle", "Torque, vehicle scale", time(), Axis::new("torque", "N·m"))
            .with(Series::line("VCU request", t.clone(), column(r, "torque_request_nm")?).as_reference())
            .with(Series::line("bench, scaled up (fed back)", t.clone(), column(r, "motor_torque_nm")?));
    let bench_torque =
        Figure::new("xil_torque_bench", "Torque, bench scale", time(), Axis::new("torque", "mN·m"))
            .with(Series::line("request k_τ·τ", t.clone(), mnm("bench_torque_request_nm")?).as_reference())
            .with(Series::line("estimate eq. 7", t.clone(), mnm("bench_torque_estimate_nm")?))
            .with(Series::line("fed back (estimate − friction)", t.clone(), mnm("bench_torque_feedback_nm")?))
            .with(Series::line("load machine", t.clone(), mnm("bench_load_torque_nm")?));
    let energy = Figure::new(
        "xil_bench_energy",
        "Bench electrical energy: DC into the motor under test's inverter",
        time(),
        Axis::new("energy", "J"),
    )
    .with(Series::line("DC bus (motor under test)", t.clone(), column(r, "bench_dc_energy_j")?));
    let mut figs = vec![speed, bench_speed, ev_torque, bench_torque, energy];
    if !s.jitter_histogram_10us.is_empty() {
        let x: Vec<f64> = (0..s.jitter_histogram_10us.len()).map(|k| 10.0 * k as f64).collect();
        let y: Vec<f64> = s.jitter_histogram_10us.iter().map(|&n| n as f64).collect();
        figs.push(
            Figure::new(
                "xil_jitter",
                "Release jitter (wall clock), 10 µs bins",
                Axis::new("jitter", "µs"),
                Axis::new("exchanges", "1"),
            )
            .with(Series::line("exchanges per bin", x, y)),
        );
    }
    Ok(figs)
}

fn summary_rows(s: &Summary) -> Vec<(String, String)> {
    let opt = |x: Option<f64>| x.map_or("—".to_owned(), |v| format!("{:.1}", 1e6 * v));
    vec![
        ("master step s".into(), format!("{:e} ({})", s.master_step_s, s.clock)),
        ("exchanges / overruns".into(), format!("{} / {}", s.exchanges, s.overruns)),
        (
            "jitter mean / p99 / max µs".into(),
            format!("{} / {} / {}", opt(s.jitter_mean_s), opt(s.jitter_p99_s), opt(s.jitter_max_s)),
        ),
        (
            "exchange time mean / p99 µs".into(),
            format!("{:.2} / {:.2}", 1e6 * s.exchange_time_mean_s, 1e6 * s.exchange_time_p99_s),
        ),
        ("scale factors k_τ / k_ω".into(), format!("{:.4e} / {:.4}", s.torque_scale, s.speed_scale)),
        (
            "speed error RMS / max km/h".into(),
            format!("{:.3} / {:.3}", s.speed_rms_error_kmh, s.speed_max_error_kmh),
        ),
        ("bench DC energy (motor under test) Wh".into(), format!("{:.4}", s.bench_energy_wh)),
        ("bench ledger residual".into(), format!("{:.2e}", s.bench_ledger.residual_fraction)),
        ("upscaled Wh/km (bench map + 15 points, 95 %)".into(), format!("{:.1}", s.upscaled_wh_per_km)),
        ("vehicle model in the loop Wh/km".into(), format!("{:.1}", s.vehicle_model_wh_per_km)),
        ("tractive quasi-static Wh/km".into(), format!("{:.1}", s.tractive_quasi_static_wh_per_km)),
        (
            "004: bench / claimed Wh/km".into(),
            format!("{:.0} / {:.0}", s.document_bench_wh_per_km, s.document_claimed_wh_per_km),
        ),
    ]
}

fn emit_report(
    args: &ReportArgs,
    outs: &mut Outputs,
    slots: &super::report_args::ReportSlots,
    s: &Summary,
    figures: Vec<Figure<'_>>,
) -> Result<Vec<String>, CliError> {
    let err = |e: tractive_report::ReportError| CliError::Other(e.to_string());
    let mut lines = Vec::new();
    if let (Some(dir), Some(slot)) = (&args.plot, slots.plot) {
        let written = write_plot_files(&outs.path(slot)?, &figures, &[]).map_err(err)?;
        lines.push(format!("wrote {} plot files to {}", written.len(), dir.display()));
    }
    if let (Some(path), Some(slot)) = (&args.report, slots.report) {
        let mut table = Table::new(&["figure", "value"]);
        for (k, v) in summary_rows(s) {
            table = table.row(vec![k, v]);
        }
        let mut plots = Section::new("plots", "Plots");
        for f in figures {
            plots = plots.with(Block::Figure(f));
        }
        let title = format!("{} on {}: closed loop, {}", s.vehicle, s.bench, s.cycle);
        let report = Report::new(title, "tractive xil run")
            .with(Section::new("summary", "Summary").with(Block::Table(table)))
            .with(plots);
        write_html(&report.to_html().map_err(err)?, &outs.path(slot)?).map_err(err)?;
        lines.push(format!("wrote report {}", path.display()));
    }
    Ok(lines)
}

fn print(s: &Summary) -> Result<(), CliError> {
    outln!("{} on {}, {} ({:.0} s), closed loop", s.vehicle, s.bench, s.cycle, s.duration_s)?;
    let rows: Vec<Vec<String>> = summary_rows(s).into_iter().map(|(k, v)| vec![k, v]).collect();
    out!("{}", render(&["", "value"], &rows))?;
    if !s.realtime_warnings.is_empty() {
        for w in &s.realtime_warnings {
            outln!("warning: {w}")?;
        }
    }
    if s.bench_saturated_micro_steps > 0 {
        outln!(
            "warning: a bench machine sat at its current limit for {} micro-steps (its torque was saturated)",
            s.bench_saturated_micro_steps
        )?;
    }
    if s.upscale_capped_samples > 0 {
        outln!("warning: the offset map was capped at 0.99 in {} samples", s.upscale_capped_samples)?;
    }
    Ok(())
}
