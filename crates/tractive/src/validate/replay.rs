//! Replaying measured inputs through a model, and comparing every measured output with the
//! simulated one on the measured time base (issue 10, item 4).
//!
//! - **A machine on a bench** ([`Model::Machine`], a bench file: `[motor]` with its inertia and
//!   friction, `[bench]` with the load inertia and law, optionally `[motor_controller]`): the
//!   measured columns that are bench inputs — `armature_voltage_v`, `field_voltage_v`,
//!   `voltage_v`, `d_voltage_v`, `q_voltage_v`, `load_torque_nm`, `torque_ref_nm`, the current
//!   references (`docs/bench-file.md`) — drive the bench plant (`crate::bench`), each sample held
//!   until the next (zero-order hold, as a data logger's samples); every other column
//!   (`armature_current_a`, `field_current_a`, `speed_radps`, `torque_nm`, …, the names `tractive
//!   bench` writes) is an output to compare. The speed is always an output here (a dynamometer's
//!   imposed speed is not replayed).
//! - **A vehicle** ([`Model::Vehicle`]): with `throttle` (and optionally `brake`) the pedals are
//!   replayed through the dynamic mode's open-loop driver (`control/driver/open_loop.rs`, linear
//!   between samples); without them the driver follows the measured `speed_mps` as its cycle.
//!   Outputs by the run's column names (`speed_mps`, `battery_voltage_v`, `battery_current_a`,
//!   `soc`, `motor_torque_nm`, …); a DC machine's `armature_current_a` and `field_current_a`, a
//!   bench-style `torque_nm` and `speed_radps` are matched to the run's `winding_current_1_a`,
//!   `winding_current_2_a`, `motor_torque_nm` and `motor_speed_radps`.
//! - **A vehicle on a roller rig** ([`Model::Rig`]): the driver follows the measured `speed_mps`
//!   on the rig (`crate::rig::simulate`); the rig's columns are the outputs.
//!
//! The simulation records every step (bench) or every measured interval (vehicle, at a step that
//! divides the shortest measured interval and is no longer than the drive's windings allow); its
//! columns are interpolated linearly onto the measured times ([`super::resample`]).

use std::path::Path;

use super::measured::Measured;
use super::{ValidateError, Validation};
use crate::bench::{Bench, BenchInput, BenchOptions, Profile, run_bench};
use crate::control::DriverConfig;
use crate::control::driver::OpenLoopConfig;
use crate::cycle::DriveCycle;
use crate::rig::Rig;
use crate::rig::simulate::{SimulateOptions, simulate};
use crate::sim::{Dynamic, RunOptions, run_dynamic};
use crate::vehicle::Vehicle;

/// The model a measurement is replayed through.
#[derive(Debug, Clone)]
pub enum Model {
    /// A machine on a test bench.
    Machine(Box<Bench>),
    /// A vehicle on the road (dynamic mode).
    Vehicle(Box<Vehicle>),
    /// A vehicle on a roller rig (`crate::rig::simulate`): the driver follows the measured
    /// `speed_mps`; the rig's columns (`rig_speed_mps`, `measured_speed_mps`, `current_a`,
    /// `force_applied_n`, `motor_torque_rig_nm`, …) are the outputs.
    Rig(Box<Vehicle>, Box<Rig>),
}

/// Replays `measured` through `model` and compares its outputs.
pub fn replay(model: &Model, measured: &Measured) -> Result<Validation, ValidateError> {
    match model {
        Model::Machine(b) => replay_machine(b, measured),
        Model::Vehicle(v) => replay_vehicle(v, measured),
        Model::Rig(v, r) => replay_rig(v, r, measured),
    }
}

