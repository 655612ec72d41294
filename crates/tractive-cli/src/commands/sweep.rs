//! `tractive sweep`: one vehicle over one cycle with vehicle-file keys varied over a grid or a
//! Latin hypercube, in parallel, one Parquet row per run into a resumable folder
//! (`tractive::sweep`, docs/sweep.md).
//!
//! The folder is the one output that is not replaced whole: it grows part by part, each file
//! written beside its place and renamed into it, so that an interrupted sweep (SIGINT, SIGTERM,
//! a lost node) leaves whole parts and a manifest, and the same command resumes it.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tractive::sim::RunOptions;
use tractive::sweep::{
    Axis, Design, ParquetSink, Shard, SweepError, SweepMode, SweepObserver, SweepOptions, SweepSpec,
    run_sweep_observed,
};

use super::run::{DEFAULT_CYCLE, DEFAULT_VEHICLE, Mode};
use crate::{CliError, flags, outln};

/// Arguments of `tractive sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// Vehicle preset name (see `tractive vehicles`) or vehicle TOML file.
    #[arg(long, default_value = DEFAULT_VEHICLE)]
    vehicle: String,
    /// Built-in cycle name (see `tractive cycles`) or cycle CSV file.
    #[arg(long, default_value = DEFAULT_CYCLE)]
    cycle: String,
    /// A swept vehicle-file key, dotted as the file's errors name it: `key=start:stop:n` (n
    /// evenly spaced values), `key=v1,v2,…` (a list), or `key=start:stop` (a range, with --lhs).
    /// Repeat for more keys: the grid is their full factorial, the first key varying slowest.
    #[arg(long = "set", value_name = "KEY=VALUES", required = true, allow_hyphen_values = true)]
    set: Vec<String>,
    /// A Latin hypercube of this many runs over the --set ranges instead of the grid.
    #[arg(long, allow_negative_numbers = true)]
    lhs: Option<i64>,
    /// The Latin hypercube's random seed (default 0; the same seed gives the same runs).
    #[arg(long, allow_negative_numbers = true)]
    seed: Option<i64>,
    /// Quasi-static (backward) or dynamic (forward, causal).
    #[arg(long, value_enum, ignore_case = true, default_value = "quasi-static")]
    mode: Mode,
    /// Worker threads, 1 to 1024 (default: one per core).
    #[arg(long, allow_negative_numbers = true)]
    threads: Option<i64>,
    /// Take only the runs whose index i ≡ K (mod N), K counted from 0 (a Slurm array task:
    /// `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`).
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    shard: Option<String>,
    /// Runs per Parquet part, the unit of resuming, 1 to 1 000 000 (default 2048 quasi-static,
    /// 16 dynamic).
    #[arg(long, allow_negative_numbers = true)]
    runs_per_part: Option<i64>,
    /// Skip each run's range estimate (repeating the cycle down to the SOC floor; quasi-static).
    #[arg(long)]
    no_range: bool,
    /// The sweep's folder (created if missing; an interrupted sweep's folder resumes).
    #[arg(long)]
    out: PathBuf,
    /// Print the sweep's report as JSON instead of a line of text.
    #[arg(long)]
    json: bool,
}

/// The largest `--threads`.
pub const MAX_THREADS: i64 = 1024;
/// The largest `--runs-per-part`.
pub const MAX_RUNS_PER_PART: i64 = 1_000_000;

/// `flag` = `v` in `[min, max]`, or an error naming the flag.
fn whole(flag: &str, v: i64, min: i64, max: i64) -> Result<i64, CliError> {
    tractive::params::within(flag, v as f64, min as f64, max as f64)
        .map(|_| v)
        .map_err(|e| flags::param(flag, e, ""))
}

/// A library error for people: an axis named after `--set`, a shard after `--shard`; exit 2 for
/// bad input, 1 for the machine.
fn cli_error(e: SweepError) -> CliError {
    match e {
        SweepError::Axis { text, message } => CliError::Input(format!("`--set {text}`: {message}")),
        SweepError::UnknownKey { .. } => CliError::Input(format!("--set: {e}")),
        SweepError::Shard { .. } => CliError::Input(format!("--shard: {e}")),
        SweepError::Folder { .. } => CliError::Input(format!("--out {e}")),
        e if e.is_input() => CliError::Input(e.to_string()),
        e => CliError::Other(e.to_string()),
    }
}

/// The progress bar (a terminal) or a start and an end line (not a terminal).
struct Progress {
    bar: ProgressBar,
    terminal: bool,
    what: String,
}

