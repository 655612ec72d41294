//! `tractive validate`: a model replayed against a measurement (`--machine` a bench file,
//! `--vehicle` a vehicle file or preset, `--vehicle` with `--rig` the vehicle on a roller rig,
//! with `--input measured.csv`), or two run folders
//! against each other (`--reference DIR_A --candidate DIR_B`), signal by signal: NRMSE (002
//! eq. 24), RMSE, largest error, mean % error, SNR (003), R² (`tractive::validate`,
//! docs/validate.md). `--plot DIR` draws an overlay per signal, `--out DIR` writes
//! `validation.json` and `overlay.csv` (both traces on the measured time base).

use std::path::{Path, PathBuf};

use clap::Args;
use tractive::bench::Bench;
use tractive::output;
use tractive::rig::Rig;
use tractive::validate::{Measured, Model, RunFolder, Validation, compare_runs, replay};
use tractive::vehicle::Vehicle;

use super::run::input;
use crate::CliError;
use crate::outputs::{Layout, Outputs, PLOT_FOLDER, Spec};
use crate::table::render;
use crate::{out, outln};

/// What `validate --out` writes into its folder.
pub const VALIDATE_FOLDER: Layout =
    Layout { names: &["validation.json", "overlay.csv"], extensions: &[], folders: &[], plot_folders: true };

