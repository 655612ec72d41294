//! The bad-input classes of issue 15 through the commands that came later: `fit`, `validate` and
//! `fmu` (the "apply the same rules to every new command"). `run`, `bench` and `rig` are
//! in `bad_input.rs`. Each bad file is exit 2 with one `error:` line naming the file (and the line
//! and column where there is one) in words, no panic, nothing at `-o`/`--out`; a byte-order mark
//! and CRLF line ends read as any other file.

use std::path::{Path, PathBuf};
use std::process::Output;

const BINARY: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x01\0\xff\xfe\x00\x10";

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn tractive(dir: &Path, args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_tractive")).current_dir(dir).args(args).output().unwrap()
}

/// Exit 2, one `error:` line holding every one of `words`, nothing written at `out`.
fn refused(o: &Output, dir: &Path, out: &str, words: &[&str]) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked") && e.lines().count() == 1 && e.starts_with("error: "), "{e}");
    for w in words {
        assert!(e.contains(w), "`{w}` not in: {e}");
    }
    assert!(!dir.join(out).exists(), "{out} was written: {e}");
}

/// A bad file: its name, its bytes (`None`: a folder of that name), the words its error holds.
type BadFile = (&'static str, Option<Vec<u8>>, Vec<String>);

/// The bad files every reader is given.
fn bad_files(header: &str, row: &str, comma_row: &str) -> Vec<BadFile> {
    vec![
        (
            "binary.csv",
            Some(BINARY.to_vec()),
            vec!["binary.csv".into(), "not UTF-8 text (a binary file?) at byte 0".into()],
        ),
        ("folder.csv", None, vec!["folder.csv".into(), "is a folder, not a file".into()]),
        (
            "comma.csv",
            Some(format!("{header}\n{row}\n{comma_row}\n{row}\n").into_bytes()),
            vec!["comma.csv:3".into(), "decimal comma".into()],
        ),
    ]
}

fn write(dir: &Path, name: &str, bytes: &Option<Vec<u8>>) -> String {
    match bytes {
        Some(b) => std::fs::write(dir.join(name), b).unwrap(),
        None => std::fs::create_dir(dir.join(name)).unwrap(),
    }
    name.to_owned()
}

/// `fit calibration`: the file as given, with a BOM and CRLF (the same section), and every bad
/// file. A BOM used to hide the first column's name (`no column`), a decimal comma was "4 cells,
/// the header names 3", a binary file "stream did not contain valid UTF-8".
#[test]
fn fit_reads_a_bom_and_crlf_and_names_every_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = std::fs::read_to_string(examples().join("fit/potentiometer.csv")).unwrap();
    let fit = |file: &str| {
        tractive(
            d,
            &[
                "fit",
                "calibration",
                "--input",
                file,
                "--x",
                "potentiometer_v",
                "--y",
                "throttle_pct",
                "--json",
            ],
        )
    };
    std::fs::write(d.join("good.csv"), &good).unwrap();
    let want = fit("good.csv");
    assert!(want.status.success(), "{}", String::from_utf8_lossy(&want.stderr));
    std::fs::write(d.join("bom.csv"), format!("\u{feff}{}", good.replace('\n', "\r\n"))).unwrap();
    let got = fit("bom.csv");
    assert!(got.status.success(), "BOM + CRLF: {}", String::from_utf8_lossy(&got.stderr));
    assert_eq!(got.stdout, want.stdout);
    let mut lines = good.lines().filter(|l| !l.starts_with('#'));
    let (header, row) = (lines.next().unwrap(), lines.next().unwrap());
    let comma_row = row.replacen('.', ",", 1);
    for (name, bytes, words) in bad_files(header, row, &comma_row) {
        let file = write(d, name, &bytes);
        let o = tractive(
            d,
            &[
                "fit",
                "calibration",
                "--input",
                &file,
                "--x",
                "potentiometer_v",
                "--y",
                "throttle_pct",
                "-o",
                "cal.toml",
            ],
        );
        refused(&o, d, "cal.toml", &words.iter().map(String::as_str).collect::<Vec<_>>());
    }
}

/// `validate --machine`: every bad measured file (the decimal comma used to be "7 values where
/// the header has 6 columns", a binary file Rust's words).
#[test]
fn validate_names_every_bad_measured_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let machine = examples().join("validate/pm-dc-bench.toml").to_string_lossy().into_owned();
    let good = std::fs::read_to_string(examples().join("validate/pm-dc-bench-measured.csv")).unwrap();
    let mut lines = good.lines().filter(|l| !l.starts_with('#'));
    let (header, row) = (lines.next().unwrap(), lines.next().unwrap());
    // A row whose second value has a decimal comma: `0,0` where `0.0` was.
    let cells: Vec<&str> = row.split(',').collect();
    let mut comma: Vec<String> = cells.iter().map(|c| (*c).to_owned()).collect();
    comma[1] = "12,5".into();
    for (name, bytes, mut words) in bad_files(header, row, &comma.join(",")) {
        if name == "comma.csv" {
            words.push("`12,5`".into());
        }
        let file = write(d, name, &bytes);
        let o = tractive(d, &["validate", "--machine", &machine, "--input", &file, "--out", "val"]);
        refused(&o, d, "val", &words.iter().map(String::as_str).collect::<Vec<_>>());
    }
}

/// `fmu`: a folder or a binary file given for the vehicle or bench file.
#[test]
fn fmu_names_a_folder_or_binary_source() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("car.toml")).unwrap();
    std::fs::write(d.join("bench.toml"), BINARY).unwrap();
    let o = tractive(d, &["fmu", "--vehicle", "car.toml", "-o", "x.fmu"]);
    refused(&o, d, "x.fmu", &["car.toml", "is a folder, not a file"]);
    let o = tractive(d, &["fmu", "--bench", "bench.toml", "-o", "x.fmu"]);
    refused(
        &o,
        d,
        "x.fmu",
        &["bench.toml", "not UTF-8 text (a binary file?) at byte 0; a TOML text file is expected"],
    );
}
