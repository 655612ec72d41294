//! Shared by the report tests: a recorded run, a recorded comparison of both modes, and helpers
//! to read a report's embedded data back and check it against the time-series files.
#![allow(dead_code)]

use std::path::Path;

use serde_json::Value;
use tractive::cycle::{CycleStats, DriveCycle};
use tractive::sim::{Dynamic, DynamicOptions, QuasiStatic, Summary, TimeSeries, estimate_range};
use tractive::vehicle::Vehicle;
use tractive_report::{CompareView, RunView};

/// What one recorded quasi-static run produced.
pub struct Run {
    pub title: String,
    pub vehicle: Vehicle,
    pub cycle: DriveCycle,
    pub stats: CycleStats,
    pub summary: Summary,
    pub series: TimeSeries,
}

impl Run {
    /// `vehicle` over the built-in `cycle` repeated `repeat` times, recorded.
    pub fn new(vehicle: &str, cycle: &str, repeat: usize) -> Self {
        Self::of(Vehicle::load(vehicle).unwrap(), cycle, repeat)
    }

    /// [`Run::new`] of a vehicle already loaded.
    pub fn of(vehicle: Vehicle, cycle: &str, repeat: usize) -> Self {
        let mut cycle = DriveCycle::builtin(cycle).unwrap();
        if repeat > 1 {
            cycle = cycle.repeated(repeat).unwrap();
        }
        let mut sim = QuasiStatic::new(vehicle.clone(), None).unwrap();
        let mut series = TimeSeries::with_capacity(cycle.len());
        sim.run(&cycle, &mut series);
        let summary = Summary::new(&sim, &cycle, None);
        let stats = cycle.stats();
        let title = format!("{} on {}", vehicle.name, cycle.name());
        Self { title, vehicle, cycle, stats, summary, series }
    }

    /// What `tractive run` with no arguments simulates: the i3 over the NEDC, with the range
    /// estimate.
    pub fn default_run() -> Self {
        let mut run = Self::new("bmw-i3", "nedc", 1);
        let fresh = QuasiStatic::new(run.vehicle.clone(), None).unwrap();
        let mut sim = fresh.clone();
        sim.run(&run.cycle, &mut ());
        run.summary = Summary::new(&sim, &run.cycle, Some(estimate_range(&fresh, &run.cycle)));
        run
    }

    pub fn view(&self) -> RunView<'_> {
        RunView {
            title: &self.title,
            summary: &self.summary,
            series: (&self.series).into(),
            vehicle: &self.vehicle.config,
            cycle: &self.cycle,
            cycle_stats: &self.stats,
            envelope: Some(&self.vehicle.machine.envelope),
        }
    }
}

/// What `tractive compare` produces: one case in both modes, recorded.
pub struct Compare {
    pub title: String,
    pub vehicle: Vehicle,
    pub cycle: DriveCycle,
    pub stats: CycleStats,
    pub quasi_static: Summary,
    pub quasi_static_series: TimeSeries,
    pub dynamic: Summary,
    pub dynamic_series: TimeSeries,
    pub dt_s: f64,
    pub sample_s: f64,
}

impl Compare {
    /// `vehicle` over the built-in `cycle` in both modes (dynamic: 10 ms step, 1 s samples).
    pub fn new(vehicle: &str, cycle: &str) -> Self {
        let Run { vehicle, cycle, stats, summary, series, .. } = Run::new(vehicle, cycle, 1);
        let (dt_s, sample_s) = (0.01, 1.0);
        let opts = DynamicOptions::new(dt_s, sample_s).unwrap();
        let parts = vehicle.dynamic_parts().unwrap();
        let mut sim = Dynamic::new(vehicle.clone(), parts, None).unwrap();
        let mut dynamic_series = TimeSeries::dynamic(cycle.len() + 2);
        sim.run(&cycle, &opts, &mut dynamic_series).unwrap();
        let dynamic = sim.summary(&cycle);
        let title = format!("{} on {}: quasi-static vs dynamic", vehicle.name, cycle.name());
        Self {
            title,
            vehicle,
            cycle,
            stats,
            quasi_static: summary,
            quasi_static_series: series,
            dynamic,
            dynamic_series,
            dt_s,
            sample_s,
        }
    }

    pub fn view(&self) -> CompareView<'_> {
        CompareView {
            title: &self.title,
            quasi_static: &self.quasi_static,
            quasi_static_series: (&self.quasi_static_series).into(),
            dynamic: &self.dynamic,
            dynamic_series: (&self.dynamic_series).into(),
            dynamic_dt_s: self.dt_s,
            dynamic_sample_s: self.sample_s,
            vehicle: &self.vehicle.config,
            cycle: &self.cycle,
            cycle_stats: &self.stats,
            envelope: Some(&self.vehicle.machine.envelope),
        }
    }

    /// Writes both time series as `compare --out` does: `<dir>/quasi_static/timeseries.csv` and
    /// `<dir>/dynamic/timeseries.csv`.
    pub fn write_csvs(&self, dir: &Path) {
        for (run, ts) in [("quasi_static", &self.quasi_static_series), ("dynamic", &self.dynamic_series)] {
            std::fs::create_dir_all(dir.join(run)).unwrap();
            tractive::output::csv::write_csv_file(ts, &dir.join(run).join("timeseries.csv")).unwrap();
        }
    }
}

