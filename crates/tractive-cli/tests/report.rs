//! `--report FILE.html` and `--plot DIR` as a user runs them: `run` and `compare` write a report
//! with every section and the plot files, the report's numbers are the `--out` files' numbers,
//! `--json` keeps stdout pure JSON, and a report that cannot be written fails before anything is
//! written, with a clear message.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn tractive_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

const RUN_SECTIONS: [&str; 6] =
    ["summary", "energy-flow", "plots", "cycle-statistics", "definitions", "about"];
const RUN_FIGURES: [&str; 11] = [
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
    "energy_flow",
];
const COMPARE_SECTIONS: [&str; 7] =
    ["summary", "energy-flow", "plots", "dynamic-signals", "cycle-statistics", "definitions", "about"];
const COMPARE_FIGURES: [&str; 12] = [
    "speed",
    "motor_torque",
    "operating_points",
    "battery_current",
    "battery_voltage",
    "soc",
    "power",
    "pedals",
    "winding_currents",
    "duties",
    "energy_flow_quasi_static",
    "energy_flow_dynamic",
];

/// Checks a written report: every section and figure, once, and nothing loaded from outside.
fn check_report(path: &Path, sections: &[&str], figures: &[&str]) -> String {
    let html = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    let listed = format!("data-sections=\"{}\"", sections.join(","));
    assert!(html.contains(&listed), "{listed}");
    for s in sections {
        assert!(html.contains(&format!("<section id=\"{s}\"")), "section {s}");
    }
    for f in figures {
        assert_eq!(html.matches(&format!("data-figure=\"{f}\"")).count(), 1, "figure {f}");
    }
    assert_eq!(html.matches("<figure class=\"plot").count(), figures.len());
    for bad in ["src=\"http", "href=\"http", "src=\"//", "@import", "url(http"] {
        assert!(!html.contains(bad), "{bad}");
    }
    html
}

