//! The bounded recording for plots and reports (`DisplayRecorder`): a peak inside a pixel column
//! survives, the kept rows are original rows with their row numbers, the line plots of a long run
//! are the full-resolution ones, the report's figures that are numbers (totals, peaks, the energy
//! flow) are the streamed summary's, and the rows kept stay bounded however long the run.

use crate::common;

use std::collections::HashSet;

use common::{Run, check_against_csv, embedded, floats, indices};
use tractive::sim::{QuasiStatic, Recorder, SIGNALS, StepRecord};
use tractive_report::figure::{DISPLAY_BUCKETS, SCATTER_GRID};
use tractive_report::{Display, DisplayRecorder, RunView, render_report};

/// A synthetic run of `n` rows 0.01 s apart: torque a slow sine with one spike up at `up` and
/// one down at `down`, speed and SOC monotone (every row a new extreme of some column).
fn synthetic(n: usize, up: usize, down: usize) -> (Vec<StepRecord>, Display) {
    let rows: Vec<StepRecord> = (0..n)
        .map(|i| {
            let t = i as f64 * 0.01;
            let mut r = StepRecord { time_s: t, speed_mps: t, soc: 1.0 - t * 1e-6, ..StepRecord::default() };
            r.motor_torque_nm = 10.0 * (t * 0.05).sin();
            r.motor_speed_radps = 100.0 * (t * 0.013).cos();
            if i == up {
                r.motor_torque_nm = 500.0;
            }
            if i == down {
                r.motor_torque_nm = -300.0;
            }
            r
        })
        .collect();
    let mut rec = DisplayRecorder::new(
        false,
        0.0,
        (n - 1) as f64 * 0.01,
        &[tractive_report::recorder::OPERATING_POINTS],
    );
    for r in &rows {
        rec.record(r);
    }
    (rows, rec.finish())
}

#[test]
fn a_peak_inside_a_pixel_column_survives_and_every_kept_row_is_an_original_row() {
    let n = 200_000;
    // 200 rows per pixel column; the spikes sit inside columns 271 and 388, not at their edges.
    let (up, down) = (54_321, 77_777);
    let (rows, d) = synthetic(n, up, down);
    assert_eq!(d.samples, n);
    assert!(d.rows.contains(&up) && d.rows.contains(&down));
    let torque = d.series.column("motor_torque_nm").unwrap();
    let at = |row: usize| torque[d.rows.binary_search(&row).unwrap()];
    assert_eq!((at(up), at(down)), (500.0, -300.0));
    // Every kept row is the original row, every column of it.
    assert!(d.rows.windows(2).all(|w| w[0] < w[1]));
    for (k, &i) in d.rows.iter().enumerate() {
        for (s, col) in d.series.columns() {
            assert_eq!(col[k].to_bits(), s.value(&rows[i]).to_bits(), "{} at row {i}", s.name);
        }
    }
    // Each pixel column's first, last, lowest and highest row of every signal is kept: per
    // column, the kept extremes equal the full data's.
    let bucket = |i: usize| (i * DISPLAY_BUCKETS / n).min(DISPLAY_BUCKETS - 1);
    for s in SIGNALS {
        let mut want = vec![(f64::INFINITY, f64::NEG_INFINITY); DISPLAY_BUCKETS];
        for (i, r) in rows.iter().enumerate() {
            let b = &mut want[bucket(i)];
            *b = (b.0.min(s.value(r)), b.1.max(s.value(r)));
        }
        let col = d.series.column(s.name).unwrap();
        let mut got = vec![(f64::INFINITY, f64::NEG_INFINITY); DISPLAY_BUCKETS];
        for (k, &i) in d.rows.iter().enumerate() {
            let b = &mut got[bucket(i)];
            *b = (b.0.min(col[k]), b.1.max(col[k]));
        }
        assert_eq!(got, want, "{}", s.name);
    }
    // Bounded: at most the first, the last and two extremes per signal in each column.
    assert!(d.rows.len() <= DISPLAY_BUCKETS * (2 + 2 * SIGNALS.len()), "{}", d.rows.len());
    assert!(d.rows.len() < n / 20, "{} of {n} rows kept", d.rows.len());
}

#[test]
fn the_operating_points_keep_a_point_near_every_occupied_display_cell() {
    let n = 200_000;
    let (rows, d) = synthetic(n, 10, 20);
    let p = d.scatter("motor_speed_radps", "motor_torque_nm").unwrap();
    assert!(p.rows.windows(2).all(|w| w[0] < w[1]));
    for (k, &i) in p.rows.iter().enumerate() {
        assert_eq!((p.x[k], p.y[k]), (rows[i].motor_speed_radps, rows[i].motor_torque_nm), "row {i}");
    }
    // The display grid over the whole cloud's bounding box.
    let (xs, ys): (Vec<f64>, Vec<f64>) =
        rows.iter().map(|r| (r.motor_speed_radps, r.motor_torque_nm)).unzip();
    let range =
        |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
    let ((x0, x1), (y0, y1)) = (range(&xs), range(&ys));
    let cell = |x: f64, y: f64| {
        let c = |v: f64, lo: f64, hi: f64, k: usize| {
            (((v - lo) / (hi - lo)) * k as f64).floor().clamp(0.0, (k - 1) as f64) as i64
        };
        (c(x, x0, x1, SCATTER_GRID.0), c(y, y0, y1, SCATTER_GRID.1))
    };
    let kept: HashSet<(i64, i64)> = p.x.iter().zip(&p.y).map(|(&x, &y)| cell(x, y)).collect();
    // The recorder's cells are at least as fine as the display's, so a kept point lies in the
    // display cell of an original point or its neighbour.
    for (&x, &y) in xs.iter().zip(&ys) {
        let (cx, cy) = cell(x, y);
        let near = (-1..=1).any(|dx| (-1..=1).any(|dy| kept.contains(&(cx + dx, cy + dy))));
        assert!(near, "({x}, {y}): no kept point within a display cell");
    }
    assert!(p.rows.len() <= (2 * SCATTER_GRID.0 + 1) * (2 * SCATTER_GRID.1 + 1));
    assert!(p.rows.len() < n / 10, "{} points kept of {n}", p.rows.len());
}