impl SweepObserver for Progress {
    fn begin(&self, shard_runs: u64, done: u64) {
        self.bar.set_length(shard_runs);
        self.bar.set_position(done);
        self.bar.reset_eta();
        if self.terminal {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        } else {
            let resumed = if done > 0 { format!(", resuming after {done} done") } else { String::new() };
            crate::print::note(&format!("tractive: {} — {shard_runs} runs{resumed}", self.what));
        }
    }

    fn run_done(&self) {
        self.bar.inc(1);
    }
}

/// Runs the command.
pub fn run(a: SweepArgs) -> Result<(), CliError> {
    // Every flag is checked before anything runs or is written.
    let axes = a.set.iter().map(|s| Axis::parse(s)).collect::<Result<Vec<_>, _>>().map_err(cli_error)?;
    let design = match (a.lhs, a.seed) {
        (Some(n), seed) => {
            let n = whole("--lhs", n, 1, tractive::sweep::spec::MAX_LHS_SAMPLES as i64)?;
            let seed = whole("--seed", seed.unwrap_or(0), 0, i64::MAX)?;
            Design::LatinHypercube { samples: n as usize, seed: seed as u64 }
        }
        (None, Some(_)) => return Err(CliError::Input("`--seed` applies to --lhs only".into())),
        (None, None) => Design::Factorial,
    };
    let threads = a.threads.map(|t| whole("--threads", t, 1, MAX_THREADS)).transpose()?;
    let runs_per_part =
        a.runs_per_part.map(|r| whole("--runs-per-part", r, 1, MAX_RUNS_PER_PART)).transpose()?;
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(|m| CliError::Input(format!("--shard {m}")))?
        .unwrap_or_default();
    let mode = match a.mode {
        Mode::QuasiStatic => SweepMode::QuasiStatic,
        Mode::Dynamic => SweepMode::Dynamic,
    };
    if a.out.is_file() {
        return Err(CliError::Input(format!("--out {}: is a file, not a folder", a.out.display())));
    }
    let spec = SweepSpec { vehicle: a.vehicle.clone(), cycle: a.cycle.clone(), axes, design };
    let options = SweepOptions {
        mode,
        run: RunOptions { range: !a.no_range && mode == SweepMode::QuasiStatic, ..RunOptions::default() },
        threads: threads.unwrap_or(0) as usize,
        shard,
        runs_per_part: runs_per_part.unwrap_or(0) as usize,
    };
    use std::io::IsTerminal;
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} {wide_bar} {pos}/{len} runs, {per_sec}, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let what = format!("sweep of {} on {} into {}", a.vehicle, a.cycle, a.out.display());
    let progress = Progress { bar, terminal: std::io::stderr().is_terminal(), what };
    crate::outputs::resumable_on_signal(format!(
        "the sweep in {} keeps its finished parts; the same command resumes it",
        a.out.display()
    ));
    let started = Instant::now();
    let mut sink = ParquetSink::new(&a.out);
    let report = run_sweep_observed(&spec, &options, &mut sink, &progress).map_err(cli_error)?;
    progress.bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    if !progress.terminal {
        crate::print::note(&format!(
            "tractive: {} finished in {seconds:.1} s: {} runs, {} failed",
            progress.what, report.ran, report.failed
        ));
    }
    if a.json {
        let json = serde_json::json!({
            "report": report,
            "out": a.out.display().to_string(),
            "seconds": seconds,
            "runs_per_minute": if seconds > 0.0 { report.ran as f64 * 60.0 / seconds } else { 0.0 },
        });
        let text = serde_json::to_string_pretty(&json).map_err(|e| CliError::Other(e.to_string()))?;
        outln!("{text}")?;
    } else {
        let shard = if shard.count > 1 {
            format!(" (shard {}/{}: {} runs)", shard.index, shard.count, report.shard_runs)
        } else {
            String::new()
        };
        let resumed = if report.resumed_runs > 0 {
            format!(", {} done before and not repeated", report.resumed_runs)
        } else {
            String::new()
        };
        outln!(
            "sweep of {} runs{shard}: ran {} in {seconds:.1} s, {} failed{resumed}",
            report.runs,
            report.ran,
            report.failed
        )?;
        let parts = if report.parts == 1 { "1 part".to_owned() } else { format!("{} parts", report.parts) };
        outln!("wrote {} ({parts}, _manifest.json)", a.out.display())?;
        if report.failed > 0 {
            outln!("note: a failed run's row says why in its `error` column")?;
        }
    }
    Ok(())
}