/// The measured columns that are outputs, each with the simulated column it is compared with;
/// an error for a column the model neither takes nor writes, and when there is none.
fn match_outputs(
    measured: &Measured,
    inputs: &[String],
    simulated: &[String],
    alias: impl Fn(&str) -> Option<&'static str>,
) -> Result<Vec<(String, String)>, ValidateError> {
    let mut out = Vec::new();
    for (name, _) in &measured.columns {
        if inputs.contains(name) {
            continue;
        }
        let sim = if simulated.contains(name) {
            name.clone()
        } else if let Some(a) = alias(name).filter(|a| simulated.iter().any(|s| s == a)) {
            a.to_owned()
        } else {
            return Err(ValidateError::input(
                &measured.source,
                None,
                Some(name),
                format!(
                    "missing column: the model takes no such input and writes no such output; inputs: {}; outputs: {}",
                    if inputs.is_empty() { "none given".into() } else { inputs.join(", ") },
                    simulated.join(", ")
                ),
            ));
        };
        out.push((name.clone(), sim));
    }
    if out.is_empty() {
        return Err(ValidateError::input(
            &measured.source,
            None,
            None,
            format!("missing column: no measured output to compare; give one of: {}", simulated.join(", ")),
        ));
    }
    Ok(out)
}

fn replay_machine(bench: &Bench, measured: &Measured) -> Result<Validation, ValidateError> {
    let mut columns = Vec::new();
    let mut inputs = Vec::new();
    for (name, v) in &measured.columns {
        if let Some((_, k)) = BenchInput::ALL.iter().find(|(n, k)| n == name && *k != BenchInput::Speed) {
            columns.push((*k, v.clone()));
            inputs.push(name.clone());
        }
    }
    let profile = Profile { source: measured.source.clone(), time_s: measured.time_s.clone(), columns };
    let run = run_bench(bench, &profile, &BenchOptions::default())
        .map_err(|e| ValidateError::Model(e.to_string()))?;
    let t = run.names.iter().position(|n| n == "time_s").expect("a bench records time_s");
    let outputs = match_outputs(measured, &inputs, &run.names, |_| None)?;
    Validation::compare("machine", bench.name.clone(), measured, inputs, &outputs, &run.columns[t], &|n| {
        run.names.iter().position(|c| c == n).map(|i| run.columns[i].clone())
    })
}

/// A bench-style name for the run's column.
fn vehicle_alias(name: &str) -> Option<&'static str> {
    Some(match name {
        "armature_current_a" | "current_a" | "d_current_a" => "winding_current_1_a",
        "field_current_a" | "q_current_a" => "winding_current_2_a",
        "torque_nm" => "motor_torque_nm",
        "speed_radps" => "motor_speed_radps",
        _ => return None,
    })
}

