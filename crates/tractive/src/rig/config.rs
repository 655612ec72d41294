//! The rig file (`docs/rig-file.md`): parsed by serde (unknown keys refused), then validated into
//! a [`Rig`] whose every error names the key and its allowed range ([`crate::error::load_toml`]
//! adds the file and line), like the vehicle and bench files.
//!
//! Geometry (002 §3.1.2, §3.3.5, §4.1.5): the load motor drives one roller through a chain of
//! ratio `n_m2r = z_roller/z_motor` (motor revolutions per roller revolution); the vehicle's
//! driven wheel stands on that roller and on `free_rollers` more that turn only with the wheel.
//! At the roller surface, with `r_eq = r_roller/n_m2r`:
//! - motor speed `ω_m = v/r_eq`, roller distance `x = θ_m·r_eq` (what the rig's encoder gives);
//! - force ↔ torque ↔ current: `F = T_m/r_eq = K_T·i/r_eq`;
//! - inertia at the motor `J_all = J + free_rollers·J_roller/n_m2r²` (002 eq. 26, second form),
//!   at the roller surface the rig's equivalent mass `m_rig = J_all/r_eq²`;
//! - the rig's friction `T_f(ω_m)` (002 eq. 14, Table 2) resists the wheel with `T_f/r_eq`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{LoadError, Location, load_toml};
use crate::machines::MotorConfig;
use crate::machines::dc::{Friction, PermanentMagnet};
use crate::params::{self, ParamError};
use crate::units;

/// Most taps of the acceleration FIR filter.
pub const MAX_FIR_TAPS: usize = 64;

/// A rig file, as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RigConfig {
    /// Name shown in reports.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `[motor]`: the load motor, the vehicle file's keys, `model = "permanent_magnet_dc"`.
    pub motor: MotorConfig,
    /// `[motor_rating]`.
    pub motor_rating: MotorRatingConfig,
    /// `[chain]`.
    pub chain: ChainConfig,
    /// `[roller]`.
    pub roller: RollerConfig,
    /// `[driver]`.
    pub driver: DriverConfig,
    /// `[speed_sensor]`.
    pub speed_sensor: SpeedSensorConfig,
    /// `[contact]`.
    pub contact: ContactConfig,
}

/// `[motor_rating]`: the load motor's continuous rating and its short-time overload.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotorRatingConfig {
    /// Rated (continuous) current, A, > 0.
    pub rated_current_a: f64,
    /// Short-time overload as a multiple of the rated current, ≥ 1 (002 §4.3: 2, "100 % overload").
    pub overload_factor: f64,
}

/// `[chain]`: the motor-to-roller chain, by its sprockets' teeth or by its ratio (one of the two).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChainConfig {
    /// Teeth of the motor's sprocket, 1 … 1000 (with `roller_sprocket_teeth`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_sprocket_teeth: Option<u32>,
    /// Teeth of the roller's sprocket, 1 … 1000 (with `motor_sprocket_teeth`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roller_sprocket_teeth: Option<u32>,
    /// `n_m2r`, motor revolutions per roller revolution, 0.01 … 100 (instead of the teeth).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
}

/// `[roller]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RollerConfig {
    /// Roller radius at the wheel contact, m, 0.005 … 2.
    pub radius_m: f64,
    /// Rollers under the wheel that the chain does not drive, 0 … 8 (002: 1).
    pub free_rollers: u32,
    /// `[roller.inertia]`: one roller's inertia about its axis.
    pub inertia: RollerInertiaConfig,
}

/// `[roller.inertia]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum RollerInertiaConfig {
    /// The inertia itself.
    Given {
        /// kg·m², ≥ 0.
        inertia_kgm2: f64,
    },
    /// A hollow cylinder of outer radius `roller.radius_m`: `J = ½·m·(r_o² + r_i²)`.
    HollowCylinder {
        /// Mass, kg, ≥ 0.
        mass_kg: f64,
        /// Bore radius r_i, m, 0 ≤ r_i < `roller.radius_m`.
        inner_radius_m: f64,
    },
}

/// `[driver]`: the load motor's current-controlled driver.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DriverConfig {
    /// The current limit, ± A, > 0 (002 Table 1: 15 A).
    pub current_limit_a: f64,
    /// The largest motor speed the driver permits, rpm, > 0 (002 Table 1: 3917 rpm).
    pub max_speed_rpm: f64,
    /// `[driver.pwm]`: PWM duty ↔ current reference.
    pub pwm: TwoPointConfig,
    /// `[driver.analog_feedback]`: analog output voltage ↔ measured current.
    pub analog_feedback: TwoPointConfig,
}

