//! `tractive fmu`: packs a vehicle (preset or file) or a bench file into an FMI 2.0 or FMI 3.0
//! co-simulation FMU (`docs/fmu.md`, ADR 0007). The FMU holds `modelDescription.xml`, the
//! binary `binaries/linux64/tractive.so` (FMI 2) or `binaries/x86_64-linux/tractive.so` (FMI 3)
//! — the workspace's `libtractive_fmu.so`, found beside this executable or at
//! `$TRACTIVE_FMU_LIB` — and the file with the FMU's own `tractive-fmu.toml` under `resources/`.
//! The model is built once here, so a file the binary would refuse is refused now; the `.fmu` is
//! written through the staged outputs (whole or not at all).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use tractive_fmu::spec::MODEL_IDENTIFIER;
use tractive_fmu::{Config, DriverKind, FmiVersion, Source, Spec};

use crate::CliError;
use crate::outln;
use crate::outputs::{Outputs, Spec as OutSpec};

/// The shared library's file name, as cargo builds it.
const LIBRARY: &str = "libtractive_fmu.so";

/// Arguments of `tractive fmu`.
#[derive(Args)]
pub struct FmuArgs {
    /// Vehicle preset name or vehicle file (TOML): the vehicle on the road, dynamic mode.
    #[arg(long, conflicts_with = "bench", required_unless_present = "bench")]
    vehicle: Option<String>,
    /// Bench file (TOML: [motor], [bench]): the machine on its shaft, fed by its terminal voltages.
    #[arg(long)]
    bench: Option<PathBuf>,
    /// The FMU file to write (`.fmu`).
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
    /// FMI version.
    #[arg(long, value_enum, default_value = "2")]
    fmi: FmiArg,
    /// A vehicle's pedals: `open-loop` — the inputs `throttle` and `brake`; `builtin` — the file's
    /// driver follows the inputs `speed_ref_mps` and `speed_ref_preview_mps`.
    #[arg(long, value_enum, ignore_case = true, default_value = "open-loop")]
    driver: DriverArg,
}

/// `--fmi`.
#[derive(Clone, Copy, ValueEnum)]
enum FmiArg {
    /// FMI 2.0 co-simulation.
    #[value(name = "2")]
    Two,
    /// FMI 3.0 co-simulation.
    #[value(name = "3")]
    Three,
}

/// `--driver`.
#[derive(Clone, Copy, ValueEnum)]
enum DriverArg {
    /// The file's (or the default) driver model follows a speed reference.
    Builtin,
    /// The pedals are inputs.
    OpenLoop,
}

/// The vehicle or bench text, its name under `resources/`, its folder.
fn read_source(a: &FmuArgs) -> Result<(Source, String, String, Option<PathBuf>), CliError> {
    let read = |p: &Path| {
        tractive::error::read_input_text(p, "a TOML text file")
            .map_err(|e| CliError::Input(format!("{}: cannot read the file: {e}", p.display())))
    };
    let folder = |p: &Path| p.parent().map(Path::to_path_buf).filter(|d| !d.as_os_str().is_empty());
    match (&a.vehicle, &a.bench) {
        (Some(v), _) => {
            let driver = match a.driver {
                DriverArg::Builtin => DriverKind::Builtin,
                DriverArg::OpenLoop => DriverKind::OpenLoop,
            };
            let source = Source::Vehicle { driver };
            match tractive::presets::vehicle(v) {
                Some(p) => Ok((source, p.toml.to_owned(), format!("{}.toml", p.name), None)),
                None => {
                    let p = Path::new(v);
                    if !p.exists() && !v.contains(['/', '.']) {
                        let names: Vec<&str> = tractive::presets::VEHICLES.iter().map(|p| p.name).collect();
                        return Err(CliError::Input(format!(
                            "--vehicle {v}: no such preset or file (presets: {})",
                            names.join(", ")
                        )));
                    }
                    Ok((source, read(p)?, "vehicle.toml".into(), folder(p)))
                }
            }
        }
        (None, Some(b)) => Ok((Source::Bench, read(b)?, "bench.toml".into(), folder(b))),
        (None, None) => Err(CliError::Input("give --vehicle or --bench".into())),
    }
}

