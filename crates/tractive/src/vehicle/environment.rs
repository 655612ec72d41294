//! Ambient conditions: air density, gravity and wind.
//!
//! Wind is a head-wind speed along the road (positive against the vehicle), entering the drag
//! force as `(v + v_wind)·|v + v_wind|` (002 eq. 2 with `v_air = −v_wind`, 003 eq. 11).
//!
//! **Air density.** Stated default: ISA sea level, ρ = 1.225 kg/m³ (15 °C, 101 325 Pa). Given
//! instead as `[environment.air]` with a temperature and an altitude, ρ follows from the ideal-gas
//! law with the pressure of the ISA troposphere's barometric formula (ISO 2533:1975; U.S.
//! Standard Atmosphere 1976, eq. 33a for a layer of constant lapse rate):
//!
//! ```text
//! p(h) = p₀·(1 − L·h/T₀)^(g₀·M/(R*·L))      p₀ = 101 325 Pa, T₀ = 288.15 K, L = 0.0065 K/m
//! ρ    = p(h)·M/(R*·T)                       M = 0.028 964 4 kg/mol, R* = 8.314 32 J/(mol·K)
//! ```
//!
//! where `T` is the air temperature given (not the ISA temperature at `h`: a hot day at altitude
//! is thinner still). Valid in the troposphere, `h` ≤ 11 km; humidity is not modelled (moist air
//! is up to ~1 % lighter).

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};

/// ISA sea-level air density, kg/m³.
pub const ISA_AIR_DENSITY_KG_M3: f64 = 1.225;
/// Standard gravity (CGPM 1901), m/s².
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;
/// ISA sea-level pressure, Pa.
pub const ISA_PRESSURE_PA: f64 = 101_325.0;
/// ISA sea-level temperature, K.
pub const ISA_TEMPERATURE_K: f64 = 288.15;
/// ISA tropospheric lapse rate, K/m.
pub const ISA_LAPSE_RATE_K_PER_M: f64 = 0.0065;
/// Molar mass of dry air (U.S. Standard Atmosphere 1976), kg/mol.
pub const AIR_MOLAR_MASS_KG_PER_MOL: f64 = 0.028_964_4;
/// Universal gas constant as the U.S. Standard Atmosphere 1976 uses it, J/(mol·K).
pub const GAS_CONSTANT_J_PER_MOL_K: f64 = 8.314_32;
/// Celsius to kelvin offset, K.
const ZERO_CELSIUS_K: f64 = 273.15;

/// `[environment]` in the vehicle file; every key optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentConfig {
    /// Air density ρ, kg/m³ (default ISA sea level, 1.225; not with `[environment.air]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air_density_kg_m3: Option<f64>,
    /// `[environment.air]`: ρ from temperature and altitude instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air: Option<AirConfig>,
    /// Gravitational acceleration g, m/s² (default 9.80665).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_mps2: Option<f64>,
    /// Head-wind speed, m/s (default 0; negative is a tail wind).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind_speed_mps: Option<f64>,
}

/// `[environment.air]`: the air density from the ideal-gas law and the ISA barometric formula.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AirConfig {
    /// Air temperature, °C, in [−60, 60].
    pub temperature_c: f64,
    /// Geopotential altitude above sea level, m, in [−500, 11 000] (the ISA troposphere; below
    /// 11 km within 0.2 % of the geometric altitude).
    pub altitude_m: f64,
}

/// The air density at temperature `temperature_k` (K) and altitude `altitude_m` (m), kg/m³:
/// ideal gas at the ISA troposphere's pressure (module documentation).
pub fn air_density_kg_m3(temperature_k: f64, altitude_m: f64) -> f64 {
    let exponent = STANDARD_GRAVITY_MPS2 * AIR_MOLAR_MASS_KG_PER_MOL
        / (GAS_CONSTANT_J_PER_MOL_K * ISA_LAPSE_RATE_K_PER_M);
    let p = ISA_PRESSURE_PA * (1.0 - ISA_LAPSE_RATE_K_PER_M * altitude_m / ISA_TEMPERATURE_K).powf(exponent);
    p * AIR_MOLAR_MASS_KG_PER_MOL / (GAS_CONSTANT_J_PER_MOL_K * temperature_k)
}