/// A linear mapping between a signal and a current, through two points.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TwoPointConfig {
    /// The signal at the low point (a duty in [0, 1], or volts).
    pub signal_low: f64,
    /// The current at the low point, A.
    pub current_low_a: f64,
    /// The signal at the high point, > `signal_low`.
    pub signal_high: f64,
    /// The current at the high point, A, ≠ `current_low_a`.
    pub current_high_a: f64,
}

/// `[speed_sensor]`: the roller speed as the rig's controller sees it.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedSensorConfig {
    /// Sampling period of the encoder speed, s, 1e-5 … 10 (002 §6.2: 100 ms).
    pub sample_period_s: f64,
    /// FIR taps `h_j` on the successive speed differences: `a_k = Σ h_j·(v_{k−j} − v_{k−j−1})/T`;
    /// 1 … 64 taps, each finite, summing to 1 (so a steady ramp reads its true slope).
    pub acceleration_fir_taps: Vec<f64>,
}

/// `[contact]`: which of the vehicle's wheels stand on the rollers.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// The vehicle's wheels, 1 … 32 (ELBA: 4).
    pub vehicle_wheels: u32,
    /// Of those, the wheels on the rollers, 1 … `vehicle_wheels` (ELBA: 1, the driven rear wheel).
    pub wheels_on_rollers: u32,
    /// `[contact.slip]`: the tyre slips on the roller by this law (absent: no slip).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<SlipConfig>,
}

/// `[contact.slip]`: traction `F = F_n·clamp(k·s, −μ, μ)` with the slip
/// `s = (v_w − v_r)/max(|v_w|, |v_r|, v_0)` (`mechanics::contact`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SlipConfig {
    /// `k`, traction coefficient per unit slip (a tyre's longitudinal stiffness over its load;
    /// typically 10–30).
    pub slip_stiffness: f64,
    /// `μ`, the adhesion limit (dry rubber on steel ≈ 0.5–0.8).
    pub adhesion_coefficient: f64,
    /// `F_n`, the wheel load on the roller, N (default: the vehicle's test weight shared over its
    /// wheels, `m·g·wheels_on_rollers/vehicle_wheels`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_force_n: Option<f64>,
    /// `v_0`, the speed below which the slip is taken against `v_0`, m/s (default 0.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_floor_mps: Option<f64>,
}

/// The default `v_0` of a slipping contact, m/s.
pub const SLIP_SPEED_FLOOR_MPS: f64 = 0.5;

/// A validated two-point linear map `current = c_low + (s − s_low)·(c_high − c_low)/(s_high − s_low)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearMap {
    signal_low: f64,
    current_low_a: f64,
    signal_high: f64,
    current_high_a: f64,
}

impl LinearMap {
    fn from_config(c: &TwoPointConfig, field: &str, signal_range: (f64, f64)) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        let (lo, hi) = signal_range;
        let signal_low = params::within(&key("signal_low"), c.signal_low, lo, hi)?;
        let signal_high = params::within(&key("signal_high"), c.signal_high, lo, hi)?;
        if signal_high <= signal_low {
            return Err(ParamError::OutOfRange {
                field: key("signal_high"),
                value: signal_high,
                allowed: format!("> signal_low = {signal_low}"),
            });
        }
        let current_low_a = params::within(&key("current_low_a"), c.current_low_a, -1e5, 1e5)?;
        let current_high_a = params::within(&key("current_high_a"), c.current_high_a, -1e5, 1e5)?;
        if current_high_a == current_low_a {
            return Err(ParamError::invalid(key("current_high_a"), "must differ from current_low_a"));
        }
        Ok(Self { signal_low, current_low_a, signal_high, current_high_a })
    }

    /// The signal for a current, on the line through the two points.
    pub fn signal_for(&self, current_a: f64) -> f64 {
        self.signal_low
            + (current_a - self.current_low_a) * (self.signal_high - self.signal_low)
                / (self.current_high_a - self.current_low_a)
    }

    /// The current for a signal.
    pub fn current_for(&self, signal: f64) -> f64 {
        self.current_low_a
            + (signal - self.signal_low) * (self.current_high_a - self.current_low_a)
                / (self.signal_high - self.signal_low)
    }

    /// The currents the two points span, `(min, max)`, A.
    pub fn current_span_a(&self) -> (f64, f64) {
        (self.current_low_a.min(self.current_high_a), self.current_low_a.max(self.current_high_a))
    }
}

