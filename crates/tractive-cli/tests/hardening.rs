//! The edges a new user finds (issue 15): stdout on a full disk or a closed pipe, flags out of
//! range, output paths that cannot be written, names in any case, messages in the file's words.
//! Each test failed before its fix.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tractive"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn path(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// Commands that print to stdout, one of each kind.
fn printing_commands() -> Vec<Vec<String>> {
    let bench = examples().join("bench");
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    vec![
        s(&["run", "--json", "--no-range"]),
        s(&["run", "--no-range"]),
        s(&["vehicles", "show", "bmw-i3"]),
        s(&["vehicles"]),
        s(&["cycles"]),
        s(&["cycles", "show", "udds"]),
        s(&["--help"]),
        vec![
            "bench".into(),
            "--machine".into(),
            path(&bench.join("pm-dc-rig-motor.toml")),
            "--input".into(),
            path(&bench.join("voltage-step.csv")),
            "--step".into(),
            "1e-3".into(),
        ],
    ]
}

#[cfg(target_os = "linux")]
#[test]
fn stdout_on_a_full_disk_is_an_error_not_a_panic() {
    for args in printing_commands() {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let o = bin().args(&args).stdout(Stdio::from(full)).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
        assert_eq!(
            e.trim_end(),
            "error: cannot write to stdout: No space left on device (os error 28)",
            "{args:?}"
        );
    }
}

#[test]
fn stdout_closed_by_its_reader_is_a_quiet_exit_141() {
    for args in printing_commands() {
        // The reader is gone before the child starts: its first write fails with EPIPE.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = bin().args(&args).stdout(Stdio::from(writer)).stderr(Stdio::piped()).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(141), "{args:?}: {e}");
        assert_eq!(e, "", "{args:?}: nothing on stderr");
    }
}

/// Runs `args` with `--out` into a fresh folder; checks exit 2, one clean `error:` line and
/// nothing written; returns the message.
fn refused(args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = bin().args(args).args(["--out", &path(&out)]).output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert!(e.starts_with("error: ") && e.lines().count() == 1, "{args:?}: {e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{args:?}: nothing written");
    e.trim_end().trim_start_matches("error: ").to_owned()
}

#[test]
fn dynamic_steps_and_tolerances_out_of_range_are_refused_in_run_and_compare() {
    for cmd in [&["run", "--mode", "dynamic"][..], &["compare"]] {
        let with = |extra: &[&str]| refused(&[cmd, extra].concat());
        let dt_range = "`--dt` = {} is out of range; allowed: [1e-7, 1]";
        assert_eq!(with(&["--dt", "0"]), dt_range.replace("{}", "0"), "{cmd:?}");
        assert_eq!(with(&["--dt=-1"]), dt_range.replace("{}", "-1"), "{cmd:?}");
        assert_eq!(
            with(&["--dt", "-1"]),
            dt_range.replace("{}", "-1"),
            "{cmd:?}: a negative value, not a clap error"
        );
        assert_eq!(with(&["--dt", "NaN"]), "`--dt` is not a finite number", "{cmd:?}");
        assert_eq!(with(&["--dt", "1e6"]), dt_range.replace("{}", "1000000"), "{cmd:?}");
        assert_eq!(with(&["--sample", "-1"]), "`--sample` = -1 is out of range; allowed: [0, 3600]");
        assert_eq!(with(&["--sample", "inf"]), "`--sample` is not a finite number");
        let e = with(&["--rtol", "NaN"]);
        assert!(e.contains("`--rtol` applies to --solver dopri5 and rodas4 only"), "{cmd:?}: {e}");
        assert_eq!(with(&["--solver", "dopri5", "--rtol", "NaN"]), "`--rtol` is not a finite number");
        assert_eq!(
            with(&["--solver", "rodas4", "--rtol", "0.5"]),
            "`--rtol` = 0.5 is out of range; allowed: [1e-12, 0.01]"
        );
    }
}

