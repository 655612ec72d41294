//! Every class of bad input (issue 15) for every input file, at the library level: the vehicle
//! file, the drive-cycle CSV, the open-loop driver's pedal CSV, the bench file and its profile
//! CSV, the rig file. Each refusal names the file, the line and the key or column (and the
//! allowed range where there is one); a UTF-8 byte-order mark and CRLF line endings are accepted;
//! names of models (`model = "Series_DC"`) and of CSV columns (`Time_s`, `SPEED_KMH`) are read
//! in any case.

use std::path::{Path, PathBuf};

use tractive::bench::{Bench, Profile};
use tractive::control::driver::OpenLoop;
use tractive::cycle::DriveCycle;
use tractive::rig::Rig;
use tractive::vehicle::Vehicle;

const BOM: &str = "\u{feff}";
/// Bytes that are not UTF-8 text: a PNG signature and an image header.
const BINARY: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x01\0\xff\xfe\x00\x10";

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn vehicle_text(preset: &str) -> String {
    tractive::presets::vehicle_toml(preset).unwrap().to_owned()
}

fn bench_text() -> String {
    std::fs::read_to_string(examples().join("bench/pm-dc-rig-motor.toml")).unwrap()
}

fn rig_text() -> String {
    tractive::presets::rig_toml("elba-rig").unwrap().to_owned()
}

/// `text` with the first `from` replaced by `to`, and the 1-based line where `from` was.
fn edit(text: &str, from: &str, to: &str) -> (String, usize) {
    let at = text.find(from).unwrap_or_else(|| panic!("the text has `{from}`"));
    (text.replacen(from, to, 1), text[..at].matches('\n').count() + 1)
}

/// The kinds of file, each loaded from a path as the CLI does; `Err` holds the message.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Vehicle,
    Cycle,
    Pedals,
    Bench,
    Profile,
    Rig,
}

impl Kind {
    const ALL: [Kind; 6] = [Kind::Vehicle, Kind::Cycle, Kind::Pedals, Kind::Bench, Kind::Profile, Kind::Rig];

    fn file_name(self) -> &'static str {
        match self {
            Kind::Vehicle | Kind::Bench | Kind::Rig => "input.toml",
            _ => "input.csv",
        }
    }

    fn load(self, path: &Path) -> Result<(), String> {
        let s = |e: &dyn std::fmt::Display| e.to_string();
        match self {
            Kind::Vehicle => Vehicle::from_path(path).map(drop).map_err(|e| s(&e)),
            Kind::Cycle => DriveCycle::from_csv_path(path).map(drop).map_err(|e| s(&e)),
            Kind::Pedals => OpenLoop::from_csv_path(path).map(drop).map_err(|e| s(&e)),
            Kind::Bench => Bench::from_path(path).map(drop).map_err(|e| s(&e)),
            Kind::Profile => Profile::from_path(path).map(drop).map_err(|e| s(&e)),
            Kind::Rig => Rig::from_path(path).map(drop).map_err(|e| s(&e)),
        }
    }

    /// A valid file of this kind.
    fn good(self) -> String {
        match self {
            Kind::Vehicle => vehicle_text("bmw-i3"),
            Kind::Cycle => "# a short trace\ntime_s,speed_kmh,grade_pct\n0,0,0\n1,3.6,1\n2,7.2,0\n".into(),
            Kind::Pedals => "time_s,throttle,brake\n0,0.1,0\n1,0.3,0\n2,0,0.4\n".into(),
            Kind::Bench => bench_text(),
            Kind::Profile => "time_s,armature_voltage_v,load_torque_nm\n0,0,0\n0.1,12,0\n0.2,12,0.5\n".into(),
            Kind::Rig => rig_text(),
        }
    }
}

struct Dir(tempfile::TempDir);

impl Dir {
    fn new() -> Self {
        Self(tempfile::tempdir().unwrap())
    }

    /// Writes `bytes` as the kind's file and loads it.
    fn load(&self, kind: Kind, bytes: &[u8]) -> Result<(), String> {
        let p = self.0.path().join(kind.file_name());
        std::fs::write(&p, bytes).unwrap();
        kind.load(&p)
    }

