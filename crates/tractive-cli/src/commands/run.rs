//! `tractive run`: one vehicle over one drive cycle, quasi-statically.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tractive::cycle::{DriveCycle, GradeProfile};
use tractive::output;
use tractive::plant::PlantError;
use tractive::sim::{Recorder, RunOptions, Solver, StepRecord, Summary, TimeSeries};
use tractive::vehicle::Vehicle;

use crate::outputs::{Outputs, RUN_FOLDER, Spec};
use crate::table::render;
use crate::{CliError, flags};
use crate::{out, outln};

/// The default vehicle of `tractive run`.
pub const DEFAULT_VEHICLE: &str = "bmw-i3";
/// The default cycle of `tractive run`.
pub const DEFAULT_CYCLE: &str = "nedc";

/// Time-series file formats.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// `timeseries.csv`.
    Csv,
    /// `timeseries.parquet`.
    Parquet,
    /// Both.
    Both,
}

/// Integrators of the dynamic mode.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    /// Fixed-step RK4, one step per control step (deterministic; the real-time rig's choice).
    Rk4,
    /// Dormand–Prince 5(4) with error control inside each control step.
    Dopri5,
    /// RODAS4, a stiff (Rosenbrock) solver with error control inside each control step.
    Rodas4,
}

impl SolverArg {
    /// The library's solver at relative tolerance `rtol` (`--rtol`; default
    /// [`flags::DEFAULT_RTOL`]), checked: a tolerance in range, and none given to RK4.
    pub fn solver(self, rtol: Option<f64>) -> Result<Solver, CliError> {
        let tol = rtol.unwrap_or(flags::DEFAULT_RTOL);
        let s = match self {
            SolverArg::Rk4 => Solver::Rk4,
            SolverArg::Dopri5 => Solver::Dopri5 { rtol: tol },
            SolverArg::Rodas4 => Solver::Rodas4 { rtol: tol },
        };
        flags::solver(s, rtol.is_some())
    }
}

/// Simulation modes.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    /// Backward: the cycle prescribes the speed; fast, for energy studies.
    QuasiStatic,
    /// Forward: a driver follows the cycle; currents, duties and limits integrate in time.
    Dynamic,
}

/// What selects the vehicle and the cycle, shared by `run` and `compare`.
#[derive(Args, Clone)]
pub struct CaseArgs {
    /// Vehicle preset name (see `tractive vehicles`) or vehicle TOML file.
    #[arg(long, default_value = DEFAULT_VEHICLE)]
    pub vehicle: String,
    /// Built-in cycle name (see `tractive cycles`) or cycle CSV file.
    #[arg(long, default_value = DEFAULT_CYCLE)]
    pub cycle: String,
    /// Multiply the cycle's speeds by this factor (e.g. 0.3333 as in document 002).
    #[arg(long, allow_negative_numbers = true)]
    pub scale: Option<f64>,
    /// Drive the cycle this many times back to back.
    #[arg(long, allow_negative_numbers = true)]
    pub repeat: Option<usize>,
    /// Distance-indexed grade profile CSV (distance_m|distance_km and grade_pct|grade_rad|elevation_m).
    #[arg(long)]
    pub grade: Option<PathBuf>,
    /// Initial state of charge, 0–1 (default: the vehicle file's).
    #[arg(long, allow_negative_numbers = true)]
    pub soc0: Option<f64>,
}

impl CaseArgs {
    /// Loads and checks the vehicle and the cycle.
    pub fn load(&self) -> Result<(Vehicle, DriveCycle), CliError> {
        let vehicle = Vehicle::load(&self.vehicle).map_err(input)?;
        let mut cycle = DriveCycle::load(&self.cycle).map_err(input)?;
        if let Some(f) = self.scale {
            cycle = cycle.scaled(flags::scale(f)?).map_err(|e| flags::cycle_argument("--scale", e))?;
        }
        if let Some(p) = &self.grade {
            cycle = cycle.with_grade_profile(&GradeProfile::from_csv_path(p).map_err(input)?);
        }
        if let Some(n) = self.repeat {
            cycle = cycle.repeated(n).map_err(|e| flags::cycle_argument("--repeat", e))?;
        }
        if let Some(s) = self.soc0 {
            vehicle.battery.initial_state(Some(s)).map_err(soc0_error)?;
        }
        Ok((vehicle, cycle))
    }
}

