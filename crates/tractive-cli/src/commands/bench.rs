//! `tractive bench`: a machine on a test bench, driven by an input profile.

use std::path::{Path, PathBuf};

use clap::Args;
use tractive::bench::{Bench, BenchOptions, Profile, run_bench_observed};
use tractive::output;

use super::report_args::ReportArgs;
use super::run::{Format, SolverArg, input};
use crate::CliError;
use crate::outputs::{Outputs, RUN_FOLDER, Spec};
use crate::table::render;
use crate::{out, outln};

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
    #[arg(long, value_enum, ignore_case = true, default_value = "both")]
    format: Format,
    /// Integration step, s (default: the profile's row interval, at most 0.1 ms and what the
    /// windings allow).
    #[arg(long, allow_negative_numbers = true)]
    step: Option<f64>,
    /// Record every this many seconds (default: every step).
    #[arg(long, allow_negative_numbers = true)]
    sample: Option<f64>,
    /// The integrator.
    #[arg(long, value_enum, ignore_case = true, default_value = "rk4")]
    solver: SolverArg,
    /// --solver dopri5 or rodas4: relative tolerance, 1e-12 to 1e-2 (default 1e-6).
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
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
    let mut specs: Vec<Spec> = a.out.iter().map(|d| Spec::folder("--out", d, &RUN_FOLDER)).collect();
    let report_slots = a.report.plan(&mut specs);
    let mut outs = Outputs::check(&specs)?;
    let opts = BenchOptions { step_s: a.step, sample_s: a.sample, solver: a.solver.solver(a.rtol)? };
    let (t0, t_end) = (profile.time_s[0], profile.time_s[profile.time_s.len() - 1]);
    crate::position::start(&format!("{} on the bench, {}", bench.name, profile.source), t0, t_end);
    let r = run_bench_observed(&bench, &profile, &opts, &mut crate::position::at);
    crate::position::finish();
    let r = r.map_err(input)?;
    let json = serde_json::to_string_pretty(&r.summary).map_err(|e| CliError::Other(e.to_string()))?;
    if a.out.is_some() {
        write(&outs.path(0)?, a.format, &r, &json)?;
    }
    let notes = a.report.emit_bench(&bench, &profile, &r, &mut outs, &report_slots)?;
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
        for n in &notes {
            crate::print::note(n);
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
        outln!("{} on the bench, {}", s.bench, s.profile)?;
        out!("{}", render(&["quantity", "value", "unit"], &rows))?;
        if let Some(dir) = &a.out {
            outln!("\nwrote {}", dir.display())?;
        }
        for n in &notes {
            outln!("{n}")?;
        }
    }
    Ok(())
}

/// Writes the run folder's files into `dir` (its staging, [`Outputs`]).
fn write(dir: &Path, format: Format, r: &tractive::bench::BenchRun, json: &str) -> Result<(), CliError> {
    let other = |e: output::WriteError| CliError::Other(e.to_string());
    if format != Format::Parquet {
        let cols: Vec<(&str, &[f64])> =
            r.names.iter().zip(&r.columns).map(|(n, c)| (n.as_str(), c.as_slice())).collect();
        let path = dir.join("timeseries.csv");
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
        output::parquet::write_columns_parquet_file(&cols, Some(json), &dir.join("timeseries.parquet"))
            .map_err(other)?;
    }
    output::write_atomically(&dir.join("summary.json"), |w| {
        use std::io::Write;
        writeln!(w, "{json}").map_err(|e| e.to_string())
    })
    .map_err(other)
}