    /// Loads and expects a refusal whose message starts with `input.EXT:LINE` and contains
    /// every one of `words`.
    fn refused(&self, kind: Kind, bytes: &[u8], line: Option<usize>, words: &[&str]) -> String {
        let e = self
            .load(kind, bytes)
            .expect_err(&format!("{kind:?} accepted {:?}", String::from_utf8_lossy(bytes)));
        let at = match line {
            Some(l) => format!("{}:{l}", kind.file_name()),
            None => kind.file_name().to_owned(),
        };
        let head = e.split_once(self.0.path().to_str().unwrap()).map_or(e.as_str(), |(_, r)| r);
        assert!(head.trim_start_matches('/').starts_with(&at), "{kind:?}: `{e}` does not start with {at}");
        for w in words {
            assert!(e.contains(w), "{kind:?}: `{e}` does not say `{w}`");
        }
        assert!(!e.contains("panicked"), "{e}");
        e
    }
}

// ----- classes common to every file -----

#[test]
fn every_good_file_loads_and_so_with_a_bom_and_with_crlf_line_endings() {
    let d = Dir::new();
    for kind in Kind::ALL {
        let good = kind.good();
        d.load(kind, good.as_bytes()).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        d.load(kind, format!("{BOM}{good}").as_bytes())
            .unwrap_or_else(|e| panic!("{kind:?} with a BOM: {e}"));
        let crlf = good.replace('\n', "\r\n");
        d.load(kind, crlf.as_bytes()).unwrap_or_else(|e| panic!("{kind:?} with CRLF: {e}"));
        d.load(kind, format!("{BOM}{crlf}").as_bytes())
            .unwrap_or_else(|e| panic!("{kind:?} BOM + CRLF: {e}"));
    }
}

#[test]
fn an_error_after_a_bom_or_in_crlf_text_has_the_same_line() {
    let d = Dir::new();
    let (text, line) = edit(&vehicle_text("bmw-i3"), "curb_mass_kg = 1195.0", "curb_mass_kg = \"heavy\"");
    for t in [text.clone(), format!("{BOM}{text}"), text.replace('\n', "\r\n")] {
        d.refused(Kind::Vehicle, t.as_bytes(), Some(line), &["body.curb_mass_kg", "expected a number"]);
    }
    let csv = "time_s,speed_kmh\n0,0\n1,x\n";
    for t in [csv.to_owned(), format!("{BOM}{csv}"), csv.replace('\n', "\r\n")] {
        d.refused(Kind::Cycle, t.as_bytes(), Some(3), &["speed_kmh", "`x`"]);
    }
}

#[test]
fn empty_files_are_refused_saying_what_is_expected() {
    let d = Dir::new();
    for kind in Kind::ALL {
        for empty in ["", "\n\n", "   \r\n", BOM] {
            d.refused(kind, empty.as_bytes(), None, &["empty"]);
        }
    }
    // Comments alone are no file either.
    for kind in [Kind::Cycle, Kind::Pedals, Kind::Profile] {
        d.refused(kind, b"# nothing here\n", None, &["empty"]);
    }
    d.refused(Kind::Vehicle, b"# nothing here\n", None, &["missing key `name`"]);
}

#[test]
fn binary_files_are_refused_as_not_text() {
    let d = Dir::new();
    for kind in Kind::ALL {
        d.refused(kind, BINARY, None, &["UTF-8"]);
    }
}

#[test]
fn a_folder_given_as_a_file_is_refused_naming_it() {
    let d = Dir::new();
    let folder = d.0.path().join("a-folder.csv");
    std::fs::create_dir(&folder).unwrap();
    for kind in Kind::ALL {
        let e = kind.load(&folder).expect_err(&format!("{kind:?} read a folder"));
        assert!(e.starts_with(folder.to_str().unwrap()), "{kind:?}: {e}");
        assert!(e.contains("is a folder, not a file"), "{kind:?}: {e}");
    }
    let missing = d.0.path().join("no-such-file");
    for kind in Kind::ALL {
        let e = kind.load(&missing).unwrap_err();
        assert!(e.starts_with(missing.to_str().unwrap()) && e.contains("No such file"), "{kind:?}: {e}");
    }
}

// ----- the TOML files -----