/// Runs the dynamic mode; returns the summary and, if `record`, the time series. `dt_s` is the
/// integration step, capped at the drive's recommended step (`None`: that step).
pub fn run_dynamic(
    vehicle: Vehicle,
    cycle: &DriveCycle,
    soc0: Option<f64>,
    dt_s: Option<f64>,
    sample_s: f64,
    solver: Solver,
    record: bool,
) -> Result<(Summary, Option<TimeSeries>), CliError> {
    let opts = RunOptions {
        soc0,
        record,
        dt_s,
        sample_s: Some(sample_s),
        solver: Some(solver),
        ..RunOptions::default()
    };
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    let mut progress = Progress { bar: bar.clone(), started: Instant::now(), shown: false, count: 0 };
    let out = tractive::sim::run_dynamic_observed(&vehicle, cycle, &opts, &mut progress);
    bar.finish_and_clear();
    let out = out.map_err(|e| match e {
        PlantError::Param(_) | PlantError::BadStep { .. } | PlantError::NonFiniteInput { .. } => input(e),
        other => CliError::Other(format!("the dynamic run stopped: {other}")),
    })?;
    Ok((out.summary, out.series))
}

/// Arguments of `tractive run`.
#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Quasi-static (backward) or dynamic (forward, causal).
    #[arg(long, value_enum, ignore_case = true, default_value = "quasi-static")]
    mode: Mode,
    /// Folder for the time series and summary.json (created if missing; files written atomically).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Time-series format(s) written to --out.
    #[arg(long, value_enum, ignore_case = true, default_value = "both")]
    format: Format,
    /// Time step, s: quasi-static — resample the cycle to it (refused if that changes the
    /// cycle's distance by more than 1 %, a warning above 0.1 %); dynamic — the integration step,
    /// 1e-7 to 1 (default and upper bound: what the drive's windings allow, 10 ms for a map
    /// machine).
    #[arg(long, allow_negative_numbers = true)]
    dt: Option<f64>,
    /// Dynamic mode: record every this many seconds, 0 to 3600 (default: every cycle sample's
    /// spacing, 1 s; 0: every step).
    #[arg(long, allow_negative_numbers = true)]
    sample: Option<f64>,
    /// Dynamic mode: the integrator.
    #[arg(long, value_enum, ignore_case = true, default_value = "rk4")]
    solver: SolverArg,
    /// Dynamic mode, --solver dopri5 or rodas4: relative tolerance, 1e-12 to 1e-2 (default 1e-6).
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Skip the range estimate (repeating the cycle down to the SOC floor).
    #[arg(long)]
    no_range: bool,
    /// Print summary.json to stdout instead of the table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    report: super::report_args::ReportArgs,
}

/// Shows a progress bar only once a run has taken longer than a second.
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    shown: bool,
    count: u64,
}

impl Recorder for Progress {
    fn record(&mut self, _step: &StepRecord) {
        self.count += 1;
        if self.count.is_multiple_of(4096) {
            if !self.shown && self.started.elapsed() > Duration::from_secs(1) {
                self.bar.set_draw_target(ProgressDrawTarget::stderr());
                self.shown = true;
            }
            self.bar.set_position(self.count);
        }
    }
}

/// `--soc0` outside the vehicle's SOC window, named after the flag.
fn soc0_error(e: tractive::params::ParamError) -> CliError {
    flags::param("--soc0", e, "the vehicle's battery.soc_min to battery.soc_max")
}

/// A bad-input error.
pub fn input<E: std::fmt::Display>(e: E) -> CliError {
    CliError::Input(e.to_string())
}

/// Runs the command.
pub fn run(a: RunArgs) -> Result<(), CliError> {
    // Everything is read and checked before anything runs or is written.
    let (vehicle, mut cycle) = a.case.load()?;
    let solver = match a.mode {
        Mode::Dynamic => {
            flags::dynamic(a.dt, a.sample)?;
            Some(a.solver.solver(a.rtol)?)
        }
        Mode::QuasiStatic => {
            for (flag, given) in [("--sample", a.sample.is_some()), ("--rtol", a.rtol.is_some())] {
                if given {
                    return Err(CliError::Input(format!("{flag} applies to --mode dynamic only")));
                }
            }
            if let Some(dt) = a.dt {
                cycle = flags::resample(&cycle, dt)?;
            }
            None
        }
    };
    let mut specs = Vec::new();
    let out_slot = a.out.as_deref().map(|d| {
        specs.push(Spec::folder("--out", d, &RUN_FOLDER));
        specs.len() - 1
    });
    let report_slots = a.report.plan(&mut specs);
    let mut outs = Outputs::check(&specs)?;
    let record = a.out.is_some() || a.report.wants_series();
    let (summary, series) = match solver {
        Some(solver) => run_dynamic(
            vehicle.clone(),
            &cycle,
            a.case.soc0,
            a.dt,
            a.sample.unwrap_or(tractive::sim::DEFAULT_SAMPLE_S),
            solver,
            record,
        )?,
        None => run_quasi_static(vehicle.clone(), &cycle, a.case.soc0, !a.no_range, record)?,
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| CliError::Other(e.to_string()))?;
    if let (Some(slot), Some(ts)) = (out_slot, &series) {
        write_outputs(&outs.path(slot)?, a.format, ts, &json)?;
    }
    let notes = a.report.emit(&summary, series.as_ref(), &vehicle, &cycle, &mut outs, &report_slots)?;
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
        for n in &notes {
            crate::print::note(n);
        }
    } else {
        print_summary(&summary, &vehicle)?;
        if let Some(dir) = &a.out {
            outln!("\nwrote {}", dir.display())?;
        }
        for n in &notes {
            outln!("{n}")?;
        }
    }
    Ok(())
}