/// Arguments of `tractive validate`.
#[derive(Args)]
#[command(group(clap::ArgGroup::new("model").args(["machine", "vehicle", "reference"]).required(true)))]
pub struct ValidateArgs {
    /// A bench file (docs/bench-file.md): a machine alone with its inertia, friction and load,
    /// replayed with the measured voltages, load torque or references.
    #[arg(long, conflicts_with_all = ["vehicle", "reference", "candidate"], requires = "input")]
    machine: Option<PathBuf>,
    /// A vehicle file or preset, replayed in the dynamic mode with the measured pedals
    /// (`throttle`, `brake`) or speed trace (`speed_mps`); with --rig, the vehicle on the rig.
    #[arg(long, conflicts_with_all = ["machine", "reference", "candidate"], requires = "input")]
    vehicle: Option<String>,
    /// A rig file or preset (docs/rig-file.md): the --vehicle on the roller rig, its driver
    /// following the measured `speed_mps`.
    #[arg(long, requires_all = ["vehicle", "input"])]
    rig: Option<String>,
    /// The measured CSV: `time_s` and the signals by name with their units (docs/validate.md).
    #[arg(long)]
    input: Option<PathBuf>,
    /// The reference run folder (its timeseries.csv is the signal).
    #[arg(long, requires = "candidate", conflicts_with = "input")]
    reference: Option<PathBuf>,
    /// The candidate run folder, compared with the reference.
    #[arg(long, requires = "reference")]
    candidate: Option<PathBuf>,
    /// Compare only these columns (comma-separated; run against run).
    #[arg(long, value_delimiter = ',', requires = "reference")]
    signals: Vec<String>,
    /// Print the result as JSON (`signals.<column>.nrmse`, …) instead of the table.
    #[arg(long)]
    json: bool,
    /// Folder for an overlay plot (SVG and PNG) per signal.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Folder for validation.json and overlay.csv.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: ValidateArgs) -> Result<(), CliError> {
    // Everything is read and checked before anything runs or is written.
    let job = if let (Some(r), Some(c)) = (&a.reference, &a.candidate) {
        Job::Runs(RunFolder::from_dir(r).map_err(input)?, RunFolder::from_dir(c).map_err(input)?)
    } else {
        let path =
            a.input.as_deref().ok_or_else(|| CliError::Input("--input measured.csv is required".into()))?;
        let measured = Measured::from_path(path).map_err(input)?;
        let model = match (&a.machine, &a.vehicle) {
            (Some(m), _) => Model::Machine(Box::new(Bench::from_path(m).map_err(input)?)),
            (None, Some(v)) => {
                let vehicle = Box::new(Vehicle::load(v).map_err(input)?);
                match &a.rig {
                    Some(r) => Model::Rig(vehicle, Box::new(Rig::load(r).map_err(input)?)),
                    None => Model::Vehicle(vehicle),
                }
            }
            (None, None) => return Err(CliError::Input("give --machine FILE or --vehicle FILE".into())),
        };
        Job::Replay(model, measured)
    };
    let mut specs: Vec<Spec> = Vec::new();
    let out_slot = a.out.as_deref().map(|d| {
        specs.push(Spec::folder("--out", d, &VALIDATE_FOLDER));
        specs.len() - 1
    });
    let plot_slot = a.plot.as_deref().map(|d| {
        specs.push(Spec::folder("--plot", d, &PLOT_FOLDER));
        specs.len() - 1
    });
    let mut outs = Outputs::check(&specs)?;
    let (v, labels) = match &job {
        Job::Runs(r, c) => (compare_runs(r, c, &a.signals).map_err(input)?, ("reference", "candidate")),
        Job::Replay(m, measured) => (replay(m, measured).map_err(input)?, ("measured", "simulated")),
    };
    let json = serde_json::to_string_pretty(&v).map_err(|e| CliError::Other(e.to_string()))?;
    if let Some(slot) = out_slot {
        write(&outs.path(slot)?, &v, &json, labels)?;
    }
    let mut notes = Vec::new();
    if let (Some(slot), Some(dir)) = (plot_slot, &a.plot) {
        let files = tractive_report::write_validation_plots(&v, &outs.path(slot)?, labels.0, labels.1)
            .map_err(|e| CliError::Other(e.to_string()))?;
        notes.push(format!("wrote {} plot files to {}", files.len(), dir.display()));
    }
    if let Some(dir) = &a.out {
        notes.push(format!("wrote {}", dir.display()));
    }
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
        for n in &notes {
            crate::print::note(n);
        }
        return Ok(());
    }
    outln!("{} {} against {}", v.kind, v.input, v.model)?;
    if !v.inputs.is_empty() {
        outln!("inputs replayed: {}", v.inputs.join(", "))?;
    }
    let rows: Vec<Vec<String>> = v
        .signals
        .iter()
        .map(|(name, m)| {
            vec![
                name.clone(),
                format!("{:.3}", 100.0 * m.nrmse),
                format!("{:.4e}", m.rmse),
                format!("{:.4e}", m.max_abs_error),
                format!("{:.3}", m.mean_abs_pct_error),
                if m.snr_db.is_finite() { format!("{:.2}", m.snr_db) } else { "inf".into() },
                format!("{:.5}", m.r2),
            ]
        })
        .collect();
    out!("{}", render(&["signal", "NRMSE %", "RMSE", "max |error|", "mean error %", "SNR dB", "R²"], &rows))?;
    for (name, why) in &v.skipped {
        outln!("not compared: {name} ({why})")?;
    }
    for n in &notes {
        outln!("{n}")?;
    }
    Ok(())
}

enum Job {
    Runs(RunFolder, RunFolder),
    Replay(Model, Measured),
}

/// `validation.json` and `overlay.csv` into `dir` (its staging).
fn write(dir: &Path, v: &Validation, json: &str, labels: (&str, &str)) -> Result<(), CliError> {
    let other = |e: output::WriteError| CliError::Other(e.to_string());
    output::write_atomically(&dir.join("validation.json"), |w| {
        use std::io::Write;
        writeln!(w, "{json}").map_err(|e| e.to_string())
    })
    .map_err(other)?;
    let names: Vec<[String; 2]> = v
        .traces
        .iter()
        .map(|t| [format!("{}_{}", t.name, labels.0), format!("{}_{}", t.name, labels.1)])
        .collect();
    let mut cols: Vec<(&str, &[f64])> = vec![("time_s", &v.time_s)];
    for (t, n) in v.traces.iter().zip(&names) {
        cols.push((n[0].as_str(), &t.measured));
        cols.push((n[1].as_str(), &t.simulated));
    }
    output::write_atomically(&dir.join("overlay.csv"), |w| output::csv::write_columns_csv(&cols, w))
        .map_err(other)
}