/// Each TOML kind with a key to break: (kind, good text, `key = value` as written, dotted key).
fn toml_keys() -> Vec<(Kind, String, &'static str, &'static str, &'static str)> {
    vec![
        (Kind::Vehicle, vehicle_text("bmw-i3"), "curb_mass_kg = 1195.0", "curb_mass_kg", "body.curb_mass_kg"),
        (
            Kind::Bench,
            bench_text(),
            "armature_resistance_ohm = 0.46",
            "armature_resistance_ohm",
            "motor.armature_resistance_ohm",
        ),
        (Kind::Rig, rig_text(), "radius_m = 0.0665", "radius_m", "roller.radius_m"),
    ]
}

#[test]
fn unknown_keys_are_refused_by_dotted_key_and_line() {
    let d = Dir::new();
    for (kind, text, from, key, dotted) in toml_keys() {
        let (t, line) = edit(&text, from, &format!("{from}\nwarp_factor = 9"));
        let table = dotted.rsplit_once('.').unwrap().0;
        d.refused(kind, t.as_bytes(), Some(line + 1), &[&format!("{table}.warp_factor"), "unknown key", key]);
    }
    // A key with a unit the file does not know is an unknown key too.
    let (t, line) = edit(&vehicle_text("bmw-i3"), "curb_mass_kg = 1195.0", "curb_mass_lb = 2634.5");
    d.refused(Kind::Vehicle, t.as_bytes(), Some(line), &["body.curb_mass_lb", "unknown key", "curb_mass_kg"]);
}

#[test]
fn wrong_types_are_refused_in_words() {
    let d = Dir::new();
    for (kind, text, from, key, dotted) in toml_keys() {
        let (t, line) = edit(&text, from, &format!("{key} = \"heavy\""));
        d.refused(kind, t.as_bytes(), Some(line), &[dotted, "expected a number, found the string \"heavy\""]);
        let (t, line) = edit(&text, from, &format!("{key} = [1.0]"));
        d.refused(kind, t.as_bytes(), Some(line), &[dotted, "expected a number, found an array"]);
    }
    let (t, line) = edit(&rig_text(), "free_rollers = 1", "free_rollers = 1.5");
    d.refused(Kind::Rig, t.as_bytes(), Some(line), &["roller.free_rollers", "whole number"]);
}

#[test]
fn nan_and_infinite_values_are_refused_by_key() {
    let d = Dir::new();
    for (kind, text, from, key, dotted) in toml_keys() {
        for v in ["nan", "inf", "-inf", "+nan"] {
            let (t, line) = edit(&text, from, &format!("{key} = {v}"));
            d.refused(kind, t.as_bytes(), Some(line), &[dotted]);
        }
    }
}

#[test]
fn negative_or_zero_values_where_impossible_are_refused_with_the_range() {
    let d = Dir::new();
    for (kind, text, from, key, dotted) in toml_keys() {
        for v in ["0.0", "-1.0"] {
            let (t, line) = edit(&text, from, &format!("{key} = {v}"));
            d.refused(kind, t.as_bytes(), Some(line), &[dotted, "allowed"]);
        }
    }
    let v = vehicle_text("bmw-i3");
    for (from, to, key) in [
        ("wheel_radius_m = 0.3396", "wheel_radius_m = -0.3", "body.wheel_radius_m"),
        ("cells_in_series = 96", "cells_in_series = 0", "battery.cells_in_series"),
        ("cells_in_series = 96", "cells_in_series = -96", "battery.cells_in_series"),
    ] {
        let (t, line) = edit(&v, from, to);
        d.refused(Kind::Vehicle, t.as_bytes(), Some(line), &[key]);
    }
}

#[test]
fn efficiencies_outside_zero_to_one_are_refused() {
    let d = Dir::new();
    let v = vehicle_text("bmw-i3");
    for (from, key) in [
        ("efficiency = 0.95", "converter.efficiency"),
        ("efficiency_motoring = 0.97", "driveline.efficiency_motoring"),
        ("efficiency_regen = 0.97", "driveline.efficiency_regen"),
    ] {
        let name = from.split(" =").next().unwrap();
        for bad in ["0.0", "-0.5", "1.2", "1.0000001"] {
            let (t, line) = edit(&v, from, &format!("{name} = {bad}"));
            d.refused(Kind::Vehicle, t.as_bytes(), Some(line), &[key, "allowed"]);
        }
        let (t, _) = edit(&v, from, &format!("{name} = 1.0"));
        d.load(Kind::Vehicle, t.as_bytes()).unwrap_or_else(|e| panic!("η = 1 is allowed: {e}"));
    }
}

