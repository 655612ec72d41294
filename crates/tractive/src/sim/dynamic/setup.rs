//! The dynamic-only parts of a vehicle file — `[driver]`, `[vcu]` — validated, with the
//! defaults a file may leave out: a 004-style PI + anticipative driver tuned from the vehicle's
//! own full-pedal accelerations (`docs/control.md`: k_p = 2/b, k_i = 1/b, K_a = 1/b with b the
//! full-pedal force over the equivalent mass), and a VCU that asks the motor for all the braking
//! it can give (regen fraction 1), as the quasi-static mode does.

use std::path::Path;

use crate::control::driver::{PedalGainsConfig, PiAnticipativeConfig};
use crate::control::{Driver, DriverConfig, Vcu, VcuConfig};
use crate::params::ParamError;
use crate::vehicle::Vehicle;

/// The driver and VCU of a vehicle in the dynamic mode.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicParts {
    /// The driver.
    pub driver: Driver,
    /// The VCU.
    pub vcu: Vcu,
}

/// The driver used when a vehicle file has no `[driver]`.
pub fn default_driver_config(veh: &Vehicle) -> DriverConfig {
    let m_e = veh.body.equivalent_mass_kg;
    let e = &veh.machine.envelope;
    let k = veh.driveline.gear_ratio / veh.body.wheel_radius_m;
    let traction = e.max_torque_nm * k * veh.driveline.efficiency_motoring;
    let braking = veh.brakes.max_force_n + e.regen_max_torque_nm * k / veh.driveline.efficiency_regen;
    let gains = |force_n: f64| {
        let b = (force_n / m_e).max(0.1);
        PedalGainsConfig { kp_s_per_m: 2.0 / b, ki_per_m: 1.0 / b, ka_s2_per_m: 1.0 / b }
    };
    DriverConfig::PiAnticipative(PiAnticipativeConfig {
        preview_s: 0.1,
        switch_threshold: 0.05,
        throttle: gains(traction),
        brake: gains(braking),
    })
}

impl DynamicParts {
    /// Validates `[driver]` and `[vcu]` (or their defaults) for a vehicle; `base_dir` resolves
    /// an open-loop driver's pedal file.
    pub fn new(
        veh: &Vehicle,
        driver: Option<&DriverConfig>,
        vcu: Option<&VcuConfig>,
        base_dir: Option<&Path>,
    ) -> Result<Self, ParamError> {
        let default_driver;
        let driver_cfg = match driver {
            Some(d) => d,
            None => {
                default_driver = default_driver_config(veh);
                &default_driver
            }
        };
        let driver =
            Driver::from_config(driver_cfg, base_dir.unwrap_or(Path::new("."))).map_err(|e| match e {
                crate::control::driver::DriverError::Param(p) => p,
                other => ParamError::invalid("driver.file", other.to_string()),
            })?;
        let vcu_cfg = vcu.cloned().unwrap_or(VcuConfig { regen_fraction: 1.0 });
        let vcu = Vcu::new(
            &vcu_cfg,
            veh.regen,
            veh.driveline.gear_ratio,
            veh.brakes.max_force_n * veh.body.wheel_radius_m,
        )?;
        Ok(Self { driver, vcu })
    }
}

impl Vehicle {
    /// The driver and VCU of the dynamic mode, from `[driver]` and `[vcu]` or their defaults; an
    /// open-loop driver's pedal file is read now, relative to the vehicle file's folder.
    pub fn dynamic_parts(&self) -> Result<DynamicParts, ParamError> {
        DynamicParts::new(
            self,
            self.config.driver.as_ref(),
            self.config.vcu.as_ref(),
            self.base_dir.as_deref(),
        )
    }
}
