//! The bench's torque estimate from the motor under test's phase currents (004 eq. 6–7).
//!
//! ```text
//! i_a, i_b measured; i_c = −i_a − i_b                         004 §3 (the DAQ measures two phases)
//! i_rms = √((i_a² + i_b² + i_c²)/3)                          004 eq. 6
//! τ̂    = K_t·√2·i_rms·sign(i_dc,f)                           004 eq. 7
//! i_dc,f = i_dc through a 2nd-order Butterworth low-pass at 5.12 Hz (004 §6)
//! ```
//!
//! The dq model of the drive ([`crate::machines::pmsm::dq`], amplitude-invariant) gives the
//! currents `i_d, i_q`; the phase currents are rebuilt with the electrical angle
//! `θ_e = p·θ_m` ([`crate::machines::pmsm::dq::dq_to_abc`]). For a balanced sinusoidal set of
//! amplitude `|i_dq|`, eq. 6 gives `|i_dq|/√2` at any angle, so `τ̂ = K_t·|i_dq|`: with `K_t`
//! in N·m per ampere of *peak* phase current (`K_t = 1.5·p·ψ`, the model's convention,
//! [`crate::machines::pmsm::flux`]) and `i_d = 0` (MTPA of a machine with `L_d = L_q`) that is
//! the electromagnetic torque `1.5·p·ψ·i_q` exactly. With field weakening (`i_d < 0`) eq. 7
//! over-estimates, as it does on 004's bench.
//!
//! The sign comes from the direction of the DC-bus current, not of the torque: it is right
//! wherever the machine's power flows the way its torque points, and wrong where it does not —
//! braking at so low a speed that the copper loss exceeds the mechanical power (`i_dc > 0` with
//! `τ < 0`), and for the filter's delay (≈ 45 ms group delay at 5.12 Hz) after a change of
//! direction. Both are 004's; the virtual bench keeps them so its closed loop shows what 004's
//! does. The filter is the bilinear (pre-warped) biquad of the `biquad` crate, run at the
//! bench's micro-step. 004's other filter — zero-phase, 2 kHz, on the logged currents before
//! eq. 6 — removes PWM ripple offline; the averaged inverter has none, and a zero-phase filter
//! cannot run in a loop, so it is not modelled.

use biquad::{Biquad, Coefficients, DirectForm2Transposed, Q_BUTTERWORTH_F64, ToHertz, Type};

use crate::machines::pmsm::dq::dq_to_abc;
use crate::params::{self, ParamError};

/// 004's cut-off of the filter on the DC current whose sign eq. 7 takes, Hz.
pub const DC_CURRENT_FILTER_HZ: f64 = 5.12;

/// The phase currents a two-sensor DAQ reports: `i_a`, `i_b` from the currents `i_d, i_q`
/// (A, peak phase, amplitude-invariant) at electrical angle θ_e, and `i_c = −i_a − i_b`.
#[inline]
pub fn measured_phase_currents_a(d_current_a: f64, q_current_a: f64, electrical_angle_rad: f64) -> [f64; 3] {
    let [a, b, _] = dq_to_abc(d_current_a, q_current_a, electrical_angle_rad);
    [a, b, -a - b]
}

/// 004 eq. 6: `√((i_a² + i_b² + i_c²)/3)`, A.
#[inline]
pub fn rms_current_a(phase_currents_a: [f64; 3]) -> f64 {
    let [a, b, c] = phase_currents_a;
    ((a * a + b * b + c * c) / 3.0).sqrt()
}

/// 004 eq. 7's sign of the filtered DC current: −1, 0 or +1 (0 only for exactly zero, at rest).
#[inline]
fn direction(i: f64) -> f64 {
    if i > 0.0 {
        1.0
    } else if i < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The estimator: `K_t`, the DC-current filter and its state. `Copy`, no allocation.
#[derive(Debug, Clone, Copy)]
pub struct TorqueEstimator {
    torque_constant_nm_per_a: f64,
    cutoff_hz: f64,
    /// The sample period the filter's coefficients were made for, s.
    sample_s: f64,
    filter: DirectForm2Transposed<f64>,
    filtered_dc_current_a: f64,
    estimate_nm: f64,
    rms_current_a: f64,
}

/// What one update of the estimator gives.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TorqueEstimate {
    /// 004 eq. 6, A.
    pub rms_current_a: f64,
    /// The DC current after the 5.12 Hz filter, A.
    pub filtered_dc_current_a: f64,
    /// 004 eq. 7, N·m.
    pub torque_nm: f64,
}