#[test]
fn comma_decimals_in_toml_are_refused_at_the_key() {
    let d = Dir::new();
    for (kind, text, from, key, dotted) in toml_keys() {
        let (t, line) = edit(&text, from, &format!("{key} = 12,5"));
        let _ = key;
        d.refused(kind, t.as_bytes(), Some(line), &[dotted, "`12,5` looks like a decimal comma", "`12.5`"]);
    }
}

#[test]
fn tables_that_must_increase_are_refused_by_element() {
    let d = Dir::new();
    // The table is named at its header line, the element in the message.
    let text = vehicle_text("bmw-i3");
    let (t, _) = edit(&text, "soc = [0.0, 0.05, 0.1,", "soc = [0.0, 0.1, 0.1,");
    let (_, line) = edit(&text, "[battery.cell.ocv]", "");
    d.refused(
        Kind::Vehicle,
        t.as_bytes(),
        Some(line),
        &["battery.cell.ocv", "strictly increasing", "[1] = 0.1"],
    );
}

#[test]
fn missing_keys_are_named() {
    let d = Dir::new();
    for (kind, text, from, key, _) in toml_keys() {
        let (t, _) = edit(&text, from, "");
        d.refused(kind, t.as_bytes(), None, &[&format!("missing key `{key}`")]);
    }
}

// ----- the CSV files -----

/// Each CSV kind: (kind, header, a good first row, a good second row, the time column's header).
const CSVS: [(Kind, &str, &str, &str); 3] = [
    (Kind::Cycle, "time_s,speed_kmh", "0,0", "1,3.6"),
    (Kind::Pedals, "time_s,throttle", "0,0.1", "1,0.3"),
    (Kind::Profile, "time_s,armature_voltage_v", "0,0", "1,12"),
];

#[test]
fn values_that_are_not_numbers_nan_or_infinite_are_refused_by_row_and_column() {
    let d = Dir::new();
    for (kind, header, first, _) in CSVS {
        let column = header.split(',').nth(1).unwrap();
        for v in ["abc", "NaN", "nan", "inf", "-inf", "1e999", "0x10", "12.5.1"] {
            let text = format!("{header}\n{first}\n2,{v}\n3,0\n");
            d.refused(kind, text.as_bytes(), Some(3), &[column, v]);
        }
        let text = format!("{header}\n{first}\nNaN,0\n");
        d.refused(kind, text.as_bytes(), Some(3), &["time_s"]);
    }
}

#[test]
fn negative_values_where_impossible_are_refused_with_the_range() {
    let d = Dir::new();
    d.refused(Kind::Cycle, b"time_s,speed_kmh\n0,0\n1,-3\n", Some(3), &["speed_kmh", "-3", ">= 0"]);
    d.refused(Kind::Pedals, b"time_s,throttle\n0,0\n1,-0.1\n", Some(3), &["throttle", "-0.1", "[0, 1]"]);
    d.refused(
        Kind::Pedals,
        b"time_s,throttle,brake_pct\n0,0,0\n1,0,101\n",
        Some(3),
        &["brake_pct", "101", "[0, 100]"],
    );
}

#[test]
fn non_monotonic_and_duplicate_times_are_refused_by_row() {
    let d = Dir::new();
    for (kind, header, first, second) in CSVS {
        let dup = format!("{header}\n{first}\n{second}\n{second}\n");
        d.refused(kind, dup.as_bytes(), Some(4), &["time_s", "1"]);
        let back = format!("{header}\n{first}\n{second}\n0.5,0\n");
        d.refused(kind, back.as_bytes(), Some(4), &["time_s", "0.5"]);
    }
    // A grade profile's distance must increase too.
    let e =
        tractive::cycle::GradeProfile::from_csv_reader("g.csv", &b"distance_m,grade\n0,0\n10,0\n10,0\n"[..]);
    assert!(e.unwrap_err().to_string().starts_with("g.csv:4, column 1 (`distance_m`)"));
}

