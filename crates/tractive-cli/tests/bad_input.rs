//! Every class of bad input (issue 15) through the commands a user types: `run` (vehicle file,
//! cycle CSV, and in the dynamic mode an open-loop driver's pedal CSV), `bench` (bench file and
//! its profile CSV) and `rig plan` (rig file). Each is refused with exit 2, one `error:` line
//! naming the file, the line and the key or column, no panic, and nothing in `--out`. A UTF-8
//! byte-order mark and CRLF line endings are accepted; names of models and of CSV columns are read
//! in any case.

use std::path::{Path, PathBuf};
use std::process::Output;

const BOM: &str = "\u{feff}";
const BINARY: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x01\0\xff\xfe\x00\x10";

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// The input a case replaces; the others stay good.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Vehicle,
    Cycle,
    Pedals,
    Bench,
    Profile,
    Rig,
}

const KINDS: [Kind; 6] = [Kind::Vehicle, Kind::Cycle, Kind::Pedals, Kind::Bench, Kind::Profile, Kind::Rig];

impl Kind {
    /// The file's name in the case's folder.
    fn file(self) -> &'static str {
        match self {
            Kind::Vehicle => "car.toml",
            Kind::Cycle => "cycle.csv",
            Kind::Pedals => "pedals.csv",
            Kind::Bench => "machine.toml",
            Kind::Profile => "profile.csv",
            Kind::Rig => "rig.toml",
        }
    }

    /// The good contents.
    fn good(self) -> String {
        match self {
            // MUEV with an open-loop driver (read only in the dynamic mode).
            Kind::Vehicle | Kind::Pedals => {
                let muev = tractive::presets::vehicle_toml("muev").unwrap();
                format!("{muev}\n[driver]\nmodel = \"open_loop\"\nfile = \"pedals.csv\"\n")
            }
            Kind::Cycle => "time_s,speed_kmh\n0,0\n1,3.6\n2,3.6\n".into(),
            Kind::Bench => std::fs::read_to_string(examples().join("bench/pm-dc-rig-motor.toml")).unwrap(),
            Kind::Rig => tractive::presets::rig_toml("elba-rig").unwrap().to_owned(),
            _ => unreachable!(),
        }
    }

    fn good_csv(self) -> &'static str {
        match self {
            Kind::Cycle => "time_s,speed_kmh\n0,0\n1,3.6\n2,3.6\n",
            Kind::Pedals => "time_s,throttle\n0,0.1\n1,0.2\n",
            Kind::Profile => "time_s,armature_voltage_v\n0,0\n0.05,12\n0.1,12\n",
            _ => unreachable!(),
        }
    }

    fn contents(self) -> String {
        match self {
            Kind::Cycle | Kind::Pedals | Kind::Profile => self.good_csv().into(),
            _ => self.good(),
        }
    }

    /// The command that reads this file, with `--out out`.
    fn command(self) -> Vec<&'static str> {
        match self {
            Kind::Vehicle | Kind::Cycle | Kind::Pedals => vec![
                "run",
                "--mode",
                "dynamic",
                "--vehicle",
                "car.toml",
                "--cycle",
                "cycle.csv",
                "--no-range",
                "--out",
                "out",
            ],
            Kind::Bench | Kind::Profile => vec![
                "bench",
                "--machine",
                "machine.toml",
                "--input",
                "profile.csv",
                "--step",
                "1e-3",
                "--out",
                "out",
            ],
            Kind::Rig => vec![
                "rig",
                "plan",
                "--vehicle",
                "elba",
                "--rig",
                "rig.toml",
                "--cycle",
                "udds",
                "--out",
                "out",
            ],
        }
    }

    /// The files the command reads (itself among them).
    fn family(self) -> &'static [Kind] {
        match self {
            Kind::Vehicle | Kind::Cycle | Kind::Pedals => &[Kind::Vehicle, Kind::Cycle, Kind::Pedals],
            Kind::Bench | Kind::Profile => &[Kind::Bench, Kind::Profile],
            Kind::Rig => &[Kind::Rig],
        }
    }
}

/// Runs `kind`'s command in a fresh folder where `kind`'s file holds `bytes` (`None`: a folder
/// of that name) and the other inputs are good.
fn run_with(kind: Kind, bytes: Option<&[u8]>) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    for k in kind.family() {
        std::fs::write(dir.path().join(k.file()), k.contents()).unwrap();
    }
    let target = dir.path().join(kind.file());
    match bytes {
        Some(b) => std::fs::write(&target, b).unwrap(),
        None => {
            std::fs::remove_file(&target).unwrap();
            std::fs::create_dir(&target).unwrap();
        }
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_tractive"))
        .current_dir(dir.path())
        .args(kind.command())
        .output()
        .unwrap();
    (o, dir)
}