/// The validated driver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driver {
    /// ± current limit, A.
    pub current_limit_a: f64,
    /// Motor speed limit, rad/s.
    pub max_speed_radps: f64,
    /// PWM duty (0–1) ↔ current reference.
    pub pwm: LinearMap,
    /// Analog feedback voltage ↔ measured current.
    pub analog_feedback: LinearMap,
}

/// A validated rig: SI units, the derived quantities at the roller surface.
#[derive(Debug, Clone)]
pub struct Rig {
    /// Name.
    pub name: String,
    /// The load motor (R, L, K, friction, J as identified with the chained roller).
    pub motor: PermanentMagnet,
    /// Rated current, A.
    pub rated_current_a: f64,
    /// Overload factor on the rated current.
    pub overload_factor: f64,
    /// `n_m2r`, motor revolutions per roller revolution.
    pub chain_ratio: f64,
    /// Roller radius, m.
    pub roller_radius_m: f64,
    /// One roller's inertia, kg·m².
    pub roller_inertia_kgm2: f64,
    /// Rollers the chain does not drive.
    pub free_rollers: u32,
    /// The driver.
    pub driver: Driver,
    /// Speed sampling period, s.
    pub sample_period_s: f64,
    /// Acceleration FIR taps (sum 1).
    pub fir_taps: Vec<f64>,
    /// The vehicle's wheels.
    pub vehicle_wheels: u32,
    /// Its wheels on the rollers.
    pub wheels_on_rollers: u32,
    /// The tyre's slip law on the roller, validated (`None`: no slip); `normal_force_n` `None`
    /// takes the vehicle's share of weight.
    pub slip: Option<SlipConfig>,
    /// The file as written.
    pub config: RigConfig,
}

