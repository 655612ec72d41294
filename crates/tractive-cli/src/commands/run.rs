//! `tractive run`: one vehicle over one drive cycle, quasi-statically.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tractive::cycle::{DriveCycle, GradeProfile};
use tractive::output;
use tractive::output::{SeriesWriter, StreamTargets};
use tractive::plant::PlantError;
use tractive::sim::{
    DYNAMIC_SIGNALS, RangeLap, RangeObserver, Recorder, RunOptions, SIGNALS, Solver, StepRecord, Summary,
};
use tractive::vehicle::Vehicle;
use tractive_report::DisplayRecorder;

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
    /// Exponential midpoint: the windings' R-L decay exact, the rest by the midpoint rule; one
    /// step per control step at half RK4's cost, no step limit from the windings.
    ExpMidpoint,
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
            SolverArg::ExpMidpoint => Solver::ExpMidpoint,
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

/// Runs the dynamic mode (`opts`: SOC, step — capped at the drive's recommended step —,
/// sampling, solver); returns the summary. Every row also goes to `sink` (the streamed files)
/// and `display` (the bounded recording for plots and a report).
pub fn run_dynamic(
    vehicle: Vehicle,
    cycle: &DriveCycle,
    opts: &RunOptions,
    sink: Option<&mut SeriesWriter>,
    display: Option<&mut DisplayRecorder>,
) -> Result<Summary, CliError> {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    let progress = Progress::new(bar, format!("{} on {}, dynamic", vehicle.name, cycle.name()), cycle);
    let mut observers = Observers { progress, sink, display };
    let out = tractive::sim::run_dynamic_observed(&vehicle, cycle, opts, &mut observers);
    observers.progress.finish();
    let out = out.map_err(|e| match e {
        PlantError::Param(_) | PlantError::BadStep { .. } | PlantError::NonFiniteInput { .. } => input(e),
        other => CliError::Other(format!("the dynamic run stopped: {other}")),
    })?;
    checked(out.summary)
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
    /// Dynamic mode: the integrator (default: the vehicle file's `[dynamic] solver`, else rk4).
    #[arg(long, value_enum, ignore_case = true)]
    solver: Option<SolverArg>,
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

/// Shows a progress bar only once a run has taken longer than a second, on a terminal; when
/// stderr is not a terminal (a log, CI), one line once the run has taken [`QUIET_NOTICE`] (or
/// [`NOTICE_AFTER_VAR`]) and one
/// when it ends, so a long run is never silent.
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    shown: bool,
    count: u64,
    /// What runs, for the non-terminal lines (`muev on udds, dynamic`).
    what: String,
    terminal: bool,
    announced: bool,
    /// How long before a non-terminal stderr hears of the run.
    notice_after: Duration,
}

/// How long a run goes before a non-terminal stderr hears of it, unless the environment's
/// [`NOTICE_AFTER_VAR`] says otherwise.
pub const QUIET_NOTICE: Duration = Duration::from_secs(5);

/// The environment variable that sets [`QUIET_NOTICE`] in seconds (`0`: every run says when it
/// starts and ends, for a log that wants them all).
pub const NOTICE_AFTER_VAR: &str = "TRACTIVE_NOTICE_AFTER_S";

/// [`QUIET_NOTICE`], or the environment's [`NOTICE_AFTER_VAR`] if it is a number of seconds
/// ≥ 0; another value is said on stderr and the default kept.
fn notice_after() -> Duration {
    let Some(text) = std::env::var_os(NOTICE_AFTER_VAR) else { return QUIET_NOTICE };
    match text
        .to_str()
        .and_then(|t| t.trim().parse::<f64>().ok())
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
    {
        Some(d) => d,
        None => {
            crate::print::note(&format!(
                "tractive: {NOTICE_AFTER_VAR}={} is not a number of seconds ≥ 0; using {} s",
                text.to_string_lossy(),
                QUIET_NOTICE.as_secs()
            ));
            QUIET_NOTICE
        }
    }
}

