//! The Python package (`python/`, the native module `crates/tractive-py`) through its own pytest
//! suite (`python/tests/`): a venv under the target folder gets pytest, numpy, pandas, pyarrow,
//! polars and dask[distributed] from the registry, then `pip install ./python` (maturin builds the
//! module in release with `CARGO_TARGET_DIR` at this workspace's target folder, so it reuses the
//! library this test run compiled), then pytest runs with `TRACTIVE_BIN` at this build's
//! `tractive`, from which the suite takes its expected values (`summary.json`, `timeseries.csv`,
//! the sweep's Parquet rows, the error messages).
//!
//! Release builds only: the module is built in release (maturin's default), and only the release
//! profile's artefacts are there for it to reuse; a debug run says so and returns. Without
//! python3 (with venv) or the registry the test says why and returns; with
//! `TRACTIVE_REQUIRE_PYTHON` set (`.ci/run` sets it) that is a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

/// The packages the suite imports, installed before the package itself.
const TEST_PACKAGES: &[&str] = &["pytest", "numpy", "pandas", "pyarrow", "polars", "dask[distributed]"];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// The target folder this test binary was built in (`CARGO_TARGET_TMPDIR` is `<target>/tmp`).
fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).parent().unwrap().to_path_buf()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Runs `cmd`; `Err` with its output when it fails or cannot start.
fn run(cmd: &mut Command, what: &str) -> Result<Output, String> {
    match cmd.output() {
        Ok(o) if o.status.success() => Ok(o),
        Ok(o) => Err(format!("{what} failed ({}):\n{}", o.status, text(&o))),
        Err(e) => Err(format!("{what}: {e}")),
    }
}

/// The venv's python with the test packages; `Err(why)` when there is no python3 or registry.
fn venv() -> Result<PathBuf, String> {
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-venv");
    let py = venv.join("bin").join("python");
    if !py.exists() {
        run(Command::new("python3").args(["-m", "venv"]).arg(&venv), "python3 -m venv")?;
    }
    let imports = "import pytest, numpy, pandas, pyarrow, polars, dask, distributed";
    if run(Command::new(&py).args(["-c", imports]), "import").is_err() {
        run(
            Command::new(&py).args(["-m", "pip", "install", "--quiet"]).args(TEST_PACKAGES),
            "pip install the test packages",
        )?;
    }
    Ok(py)
}

#[test]
fn the_python_package_passes_its_pytest_suite() {
    if cfg!(debug_assertions) {
        eprintln!(
            "SKIPPED the_python_package_passes_its_pytest_suite: release builds only \
             (cargo test --release), where the package's build reuses the compiled library"
        );
        return;
    }
    let required = std::env::var_os("TRACTIVE_REQUIRE_PYTHON").is_some();
    let py = match venv() {
        Ok(py) => py,
        Err(why) if required => panic!("Python is required (TRACTIVE_REQUIRE_PYTHON) but unavailable: {why}"),
        Err(why) => {
            eprintln!(
                "SKIPPED the_python_package_passes_its_pytest_suite: {why}; set TRACTIVE_REQUIRE_PYTHON \
                 to make this a failure"
            );
            return;
        }
    };
    let root = workspace();
    let started = Instant::now();
    // Build errors are failures, not skips: the registry answered for the test packages.
    let install = run(
        Command::new(&py)
            .args(["-m", "pip", "install", "--quiet", "--no-deps", "--force-reinstall", "./python"])
            .current_dir(&root)
            .env("CARGO_TARGET_DIR", target_dir()),
        "pip install ./python",
    );
    if let Err(e) = install {
        panic!("{e}");
    }
    let built = started.elapsed().as_secs_f64();
    let pytest = Command::new(&py)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "python/tests"])
        .current_dir(&root)
        .env("TRACTIVE_BIN", env!("CARGO_BIN_EXE_tractive"))
        .env("TRACTIVE_REQUIRE_PYTHON", "1")
        .output()
        .expect("pytest starts");
    let out = text(&pytest);
    eprintln!(
        "python: pip install ./python {built:.0} s, pytest {:.0} s\n{}",
        started.elapsed().as_secs_f64() - built,
        out.lines().last().unwrap_or("")
    );
    assert!(pytest.status.success(), "pytest failed ({}):\n{out}", pytest.status);
}
