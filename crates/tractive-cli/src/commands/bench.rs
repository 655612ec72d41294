//! `tractive bench`: a machine on a test bench, driven by an input profile.

use std::path::{Path, PathBuf};

use clap::Args;
use tractive::bench::{Bench, BenchOptions, Profile, run_bench};
use tractive::output;

use super::report_args::ReportArgs;
use super::run::{Format, SolverArg, input};
use crate::CliError;
use crate::table::render;

/// Arguments of `tractive bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// Bench file (TOML: [motor], optional [motor_controller], [bench]; docs/bench-file.md).
    #[arg(long)]
    machine: PathBuf,
    /// Input profile CSV: `time_s` and the inputs by name (armature_voltage_v, field_voltage_v,
    /// voltage_v, d_voltage_v, q_voltage_v, load_torque_nm, speed_radps, torque_ref_nm,
    /// armature_current_ref_a, field_current_ref_a, d_current_ref_a, q_current_ref_a); each row
    /// holds until the next.
    #[arg(long)]
    input: PathBuf,
    /// Folder for timeseries.csv/.parquet and summary.json (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Time-series format(s) written to --out.
    #[arg(long, value_enum, default_value = "both")]
    format: Format,
    /// Integration step, s (default: the profile's row interval, at most 0.1 ms and what the
    /// windings allow).
    #[arg(long, allow_negative_numbers = true)]
    step: Option<f64>,
    /// Record every this many seconds (default: every step).
    #[arg(long, allow_negative_numbers = true)]
    sample: Option<f64>,
    /// The integrator.
    #[arg(long, value_enum, default_value = "rk4")]
    solver: SolverArg,
    /// Relative tolerance of the adaptive solvers.
    #[arg(long, default_value_t = 1e-6)]
    rtol: f64,
    /// Print summary.json to stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// `--plot DIR`, `--report FILE.html`: the bench's plots and HTML report.
    #[command(flatten)]
    report: ReportArgs,
}

/// Runs the command.
pub fn run(a: BenchArgs) -> Result<(), CliError> {
    // Everything is read and checked before anything runs or is written.
    let bench = Bench::from_path(&a.machine).map_err(input)?;
    let profile = Profile::from_path(&a.input).map_err(input)?;
    if let Some(out) = &a.out
        && out.exists()
        && !out.is_dir()
    {
        return Err(CliError::Input(format!("--out {}: exists and is not a folder", out.display())));
    }
    a.report.check()?;
    let opts = BenchOptions { step_s: a.step, sample_s: a.sample, solver: a.solver.solver(a.rtol) };
    let r = run_bench(&bench, &profile, &opts).map_err(input)?;
    let json = serde_json::to_string_pretty(&r.summary).map_err(|e| CliError::Other(e.to_string()))?;
    if let Some(dir) = &a.out {
        write(dir, a.format, &r, &json)?;
    }
    let notes = report(&a.report, &bench, &profile, &r)?;
    if a.json {
        println!("{json}");
        for n in &notes {
            eprintln!("{n}");
        }
    } else {
        let s = &r.summary;
        let f = |x: f64, d: usize| format!("{x:.d$}");
        let mut rows = vec![
            vec!["duration".into(), f(s.duration_s, 4), "s".into()],
            vec!["step".into(), format!("{:.3e}", s.step_s), "s".into()],
            vec!["steps".into(), s.steps.to_string(), "".into()],
            vec!["final speed".into(), f(s.speed_final_radps, 3), "rad/s".into()],
            vec!["peak speed".into(), f(s.speed_peak_radps, 3), "rad/s".into()],
        ];
        for (key, peak) in &s.current_peaks_a {
            // `armature_current_peak_a` → "peak armature current".
            let winding = key.trim_end_matches("_peak_a").replace('_', " ");
            rows.push(vec![format!("peak {winding}"), f(*peak, 3), "A".into()]);
        }
        rows.push(vec![
            "electrical input".into(),
            format!("{:.4e}", s.electrical_input_kwh * 1000.0),
            "Wh".into(),
        ]);
        for (k, v) in &s.energy_kwh {
            rows.push(vec![k.clone(), format!("{:.4e}", v * 1000.0), "Wh".into()]);
        }
        rows.push(vec![
            "energy audit residual".into(),
            format!("{:.2e}", s.audit_residual_fraction),
            "".into(),
        ]);
        println!("{} on the bench, {}", s.bench, s.profile);
        print!("{}", render(&["quantity", "value", "unit"], &rows));
        if let Some(dir) = &a.out {
            println!("\nwrote {}", dir.display());
        }
        for n in &notes {
            println!("{n}");
        }
    }
    Ok(())
}