fn replay_vehicle(vehicle: &Vehicle, measured: &Measured) -> Result<Validation, ValidateError> {
    let pedals = measured.column("throttle").is_some();
    if measured.column("brake").is_some() && !pedals {
        return Err(ValidateError::input(
            &measured.source,
            None,
            Some("brake"),
            "missing column `throttle`: the pedals are replayed together",
        ));
    }
    let speed = measured.column("speed_mps");
    if !pedals && speed.is_none() {
        return Err(ValidateError::input(
            &measured.source,
            None,
            None,
            "missing column: a vehicle replay needs `throttle` (and `brake`: the pedals replayed open-loop) or `speed_mps` (the trace the driver follows)",
        ));
    }
    let t0 = measured.time_s[0];
    let time: Vec<f64> = measured.time_s.iter().map(|t| t - t0).collect();
    let trace = match speed {
        Some(v) => v.iter().map(|x| x.max(0.0)).collect(),
        None => vec![0.0; time.len()],
    };
    let cycle = DriveCycle::flat(format!("measured {}", measured.source), time.clone(), trace)
        .map_err(|e| ValidateError::input(&measured.source, None, Some("speed_mps"), e.to_string()))?;
    let mut inputs = Vec::new();
    let vehicle = if pedals {
        inputs.push("throttle".to_owned());
        if measured.column("brake").is_some() {
            inputs.push("brake".to_owned());
        }
        let mut c = vehicle.config.clone();
        let file = std::path::absolute(Path::new(&measured.source))
            .map_err(|e| ValidateError::input(&measured.source, None, None, e.to_string()))?;
        if !file.exists() {
            return Err(ValidateError::input(
                &measured.source,
                None,
                None,
                "the pedals are replayed from the file: it must exist on disk",
            ));
        }
        c.driver = Some(DriverConfig::OpenLoop(OpenLoopConfig { file }));
        Vehicle::from_config(&c, vehicle.base_dir.as_deref())
            .map_err(|e| ValidateError::Model(e.to_string()))?
    } else {
        inputs.push("speed_mps".to_owned());
        vehicle.clone()
    };
    // A step that divides the measured interval, so the recorded rows fall on the measured times.
    let model = |e: &dyn std::fmt::Display| ValidateError::Model(e.to_string());
    let parts = vehicle.dynamic_parts().map_err(|e| model(&e))?;
    let allowed = Dynamic::new(vehicle.clone(), parts, None).map_err(|e| model(&e))?.recommended_dt_s();
    let interval = measured.sample_interval_s();
    let dt = interval / (interval / allowed).ceil();
    let opts = RunOptions { record: true, sample_s: Some(interval), dt_s: Some(dt), ..RunOptions::default() };
    let out = run_dynamic(&vehicle, &cycle, &opts).map_err(|e| ValidateError::Model(e.to_string()))?;
    let series = out.series.expect("recorded");
    let names: Vec<String> = series.columns().map(|(s, _)| s.name.to_owned()).collect();
    // The driver's trace is an input only when it drives; the achieved speed is compared always.
    let as_inputs: Vec<String> = inputs.iter().filter(|n| *n != "speed_mps").cloned().collect();
    let outputs = match_outputs(measured, &as_inputs, &names, vehicle_alias)?;
    let sim_time: Vec<f64> = series.column("time_s").expect("time_s").iter().map(|t| t + t0).collect();
    Validation::compare("vehicle", vehicle.name.clone(), measured, inputs, &outputs, &sim_time, &|n| {
        series.column(n).map(<[f64]>::to_vec)
    })
}

fn replay_rig(vehicle: &Vehicle, rig: &Rig, measured: &Measured) -> Result<Validation, ValidateError> {
    let speed = measured.column("speed_mps").ok_or_else(|| {
        ValidateError::input(
            &measured.source,
            None,
            None,
            "missing column `speed_mps`: the trace the driver follows on the rig",
        )
    })?;
    let t0 = measured.time_s[0];
    // The rig records at the start of each step (`rig::simulate`): the trace is held one sampling
    // interval past the last sample, so that sample is simulated too.
    let mut time: Vec<f64> = measured.time_s.iter().map(|t| t - t0).collect();
    let mut trace: Vec<f64> = speed.iter().map(|v| v.max(0.0)).collect();
    time.push(time[time.len() - 1] + measured.sample_interval_s());
    trace.push(trace[trace.len() - 1]);
    let cycle = DriveCycle::flat(format!("measured {}", measured.source), time, trace)
        .map_err(|e| ValidateError::input(&measured.source, None, Some("speed_mps"), e.to_string()))?;
    let o = SimulateOptions { causes: false, record: true, ..SimulateOptions::default() };
    let sim = simulate(vehicle, rig, &cycle, &o).map_err(|e| ValidateError::Model(e.to_string()))?;
    let names: Vec<String> = sim.names.iter().map(|n| (*n).to_owned()).collect();
    let inputs = vec!["speed_mps".to_owned()];
    let outputs = match_outputs(measured, &inputs, &names, |_| None)?;
    let t = names.iter().position(|n| n == "time_s").expect("the rig records time_s");
    let sim_time: Vec<f64> = sim.columns[t].iter().map(|x| x + t0).collect();
    Validation::compare(
        "rig",
        format!("{} on {}", vehicle.name, rig.name),
        measured,
        inputs,
        &outputs,
        &sim_time,
        &|n| names.iter().position(|c| c == n).map(|i| sim.columns[i].clone()),
    )
}
