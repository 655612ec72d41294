//! `tractive fit …`: parameters from test data (the library's `fit` module), written as the
//! vehicle file's own sections (`[motor]`, `[road_load]`, `[motor.flux]`, `[calibration]`) with
//! every value's standard error, 95 % interval and source as comments; `--json` prints the same
//! under the same key names. Everything is read and fitted before anything is written; the file
//! goes through the staged outputs (whole or not at all). A bad file or a fit that does not
//! converge is bad input: exit 2.

use std::path::PathBuf;

use clap::{Args, Subcommand, ValueEnum};
use serde_json::{Value, json};
use tractive::fit::calibration::fit_calibration;
use tractive::fit::coast_down::{CoastDownOptions, fit_coast_down};
use tractive::fit::data::{SteadyOptions, TestData};
use tractive::fit::dc_motor::{DcMotorOptions, DcMotorTests, Given, fit_dc_motor};
use tractive::fit::flux::{ArmatureResistance, fit_flux};
use tractive::fit::inductance::{CircuitDrive, PiGains};
use tractive::fit::resistance::fit_resistance_table;
use tractive::fit::toml_out::{calibration_section, flux_section, motor_section, road_load_section};
use tractive::table::Table1;

use super::run::input;
use crate::CliError;
use crate::outln;
use crate::outputs::{Outputs, Spec};

/// Arguments of `tractive fit`.
#[derive(Args)]
pub struct FitArgs {
    #[command(subcommand)]
    command: FitCommand,
}

/// The fits.
#[derive(Subcommand)]
pub enum FitCommand {
    /// A permanent-magnet DC motor from whichever of its tests are given (002 §4.1): writes a
    /// `[motor]` section (model = "permanent_magnet_dc").
    DcMotor(DcMotorArgs),
    /// The flux constant K(I_f) of a separately excited machine from no-load runs (000 Table 2):
    /// writes `[motor.flux]`.
    Flux(FluxArgs),
    /// Road-load coefficients f0, f1, f2 from a vehicle coast-down: writes `[road_load]`.
    CoastDown(CoastDownArgs),
    /// A polynomial sensor calibration (000 eq. A-1): writes `[calibration]`.
    Calibration(CalibrationArgs),
    /// Tabulate a vehicle's physical machine with its controller (or measured steady points) into
    /// the efficiency-map `[motor]` section the quasi-static mode uses.
    EfficiencyMap(super::fit_map::EfficiencyMapArgs),
}

/// Where the result goes.
#[derive(Args)]
pub struct OutputArgs {
    /// Write the section to this TOML file (without it, the section is printed).
    #[arg(short = 'o', long = "out")]
    out: Option<PathBuf>,
    /// Print every fitted value with its standard error and 95 % interval as JSON.
    #[arg(long)]
    json: bool,
}

/// How the locked-rotor transient drives the R-L model.
#[derive(Clone, Copy, ValueEnum)]
enum DriveArg {
    /// The measured armature_voltage_v drives it; armature_current_a is compared.
    Voltage,
    /// current_reference_a through the driver's PI loop (--kp, --ki); armature_voltage_v is compared.
    CurrentLoop,
}

