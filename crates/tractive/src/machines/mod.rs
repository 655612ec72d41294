//! Traction machines.
//!
//! For the quasi-static (backward) mode a machine answers one question: what electrical power
//! does it take (or give) to deliver torque `T` at speed `ω`, and may it? Each model is an entry of
//! [`MotorConfig`] (`model = "…"` in `[motor]`) and of [`LossModel`], dispatched by `match`, never
//! through `dyn`.
//!
//! - `constant_efficiency`: `P_e = P_m/η` motoring, `P_e = P_m·η` generating;
//! - `efficiency_map`: η from a speed × torque table ([`map`]);
//! - `efficiency_curve`: η over the fraction of peak power, FASTSim's compact form
//!   ([`efficiency_curve`]);
//! - the physical models — the DC machines ([`dc`], [`physical`]) and the PMSM ([`pmsm`],
//!   [`pmsm_drive`]) — whose envelope and losses come from their own steady-state equations under
//!   `[motor_controller]`'s limits ([`ControllerLimits`]), so the dynamic mode runs the same
//!   machine. The controller itself (its file table, current loops, choppers) is not a machine's:
//!   `control/motor_controller.rs` validates it and hands the limits here.
//!
//! The efficiency models share the torque–speed [`envelope`]; the physical ones tabulate theirs.
//! Sign convention: motoring torque and power positive.

pub mod dc;
pub mod efficiency_curve;
pub mod envelope;
pub mod map;
pub mod map_from_machine;
pub mod physical;
pub mod pmsm;
pub mod pmsm_drive;
pub mod tabulated;

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};
use crate::power::inverter::Inverter;
pub use efficiency_curve::{CurveConfig, EfficiencyCurve};
pub use envelope::Envelope;
pub use map::{EfficiencyMap, MapConfig};
pub use map_from_machine::{MapGrid, SteadyPoint, efficiency_map_from_points, efficiency_map_of};
pub use physical::{ControllerLimits, DcQuasiStatic};
pub use pmsm_drive::PmsmQuasiStatic;
pub use tabulated::TabulatedEnvelope;

/// `[motor]` in the vehicle file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum MotorConfig {
    /// One efficiency everywhere in the envelope.
    ConstantEfficiency(ConstantEfficiencyConfig),
    /// An efficiency table over speed and torque.
    EfficiencyMap(EfficiencyMapConfig),
    /// An efficiency curve over the fraction of peak power (FASTSim's form).
    EfficiencyCurve(EfficiencyCurveConfig),
    /// Separately excited DC machine (000, 001), `docs/machines-dc.md`.
    SeparatelyExcitedDc(dc::WoundFieldConfig),
    /// Series-wound DC machine (003).
    SeriesDc(dc::SeriesConfig),
    /// Shunt DC machine.
    ShuntDc(dc::WoundFieldConfig),
    /// Permanent-magnet DC machine (002's rig motor).
    PermanentMagnetDc(dc::PermanentMagnetConfig),
    /// Permanent-magnet synchronous machine (004), `docs/machines-pmsm.md`.
    Pmsm(pmsm::PmsmConfig),
}

impl MotorConfig {
    /// The DC machine configuration, for the physical DC models.
    pub fn dc(&self) -> Option<dc::DcMachineConfig> {
        Some(match self {
            Self::SeparatelyExcitedDc(c) => dc::DcMachineConfig::SeparatelyExcitedDc(c.clone()),
            Self::SeriesDc(c) => dc::DcMachineConfig::SeriesDc(c.clone()),
            Self::ShuntDc(c) => dc::DcMachineConfig::ShuntDc(c.clone()),
            Self::PermanentMagnetDc(c) => dc::DcMachineConfig::PermanentMagnetDc(c.clone()),
            _ => return None,
        })
    }

    /// Whether the model is a physical machine (a DC machine or a PMSM), which runs under a
    /// controller's limits; the efficiency models carry their own limits.
    pub fn is_physical(&self) -> bool {
        !matches!(self, Self::ConstantEfficiency(_) | Self::EfficiencyMap(_) | Self::EfficiencyCurve(_))
    }
}

/// `[motor]` with `model = "constant_efficiency"`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantEfficiencyConfig {
    /// Motoring torque limit, N·m.
    pub max_torque_nm: f64,
    /// Motoring power limit, W.
    pub max_power_w: f64,
    /// Top speed, rpm.
    pub max_speed_rpm: f64,
    /// Rotor inertia, kg·m².
    pub rotor_inertia_kgm2: f64,
    /// Generating torque limit, N·m (default: `max_torque_nm`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_max_torque_nm: Option<f64>,
    /// Generating power limit, W (default: `max_power_w`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_max_power_w: Option<f64>,
    /// Efficiency in (0, 1].
    pub efficiency: f64,
}

