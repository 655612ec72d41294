//! The report's numbers are the run's numbers; every section and plot is there; the plot files are
//! real SVG and PNG images.

use crate::common;

use common::{Run, between, check_against_csv, floats, has_row, indices, table_rows, unescape};
use tractive::units::J_PER_KWH;
use tractive_report::figure::DISPLAY_BUCKETS;
use tractive_report::{EnergyFlow, render_report, write_plots};

const SECTIONS: [&str; 6] = ["summary", "energy-flow", "plots", "cycle-statistics", "definitions", "about"];
const FIGURES: [&str; 10] = [
    "speed",
    "acceleration",
    "forces",
    "motor_torque",
    "motor_speed",
    "operating_points",
    "battery_current",
    "battery_voltage",
    "soc",
    "power",
];

#[test]
fn plotted_numbers_are_the_time_series_file_exactly() {
    let run = Run::new("bmw-i3", "nedc", 1);
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("timeseries.csv");
    tractive::output::csv::write_csv_file(&run.series, &csv).unwrap();
    let html = render_report(&run.view()).unwrap();
    let (series, points, figs) = check_against_csv(&html, &[(None, &csv)]);
    // NEDC: 1181 samples, under the decimation threshold, so every sample is plotted.
    let n = run.series.len();
    assert_eq!(n, 1181);
    for f in &figs {
        for g in f["groups"].as_array().unwrap() {
            if g["series"][0]["source"].is_null() {
                continue; // the envelope lines
            }
            assert_eq!(g["samples"].as_u64().unwrap() as usize, n);
            if f["interactive"].as_bool().unwrap() {
                assert_eq!(indices(&g["index"]), (0..n).collect::<Vec<_>>(), "{}", f["id"]);
            }
        }
    }
    // 10 figures; 2+1+6+1+1+1+1+2+1+5 = 21 sourced series (the scatter thinned to its grid).
    assert_eq!(figs.len(), FIGURES.len());
    assert_eq!(series, 21);
    assert!(points > 20 * n, "{points}");
    // Spot values in display units: peak speed 120 km/h in the EUDC, SOC in percent.
    let speed = &figs[0]["groups"][0]["series"][0];
    let vmax = floats(&speed["y"]).into_iter().fold(0.0, f64::max);
    assert!((vmax - 120.0).abs() < 1e-9, "{vmax}");
    let soc = figs.iter().find(|f| f["id"] == "soc").unwrap();
    let soc0 = floats(&soc["groups"][0]["series"][0]["y"])[0];
    assert_eq!(soc0, run.summary.soc_initial * 100.0);
}

#[test]
fn a_long_run_is_decimated_to_original_samples_keeping_each_buckets_extremes() {
    // UDDS × 8: 10 960 samples, over the 4 × 1000 threshold.
    let run = Run::new("bmw-i3", "udds", 8);
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("timeseries.csv");
    tractive::output::csv::write_csv_file(&run.series, &csv).unwrap();
    let html = render_report(&run.view()).unwrap();
    let (series, _, figs) = check_against_csv(&html, &[(None, &csv)]);
    assert_eq!(series, 21);
    // Buckets over the plotted x (time in hours here: the run is over three hours long).
    let xf = figs[0]["groups"][0]["series"][0]["source"]["x"]["factor"].as_f64().unwrap();
    assert_eq!(xf, 1.0 / 3600.0);
    let t: Vec<f64> = run.series.column("time_s").unwrap().iter().map(|t| t * xf).collect();
    let n = t.len();
    let (t0, span) = (t[0], t[n - 1] - t[0]);
    let bucket = |x: f64| {
        (((x - t0) / span) * DISPLAY_BUCKETS as f64).floor().clamp(0.0, (DISPLAY_BUCKETS - 1) as f64) as usize
    };
    for f in figs.iter().filter(|f| f["interactive"].as_bool().unwrap()) {
        let g = &f["groups"][0];
        let idx = indices(&g["index"]);
        assert!(idx.len() < n / 2, "{}: {} of {n} kept", f["id"], idx.len());
        assert_eq!((idx[0], idx[idx.len() - 1]), (0, n - 1));
        for s in g["series"].as_array().unwrap() {
            let col = run.series.column(s["source"]["y"]["column"].as_str().unwrap()).unwrap();
            let fac = s["source"]["y"]["factor"].as_f64().unwrap();
            let y = floats(&s["y"]);
            // Per bucket: the lowest and highest original value are among the kept points.
            let mut want = vec![(f64::INFINITY, f64::NEG_INFINITY); DISPLAY_BUCKETS];
            for (i, &ti) in t.iter().enumerate() {
                let b = &mut want[bucket(ti)];
                *b = (b.0.min(col[i] * fac), b.1.max(col[i] * fac));
            }
            let mut got = vec![(f64::INFINITY, f64::NEG_INFINITY); DISPLAY_BUCKETS];
            for (k, &i) in idx.iter().enumerate() {
                let b = &mut got[bucket(t[i])];
                *b = (b.0.min(y[k]), b.1.max(y[k]));
            }
            assert_eq!(got, want, "{} '{}'", f["id"], s["name"]);
        }
    }
}