/// Arguments of `tractive fit dc-motor`.
#[derive(Args)]
pub struct DcMotorArgs {
    /// Locked-rotor test: time_s, armature_voltage_v, armature_current_a (R from steady segments, L from the transient).
    #[arg(long)]
    locked_rotor: Option<PathBuf>,
    /// Back-EMF test at zero current: speed_radps|speed_rpm, armature_voltage_v.
    #[arg(long)]
    back_emf: Option<PathBuf>,
    /// Steady states, one row per point: speed_radps|speed_rpm and armature_current_a (or armature_voltage_v).
    #[arg(long)]
    steady_state: Option<PathBuf>,
    /// Voltage-step response: time_s, speed_radps|speed_rpm, optional armature_voltage_v (002 eq. 18).
    #[arg(long)]
    step: Option<PathBuf>,
    /// Current-step response: time_s, armature_current_a, speed_radps|speed_rpm (002 eq. 26).
    #[arg(long)]
    current_step: Option<PathBuf>,
    /// Unpowered coast-down: time_s, speed_radps|speed_rpm (or open-circuit armature_voltage_v) (000 eq. 3).
    #[arg(long)]
    coast_down: Option<PathBuf>,
    /// The inductance model's drive.
    #[arg(long, value_enum, default_value = "voltage")]
    drive: DriveArg,
    /// --drive current-loop: the driver's proportional gain, V/A.
    #[arg(long, allow_negative_numbers = true)]
    kp: Option<f64>,
    /// --drive current-loop: the driver's integral gain, V/(A·s).
    #[arg(long, allow_negative_numbers = true)]
    ki: Option<f64>,
    /// R, Ω, when no --locked-rotor is given.
    #[arg(long, allow_negative_numbers = true)]
    armature_resistance_ohm: Option<f64>,
    /// L, H, when no --locked-rotor is given (with one: the starting guess).
    #[arg(long, allow_negative_numbers = true)]
    armature_inductance_h: Option<f64>,
    /// K, V·s/rad, when no --back-emf is given.
    #[arg(long, allow_negative_numbers = true)]
    flux_constant_v_s_per_rad: Option<f64>,
    /// T_c, N·m, when no --steady-state is given.
    #[arg(long, allow_negative_numbers = true)]
    coulomb_torque_nm: Option<f64>,
    /// d_m, N·m·s/rad, when no --steady-state is given.
    #[arg(long, allow_negative_numbers = true)]
    viscous_nm_s_per_rad: Option<f64>,
    /// J, kg·m², when no step or coast-down is given.
    #[arg(long, allow_negative_numbers = true)]
    rotor_inertia_kgm2: Option<f64>,
    #[command(flatten)]
    output: OutputArgs,
}

/// The form of K(I_f) written.
#[derive(Clone, Copy, ValueEnum)]
enum FluxForm {
    /// model = "polynomial" (c₁·I_f + c₂·I_f² + …).
    Polynomial,
    /// model = "table" (one point per run).
    Table,
}

/// Arguments of `tractive fit flux`.
#[derive(Args)]
pub struct FluxArgs {
    /// No-load runs, one row each: armature_voltage_v, armature_current_a, field_current_a, speed_rpm|speed_radps.
    #[arg(long)]
    no_load: PathBuf,
    /// R_a, Ω (or --armature-resistance-table).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "armature_resistance_table")]
    armature_resistance_ohm: Option<f64>,
    /// R_a(I_a) points: armature_voltage_v, armature_current_a (000 Table 1).
    #[arg(long)]
    armature_resistance_table: Option<PathBuf>,
    /// Polynomial terms, 1 to 5.
    #[arg(long, allow_negative_numbers = true, default_value_t = 3)]
    degree: usize,
    /// The form written.
    #[arg(long, value_enum, default_value = "polynomial")]
    form: FluxForm,
    #[command(flatten)]
    output: OutputArgs,
}

/// Arguments of `tractive fit coast-down`.
#[derive(Args)]
pub struct CoastDownArgs {
    /// Coast-down trace: time_s, speed_mps|speed_kmh.
    #[arg(long)]
    input: PathBuf,
    /// Equivalent mass m_e, kg (test mass plus rotating inertia referred to the wheel).
    #[arg(long, allow_negative_numbers = true)]
    mass_kg: f64,
    /// Samples slower than this are left out, m/s.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.0)]
    min_speed_mps: f64,
    #[command(flatten)]
    output: OutputArgs,
}

