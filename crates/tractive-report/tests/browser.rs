//! The reports (`run`, `compare`) in a real browser: headless Chromium opens the file offline,
//! the page's own check (`assets/report.js` → `<div id="selfcheck">`) must find every figure drawn
//! with content and every section present, the console must stay silent, and a screenshot of the
//! run report is saved.
//!
//! Chromium is found as `$CHROMIUM`, else `chromium`, `chromium-browser`, `google-chrome` on the
//! PATH (Debian: `apt-get install chromium`). Without one the test is skipped with a message —
//! except under CI (`CI` set and not `false`), where a missing browser is a failure.
//! The screenshot goes to `<target>/tmp/tractive-report/report-screenshot.png`; with
//! `TRACTIVE_UPDATE_SCREENSHOT=1` it is also copied to `docs/report-screenshot.png`.

use crate::common;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{Compare, Run};
use tractive_report::{write_compare_report, write_report};

const SECTIONS: [&str; 6] = ["summary", "energy-flow", "plots", "cycle-statistics", "definitions", "about"];
/// Figures of a run report: 10 plots and the energy flow; 9 are interactive (uPlot).
const FIGURES: usize = 11;
const INTERACTIVE: usize = 9;
const COMPARE_SECTIONS: [&str; 7] =
    ["summary", "energy-flow", "plots", "dynamic-signals", "cycle-statistics", "definitions", "about"];
/// Figures of a compare report: 7 overlays of both modes, 3 of the dynamic mode's own signals and
/// an energy flow per mode; all but the operating points and the flows are interactive.
const COMPARE_FIGURES: usize = 12;
const COMPARE_INTERACTIVE: usize = 9;
const CHROMIUM_TIMEOUT: Duration = Duration::from_secs(90);

/// One browser at a time: the tests share two cores with everything else, and the drawing-time
/// bound should measure the page, not the contention.
static BROWSER: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}

/// The browser, or `None` (after saying why) when the test should be skipped.
fn chromium_or_skip() -> Option<PathBuf> {
    let found = find_chromium();
    if found.is_none() {
        let msg = "no Chromium found (set CHROMIUM=/path or install Debian's `chromium` package)";
        assert!(!under_ci(), "browser test under CI: {msg}");
        eprintln!("SKIPPED browser test: {msg}");
    }
    found
}

/// What one headless run printed.
struct Output {
    stdout: String,
    stderr: String,
}

/// Runs headless Chromium on `page` with the offline, no-background-traffic flags and `extra`.
fn chromium(exe: &Path, page: &Path, extra: &[String]) -> Output {
    let _one_at_a_time = BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let profile = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(exe);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--no-default-browser-check",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-extensions",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
        "--virtual-time-budget=10000",
    ])
    .arg(format!("--user-data-dir={}", profile.path().display()))
    .args(extra)
    .arg(format!("file://{}", page.display()))
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    let mut child = cmd.spawn().unwrap_or_else(|e| panic!("{}: {e}", exe.display()));
    // Read both pipes on threads so a chatty browser cannot block on a full pipe.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if started.elapsed() > CHROMIUM_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within {CHROMIUM_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    Output { stdout: t_out.join().unwrap(), stderr: t_err.join().unwrap() }
}

/// Console messages the page produced (Chromium logs each as `…:CONSOLE…] "text", source: …`).
fn console_lines(stderr: &str) -> Vec<&str> {
    stderr.lines().filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught")).collect()
}

/// The self-check element of a dumped DOM: its opening tag and text.
fn selfcheck(dom: &str) -> (String, String) {
    let i = dom.find("<div id=\"selfcheck\"").expect("the dumped DOM has no #selfcheck");
    let tag_end = i + dom[i..].find('>').unwrap();
    let close = tag_end + dom[tag_end..].find("</div>").unwrap();
    (dom[i..=tag_end].to_owned(), dom[tag_end + 1..close].to_owned())
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!("{name}=\"");
    let i = tag.find(&key)? + key.len();
    Some(&tag[i..i + tag[i..].find('"')?])
}

/// Opens `page`, returns (selfcheck tag, text, DOM), failing on any console message.
fn open_and_check(exe: &Path, page: &Path) -> (String, String, String) {
    let out = chromium(exe, page, &["--dump-dom".to_owned()]);
    let console = console_lines(&out.stderr);
    let (tag, text) = selfcheck(&out.stdout);
    assert!(console.is_empty(), "{}: console output:\n{}", page.display(), console.join("\n"));
    (tag, text, out.stdout)
}

