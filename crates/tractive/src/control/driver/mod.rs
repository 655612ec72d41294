//! Drivers of the dynamic (causal) mode: from a speed reference and the measured speed to the
//! throttle and brake pedals, each in [0, 1]. The VCU (`control/vcu.rs`) turns the pedals into
//! motor and friction-brake torque requests.
//!
//! Three models, a closed set chosen by `model = "…"` in `[driver]` (`docs/control.md`):
//! - `pi_anticipative` (`pi_anticipative.rs`): two PI controllers, one per pedal, plus the
//!   anticipative action u_a = (ẋ_r(t + T) − ẋ_r(t))/T of 004 §2.1 eq. 1;
//! - `feed_forward_pi` (`feed_forward.rs`): a feed-forward force from the linearised longitudinal
//!   model through a unity low-pass filter, plus PI on speed (001 §II.C, eq. 9–14, Table II);
//! - `open_loop` (`open_loop.rs`): pedals replayed from a recorded CSV (000's measured driving).
//!
//! Every model follows ADR 0004: validated parameters, a plain-data state ([`DriverState`]) and
//! `update(&self, state, inputs, dt) -> (state, output)`. The closed-loop drivers never press both
//! pedals at once: one pedal is active, and the other is taken only once the active one is fully
//! released and the other's demand exceeds `switch_threshold` (hysteresis against throttle/brake
//! chatter, counted by [`PedalReversals`]).

pub mod feed_forward;
pub mod open_loop;
pub mod pi_anticipative;

pub use feed_forward::{FeedForwardPi, FeedForwardPiConfig, FeedForwardState};
pub use open_loop::{OpenLoop, OpenLoopConfig, PedalTraceError};
pub use pi_anticipative::{PedalGainsConfig, PiAnticipative, PiAnticipativeConfig, PiAnticipativeState};

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::params::{self, ParamError};

/// `[driver]` in the vehicle (or run) file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum DriverConfig {
    /// 004 §2.1: PI per pedal plus anticipative action.
    PiAnticipative(PiAnticipativeConfig),
    /// 001: feed-forward from the longitudinal model plus PI on speed.
    FeedForwardPi(FeedForwardPiConfig),
    /// Pedals replayed from a CSV file.
    OpenLoop(OpenLoopConfig),
}

/// A driver that could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DriverError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The pedal file of an open-loop driver could not be read.
    #[error(transparent)]
    Trace(#[from] PedalTraceError),
}

/// What a driver sees at one instant. SI units. The simulation fills every field; each model
/// reads the ones it needs (listed per field).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriverInputs {
    /// t, s (open loop).
    pub time_s: f64,
    /// Measured vehicle speed ẋ, m/s (closed loop).
    pub speed_mps: f64,
    /// Reference speed ẋ_r(t), m/s (closed loop).
    pub reference_mps: f64,
    /// Reference speed ẋ_r(t + T) with T = [`Driver::preview_s`], m/s (closed loop).
    pub preview_reference_mps: f64,
    /// The driver's estimate of the equivalent mass m_e, kg (feed-forward).
    pub equivalent_mass_kg: f64,
    /// Road load F_rl at ẋ_r(t) including grade, N, positive opposing motion (feed-forward).
    pub road_load_n: f64,
    /// dF_rl/dv at ẋ_r(t), N·s/m (feed-forward).
    pub road_load_slope_n_s_per_m: f64,
    /// Wheel force at full throttle at the present speed, N, > 0 (feed-forward).
    pub max_traction_force_n: f64,
    /// Wheel braking force at full brake (regeneration + friction), N, > 0 (feed-forward).
    pub max_brake_force_n: f64,
}

/// The pedals, each in [0, 1].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriverOutput {
    /// Throttle u_t.
    pub throttle: f64,
    /// Brake u_b.
    pub brake: f64,
}

/// Which pedal a closed-loop driver has its foot on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Pedal {
    /// Throttle (also when coasting after releasing it).
    #[default]
    Throttle,
    /// Brake.
    Brake,
}

/// Validated driver, one of the models.
#[derive(Debug, Clone, PartialEq)]
pub enum Driver {
    /// See [`PiAnticipative`].
    PiAnticipative(PiAnticipative),
    /// See [`FeedForwardPi`].
    FeedForwardPi(FeedForwardPi),
    /// See [`OpenLoop`].
    OpenLoop(OpenLoop),
}

/// The state of a [`Driver`], one variant per model.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum DriverState {
    /// See [`PiAnticipativeState`].
    PiAnticipative(PiAnticipativeState),
    /// See [`FeedForwardState`].
    FeedForwardPi(FeedForwardState),
    /// The open-loop driver has no state.
    #[default]
    OpenLoop,
}

impl DriverConfig {
    /// Checks the parameters without reading any file (an open-loop driver's pedal file is read
    /// when the run builds its driver, [`Driver::from_config`]).
    pub fn check(&self) -> Result<(), ParamError> {
        match self {
            DriverConfig::PiAnticipative(c) => PiAnticipative::from_config(c).map(|_| ()),
            DriverConfig::FeedForwardPi(c) => FeedForwardPi::from_config(c).map(|_| ()),
            DriverConfig::OpenLoop(c) => {
                if c.file.as_os_str().is_empty() {
                    Err(ParamError::invalid("driver.file", "must name the pedal CSV file"))
                } else {
                    Ok(())
                }
            }
        }
    }
}