/// Expects a refusal: exit 2, one `error: FILE[:LINE]…` line holding every one of `words`, no
/// panic, nothing in `--out`. Returns the message.
fn refused(kind: Kind, bytes: Option<&[u8]>, line: Option<usize>, words: &[&str]) -> String {
    let (o, dir) = run_with(kind, bytes);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    let shown = bytes.map(|b| String::from_utf8_lossy(b).chars().take(200).collect::<String>());
    assert_eq!(o.status.code(), Some(2), "{kind:?} {shown:?}: {e}");
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
    let at = match line {
        Some(l) => format!("{}:{l}", kind.file()),
        None => kind.file().to_owned(),
    };
    assert!(e.contains(&at), "{kind:?}: `{e}` does not name {at}");
    for w in words {
        assert!(e.contains(w), "{kind:?}: `{e}` does not say `{w}`");
    }
    assert!(!dir.path().join("out").exists(), "{kind:?}: something was written into --out");
    e
}

fn accepted(kind: Kind, bytes: &[u8]) {
    let (o, dir) = run_with(kind, Some(bytes));
    assert_eq!(o.status.code(), Some(0), "{kind:?}: {}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("out").is_dir());
}

/// `text` with `from` replaced, and the 1-based line of `from`.
fn edit(text: &str, from: &str, to: &str) -> (Vec<u8>, usize) {
    let at = text.find(from).unwrap_or_else(|| panic!("has `{from}`"));
    (text.replacen(from, to, 1).into_bytes(), text[..at].matches('\n').count() + 1)
}

/// For each TOML kind: a `key = value` line as written, the key, its dotted name.
fn toml_keys() -> [(Kind, &'static str, &'static str, &'static str); 3] {
    [
        (Kind::Vehicle, "curb_mass_kg = 180.0", "curb_mass_kg", "body.curb_mass_kg"),
        (
            Kind::Bench,
            "armature_resistance_ohm = 0.46",
            "armature_resistance_ohm",
            "motor.armature_resistance_ohm",
        ),
        (Kind::Rig, "radius_m = 0.0665", "radius_m", "roller.radius_m"),
    ]
}

/// For each CSV kind: its header and the first row, and the value column's header.
const CSVS: [(Kind, &str, &str); 3] = [
    (Kind::Cycle, "time_s,speed_kmh\n0,0\n", "speed_kmh"),
    (Kind::Pedals, "time_s,throttle\n0,0.1\n", "throttle"),
    (Kind::Profile, "time_s,armature_voltage_v\n0,0\n", "armature_voltage_v"),
];

#[test]
fn good_files_run_and_so_with_a_bom_crlf_and_names_in_any_case() {
    for kind in KINDS {
        let good = kind.contents();
        accepted(kind, good.as_bytes());
        accepted(kind, format!("{BOM}{}", good.replace('\n', "\r\n")).as_bytes());
    }
    accepted(Kind::Cycle, b"TIME_S,Speed_KMH\n0,0\n1,3.6\n2,3.6\n");
    accepted(Kind::Pedals, b"Time_S,THROTTLE\n0,0.1\n1,0.2\n");
    accepted(Kind::Profile, b"TIME_S,Armature_Voltage_V\n0,0\n0.05,12\n");
    let g = Kind::Vehicle.good();
    let (t, _) = edit(&g, "model = \"separately_excited_dc\"", "model = \"Separately_Excited_DC\"");
    accepted(Kind::Vehicle, &t);
    let (t, _) = edit(&Kind::Rig.good(), "model = \"given\"", "model = \"Given\"");
    accepted(Kind::Rig, &t);
    let (t, _) =
        edit(&Kind::Bench.good(), "model = \"permanent_magnet_dc\"", "model = \"PERMANENT_MAGNET_DC\"");
    accepted(Kind::Bench, &t);
}

#[test]
fn unknown_keys_and_columns() {
    for (kind, from, key, dotted) in toml_keys() {
        let (t, line) = edit(&kind.good(), from, &format!("{from}\nwarp_factor = 9"));
        let table = dotted.rsplit_once('.').unwrap().0;
        refused(kind, Some(&t), Some(line + 1), &[&format!("{table}.warp_factor"), "unknown key", key]);
    }
    refused(
        Kind::Profile,
        Some(b"time_s,warp_factor\n0,0\n1,1\n"),
        Some(1),
        &["warp_factor", "unknown column"],
    );
    let (t, line) =
        edit(&Kind::Vehicle.good(), "model = \"separately_excited_dc\"", "model = \"Warp_Drive\"");
    refused(Kind::Vehicle, Some(&t), Some(line), &["motor", "unknown value `Warp_Drive`", "series_dc"]);
}

#[test]
fn wrong_types() {
    for (kind, from, key, dotted) in toml_keys() {
        let (t, line) = edit(&kind.good(), from, &format!("{key} = \"heavy\""));
        refused(kind, Some(&t), Some(line), &[dotted, "expected a number, found the string \"heavy\""]);
    }
    for (kind, head, column) in CSVS {
        refused(kind, Some(format!("{head}1,fast\n").as_bytes()), Some(3), &[column, "`fast`"]);
    }
}

#[test]
fn nan_and_infinity() {
    for v in ["nan", "inf", "-inf"] {
        for (kind, from, key, dotted) in toml_keys() {
            let (t, line) = edit(&kind.good(), from, &format!("{key} = {v}"));
            refused(kind, Some(&t), Some(line), &[dotted]);
        }
        for (kind, head, column) in CSVS {
            refused(kind, Some(format!("{head}1,{v}\n").as_bytes()), Some(3), &[column, v]);
        }
    }
}

#[test]
fn negative_or_zero_where_impossible() {
    for v in ["0.0", "-1.0"] {
        for (kind, from, key, dotted) in toml_keys() {
            let (t, line) = edit(&kind.good(), from, &format!("{key} = {v}"));
            refused(kind, Some(&t), Some(line), &[dotted, "allowed"]);
        }
    }
    refused(Kind::Cycle, Some(b"time_s,speed_kmh\n0,0\n1,-3.6\n"), Some(3), &["speed_kmh", ">= 0"]);
    refused(Kind::Pedals, Some(b"time_s,throttle\n0,0\n1,-0.5\n"), Some(3), &["throttle", "[0, 1]"]);
}

#[test]
fn efficiencies_outside_zero_to_one() {
    let g = Kind::Vehicle.good();
    for bad in ["0.0", "1.05", "-0.9"] {
        let (t, line) = edit(&g, "efficiency_motoring = ", &format!("efficiency_motoring = {bad} # "));
        refused(Kind::Vehicle, Some(&t), Some(line), &["driveline.efficiency_motoring", "allowed"]);
    }
}

#[test]
fn empty_binary_and_folder_files() {
    for kind in KINDS {
        for empty in ["", "\n", BOM] {
            refused(kind, Some(empty.as_bytes()), None, &["empty"]);
        }
        refused(kind, Some(BINARY), None, &["UTF-8"]);
        refused(kind, None, None, &["is a folder, not a file"]);
    }
}

#[test]
fn comma_decimals() {
    for (kind, from, key, dotted) in toml_keys() {
        let (t, line) = edit(&kind.good(), from, &format!("{key} = 12,5"));
        refused(kind, Some(&t), Some(line), &[dotted, "decimal comma", "`12.5`"]);
    }
    for (kind, head, column) in CSVS {
        refused(
            kind,
            Some(format!("{head}1,\"0,5\"\n").as_bytes()),
            Some(3),
            &[column, "decimal comma", "`0.5`"],
        );
        refused(
            kind,
            Some(format!("{head}1,0,5\n").as_bytes()),
            Some(3),
            &[column, "3 fields", "decimal comma"],
        );
    }
}

#[test]
fn non_monotonic_and_duplicate_times() {
    for (kind, head, _) in CSVS {
        refused(kind, Some(format!("{head}1,0\n1,0\n").as_bytes()), Some(4), &["time_s"]);
        refused(kind, Some(format!("{head}1,0\n0.5,0\n").as_bytes()), Some(4), &["time_s", "0.5"]);
    }
}

#[test]
fn missing_keys_and_columns() {
    for (kind, from, key, _) in toml_keys() {
        let (t, _) = edit(&kind.good(), from, "");
        refused(kind, Some(&t), None, &[&format!("missing key `{key}`")]);
    }
    refused(Kind::Cycle, Some(b"time_s,grade\n0,0\n1,0\n"), Some(1), &["no speed column"]);
    refused(Kind::Pedals, Some(b"time_s,brake\n0,0\n1,0\n"), Some(1), &["no such column", "throttle"]);
    refused(Kind::Profile, Some(b"time_s\n0\n1\n"), Some(1), &["no input column"]);
}

#[test]
fn unknown_units() {
    let (t, line) = edit(&Kind::Vehicle.good(), "curb_mass_kg = 180.0", "curb_mass_lb = 397.0");
    refused(Kind::Vehicle, Some(&t), Some(line), &["body.curb_mass_lb", "unknown key", "curb_mass_kg"]);
    refused(
        Kind::Cycle,
        Some(b"time_s,speed_furlongs\n0,0\n1,1\n"),
        Some(1),
        &["speed_furlongs", "unknown unit"],
    );
    refused(Kind::Pedals, Some(b"time_ms,throttle\n0,0\n1,1\n"), Some(1), &["time_ms", "unknown unit"]);
    refused(
        Kind::Profile,
        Some(b"time_s,armature_voltage_mv\n0,0\n1,1\n"),
        Some(1),
        &["armature_voltage_mv"],
    );
}

#[test]
fn a_missing_file_is_named() {
    for kind in KINDS {
        let (o, dir) = {
            let dir = tempfile::tempdir().unwrap();
            for k in kind.family().iter().filter(|k| **k != kind) {
                std::fs::write(dir.path().join(k.file()), k.contents()).unwrap();
            }
            let o = std::process::Command::new(env!("CARGO_BIN_EXE_tractive"))
                .current_dir(dir.path())
                .args(kind.command())
                .output()
                .unwrap();
            (o, dir)
        };
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{kind:?}: {e}");
        assert!(e.contains(kind.file()), "{kind:?}: {e}");
        assert!(!Path::new(&dir.path().join("out")).exists());
    }
}