fn out_dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tractive-report");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn the_browser_check_catches_errors_and_blank_figures() {
    // A negative control: the same machinery must fail a broken page, or the real test proves
    // nothing.
    let Some(exe) = chromium_or_skip() else { return };
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("broken.html");
    std::fs::write(&page, "<html><body><script>console.error('boom'); null.x;</script></body></html>")
        .unwrap();
    let out = chromium(&exe, &page, &["--dump-dom".to_owned()]);
    let console = console_lines(&out.stderr);
    assert!(console.iter().any(|l| l.contains("boom")), "console.error not seen:\n{}", out.stderr);
    assert!(console.iter().any(|l| l.contains("Uncaught")), "uncaught error not seen:\n{}", out.stderr);

    // A report whose figure data is emptied: the page's self-check must report the blank plots.
    let run = Run::new("bmw-i3", "nedc", 1);
    let html = tractive_report::render_report(&run.view()).unwrap();
    let i = html.find("\"groups\":[{").unwrap();
    let broken = format!(
        "{}\"groups\":[{{\"samples\":0,\"index\":[],\"x\":[],\"series\":[{{\"name\":\"gone\",\"kind\":\"line\",\"y\":[],\"source\":null}}]}}],\"z\":[{{{}",
        &html[..i],
        &html[i + 11..]
    );
    let page = dir.path().join("blank.html");
    std::fs::write(&page, broken).unwrap();
    let out = chromium(&exe, &page, &["--dump-dom".to_owned()]);
    let (tag, text) = selfcheck(&out.stdout);
    assert_eq!(attr(&tag, "data-status"), Some("fail"), "{text}");
    assert!(text.contains("figure speed"), "{text}");
}

/// Opens `page` and checks the page's own verdict: ok, `figures` figures of which `interactive`
/// drawn by uPlot, every one of `sections` in the rendered DOM. Returns the DOM.
fn assert_renders(exe: &Path, page: &Path, sections: &[&str], figures: usize, interactive: usize) -> String {
    let (tag, text, dom) = open_and_check(exe, page);
    println!("{}: {text}", page.display());
    assert_eq!(attr(&tag, "data-status"), Some("ok"), "{text}");
    assert_eq!(attr(&tag, "data-figures"), Some(figures.to_string().as_str()), "{text}");
    assert_eq!(attr(&tag, "data-interactive"), Some(interactive.to_string().as_str()), "{text}");
    assert_eq!(attr(&tag, "data-sections"), Some(sections.len().to_string().as_str()), "{text}");
    for s in sections {
        assert!(dom.contains(&format!("<section id=\"{s}\"")), "section {s} missing from the rendered DOM");
    }
    // uPlot built one chart (and canvas) per interactive figure.
    assert_eq!(dom.matches("class=\"uplot").count(), interactive, "uPlot charts in the DOM");
    assert!(dom.matches("<canvas").count() >= interactive);
    dom
}

#[test]
fn the_compare_report_renders_offline_with_every_plot_and_section() {
    let Some(exe) = chromium_or_skip() else { return };
    let c = Compare::new("bmw-i3", "nedc");
    let page = out_dir().join("compare-nedc.html");
    write_compare_report(&c.view(), &page).unwrap();
    assert_renders(&exe, &page, &COMPARE_SECTIONS, COMPARE_FIGURES, COMPARE_INTERACTIVE);
}

#[test]
fn the_report_renders_offline_with_every_plot_and_section() {
    let Some(exe) = chromium_or_skip() else { return };
    let dir = out_dir();
    // The default run, as `tractive run --report r.html` writes it and the README shows it.
    let run = Run::default_run();
    let page = dir.join("report-default-run.html");
    write_report(&run.view(), &page).unwrap();
    assert_renders(&exe, &page, &SECTIONS, FIGURES, INTERACTIVE);

    let shot = dir.join("report-screenshot.png");
    let _ = std::fs::remove_file(&shot);
    let out = chromium(
        &exe,
        &page,
        &["--window-size=1280,2400".to_owned(), format!("--screenshot={}", shot.display())],
    );
    let console = console_lines(&out.stderr);
    assert!(console.is_empty(), "console output while taking the screenshot:\n{}", console.join("\n"));
    let png = std::fs::read(&shot)
        .unwrap_or_else(|e| panic!("no screenshot at {}: {e}\n{}", shot.display(), out.stderr));
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (w, h) = (
        u32::from_be_bytes(png[16..20].try_into().unwrap()),
        u32::from_be_bytes(png[20..24].try_into().unwrap()),
    );
    assert_eq!((w, h), (1280, 2400));
    // A blank page of that size compresses to a few kB; tables, bars and text take far more.
    assert!(png.len() > 60_000, "screenshot only {} bytes: blank?", png.len());
    println!("screenshot: {} ({} bytes)", shot.display(), png.len());
    if std::env::var_os("TRACTIVE_UPDATE_SCREENSHOT").is_some_and(|v| v == "1") {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/report-screenshot.png");
        std::fs::copy(&shot, &docs).unwrap();
        println!("copied to {}", docs.display());
    }
}

#[test]
fn a_ten_hour_report_draws_in_the_browser_in_under_two_seconds() {
    let Some(exe) = chromium_or_skip() else { return };
    let run = Run::new("bmw-i3", "udds", 27);
    let page = out_dir().join("report-udds-x27.html");
    write_report(&run.view(), &page).unwrap();
    let started = Instant::now();
    let (tag, text, _) = open_and_check(&exe, &page);
    let wall = started.elapsed().as_secs_f64();
    let ms: f64 = attr(&tag, "data-render-ms").unwrap().parse().unwrap();
    println!(
        "10 h report: {text}; page built its charts {ms} ms after navigation start; chromium ran {wall:.1} s"
    );
    assert_eq!(attr(&tag, "data-status"), Some("ok"), "{text}");
    assert!(ms < 2000.0, "{ms} ms");
}
