//! The XiL bench file (`docs/xil.md`, "Bench file"): 004's downscaled motor-in-the-loop bench —
//! the motor under test with its inverter, the load machine with its inverter in speed mode, one
//! DC bus, the compliant coupling between the two shafts and the bench's friction — parsed by serde
//! (unknown keys refused), then validated into an [`XilBench`] whose every error names the dotted
//! key and its allowed range ([`crate::error::load_toml`] adds the file and line), like the vehicle,
//! bench and rig files.
//!
//! Sections (all required):
//!
//! | section | what | keys |
//! |---|---|---|
//! | `[motor]`, `[motor.friction]` | the motor under test (SuT), `model = "pmsm"` | the vehicle file's PMSM keys (`machines/pmsm/config.rs`) |
//! | `[motor_controller]` | its inverter in torque mode | the vehicle file's `[motor_controller]` |
//! | `[motor_rating]` | the SuT's continuous ratings without friction, the scaling's inputs (004 Table 2) | `max_torque_nm`, `max_power_w`, `max_speed_rpm` |
//! | `[dc_bus]` | the shared DC bus (004 §3: a PSU, 37.3 V) | `voltage_v`, optional `source_resistance_ohm` |
//! | `[load_motor]`, `[load_motor.friction]` | the load machine, `model = "pmsm"` | as `[motor]` |
//! | `[load_motor_controller]` | its inverter | as `[motor_controller]` |
//! | `[load_speed_loop]` | its speed control (004 §3: speed mode) | `bandwidth_hz` |
//! | `[coupling]` | the shaft coupling (004 §3: a spider coupling) | `stiffness_nm_per_rad`, `damping_nm_s_per_rad` |
//! | `[friction]` | the bench's friction as 004 measures it, both machines and the coupling together (004 eq. 5) | the `[motor.friction]` keys |
//!
//! Conventions of the PMSM keys: amplitude-invariant dq (peak phase quantities, `P = 1.5·(v_d·i_d +
//! v_q·i_q)`), ψ the peak phase magnet flux linkage, `T = 1.5·p·ψ·i_q` (`machines/pmsm/flux.rs`).
//!
//! Checks beyond each key's range: both machines are PMSMs; the rating lies inside what the motor
//! under test gives on its bus (`T_rated ≤ T_max(0)`, `P_rated/ω_rated ≤ T_max(ω_rated)`,
//! `ω_rated ≤` the drive's top speed), and `π3 = P_max/(ω_max·τ_max) ≤ 1`; the bench's friction at the
//! rated speed leaves shaft torque (`τ_f(ω_rated) < P_rated/ω_rated`).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::control::{MotorController, MotorControllerConfig, machine_and_controller};
use crate::drive::{Drive, drive_for};
use crate::error::{LoadError, Location, load_toml};
use crate::machines::dc::{Friction, FrictionConfig};
use crate::machines::pmsm::Pmsm;
use crate::machines::{Machine, MotorConfig};
use crate::mechanics::{CompliantCoupling, CompliantCouplingConfig};
use crate::params::{self, Number, ParamError};
use crate::power::Converter;
use crate::units::{RADPS_PER_RPM, rpm_to_radps};

/// An XiL bench file, as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct XilBenchConfig {
    /// Name shown in reports.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `[motor]`: the motor under test, the vehicle file's keys, `model = "pmsm"`.
    pub motor: MotorConfig,
    /// `[motor_controller]`: its inverter (torque mode), the vehicle file's keys.
    pub motor_controller: MotorControllerConfig,
    /// `[motor_rating]`: the motor under test's continuous ratings without friction.
    pub motor_rating: MotorRatingConfig,
    /// `[dc_bus]`: the DC bus both inverters share.
    pub dc_bus: DcBusConfig,
    /// `[load_motor]`: the load machine, the vehicle file's keys, `model = "pmsm"`.
    pub load_motor: MotorConfig,
    /// `[load_motor_controller]`: its inverter, the vehicle file's keys.
    pub load_motor_controller: MotorControllerConfig,
    /// `[load_speed_loop]`: the load machine's speed control.
    pub load_speed_loop: SpeedLoopConfig,
    /// `[coupling]`: the compliant coupling between the two shafts (`mechanics::coupling`).
    pub coupling: CompliantCouplingConfig,
    /// `[friction]`: the bench's friction `τ_f = sign(ω)·(τ_f0 + K_f·|ω|)` (004 eq. 5), the
    /// `[motor.friction]` keys.
    pub friction: FrictionConfig,
}