#[test]
fn a_quasi_static_step_that_changes_the_distance_is_refused_or_warned() {
    // NEDC is 11.013 km; at 1e6 s it is two points (0 km), at 500 s four (6.611 km).
    let e = refused(&["run", "--dt", "1e6"]);
    assert!(
        e.starts_with("--dt 1000000 resamples nedc to 2 points") && e.contains("to 0.000 km (-100.00 %)"),
        "{e}"
    );
    assert!(e.contains("allowed: a step that keeps the distance within 1 %"), "{e}");
    let e = refused(&["run", "--dt", "500"]);
    assert!(e.contains("from 11.013 km to 6.611 km (-39.97 %)"), "{e}");
    for (dt, why) in [("0", "> 0"), ("-1", "> 0")] {
        assert_eq!(refused(&["run", "--dt", dt]), format!("`--dt` = {dt} is out of range; allowed: {why}"));
    }
    assert_eq!(
        refused(&["run", "--dt", "1e-9"]),
        "`--dt` = 1e-9 is out of range; allowed: duration/--dt < 10000000 samples"
    );
    // 5 s changes NEDC's distance by +0.14 %: a warning, and the run goes on.
    let o = bin().args(["run", "--no-range", "--dt", "5"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("warning: --dt 5 resamples nedc to 237 points"), "{}", stderr(&o));
    assert!(stderr(&o).contains("(+0.14 %)"), "{}", stderr(&o));
    // 0.5 s keeps it exactly: no word.
    let o = bin().args(["run", "--no-range", "--dt", "0.5"]).output().unwrap();
    assert!(o.status.success() && o.stderr.is_empty(), "{}", stderr(&o));
    // The dynamic mode's flags do not apply.
    assert_eq!(refused(&["run", "--rtol", "1e-6"]), "--rtol applies to --mode dynamic only");
}

#[test]
fn errors_name_the_flag_typed_not_the_library_argument() {
    assert_eq!(refused(&["run", "--scale", "0"]), "`--scale` = 0 is out of range; allowed: (0, 100]");
    assert_eq!(refused(&["run", "--scale", "-2"]), "`--scale` = -2 is out of range; allowed: (0, 100]");
    assert_eq!(refused(&["run", "--scale", "1e300"]), "`--scale` = 1e300 is out of range; allowed: (0, 100]");
    assert_eq!(refused(&["run", "--repeat", "0"]), "`--repeat` = 0 is out of range; allowed: >= 1");
    assert_eq!(
        refused(&["run", "--repeat", "99999999"]),
        "`--repeat` = 99999999 is out of range; allowed: --repeat·len <= 10000000 samples (len = 1181)"
    );
    assert_eq!(
        refused(&["run", "--soc0", "2"]),
        "`--soc0` = 2 is out of range; allowed: [0.08, 0.95] (the vehicle's battery.soc_min to battery.soc_max)"
    );
    assert!(refused(&["compare", "--soc0", "-1"]).starts_with("`--soc0` = -1 is out of range"));
}

#[test]
fn bench_flags_follow_the_same_rules() {
    let bench = examples().join("bench");
    let (m, i) = (path(&bench.join("pm-dc-rig-motor.toml")), path(&bench.join("voltage-step.csv")));
    let with = |extra: &[&str]| refused(&[&["bench", "--machine", &m, "--input", &i][..], extra].concat());
    assert!(with(&["--rtol", "NaN"]).contains("`--rtol` applies to --solver dopri5 and rodas4 only"));
    assert_eq!(with(&["--solver", "dopri5", "--rtol", "NaN"]), "`--rtol` is not a finite number");
    assert_eq!(with(&["--step", "-1"]), "`--step` = -1 is out of range; allowed: [1e-8, 1]");
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs `args` in `dir`.
fn tractive_in(dir: &Path, args: &[&str]) -> Output {
    bin().current_dir(dir).args(args).output().unwrap()
}

#[test]
fn output_paths_are_checked_before_the_run_and_nothing_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("afile"), "x").unwrap();
    std::fs::create_dir(d.join("folder")).unwrap();
    // A long dynamic run (minutes in a debug build): each refusal comes before it starts.
    let long = ["run", "--mode", "dynamic", "--cycle", "wltc3b", "--repeat", "10"];
    for (extra, message) in [
        (&["--out", "afile"][..], "--out afile: is a file, not a folder"),
        (&["--out", "afile/sub"], "--out afile/sub: {d}/afile is a file, not a folder"),
        (&["--plot", "afile"], "--plot afile: is a file, not a folder"),
        (&["--report", "folder"], "--report folder: is a folder; give a file name, e.g. folder/report.html"),
        (
            &["--out", "res", "--plot", "/proc/x/p"],
            "--plot /proc/x/p: cannot create a folder in /proc: No such file or directory (os error 2)",
        ),
        (&["--out", "res", "--plot", "res"], "--plot res: is also given to --out"),
        (&["--out", "."], "--out .: is the current folder or above it; name a folder inside it"),
    ] {
        let started = std::time::Instant::now();
        let o = tractive_in(d, &[&long[..], extra].concat());
        assert!(started.elapsed().as_secs() < 10, "{extra:?}: refused only after the run");
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {}", stderr(&o));
        let root = d.canonicalize().unwrap();
        assert_eq!(
            stderr(&o).trim_end(),
            format!("error: {}", message.replace("{d}", &path(&root))),
            "{extra:?}"
        );
        assert_eq!(names(d), ["afile", "folder"], "{extra:?}: nothing written, no staging left");
        assert!(names(&d.join("folder")).is_empty());
    }
    // bench checks its --out the same way.
    let bench = examples().join("bench");
    let (m, i) = (path(&bench.join("pm-dc-rig-motor.toml")), path(&bench.join("voltage-step.csv")));
    let o = tractive_in(d, &["bench", "--machine", &m, "--input", &i, "--out", "afile"]);
    assert_eq!(stderr(&o).trim_end(), "error: --out afile: is a file, not a folder");
}