impl Driver {
    /// Validates `[driver]`; an open-loop driver's file is read relative to `base_dir`.
    pub fn from_config(c: &DriverConfig, base_dir: &Path) -> Result<Self, DriverError> {
        c.check()?;
        Ok(match c {
            DriverConfig::PiAnticipative(c) => Self::PiAnticipative(PiAnticipative::from_config(c)?),
            DriverConfig::FeedForwardPi(c) => Self::FeedForwardPi(FeedForwardPi::from_config(c)?),
            DriverConfig::OpenLoop(c) => Self::OpenLoop(OpenLoop::from_config(c, base_dir)?),
        })
    }

    /// T, s: how far ahead the simulation must sample the reference for
    /// [`DriverInputs::preview_reference_mps`] (0 for the open-loop driver).
    pub fn preview_s(&self) -> f64 {
        match self {
            Self::PiAnticipative(d) => d.preview_s(),
            Self::FeedForwardPi(d) => d.preview_s(),
            Self::OpenLoop(_) => 0.0,
        }
    }

    /// The state at the start of a run whose reference starts at `reference_mps`, m/s.
    pub fn initial_state(&self, reference_mps: f64) -> DriverState {
        match self {
            Self::PiAnticipative(_) => DriverState::PiAnticipative(PiAnticipativeState::default()),
            Self::FeedForwardPi(d) => DriverState::FeedForwardPi(d.initial_state(reference_mps)),
            Self::OpenLoop(_) => DriverState::OpenLoop,
        }
    }

    /// One step of `dt_s`: the next state and the pedals. A state of another model (a caller's
    /// mistake) is replaced by this model's [`Driver::initial_state`].
    #[inline]
    pub fn update(&self, s: &DriverState, u: &DriverInputs, dt_s: f64) -> (DriverState, DriverOutput) {
        match (self, s) {
            (Self::PiAnticipative(d), DriverState::PiAnticipative(s)) => {
                let (s, out) = d.update(s, u, dt_s);
                (DriverState::PiAnticipative(s), out)
            }
            (Self::FeedForwardPi(d), DriverState::FeedForwardPi(s)) => {
                let (s, out) = d.update(s, u, dt_s);
                (DriverState::FeedForwardPi(s), out)
            }
            (Self::OpenLoop(d), _) => (DriverState::OpenLoop, d.at(u.time_s)),
            (_, _) => self.update(&self.initial_state(u.reference_mps), u, dt_s),
        }
    }
}

/// Validates a switching threshold (the dead band between the pedals), in [0, 0.5].
pub(crate) fn switch_threshold(field: &str, v: f64) -> Result<f64, ParamError> {
    params::within(field, v, 0.0, 0.5)
}

/// Counts pedal reversals: changes from pressing the throttle to pressing the brake or back,
/// with any time of neither in between (a limit-cycle measure: reversals per minute).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PedalReversals {
    /// The pedal pressed last, if any yet.
    last: Option<Pedal>,
    /// Reversals so far.
    pub count: u32,
}

impl PedalReversals {
    /// Records one output; a pedal counts as pressed when above 0 (the brake wins if both are).
    #[inline]
    pub fn record(self, out: &DriverOutput) -> Self {
        let now = if out.brake > 0.0 {
            Some(Pedal::Brake)
        } else if out.throttle > 0.0 {
            Some(Pedal::Throttle)
        } else {
            None
        };
        match (self.last, now) {
            (Some(a), Some(b)) if a != b => Self { last: now, count: self.count + 1 },
            (_, Some(_)) => Self { last: now, ..self },
            (_, None) => self,
        }
    }

    /// Reversals per minute over `duration_s`.
    pub fn per_minute(&self, duration_s: f64) -> f64 {
        if duration_s > 0.0 { f64::from(self.count) * 60.0 / duration_s } else { 0.0 }
    }
}

impl crate::sim::state_bytes::Visit for PedalReversals {
    fn visit(&mut self, v: &mut dyn crate::sim::state_bytes::Visitor) {
        crate::sim::state_bytes::fields!(v, self, last, count);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_is_chosen_by_its_tag() {
        let c: DriverConfig = toml::from_str(
            "model = \"feed_forward_pi\"\nfilter_pole_radps = 6.0\npreview_s = 0.1667\n\
             kp_s_per_m = 0.5\nki_per_m = 0.1\nswitch_threshold = 0.02\n",
        )
        .unwrap();
        let d = Driver::from_config(&c, Path::new(".")).unwrap();
        assert_eq!(d.preview_s(), 0.1667);
        assert!(
            matches!(d.initial_state(3.0), DriverState::FeedForwardPi(s) if s.filtered_reference_mps == 3.0)
        );
        let e = toml::from_str::<DriverConfig>("model = \"cruise\"\n").unwrap_err();
        assert!(e.to_string().contains("unknown variant `cruise`"), "{e}");
        let e = toml::from_str::<DriverConfig>("model = \"open_loop\"\nfile = \"p.csv\"\nfiles = 1\n")
            .unwrap_err();
        assert!(e.to_string().contains("unknown field `files`"), "{e}");
    }

    #[test]
    fn reversals_ignore_coasting_between_the_same_pedal() {
        let (t, b, n) = (
            DriverOutput { throttle: 0.3, brake: 0.0 },
            DriverOutput { throttle: 0.0, brake: 0.2 },
            DriverOutput::default(),
        );
        let r = [t, n, t, n, b, b, n, t, b].iter().fold(PedalReversals::default(), |r, o| r.record(o));
        assert_eq!(r.count, 3);
        assert_eq!(r.per_minute(30.0), 6.0);
    }
}