/// Runs the quasi-static mode; returns the summary and, if `record`, the time series.
pub fn run_quasi_static(
    vehicle: Vehicle,
    cycle: &DriveCycle,
    soc0: Option<f64>,
    range: bool,
    record: bool,
) -> Result<(Summary, Option<TimeSeries>), CliError> {
    let bar = ProgressBar::with_draw_target(Some(cycle.len() as u64), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} simulating {pos}/{len} steps {wide_bar} {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut progress = Progress { bar: bar.clone(), started: Instant::now(), shown: false, count: 0 };
    let opts = RunOptions { soc0, record, range, ..RunOptions::default() };
    let out = tractive::sim::run_quasi_static_observed(&vehicle, cycle, &opts, &mut progress)
        .map_err(soc0_error)?;
    bar.finish_and_clear();
    Ok((out.summary, out.series))
}

/// Writes the time series and `summary.json` into `dir` (a run folder's staging, [`Outputs`]).
pub fn write_outputs(
    dir: &std::path::Path,
    format: Format,
    ts: &TimeSeries,
    json: &str,
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::Other(format!("{}: {e}", dir.display())))?;
    let other = |e: output::WriteError| CliError::Other(e.to_string());
    if format != Format::Parquet {
        output::csv::write_csv_file(ts, &dir.join("timeseries.csv")).map_err(other)?;
    }
    if format != Format::Csv {
        output::parquet::write_parquet_file(ts, Some(json), &dir.join("timeseries.parquet"))
            .map_err(other)?;
    }
    output::write_atomically(&dir.join("summary.json"), |w| {
        use std::io::Write;
        writeln!(w, "{json}").map_err(|e| e.to_string())
    })
    .map_err(other)
}

/// Prints a summary as a table.
pub fn print_summary(s: &Summary, v: &Vehicle) -> Result<(), CliError> {
    outln!("{} on {} ({})", s.vehicle, s.cycle, s.mode.replace('_', "-"))?;
    let f = |x: f64, d: usize| format!("{x:.d$}");
    let mut rows = vec![
        vec!["distance".into(), f(s.distance_km, 3), "km".into()],
        vec!["duration".into(), f(s.duration_s, 0), "s".into()],
        vec!["battery energy, net".into(), f(s.battery_net_wh_per_km, 1), "Wh/km".into()],
        vec!["battery discharge".into(), f(s.battery_discharge_kwh, 3), "kWh".into()],
        vec!["battery regen recovered".into(), f(s.battery_regen_kwh, 3), "kWh".into()],
        vec!["battery net".into(), f(s.battery_net_kwh, 3), "kWh".into()],
        vec!["wheel work, tractive".into(), f(s.wheel_positive_kwh, 3), "kWh".into()],
        vec!["wheel work, braking".into(), f(s.wheel_braking_kwh, 3), "kWh".into()],
    ];
    for (k, val) in &s.losses_kwh {
        rows.push(vec![format!("loss: {}", k.replace('_', " ")), f(*val, 3), "kWh".into()]);
    }
    rows.extend([
        vec!["SOC start → end".into(), format!("{:.4} → {:.4}", s.soc_initial, s.soc_final), "".into()],
        vec![
            "range to SOC floor".into(),
            s.range_km.map_or("—".into(), |r| f(r, 1)),
            format!("km (SOC floor {:.2})", v.battery.soc_min()),
        ],
        vec![
            "trace miss".into(),
            format!("{:.0} s, max {:.2}", s.trace_miss_s, s.trace_miss_max_mps),
            "m/s".into(),
        ],
        vec!["peak battery current".into(), f(s.peak_discharge_current_a, 1), "A".into()],
        vec!["peak battery power".into(), f(s.peak_discharge_power_kw, 2), "kW".into()],
        vec![
            "energy audit residual".into(),
            format!("{:.2e}", s.audit_residual_fraction),
            "of battery energy".into(),
        ],
    ]);
    if let (Some(rms), Some(rev)) = (s.speed_rms_error_mps, s.pedal_reversals_per_min) {
        rows.push(vec!["speed error, RMS".into(), f(rms, 3), "m/s".into()]);
        rows.push(vec!["pedal reversals".into(), f(rev, 2), "per min".into()]);
    }
    out!("{}", render(&["quantity", "value", "unit"], &rows))?;
    if s.battery_limited_s > 0.0 {
        outln!("note: the battery limited power for {:.0} s", s.battery_limited_s)?;
    }
    if let Some(t) = s.soc_min_reached_s {
        outln!("note: SOC reached its floor at {t:.0} s")?;
    }
    Ok(())
}
