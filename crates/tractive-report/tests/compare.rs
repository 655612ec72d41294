//! The report of `tractive compare`: both modes' numbers are their time series' numbers, every
//! section, figure and difference is there, each mode has its own energy flow, and the plot files
//! are written.

use crate::common;

use common::{Compare, between, check_against_csv, embedded, floats, has_row, table_rows, unescape};
use tractive_report::{
    Differences, EnergyFlow, RunView, render_compare_report, render_report, write_compare_plots,
};

const SECTIONS: [&str; 7] =
    ["summary", "energy-flow", "plots", "dynamic-signals", "cycle-statistics", "definitions", "about"];
/// The figures overlaying both modes, then the dynamic mode's own.
const OVERLAYS: [&str; 7] =
    ["speed", "motor_torque", "operating_points", "battery_current", "battery_voltage", "soc", "power"];
const DYNAMIC_ONLY: [&str; 3] = ["pedals", "winding_currents", "duties"];
const FLOWS: [&str; 2] = ["energy_flow_quasi_static", "energy_flow_dynamic"];

#[test]
fn plotted_numbers_are_both_time_series_files_exactly() {
    let c = Compare::new("bmw-i3", "nedc");
    let dir = tempfile::tempdir().unwrap();
    c.write_csvs(dir.path());
    let html = render_compare_report(&c.view()).unwrap();
    let qs_csv = dir.path().join("quasi_static/timeseries.csv");
    let dy_csv = dir.path().join("dynamic/timeseries.csv");
    let (series, points, figs) =
        check_against_csv(&html, &[(Some("quasi_static"), &qs_csv), (Some("dynamic"), &dy_csv)]);
    let ids: Vec<&str> = figs.iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert_eq!(ids, OVERLAYS.iter().chain(&DYNAMIC_ONLY).copied().collect::<Vec<_>>());
    // Sourced series: speed 3 (reference, both modes), torque, operating points, current, voltage,
    // SOC 2 each, power 4 (two interfaces × two modes); pedals, windings, duties 2 each.
    assert_eq!(series, 3 + 2 * 5 + 4 + 3 * 2);
    // NEDC: 1181 samples in each mode, every one plotted (under the decimation threshold).
    assert_eq!((c.quasi_static_series.len(), c.dynamic_series.len()), (1181, 1181));
    assert!(points > 20 * 1181, "{points}");

    // Which run each line comes from, and the dynamic-only columns.
    let sources = |id: &str| -> Vec<(String, String, String)> {
        let f = figs.iter().find(|f| f["id"] == id).unwrap();
        let mut out = Vec::new();
        for g in f["groups"].as_array().unwrap() {
            for s in g["series"].as_array().unwrap() {
                if let Some(src) = s.get("source").filter(|v| !v.is_null()) {
                    out.push((
                        s["name"].as_str().unwrap().to_owned(),
                        src["run"].as_str().unwrap().to_owned(),
                        src["y"]["column"].as_str().unwrap().to_owned(),
                    ));
                }
            }
        }
        out
    };
    let named = |v: &[(&str, &str, &str)]| -> Vec<(String, String, String)> {
        v.iter().map(|(a, b, c)| ((*a).into(), (*b).into(), (*c).into())).collect()
    };
    assert_eq!(
        sources("speed"),
        named(&[
            ("reference (cycle)", "quasi_static", "speed_ref_mps"),
            ("quasi-static", "quasi_static", "speed_mps"),
            ("dynamic", "dynamic", "speed_mps"),
        ])
    );
    assert_eq!(
        sources("pedals"),
        named(&[("throttle", "dynamic", "throttle"), ("brake", "dynamic", "brake")])
    );
    let windings = sources("winding_currents");
    assert_eq!(
        windings.iter().map(|s| s.2.as_str()).collect::<Vec<_>>(),
        ["winding_current_1_a", "winding_current_2_a"]
    );
    let duties = sources("duties");
    assert_eq!(duties.iter().map(|s| s.2.as_str()).collect::<Vec<_>>(), ["duty_1", "duty_2"]);

    // The plotted end of each SOC line is that mode's final SOC, in percent.
    let soc = figs.iter().find(|f| f["id"] == "soc").unwrap();
    let last_of = |name: &str| {
        for g in soc["groups"].as_array().unwrap() {
            for s in g["series"].as_array().unwrap() {
                if s["name"] == name {
                    return *floats(&s["y"]).last().unwrap();
                }
            }
        }
        panic!("{name}")
    };
    assert_eq!(last_of("quasi-static"), c.quasi_static.soc_final * 100.0);
    assert_eq!(last_of("dynamic"), c.dynamic.soc_final * 100.0);
    // The throttle is plotted in percent: its peak is the recorded peak × 100.
    let throttle = c.dynamic_series.column("throttle").unwrap().iter().fold(0.0_f64, |a, &b| a.max(b));
    let pedals = figs.iter().find(|f| f["id"] == "pedals").unwrap();
    let plotted = floats(&pedals["groups"][0]["series"][0]["y"]).into_iter().fold(0.0_f64, f64::max);
    assert_eq!(plotted, throttle * 100.0);
}