impl Rig {
    /// Validates a parsed rig file.
    pub fn from_config(c: &RigConfig) -> Result<Self, ParamError> {
        if c.name.trim().is_empty() {
            return Err(ParamError::invalid("name", "must not be empty"));
        }
        let MotorConfig::PermanentMagnetDc(pm) = &c.motor else {
            return Err(ParamError::invalid(
                "motor.model",
                "a rig's load motor is model = \"permanent_magnet_dc\" (002 eq. 9–10: R, L, K_emf = K_T, friction)",
            ));
        };
        let motor = PermanentMagnet::from_config(pm, "motor")?;
        if motor.rotor_inertia_kgm2() <= 0.0 {
            return Err(ParamError::OutOfRange {
                field: "motor.rotor_inertia_kgm2".into(),
                value: motor.rotor_inertia_kgm2(),
                allowed: "> 0 (the inertia at the motor shaft with the chained roller, 002 §4.1.5)".into(),
            });
        }
        let rated_current_a =
            params::within("motor_rating.rated_current_a", c.motor_rating.rated_current_a, 1e-3, 1e5)?;
        let overload_factor =
            params::within("motor_rating.overload_factor", c.motor_rating.overload_factor, 1.0, 10.0)?;
        let chain_ratio = chain_ratio(&c.chain)?;
        let roller_radius_m = params::within("roller.radius_m", c.roller.radius_m, 0.005, 2.0)?;
        if c.roller.free_rollers > 8 {
            return Err(ParamError::OutOfRange {
                field: "roller.free_rollers".into(),
                value: f64::from(c.roller.free_rollers),
                allowed: "[0, 8]".into(),
            });
        }
        let roller_inertia_kgm2 = match &c.roller.inertia {
            RollerInertiaConfig::Given { inertia_kgm2 } => {
                params::within("roller.inertia.inertia_kgm2", *inertia_kgm2, 0.0, 1e3)?
            }
            RollerInertiaConfig::HollowCylinder { mass_kg, inner_radius_m } => {
                let m = params::within("roller.inertia.mass_kg", *mass_kg, 0.0, 1e4)?;
                let ri = params::non_negative("roller.inertia.inner_radius_m", *inner_radius_m)?;
                if ri >= roller_radius_m {
                    return Err(ParamError::OutOfRange {
                        field: "roller.inertia.inner_radius_m".into(),
                        value: ri,
                        allowed: format!("[0, {roller_radius_m}) (below roller.radius_m)"),
                    });
                }
                0.5 * m * (roller_radius_m * roller_radius_m + ri * ri)
            }
        };
        let d = &c.driver;
        let current_limit_a = params::within("driver.current_limit_a", d.current_limit_a, 1e-3, 1e5)?;
        let max_speed_radps =
            params::within("driver.max_speed_rpm", d.max_speed_rpm, 1.0, 1e6)? * units::RADPS_PER_RPM;
        let pwm = LinearMap::from_config(&d.pwm, "driver.pwm", (0.0, 1.0))?;
        let (lo, hi) = pwm.current_span_a();
        let tol = 1e-9 * current_limit_a;
        if lo > -current_limit_a + tol || hi < current_limit_a - tol {
            return Err(ParamError::invalid(
                "driver.pwm",
                format!(
                    "spans {lo} … {hi} A, which does not reach the ±{current_limit_a} A current limit: a command at the limit could not be sent"
                ),
            ));
        }
        let analog_feedback =
            LinearMap::from_config(&d.analog_feedback, "driver.analog_feedback", (-1e3, 1e3))?;
        let s = &c.speed_sensor;
        let sample_period_s = params::within("speed_sensor.sample_period_s", s.sample_period_s, 1e-5, 10.0)?;
        let taps = &s.acceleration_fir_taps;
        if taps.is_empty() || taps.len() > MAX_FIR_TAPS {
            return Err(ParamError::invalid(
                "speed_sensor.acceleration_fir_taps",
                format!("has {} taps; allowed: 1 … {MAX_FIR_TAPS}", taps.len()),
            ));
        }
        for (j, h) in taps.iter().enumerate() {
            params::within(&format!("speed_sensor.acceleration_fir_taps[{j}]"), *h, -1e3, 1e3)?;
        }
        let sum: f64 = taps.iter().sum();
        if (sum - 1.0).abs() > 1e-6 {
            return Err(ParamError::OutOfRange {
                field: "speed_sensor.acceleration_fir_taps".into(),
                value: sum,
                allowed: "taps summing to 1 ± 1e-6 (a steady ramp must read its own slope)".into(),
            });
        }
        let k = &c.contact;
        if !(1..=32).contains(&k.vehicle_wheels) {
            return Err(ParamError::OutOfRange {
                field: "contact.vehicle_wheels".into(),
                value: f64::from(k.vehicle_wheels),
                allowed: "[1, 32]".into(),
            });
        }
        if !(1..=k.vehicle_wheels).contains(&k.wheels_on_rollers) {
            return Err(ParamError::OutOfRange {
                field: "contact.wheels_on_rollers".into(),
                value: f64::from(k.wheels_on_rollers),
                allowed: format!("[1, {}] (contact.vehicle_wheels)", k.vehicle_wheels),
            });
        }
        if let Some(s) = &k.slip {
            // The law's own checks. A load the file gives is checked here; the vehicle's share,
            // used when it gives none, only exists with the vehicle (checked where the plant is
            // built), so a unit load stands in for it.
            crate::mechanics::SlipLaw::new(
                "contact.slip",
                s.normal_force_n.unwrap_or(1.0),
                s.slip_stiffness,
                s.adhesion_coefficient,
                s.speed_floor_mps.unwrap_or(SLIP_SPEED_FLOOR_MPS),
            )?;
        }
        Ok(Self {
            name: c.name.clone(),
            motor,
            rated_current_a,
            overload_factor,
            chain_ratio,
            roller_radius_m,
            roller_inertia_kgm2,
            free_rollers: c.roller.free_rollers,
            driver: Driver { current_limit_a, max_speed_radps, pwm, analog_feedback },
            sample_period_s,
            fir_taps: taps.clone(),
            vehicle_wheels: k.vehicle_wheels,
            wheels_on_rollers: k.wheels_on_rollers,
            slip: k.slip,
            config: c.clone(),
        })
    }

