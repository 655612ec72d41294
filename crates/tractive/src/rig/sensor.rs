//! The rig's speed sensor and acceleration estimate, as its controller sees them (002 §4.3,
//! §6.2): the load motor's encoder angle `θ_m` is read every `T` (100 ms in 002); the roller
//! surface speed is the mean over the last period, and the acceleration an FIR filter over the
//! successive speed differences:
//!
//! `v_k = (θ_k − θ_{k−1})·r_eq/T`, `a_k = Σ_j h_j·(v_{k−j} − v_{k−j−1})/T`, `Σ h_j = 1`.
//!
//! A steady ramp reads its own slope once the filter has filled; a moving average of `N` taps
//! delays the estimate by about `(N + 1)·T/2`. The distance comes from the encoder through this
//! rig file's chain ratio — a miscounted sprocket scales it (002 §3.3.5). Before the first sample
//! the rig is taken at rest. The state is plain data, kept by the caller.

use super::config::{MAX_FIR_TAPS, Rig};

/// What the sensor delivers at a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedEstimate {
    /// Mean roller surface speed over the last period, m/s.
    pub speed_mps: f64,
    /// FIR acceleration estimate, m/s².
    pub acceleration_mps2: f64,
    /// Roller surface distance since the start, m.
    pub distance_m: f64,
}

/// The estimator's state between samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorState {
    angle0_rad: f64,
    last_angle_rad: f64,
    last_speed_mps: f64,
    /// Speed differences, newest at `head`.
    diffs: [f64; MAX_FIR_TAPS],
    head: usize,
}

/// Speed from the encoder and acceleration by FIR: immutable parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedEstimator {
    period_s: f64,
    equivalent_radius_m: f64,
    taps: [f64; MAX_FIR_TAPS],
    n: usize,
}

impl SpeedEstimator {
    /// The estimator of `rig` (its sampling period, FIR taps and chain ratio).
    pub fn new(rig: &Rig) -> Self {
        let mut taps = [0.0; MAX_FIR_TAPS];
        taps[..rig.fir_taps.len()].copy_from_slice(&rig.fir_taps);
        Self {
            period_s: rig.sample_period_s,
            equivalent_radius_m: rig.equivalent_radius_m(),
            taps,
            n: rig.fir_taps.len(),
        }
    }

    /// The sampling period, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// The state of a rig at rest with its encoder at `motor_angle_rad`.
    pub fn at_rest(&self, motor_angle_rad: f64) -> EstimatorState {
        EstimatorState {
            angle0_rad: motor_angle_rad,
            last_angle_rad: motor_angle_rad,
            last_speed_mps: 0.0,
            diffs: [0.0; MAX_FIR_TAPS],
            head: 0,
        }
    }

    /// One sample: the encoder reads `motor_angle_rad` one period after the previous sample.
    pub fn sample(&self, x: &EstimatorState, motor_angle_rad: f64) -> (EstimatorState, SpeedEstimate) {
        let speed = (motor_angle_rad - x.last_angle_rad) * self.equivalent_radius_m / self.period_s;
        let mut next = *x;
        next.head = (x.head + 1) % MAX_FIR_TAPS;
        next.diffs[next.head] = speed - x.last_speed_mps;
        next.last_angle_rad = motor_angle_rad;
        next.last_speed_mps = speed;
        let mut sum = 0.0;
        for j in 0..self.n {
            sum += self.taps[j] * next.diffs[(next.head + MAX_FIR_TAPS - j) % MAX_FIR_TAPS];
        }
        let estimate = SpeedEstimate {
            speed_mps: speed,
            acceleration_mps2: sum / self.period_s,
            distance_m: (motor_angle_rad - x.angle0_rad) * self.equivalent_radius_m,
        };
        (next, estimate)
    }
}