#[test]
fn a_rerun_replaces_the_run_folder_whole() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |extra: &[&str]| {
        let o = tractive_in(d, &[&["run", "--no-range", "--out", "res"][..], extra].concat());
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    };
    run(&[]);
    assert_eq!(names(&d.join("res")), ["summary.json", "timeseries.csv", "timeseries.parquet"]);
    // Parquet only: the CSV of the first run does not stay beside it.
    run(&["--format", "parquet", "--cycle", "udds"]);
    assert_eq!(names(&d.join("res")), ["summary.json", "timeseries.parquet"]);
    let summary = std::fs::read_to_string(d.join("res/summary.json")).unwrap();
    assert!(summary.contains("\"cycle\": \"udds\""), "{summary}");
    // With a report and plots inside it, and again without the plots: they go with the folder.
    run(&["--report", "res/r.html", "--plot", "res/plots"]);
    assert_eq!(
        names(&d.join("res")),
        ["plots", "r.html", "summary.json", "timeseries.csv", "timeseries.parquet"]
    );
    run(&["--report", "res/r.html", "--format", "csv"]);
    assert_eq!(names(&d.join("res")), ["r.html", "summary.json", "timeseries.csv"]);
    assert_eq!(names(d), ["res"], "no staging or earlier folder left beside it");
    // A file tractive does not write is not deleted: the run is refused before it starts.
    std::fs::write(d.join("res/notes.txt"), "mine").unwrap();
    let o = tractive_in(d, &["run", "--out", "res", "--report", "res/r.html"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--out res: holds `notes.txt`, which tractive does not write there"),
        "{}",
        stderr(&o)
    );
    assert_eq!(names(&d.join("res")), ["notes.txt", "r.html", "summary.json", "timeseries.csv"]);
    // compare's folder too.
    let short = path(&short_cycle(d));
    for _ in 0..2 {
        let o = tractive_in(d, &["compare", "--cycle", &short, "--out", "cmp"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(names(&d.join("cmp")), ["compare.json", "dynamic", "quasi_static"]);
    assert_eq!(names(&d.join("cmp/dynamic")), ["summary.json", "timeseries.csv", "timeseries.parquet"]);
}

/// The first 40 s of UDDS, as a cycle file in `dir`.
fn short_cycle(dir: &Path) -> PathBuf {
    let udds = tractive::cycle::DriveCycle::builtin("udds").unwrap();
    let mut text = String::from("time_s,speed_mps\n");
    for k in 0..=40 {
        text.push_str(&format!("{},{}\n", udds.time_s()[k], udds.speed_mps()[k]));
    }
    let p = dir.join("udds40.csv");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn concurrent_runs_into_one_folder_never_mix() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for trial in 0..6 {
        let spawn = |cycle: &str, format: &str| {
            bin()
                .current_dir(d)
                .args(["run", "--no-range", "--cycle", cycle, "--format", format, "--out", "res"])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        // Different formats: written file by file, any order of the two would leave a mix.
        let (a, b) = (spawn("udds", "csv"), spawn("nedc", "parquet"));
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        assert!(a.status.success() || b.status.success(), "{trial}: {} {}", stderr(&a), stderr(&b));
        for o in [&a, &b] {
            assert!(
                o.status.success() || stderr(o).contains("another run wrote it at the same time"),
                "{}",
                stderr(o)
            );
        }
        // Whichever run landed last, the folder is all its own.
        let summary = std::fs::read_to_string(d.join("res/summary.json")).unwrap();
        let files = names(&d.join("res"));
        if summary.contains("\"cycle\": \"udds\"") {
            assert_eq!(files, ["summary.json", "timeseries.csv"], "{trial}");
            let rows = std::fs::read_to_string(d.join("res/timeseries.csv")).unwrap().lines().count() - 1;
            assert_eq!(rows, 1370, "{trial}");
        } else {
            assert!(summary.contains("\"cycle\": \"nedc\""), "{summary}");
            assert_eq!(files, ["summary.json", "timeseries.parquet"], "{trial}");
        }
        assert_eq!(names(d), ["res"], "{trial}: nothing left beside it");
    }
}

#[test]
fn names_are_case_insensitive() {
    let o =
        bin().args(["run", "--vehicle", "MUEV", "--cycle", "UDDS", "--no-range", "--json"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let lower =
        bin().args(["run", "--vehicle", "muev", "--cycle", "udds", "--no-range", "--json"]).output().unwrap();
    assert_eq!(o.stdout, lower.stdout, "the same run");
    let show = |name: &str| bin().args(["vehicles", "show", name]).output().unwrap();
    let (upper, lower) = (show("Bmw-I3"), show("bmw-i3"));
    assert!(upper.status.success(), "{}", stderr(&upper));
    assert_eq!(upper.stdout, lower.stdout);
    let o = bin().args(["cycles", "show", "NEDC"]).output().unwrap();
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("nedc"));
    // The choices of --mode, --format and --solver too.
    let dir = tempfile::tempdir().unwrap();
    let out = path(&dir.path().join("res"));
    let o = bin()
        .args(["run", "--mode", "Quasi-Static", "--format", "CSV", "--out", &out, "--no-range"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(names(&dir.path().join("res")), ["summary.json", "timeseries.csv"]);
}

#[test]
fn top_level_help_says_what_the_tool_does_with_examples() {
    let o = bin().arg("--help").output().unwrap();
    assert!(o.status.success());
    let h = String::from_utf8_lossy(&o.stdout);
    assert!(h.starts_with("Simulates an electric vehicle's powertrain over a drive cycle"), "{h}");
    assert!(!h.contains("command-line tool"), "{h}");
    assert!(h.contains("Examples:\n  tractive run "), "{h}");
    assert!(h.matches("\n  tractive ").count() >= 3, "three examples or more: {h}");
}

/// A preset with one line replaced, written as `car.toml` in `dir`; the 1-based line of `from`.
fn edited(dir: &Path, preset: &str, from: &str, to: &str) -> (PathBuf, usize) {
    let text = tractive::presets::vehicle_toml(preset).unwrap();
    let at = text.find(from).unwrap_or_else(|| panic!("{preset} has `{from}`"));
    let p = dir.join("car.toml");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    (p, text[..at].matches('\n').count() + 1)
}

#[test]
fn toml_type_errors_name_the_key_and_the_kinds_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let err = |preset: &str, from: &str, to: &str| {
        let (p, line) = edited(dir.path(), preset, from, to);
        let e = refused(&["run", "--vehicle", &path(&p)]);
        for rust in ["f64", "u32", "invalid type", "sequence"] {
            assert!(!e.contains(rust), "Rust words in `{e}`");
        }
        let rest = e.split_once(&format!("car.toml:{line}")).unwrap_or_else(|| panic!("line {line}: {e}")).1;
        // Column (where the parser gave one), then the message.
        rest.trim_start_matches(|c: char| c == ':' || c.is_ascii_digit()).trim().to_owned()
    };
    assert_eq!(
        err("bmw-i3", "curb_mass_kg = 1195.0", "curb_mass_kg = \"heavy\""),
        "body.curb_mass_kg: expected a number, found the string \"heavy\""
    );
    assert_eq!(
        err("bmw-i3", "cells_in_series = 96", "cells_in_series = 96.5"),
        "battery.cells_in_series: expected a non-negative whole number, found the number 96.5"
    );
    assert_eq!(
        err("bmw-i3", "soc = [0.0,", "soc = [0.0, [1],"),
        "battery.cell.ocv.soc[1]: expected a number, found an array"
    );
    // Inside a tagged table (`[motor]`, `model = …`) the parser points only at the table.
    assert_eq!(
        err("muev", "field_resistance_ohm = 1.35", "field_resistance_ohm = true"),
        "motor.field_resistance_ohm: expected a number, found true"
    );
    assert_eq!(
        err("bmw-i3", "payload_mass_kg = 100.0", "curb_mass_kg = 3.0\npayload_mass_kg = 100.0"),
        "body.curb_mass_kg: the key is set twice"
    );
    assert_eq!(
        err("bmw-i3", "payload_mass_kg = 100.0", "curb_mass_kg.x = 3.0\npayload_mass_kg = 100.0"),
        "body.curb_mass_kg: is a number, so the dotted key body.curb_mass_kg.x cannot add a key to it"
    );
}

#[cfg(unix)]
#[test]
fn sigint_and_sigterm_leave_the_folder_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // An earlier run's folder, which an interrupted run must leave as it was.
    let o = tractive_in(d, &["run", "--no-range", "--out", "res"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let earlier = std::fs::read_to_string(d.join("res/summary.json")).unwrap();
    // The i3 with eight strings, so that its pack lasts the 1199 km (one string is empty after
    // 209 km, and the run would stop there before the signal comes).
    let big = tractive::presets::vehicle_toml("bmw-i3").unwrap().replacen(
        "strings_in_parallel = 1",
        "strings_in_parallel = 8",
        1,
    );
    let files_dir = tempfile::tempdir().unwrap();
    let big_path = files_dir.path().join("big.toml");
    std::fs::write(&big_path, big).unwrap();
    let big_path = big_path.to_string_lossy().into_owned();
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        for writing in [false, true] {
            // UDDS × 100: seconds of simulation, its 137 000 rows written as they come.
            let child = bin()
                .current_dir(d)
                .args([
                    "run",
                    "--no-range",
                    "--vehicle",
                    &big_path,
                    "--cycle",
                    "udds",
                    "--repeat",
                    "100",
                    "--out",
                    "res",
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let started = std::time::Instant::now();
            // Until the staging folder appears beside `res` (the run has begun: a loaded machine
            // can take longer than any fixed sleep to read the files), then a little longer
            // when not `writing`, into the simulation.
            while !names(d).iter().any(|n| n.starts_with(".res.tractive-")) {
                assert!(started.elapsed().as_secs() < 120, "no staging folder appeared");
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            if !writing {
                std::thread::sleep(std::time::Duration::from_millis(300));
            }
            let pid = child.id().to_string();
            assert!(Command::new("kill").args([&format!("-{signal}"), &pid]).status().unwrap().success());
            let o = child.wait_with_output().unwrap();
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(code), "SIG{signal}, writing {writing}: {e}");
            // The rows stream into the staging as they arrive (bounded memory), so the writing
            // starts with the simulation; the line says how far it got, of UDDS × 100 (100 laps of 1370 s, less the first sample).
            let (t, span) = crate::signals::stopped_at(&e, signal)
                .unwrap_or_else(|| panic!("SIG{signal}, writing {writing}: no time said: {e}"));
            assert_eq!(span, 136_999.0, "{e}");
            assert!((0.0..span).contains(&t), "{e}");
            assert_eq!(names(d), ["res"], "SIG{signal}, writing {writing}: no staging left");
            assert_eq!(names(&d.join("res")), ["summary.json", "timeseries.csv", "timeseries.parquet"]);
            assert_eq!(std::fs::read_to_string(d.join("res/summary.json")).unwrap(), earlier);
        }
    }
}

/// `compare`, `bench` and `rig simulate` say where a signal stopped them too: the simulated time
/// of the run (or pass) under way and its span, and that `--out` was not written.
#[cfg(unix)]
#[test]
#[cfg_attr(
    not(debug_assertions),
    ignore = "debug build only: a release build finishes the 2 s bench before the signal comes (seen in release: \"stopped by SIGINT after the simulation\")"
)]
fn a_signal_says_where_compare_bench_and_rig_simulate_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/bench");
    let (machine, input) =
        (path(&examples.join("muev-motor.toml")), path(&examples.join("voltage-step.csv")));
    let cases: [(&[&str], &str); 3] = [
        (&["compare", "--vehicle", "muev", "--cycle", "udds", "--out", "res"], "(MUEV go-kart on udds, "),
        (
            &["bench", "--machine", &machine, "--input", &input, "--step", "1e-6", "--out", "res"],
            "on the bench",
        ),
        (
            &["rig", "simulate", "--vehicle", "elba", "--rig", "elba-rig", "--cycle", "nedc", "--out", "res"],
            "(KTH ELBA over nedc, on the ",
        ),
    ];
    for (args, what) in cases {
        let child =
            bin().current_dir(d).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        // `compare` streams its rows: once its staging folder is there (the files are read, the
        // run begins; a loaded machine takes longer than any fixed sleep), a little into the
        // simulation. `bench` and `rig simulate` stage their files after it: a fixed wait.
        let started = std::time::Instant::now();
        while args[0] == "compare" && !names(d).iter().any(|n| n.starts_with(".res.tractive-")) {
            assert!(started.elapsed().as_secs() < 120, "{args:?}: no staging folder appeared");
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let pid = child.id().to_string();
        assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
        let o = child.wait_with_output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(130), "{args:?}: {e}");
        let (t, span) = crate::signals::stopped_at(&e, "INT").unwrap_or_else(|| panic!("{args:?}: {e}"));
        assert!((0.0..=span).contains(&t) && e.contains(what), "{args:?}: {e}");
        assert!(names(d).is_empty(), "{args:?}: {:?}", names(d));
    }
}

#[test]
fn implausible_values_are_refused_with_key_value_and_range() {
    let dir = tempfile::tempdir().unwrap();
    // The three: each gave an impossible result with exit 0.
    for (from, to, key, range) in [
        ("capacity_ah = 60.0", "capacity_ah = 1e-9", "battery.cell.capacity_ah` = 1e-9", "[0.01, 5000]"),
        ("curb_mass_kg = 1195.0", "curb_mass_kg = 1e300", "body.curb_mass_kg` = 1e300", "[5, 60000]"),
        ("wheel_radius_m = 0.3396", "wheel_radius_m = 1e-9", "body.wheel_radius_m` = 1e-9", "[0.04, 1.5]"),
    ] {
        let (p, line) = edited(dir.path(), "bmw-i3", from, to);
        for mode in ["quasi-static", "dynamic"] {
            let e = refused(&["run", "--vehicle", &path(&p), "--mode", mode]);
            assert!(e.contains(&format!("car.toml:{line}")), "{e}");
            assert!(e.contains(key) && e.ends_with(&format!("is out of range; allowed: {range}")), "{e}");
        }
    }
}

/// A BMW i3 whose 60 Ah cells hold 1 Ah: empty within the first minutes of UDDS.
fn tiny_battery(dir: &Path) -> PathBuf {
    edited(dir, "bmw-i3", "capacity_ah = 60.0", "capacity_ah = 1.0").0
}

#[test]
fn an_empty_battery_stops_the_run_cleanly_and_says_when() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let car = tiny_battery(d);
    let o = tractive_in(d, &["run", "--vehicle", &path(&car), "--cycle", "udds", "--json", "--out", "res"]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let t = s["battery_empty_at_s"].as_f64().unwrap_or_else(|| panic!("no battery_empty_at_s: {s}"));
    assert!(e.contains(&format!("ran its battery empty at {t:.1} s")), "{e}");
    // It stopped there: SOC never below 0, the distance short of the cycle's, the duration t.
    let soc = s["soc_final"].as_f64().unwrap();
    assert!((0.0..0.01).contains(&soc), "soc_final {soc}");
    assert!(s["distance_km"].as_f64().unwrap() < 0.9 * s["cycle_distance_km"].as_f64().unwrap());
    assert!((s["duration_s"].as_f64().unwrap() - t).abs() < 1e-9, "{s}");
    // The range estimate stopped at the floor, well before the empty battery.
    assert_eq!(s["range_stop"], "soc_floor");
    // The time series ends at t, its last SOC the summary's.
    let csv = std::fs::read_to_string(d.join("res/timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> =
        csv.lines().last().unwrap().split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
    let col = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    assert!((col("time_s") - t).abs() < 1e-9 && (col("soc") - soc).abs() < 1e-12, "{:?}", last);
    // The dynamic mode stops too.
    let short = d.join("udds300.csv");
    let udds = tractive::cycle::DriveCycle::builtin("udds").unwrap();
    let mut text = String::from("time_s,speed_mps\n");
    for k in 0..=300 {
        text.push_str(&format!("{},{}\n", udds.time_s()[k], udds.speed_mps()[k]));
    }
    std::fs::write(&short, text).unwrap();
    let o = tractive_in(
        d,
        &["run", "--vehicle", &path(&car), "--cycle", &path(&short), "--mode", "dynamic", "--json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let t = s["battery_empty_at_s"].as_f64().unwrap_or_else(|| panic!("dynamic: no battery_empty_at_s: {s}"));
    // One step's charge below zero at most: 300 A for a 1 ms step from 1 Ah is 8e-5.
    assert!(t < 300.0 && s["soc_final"].as_f64().unwrap() > -1e-4, "{s}");
}

#[test]
fn a_range_beyond_the_lap_limit_gives_up_at_once_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let (p, _) = edited(dir.path(), "muev", "strings_in_parallel = 1", "strings_in_parallel = 2000");
    std::fs::write(
        &p,
        std::fs::read_to_string(&p).unwrap().replacen("capacity_ah = 44.0", "capacity_ah = 5000.0", 1),
    )
    .unwrap();
    let started = std::time::Instant::now();
    let o = bin().args(["run", "--vehicle", &path(&p), "--cycle", "udds", "--json"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (&s["range_stop"], &s["range_laps"], &s["range_km"]),
        (&"beyond_lap_limit".into(), &1.into(), &serde_json::Value::Null)
    );
    // One lap, not 10 000 (which took minutes in a debug build).
    assert!(started.elapsed().as_secs() < 30);
    // The run's own extrapolation is there, labelled: SOC drop per km to the floor.
    assert!(s["range_extrapolated_km"].as_f64().unwrap() > 10_000.0 * s["distance_km"].as_f64().unwrap());
}

#[test]
fn a_dynamic_run_prints_its_step() {
    let dir = tempfile::tempdir().unwrap();
    let cycle = short_cycle(dir.path());
    let o = bin()
        .args(["run", "--vehicle", "muev", "--cycle", &path(&cycle), "--mode", "dynamic"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let first = String::from_utf8_lossy(&o.stdout).lines().next().unwrap().to_owned();
    // The MUEV's windings allow 0.318 ms (docs/machines-dc.md and the README round it to 0.32).
    assert!(first.ends_with("(dynamic, step 0.318 ms)"), "{first}");
}

/// When stderr is not a terminal (here a pipe), a run that takes longer than the notice delay
/// says so once and says when it ends; a short run under the 5 s default says nothing, and a
/// delay that is not a number of seconds is said and the default kept (issue 15: runs of
/// 20-40 s showed nothing in a log). `TRACTIVE_NOTICE_AFTER_S=0` makes every run due.
#[test]
fn a_run_longer_than_the_notice_delay_says_when_it_starts_and_ends_in_a_log() {
    let run = |env: Option<&str>| {
        let mut c = bin();
        c.args(["run", "--vehicle", "bmw-i3", "--cycle", "udds", "--repeat", "4", "--no-range"]);
        if let Some(v) = env {
            c.env("TRACTIVE_NOTICE_AFTER_S", v);
        } else {
            c.env_remove("TRACTIVE_NOTICE_AFTER_S");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let due = run(Some("0"));
    assert!(
        due.contains("tractive: BMW i3 (60 Ah) on udds x4") && due.contains("still running after 0 s\n"),
        "{due}"
    );
    assert!(due.contains("finished in"), "{due}");
    let quiet = run(None);
    assert!(!quiet.contains("still running") && !quiet.contains("finished in"), "{quiet}");
    let bad = run(Some("soon"));
    assert!(bad.contains("TRACTIVE_NOTICE_AFTER_S=soon is not a number of seconds ≥ 0; using 5 s"), "{bad}");
    assert!(!bad.contains("still running"), "{bad}");
}

/// 10 million rows to Parquet stay within 500 MB (4.6 GB before the rows streamed). Release only:
/// `cargo test --release -p tractive-cli --test integration hardening::ten_million`.
#[cfg(target_os = "linux")]
#[test]
#[cfg_attr(debug_assertions, ignore = "release build only")]
fn ten_million_rows_to_parquet_stay_within_500_mb() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // An i3 with 2000 strings, so the battery lasts the 7299 laps.
    let (car, _) = edited(d, "bmw-i3", "strings_in_parallel = 1", "strings_in_parallel = 2000");
    let peak_kb = peak_rss_kb(d, &["--format", "parquet", "--out", "res"], &car);
    let rows = tractive::cycle::DriveCycle::builtin("udds").unwrap().len() * 7299 - 7298;
    assert!(rows > 9_990_000, "{rows}");
    assert!(peak_kb > 0 && peak_kb < 500_000, "peak RSS {peak_kb} kB for {rows} rows");
    eprintln!("peak RSS {peak_kb} kB for {rows} rows");
}

/// The same 10 million rows with `--report` and `--plot` as well stay within 500 MB (they held
/// every row before, 0.55 kB a row: 5.5 GB). Release only:
/// `cargo test --release -p tractive-cli --test integration hardening::ten_million`.
#[cfg(target_os = "linux")]
#[test]
#[cfg_attr(debug_assertions, ignore = "release build only")]
fn ten_million_rows_with_a_report_and_plots_stay_within_500_mb() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (car, _) = edited(d, "bmw-i3", "strings_in_parallel = 1", "strings_in_parallel = 2000");
    let args = ["--format", "parquet", "--out", "res", "--report", "r.html", "--plot", "p"];
    let peak_kb = peak_rss_kb(d, &args, &car);
    let html = std::fs::read_to_string(d.join("r.html")).unwrap();
    assert!(html.len() < 20_000_000, "report {} bytes", html.len());
    assert!(d.join("p").join("speed.png").is_file());
    assert!(peak_kb > 0 && peak_kb < 500_000, "peak RSS {peak_kb} kB with --report --plot");
    eprintln!("peak RSS {peak_kb} kB with --report --plot, report {} bytes", html.len());
}

/// The peak RSS (VmHWM) of `tractive run` of `car` over UDDS × 7299 (10 M rows) with `args`.
#[cfg(target_os = "linux")]
fn peak_rss_kb(d: &Path, args: &[&str], car: &Path) -> u64 {
    let mut child = bin()
        .current_dir(d)
        .args(["run", "--no-range", "--vehicle", &path(car), "--cycle", "udds", "--repeat", "7299"])
        .args(args)
        .stdout(Stdio::null())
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
    peak_kb
}

/// `tractive cycles` fits a terminal: it was 200 columns wide with each source as the table's last
/// column; the sources are listed under it, wrapped at 100.
#[test]
fn the_cycle_listing_fits_in_100_columns() {
    let o = bin().arg("cycles").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let widest = text.lines().map(|l| l.chars().count()).max().unwrap();
    assert!(widest <= 100, "{widest} columns:\n{text}");
    for b in tractive::cycle::DriveCycle::builtins() {
        // Every source is there, as words (a long one wraps).
        let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(flat.contains(&format!("{} {}", b.name, b.description)), "{}", b.name);
    }
}