/// Validated ambient conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Environment {
    /// ρ, kg/m³.
    pub air_density_kg_m3: f64,
    /// g, m/s².
    pub gravity_mps2: f64,
    /// Head wind, m/s.
    pub wind_speed_mps: f64,
}

impl Environment {
    /// Validates `[environment]`, filling in the defaults.
    pub fn from_config(c: &EnvironmentConfig) -> Result<Self, ParamError> {
        let rho = match (c.air_density_kg_m3, &c.air) {
            (Some(_), Some(_)) => {
                return Err(ParamError::invalid(
                    "environment.air",
                    "sets the air density from temperature and altitude, but environment.air_density_kg_m3 is given too; keep one",
                ));
            }
            (Some(rho), None) => params::non_negative("environment.air_density_kg_m3", rho)?,
            (None, Some(air)) => {
                let t = params::within("environment.air.temperature_c", air.temperature_c, -60.0, 60.0)?;
                let h = params::within("environment.air.altitude_m", air.altitude_m, -500.0, 11_000.0)?;
                air_density_kg_m3(t + ZERO_CELSIUS_K, h)
            }
            (None, None) => ISA_AIR_DENSITY_KG_M3,
        };
        Ok(Self {
            air_density_kg_m3: rho,
            gravity_mps2: params::within(
                "environment.gravity_mps2",
                c.gravity_mps2.unwrap_or(STANDARD_GRAVITY_MPS2),
                0.0,
                30.0,
            )?,
            wind_speed_mps: params::within(
                "environment.wind_speed_mps",
                c.wind_speed_mps.unwrap_or(0.0),
                -100.0,
                100.0,
            )?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_air(temperature_c: f64, altitude_m: f64) -> Result<Environment, ParamError> {
        Environment::from_config(&EnvironmentConfig {
            air: Some(AirConfig { temperature_c, altitude_m }),
            ..EnvironmentConfig::default()
        })
    }

    #[test]
    fn the_default_is_isa_sea_level() {
        let e = Environment::from_config(&EnvironmentConfig::default()).unwrap();
        assert_eq!(e.air_density_kg_m3, 1.225);
    }

    #[test]
    fn density_matches_the_standard_atmosphere_tables() {
        // ISA (ISO 2533, = U.S. Standard Atmosphere 1976 below 32 km) by geopotential altitude, at
        // the ISA temperature there: 0 m 15 °C 1.2250; 1000 m 8.5 °C 1.1117; 2000 m 2 °C 1.0065;
        // 5000 m −17.5 °C 0.73612 kg/m³. The tables' last digit sets the tolerance (5e-5 of 0.736).
        for (h, t, rho) in
            [(0.0, 15.0, 1.2250), (1000.0, 8.5, 1.1117), (2000.0, 2.0, 1.0065), (5000.0, -17.5, 0.73612)]
        {
            let e = with_air(t, h).unwrap();
            assert!(
                (e.air_density_kg_m3 / rho - 1.0).abs() < 7e-5,
                "{h} m: {} vs {rho}",
                e.air_density_kg_m3
            );
        }
        // Ideal gas at sea-level pressure: ρ ∝ 1/T, so 35 °C is 288.15/308.15 of 1.225.
        let hot = with_air(35.0, 0.0).unwrap().air_density_kg_m3;
        assert!((hot - 1.2250 * 288.15 / 308.15).abs() < 2e-4, "{hot}");
    }

    #[test]
    fn bad_air_is_named() {
        assert_eq!(with_air(15.0, 20_000.0).unwrap_err().field(), "environment.air.altitude_m");
        assert_eq!(with_air(f64::NAN, 0.0).unwrap_err().field(), "environment.air.temperature_c");
        let both = EnvironmentConfig {
            air_density_kg_m3: Some(1.2),
            air: Some(AirConfig { temperature_c: 15.0, altitude_m: 0.0 }),
            ..EnvironmentConfig::default()
        };
        assert_eq!(Environment::from_config(&both).unwrap_err().field(), "environment.air");
    }
}
