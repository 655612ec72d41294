//! Issue 15's rules applied to the newer commands (`xil scale|run|slave`, `fmu`, `sweep`, `perf`,
//! `optimize`, `fit`): every class of bad vehicle file and cycle CSV is exit 2 with one `error:`
//! line naming the file, line and key or column, and nothing in `--out`; a BOM and CRLF load;
//! number flags reach their range checks when negative (`--plant-step -1`, not a clap error),
//! fit's are checked at all (NaN, zero and negative gave exit 0) and named after the flag; a
//! signal leaves `xil run --out` absent. Each failed before its fix where the fix is named in the
//! test. Cheap in a debug build: every refusal comes before any simulation.

use std::path::Path;
use std::process::{Command, Output, Stdio};

fn tractive(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractive")).current_dir(dir).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `args` in `dir` exit 2 with one `error:` line containing every one of `words`, write neither
/// `o` nor `o.fmu` and leave nothing else new in `dir`.
fn refused(dir: &Path, args: &[&str], words: &[&str]) {
    let before = entries(dir);
    let o = tractive(dir, args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    // One line (clap's own errors add a blank line and "For more information, try '--help'.").
    let lines = e.lines().filter(|l| !l.trim().is_empty() && !l.starts_with("For more information")).count();
    assert!(e.starts_with("error: ") && lines == 1, "{args:?}: {e}");
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    for w in words {
        assert!(e.contains(w), "{args:?}: `{w}` not in: {e}");
    }
    assert_eq!(entries(dir), before, "{args:?}: something was written");
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The commands that read a vehicle file, with `V` where its path goes (all write to `o` or
/// `o.fmu` where they write at all; the slave stops after 1 s idle).
const VEHICLE_COMMANDS: [&[&str]; 7] = [
    &["xil", "scale", "--vehicle", "V"],
    &["xil", "run", "--bench", "bench-pmsm", "--cycle", "nedc", "--out", "o", "--vehicle", "V"],
    &[
        "xil",
        "slave",
        "--slave",
        "vehicle",
        "--listen",
        "127.0.0.1:0",
        "--idle-timeout",
        "1",
        "--vehicle",
        "V",
    ],
    &["sweep", "--set", "driveline.gear_ratio=4,5", "--no-range", "--out", "o", "--vehicle", "V"],
    &["perf", "--vehicle", "V"],
    &["optimize", "--vary", "driveline.gear_ratio=4:6", "--minimize", "wh_per_km", "--vehicle", "V"],
    &["fmu", "--out", "o.fmu", "--vehicle", "V"],
];

/// The commands that read a cycle CSV, with `C` where its path goes.
const CYCLE_COMMANDS: [&[&str]; 6] = [
    &["xil", "scale", "--cycle", "C"],
    &["xil", "run", "--vehicle", "muev", "--bench", "bench-pmsm", "--out", "o", "--cycle", "C"],
    &["xil", "slave", "--slave", "driver", "--listen", "127.0.0.1:0", "--idle-timeout", "1", "--cycle", "C"],
    &["sweep", "--set", "driveline.gear_ratio=4,5", "--no-range", "--out", "o", "--cycle", "C"],
    &["perf", "--vehicle", "bmw-i3", "--cycle", "C"],
    &["optimize", "--vary", "driveline.gear_ratio=4:6", "--minimize", "wh_per_km", "--cycle", "C"],
];

fn with(cmd: &[&str], slot: &str, path: &str) -> Vec<String> {
    cmd.iter().map(|a| if *a == slot { path.to_owned() } else { (*a).to_owned() }).collect()
}

#[test]
fn every_bad_vehicle_file_class_is_refused_by_every_newer_command() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let muev = tractive::presets::vehicle_toml("muev").unwrap();
    let line = muev.lines().position(|l| l.starts_with("curb_mass_kg = ")).unwrap() + 1;
    let set_mass =
        |v: &str| {
            muev.lines()
                .map(|l| {
                    if l.starts_with("curb_mass_kg = ") {
                        format!("curb_mass_kg = {v}")
                    } else {
                        l.to_owned()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n")
        };
    let at = format!(":{line}");
    let cases: Vec<(&str, Vec<u8>, Vec<&str>)> = vec![
        (
            "unknown.toml",
            muev.replacen("[body]", "[body]\nfoo_kg = 1.0", 1).into_bytes(),
            vec!["body.foo_kg", "unknown key"],
        ),
        (
            "type.toml",
            set_mass("\"heavy\"").into_bytes(),
            vec![&at, "body.curb_mass_kg", "expected a number"],
        ),
        ("nan.toml", set_mass("nan").into_bytes(), vec![&at, "`body.curb_mass_kg` is not a finite number"]),
        ("inf.toml", set_mass("inf").into_bytes(), vec![&at, "`body.curb_mass_kg` is not a finite number"]),
        ("zero.toml", set_mass("0.0").into_bytes(), vec![&at, "`body.curb_mass_kg` = 0 is out of range"]),
        (
            "negative.toml",
            set_mass("-5.0").into_bytes(),
            vec![&at, "`body.curb_mass_kg` = -5 is out of range"],
        ),
        ("comma.toml", set_mass("180,0").into_bytes(), vec![&at, "decimal comma"]),
        ("empty.toml", Vec::new(), vec!["the file is empty"]),
        ("binary.toml", b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR".to_vec(), vec!["not UTF-8 text (a binary file?)"]),
    ];
    for (name, bytes, _) in &cases {
        std::fs::write(d.join(name), bytes).unwrap();
    }
    std::fs::create_dir(d.join("folder.toml")).unwrap();
    for cmd in VEHICLE_COMMANDS {
        for (name, _, words) in &cases {
            let args = with(cmd, "V", name);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            // The file as the user named it (fmu said "the vehicle file" before).
            refused(d, &args, &[&[*name][..], words].concat());
        }
        let args = with(cmd, "V", "folder.toml");
        refused(d, &args.iter().map(String::as_str).collect::<Vec<_>>(), &["folder.toml", "is a folder"]);
    }
}

#[test]
fn every_bad_cycle_class_is_refused_and_a_bom_and_crlf_load() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: [(&str, &[u8], &[&str]); 7] = [
        ("comma.csv", b"time_s,speed_kmh\n0,0\n1,3,6\n2,3,6\n", &["comma.csv:3", "decimal comma"]),
        (
            "order.csv",
            b"time_s,speed_kmh\n0,0\n2,3.6\n1,3.6\n",
            &["order.csv:4", "`time_s`", "strictly increasing"],
        ),
        (
            "nan.csv",
            b"time_s,speed_kmh\n0,0\n1,NaN\n2,3.6\n",
            &["nan.csv:3", "`speed_kmh`", "not a finite number"],
        ),
        ("unit.csv", b"time_s,speed_furlong\n0,0\n1,1\n", &["unit.csv:1", "`speed_furlong`", "unknown unit"]),
        ("missing.csv", b"time_s\n0\n1\n", &["missing.csv"]),
        ("empty.csv", b"", &["empty.csv", "the file is empty"]),
        ("binary.csv", b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR", &["binary.csv:1", "not valid UTF-8"]),
    ];
    for (name, bytes, _) in &cases {
        std::fs::write(d.join(name), bytes).unwrap();
    }
    std::fs::create_dir(d.join("folder.csv")).unwrap();
    for cmd in CYCLE_COMMANDS {
        for (name, _, words) in &cases {
            let args = with(cmd, "C", name);
            refused(d, &args.iter().map(String::as_str).collect::<Vec<_>>(), words);
        }
        let args = with(cmd, "C", "folder.csv");
        refused(d, &args.iter().map(String::as_str).collect::<Vec<_>>(), &["folder.csv", "is a folder"]);
    }
    // A BOM and CRLF load (the quick ones: xil scale's table and a two-run sweep).
    std::fs::write(d.join("bom.csv"), "\u{feff}time_s,speed_kmh\r\n0,0\r\n1,3.6\r\n2,3.6\r\n").unwrap();
    for cmd in &CYCLE_COMMANDS[..1] {
        let o = tractive(d, &with(cmd, "C", "bom.csv").iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{cmd:?}: {}", stderr(&o));
    }
    let o =
        tractive(d, &with(CYCLE_COMMANDS[3], "C", "bom.csv").iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "sweep: {}", stderr(&o));
    assert!(d.join("o").join("_manifest.json").is_file());
}

#[test]
fn negative_looking_numbers_reach_the_range_checks() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let slave = ["xil", "slave", "--slave", "vehicle", "--vehicle", "muev", "--listen", "127.0.0.1:0"];
    // Before: clap's "unexpected argument '-1' found", naming no flag.
    refused(d, &[&slave[..], &["--plant-step", "-1"]].concat(), &["`--plant-step` = -1 is out of range"]);
    refused(d, &[&slave[..], &["--idle-timeout", "-1"]].concat(), &["`--idle-timeout` = -1 is out of range"]);
    refused(
        d,
        &[&slave[..], &["--idle-timeout", "NaN"]].concat(),
        &["`--idle-timeout` is not a finite number"],
    );
    refused(d, &[&slave[..], &["--slave-id", "-1"]].concat(), &["--slave-id"]);
    refused(d, &["perf", "--accel", "-5:10"], &["`--accel FROM` = -5 is out of range; allowed: [0, 500]"]);
    let opt = ["optimize", "--vary", "driveline.gear_ratio=4:6", "--minimize", "wh_per_km"];
    for f in ["--particles", "--iterations", "--seed"] {
        refused(d, &[&opt[..], &[f, "-1"]].concat(), &[f, "invalid value '-1'"]);
    }
    refused(
        d,
        &["fit", "efficiency-map", "--vehicle", "muev", "--speeds", "-1"],
        &["--speeds", "invalid value '-1'"],
    );
}

#[test]
fn an_optimize_bound_its_key_refuses_is_exit_2_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let opt = ["optimize", "--minimize", "wh_per_km", "--iterations", "1", "--vary"];
    // Before: "no feasible point found (a result, exit 0)".
    refused(
        d,
        &[&opt[..], &["driveline.gear_ratio=-4:5"]].concat(),
        &["`--vary driveline.gear_ratio=-4:5`: MIN", "`driveline.gear_ratio` = -4 is out of range"],
    );
    refused(
        d,
        &[&opt[..], &["driveline.gear_ratio=4:500"]].concat(),
        &["`--vary driveline.gear_ratio=4:500`: MAX", "`driveline.gear_ratio` = 500 is out of range"],
    );
}

#[test]
fn fit_number_flags_are_checked_and_named_after_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ex = |f: &str| {
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/fit")
            .join(f)
            .to_string_lossy()
            .into_owned()
    };
    let dc = [
        "fit".to_owned(),
        "dc-motor".into(),
        "--locked-rotor".into(),
        ex("locked_rotor.csv"),
        "--back-emf".into(),
        ex("back_emf.csv"),
        "--out".into(),
        "o.toml".into(),
    ];
    let dc: Vec<&str> = dc.iter().map(String::as_str).collect();
    // Before: exit 0 for every one of these, the value ignored or used.
    for (flag, zero_ok) in [
        ("--armature-resistance-ohm", false),
        ("--armature-inductance-h", false),
        ("--flux-constant-v-s-per-rad", false),
        ("--coulomb-torque-nm", true),
        ("--viscous-nm-s-per-rad", true),
        ("--rotor-inertia-kgm2", false),
    ] {
        refused(d, &[&dc[..], &[flag, "NaN"]].concat(), &[&format!("`{flag}` is not a finite number")]);
        refused(d, &[&dc[..], &[flag, "-5"]].concat(), &[&format!("`{flag}` = -5 is out of range")]);
        if !zero_ok {
            refused(
                d,
                &[&dc[..], &[flag, "0"]].concat(),
                &[&format!("`{flag}` = 0 is out of range; allowed: > 0")],
            );
        }
    }
    let no_load = ex("no_load.csv");
    refused(
        d,
        &["fit", "flux", "--no-load", &no_load, "--armature-resistance-ohm", "0", "--out", "o.toml"],
        &["`--armature-resistance-ohm` = 0 is out of range"],
    );
    let coast = ex("vehicle_coast_down.csv");
    // Before: "mass_kg = NaN: allowed …", the library's name.
    refused(
        d,
        &["fit", "coast-down", "--input", &coast, "--mass-kg", "NaN"],
        &["`--mass-kg` is not a finite number"],
    );
    refused(
        d,
        &["fit", "coast-down", "--input", &coast, "--mass-kg", "230", "--min-speed-mps", "-1"],
        &["`--min-speed-mps` = -1 is out of range"],
    );
    let pot = ex("potentiometer.csv");
    refused(
        d,
        &[
            "fit",
            "calibration",
            "--input",
            &pot,
            "--x",
            "potentiometer_v",
            "--y",
            "throttle_pct",
            "--degree",
            "9",
        ],
        &["`--degree` = 9 is out of range; allowed: 1 to 6"],
    );
}

/// SIGINT during `xil run --out` (its simulation: NEDC at 10 kHz takes minutes in a debug
/// build) exits 130, says where it stopped and leaves no folder and no staging.
#[cfg(unix)]
#[test]
fn a_signal_during_xil_run_leaves_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let child = Command::new(env!("CARGO_BIN_EXE_tractive"))
        .current_dir(d)
        .args(["xil", "run", "--vehicle", "muev", "--bench", "bench-pmsm", "--cycle", "nedc", "--out", "o"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(e.trim_end().lines().last().unwrap().starts_with("stopped by SIGINT"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(entries(d), Vec::<String>::new(), "nothing left: {e}");
}

/// `[dynamic]` (the dynamic mode's solver, tolerance and step from the file) refuses what it
/// cannot take with exit 2 naming the file and the key, and writes nothing: an unknown solver,
/// a tolerance for a fixed-step solver, a step outside 1e-7…1 s; so does `--solver` on the
/// command line.
#[test]
fn a_bad_dynamic_section_or_solver_flag_is_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let muev = tractive::presets::vehicle_toml("muev").unwrap();
    let cases = [
        ("solver = \"euler\"", "dynamic.solver"),
        ("solver = \"rk4\"\nrtol = 1e-6", "dynamic.rtol"),
        ("solver = \"exp-midpoint\"\nstep_s = -1.0", "dynamic.step_s"),
        ("solver = \"rk4\"\nstep_s = 5.0", "dynamic.step_s"),
    ];
    for (k, (section, key)) in cases.iter().enumerate() {
        let name = format!("car{k}.toml");
        std::fs::write(d.join(&name), format!("{muev}\n[dynamic]\n{section}\n")).unwrap();
        let args = ["run", "--vehicle", &name, "--cycle", "nedc", "--mode", "dynamic", "--out", "o"];
        refused(d, &args, &[&name, key]);
    }
    // clap's own message, which lists the solvers it takes on the lines after.
    let o = tractive(
        d,
        &["run", "--vehicle", "muev", "--cycle", "nedc", "--mode", "dynamic", "--solver", "euler"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: invalid value 'euler' for '--solver"), "{}", stderr(&o));
}