/// Writes the plots (`--plot`) and the HTML report (`--report`) of a bench run; one line per
/// output for the user. A failure is an output problem (exit code 1).
fn report(
    args: &ReportArgs,
    bench: &Bench,
    profile: &Profile,
    run: &tractive::bench::BenchRun,
) -> Result<Vec<String>, CliError> {
    let file =
        Path::new(&profile.source).file_name().map_or(profile.source.clone(), |f| f.to_string_lossy().into());
    let title = format!("{} on {file}", bench.name);
    let view = tractive_report::BenchView { title: &title, run, bench: &bench.config, profile };
    let fail = |e: tractive_report::ReportError| CliError::Other(e.to_string());
    let mut notes = Vec::new();
    if let Some(dir) = &args.plot {
        let files = tractive_report::write_bench_plots(&view, dir).map_err(fail)?;
        notes.push(format!("wrote {} plot files to {}", files.len(), dir.display()));
    }
    if let Some(path) = &args.report {
        tractive_report::write_bench_report(&view, path).map_err(fail)?;
        notes.push(format!("wrote report {}", path.display()));
    }
    Ok(notes)
}

/// Writes the run folder: into a fresh folder beside `dir` renamed into place when `dir` does not
/// exist yet (the folder appears whole or not at all), else file by file, each atomically.
fn write(dir: &Path, format: Format, r: &tractive::bench::BenchRun, json: &str) -> Result<(), CliError> {
    let other = |e: output::WriteError| CliError::Other(e.to_string());
    let io = |p: &Path, e: std::io::Error| CliError::Other(format!("{}: {e}", p.display()));
    let fresh = !dir.exists();
    let target = if fresh {
        let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
        let name = dir.file_name().map_or("out".into(), |n| n.to_string_lossy().into_owned());
        let staging = parent.join(format!(".{name}.{}.tmp", std::process::id()));
        std::fs::create_dir_all(&staging).map_err(|e| io(&staging, e))?;
        staging
    } else {
        dir.to_path_buf()
    };
    let result = (|| {
        if format != Format::Parquet {
            let cols: Vec<(&str, &[f64])> =
                r.names.iter().zip(&r.columns).map(|(n, c)| (n.as_str(), c.as_slice())).collect();
            let path = target.join("timeseries.csv");
            output::write_atomically(&path, |w| output::csv::write_columns_csv(&cols, w)).map_err(other)?;
        }
        if format != Format::Csv {
            // The description names the column's kind under the recording rule (docs/timeseries.md).
            let cols: Vec<(&str, &str, &str, &[f64])> = r
                .names
                .iter()
                .zip(&r.units)
                .zip(&r.kinds)
                .zip(&r.columns)
                .map(|(((n, u), k), c)| (n.as_str(), *u, k.name(), c.as_slice()))
                .collect();
            output::parquet::write_columns_parquet_file(
                &cols,
                Some(json),
                &target.join("timeseries.parquet"),
            )
            .map_err(other)?;
        }
        output::write_atomically(&target.join("summary.json"), |w| {
            use std::io::Write;
            writeln!(w, "{json}").map_err(|e| e.to_string())
        })
        .map_err(other)
    })();
    match (result, fresh) {
        (Ok(()), true) => std::fs::rename(&target, dir).map_err(|e| io(dir, e)),
        (Ok(()), false) => Ok(()),
        (Err(e), true) => {
            let _ = std::fs::remove_dir_all(&target);
            Err(e)
        }
        (Err(e), false) => Err(e),
    }
}