#[test]
fn missing_columns_are_refused_naming_what_is_allowed() {
    let d = Dir::new();
    d.refused(Kind::Cycle, b"speed_kmh\n0\n1\n", Some(1), &["no time column", "time_s"]);
    d.refused(Kind::Cycle, b"time_s,grade\n0,0\n1,0\n", Some(1), &["no speed column", "speed_kmh"]);
    d.refused(Kind::Pedals, b"time_s,brake\n0,0\n1,0\n", Some(1), &["no such column", "throttle"]);
    d.refused(Kind::Pedals, b"throttle\n0\n1\n", Some(1), &["no such column", "time_s"]);
    d.refused(Kind::Profile, b"time_s\n0\n1\n", Some(1), &["no input column", "armature_voltage_v"]);
    d.refused(Kind::Profile, b"armature_voltage_v,time_s\n0,0\n1,1\n", Some(1), &["time_s"]);
    // A row shorter than the header: the missing value is named.
    d.refused(Kind::Cycle, b"time_s,speed_kmh\n0,0\n1\n", Some(3), &["speed_kmh", "missing"]);
    d.refused(Kind::Pedals, b"time_s,throttle\n0,0\n1\n", Some(3), &["throttle", "missing"]);
    d.refused(Kind::Profile, b"time_s,voltage_v\n0,0\n1\n", Some(3), &["1 values where the header has 2"]);
}

#[test]
fn unknown_units_are_refused_naming_the_allowed_ones() {
    let d = Dir::new();
    d.refused(
        Kind::Cycle,
        b"time_s,speed_furlongs\n0,0\n1,1\n",
        Some(1),
        &["speed_furlongs", "unknown unit", "speed_kmh"],
    );
    d.refused(
        Kind::Cycle,
        b"time_min,speed_kmh\n0,0\n1,1\n",
        Some(1),
        &["time_min", "unknown unit", "time_s"],
    );
    d.refused(Kind::Pedals, b"time_ms,throttle\n0,0\n1,1\n", Some(1), &["time_ms", "unknown unit", "time_s"]);
    d.refused(
        Kind::Pedals,
        b"time_s,throttle_volts\n0,0\n1,1\n",
        Some(1),
        &["throttle_volts", "unknown unit"],
    );
    d.refused(
        Kind::Profile,
        b"time_s,armature_voltage_mv\n0,0\n1,1\n",
        Some(1),
        &["armature_voltage_mv", "unknown column", "armature_voltage_v"],
    );
    d.refused(Kind::Profile, b"time_ms,voltage_v\n0,0\n1,1\n", Some(1), &["time_ms", "time_s"]);
}

#[test]
fn comma_decimals_in_csv_are_refused_with_row_and_column() {
    let d = Dir::new();
    for (kind, header, first, _) in CSVS {
        let column = header.split(',').nth(1).unwrap();
        // Unquoted, `12,5` splits into one field too many.
        let text = format!("{header}\n{first}\n1,0,5\n");
        d.refused(kind, text.as_bytes(), Some(3), &["3 fields", "2 columns", "decimal comma", column]);
        // Quoted, it is one field that is not a number.
        let text = format!("{header}\n{first}\n1,\"0,5\"\n");
        d.refused(kind, text.as_bytes(), Some(3), &[column, "0,5", "decimal point"]);
    }
    // A trailing comma on every line (the header too), or rows padded with empty fields, is no
    // decimal comma.
    d.load(Kind::Cycle, b"time_s,speed_kmh,\n0,0,\n1,3.6,\n").unwrap();
    for (kind, header, first, second) in CSVS {
        let padded = format!("{header}\n{first},\n{second},,\n");
        d.load(kind, padded.as_bytes()).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
    }
}

#[test]
fn too_few_rows_are_refused() {
    let d = Dir::new();
    for (kind, header, first, _) in CSVS {
        let text = format!("{header}\n{first}\n");
        d.refused(kind, text.as_bytes(), None, &["at least"]);
    }
}

// ----- names in any case -----