/// `[motor]` with `model = "efficiency_map"`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EfficiencyMapConfig {
    /// Motoring torque limit, N·m.
    pub max_torque_nm: f64,
    /// Motoring power limit, W.
    pub max_power_w: f64,
    /// Top speed, rpm.
    pub max_speed_rpm: f64,
    /// Rotor inertia, kg·m².
    pub rotor_inertia_kgm2: f64,
    /// Generating torque limit, N·m (default: `max_torque_nm`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_max_torque_nm: Option<f64>,
    /// Generating power limit, W (default: `max_power_w`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_max_power_w: Option<f64>,
    /// The motoring map.
    pub map: MapConfig,
    /// A separate generating map (default: the motoring map mirrored).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_map: Option<MapConfig>,
}

/// `[motor]` with `model = "efficiency_curve"`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EfficiencyCurveConfig {
    /// Motoring torque limit, N·m.
    pub max_torque_nm: f64,
    /// Motoring power limit, W: the peak power the curve's fractions refer to.
    pub max_power_w: f64,
    /// Top speed, rpm.
    pub max_speed_rpm: f64,
    /// Rotor inertia, kg·m².
    pub rotor_inertia_kgm2: f64,
    /// Generating torque limit, N·m (default: `max_torque_nm`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_max_torque_nm: Option<f64>,
    /// Generating power limit, W (default: `max_power_w`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_max_power_w: Option<f64>,
    /// Fractions of `max_power_w`, strictly increasing within [0, 1].
    pub power_fraction: Vec<f64>,
    /// Motoring efficiency at each fraction, in (0, 1].
    pub efficiency: Vec<f64>,
    /// `[motor.regen]`: a separate generating curve (default: the motoring one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen: Option<CurveConfig>,
}

/// How a machine turns mechanical into electrical power.
#[derive(Debug, Clone, PartialEq)]
pub enum LossModel {
    /// Constant η.
    ConstantEfficiency(f64),
    /// η(ω, |T|) from tables.
    Map {
        /// Motoring map.
        motoring: Box<EfficiencyMap>,
        /// Generating map, if different.
        regen: Option<Box<EfficiencyMap>>,
    },
    /// η(|T·ω|/P_peak) from curves.
    Curve {
        /// `1/P_peak`, 1/W.
        inverse_peak_power_per_w: f64,
        /// Motoring curve.
        motoring: Box<EfficiencyCurve>,
        /// Generating curve, if different.
        regen: Option<Box<EfficiencyCurve>>,
    },
    /// A DC machine's own steady-state equations under its controller's limits.
    Dc(Box<DcQuasiStatic>),
    /// A PMSM's steady state under field-oriented control, its controller's limits and inverter.
    Pmsm(Box<PmsmQuasiStatic>),
}

/// A validated traction machine for the quasi-static mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    /// Torque–speed limits.
    pub envelope: Envelope,
    /// Rotor inertia, kg·m².
    pub rotor_inertia_kgm2: f64,
    /// Losses.
    pub losses: LossModel,
}