/// Arguments of `tractive fit calibration`.
#[derive(Args)]
pub struct CalibrationArgs {
    /// Calibration points, one row each.
    #[arg(long)]
    input: PathBuf,
    /// The input column (the raw sensor signal, e.g. potentiometer_v).
    #[arg(long)]
    x: String,
    /// The output column (the physical value, e.g. throttle_pct).
    #[arg(long)]
    y: String,
    /// Polynomial degree, 1 to 6.
    #[arg(long, allow_negative_numbers = true, default_value_t = 2)]
    degree: usize,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(a: FitArgs) -> Result<(), CliError> {
    match a.command {
        FitCommand::DcMotor(a) => dc_motor(a),
        FitCommand::Flux(a) => flux(a),
        FitCommand::CoastDown(a) => coast_down(a),
        FitCommand::Calibration(a) => calibration(a),
        FitCommand::EfficiencyMap(a) => super::fit_map::run(a),
    }
}

fn read(p: &Option<PathBuf>) -> Result<Option<TestData>, CliError> {
    p.as_deref().map(TestData::from_path).transpose().map_err(input)
}

/// Writes `text` to -o (staged) and prints the JSON, or prints `text`.
fn emit(o: &OutputArgs, text: &str, json: Value) -> Result<(), CliError> {
    let specs: Vec<Spec> = o.out.iter().map(|p| Spec::file("--out", p)).collect();
    let mut outs = Outputs::check(&specs)?;
    if let Some(p) = &o.out {
        let staged = outs.path(0)?;
        std::fs::write(&staged, text)
            .map_err(|e| CliError::Other(format!("--out {}: cannot write: {e}", p.display())))?;
    }
    outs.commit()?;
    if o.json {
        let s = serde_json::to_string_pretty(&json).map_err(|e| CliError::Other(e.to_string()))?;
        outln!("{s}")?;
    } else if let Some(p) = &o.out {
        for l in text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
            outln!("{l}")?;
        }
        outln!("\nwrote {}", p.display())?;
    } else {
        crate::out!("{text}")?;
    }
    Ok(())
}

fn provenance(files: &[(&str, &Option<PathBuf>)]) -> String {
    let mut s = format!("written by `tractive fit` {} from:", env!("CARGO_PKG_VERSION"));
    for (flag, p) in files {
        if let Some(p) = p {
            s.push_str(&format!("\n  {flag} {}", p.display()));
        }
    }
    s
}

fn to_json<T: serde::Serialize>(v: &T) -> Result<Value, CliError> {
    serde_json::to_value(v).map_err(|e| CliError::Other(e.to_string()))
}

/// A number flag's value checked by `check` (a library range check), its error named after the
/// flag typed.
fn flag(
    name: &str,
    v: Option<f64>,
    check: fn(&str, f64) -> Result<f64, tractive::params::ParamError>,
) -> Result<Option<f64>, CliError> {
    v.map(|x| check(name, x).map_err(|e| crate::flags::param(name, e, ""))).transpose()
}

/// A whole-number flag within `[min, max]`, named after the flag.
fn whole(name: &str, v: usize, min: usize, max: usize) -> Result<usize, CliError> {
    if (min..=max).contains(&v) {
        Ok(v)
    } else {
        Err(CliError::Input(format!("`{name}` = {v} is out of range; allowed: {min} to {max}")))
    }
}

fn dc_motor(a: DcMotorArgs) -> Result<(), CliError> {
    use tractive::params::{non_negative, positive};
    flag("--kp", a.kp, positive)?;
    flag("--ki", a.ki, positive)?;
    flag("--armature-resistance-ohm", a.armature_resistance_ohm, positive)?;
    flag("--armature-inductance-h", a.armature_inductance_h, positive)?;
    flag("--flux-constant-v-s-per-rad", a.flux_constant_v_s_per_rad, positive)?;
    flag("--coulomb-torque-nm", a.coulomb_torque_nm, non_negative)?;
    flag("--viscous-nm-s-per-rad", a.viscous_nm_s_per_rad, non_negative)?;
    flag("--rotor-inertia-kgm2", a.rotor_inertia_kgm2, positive)?;
    let drive = match (a.drive, a.kp, a.ki) {
        (DriveArg::Voltage, None, None) => CircuitDrive::Voltage,
        (DriveArg::Voltage, _, _) => {
            return Err(CliError::Input("--kp and --ki are the gains of --drive current-loop".into()));
        }
        (DriveArg::CurrentLoop, Some(kp), Some(ki)) => {
            CircuitDrive::CurrentLoop(PiGains { kp_v_per_a: kp, ki_v_per_a_s: ki })
        }
        (DriveArg::CurrentLoop, _, _) => {
            return Err(CliError::Input(
                "--drive current-loop needs the driver's gains --kp (V/A) and --ki (V/(A·s))".into(),
            ));
        }
    };
    let tests = DcMotorTests {
        locked_rotor: read(&a.locked_rotor)?,
        back_emf: read(&a.back_emf)?,
        steady_state: read(&a.steady_state)?,
        step: read(&a.step)?,
        current_step: read(&a.current_step)?,
        coast_down: read(&a.coast_down)?,
    };
    let given = Given {
        armature_resistance_ohm: a.armature_resistance_ohm,
        armature_inductance_h: a.armature_inductance_h,
        flux_constant_v_s_per_rad: a.flux_constant_v_s_per_rad,
        coulomb_torque_nm: a.coulomb_torque_nm,
        viscous_nm_s_per_rad: a.viscous_nm_s_per_rad,
        rotor_inertia_kgm2: a.rotor_inertia_kgm2,
    };
    let opts = DcMotorOptions { drive, ..DcMotorOptions::default() };
    let f = fit_dc_motor(&tests, &given, &opts).map_err(input)?;
    let header = provenance(&[
        ("--locked-rotor", &a.locked_rotor),
        ("--back-emf", &a.back_emf),
        ("--steady-state", &a.steady_state),
        ("--step", &a.step),
        ("--current-step", &a.current_step),
        ("--coast-down", &a.coast_down),
    ]);
    let text = motor_section(&f, "motor", &header).map_err(input)?;
    emit(&a.output, &text, json!({ "motor": to_json(&f)? }))
}

