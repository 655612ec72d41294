//! A motor controller's speed governor (speed-limit mode, `[motor_controller.speed_governor]`):
//! the drive's motoring torque is held to a fraction `u` of its envelope so that the motor does
//! not run faster than `max_speed_rpm`, whatever the pedal asks — a golf-car or LSV controller's
//! "max speed" setting, and what 003's speed control does through the chopper's duty (003 §3: a
//! 21.398 V reference "equivalent to the maximum theoretical vehicle speed", 3300 rpm through the
//! 12.5:1 gearbox).
//!
//! The law is a PI speed limiter on the torque limit (fraction of the envelope `T_env(ω)`):
//!
//! ```text
//! e = ω_max − ω
//! u = clamp(e/ω_band + I, 0, 1),       dI/dt = e/(ω_band·T_i)
//! T ≤ u·T_env(min(ω, ω_max))
//! ```
//!
//! `ω_band` is the proportional band (the speed error over which the proportional part alone
//! takes the limit from the full envelope to zero) and `T_i` the integral time. The integrator
//! runs only while the governor is the limit that binds (the request is above `u·T_env`) or the
//! motor is over speed, and only while `u` is unsaturated or the error drives it back
//! (conditional-integration anti-windup); `I` stays in `[0, 1]`. With integral action the
//! governor is isochronous: at steady state `e = 0` and `u·T_env` is the load torque, so the top
//! speed at full demand is `max_speed_rpm` exactly — which is also the quasi-static mode's
//! steady state (the envelope ends at `max_speed_rpm`; a demand beyond it is flagged
//! `MOTOR_SPEED`). When the governor lowers a request, the drive's command carries
//! `Limits::MOTOR_SPEED`.
//!
//! Validity: the motor's torque envelope must exceed the load at `max_speed_rpm` (else the
//! machine cannot reach it and the governor never acts). Discrete: evaluated every control step
//! of the drive (forward Euler on `I`).

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};
use crate::units::rpm_to_radps;

/// `[motor_controller.speed_governor]`: the speed limiter's tuning (the limit itself is
/// `[motor_controller] max_speed_rpm`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedGovernorConfig {
    /// Proportional band, rpm in (0, `max_speed_rpm`]: the speed error over which the
    /// proportional action takes the torque limit from the full envelope to zero.
    pub proportional_band_rpm: f64,
    /// Integral (reset) time, s in (0, 100]: how fast the integral action removes the droop.
    pub integral_time_s: f64,
}

/// A validated speed governor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedGovernor {
    /// The speed held at full demand, rad/s (`max_speed_rpm`).
    pub max_speed_radps: f64,
    /// Proportional band, rad/s.
    pub band_radps: f64,
    /// Integral time, s.
    pub integral_time_s: f64,
}

/// What the governor allows in one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GovernorOutput {
    /// The integrator after the step (dimensionless, in [0, 1]).
    pub integral: f64,
    /// The motoring torque the governor allows, N·m (≥ 0).
    pub max_torque_nm: f64,
    /// The governor lowered the request.
    pub limited: bool,
}

impl SpeedGovernor {
    /// Validates `c` for a controller whose top speed is `max_speed_rpm`; `key` prefixes the
    /// error's field names.
    pub fn from_config(c: &SpeedGovernorConfig, max_speed_rpm: f64, key: &str) -> Result<Self, ParamError> {
        let band = params::within(
            &format!("{key}.proportional_band_rpm"),
            c.proportional_band_rpm,
            f64::MIN_POSITIVE,
            max_speed_rpm,
        )?;
        let ti =
            params::within(&format!("{key}.integral_time_s"), c.integral_time_s, f64::MIN_POSITIVE, 100.0)?;
        Ok(Self {
            max_speed_radps: rpm_to_radps(max_speed_rpm),
            band_radps: rpm_to_radps(band),
            integral_time_s: ti,
        })
    }