impl Machine {
    /// Validates `[motor]`; `base_dir` resolves relative map files. A physical model needs its
    /// controller's limits (`[motor_controller]`, validated by `control/motor_controller.rs`) and
    /// the supply voltage the quasi-static mode evaluates it at; a PMSM takes its inverter
    /// (`None`: ideal), a DC machine none.
    pub fn from_config(
        c: &MotorConfig,
        controller: Option<&ControllerLimits>,
        inverter: Option<&Inverter>,
        supply_v: f64,
        base_dir: Option<&Path>,
    ) -> Result<Self, ParamError> {
        if let Some(dc_cfg) = c.dc() {
            let ctrl = *controller.ok_or_else(|| {
                ParamError::invalid("motor_controller", "a DC machine model needs a [motor_controller] table")
            })?;
            if inverter.is_some() {
                return Err(ParamError::invalid(
                    "motor_controller.inverter",
                    "the three-phase inverter belongs to a PMSM (model = \"pmsm\"); a DC machine's choppers are averaged and ideal",
                ));
            }
            let machine = dc::DcMachine::from_config(&dc_cfg, "motor")?;
            let rotor = machine.rotor_inertia_kgm2();
            let q = DcQuasiStatic::new(machine, ctrl, supply_v)?;
            let (t_peak, p_peak) = q.peaks();
            let w_max = ctrl.max_speed_radps;
            return Ok(Self {
                envelope: Envelope {
                    max_torque_nm: t_peak,
                    max_power_w: p_peak,
                    max_speed_radps: w_max,
                    regen_max_torque_nm: (0..=32)
                        .map(|k| q.max_regen_torque_nm(w_max * f64::from(k) / 32.0))
                        .fold(0.0, f64::max),
                    regen_max_power_w: (0..=32)
                        .map(|k| {
                            let w = w_max * f64::from(k) / 32.0;
                            w * q.max_regen_torque_nm(w)
                        })
                        .fold(0.0, f64::max),
                },
                rotor_inertia_kgm2: rotor,
                losses: LossModel::Dc(Box::new(q)),
            });
        }
        if let MotorConfig::Pmsm(pc) = c {
            let ctrl = *controller.ok_or_else(|| {
                ParamError::invalid(
                    "motor_controller",
                    "a PMSM needs a [motor_controller] table (its current and speed limits)",
                )
            })?;
            let machine = pmsm::Pmsm::from_config(pc, "motor")?;
            let q = PmsmQuasiStatic::new(machine, ctrl, inverter.copied(), supply_v)?;
            let (t_peak, p_peak) = q.peaks();
            let (r_peak, rp_peak) = q.regen_peaks();
            return Ok(Self {
                envelope: Envelope {
                    max_torque_nm: t_peak,
                    max_power_w: p_peak,
                    max_speed_radps: q.machine.max_speed_radps,
                    regen_max_torque_nm: r_peak,
                    regen_max_power_w: rp_peak,
                },
                rotor_inertia_kgm2: q.machine.rotor_inertia_kgm2,
                losses: LossModel::Pmsm(Box::new(q)),
            });
        }
        if controller.is_some() {
            return Err(ParamError::invalid(
                "motor_controller",
                "only physical machine models (DC machines, PMSM) take a [motor_controller]; an efficiency machine's limits are in [motor]",
            ));
        }
        match c {
            MotorConfig::ConstantEfficiency(c) => Ok(Self {
                envelope: Envelope::new(
                    c.max_torque_nm,
                    c.max_power_w,
                    c.max_speed_rpm,
                    c.regen_max_torque_nm,
                    c.regen_max_power_w,
                )?,
                rotor_inertia_kgm2: params::non_negative("motor.rotor_inertia_kgm2", c.rotor_inertia_kgm2)?,
                losses: LossModel::ConstantEfficiency(params::fraction_open_closed(
                    "motor.efficiency",
                    c.efficiency,
                )?),
            }),
            MotorConfig::EfficiencyMap(c) => Ok(Self {
                envelope: Envelope::new(
                    c.max_torque_nm,
                    c.max_power_w,
                    c.max_speed_rpm,
                    c.regen_max_torque_nm,
                    c.regen_max_power_w,
                )?,
                rotor_inertia_kgm2: params::non_negative("motor.rotor_inertia_kgm2", c.rotor_inertia_kgm2)?,
                losses: LossModel::Map {
                    motoring: Box::new(EfficiencyMap::from_config("motor.map", &c.map, base_dir)?),
                    regen: c
                        .regen_map
                        .as_ref()
                        .map(|m| EfficiencyMap::from_config("motor.regen_map", m, base_dir).map(Box::new))
                        .transpose()?,
                },
            }),
            MotorConfig::EfficiencyCurve(c) => {
                let envelope = Envelope::new(
                    c.max_torque_nm,
                    c.max_power_w,
                    c.max_speed_rpm,
                    c.regen_max_torque_nm,
                    c.regen_max_power_w,
                )?;
                let motoring = EfficiencyCurve::from_config(
                    "motor",
                    &CurveConfig {
                        power_fraction: c.power_fraction.clone(),
                        efficiency: c.efficiency.clone(),
                    },
                )?;
                Ok(Self {
                    rotor_inertia_kgm2: params::non_negative(
                        "motor.rotor_inertia_kgm2",
                        c.rotor_inertia_kgm2,
                    )?,
                    losses: LossModel::Curve {
                        inverse_peak_power_per_w: 1.0 / envelope.max_power_w,
                        motoring: Box::new(motoring),
                        regen: c
                            .regen
                            .as_ref()
                            .map(|r| EfficiencyCurve::from_config("motor.regen", r).map(Box::new))
                            .transpose()?,
                    },
                    envelope,
                })
            }
            _ => unreachable!("physical models are handled above"),
        }
    }

