//! The bench report (`tractive bench --report`): every section is there, every plotted number is
//! the bench's time-series file exactly, the summary carries the bench's keys, and the plot files
//! are written.

use crate::common;

use common::{check_against_csv, has_row};
use tractive::bench::{Bench, BenchOptions, Profile, run_bench};
use tractive_report::{BenchView, render_bench_report, write_bench_plots};

#[test]
fn the_bench_report_plots_the_bench_signals_exactly() {
    let examples = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/bench");
    let bench = Bench::from_path(&examples.join("muev-motor.toml")).unwrap();
    let profile = Profile::from_csv_str(
        "time_s,armature_voltage_v,field_voltage_v\n0,12,12\n0.05,24,12\n0.1,24,12\n",
        "p.csv",
    )
    .unwrap();
    let run = run_bench(&bench, &profile, &BenchOptions { sample_s: Some(2e-4), ..BenchOptions::default() })
        .unwrap();
    let view = BenchView { title: "MUEV motor on p.csv", run: &run, bench: &bench.config, profile: &profile };
    let html = render_bench_report(&view).unwrap();
    for id in ["summary", "energy", "plots", "definitions", "about"] {
        assert!(html.contains(&format!("id=\"{id}\"")), "section {id}");
    }
    // The plotted numbers are the time series, bit for bit (501 rows: every sample plotted).
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("timeseries.csv");
    let cols: Vec<(&str, &[f64])> =
        run.names.iter().zip(&run.columns).map(|(n, c)| (n.as_str(), &c[..])).collect();
    tractive::output::write_atomically(&csv, |w| tractive::output::csv::write_columns_csv(&cols, w)).unwrap();
    let (series, points, figs) = check_against_csv(&html, &[(None, &csv)]);
    let ids: Vec<&str> = figs.iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["speed", "current", "voltage", "torque", "power"], "no duties at the terminals");
    let plotted: Vec<&str> = figs
        .iter()
        .flat_map(|f| f["groups"][0]["series"].as_array().unwrap().iter())
        .map(|s| s["source"]["y"]["column"].as_str().unwrap())
        .collect();
    for c in [
        "speed_radps",
        "armature_current_a",
        "field_current_a",
        "armature_voltage_v",
        "torque_nm",
        "power_electrical_w",
    ] {
        assert!(plotted.contains(&c), "{c} not plotted: {plotted:?}");
    }
    assert_eq!(series, plotted.len());
    assert_eq!(points, series * run.columns[0].len());
    // The summary's keys, the ledger, the bench file and the column kinds.
    assert!(has_row(&html, &["steps", &run.summary.steps.to_string()]));
    assert!(html.contains("armature_current_peak_a") && html.contains("field_current_peak_a"));
    assert!(html.contains("motor.terminal_input"));
    assert!(html.contains("separately_excited_dc"), "the bench file printed back");
    assert!(has_row(&html, &["power_electrical_w", "W", "mean"]));
    assert!(has_row(&html, &["armature_current_a", "A", "state"]));
    // The plot files: an SVG and a PNG per figure.
    let files = write_bench_plots(&view, &dir.path().join("plots")).unwrap();
    assert_eq!(files.len(), 2 * figs.len());
    assert!(files.iter().all(|f| f.exists() && std::fs::metadata(f).unwrap().len() > 0));
}