/// The binary to pack: `$TRACTIVE_FMU_LIB`, or `libtractive_fmu.so` beside this executable (or
/// in its `deps/`, where cargo leaves a dependency's library).
fn library() -> Result<PathBuf, CliError> {
    if let Some(p) = std::env::var_os("TRACTIVE_FMU_LIB") {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(CliError::Other(format!("TRACTIVE_FMU_LIB={}: no such file", p.display())))
        };
    }
    let exe =
        std::env::current_exe().map_err(|e| CliError::Other(format!("cannot find this executable: {e}")))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates = [dir.join(LIBRARY), dir.join("deps").join(LIBRARY)];
    candidates.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
        CliError::Other(format!(
            "the FMU binary {LIBRARY} is not beside {} (build it with `cargo build -p tractive-fmu`, same profile), and TRACTIVE_FMU_LIB is not set",
            exe.display()
        ))
    })
}

/// Checks that the file works alone, as it will inside the FMU (`resources/` holds only it): a
/// file that names other files by relative path (a map CSV, a pedal file) is refused here.
fn self_contained(spec: &Spec) -> Result<(), CliError> {
    let dir = std::env::temp_dir().join(format!(".tractive-fmu-check-{}", std::process::id()));
    let written = std::fs::create_dir_all(&dir).and_then(|()| {
        spec.resources().iter().try_for_each(|(name, text)| std::fs::write(dir.join(name), text))
    });
    let result = written
        .map_err(|e| CliError::Other(format!("{}: {e}", dir.display())))
        .and_then(|()| Spec::from_resources(&dir).map(|_| ()).map_err(|e| {
            CliError::Input(format!(
                "the file does not work alone, as the FMU would hold it (only the file goes under resources/; put what it names inline): {e}"
            ))
        }));
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// Writes the FMU archive to `path`.
fn write_fmu(path: &Path, spec: &Spec, version: FmiVersion, binary: &[u8]) -> Result<(), CliError> {
    let other = |e: &dyn std::fmt::Display| CliError::Other(format!("{}: {e}", path.display()));
    let file = std::fs::File::create(path).map_err(|e| other(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let deflated =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    // A debug build's deflate takes a minute over its ~130 MB debug library: it stores the
    // binary instead (a release build deflates everything).
    let binary_options = if cfg!(debug_assertions) {
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored)
    } else {
        deflated
    };
    let description = match version {
        FmiVersion::Two => tractive_fmu::xml::fmi2(spec),
        FmiVersion::Three => tractive_fmu::xml::fmi3(spec),
    };
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), description.into_bytes()),
        (format!("binaries/{}/{MODEL_IDENTIFIER}.so", version.platform_folder()), binary.to_vec()),
    ];
    for (name, text) in spec.resources() {
        entries.push((format!("resources/{name}"), text.into_bytes()));
    }
    for (k, (name, bytes)) in entries.iter().enumerate() {
        zip.start_file(name.as_str(), if k == 1 { binary_options } else { deflated })
            .map_err(|e| other(&e))?;
        zip.write_all(bytes).map_err(|e| other(&e))?;
    }
    zip.finish().map_err(|e| other(&e))?.sync_all().map_err(|e| other(&e))?;
    Ok(())
}

/// Runs the command.
pub fn run(a: FmuArgs) -> Result<(), CliError> {
    if a.out.extension().is_none_or(|e| e != "fmu") {
        return Err(CliError::Input(format!("-o {}: an FMU file's name ends in .fmu", a.out.display())));
    }
    let (source, text, file, base_dir) = read_source(&a)?;
    // Errors name the file the user gave (a preset's are its own).
    let name = match (&a.vehicle, &a.bench) {
        (Some(v), _) => tractive::presets::vehicle(v).is_none().then(|| v.clone()),
        (None, b) => b.as_ref().map(|b| b.display().to_string()),
    };
    let spec = Spec::new_named(Config { source, file }, text, base_dir.as_deref(), name.as_deref())
        .map_err(CliError::Input)?;
    self_contained(&spec)?;
    let binary_path = library()?;
    let binary = std::fs::read(&binary_path)
        .map_err(|e| CliError::Other(format!("{}: cannot read: {e}", binary_path.display())))?;
    let mut outs = Outputs::check(&[OutSpec::file("-o", &a.out)])?;
    let version = match a.fmi {
        FmiArg::Two => FmiVersion::Two,
        FmiArg::Three => FmiVersion::Three,
    };
    write_fmu(&outs.path(0)?, &spec, version, &binary)?;
    outs.commit()?;
    let count = |c| spec.variables.iter().filter(|v| v.causality == c).count();
    use tractive_fmu::spec::Causality;
    outln!(
        "wrote {} (FMI {}, co-simulation): {} outputs, {} inputs, {} parameters; internal step ≤ {:.3e} s",
        a.out.display(),
        if version == FmiVersion::Two { "2.0" } else { "3.0" },
        count(Causality::Output),
        count(Causality::Input),
        count(Causality::Parameter),
        spec.default_max_step_s
    )?;
    Ok(())
}