    /// The most motoring shaft torque at ω (rad/s ≥ 0), N·m; zero above top speed.
    #[inline]
    pub fn max_motoring_torque_nm(&self, speed_radps: f64) -> f64 {
        match &self.losses {
            LossModel::Dc(q) => q.max_motoring_torque_nm(speed_radps),
            LossModel::Pmsm(q) => q.max_motoring_torque_nm(speed_radps),
            _ => self.envelope.max_motoring_torque_nm(speed_radps),
        }
    }

    /// The most generating shaft torque (magnitude) at ω, N·m; zero above top speed.
    #[inline]
    pub fn max_regen_torque_nm(&self, speed_radps: f64) -> f64 {
        if speed_radps > self.envelope.max_speed_radps {
            return 0.0;
        }
        match &self.losses {
            LossModel::Dc(q) => q.max_regen_torque_nm(speed_radps),
            LossModel::Pmsm(q) => q.max_regen_torque_nm(speed_radps),
            _ => self.envelope.max_regen_torque_nm(speed_radps),
        }
    }

    /// Top speed, rad/s.
    #[inline]
    pub fn max_speed_radps(&self) -> f64 {
        self.envelope.max_speed_radps
    }

    /// Electrical power at the terminals for torque `T` (N·m, motoring positive) at speed
    /// `ω` (rad/s ≥ 0), W. The loss is `P_e − T·ω ≥ 0`.
    ///
    /// The physical models (DC machines, PMSM) answer from their own steady state at every
    /// point, `T·ω = 0` included: at zero torque or at standstill they still take their field
    /// copper loss `R_f·I_f²`, the friction loss `T_f·ω` and the copper loss of the current that
    /// holds the torque. The efficiency models (constant η, map) have no loss without mechanical
    /// power: 0 there by definition.
    #[inline]
    pub fn electrical_power_w(&self, speed_radps: f64, torque_nm: f64) -> f64 {
        let p_m = torque_nm * speed_radps;
        let eta = match &self.losses {
            LossModel::Dc(q) => return q.electrical_power_w(speed_radps, torque_nm),
            LossModel::Pmsm(q) => return q.electrical_power_w(speed_radps, torque_nm),
            _ if p_m == 0.0 => return 0.0,
            LossModel::ConstantEfficiency(eta) => *eta,
            LossModel::Map { motoring, regen } => match regen {
                Some(r) if p_m < 0.0 => r.efficiency(speed_radps, torque_nm),
                _ => motoring.efficiency(speed_radps, torque_nm),
            },
            LossModel::Curve { inverse_peak_power_per_w, motoring, regen } => {
                let f = p_m.abs() * inverse_peak_power_per_w;
                match regen {
                    Some(r) if p_m < 0.0 => r.efficiency(f),
                    _ => motoring.efficiency(f),
                }
            }
        };
        if p_m > 0.0 { p_m / eta } else { p_m * eta }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_efficiency_losses_are_positive_both_ways() {
        let m = Machine::from_config(
            &MotorConfig::ConstantEfficiency(ConstantEfficiencyConfig {
                max_torque_nm: 100.0,
                max_power_w: 10_000.0,
                max_speed_rpm: 6000.0,
                rotor_inertia_kgm2: 0.01,
                regen_max_torque_nm: None,
                regen_max_power_w: None,
                efficiency: 0.8,
            }),
            None,
            None,
            0.0,
            None,
        )
        .unwrap();
        assert!((m.electrical_power_w(100.0, 50.0) - 6250.0).abs() < 1e-9);
        assert!((m.electrical_power_w(100.0, -50.0) + 4000.0).abs() < 1e-9);
        assert_eq!(m.electrical_power_w(0.0, 50.0), 0.0);
    }

    #[test]
    fn unknown_key_in_a_model_is_an_error() {
        let t = "model = \"constant_efficiency\"\nmax_torque_nm = 1.0\nmax_power_w = 1.0\nmax_speed_rpm = 1.0\nrotor_inertia_kgm2 = 0.0\nefficiency = 0.9\ncolour = \"red\"\n";
        let e = toml::from_str::<MotorConfig>(t).unwrap_err();
        assert!(e.to_string().contains("colour"), "{e}");
    }
}