/// Every series with a source, compared with its CSV time-series file (`csvs`: the file of each
/// `source.run`, `None` for a single run's): `y == column[index] × factor` and
/// `x == time[index] × factor`, bit for bit. Returns (series checked, points checked, the figures'
/// data).
pub fn check_against_csv(html: &str, csvs: &[(Option<&str>, &Path)]) -> (usize, usize, Vec<Value>) {
    let files: Vec<(Option<&str>, Csv)> = csvs.iter().map(|(run, p)| (*run, read_csv(p))).collect();
    let col = |run: Option<&str>, name: &str| -> &Vec<f64> {
        let (_, (header, cols)) =
            files.iter().find(|(r, _)| *r == run).unwrap_or_else(|| panic!("no time series for run {run:?}"));
        &cols[header.iter().position(|h| h == name).unwrap_or_else(|| panic!("{run:?}: {name}"))]
    };
    let figs = embedded(html, "figure-data");
    let (mut series, mut points) = (0, 0);
    for f in &figs {
        for g in f["groups"].as_array().unwrap() {
            let idx = indices(&g["index"]);
            let x = floats(&g["x"]);
            assert_eq!(idx.len(), x.len());
            assert!(idx.windows(2).all(|w| w[0] < w[1]), "{}: index not ascending", f["id"]);
            for s in g["series"].as_array().unwrap() {
                let Some(src) = s.get("source").filter(|v| !v.is_null()) else { continue };
                let run = src.get("run").and_then(Value::as_str);
                let (xc, xf) =
                    (col(run, src["x"]["column"].as_str().unwrap()), src["x"]["factor"].as_f64().unwrap());
                let (yc, yf) =
                    (col(run, src["y"]["column"].as_str().unwrap()), src["y"]["factor"].as_f64().unwrap());
                let y = floats(&s["y"]);
                assert_eq!(y.len(), idx.len());
                for (k, &i) in idx.iter().enumerate() {
                    assert_eq!(x[k], xc[i] * xf, "{} x[{k}] (sample {i})", f["id"]);
                    assert_eq!(y[k], yc[i] * yf, "{} '{}' y[{k}] (sample {i})", f["id"], s["name"]);
                }
                series += 1;
                points += idx.len();
            }
        }
    }
    (series, points, figs)
}

/// The text of every `<script type="application/json" class="{class}">` in `html`, parsed.
pub fn embedded(html: &str, class: &str) -> Vec<Value> {
    let open = format!("<script type=\"application/json\" class=\"{class}\">");
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find(&open) {
        let body = &rest[i + open.len()..];
        let end = body.find("</script>").expect("unclosed script");
        out.push(serde_json::from_str(&body[..end]).expect("embedded JSON parses"));
        rest = &body[end..];
    }
    out
}

/// A JSON array of numbers as f64 (`null` as NaN).
pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
}

/// A JSON array of indices.
pub fn indices(v: &Value) -> Vec<usize> {
    v.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as usize).collect()
}

/// A CSV file's header and columns.
pub type Csv = (Vec<String>, Vec<Vec<f64>>);

/// Reads a CSV written by `tractive::output::csv` into (header, columns).
pub fn read_csv(path: &std::path::Path) -> Csv {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
    let mut cols = vec![Vec::new(); header.len()];
    for l in lines {
        for (c, f) in cols.iter_mut().zip(l.split(',')) {
            c.push(f.parse::<f64>().unwrap());
        }
    }
    (header, cols)
}

/// The text between `a` and the next `b` in `s`.
pub fn between<'a>(s: &'a str, a: &str, b: &str) -> &'a str {
    let i = s.find(a).unwrap_or_else(|| panic!("{a}")) + a.len();
    &s[i..i + s[i..].find(b).unwrap()]
}

/// HTML text back to plain text.
pub fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// Every table row of `html` (header rows too), as the cells' plain text.
pub fn table_rows(html: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for tr in html.split("<tr>").skip(1) {
        let mut tr = &tr[..tr.find("</tr>").expect("unclosed <tr>")];
        let mut cells = Vec::new();
        while let Some(i) = tr.find("<t") {
            let open = i + tr[i..].find('>').unwrap() + 1;
            let close = open + tr[open..].find("</t").unwrap();
            cells.push(unescape(&tr[open..close]));
            tr = &tr[close + 3..];
        }
        rows.push(cells);
    }
    rows
}

/// Whether `html` has a table row of exactly these cells.
pub fn has_row(html: &str, cells: &[&str]) -> bool {
    table_rows(html).iter().any(|r| r.iter().map(String::as_str).eq(cells.iter().copied()))
}
