//! How far a simulated signal `ŷ` lies from a measured (or reference) one `y`, both on the same
//! `N` sample times:
//!
//! ```text
//! e_i     = y_i − ŷ_i
//! RMSE    = √(Σ e_i² / N)
//! NRMSE   = RMSE / (y_max − y_min)                         002 eq. 24 (y observed, ŷ the model)
//! max_abs = max |e_i|
//! MAPE    = 100 · Σ|e_i| / Σ|y_i|        %                 (mean |error| over mean |y|, see below)
//! SNR     = 10 · log10(Σ y_i² / Σ e_i²)  dB                003 §5 (the reference as the signal,
//!                                                           the difference as the noise)
//! R²      = 1 − Σ e_i² / Σ (y_i − ȳ)²
//! ```
//!
//! 002 normalises by the range of the *observed* signal, so a signal that never moves has no
//! NRMSE: [`Metrics::of`] refuses it ([`MetricsError::Constant`]). 003 says only "the SNR in dB as
//! in [22]" (its reference list is not in the text we have); we read it as the usual power ratio
//! above, the reference (PSIM) as the signal. The mean absolute percentage error is weighted by
//! `|y|` (`Σ|e|/Σ|y|`) rather than a mean of `|e_i/y_i|`: a winding current or a speed starting
//! from zero would make the per-sample ratio infinite at the first sample. SNR is `+∞` when the
//! two agree exactly (written as `null` in JSON).

use serde::Serialize;
use thiserror::Error;

/// Fewest samples a comparison accepts.
pub const MIN_SAMPLES: usize = 3;

/// The metrics of one signal (units: those of the signal, except the normalised ones).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// NRMSE (002 eq. 24), a fraction (0.01 = 1 %).
    pub nrmse: f64,
    /// RMSE, in the signal's unit.
    pub rmse: f64,
    /// Largest |y − ŷ|, in the signal's unit.
    pub max_abs_error: f64,
    /// `100·Σ|e|/Σ|y|`, %.
    pub mean_abs_pct_error: f64,
    /// `10·log10(Σy²/Σe²)`, dB (`+∞`, JSON `null`, when the signals agree exactly).
    pub snr_db: f64,
    /// Coefficient of determination `1 − Σe²/Σ(y − ȳ)²`.
    pub r2: f64,
    /// Samples compared.
    pub samples: usize,
}

/// Why two signals cannot be compared.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MetricsError {
    /// The two have different lengths.
    #[error("{measured} measured samples against {simulated} simulated")]
    Length {
        /// Measured samples.
        measured: usize,
        /// Simulated samples.
        simulated: usize,
    },
    /// Too few samples.
    #[error("{samples} samples; at least {MIN_SAMPLES} are needed")]
    TooFew {
        /// Samples given.
        samples: usize,
    },
    /// A NaN or infinity.
    #[error("sample {index} is not a finite number")]
    NotFinite {
        /// 0-based sample.
        index: usize,
    },
    /// The measured signal never changes: NRMSE (over its range) and R² (over its variance) are
    /// undefined.
    #[error("the measured signal is constant ({value}): NRMSE and R² normalise by its range and variance")]
    Constant {
        /// Its value.
        value: f64,
    },
}

impl Metrics {
    /// The metrics of `simulated` against `measured` (same sample times).
    pub fn of(measured: &[f64], simulated: &[f64]) -> Result<Self, MetricsError> {
        let n = measured.len();
        if simulated.len() != n {
            return Err(MetricsError::Length { measured: n, simulated: simulated.len() });
        }
        if n < MIN_SAMPLES {
            return Err(MetricsError::TooFew { samples: n });
        }
        if let Some(index) =
            measured.iter().zip(simulated).position(|(a, b)| !a.is_finite() || !b.is_finite())
        {
            return Err(MetricsError::NotFinite { index });
        }
        let (lo, hi) =
            measured.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| (l.min(*y), h.max(*y)));
        if hi - lo <= 0.0 {
            return Err(MetricsError::Constant { value: lo });
        }
        let nf = n as f64;
        let mean = measured.iter().sum::<f64>() / nf;
        let (mut se, mut sy2, mut sdev, mut sabs_e, mut sabs_y, mut max_e) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0f64);
        for (y, s) in measured.iter().zip(simulated) {
            let e = y - s;
            se += e * e;
            sy2 += y * y;
            sdev += (y - mean) * (y - mean);
            sabs_e += e.abs();
            sabs_y += y.abs();
            max_e = max_e.max(e.abs());
        }
        let rmse = (se / nf).sqrt();
        Ok(Self {
            nrmse: rmse / (hi - lo),
            rmse,
            max_abs_error: max_e,
            mean_abs_pct_error: 100.0 * sabs_e / sabs_y,
            snr_db: if se == 0.0 { f64::INFINITY } else { 10.0 * (sy2 / se).log10() },
            r2: 1.0 - se / sdev,
            samples: n,
        })
    }
}

/// `y(t)` of a sampled signal `(time_s, values)` at the times `at`, linear between samples and
/// held at the end values outside them (the simulated series onto the measured time base).
/// `time_s` must be increasing.
pub fn resample(time_s: &[f64], values: &[f64], at: &[f64]) -> Vec<f64> {
    let mut k = 0;
    at.iter()
        .map(|&t| {
            if t <= time_s[0] {
                return values[0];
            }
            while k + 2 < time_s.len() && time_s[k + 1] < t {
                k += 1;
            }
            let (t0, t1) = (time_s[k], time_s[k + 1]);
            if t >= t1 {
                return values[k + 1];
            }
            let f = (t - t0) / (t1 - t0);
            values[k] + f * (values[k + 1] - values[k])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_perfect_model_has_zero_error_and_infinite_snr() {
        let y = [1.0, 2.0, 4.0];
        let m = Metrics::of(&y, &y).unwrap();
        assert_eq!((m.nrmse, m.rmse, m.max_abs_error, m.r2), (0.0, 0.0, 0.0, 1.0));
        assert!(m.snr_db.is_infinite());
    }

    #[test]
    fn refusals_name_the_problem() {
        assert_eq!(
            Metrics::of(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]),
            Err(MetricsError::Constant { value: 1.0 })
        );
        assert_eq!(Metrics::of(&[1.0, 2.0], &[1.0, 2.0]), Err(MetricsError::TooFew { samples: 2 }));
        assert!(matches!(Metrics::of(&[1.0, 2.0, 3.0], &[1.0]), Err(MetricsError::Length { .. })));
        assert_eq!(
            Metrics::of(&[1.0, f64::NAN, 3.0], &[1.0, 2.0, 3.0]),
            Err(MetricsError::NotFinite { index: 1 })
        );
    }

    #[test]
    fn resampling_is_linear_and_held_at_the_ends() {
        let t = [0.0, 1.0, 3.0];
        let v = [0.0, 10.0, 30.0];
        assert_eq!(
            resample(&t, &v, &[-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 4.0]),
            vec![0.0, 0.0, 5.0, 10.0, 20.0, 30.0, 30.0]
        );
    }
}
