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
