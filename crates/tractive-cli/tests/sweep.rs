//! `tractive sweep` end to end: a small sweep's folder and rows, bad flags refused by name with
//! exit 2 and nothing written, and a sweep stopped by SIGINT that the same command resumes.

use std::path::Path;
use std::process::{Command, Output, Stdio};

use arrow_array::{Array, Float64Array, StringArray, UInt64Array};
use tractive::sweep::folder::read_folder;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tractive"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn sweep_in(dir: &Path, args: &[&str]) -> Output {
    bin().current_dir(dir).arg("sweep").args(args).output().unwrap()
}

/// `(run, gear ratio, Wh/km or NaN, error)` of every row of a sweep folder.
fn rows(dir: &Path, key: &str) -> Vec<(u64, f64, f64, Option<String>)> {
    let mut out = Vec::new();
    for b in read_folder(dir).unwrap() {
        let col = |n: &str| b.column_by_name(n).unwrap_or_else(|| panic!("no column {n}")).clone();
        let (run, x, wh, err) = (col("run"), col(key), col("battery_net_wh_per_km"), col("error"));
        let run = run.as_any().downcast_ref::<UInt64Array>().unwrap();
        let x = x.as_any().downcast_ref::<Float64Array>().unwrap();
        let wh = wh.as_any().downcast_ref::<Float64Array>().unwrap();
        let err = err.as_any().downcast_ref::<StringArray>().unwrap();
        for i in 0..b.num_rows() {
            out.push((
                run.value(i),
                x.value(i),
                if wh.is_null(i) { f64::NAN } else { wh.value(i) },
                (!err.is_null(i)).then(|| err.value(i).to_owned()),
            ));
        }
    }
    out
}