#[test]
fn every_section_figure_and_difference_is_in_the_report() {
    let c = Compare::new("bmw-i3", "nedc");
    let html = render_compare_report(&c.view()).unwrap();
    for s in SECTIONS {
        assert!(html.contains(&format!("<section id=\"{s}\"")), "section {s}");
    }
    for f in OVERLAYS.iter().chain(&DYNAMIC_ONLY).chain(&FLOWS) {
        assert_eq!(html.matches(&format!("data-figure=\"{f}\"")).count(), 1, "figure {f}");
    }
    for bad in ["src=\"http", "href=\"http", "src=\"//", "@import", "url(http"] {
        assert!(!html.contains(bad), "{bad}");
    }
    // The differences `compare --json` prints, with their keys.
    let d = Differences::between(&c.quasi_static, &c.dynamic);
    for row in [
        [
            "final SOC, dynamic − quasi-static",
            &format!("{:+.6}", d.soc_final_difference),
            "",
            "soc_final_difference",
        ],
        [
            "net Wh/km, (dynamic − quasi-static) / quasi-static",
            &format!("{:+.3}", 100.0 * d.wh_per_km_difference_fraction),
            "%",
            "wh_per_km_difference_fraction (× 100)",
        ],
        [
            "speed RMS error against the trace, dynamic",
            &format!("{:.4}", d.speed_rms_error_mps),
            "m/s",
            "speed_rms_error_mps",
        ],
        [
            "pedal reversals (throttle ↔ brake), dynamic",
            &format!("{:.3}", d.pedal_reversals_per_min),
            "per min",
            "dynamic.pedal_reversals_per_min",
        ],
    ] {
        assert!(has_row(&html, &row), "{row:?}");
    }
    assert_eq!(d.speed_rms_error_mps, c.dynamic.speed_rms_error_mps.unwrap());
    assert_eq!(d.pedal_reversals_per_min, c.dynamic.pedal_reversals_per_min.unwrap());
    // Both modes side by side with their difference.
    let (q, y) = (&c.quasi_static, &c.dynamic);
    let row = [
        "battery energy, net",
        &format!("{:.2}", q.battery_net_wh_per_km),
        &format!("{:.2}", y.battery_net_wh_per_km),
        &format!("{:+.2}", y.battery_net_wh_per_km - q.battery_net_wh_per_km),
        "Wh/km",
    ];
    assert!(has_row(&html, &row), "{row:?}");
    let soc = ["SOC at the end", &format!("{:.5}", q.soc_final), &format!("{:.5}", y.soc_final)];
    assert!(table_rows(&html).iter().any(|r| r.len() == 5 && r[..3] == soc), "{soc:?}");
    // A key only the dynamic summary has is a row too, blank for the quasi-static mode.
    let rms = tractive_report::format_number(y.speed_rms_error_mps.unwrap());
    assert!(has_row(&html, &["speed_rms_error_mps", "—", &rms]), "{rms}");
    // The definitions: the vehicle file and the cycle, and the dynamic settings.
    let toml_text = between(&html, "vehicle file (TOML)</summary>\n<pre><code>", "</code></pre>");
    let back: tractive::vehicle::VehicleConfig = toml::from_str(&unescape(toml_text)).unwrap();
    assert_eq!(&back, &c.vehicle.config);
    let csv_text = between(&html, "rows)</summary>\n<pre><code>", "</code></pre>");
    let cycle = tractive::cycle::DriveCycle::from_csv_reader("nedc", "report", unescape(csv_text).as_bytes())
        .unwrap();
    assert_eq!(cycle.speed_mps(), c.cycle.speed_mps());
    assert!(html.contains("--dt 0.01 --sample 1"), "the rerun line");
    // "About" lists the dynamic columns too.
    let rows = table_rows(&html);
    for col in ["throttle", "brake", "winding_current_1_a", "winding_current_2_a", "duty_1", "duty_2"] {
        assert!(rows.iter().any(|r| r[0] == col), "{col}");
    }
}