    /// One step of `dt_s` at shaft speed ω (rad/s) for a motoring request `request_nm` when the
    /// envelope gives `envelope_nm` (N·m, at `min(ω, ω_max)`), from the integrator `integral`.
    #[inline]
    pub fn update(
        &self,
        integral: f64,
        speed_radps: f64,
        request_nm: f64,
        envelope_nm: f64,
        dt_s: f64,
    ) -> GovernorOutput {
        let e = self.max_speed_radps - speed_radps;
        let raw = e / self.band_radps + integral;
        let u = raw.clamp(0.0, 1.0);
        let max_torque_nm = u * envelope_nm.max(0.0);
        let binding = request_nm > max_torque_nm;
        let saturated_the_same_way = (raw >= 1.0 && e > 0.0) || (raw <= 0.0 && e < 0.0);
        let integrate = (binding || e < 0.0) && !saturated_the_same_way;
        let integral = if integrate {
            (integral + e / (self.band_radps * self.integral_time_s) * dt_s).clamp(0.0, 1.0)
        } else {
            integral
        };
        GovernorOutput { integral, max_torque_nm, limited: binding }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn governor() -> SpeedGovernor {
        SpeedGovernor::from_config(
            &SpeedGovernorConfig { proportional_band_rpm: 100.0, integral_time_s: 1.0 },
            3000.0,
            "motor_controller.speed_governor",
        )
        .unwrap()
    }

    #[test]
    fn full_envelope_below_the_band_and_zero_one_band_above_the_limit() {
        let g = governor();
        let w = rpm_to_radps(2800.0);
        let o = g.update(0.0, w, 50.0, 40.0, 1e-3);
        assert_eq!(o.max_torque_nm, 40.0);
        assert!(o.limited);
        // Saturated high with a positive error: no wind-up.
        assert_eq!(o.integral, 0.0);
        // Half the band below the limit: half the envelope (proportional part, I = 0).
        let o = g.update(0.0, rpm_to_radps(2950.0), 50.0, 40.0, 0.0);
        assert!((o.max_torque_nm - 20.0).abs() < 1e-12, "{}", o.max_torque_nm);
        // Beyond the limit plus a band, even a full integrator gives nothing.
        let o = g.update(1.0, rpm_to_radps(3101.0), 50.0, 40.0, 0.0);
        assert_eq!(o.max_torque_nm, 0.0);
    }

    #[test]
    fn integral_action_holds_the_limit_speed_exactly() {
        // A first-order shaft J·dω/dt = T − T_load with the governor on a 20 N·m envelope and a
        // 5 N·m load: the steady state is ω = ω_max (closed form of an integrating loop) with
        // u = 5/20.
        let g = governor();
        let (j, load, env) = (0.05, 5.0, 20.0);
        let (mut w, mut i) = (rpm_to_radps(2500.0), 0.0);
        let dt = 1e-3;
        for _ in 0..60_000 {
            let o = g.update(i, w, 100.0, env, dt);
            i = o.integral;
            w += (o.max_torque_nm - load) / j * dt;
        }
        assert!((w - g.max_speed_radps).abs() < 1e-6 * g.max_speed_radps, "{} rad/s", w);
        assert!((i - load / env).abs() < 1e-6, "{i}");
    }

    #[test]
    fn a_request_below_the_limit_passes_and_does_not_wind_up() {
        let g = governor();
        let o = g.update(0.3, rpm_to_radps(2990.0), 1.0, 40.0, 1e-3);
        assert!(!o.limited);
        assert_eq!(o.integral, 0.3);
    }

    #[test]
    fn bad_tuning_is_refused_by_key() {
        let bad = SpeedGovernorConfig { proportional_band_rpm: 0.0, integral_time_s: 1.0 };
        let e = SpeedGovernor::from_config(&bad, 3000.0, "motor_controller.speed_governor").unwrap_err();
        assert!(e.to_string().contains("motor_controller.speed_governor.proportional_band_rpm"), "{e}");
        let bad = SpeedGovernorConfig { proportional_band_rpm: 10.0, integral_time_s: -1.0 };
        let e = SpeedGovernor::from_config(&bad, 3000.0, "motor_controller.speed_governor").unwrap_err();
        assert!(e.to_string().contains("integral_time_s"), "{e}");
    }
}