/// Checks a plot folder: an SVG and a PNG of every figure, and nothing else.
fn check_plots(dir: &Path, figures: &[&str]) {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> =
        figures.iter().flat_map(|f| [format!("{f}.png"), format!("{f}.svg")]).collect();
    want.sort();
    assert_eq!(names, want);
    for f in figures {
        let svg = std::fs::read_to_string(dir.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{f}.svg");
        let png = std::fs::read(dir.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}.png");
    }
}

#[test]
fn run_writes_the_report_with_every_section_and_the_plot_files() {
    let dir = tempfile::tempdir().unwrap();
    let o = tractive_in(dir.path(), &["run", "--report", "r.html", "--plot", "p"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("wrote report r.html") && out.contains("wrote 22 plot files to p"), "{out}");
    let html = check_report(&dir.path().join("r.html"), &RUN_SECTIONS, &RUN_FIGURES);
    assert!(html.contains("BMW i3") && html.contains("nedc"));
    check_plots(&dir.path().join("p"), &RUN_FIGURES);
}

#[test]
fn compare_with_only_report_writes_every_section() {
    // The acceptance: `tractive compare --report r.html`, no other argument.
    let dir = tempfile::tempdir().unwrap();
    let o = tractive_in(dir.path(), &["compare", "--report", "r.html"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("wrote report r.html"), "{}", stdout(&o));
    let html = check_report(&dir.path().join("r.html"), &COMPARE_SECTIONS, &COMPARE_FIGURES);
    assert!(html.contains("quasi-static vs dynamic"));
    for key in ["soc_final_difference", "wh_per_km_difference_fraction", "speed_rms_error_mps"] {
        assert!(html.contains(key), "{key}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "only the report is written");
}

#[test]
fn compare_report_and_plots_show_the_numbers_of_the_out_files() {
    let dir = tempfile::tempdir().unwrap();
    let o = tractive_in(dir.path(), &["compare", "--report", "r.html", "--plot", "p", "--out", "out"]);
    assert!(o.status.success(), "{}", stderr(&o));
    check_plots(&dir.path().join("p"), &COMPARE_FIGURES);
    let html = check_report(&dir.path().join("r.html"), &COMPARE_SECTIONS, &COMPARE_FIGURES);
    // Every plotted point of every recorded series is its `--out` time series' value × factor.
    // (Within 4 ulp: this crate's serde_json parses without `float_roundtrip`; the report crate's
    // own tests compare bit for bit.)
    let csv = |run: &str| read_csv(&dir.path().join("out").join(run).join("timeseries.csv"));
    let files = [("quasi_static", csv("quasi_static")), ("dynamic", csv("dynamic"))];
    let mut checked = 0;
    for f in embedded(&html, "figure-data") {
        for g in f["groups"].as_array().unwrap() {
            let index: Vec<usize> =
                g["index"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap() as usize).collect();
            for s in g["series"].as_array().unwrap() {
                let Some(src) = s.get("source").filter(|v| !v.is_null()) else { continue };
                let run = src["run"].as_str().unwrap();
                let (header, cols) = &files.iter().find(|(r, _)| *r == run).unwrap().1;
                let col = |k: &str| {
                    let name = src[k]["column"].as_str().unwrap();
                    (
                        &cols[header.iter().position(|h| h == name).unwrap()],
                        src[k]["factor"].as_f64().unwrap(),
                    )
                };
                let ((xc, xf), (yc, yf)) = (col("x"), col("y"));
                let (x, y) = (floats(&g["x"]), floats(&s["y"]));
                for (k, &i) in index.iter().enumerate() {
                    close(x[k], xc[i] * xf, &format!("{} x[{k}]", f["id"]));
                    close(y[k], yc[i] * yf, &format!("{} '{}' y[{k}]", f["id"], s["name"]));
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 23, "sourced series in the compare report");
}

/// A long run's report is made from the rows a display shows (bounded memory), and still names
/// each plotted point's row in `--out`'s time series: UDDS × 8, 10 960 rows.
#[test]
fn a_long_runs_report_points_are_the_out_files_rows() {
    let dir = tempfile::tempdir().unwrap();
    let o = tractive_in(
        dir.path(),
        &["run", "--cycle", "udds", "--repeat", "8", "--no-range", "--report", "r.html", "--out", "out"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let html = check_report(&dir.path().join("r.html"), &RUN_SECTIONS, &RUN_FIGURES);
    let (header, cols) = read_csv(&dir.path().join("out").join("timeseries.csv"));
    let rows = cols[0].len();
    assert_eq!(rows, 10_960);
    let mut checked = 0;
    for f in embedded(&html, "figure-data") {
        for g in f["groups"].as_array().unwrap() {
            let index: Vec<usize> =
                g["index"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap() as usize).collect();
            for s in g["series"].as_array().unwrap() {
                let Some(src) = s.get("source").filter(|v| !v.is_null()) else { continue };
                assert_eq!(g["samples"].as_u64().unwrap() as usize, rows, "{}", f["id"]);
                let col = |k: &str| {
                    let name = src[k]["column"].as_str().unwrap();
                    (
                        &cols[header.iter().position(|h| h == name).unwrap()],
                        src[k]["factor"].as_f64().unwrap(),
                    )
                };
                let ((xc, xf), (yc, yf)) = (col("x"), col("y"));
                let (x, y) = (floats(&g["x"]), floats(&s["y"]));
                for (k, &i) in index.iter().enumerate() {
                    close(x[k], xc[i] * xf, &format!("{} x[{k}]", f["id"]));
                    close(y[k], yc[i] * yf, &format!("{} '{}' y[{k}]", f["id"], s["name"]));
                }
                if f["interactive"].as_bool().unwrap() {
                    assert_eq!((index[0], index[index.len() - 1]), (0, rows - 1), "{}", f["id"]);
                    assert!(index.len() < rows / 2, "{}: {} of {rows}", f["id"], index.len());
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 21, "sourced series in the run report");
}

#[test]
fn json_stays_pure_json_with_a_report() {
    let dir = tempfile::tempdir().unwrap();
    for cmd in ["run", "compare"] {
        let report = format!("{cmd}.html");
        let o = tractive_in(dir.path(), &[cmd, "--json", "--report", &report]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value =
            serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{cmd}: {e}\n{}", stdout(&o)));
        assert!(v.is_object(), "{cmd}");
        assert!(stderr(&o).contains(&format!("wrote report {report}")), "{cmd}: {}", stderr(&o));
        assert!(dir.path().join(&report).is_file(), "{cmd}");
    }
}

#[test]
fn a_report_in_a_missing_folder_fails_clearly_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for cmd in ["run", "compare"] {
        let o = tractive_in(dir.path(), &[cmd, "--report", "missing/r.html", "--plot", "p"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert_eq!(
            e.trim_end(),
            "error: --report missing/r.html: the folder missing does not exist",
            "{cmd}"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{cmd}: nothing may be written");
    }
    // A folder given as the report file.
    std::fs::create_dir(dir.path().join("d")).unwrap();
    let o = tractive_in(dir.path(), &["compare", "--report", "d"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: --report d: is a folder"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path().join("d")).unwrap().count(), 0);
}

/// `a == b` within 4 units in the last place (and exactly where `b` is 0).
fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs(), "{what}: plotted {a}, file {b}");
}

/// The text of every `<script type="application/json" class="{class}">`, parsed.
fn embedded(html: &str, class: &str) -> Vec<Value> {
    let open = format!("<script type=\"application/json\" class=\"{class}\">");
    html.split(&open)
        .skip(1)
        .map(|body| serde_json::from_str(&body[..body.find("</script>").unwrap()]).unwrap())
        .collect()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
}

/// A CSV written by `--out`: header and columns.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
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