impl TorqueEstimator {
    /// An estimator with torque constant `K_t` (N·m per A of peak phase current, > 0), the DC
    /// filter's cut-off (Hz, > 0) and the sample period it runs at (s; the cut-off must lie below
    /// the Nyquist frequency `1/(2·T_s)`).
    pub fn new(torque_constant_nm_per_a: f64, cutoff_hz: f64, sample_s: f64) -> Result<Self, ParamError> {
        let k_t = params::positive("torque_estimate.torque_constant_nm_per_a", torque_constant_nm_per_a)?;
        let f_c = params::positive("torque_estimate.dc_filter_hz", cutoff_hz)?;
        let filter = DirectForm2Transposed::<f64>::new(Self::coefficients(f_c, sample_s)?);
        Ok(Self {
            torque_constant_nm_per_a: k_t,
            cutoff_hz: f_c,
            sample_s,
            filter,
            filtered_dc_current_a: 0.0,
            estimate_nm: 0.0,
            rms_current_a: 0.0,
        })
    }

    fn coefficients(cutoff_hz: f64, sample_s: f64) -> Result<Coefficients<f64>, ParamError> {
        let sample_s = params::positive("torque_estimate.sample_s", sample_s)?;
        if cutoff_hz >= 0.5 / sample_s {
            return Err(ParamError::invalid(
                "torque_estimate.dc_filter_hz",
                format!(
                    "the cut-off {cutoff_hz} Hz must lie below the Nyquist frequency {} Hz of the {sample_s} s sample",
                    0.5 / sample_s
                ),
            ));
        }
        Coefficients::<f64>::from_params(
            Type::LowPass,
            (1.0 / sample_s).hz(),
            cutoff_hz.hz(),
            Q_BUTTERWORTH_F64,
        )
        .map_err(|e| ParamError::invalid("torque_estimate.dc_filter_hz", format!("{e:?}")))
    }

    /// Torque constant `K_t`, N·m/A (peak).
    pub fn torque_constant_nm_per_a(&self) -> f64 {
        self.torque_constant_nm_per_a
    }

    /// One sample: the phase currents (A) and the DC-bus current into the inverter (A) at the
    /// end of a period `dt_s` (the filter's coefficients follow a change of period).
    pub fn update(&mut self, phase_currents_a: [f64; 3], dc_current_a: f64, dt_s: f64) -> TorqueEstimate {
        if (dt_s - self.sample_s).abs() > 1e-9 * self.sample_s
            && let Ok(c) = Self::coefficients(self.cutoff_hz, dt_s)
        {
            self.filter.update_coefficients(c);
            self.sample_s = dt_s;
        }
        self.filtered_dc_current_a = self.filter.run(dc_current_a);
        self.rms_current_a = rms_current_a(phase_currents_a);
        self.estimate_nm = self.torque_constant_nm_per_a
            * std::f64::consts::SQRT_2
            * self.rms_current_a
            * direction(self.filtered_dc_current_a);
        self.last()
    }

    /// The last estimate.
    pub fn last(&self) -> TorqueEstimate {
        TorqueEstimate {
            rms_current_a: self.rms_current_a,
            filtered_dc_current_a: self.filtered_dc_current_a,
            torque_nm: self.estimate_nm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A balanced set has the RMS `|i|/√2` at every angle (eq. 6 on `dq_to_abc`).
    #[test]
    fn rms_of_a_balanced_set_is_its_amplitude_over_root_two() {
        for k in 0..37 {
            let th = k as f64 * 0.37;
            let i = measured_phase_currents_a(-1.5, 4.0, th);
            let rms = rms_current_a(i);
            assert!((rms - 1.5f64.hypot(4.0) / 2f64.sqrt()).abs() < 1e-12, "{th}: {rms}");
        }
    }

    /// The filter passes DC with unit gain and takes −3 dB at its cut-off (Butterworth).
    #[test]
    fn dc_filter_is_a_unit_gain_butterworth() {
        let dt = 1e-4;
        let mut e = TorqueEstimator::new(0.04533, DC_CURRENT_FILTER_HZ, dt).unwrap();
        for _ in 0..50_000 {
            e.update([0.0; 3], 2.0, dt);
        }
        assert!((e.last().filtered_dc_current_a - 2.0).abs() < 1e-9);
        let mut e = TorqueEstimator::new(0.04533, DC_CURRENT_FILTER_HZ, dt).unwrap();
        let w = 2.0 * std::f64::consts::PI * DC_CURRENT_FILTER_HZ;
        let mut peak = 0.0f64;
        for k in 0..200_000 {
            let t = k as f64 * dt;
            let y = e.update([0.0; 3], (w * t).sin(), dt).filtered_dc_current_a;
            if t > 10.0 {
                peak = peak.max(y.abs());
            }
        }
        assert!((peak - std::f64::consts::FRAC_1_SQRT_2).abs() < 2e-3, "gain at f_c: {peak}");
        assert!(TorqueEstimator::new(0.04533, 6000.0, 1e-4).is_err());
        assert!(TorqueEstimator::new(-1.0, 5.0, 1e-4).is_err());
    }
}