fn flux(a: FluxArgs) -> Result<(), CliError> {
    flag("--armature-resistance-ohm", a.armature_resistance_ohm, tractive::params::positive)?;
    whole("--degree", a.degree, 1, 5)?;
    let data = TestData::from_path(&a.no_load).map_err(input)?;
    let ra = match (&a.armature_resistance_ohm, &a.armature_resistance_table) {
        (Some(r), None) => ArmatureResistance::Constant(*r),
        (None, Some(p)) => {
            let t = fit_resistance_table(&TestData::from_path(p).map_err(input)?, &SteadyOptions::default())
                .map_err(input)?;
            ArmatureResistance::Table(
                Table1::new("armature_resistance", t.current_a, t.resistance_ohm).map_err(input)?,
            )
        }
        _ => {
            return Err(CliError::Input(
                "give --armature-resistance-ohm or --armature-resistance-table".into(),
            ));
        }
    };
    let f = fit_flux(&data, &ra, a.degree).map_err(input)?;
    let header = provenance(&[
        ("--no-load", &Some(a.no_load.clone())),
        ("--armature-resistance-table", &a.armature_resistance_table),
    ]);
    let text = flux_section(&f, "motor.flux", matches!(a.form, FluxForm::Polynomial), &header);
    emit(&a.output, &text, json!({ "motor": { "flux": to_json(&f)? } }))
}

fn coast_down(a: CoastDownArgs) -> Result<(), CliError> {
    // The library's ranges (`fit::coast_down`), named after the flags.
    flag("--mass-kg", Some(a.mass_kg), |f, v| tractive::params::within(f, v, 0.001, 1e7))?;
    flag("--min-speed-mps", Some(a.min_speed_mps), |f, v| tractive::params::within(f, v, 0.0, 1000.0))?;
    let data = TestData::from_path(&a.input).map_err(input)?;
    let f = fit_coast_down(&data, &CoastDownOptions { mass_kg: a.mass_kg, min_speed_mps: a.min_speed_mps })
        .map_err(input)?;
    let header = provenance(&[("--input", &Some(a.input.clone()))]) + &format!("\n  --mass-kg {}", a.mass_kg);
    let text = road_load_section(&f, &header);
    emit(&a.output, &text, json!({ "road_load": to_json(&f)? }))
}

fn calibration(a: CalibrationArgs) -> Result<(), CliError> {
    whole("--degree", a.degree, 1, 6)?;
    let data = TestData::from_path(&a.input).map_err(input)?;
    let f = fit_calibration(&data, &a.x, &a.y, a.degree).map_err(input)?;
    let header = provenance(&[("--input", &Some(a.input.clone()))]);
    let text = calibration_section(&f, &header);
    emit(&a.output, &text, json!({ "calibration": to_json(&f)? }))
}
