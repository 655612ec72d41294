//! `--plot DIR` and `--report FILE.html`, shared by the commands that produce a time series
//! (`run` and `compare` now; `rig plan`, `rig simulate`, `validate` as they land). The plots and
//! the report are made by the `tractive-report` crate.

use std::path::{Path, PathBuf};

use clap::Args;
use tractive::cycle::DriveCycle;
use tractive::sim::Summary;
use tractive::vehicle::Vehicle;
use tractive_report::{CompareView, Display, ReportError, RunView};

use crate::CliError;
use crate::outputs::{Outputs, PLOT_FOLDER, Slot, Spec};

/// Plot and report options.
#[derive(Args, Debug, Clone, Default)]
pub struct ReportArgs {
    /// Folder for an SVG and a PNG of every plot (created if missing).
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Write a self-contained HTML report of the run (opens offline; plots, energy flow, definitions).
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
}

impl ReportArgs {
    /// Whether the run must record its time series for these options.
    pub fn wants_series(&self) -> bool {
        self.plot.is_some() || self.report.is_some()
    }

    /// Adds the plot folder and the report file to the outputs a command checks before it runs
    /// ([`Outputs::check`]); returns their slots.
    pub fn plan<'a>(&'a self, specs: &mut Vec<Spec<'a>>) -> ReportSlots {
        let mut add = |s: Spec<'a>| {
            specs.push(s);
            specs.len() - 1
        };
        ReportSlots {
            plot: self.plot.as_deref().map(|d| add(Spec::folder("--plot", d, &PLOT_FOLDER))),
            report: self.report.as_deref().map(|p| add(Spec::file("--report", p))),
        }
    }

    /// Writes the plots and the report a finished run asked for; returns one line per output
    /// for the user. `series` (the rows a [`tractive_report::DisplayRecorder`] kept) must be
    /// `Some` when [`ReportArgs::wants_series`] is true.
    pub fn emit(
        &self,
        summary: &Summary,
        series: Option<&Display>,
        vehicle: &Vehicle,
        cycle: &DriveCycle,
        outs: &mut Outputs,
        slots: &ReportSlots,
    ) -> Result<Vec<String>, CliError> {
        if !self.wants_series() {
            return Ok(Vec::new());
        }
        let series = recorded(series)?;
        let title = format!("{} on {}", summary.vehicle, summary.cycle);
        let stats = cycle.stats();
        let view = RunView {
            title: &title,
            summary,
            series: series.into(),
            vehicle: &vehicle.config,
            cycle,
            cycle_stats: &stats,
            envelope: Some(&vehicle.machine.envelope),
        };
        self.write(
            outs,
            slots,
            |dir| tractive_report::write_plots(&view, dir),
            |path| tractive_report::write_report(&view, path),
        )
    }

    /// Writes the plots and the report a finished `compare` asked for; returns one line per
    /// output for the user. Both series must be `Some` when [`ReportArgs::wants_series`] is true.
    pub fn emit_compare(
        &self,
        runs: &CompareRuns<'_>,
        vehicle: &Vehicle,
        cycle: &DriveCycle,
        outs: &mut Outputs,
        slots: &ReportSlots,
    ) -> Result<Vec<String>, CliError> {
        if !self.wants_series() {
            return Ok(Vec::new());
        }
        let (qs, dy) = (runs.quasi_static, runs.dynamic);
        let title = format!("{} on {}: quasi-static vs dynamic", qs.vehicle, qs.cycle);
        let stats = cycle.stats();
        let view = CompareView {
            title: &title,
            quasi_static: qs,
            quasi_static_series: recorded(runs.quasi_static_series)?.into(),
            dynamic: dy,
            dynamic_series: recorded(runs.dynamic_series)?.into(),
            dynamic_dt_s: runs.dt_s,
            dynamic_sample_s: runs.sample_s,
            vehicle: &vehicle.config,
            cycle,
            cycle_stats: &stats,
            envelope: Some(&vehicle.machine.envelope),
        };
        self.write(
            outs,
            slots,
            |dir| tractive_report::write_compare_plots(&view, dir),
            |path| tractive_report::write_compare_report(&view, path),
        )
    }

    /// Writes the plots and the report a finished `bench` asked for; returns one line per output
    /// for the user.
    pub fn emit_bench(
        &self,
        bench: &tractive::bench::Bench,
        profile: &tractive::bench::Profile,
        run: &tractive::bench::BenchRun,
        outs: &mut Outputs,
        slots: &ReportSlots,
    ) -> Result<Vec<String>, CliError> {
        if !self.wants_series() {
            return Ok(Vec::new());
        }
        let file = Path::new(&profile.source)
            .file_name()
            .map_or(profile.source.clone(), |f| f.to_string_lossy().into());
        let title = format!("{} on {file}", bench.name);
        let view = tractive_report::BenchView { title: &title, run, bench: &bench.config, profile };
        self.write(
            outs,
            slots,
            |dir| tractive_report::write_bench_plots(&view, dir),
            |path| tractive_report::write_bench_report(&view, path),
        )
    }

    /// Writes the plots for `--plot` and the report for `--report` into their staging; they
    /// appear when the command commits its outputs.
    fn write(
        &self,
        outs: &mut Outputs,
        slots: &ReportSlots,
        plots: impl FnOnce(&Path) -> Result<Vec<PathBuf>, ReportError>,
        report: impl FnOnce(&Path) -> Result<(), ReportError>,
    ) -> Result<Vec<String>, CliError> {
        let mut notes = Vec::new();
        if let (Some(dir), Some(slot)) = (&self.plot, slots.plot) {
            let files = plots(&outs.path(slot)?).map_err(report_error)?;
            notes.push(format!("wrote {} plot files to {}", files.len(), dir.display()));
        }
        if let (Some(path), Some(slot)) = (&self.report, slots.report) {
            report(&outs.path(slot)?).map_err(report_error)?;
            notes.push(format!("wrote report {}", path.display()));
        }
        Ok(notes)
    }
}

/// Where [`ReportArgs::plan`] put the plot folder and the report among a command's outputs.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReportSlots {
    /// `--plot`.
    pub plot: Option<Slot>,
    /// `--report`.
    pub report: Option<Slot>,
}

/// Both runs of `compare`, for [`ReportArgs::emit_compare`].
pub struct CompareRuns<'a> {
    /// The quasi-static run's summary.
    pub quasi_static: &'a Summary,
    /// Its recorded rows, if recorded.
    pub quasi_static_series: Option<&'a Display>,
    /// The dynamic run's summary.
    pub dynamic: &'a Summary,
    /// Its recorded rows, if recorded.
    pub dynamic_series: Option<&'a Display>,
    /// The dynamic integration step, s.
    pub dt_s: f64,
    /// The dynamic recording interval, s.
    pub sample_s: f64,
}

fn recorded(series: Option<&Display>) -> Result<&Display, CliError> {
    series.ok_or_else(|| CliError::Other("--plot/--report: the run recorded no time series".into()))
}

/// Every report failure is an output problem (exit code 1), not bad input.
fn report_error(e: ReportError) -> CliError {
    CliError::Other(e.to_string())
}