/// `[motor_rating]`: the continuous ratings of the motor under test without the bench's friction,
/// as 004 Table 2 states them; the scaling's `τ̃_max`, `P̃_max`, `ω̃_max`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotorRatingConfig {
    /// Maximum torque τ_max, N·m, > 0.
    pub max_torque_nm: f64,
    /// Maximum power P_max, W, > 0, at most `max_torque_nm·max_speed` (π3 ≤ 1).
    pub max_power_w: f64,
    /// Maximum speed ω_max, rpm, > 0.
    pub max_speed_rpm: f64,
}

/// `[dc_bus]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DcBusConfig {
    /// The bus voltage the supply holds, V, 1 … 1500.
    pub voltage_v: f64,
    /// The supply's internal resistance, Ω, 0 … 100 (default 0: a stiff supply).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source_resistance_ohm: Option<f64>,
}

/// `[load_speed_loop]`: the load inverter's speed control (004 §3: the maxon EPOS 3 "operates in
/// speed-controlled mode").
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedLoopConfig {
    /// Closed-loop bandwidth of the speed control, Hz, 0.01 … 10 000.
    pub bandwidth_hz: f64,
}

/// The motor under test's continuous ratings, SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rating {
    /// τ_max, N·m.
    pub max_torque_nm: f64,
    /// P_max, W.
    pub max_power_w: f64,
    /// ω_max, rad/s.
    pub max_speed_radps: f64,
}

impl Rating {
    /// `π3 = P_max/(ω_max·τ_max)` (004 §5).
    pub fn pi3(&self) -> f64 {
        self.max_power_w / (self.max_speed_radps * self.max_torque_nm)
    }

    /// The rated torque at speed ω ≥ 0: `min(τ_max, P_max/ω)` up to `ω_max`, zero above, N·m.
    pub fn torque_at_nm(&self, speed_radps: f64) -> f64 {
        let w = speed_radps.abs();
        if w > self.max_speed_radps * (1.0 + 1e-12) {
            0.0
        } else if w * self.max_torque_nm > self.max_power_w {
            self.max_power_w / w
        } else {
            self.max_torque_nm
        }
    }
}

/// One machine of the bench, validated: the machine alone, the quasi-static machine under its
/// inverter at the bus voltage (its envelope), the inverter, and the drive for the dynamic mode.
#[derive(Debug, Clone)]
pub struct BenchMachine {
    /// The PMSM itself (its own limits).
    pub pmsm: Pmsm,
    /// The machine under its inverter's limits at the bus voltage (envelope, losses).
    pub machine: Machine,
    /// The inverter (limits, current loops, losses).
    pub controller: MotorController,
    /// Machine, inverter and controller for the dynamic mode (`drive_for`, ideal converter: the
    /// inverter's own losses are in `controller`).
    pub drive: Drive,
}

/// A validated XiL bench.
#[derive(Debug, Clone)]
pub struct XilBench {
    /// Name.
    pub name: String,
    /// The motor under test with its inverter (torque mode).
    pub motor: BenchMachine,
    /// Its continuous ratings without friction (the scaling's inputs).
    pub rating: Rating,
    /// Bus voltage, V.
    pub dc_bus_voltage_v: f64,
    /// The supply's internal resistance, Ω.
    pub dc_bus_source_resistance_ohm: f64,
    /// The load machine with its inverter (speed mode).
    pub load: BenchMachine,
    /// Speed-loop bandwidth of the load inverter, Hz.
    pub load_speed_loop_bandwidth_hz: f64,
    /// The compliant coupling.
    pub coupling: CompliantCoupling,
    /// The bench's friction (004 eq. 5).
    pub friction: Friction,
    /// The file as written.
    pub config: XilBenchConfig,
}

/// Validates one machine section and its inverter section. The machine code names its keys
/// `motor.*` and `motor_controller.*`; they are renamed to `section.*` and `controller_section.*`.
fn bench_machine(
    motor: &MotorConfig,
    controller: &MotorControllerConfig,
    bus_v: f64,
    section: &str,
    controller_section: &str,
    base_dir: Option<&Path>,
) -> Result<BenchMachine, ParamError> {
    let rename = |e: ParamError| rebase(e, section, controller_section);
    let MotorConfig::Pmsm(p) = motor else {
        return Err(ParamError::invalid(
            format!("{section}.model"),
            "an XiL bench machine is a PMSM: model = \"pmsm\" (004 §3: both machines are the same 170 W PMSM)",
        ));
    };
    let pmsm = Pmsm::from_config(p, section)?;
    let (machine, controller) =
        machine_and_controller(motor, Some(controller), bus_v, base_dir).map_err(rename)?;
    let controller = controller.ok_or_else(|| ParamError::invalid(controller_section, "missing"))?;
    let drive = drive_for(&machine, Some(&controller), Converter { efficiency: 1.0 }).map_err(rename)?;
    Ok(BenchMachine { pmsm, machine, controller, drive })
}