impl Progress {
    /// A progress report for `what` over `cycle`, drawn on `bar` once due; a signal's last line
    /// says where it got to (`position`).
    pub fn new(bar: ProgressBar, what: String, cycle: &DriveCycle) -> Self {
        use std::io::IsTerminal;
        let t = cycle.time_s();
        crate::position::start(&what, t[0], t[t.len() - 1]);
        Self {
            bar,
            started: Instant::now(),
            shown: false,
            count: 0,
            what,
            terminal: std::io::stderr().is_terminal(),
            announced: false,
            notice_after: notice_after(),
        }
    }

    /// Called now and then: shows the bar (terminal) or the start line (not a terminal) once due.
    fn tick(&mut self) {
        let elapsed = self.started.elapsed();
        if self.terminal {
            if !self.shown && elapsed > Duration::from_secs(1) {
                self.bar.set_draw_target(ProgressDrawTarget::stderr());
                self.shown = true;
            }
        } else if !self.announced && elapsed >= self.notice_after {
            let message = self.bar.message();
            let at = if message.is_empty() { String::new() } else { format!(" ({message})") };
            crate::print::note(&format!(
                "tractive: {} still running after {:.0} s{at}",
                self.what,
                elapsed.as_secs_f64()
            ));
            self.announced = true;
        }
    }

    /// Clears the bar; says how long it took if the start was announced.
    pub fn finish(&mut self) {
        crate::position::finish();
        self.bar.finish_and_clear();
        if self.announced {
            crate::print::note(&format!(
                "tractive: {} finished in {:.1} s",
                self.what,
                self.started.elapsed().as_secs_f64()
            ));
        }
    }
}

impl Recorder for Progress {
    fn record(&mut self, step: &StepRecord) {
        crate::position::at(step.time_s);
        self.count += 1;
        if self.count.is_multiple_of(4096) {
            self.tick();
            self.bar.set_position(self.count);
        }
    }
}

impl RangeObserver for Progress {
    fn lap(&mut self, lap: &RangeLap) {
        crate::position::range_lap(lap.lap + 1);
        self.bar.set_message(format!(
            "range estimate: lap {}, SOC {:.4} (floor {:.2}), about {:.0} laps left",
            lap.lap, lap.soc, lap.soc_floor, lap.laps_left
        ));
        self.tick();
    }
}

/// What a run reports each row to: the progress, the streamed time series if `--out`, the
/// bounded recording if `--plot` or `--report`.
struct Observers<'a> {
    progress: Progress,
    sink: Option<&'a mut SeriesWriter>,
    display: Option<&'a mut DisplayRecorder>,
}

impl Recorder for Observers<'_> {
    fn record(&mut self, step: &StepRecord) {
        if let Some(s) = self.sink.as_deref_mut() {
            s.record(step);
        }
        if let Some(d) = self.display.as_deref_mut() {
            d.record(step);
        }
        self.progress.record(step);
    }
}

impl RangeObserver for Observers<'_> {
    fn lap(&mut self, lap: &RangeLap) {
        self.progress.lap(lap);
    }
}

/// The streamed time series of a run into `dir` (a run folder's staging), in `format`.
pub fn series_writer(dir: &std::path::Path, format: Format, dynamic: bool) -> Result<SeriesWriter, CliError> {
    let signals: Vec<&'static tractive::sim::Signal> =
        if dynamic { SIGNALS.iter().chain(DYNAMIC_SIGNALS).collect() } else { SIGNALS.iter().collect() };
    let targets = StreamTargets {
        csv: (format != Format::Parquet).then(|| dir.join("timeseries.csv")),
        parquet: (format != Format::Csv).then(|| dir.join("timeseries.parquet")),
    };
    SeriesWriter::create(&signals, &targets).map_err(|e| CliError::Other(e.to_string()))
}

/// Finishes a streamed time series (the summary into its Parquet metadata) and writes
/// `summary.json` beside it.
pub fn finish_outputs(dir: &std::path::Path, sink: SeriesWriter, json: &str) -> Result<(), CliError> {
    let other = |e: output::WriteError| CliError::Other(e.to_string());
    sink.finish(Some(json)).map_err(other)?;
    output::write_atomically(&dir.join("summary.json"), |w| {
        use std::io::Write;
        writeln!(w, "{json}").map_err(|e| e.to_string())
    })
    .map_err(other)
}

