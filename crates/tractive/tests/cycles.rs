//! Drive cycles: built-in cycles against their published figures (UN ECE R83, UN GTR 15, EPA),
//! transforms, grade profiles and CSV import errors.
//!
//! Check-only reference files (US06, Artemis, the NEDC CSV) are read from
//! `../../../shared/data/cycles/` relative to the crate when present; a clone without that folder
//! skips those tests with a message.

use std::io::Write;
use std::path::{Path, PathBuf};

use tractive::cycle::{CycleError, DriveCycle, GradeProfile};

const KMH_PER_MPS: f64 = 3.6;

fn shared(file: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/cycles").join(file);
    if p.exists() {
        Some(p)
    } else {
        // Straight to stderr, past the test harness's capture, so the skip shows in every run
        // (the file is check-only data, not committable: ../shared/data/cycles/SOURCES.md).
        std::io::Write::write_all(
            &mut std::io::stderr(),
            format!("SKIPPED: reference file {} not present\n", p.display()).as_bytes(),
        )
        .expect("stderr");
        None
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Published figures (SOURCES.md §1): name, duration s, distance km, max km/h.
const PUBLISHED: [(&str, f64, f64, f64); 7] = [
    ("nedc", 1180.0, 11.007, 120.0),
    ("wltc1", 1611.0, 11.428, 64.4),
    ("wltc2", 1800.0, 22.649, 123.1),
    ("wltc3a", 1800.0, 23.194, 131.3),
    ("wltc3b", 1800.0, 23.266, 131.3),
    ("udds", 1369.0, 11.99, 91.25),
    ("hwfet", 765.0, 16.51, 96.4),
];

#[test]
fn builtins_match_published_duration_distance_and_max_speed() {
    // Every standard built-in has published figures; `euv-route` is generated (tests/dynamics_parts.rs).
    assert_eq!(DriveCycle::builtins().len(), PUBLISHED.len() + 1);
    assert!(DriveCycle::builtins().iter().any(|b| b.name == "euv-route"));
    println!("cycle   | duration s (pub) | distance km (pub)  | max km/h (pub)");
    for (name, duration, km, vmax) in PUBLISHED {
        let c = DriveCycle::builtin(name).unwrap();
        let s = c.stats();
        let (got_km, got_vmax) = (s.distance_m / 1000.0, s.max_speed_mps * KMH_PER_MPS);
        println!(
            "{name:7} | {:6} ({duration:6}) | {got_km:8.4} ({km:6.3}) | {got_vmax:6.2} ({vmax:6.2}) \
             | idle {:.3}, stops {}, a_max {:.3}, d_max {:.3}, PKE {:.4}",
            s.duration_s,
            s.idle_fraction,
            s.stops,
            s.max_acceleration_mps2,
            s.max_deceleration_mps2,
            s.positive_kinetic_energy_mps2
        );
        assert_eq!(c.duration_s(), duration, "{name}");
        assert_eq!(c.len(), duration as usize + 1, "{name}");
        assert!(rel(got_km, km) < 1e-3, "{name}: {got_km} km vs {km}");
        assert!(rel(got_vmax, vmax) < 1e-3, "{name}: {got_vmax} km/h vs {vmax}");
        assert!(DriveCycle::builtins().iter().any(|b| b.name == name));
    }
}

#[test]
fn wltc_checksums_match_gtr15() {
    for (name, checksum) in [("wltc1", 41139.6), ("wltc2", 81536.9), ("wltc3a", 83496.9), ("wltc3b", 83758.6)]
    {
        let c = DriveCycle::builtin(name).unwrap();
        let sum: f64 = c.speed_mps().iter().map(|v| v * KMH_PER_MPS).sum();
        assert!((sum - checksum).abs() < 0.1, "{name}: {sum} vs {checksum}");
    }
}

#[test]
fn nedc_generated_in_code_equals_the_reference_file() {
    let Some(path) = shared("nedc.csv") else {
        return;
    };
    let file = DriveCycle::from_csv_path(&path).unwrap();
    let nedc = DriveCycle::builtin("nedc").unwrap();
    assert_eq!(nedc.len(), 1181);
    assert_eq!(file.time_s(), nedc.time_s());
    for (i, (a, b)) in nedc.speed_mps().iter().zip(file.speed_mps()).enumerate() {
        let (mine, theirs) = (a * KMH_PER_MPS, b * KMH_PER_MPS);
        // The file is written with 6 decimals: the generated trace rounded the same way is
        // equal to 1e-9 km/h, and unrounded within half a unit of the 6th decimal.
        let rounded = (mine * 1e6).round() / 1e6;
        assert!((rounded - theirs).abs() < 1e-9, "t = {i} s: {mine} vs {theirs}");
        assert!((mine - theirs).abs() <= 5e-7 + 1e-9, "t = {i} s: {mine} vs {theirs}");
    }
}

#[test]
fn embedded_epa_files_equal_the_reference_files() {
    for name in ["udds", "hwfet"] {
        let Some(path) = shared(&format!("{name}.csv")) else {
            return;
        };
        assert_eq!(DriveCycle::from_csv_path(&path).unwrap(), DriveCycle::builtin(name).unwrap());
    }
}

#[test]
fn resampling_to_a_tenth_of_a_second_keeps_the_distance() {
    for b in DriveCycle::builtins() {
        let c = DriveCycle::builtin(b.name).unwrap();
        let r = c.resampled(0.1).unwrap();
        assert_eq!(r.len(), (c.duration_s() * 10.0).round() as usize + 1, "{}", b.name);
        assert_eq!(r.time_s().last(), c.time_s().last());
        let (d0, d1) = (c.stats().distance_m, r.stats().distance_m);
        assert!(rel(d1, d0) < 1e-9, "{}: {d1} vs {d0}", b.name);
        assert!(rel(r.stats().max_speed_mps, c.stats().max_speed_mps) < 1e-12);
    }
}

#[test]
fn repeating_and_scaling_scale_the_distance() {
    let udds = DriveCycle::builtin("udds").unwrap();
    let d = udds.stats().distance_m;
    let three = udds.repeated(3).unwrap();
    assert!(rel(three.stats().distance_m, 3.0 * d) < 1e-12);
    assert_eq!(three.len(), 3 * udds.len());
    assert_eq!(three.duration_s(), 3.0 * 1369.0 + 2.0);
    assert!(three.time_s().windows(2).all(|w| w[1] > w[0]));
    let slow = udds.scaled(1.0 / 3.0).unwrap();
    assert!(rel(slow.stats().distance_m, d / 3.0) < 1e-12);
    assert_eq!(slow.duration_s(), udds.duration_s());
}

#[test]
fn us06_reference_file_loads_in_kmh() {
    let Some(path) = shared("us06.csv") else {
        return;
    };
    let c = DriveCycle::load(path.to_str().unwrap()).unwrap();
    assert_eq!(c.name(), "us06");
    let s = c.stats();
    assert_eq!(s.duration_s, 600.0);
    assert!(rel(s.distance_m / 1000.0, 12.8876) < 1e-4, "{}", s.distance_m);
    assert!((s.max_speed_mps * KMH_PER_MPS - 129.23).abs() < 0.01, "{}", s.max_speed_mps);
}

#[test]
fn artemis_urban_reference_file_loads() {
    let Some(path) = shared("artemis_urban.csv") else {
        return;
    };
    let s = DriveCycle::from_csv_path(&path).unwrap().stats();
    assert_eq!(s.duration_s, 993.0);
    assert!(rel(s.distance_m / 1000.0, 4.8698) < 1e-4, "{}", s.distance_m);
}

#[test]
fn constant_grade_profile_gives_the_same_grade_everywhere() {
    let wltc = DriveCycle::builtin("wltc3b").unwrap();
    let p = GradeProfile::from_grade(vec![0.0, 10_000.0], vec![0.02_f64.atan(); 2]).unwrap();
    let graded = wltc.with_grade_profile(&p);
    assert!(graded.grade_rad().iter().all(|&g| g == 0.02_f64.atan()));
    assert_eq!(graded.speed_mps(), wltc.speed_mps());

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hill.csv");
    std::fs::write(&path, "distance_m,grade_pct\n0,2\n30000,2\n").unwrap();
    let p = GradeProfile::from_csv_path(&path).unwrap();
    let graded = wltc.with_grade_profile(&p);
    assert!(graded.grade_rad().iter().all(|&g| (g - 0.02_f64.atan()).abs() < 1e-15));
}

#[test]
fn elevation_profile_rising_10_m_over_1000_m_gives_atan_001() {
    let p = GradeProfile::from_elevation(vec![0.0, 1000.0], vec![250.0, 260.0]).unwrap();
    for s in [0.0, 123.0, 500.0, 1000.0] {
        assert!((p.grade_at(s) - 0.01_f64.atan()).abs() < 1e-15, "{s}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ramp.csv");
    std::fs::write(&path, "distance_km,elevation_m\n0,250\n0.5,255\n1,260\n").unwrap();
    let p = GradeProfile::from_csv_path(&path).unwrap();
    for s in [0.0, 250.0, 500.0, 999.0] {
        assert!((p.grade_at(s) - 0.01_f64.atan()).abs() < 1e-15, "{s}");
    }
}

#[test]
fn load_reads_builtin_names_and_paths() {
    assert_eq!(DriveCycle::load("hwfet").unwrap(), DriveCycle::builtin("hwfet").unwrap());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("my_route.csv");
    std::fs::write(&path, "time [s],speed [km/h]\n0,0\n1,18\n2,0\n").unwrap();
    let c = DriveCycle::load(path.to_str().unwrap()).unwrap();
    assert_eq!(c.name(), "my_route");
    assert_eq!(c.speed_mps(), &[0.0, 5.0, 0.0]);
}

// ---- one test per bad-input case: the message names the file, the line and the column ----

/// Writes `text` to a temporary `bad.csv`, loads it, and returns (path, error message).
fn load_bad(text: &str) -> (String, CycleError, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.csv");
    let mut f = std::fs::File::create(&path).unwrap();
    f.write_all(text.as_bytes()).unwrap();
    drop(f);
    let e = DriveCycle::from_csv_path(&path).expect_err("should fail");
    let msg = e.to_string();
    let p = path.display().to_string();
    assert!(msg.starts_with(&p), "message does not name the file: {msg}");
    (p, e, msg)
}

#[test]
fn empty_file() {
    let (p, e, msg) = load_bad("");
    assert!(matches!(e, CycleError::EmptyFile { line: 1, .. }), "{msg}");
    assert_eq!(msg, format!("{p}:1: the file is empty; expected a header line such as `time_s,speed_kmh`"));
    let (_, e, _) = load_bad("\n\n# only a comment\n");
    assert!(matches!(e, CycleError::EmptyFile { .. }), "{e}");
}

#[test]
fn header_without_time_column() {
    let (p, e, msg) = load_bad("t,speed_kmh\n0,0\n1,0\n");
    assert!(matches!(e, CycleError::MissingColumn { quantity: "time", .. }), "{msg}");
    assert_eq!(msg, format!("{p}:1: the header has no time column; allowed: time_s, time_seconds, time [s]"));
}

#[test]
fn header_without_speed_column() {
    let (p, e, msg) = load_bad("time_s,velocity\n0,0\n1,0\n");
    assert!(matches!(e, CycleError::MissingColumn { quantity: "speed", .. }), "{msg}");
    assert_eq!(
        msg,
        format!("{p}:1: the header has no speed column; allowed: speed_mps, speed_kmh, speed_mph")
    );
}

#[test]
fn unknown_unit_in_header() {
    let (p, e, msg) = load_bad("time_s,speed_furlongs\n0,0\n1,0\n");
    assert!(matches!(e, CycleError::UnknownUnit { line: 1, column: 2, .. }), "{msg}");
    assert_eq!(
        msg,
        format!("{p}:1, column 2 (`speed_furlongs`): unknown unit; allowed: speed_mps, speed_kmh, speed_mph")
    );
    let (_, e, msg) = load_bad("time_min,speed_kmh\n0,0\n1,0\n");
    assert!(matches!(e, CycleError::UnknownUnit { column: 1, .. }), "{msg}");
    let (_, e, msg) = load_bad("time_s,speed_kmh,grade_permille\n0,0,0\n1,0,0\n");
    assert!(matches!(e, CycleError::UnknownUnit { column: 3, .. }), "{msg}");
}

#[test]
fn row_with_missing_value() {
    let (p, e, msg) = load_bad("time_s,speed_kmh\n0,0\n1,\n2,0\n");
    assert!(matches!(e, CycleError::MissingValue { line: 3, column: 2, .. }), "{msg}");
    assert!(msg.starts_with(&format!("{p}:3, column 2 (`speed_kmh`): missing value")), "{msg}");
    // A short row is missing its value too.
    let (p, e, msg) = load_bad("time_s,speed_kmh\n0,0\n1\n");
    assert!(matches!(e, CycleError::MissingValue { line: 3, column: 2, .. }), "{msg}");
    assert!(msg.starts_with(&format!("{p}:3, column 2")), "{msg}");
}

#[test]
fn value_that_is_not_a_number() {
    let (p, e, msg) = load_bad("time_s,speed_kmh\n0,0\n1,fast\n");
    assert!(matches!(e, CycleError::NotANumber { line: 3, column: 2, .. }), "{msg}");
    assert_eq!(msg, format!("{p}:3, column 2 (`speed_kmh`): `fast` is not a finite number"));
}

#[test]
fn value_that_is_nan_or_infinite() {
    for bad in ["NaN", "inf", "-infinity"] {
        let (p, e, msg) = load_bad(&format!("time_s,speed_kmh\n0,0\n{bad},1\n"));
        assert!(matches!(e, CycleError::NotANumber { line: 3, column: 1, .. }), "{msg}");
        assert_eq!(msg, format!("{p}:3, column 1 (`time_s`): `{bad}` is not a finite number"));
    }
}

#[test]
fn non_monotonic_time() {
    let (p, e, msg) = load_bad("time_s,speed_kmh\n0,0\n1,5\n3,5\n2,0\n");
    assert!(matches!(e, CycleError::NotIncreasing { line: 5, column: 1, previous_line: 4, .. }), "{msg}");
    assert_eq!(
        msg,
        format!(
            "{p}:5, column 1 (`time_s`): 2 is not greater than 3 on line 4; values must be strictly increasing"
        )
    );
    let (_, e, _) = load_bad("time_s,speed_kmh\n0,0\n0,0\n");
    assert!(matches!(e, CycleError::NotIncreasing { line: 3, .. }), "{e}");
}

#[test]
fn negative_speed() {
    let (p, e, msg) = load_bad("time_seconds,speed_meters_per_second,grade\n0,0,0\n1,-0.5,0\n");
    assert!(matches!(e, CycleError::OutOfRange { line: 3, column: 2, .. }), "{msg}");
    assert_eq!(
        msg,
        format!("{p}:3, column 2 (`speed_meters_per_second`): -0.5 is out of range; allowed: >= 0")
    );
}

#[test]
fn unreadable_file_names_the_path() {
    let e = DriveCycle::from_csv_path(Path::new("/no/such/dir/cycle.csv")).unwrap_err();
    assert!(matches!(e, CycleError::Io { .. }), "{e}");
    assert!(e.to_string().starts_with("/no/such/dir/cycle.csv: cannot read the file"), "{e}");
}