#[test]
fn each_mode_has_its_own_energy_flow_and_the_table_sets_them_side_by_side() {
    let c = Compare::new("bmw-i3", "nedc");
    let html = render_compare_report(&c.view()).unwrap();
    let flows = embedded(&html, "energy-flow-data");
    let want = [EnergyFlow::from_summary(&c.quasi_static), EnergyFlow::from_summary(&c.dynamic)];
    assert_eq!(flows.len(), 2);
    for (got, want) in flows.iter().zip(&want) {
        assert_eq!(got, &serde_json::to_value(want).unwrap());
    }
    let header = [
        "interface or take",
        "quasi-static (kWh)",
        "quasi-static share",
        "dynamic (kWh)",
        "dynamic share",
        "difference (kWh)",
    ];
    assert!(has_row(&html, &header));
    let (q, d) = (c.quasi_static.losses_kwh["motor"], c.dynamic.losses_kwh["motor"]);
    let share = |x: f64, f: &EnergyFlow| format!("{:.1} %", 100.0 * x / f.interfaces[0].energy_kwh);
    let row = [
        "  − motor loss",
        &format!("{q:.4}"),
        &share(q, &want[0]),
        &format!("{d:.4}"),
        &share(d, &want[1]),
        &format!("{:+.4}", d - q),
    ];
    assert!(has_row(&html, &row), "{row:?}");
}

#[test]
fn compare_plot_files_are_written_for_every_figure_and_both_flows() {
    let c = Compare::new("bmw-i3", "nedc");
    let dir = tempfile::tempdir().unwrap();
    let plots = dir.path().join("plots");
    let written = write_compare_plots(&c.view(), &plots).unwrap();
    let all: Vec<&str> = OVERLAYS.iter().chain(&DYNAMIC_ONLY).chain(&FLOWS).copied().collect();
    assert_eq!(written.len(), 2 * all.len());
    for f in &all {
        let svg = std::fs::read_to_string(plots.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{f}");
        let png = std::fs::read(plots.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}");
    }
    let speed = std::fs::read_to_string(plots.join("speed.svg")).unwrap();
    for text in ["reference (cycle)", "quasi-static", "dynamic", "speed (km/h)", "time (s)"] {
        assert!(speed.contains(text), "speed.svg lacks {text}");
    }
    let pedals = std::fs::read_to_string(plots.join("pedals.svg")).unwrap();
    assert!(pedals.contains("throttle") && pedals.contains("brake") && pedals.contains("pedal (%)"));
    let flow = std::fs::read_to_string(plots.join("energy_flow_dynamic.svg")).unwrap();
    assert!(flow.contains("dynamic: energy from the cells to the road") && flow.contains("motor loss"));
}

#[test]
fn differences_follow_their_definitions() {
    let c = Compare::new("bmw-i3", "nedc");
    let (mut q, mut d) = (c.quasi_static.clone(), c.dynamic.clone());
    (q.battery_net_wh_per_km, d.battery_net_wh_per_km) = (100.0, 110.0);
    (q.soc_final, d.soc_final) = (0.875, 0.75);
    (d.speed_rms_error_mps, d.pedal_reversals_per_min) = (Some(0.25), Some(1.5));
    assert_eq!(
        Differences::between(&q, &d),
        Differences {
            soc_final_difference: -0.125,
            wh_per_km_difference_fraction: 0.1,
            speed_rms_error_mps: 0.25,
            pedal_reversals_per_min: 1.5,
        }
    );
    q.battery_net_wh_per_km = 0.0;
    (d.speed_rms_error_mps, d.pedal_reversals_per_min) = (None, None);
    let z = Differences::between(&q, &d);
    assert_eq!(
        (z.wh_per_km_difference_fraction, z.speed_rms_error_mps, z.pedal_reversals_per_min),
        (0.0, 0.0, 0.0)
    );
}

#[test]
fn a_dynamic_run_report_adds_pedals_windings_and_duties() {
    let c = Compare::new("bmw-i3", "nedc");
    let dir = tempfile::tempdir().unwrap();
    c.write_csvs(dir.path());
    let title = "dynamic run".to_owned();
    let view = RunView {
        title: &title,
        summary: &c.dynamic,
        series: (&c.dynamic_series).into(),
        vehicle: &c.vehicle.config,
        cycle: &c.cycle,
        cycle_stats: &c.stats,
        envelope: Some(&c.vehicle.machine.envelope),
    };
    let html = render_report(&view).unwrap();
    let (series, _, figs) = check_against_csv(&html, &[(None, &dir.path().join("dynamic/timeseries.csv"))]);
    let ids: Vec<&str> = figs.iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert_eq!(&ids[ids.len() - 3..], DYNAMIC_ONLY);
    assert_eq!(series, 21 + 6);
    // The quasi-static report of the same case has none of them.
    let qs = RunView { summary: &c.quasi_static, series: (&c.quasi_static_series).into(), ..view };
    let html = render_report(&qs).unwrap();
    assert!(DYNAMIC_ONLY.iter().all(|f| !html.contains(&format!("data-figure=\"{f}\""))));
}