/// A finished run checked: impossible figures (SOC outside [0, 1], an audit that does not
/// close) are an error naming them (exit 2: they come from the input); an empty battery is said
/// on stderr.
pub fn checked(summary: Summary) -> Result<Summary, CliError> {
    summary.check().map_err(|e| CliError::Input(format!("{} on {}: {e}", summary.vehicle, summary.cycle)))?;
    if let Some(t) = summary.battery_empty_at_s {
        crate::print::note(&format!(
            "note: {} ({}) ran its battery empty at {t:.1} s, after {:.3} km of the cycle's {:.3}; \
             the run stopped there",
            summary.vehicle,
            summary.mode.replace('_', "-"),
            summary.distance_km,
            summary.cycle_distance_km
        ));
    }
    if let (Some(t), Some(limit)) = (summary.battery_cutoff_at_s, summary.battery_cutoff) {
        crate::print::note(&format!(
            "note: {} ({}) reached its battery's cut-off at {t:.1} s (SOC {:.3}, after {:.3} km of the \
             cycle's {:.3}): at its {} the pack could no longer carry the vehicle; the run stopped there",
            summary.vehicle,
            summary.mode.replace('_', "-"),
            summary.soc_final,
            summary.distance_km,
            summary.cycle_distance_km,
            cutoff_words(limit),
        ));
    }
    Ok(summary)
}

/// The words for a `battery_cutoff` value.
fn cutoff_words(limit: &str) -> &'static str {
    match limit {
        "min_voltage" => "voltage floor (min_voltage_v)",
        "max_power" => "power peak (terminal voltage at half the open-circuit voltage)",
        "discharge_current" => "discharge current limit",
        _ => "limit",
    }
}

/// The step a dynamic run takes: `dt` (checked by the caller), shortened to what the drive's
/// windings allow (`None`: that step), s — the step [`run_dynamic`] uses, so a table can state it.
pub fn dynamic_step(
    vehicle: &Vehicle,
    soc0: Option<f64>,
    solver: Solver,
    dt: Option<f64>,
) -> Result<f64, CliError> {
    let parts = vehicle.dynamic_parts().map_err(input)?;
    let sim = tractive::sim::Dynamic::new(vehicle.clone(), parts, soc0).map_err(input)?;
    Ok(tractive::sim::dynamic_solver_and_step(&sim, Some(solver), dt).1)
}

