//! The loop's data logger (004 Fig. 8's "Data logger"): a slave with inputs only, fed the
//! exchanged signals the report needs, that integrates the figures of a closed-loop run as it
//! goes — the speed error against the cycle, the upscaled battery energy ([`super::upscale`]),
//! the vehicle model's own battery energy — and keeps rows at a fixed sample period for the
//! time series (a 10 kHz NEDC has 11.8 M exchanges; the rows are decimated, the figures are not).
//!
//! At the exchange `t_k` its inputs are the values exchanged at `t_k`; each is held over
//! `[t_k, t_k + H]` in the integrals (rectangle rule at the master step).

use crate::cosim::{SignalSpec, Slave, SlaveError};

use super::upscale::{UpscaleEnergy, Upscaler};

/// The monitor's inputs: name, unit (the report's time-series columns, in this order).
pub const COLUMNS: [(&str, &str); 16] = [
    ("speed_ref_mps", "m/s"),
    ("speed_mps", "m/s"),
    ("torque_request_nm", "N*m"),
    ("motor_torque_nm", "N*m"),
    ("motor_speed_radps", "rad/s"),
    ("bench_torque_request_nm", "N*m"),
    ("bench_torque_estimate_nm", "N*m"),
    ("bench_torque_feedback_nm", "N*m"),
    ("bench_speed_reference_radps", "rad/s"),
    ("bench_motor_speed_radps", "rad/s"),
    ("bench_load_torque_nm", "N*m"),
    ("bench_dc_power_w", "W"),
    ("bench_load_dc_power_w", "W"),
    ("bench_dc_energy_j", "J"),
    ("distance_m", "m"),
    ("battery_power_w", "W"),
];

const SPEED_REF: usize = 0;
const SPEED: usize = 1;
const MOTOR_TORQUE: usize = 3;
const MOTOR_SPEED: usize = 4;
const DISTANCE: usize = 14;
const BATTERY_POWER: usize = 15;

/// What the monitor found over the run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoopFigures {
    /// `√(mean (v − v_ref)²)` over the exchanges, m/s.
    pub speed_rms_error_mps: f64,
    /// `max |v − v_ref|`, m/s.
    pub speed_max_error_mps: f64,
    /// Distance driven, m (the vehicle model's).
    pub distance_m: f64,
    /// The bench's torque and speed scaled up to the EV's battery.
    pub upscaled: UpscaleEnergy,
    /// `∫ P_batt dt` of the vehicle model's own battery (its motor map at the bench's torque), J.
    pub vehicle_battery_j: f64,
    /// Exchanges seen.
    pub samples: u64,
}

/// The logger slave.
#[derive(Debug, Clone)]
pub struct Monitor {
    name: String,
    upscaler: Upscaler,
    inputs: Vec<SignalSpec>,
    input: [f64; COLUMNS.len()],
    sample_s: f64,
    next_row_s: f64,
    square_error: f64,
    figures: LoopFigures,
    /// Rows `[time_s, inputs…]` at the sample period.
    pub rows: Vec<[f64; COLUMNS.len() + 1]>,
}

impl Monitor {
    /// A monitor named `name` that upscales with `upscaler` and keeps a row every `sample_s`.
    pub fn new(name: &str, upscaler: Upscaler, sample_s: f64) -> Self {
        Self {
            name: name.to_owned(),
            upscaler,
            inputs: COLUMNS.iter().map(|(n, u)| SignalSpec::new(*n, *u)).collect(),
            input: [0.0; COLUMNS.len()],
            sample_s,
            next_row_s: f64::NEG_INFINITY,
            square_error: 0.0,
            figures: LoopFigures::default(),
            rows: Vec::new(),
        }
    }

    /// The figures so far (the RMS error over the exchanges seen).
    pub fn figures(&self) -> LoopFigures {
        let mut f = self.figures;
        if f.samples > 0 {
            f.speed_rms_error_mps = (self.square_error / f.samples as f64).sqrt();
        }
        f
    }

    /// The upscaler.
    pub fn upscaler(&self) -> &Upscaler {
        &self.upscaler
    }
}

impl Slave for Monitor {
    fn name(&self) -> &str {
        &self.name
    }

    fn inputs(&self) -> &[SignalSpec] {
        &self.inputs
    }

    fn outputs(&self) -> &[SignalSpec] {
        &[]
    }

    fn set_input(&mut self, i: usize, v: f64) {
        if let Some(x) = self.input.get_mut(i) {
            *x = v;
        }
    }

    fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SlaveError> {
        let u = &self.input;
        let e = u[SPEED] - u[SPEED_REF];
        self.square_error += e * e;
        let f = &mut self.figures;
        f.speed_max_error_mps = f.speed_max_error_mps.max(e.abs());
        f.distance_m = u[DISTANCE];
        f.vehicle_battery_j += u[BATTERY_POWER] * h_s;
        f.upscaled.add(&self.upscaler, u[MOTOR_TORQUE], u[MOTOR_SPEED], h_s);
        f.samples += 1;
        if t_s >= self.next_row_s - 1e-9 * self.sample_s {
            let mut row = [0.0; COLUMNS.len() + 1];
            row[0] = t_s;
            row[1..].copy_from_slice(u);
            self.rows.push(row);
            self.next_row_s = if self.next_row_s.is_finite() {
                self.next_row_s + self.sample_s
            } else {
                t_s + self.sample_s
            };
        }
        Ok(())
    }

    fn output(&self, _: usize) -> f64 {
        f64::NAN
    }
}