/// `motor.x` → `section.x`, `motor_controller.x` → `controller_section.x` (other keys unchanged).
fn rebase(e: ParamError, section: &str, controller_section: &str) -> ParamError {
    let renamed = |f: &str| -> String {
        if let Some(rest) = f.strip_prefix("motor_controller") {
            format!("{controller_section}{rest}")
        } else if let Some(rest) = f.strip_prefix("motor") {
            format!("{section}{rest}")
        } else {
            f.to_owned()
        }
    };
    match e {
        ParamError::OutOfRange { field, value, allowed } => {
            ParamError::OutOfRange { field: renamed(&field), value, allowed }
        }
        ParamError::NotFinite { field } => ParamError::NotFinite { field: renamed(&field) },
        ParamError::Invalid { field, message } => ParamError::Invalid { field: renamed(&field), message },
    }
}

impl XilBench {
    /// Validates a parsed XiL bench file; `base_dir` resolves relative paths (none today).
    pub fn from_config(c: &XilBenchConfig, base_dir: Option<&Path>) -> Result<Self, ParamError> {
        if c.name.trim().is_empty() {
            return Err(ParamError::invalid("name", "must not be empty"));
        }
        let bus_v = params::within("dc_bus.voltage_v", c.dc_bus.voltage_v, 1.0, 1500.0)?;
        let source_r = params::within(
            "dc_bus.source_resistance_ohm",
            c.dc_bus.source_resistance_ohm.unwrap_or(0.0),
            0.0,
            100.0,
        )?;
        let motor =
            bench_machine(&c.motor, &c.motor_controller, bus_v, "motor", "motor_controller", base_dir)?;
        let r = &c.motor_rating;
        let rating = Rating {
            max_torque_nm: params::positive("motor_rating.max_torque_nm", r.max_torque_nm)?,
            max_power_w: params::positive("motor_rating.max_power_w", r.max_power_w)?,
            max_speed_radps: rpm_to_radps(params::positive("motor_rating.max_speed_rpm", r.max_speed_rpm)?),
        };
        check_rating(&rating, &motor, bus_v)?;
        let load = bench_machine(
            &c.load_motor,
            &c.load_motor_controller,
            bus_v,
            "load_motor",
            "load_motor_controller",
            base_dir,
        )?;
        let load_speed_loop_bandwidth_hz =
            params::within("load_speed_loop.bandwidth_hz", c.load_speed_loop.bandwidth_hz, 0.01, 1e4)?;
        let coupling = CompliantCoupling::from_config(&c.coupling, "coupling")?;
        let friction = Friction::from_config(&c.friction, "friction")?;
        let bench = Self {
            name: c.name.clone(),
            motor,
            rating,
            dc_bus_voltage_v: bus_v,
            dc_bus_source_resistance_ohm: source_r,
            load,
            load_speed_loop_bandwidth_hz,
            coupling,
            friction,
            config: c.clone(),
        };
        let w = rating.max_speed_radps;
        let t_f = bench.friction_torque_nm(w);
        if t_f >= rating.max_power_w / w {
            return Err(ParamError::invalid(
                "friction",
                format!(
                    "the bench's friction at the rated speed, {:.4} N·m, leaves no shaft torque of the rated {:.4} N·m there (motor_rating.max_power_w/max_speed)",
                    t_f,
                    rating.max_power_w / w
                ),
            ));
        }
        Ok(bench)
    }

    /// The friction on the bench's shaft line at ω (rad/s), N·m, opposing positive speed:
    /// 004 eq. 5 as written, `sign(ω)·(τ_f0 + K_f·|ω|)` (no smoothing band; `sign(0) = 0`), from
    /// `[friction]` plus the two machines' own `[*.friction]` (the bench's is measured on the
    /// whole line, so the preset puts it all in `[friction]` and zeros in the machines).
    pub fn friction_torque_nm(&self, speed_radps: f64) -> f64 {
        let law = |f: &Friction| {
            let (t0, k) = f.coefficients(speed_radps);
            if speed_radps == 0.0 { 0.0 } else { speed_radps.signum() * t0 + k * speed_radps }
        };
        law(&self.friction) + law(&self.motor.pmsm.friction) + law(&self.load.pmsm.friction)
    }