#[test]
fn every_section_and_figure_is_in_the_report() {
    let run = Run::new("bmw-i3", "wltc3b", 1);
    let html = render_report(&run.view()).unwrap();
    for s in SECTIONS {
        assert!(html.contains(&format!("<section id=\"{s}\"")), "section {s}");
    }
    for f in FIGURES {
        assert!(html.contains(&format!("data-figure=\"{f}\"")), "figure {f}");
    }
    assert!(html.contains("data-figure=\"energy_flow\""));
    // Self-contained: no external resource of any kind.
    for bad in ["src=\"http", "href=\"http", "src=\"//", "@import", "url(http"] {
        assert!(!html.contains(bad), "{bad}");
    }
    // The definitions: the vehicle file reads back to the same configuration, the cycle CSV to the
    // same trace.
    let toml_text = between(&html, "vehicle file (TOML)</summary>\n<pre><code>", "</code></pre>");
    let back: tractive::vehicle::VehicleConfig = toml::from_str(&unescape(toml_text)).unwrap();
    assert_eq!(&back, &run.vehicle.config);
    let csv_text = between(&html, "rows)</summary>\n<pre><code>", "</code></pre>");
    let cycle =
        tractive::cycle::DriveCycle::from_csv_reader("wltc3b", "report", unescape(csv_text).as_bytes())
            .unwrap();
    assert_eq!(cycle.time_s(), run.cycle.time_s());
    assert_eq!(cycle.speed_mps(), run.cycle.speed_mps());
    // The summary table carries every summary key, e.g. the net consumption with its value.
    let value = tractive_report::format_number(run.summary.battery_net_wh_per_km);
    assert!(has_row(&html, &["battery_net_wh_per_km", &value]), "{value}");
    let rows = table_rows(&html);
    for key in ["losses_kwh.aerodynamic", "positive_kinetic_energy_mps2"] {
        assert!(rows.iter().any(|r| r[0] == key), "{key}");
    }
}

/// `Σ P_k·Δt_k` of a power column (each row holds the mean over the step ending at its time), kWh.
fn integral_kwh(run: &Run, column: &str) -> f64 {
    let t = run.series.column("time_s").unwrap();
    let p = run.series.column(column).unwrap();
    (1..t.len()).map(|k| p[k] * (t[k] - t[k - 1])).sum::<f64>() / J_PER_KWH
}

#[test]
fn energy_flow_levels_are_the_integrals_of_the_interface_powers() {
    let run = Run::new("bmw-i3", "wltc3b", 1);
    let flow = EnergyFlow::from_summary(&run.summary);
    let level = |k: &str| flow.interfaces.iter().find(|i| i.key == k).unwrap().energy_kwh;
    let wheels_powertrain =
        integral_kwh(&run, "power_wheel_w") + integral_kwh(&run, "power_friction_brake_w");
    for (key, want) in [
        ("battery_terminals", integral_kwh(&run, "power_battery_w")),
        ("dc_bus", integral_kwh(&run, "power_dc_bus_w")),
        ("motor_terminals", integral_kwh(&run, "power_motor_electrical_w")),
        ("motor_shaft", integral_kwh(&run, "power_motor_shaft_w")),
        ("wheels", wheels_powertrain),
    ] {
        let got = level(key);
        assert!((got - want).abs() <= 1e-9 * want.abs().max(1.0), "{key}: flow {got} kWh, ∫P dt {want} kWh");
    }
    // What is left after the last take is the audit residual.
    assert!((flow.residual_kwh - run.summary.audit_residual_kwh).abs() < 1e-9, "{}", flow.residual_kwh);
    // The chain narrows by each loss: cells − battery loss = terminals, and so on.
    let s = &run.summary;
    assert!((level("cells") - s.losses_kwh["battery"] - s.battery_net_kwh).abs() < 1e-12);
    assert!((level("battery_terminals") - s.losses_kwh["auxiliary"] - level("dc_bus")).abs() < 1e-12);
    // The waterfall: one row per interface and per take, and the residual.
    let rows = flow.rows();
    assert_eq!(rows.len(), 6 + 10 + 1);
    let last_take = &rows[rows.len() - 2];
    assert!((last_take.to_kwh - flow.residual_kwh).abs() < 1e-12);
}

#[test]
fn plot_files_are_svg_and_png_with_titles_axes_and_legends() {
    let run = Run::new("bmw-i3", "nedc", 1);
    let dir = tempfile::tempdir().unwrap();
    let written = write_plots(&run.view(), &dir.path().join("plots")).unwrap();
    assert_eq!(written.len(), 2 * (FIGURES.len() + 1));
    for f in FIGURES.iter().chain(&["energy_flow"]) {
        let svg = std::fs::read_to_string(dir.path().join("plots").join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{f}");
        let png = std::fs::read(dir.path().join("plots").join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}");
        // IHDR: width and height, big-endian, at bytes 16..24.
        let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
        assert_eq!((w, h), tractive_report::plot::SIZE, "{f}");
    }
    let speed = std::fs::read_to_string(dir.path().join("plots/speed.svg")).unwrap();
    for text in
        ["Vehicle speed against the cycle", "time (s)", "speed (km/h)", "reference (cycle)", "achieved"]
    {
        assert!(speed.contains(text), "speed.svg lacks {text}");
    }
    let ops = std::fs::read_to_string(dir.path().join("plots/operating_points.svg")).unwrap();
    assert!(ops.contains("motoring limit") && ops.matches("<circle").count() > 100);
    let flow = std::fs::read_to_string(dir.path().join("plots/energy_flow.svg")).unwrap();
    assert!(
        flow.contains("energy (kWh)") && flow.contains("aerodynamic drag") && flow.contains("motor loss")
    );
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(dir.path().join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
}

#[test]
fn an_empty_series_is_an_error_not_an_empty_report() {
    let run = Run::new("bmw-i3", "nedc", 1);
    let empty = tractive::sim::TimeSeries::default();
    let view = tractive_report::RunView { series: (&empty).into(), ..run.view() };
    assert_eq!(render_report(&view).unwrap_err(), tractive_report::ReportError::EmptySeries);
}