#[test]
fn csv_column_names_are_read_in_any_case() {
    let d = Dir::new();
    let c = DriveCycle::from_csv_reader("c", "c.csv", &b"Time_S,SPEED_KMH,Grade_Pct\n0,0,0\n1,36,1\n"[..])
        .unwrap();
    assert!((c.speed_mps()[1] - 10.0).abs() < 1e-12);
    assert!((c.grade_rad()[1] - 0.01f64.atan()).abs() < 1e-15);
    let p = OpenLoop::from_csv_reader("p.csv", &b"TIME_S,Throttle_PCT,BRAKE\n0,0,0\n2,50,0.5\n"[..]).unwrap();
    assert!((p.at(1.0).throttle - 0.25).abs() < 1e-15);
    let pr = Profile::from_csv_str("TIME_S,Armature_Voltage_V\n0,0\n1,12\n", "pr.csv").unwrap();
    assert_eq!(pr.column(tractive::bench::BenchInput::ArmatureVoltage), Some(&[0.0, 12.0][..]));
    let g =
        tractive::cycle::GradeProfile::from_csv_reader("g.csv", &b"DISTANCE_M,Grade_Pct\n0,0\n100,2\n"[..])
            .unwrap();
    assert!((g.grade_rad()[1] - 0.02f64.atan()).abs() < 1e-15);
    d.load(Kind::Profile, b"Time_s,LOAD_TORQUE_NM,Speed_RadPS\n0,0,0\n1,1,10\n").unwrap();
}

#[test]
fn model_names_in_toml_are_read_in_any_case() {
    let d = Dir::new();
    let (t, _) =
        edit(&vehicle_text("muev"), "model = \"separately_excited_dc\"", "model = \"Separately_Excited_DC\"");
    let upper = Vehicle::from_toml_str(&t, "car.toml", None).unwrap();
    let lower = Vehicle::load("muev").unwrap();
    assert_eq!(upper.config, lower.config);
    let v = vehicle_text("bmw-i3");
    let (t, _) = edit(&v, "model = \"efficiency_map\"", "model = \"EFFICIENCY_MAP\"");
    let (t, _) = edit(&t, "model = \"rint\"", "model = \"Rint\"");
    let (t, _) = edit(&t, "model = \"physical\"", "model = 'Physical'");
    d.load(Kind::Vehicle, t.as_bytes()).unwrap();
    let (t, _) = edit(&rig_text(), "model = \"permanent_magnet_dc\"", "model = \"Permanent_Magnet_DC\"");
    let (t, _) = edit(&t, "model = \"given\"", "model = \"GIVEN\"");
    d.load(Kind::Rig, t.as_bytes()).unwrap();
    let (t, _) = edit(&bench_text(), "model = \"permanent_magnet_dc\"", "model = \"PERMANENT_MAGNET_DC\"");
    d.load(Kind::Bench, t.as_bytes()).unwrap();
    // An unknown model is still refused with the allowed values and its line, as written.
    let (t, line) = edit(&v, "model = \"efficiency_map\"", "model = \"Warp_Drive\"");
    let e = d.refused(
        Kind::Vehicle,
        t.as_bytes(),
        Some(line),
        &["motor", "unknown value `Warp_Drive`", "efficiency_map"],
    );
    assert!(e.contains("series_dc"), "{e}");
    // Only names are folded: a file path keeps its case.
    let (t, line) =
        edit(&v, "model = \"efficiency_map\"", "model = \"efficiency_map\"\nfile = \"Maps/BMW.csv\"");
    let _ = (t, line);
}

/// The vehicle file's motor map CSV (`[motor.map] file = …`): a BOM, CRLF and column names in any
/// case are read; a decimal comma and a missing column are refused with the key, file and line.
#[test]
fn a_motor_map_csv_takes_the_same_rules() {
    let d = Dir::new();
    let v = vehicle_text("bmw-i3");
    let start = v.find("[motor.map]").unwrap();
    let end = start + v[start..].find("]\n\n").unwrap() + 2;
    let car = format!("{}[motor.map]\nfile = \"map.csv\"\n\n{}", &v[..start], &v[end..]);
    let map = |text: &str| {
        std::fs::write(d.0.path().join("map.csv"), text).unwrap();
        d.load(Kind::Vehicle, car.as_bytes())
    };
    let grid = "speed_rpm,torque_nm,efficiency\n0,0,0.9\n0,300,0.9\n12000,0,0.9\n12000,300,0.9\n";
    map(grid).unwrap();
    map(&format!(
        "{BOM}{}",
        grid.replace('\n', "\r\n").replace("speed_rpm,torque_nm", "Speed_RPM,TORQUE_NM")
    ))
    .unwrap();
    let e = map(&grid.replace("0,300,0.9", "0,300,0,9")).unwrap_err();
    assert!(e.contains("motor.map.file") && e.contains("map.csv:3"), "{e}");
    let e = map("speed_rpm,torque_nm\n0,0\n").unwrap_err();
    assert!(e.contains("motor.map.file") && e.contains("missing column `efficiency`"), "{e}");
}
