//! The virtual bench as a co-simulation slave, with 004's scaling at its edge: it takes the
//! vehicle's signals and gives the vehicle's, as 004's real-time model does for the real bench.
//!
//! ```text
//! τ̃_request = k_τ·τ_request                       the VCU's request, down to the bench
//! ω̃_ref     = k_ω·(N/r_w)·v                       the vehicle's motor speed, down to the load machine
//! τ_motor   = τ̃_fb/k_τ                            the bench's torque (eq. 7 less the feed-forward), up
//! ω_motor   = ω̃_mut/k_ω                           the bench's speed, up (for the upscaling)
//! ```
//!
//! `k_τ`, `k_ω` are the scale factors of [`super::scale`] (004 Table 2 without friction: 1.03e-3,
//! 0.517); `N/r_w` the vehicle's gear over its wheel radius. Inputs (vehicle scale):
//! `torque_request_nm` (N*m), `vehicle_speed_mps` (m/s). Outputs: `motor_torque_nm` and
//! `motor_speed_radps` (vehicle scale), then the bench's own: `bench_torque_request_nm`,
//! `bench_torque_estimate_nm`, `bench_torque_feedback_nm`, `bench_speed_reference_radps`,
//! `bench_motor_speed_radps`, `bench_load_speed_radps`, `bench_load_torque_nm`,
//! `bench_friction_torque_nm`, `bench_dc_power_w`, `bench_load_dc_power_w`,
//! `bench_dc_energy_j`, `bench_saturated_steps` (micro-steps a machine sat at its current limit).

use crate::cosim::{SignalSpec, Slave, SlaveError};
use crate::params::{self, ParamError};

use super::virtual_bench::VirtualBench;

/// The scaling between the vehicle and the bench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopScale {
    /// `k_τ = τ̃_max/τ_max`.
    pub torque_scale: f64,
    /// `k_ω = ω̃_max/ω_max`.
    pub speed_scale: f64,
    /// The vehicle's motor speed per vehicle speed, `N/r_w`, rad/s per m/s.
    pub motor_radps_per_mps: f64,
}

impl LoopScale {
    /// Validated: each factor finite and > 0.
    pub fn new(torque_scale: f64, speed_scale: f64, motor_radps_per_mps: f64) -> Result<Self, ParamError> {
        Ok(Self {
            torque_scale: params::positive("torque_scale", torque_scale)?,
            speed_scale: params::positive("speed_scale", speed_scale)?,
            motor_radps_per_mps: params::positive("motor_radps_per_mps", motor_radps_per_mps)?,
        })
    }
}

/// Input indices.
const TORQUE_REQUEST: usize = 0;
const VEHICLE_SPEED: usize = 1;

/// Output names and units, in index order.
const OUTPUTS: [(&str, &str); 14] = [
    ("motor_torque_nm", "N*m"),
    ("motor_speed_radps", "rad/s"),
    ("bench_torque_request_nm", "N*m"),
    ("bench_torque_estimate_nm", "N*m"),
    ("bench_torque_feedback_nm", "N*m"),
    ("bench_speed_reference_radps", "rad/s"),
    ("bench_motor_speed_radps", "rad/s"),
    ("bench_load_speed_radps", "rad/s"),
    ("bench_load_torque_nm", "N*m"),
    ("bench_friction_torque_nm", "N*m"),
    ("bench_dc_power_w", "W"),
    ("bench_load_dc_power_w", "W"),
    ("bench_dc_energy_j", "J"),
    ("bench_saturated_steps", "1"),
];

/// The virtual bench behind 004's scaling, as a [`Slave`].
#[derive(Debug, Clone)]
pub struct BenchSlave {
    name: String,
    bench: VirtualBench,
    scale: LoopScale,
    inputs: Vec<SignalSpec>,
    outputs: Vec<SignalSpec>,
    input: [f64; 2],
    output: [f64; OUTPUTS.len()],
}

impl BenchSlave {
    /// The bench `bench` behind the scaling `scale`, named `name`.
    pub fn new(name: &str, bench: VirtualBench, scale: LoopScale) -> Self {
        let mut s = Self {
            name: name.to_owned(),
            bench,
            scale,
            inputs: vec![
                SignalSpec::new("torque_request_nm", "N*m"),
                SignalSpec::new("vehicle_speed_mps", "m/s"),
            ],
            outputs: OUTPUTS.iter().map(|(n, u)| SignalSpec::new(*n, *u)).collect(),
            input: [0.0; 2],
            output: [0.0; OUTPUTS.len()],
        };
        s.refresh();
        s
    }

    /// The bench.
    pub fn bench(&self) -> &VirtualBench {
        &self.bench
    }

    /// The scaling.
    pub fn scale(&self) -> &LoopScale {
        &self.scale
    }

    fn refresh(&mut self) {
        let o = *self.bench.outputs();
        let k = &self.scale;
        self.output = [
            o.feedback_torque_nm / k.torque_scale,
            o.motor_speed_radps / k.speed_scale,
            self.bench.torque_request_nm(),
            o.estimated_torque_nm,
            o.feedback_torque_nm,
            self.bench.speed_reference_radps(),
            o.motor_speed_radps,
            o.load_speed_radps,
            o.load_torque_nm,
            o.friction_torque_nm,
            o.motor_dc_power_w,
            o.load_dc_power_w,
            self.bench.energy().motor_dc_j,
            self.bench.saturated_micro_steps() as f64,
        ];
    }
}

impl Slave for BenchSlave {
    fn name(&self) -> &str {
        &self.name
    }

    fn inputs(&self) -> &[SignalSpec] {
        &self.inputs
    }

    fn outputs(&self) -> &[SignalSpec] {
        &self.outputs
    }

    fn set_input(&mut self, i: usize, v: f64) {
        if let Some(x) = self.input.get_mut(i) {
            *x = v;
        }
    }

    fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SlaveError> {
        let k = self.scale;
        let fail = |e: crate::plant::PlantError| SlaveError::Model {
            slave: self.name.clone(),
            time_s: t_s,
            message: e.to_string(),
        };
        let torque = k.torque_scale * self.input[TORQUE_REQUEST];
        let speed = k.speed_scale * k.motor_radps_per_mps * self.input[VEHICLE_SPEED];
        self.bench.set_torque_request_nm(torque).map_err(fail)?;
        self.bench.set_speed_reference_radps(speed).map_err(fail)?;
        self.bench.advance(h_s).map_err(fail)?;
        self.refresh();
        Ok(())
    }

    fn output(&self, i: usize) -> f64 {
        self.output.get(i).copied().unwrap_or(f64::NAN)
    }
}