/// The dynamic run's solver: `--solver` (with `--rtol`), else the vehicle file's `[dynamic]`
/// solver (`--rtol` then replaces its tolerance, an adaptive one's only), else RK4.
fn resolve_solver(arg: Option<SolverArg>, rtol: Option<f64>, vehicle: &Vehicle) -> Result<Solver, CliError> {
    match (arg, vehicle.dynamic.map(|d| d.solver)) {
        (Some(a), _) => a.solver(rtol),
        (None, Some(file)) => {
            let s = match (file, rtol) {
                (Solver::Dopri5 { .. }, Some(r)) => Solver::Dopri5 { rtol: r },
                (Solver::Rodas4 { .. }, Some(r)) => Solver::Rodas4 { rtol: r },
                (s, _) => s,
            };
            flags::solver(s, rtol.is_some())
        }
        (None, None) => SolverArg::Rk4.solver(rtol),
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
    // From here a signal's line says where the run is (before the first row: at its start).
    let t = cycle.time_s();
    crate::position::start(&format!("{} on {}", vehicle.name, cycle.name()), t[0], t[t.len() - 1]);
    let solver = match a.mode {
        Mode::Dynamic => {
            flags::dynamic(a.dt, a.sample)?;
            Some(resolve_solver(a.solver, a.rtol, &vehicle)?)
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
    // The time series streams into the run folder's staging as the rows arrive, and plots and a
    // report record the rows a display shows (memory does not grow with the run either way).
    let out_dir = out_slot.map(|slot| outs.path(slot)).transpose()?;
    let mut sink = out_dir.as_deref().map(|d| series_writer(d, a.format, solver.is_some())).transpose()?;
    let mut display = a.report.wants_series().then(|| DisplayRecorder::for_run(&cycle, solver.is_some()));
    let step_s = match solver {
        Some(s) => Some(dynamic_step(&vehicle, a.case.soc0, s, a.dt)?),
        None => None,
    };
    let summary = match solver {
        Some(solver) => {
            let opts = RunOptions {
                soc0: a.case.soc0,
                dt_s: a.dt,
                sample_s: Some(a.sample.unwrap_or(tractive::sim::DEFAULT_SAMPLE_S)),
                solver: Some(solver),
                ..RunOptions::default()
            };
            run_dynamic(vehicle.clone(), &cycle, &opts, sink.as_mut(), display.as_mut())?
        }
        None => run_quasi_static(
            vehicle.clone(),
            &cycle,
            a.case.soc0,
            !a.no_range,
            sink.as_mut(),
            display.as_mut(),
        )?,
    };
    let display = display.map(DisplayRecorder::finish);
    let json = serde_json::to_string_pretty(&summary).map_err(|e| CliError::Other(e.to_string()))?;
    if let (Some(dir), Some(sink)) = (&out_dir, sink) {
        finish_outputs(dir, sink, &json)?;
    }
    let notes = a.report.emit(&summary, display.as_ref(), &vehicle, &cycle, &mut outs, &report_slots)?;
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
        for n in &notes {
            crate::print::note(n);
        }
    } else {
        print_summary(&summary, &vehicle, step_s)?;
        if let Some(dir) = &a.out {
            outln!("\nwrote {}", dir.display())?;
        }
        for n in &notes {
            outln!("{n}")?;
        }
    }
    Ok(())
}

/// Runs the quasi-static mode; returns the summary. Every row also goes to `sink` and `display`
/// ([`run_dynamic`]).
pub fn run_quasi_static(
    vehicle: Vehicle,
    cycle: &DriveCycle,
    soc0: Option<f64>,
    range: bool,
    sink: Option<&mut SeriesWriter>,
    display: Option<&mut DisplayRecorder>,
) -> Result<Summary, CliError> {
    let bar = ProgressBar::with_draw_target(Some(cycle.len() as u64), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} simulating {pos}/{len} steps {wide_bar} {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let progress = Progress::new(bar, format!("{} on {}, quasi-static", vehicle.name, cycle.name()), cycle);
    let mut observers = Observers { progress, sink, display };
    let opts = RunOptions { soc0, range, ..RunOptions::default() };
    let out = tractive::sim::run_quasi_static_observed(&vehicle, cycle, &opts, &mut observers);
    observers.progress.finish();
    let out = out.map_err(soc0_error)?;
    checked(out.summary)
}

/// Prints a summary as a table; `step_s` is a dynamic run's integration step.
pub fn print_summary(s: &Summary, v: &Vehicle, step_s: Option<f64>) -> Result<(), CliError> {
    match step_s {
        Some(dt) => {
            outln!("{} on {} ({}, step {:.3} ms)", s.vehicle, s.cycle, s.mode.replace('_', "-"), dt * 1e3)?
        }
        None => outln!("{} on {} ({})", s.vehicle, s.cycle, s.mode.replace('_', "-"))?,
    }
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
            match (s.range_km, s.range_stop) {
                (Some(r), _) => f(r, 1),
                (None, Some("not_depleting")) => "— (SOC does not fall)".into(),
                (None, Some("beyond_lap_limit")) => {
                    format!("— (beyond {} laps)", tractive::sim::range::MAX_REPETITIONS)
                }
                (None, _) => "—".into(),
            },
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
    if let Some(r) = s.range_extrapolated_km.filter(|_| s.range_km.is_none()) {
        outln!("note: range estimated from this run's SOC drop per km: {r:.1} km")?;
    }
    if let Some(t) = s.soc_min_reached_s {
        outln!("note: SOC reached its floor at {t:.0} s")?;
    }
    if let Some(t) = s.battery_empty_at_s {
        outln!("note: the battery was empty at {t:.1} s; the run stopped there")?;
    }
    if let (Some(t), Some(limit)) = (s.battery_cutoff_at_s, s.battery_cutoff) {
        outln!(
            "note: the battery reached its cut-off ({}) at {t:.1} s; the run stopped there",
            cutoff_words(limit)
        )?;
    }
    Ok(())
}