    /// Parses and validates TOML text; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self, LoadError> {
        if crate::error::is_blank(text) {
            return Err(LoadError::Syntax {
                at: Location { source: source.to_owned(), line: None, column: None },
                message: "the file is empty; a rig file needs `name`, [motor], [motor_rating], [chain], [roller], [driver], [speed_sensor] and [contact]".into(),
            });
        }
        load_toml(text, source, Self::from_config)
    }

    /// Reads a rig file.
    pub fn from_path(path: &Path) -> Result<Self, LoadError> {
        let text = crate::error::read_toml_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// A rig preset by name, or else a file path.
    pub fn load(name_or_path: &str) -> Result<Self, LoadError> {
        match crate::presets::rig_toml(name_or_path) {
            Some(text) => Self::from_toml_str(text, &format!("preset `{name_or_path}`")),
            None if Path::new(name_or_path).exists() || name_or_path.contains(['/', '.']) => {
                Self::from_path(Path::new(name_or_path))
            }
            None => Err(LoadError::Io {
                path: name_or_path.to_owned(),
                message: format!(
                    "no such file, and no rig preset of that name; rig presets: {}",
                    crate::presets::RIGS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                ),
            }),
        }
    }

    /// The torque constant K_T = K_emf, N·m/A (002 §3.3: assumed equal in SI units).
    pub fn torque_constant_nm_per_a(&self) -> f64 {
        self.motor.flux_constant_v_s_per_rad()
    }

    /// `r_eq = r_roller/n_m2r`, m: roller surface travel per radian of the motor.
    pub fn equivalent_radius_m(&self) -> f64 {
        self.roller_radius_m / self.chain_ratio
    }

    /// `J_all = J + free_rollers·J_roller/n_m2r²`, kg·m², at the motor shaft (002 eq. 26).
    pub fn inertia_at_motor_kgm2(&self) -> f64 {
        self.motor.rotor_inertia_kgm2()
            + f64::from(self.free_rollers) * self.roller_inertia_kgm2 / (self.chain_ratio * self.chain_ratio)
    }

    /// The rig's inertia as a mass at the roller surface, `J_all/r_eq²`, kg.
    pub fn equivalent_mass_kg(&self) -> f64 {
        let r = self.equivalent_radius_m();
        self.inertia_at_motor_kgm2() / (r * r)
    }

    /// Motor speed for a roller surface speed, rad/s.
    pub fn motor_speed_radps(&self, surface_speed_mps: f64) -> f64 {
        surface_speed_mps / self.equivalent_radius_m()
    }

    /// Roller surface travel for a motor (encoder) angle, m — with this file's chain ratio.
    pub fn roller_distance_m(&self, motor_angle_rad: f64) -> f64 {
        motor_angle_rad * self.equivalent_radius_m()
    }

    /// The force at the roller surface for a motor current, `K_T·i/r_eq`, N.
    pub fn force_for_current_n(&self, current_a: f64) -> f64 {
        self.torque_constant_nm_per_a() * current_a / self.equivalent_radius_m()
    }

    /// The motor torque for a force at the roller surface, `F·r_eq`, N·m.
    pub fn torque_for_force_nm(&self, force_n: f64) -> f64 {
        force_n * self.equivalent_radius_m()
    }

    /// The motor current for a force at the roller surface, `F·r_eq/K_T`, A.
    pub fn current_for_force_a(&self, force_n: f64) -> f64 {
        self.torque_for_force_nm(force_n) / self.torque_constant_nm_per_a()
    }

    /// The rig's friction (motor, chain, chained roller: 002 Table 2) at a roller surface speed,
    /// as a force resisting the wheel, N.
    pub fn friction_force_n(&self, surface_speed_mps: f64) -> f64 {
        self.friction().torque_nm(self.motor_speed_radps(surface_speed_mps)) / self.equivalent_radius_m()
    }

    /// The friction law at the motor shaft.
    pub fn friction(&self) -> &Friction {
        self.motor.friction()
    }

    /// Share of the vehicle's rolling resistance the rig must emulate: the wheels not on the
    /// rollers, `(n − k)/n` (002 §3.5: the contact gives the driven wheel's own; 002 §3.1.1
    /// assumption 3: all wheels alike).
    pub fn emulated_rolling_fraction(&self) -> f64 {
        f64::from(self.vehicle_wheels - self.wheels_on_rollers) / f64::from(self.vehicle_wheels)
    }
}

fn chain_ratio(c: &ChainConfig) -> Result<f64, ParamError> {
    let teeth = |field: &str, z: u32| -> Result<f64, ParamError> {
        if (1..=1000).contains(&z) {
            Ok(f64::from(z))
        } else {
            Err(ParamError::OutOfRange {
                field: field.into(),
                value: f64::from(z),
                allowed: "[1, 1000]".into(),
            })
        }
    };
    match (c.motor_sprocket_teeth, c.roller_sprocket_teeth, c.ratio) {
        (Some(zm), Some(zr), None) => {
            Ok(teeth("chain.roller_sprocket_teeth", zr)? / teeth("chain.motor_sprocket_teeth", zm)?)
        }
        (None, None, Some(n)) => params::within("chain.ratio", n, 0.01, 100.0),
        (Some(_), None, None) => Err(ParamError::invalid(
            "chain.roller_sprocket_teeth",
            "required with motor_sprocket_teeth (give both sprockets, or `ratio`)",
        )),
        (None, Some(_), None) => Err(ParamError::invalid(
            "chain.motor_sprocket_teeth",
            "required with roller_sprocket_teeth (give both sprockets, or `ratio`)",
        )),
        (None, None, None) => {
            Err(ParamError::invalid("chain", "give motor_sprocket_teeth and roller_sprocket_teeth, or ratio"))
        }
        _ => Err(ParamError::invalid("chain.ratio", "give either the sprockets' teeth or `ratio`, not both")),
    }
}