#[test]
fn a_small_sweep_writes_one_row_per_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = sweep_in(
        d,
        &[
            "--vehicle",
            "muev",
            "--cycle",
            "euv-route",
            "--set",
            "driveline.gear_ratio=0,4:8:5",
            "--out",
            "sw",
        ],
    );
    // A list and a grid are two forms: `0,4:8:5` is neither.
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = sweep_in(
        d,
        &[
            "--vehicle",
            "muev",
            "--cycle",
            "euv-route",
            "--set",
            "driveline.gear_ratio=0.1,4,5,6",
            "--out",
            "sw",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.starts_with("sweep of 4 runs: ran 4 in "), "{out}");
    assert!(out.contains(", 1 failed\nwrote sw (1 part, _manifest.json)\n"), "{out}");
    // stderr is not a terminal here: a start and an end line.
    let e = stderr(&o);
    assert!(e.contains("tractive: sweep of muev on euv-route into sw — 4 runs\n"), "{e}");
    assert!(e.contains("finished in ") && e.contains(": 4 runs, 1 failed"), "{e}");
    let r = rows(&d.join("sw"), "driveline.gear_ratio");
    assert_eq!(r.iter().map(|r| (r.0, r.1)).collect::<Vec<_>>(), [(0, 0.1), (1, 4.0), (2, 5.0), (3, 6.0)]);
    assert!(
        r[0].3.as_deref().unwrap().contains("`driveline.gear_ratio` = 0.1 is out of range"),
        "{:?}",
        r[0]
    );
    assert!(r[1..].iter().all(|r| r.3.is_none() && r.2 > 0.0), "{r:?}");
    // The rows are the runs `tractive run` gives.
    let run = bin().args(["run", "--vehicle", "muev", "--cycle", "euv-route", "--json"]).output().unwrap();
    let s: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let muev_gear = tractive::vehicle::Vehicle::load("muev").unwrap().driveline.gear_ratio;
    if let Some(row) = r.iter().find(|row| row.1 == muev_gear) {
        assert_eq!(row.2, s["battery_net_wh_per_km"].as_f64().unwrap());
    }
    // --json: the report.
    let o = sweep_in(
        d,
        &[
            "--vehicle",
            "muev",
            "--cycle",
            "euv-route",
            "--set",
            "driveline.gear_ratio=0.1,4,5,6",
            "--out",
            "sw",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["report"]["runs"], 4);
    assert_eq!(j["report"]["resumed_runs"], 4, "the finished folder: nothing run again");
    assert_eq!(j["report"]["ran"], 0);
}

#[test]
fn bad_flags_are_refused_by_name_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("file"), "x").unwrap();
    let m = "body.curb_mass_kg=1000:1400:3";
    let cases: &[(&[&str], &str)] = &[
        (&["--set", "body.curb_mass_kg"], "`--set body.curb_mass_kg`: expected key=start:stop:n"),
        (
            &["--set", "body.curb_mass_kg=1:2:1"],
            "`--set body.curb_mass_kg=1:2:1`: n = 1 is out of range; allowed: 2 to",
        ),
        (
            &["--set", "body.curb_mass_kg=1:2"],
            "`body.curb_mass_kg` is a range start:stop, which only a Latin hypercube samples",
        ),
        (&["--set", "body.curb_mass_kg=1,x"], "`--set body.curb_mass_kg=1,x`: value `x` is not a number"),
        (
            &["--set", "body.mass_kg=1,2"],
            "--set: `body.mass_kg` is not a number in the vehicle file of BMW i3 (60 Ah); its numbers: battery.cell.capacity_ah",
        ),
        (&["--set", m, "--set", m], "`body.curb_mass_kg` is swept twice"),
        (
            &["--set", "body.curb_mass_kg=1000:1400", "--lhs", "0"],
            "`--lhs` = 0 is out of range; allowed: [1, 10000000]",
        ),
        (&["--set", m, "--seed", "3"], "`--seed` applies to --lhs only"),
        (&["--set", m, "--threads", "0"], "`--threads` = 0 is out of range; allowed: [1, 1024]"),
        (
            &["--set", m, "--shard", "2/2"],
            "--shard `2/2`: K = 2 is out of range; allowed: 0 to 1 (K counts from 0)",
        ),
        (&["--set", m, "--shard", "1"], "--shard `1`: expected K/N"),
        (&["--set", m, "--runs-per-part", "0"], "`--runs-per-part` = 0 is out of range"),
        (&["--set", m, "--vehicle", "nope"], "nope"),
    ];
    for (args, want) in cases {
        let o = sweep_in(d, &[args, &["--out", "sw"][..]].concat());
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(want), "{args:?}: {e}");
        assert!(!d.join("sw").exists(), "{args:?}: nothing written");
    }
    let o = sweep_in(d, &["--set", m, "--out", "file"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--out file: is a file, not a folder"), "{}", stderr(&o));
    // A folder of someone else's files is not a sweep's to write into.
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/notes.txt"), "mine").unwrap();
    let o = sweep_in(d, &["--set", m, "--out", "mine"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds `notes.txt` and no _sweep.json"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(d.join("mine")).unwrap().count(), 1);
}

#[cfg(unix)]
#[test]
fn a_sweep_stopped_by_sigint_resumes_without_repeating_or_losing_rows() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = [
        "sweep",
        "--vehicle",
        "bmw-i3",
        "--cycle",
        "udds",
        "--set",
        "driveline.gear_ratio=6:12:600",
        "--runs-per-part",
        "10",
        "--threads",
        "2",
        "--no-range",
        "--out",
        "sw",
    ];
    let child = bin().current_dir(d).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    // Until two parts are in the manifest.
    let started = std::time::Instant::now();
    loop {
        let m = std::fs::read_to_string(d.join("sw/_manifest.json")).unwrap_or_default();
        if m.matches("part-").count() >= 2 {
            break;
        }
        assert!(started.elapsed().as_secs() < 120, "no part written");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(
        e.ends_with(
            "stopped by SIGINT; the sweep in sw keeps its finished parts; the same command resumes it\n"
        ),
        "{e}"
    );
    let before = rows(&d.join("sw"), "driveline.gear_ratio").len();
    assert!((20..600).contains(&before), "{before} rows before the signal");
    let o = bin().current_dir(d).args(args).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains(&format!("ran {} in", 600 - before)), "{out}");
    assert!(out.contains(&format!(", {before} done before and not repeated")), "{out}");
    let r = rows(&d.join("sw"), "driveline.gear_ratio");
    assert_eq!(
        r.iter().map(|r| r.0).collect::<Vec<_>>(),
        (0..600).collect::<Vec<_>>(),
        "each run once, in order"
    );
    assert!(r.iter().all(|r| r.3.is_none()), "{:?}", r.iter().find(|r| r.3.is_some()));
    let temporary = std::fs::read_dir(d.join("sw"))
        .unwrap()
        .any(|e| e.unwrap().file_name().to_string_lossy().starts_with('.'));
    assert!(!temporary, "no temporary file left");
}

/// A 100 000-run sweep stays under 300 MB of peak RSS (issue 13): the rows stream out part by
/// part. Release only: `cargo test --release -p tractive-cli --test integration sweep::a_hundred`.
#[cfg(target_os = "linux")]
#[test]
#[cfg_attr(debug_assertions, ignore = "release build only")]
fn a_hundred_thousand_run_sweep_stays_under_300_mb() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = bin()
        .current_dir(dir.path())
        .args(["sweep", "--vehicle", "bmw-i3", "--cycle", "udds", "--no-range"])
        .args(["--set", "body.curb_mass_kg=1000:1500:400", "--set", "driveline.gear_ratio=6:12:250"])
        .args(["--out", "sw"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The child's high-water mark, read until it exits (VmHWM only grows).
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0u64;
    while child.try_wait().unwrap().is_none() {
        if let Ok(s) = std::fs::read_to_string(&status_file)
            && let Some(line) = s.lines().find(|l| l.starts_with("VmHWM:"))
        {
            peak_kb = peak_kb.max(line.split_whitespace().nth(1).unwrap().parse().unwrap());
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(child.wait().unwrap().success());
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("sw/_manifest.json")).unwrap())
            .unwrap();
    assert_eq!((manifest["rows"].as_u64(), manifest["complete"].as_bool()), (Some(100_000), Some(true)));
    assert!(peak_kb > 0 && peak_kb < 300_000, "peak RSS {peak_kb} kB for 100 000 runs");
    eprintln!("peak RSS {peak_kb} kB for 100 000 runs");
}
