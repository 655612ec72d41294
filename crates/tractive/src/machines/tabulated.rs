//! The torque–speed envelope of a physical machine under its controller (a DC machine:
//! [`super::physical`]; a PMSM: [`super::pmsm_drive`]), tabulated once at the supply voltage from
//! the machine's own steady state, and the quasi-static power look-up that must not fail just
//! outside it.
//!
//! The envelope is sampled at [`ENVELOPE_POINTS`] speeds over `[0, ω_max]` (standstill just above
//! zero, inside friction's smoothing band) and interpolated linearly; above ω_max it is zero.
//! Linear interpolation between the samples of a curved envelope can promise a little more torque
//! than the machine gives: there [`TabulatedEnvelope::power_near_envelope`] scales the power of the
//! nearest feasible point, which keeps the loss positive.

use crate::params::ParamError;
use crate::table::Table1;

/// Samples of the envelope.
pub const ENVELOPE_POINTS: usize = 64;

/// The motoring and generating torque limits of a machine over speed.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedEnvelope {
    max_torque: Table1,
    max_regen_torque: Table1,
    max_speed_radps: f64,
}

impl TabulatedEnvelope {
    /// Samples `motoring(ω)` and `generating(ω)` (largest shaft torques, magnitudes, N·m; negative
    /// values count as zero) up to `max_speed_radps`. An error naming `motor` when the machine
    /// gives no motoring torque anywhere at the supply voltage `supply_v`.
    pub fn tabulate(
        max_speed_radps: f64,
        supply_v: f64,
        motoring: impl Fn(f64) -> f64,
        generating: impl Fn(f64) -> f64,
    ) -> Result<Self, ParamError> {
        let speeds: Vec<f64> =
            (0..ENVELOPE_POINTS).map(|k| max_speed_radps * k as f64 / (ENVELOPE_POINTS - 1) as f64).collect();
        let at = |w: f64| if w == 0.0 { 1e-3 } else { w };
        let max_t: Vec<f64> = speeds.iter().map(|&w| motoring(at(w)).max(0.0)).collect();
        let max_r: Vec<f64> = speeds.iter().map(|&w| generating(at(w)).max(0.0)).collect();
        if max_t.iter().all(|t| *t <= 0.0) {
            return Err(ParamError::invalid(
                "motor",
                format!(
                    "the machine gives no motoring torque at {supply_v:.1} V under the controller's limits"
                ),
            ));
        }
        Ok(Self {
            max_torque: Table1::new("motor envelope", speeds.clone(), max_t)?,
            max_regen_torque: Table1::new("motor envelope", speeds, max_r)?,
            max_speed_radps,
        })
    }

    /// Largest motoring shaft torque at ω, N·m (0 above top speed).
    #[inline]
    pub fn max_motoring_torque_nm(&self, speed_radps: f64) -> f64 {
        self.below_top_speed(&self.max_torque, speed_radps)
    }

    /// Largest generating shaft torque (magnitude) at ω, N·m (0 above top speed).
    #[inline]
    pub fn max_regen_torque_nm(&self, speed_radps: f64) -> f64 {
        self.below_top_speed(&self.max_regen_torque, speed_radps)
    }

    #[inline]
    fn below_top_speed(&self, limit: &Table1, speed_radps: f64) -> f64 {
        if speed_radps > self.max_speed_radps * (1.0 + 1e-12) { 0.0 } else { limit.eval(speed_radps) }
    }

    /// The peak of the motoring envelope, N·m, and of T·ω, W.
    pub fn peaks(&self) -> (f64, f64) {
        peaks(&self.max_torque)
    }

    /// The peak of the generating envelope, N·m, and of T·ω, W.
    pub fn regen_peaks(&self) -> (f64, f64) {
        peaks(&self.max_regen_torque)
    }

    /// The electrical power for shaft torque `torque_nm` at ω ≥ 10⁻³ rad/s, W, from
    /// `power_at(ω, T)` (`None` beyond the machine's limits): just beyond the tabulated envelope,
    /// the power of the nearest feasible torque (clamped to the envelope, then 0.1 % steps in),
    /// scaled to the torque asked.
    #[inline]
    pub fn power_near_envelope(
        &self,
        speed_radps: f64,
        torque_nm: f64,
        power_at: impl Fn(f64, f64) -> Option<f64>,
    ) -> f64 {
        let w = speed_radps.max(1e-3);
        if let Some(p) = power_at(w, torque_nm) {
            return p;
        }
        let mut t = torque_nm.clamp(-self.max_regen_torque_nm(w), self.max_motoring_torque_nm(w));
        for _ in 0..60 {
            if let Some(p) = power_at(w, t) {
                return if t == 0.0 { 0.0 } else { p * torque_nm / t };
            }
            t *= 0.999;
        }
        torque_nm * w
    }
}

fn peaks(t: &Table1) -> (f64, f64) {
    (t.value_range().1, t.x().iter().zip(t.y()).map(|(w, t)| w * t).fold(0.0, f64::max))
}