/// UDDS × 8 (10 960 rows, over the display's 4 × 1000): the report from the kept rows plots the
/// full-resolution report's points (the same rows of the time-series file), and its summary and
/// energy flow are the streamed summary's.
#[test]
fn a_long_runs_report_from_the_kept_rows_equals_the_full_resolution_report() {
    let run = Run::new("bmw-i3", "udds", 8);
    let mut rec = DisplayRecorder::for_run(&run.cycle, false);
    QuasiStatic::new(run.vehicle.clone(), None).unwrap().run(&run.cycle, &mut rec);
    let kept = rec.finish();
    assert_eq!(kept.samples, run.series.len());
    println!("UDDS × 8: {} of {} rows kept", kept.rows.len(), kept.samples);
    let full = render_report(&run.view()).unwrap();
    let view = RunView { series: (&kept).into(), ..run.view() };
    let html = render_report(&view).unwrap();
    // The plotted numbers are the time-series file's, at the original row numbers.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("timeseries.csv");
    tractive::output::csv::write_csv_file(&run.series, &csv).unwrap();
    let (series, _, figs) = check_against_csv(&html, &[(None, &csv)]);
    assert_eq!(series, 21);
    let full_figs = embedded(&full, "figure-data");
    for (f, g) in figs.iter().zip(&full_figs) {
        assert_eq!(f["id"], g["id"]);
        if !f["interactive"].as_bool().unwrap() {
            continue; // the operating points: a grid of their own (the test above)
        }
        let (a, b) = (&f["groups"][0], &g["groups"][0]);
        assert_eq!(a["samples"], b["samples"], "{}", f["id"]);
        // The line plots keep the same rows as the full-resolution report (or more of the
        // original rows where the kept rows are few enough to draw whole).
        let (ia, ib) = (indices(&a["index"]), indices(&b["index"]));
        if kept.rows.len() > 4 * DISPLAY_BUCKETS {
            assert_eq!(ia, ib, "{}", f["id"]);
            assert_eq!(floats(&a["series"][0]["y"]), floats(&b["series"][0]["y"]), "{}", f["id"]);
        } else {
            let sa: HashSet<usize> = ia.into_iter().collect();
            assert!(ib.iter().all(|i| sa.contains(i)), "{}", f["id"]);
        }
    }
    // Summary and energy flow: word for word the full report's (they come from the summary).
    let section = |h: &str, id: &str| {
        let i = h.find(&format!("<section id=\"{id}\"")).unwrap();
        h[i..i + h[i..].find("</section>").unwrap()].to_owned()
    };
    for id in ["summary", "energy-flow", "cycle-statistics", "definitions"] {
        assert_eq!(section(&html, id), section(&full, id), "section {id}");
    }
    // The peaks the summary states are in the kept rows too.
    let peak =
        |name: &str| kept.series.column(name).unwrap().iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let full_peak =
        |name: &str| run.series.column(name).unwrap().iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for c in ["battery_current_a", "power_battery_w", "motor_torque_nm", "speed_mps"] {
        assert_eq!(peak(c), full_peak(c), "{c}");
    }
    assert_eq!(peak("battery_current_a"), run.summary.peak_discharge_current_a);
}

#[test]
fn a_cycle_too_long_to_embed_is_named_not_embedded() {
    use tractive_report::sections::{MAX_EMBEDDED_CYCLE_ROWS, definitions_section};
    let c = tractive::cycle::DriveCycle::builtin("udds").unwrap();
    let n = MAX_EMBEDDED_CYCLE_ROWS / c.len() + 1;
    let long = c.repeated(n).unwrap();
    let v = tractive::vehicle::Vehicle::load("bmw-i3").unwrap();
    let html = tractive_report::Report::new("t", "s")
        .with(definitions_section(&v.config, &long, None).unwrap())
        .to_html()
        .unwrap();
    assert!(html.contains(&format!("has {} rows, more than the {MAX_EMBEDDED_CYCLE_ROWS}", long.len())));
    assert!(!html.contains("time_s,speed_mps,grade_rad"));
    assert!(html.len() < 1_000_000, "{}", html.len());
    let short = tractive_report::Report::new("t", "s")
        .with(definitions_section(&v.config, &c, None).unwrap())
        .to_html()
        .unwrap();
    assert!(short.contains("time_s,speed_mps,grade_rad"));
}