    /// `(τ_f0, K_f)` of the whole shaft line for ω > 0 (`[friction]` plus the machines'), N·m and
    /// N·m·s/rad.
    pub fn friction_coefficients(&self) -> (f64, f64) {
        [&self.friction, &self.motor.pmsm.friction, &self.load.pmsm.friction]
            .iter()
            .map(|f| f.coefficients(1.0))
            .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    }

    /// Parses and validates TOML text; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str, base_dir: Option<&Path>) -> Result<Self, LoadError> {
        if crate::error::is_blank(text) {
            return Err(LoadError::Syntax {
                at: Location { source: source.to_owned(), line: None, column: None },
                message: "the file is empty; an XiL bench file needs `name`, [motor], [motor_controller], [motor_rating], [dc_bus], [load_motor], [load_motor_controller], [load_speed_loop], [coupling] and [friction]".into(),
            });
        }
        load_toml(text, source, |c: &XilBenchConfig| Self::from_config(c, base_dir))
    }

    /// Reads an XiL bench file.
    pub fn from_path(path: &Path) -> Result<Self, LoadError> {
        let text = crate::error::read_toml_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string(), path.parent())
    }

    /// An XiL bench preset by name (in any case, `BENCH-PMSM` is `bench-pmsm`), or else a file path.
    pub fn load(name_or_path: &str) -> Result<Self, LoadError> {
        match crate::presets::xil_bench(name_or_path) {
            Some(p) => Self::from_toml_str(p.toml, &format!("preset `{}`", p.name), None),
            None if Path::new(name_or_path).exists() || name_or_path.contains(['/', '.']) => {
                Self::from_path(Path::new(name_or_path))
            }
            None => Err(LoadError::Io {
                path: name_or_path.to_owned(),
                message: format!(
                    "no such file, and no XiL bench preset of that name; XiL bench presets: {}",
                    crate::presets::XIL_BENCHES.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                ),
            }),
        }
    }
}

/// The rating must lie inside what the motor under test gives on its bus, and π3 ≤ 1.
fn check_rating(rating: &Rating, motor: &BenchMachine, bus_v: f64) -> Result<(), ParamError> {
    let w = rating.max_speed_radps;
    let top = motor.machine.max_speed_radps();
    if w > top * (1.0 + 1e-9) {
        return Err(ParamError::OutOfRange {
            field: "motor_rating.max_speed_rpm".into(),
            value: w / RADPS_PER_RPM,
            allowed: format!(
                "<= {} (the drive's top speed, motor and motor_controller)",
                Number(top / RADPS_PER_RPM)
            ),
        });
    }
    let pi3 = rating.pi3();
    if pi3 > 1.0 + 1e-9 {
        return Err(ParamError::OutOfRange {
            field: "motor_rating.max_power_w".into(),
            value: rating.max_power_w,
            allowed: format!(
                "<= max_torque_nm·max_speed = {} W (π3 = P_max/(ω_max·τ_max) <= 1)",
                Number(rating.max_torque_nm * w)
            ),
        });
    }
    // What the machine gives on its bus (shaft torque, its own friction taken off), with 0.1 %
    // allowed for the tabulated envelope.
    let tol = 1.0 + 1e-3;
    let t0 = motor.machine.max_motoring_torque_nm(0.0);
    if rating.max_torque_nm > t0 * tol {
        return Err(ParamError::OutOfRange {
            field: "motor_rating.max_torque_nm".into(),
            value: rating.max_torque_nm,
            allowed: format!(
                "<= {} N·m, what the motor gives at standstill under motor_controller's current limit",
                Number(t0)
            ),
        });
    }
    let t_top = motor.machine.max_motoring_torque_nm(w);
    let needed = rating.max_power_w / w;
    if needed > t_top * tol {
        return Err(ParamError::invalid(
            "motor_rating.max_power_w",
            format!(
                "the rating needs {:.4} N·m at {} rpm (max_power_w/max_speed), but the motor on its {} V bus gives {:.4} N·m there: check the flux key's convention ([motor]) and dc_bus.voltage_v",
                needed,
                Number((w / RADPS_PER_RPM * 1e6).round() / 1e6),
                Number(bus_v),
                t_top
            ),
        ));
    }
    Ok(())
}
