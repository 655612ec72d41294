//! Running a bench over a profile: the plant is assembled from what the profile drives (the
//! machine's terminals, its controller's torque or current references, the load torque, or an
//! imposed speed), stepped at a fixed step with the profile's rows held, and every step recorded
//! (or every `--sample`) by the recording rule: powers as the interval's means, the rest at the
//! row's time (`docs/timeseries.md`).

use serde::Serialize;

use super::config::Bench;
use super::profile::{BenchInput, Profile};
use crate::drive::Drive;
use crate::mechanics::Shaft;
use crate::params::ParamError;
use crate::plant::{DriveMode, Initial, Plant, PlantAudit, PlantBuilder, PlantError, Solver, Store};
use crate::sim::SignalKind;
use crate::vehicle::Auxiliaries;

/// The largest default step, s (the 0.1 ms: a replay compares sample for sample).
pub const MAX_DEFAULT_STEP_S: f64 = 1e-4;

/// Options of a bench run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchOptions {
    /// Integration step, s (default: the profile's shortest row interval, at most
    /// [`MAX_DEFAULT_STEP_S`] and at most what the windings allow).
    pub step_s: Option<f64>,
    /// Recording interval, s (default: every step).
    pub sample_s: Option<f64>,
    /// The integrator.
    pub solver: Solver,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self { step_s: None, sample_s: None, solver: Solver::Rk4 }
    }
}

/// The figures of a bench run (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchSummary {
    /// `bench`.
    pub mode: &'static str,
    /// The bench's name.
    pub bench: String,
    /// The profile file.
    pub profile: String,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Integration step, s.
    pub step_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Final shaft speed, rad/s.
    pub speed_final_radps: f64,
    /// Largest |shaft speed|, rad/s.
    pub speed_peak_radps: f64,
    /// Largest |winding current| per winding, A, by the winding's name:
    /// `armature_current_peak_a` and `field_current_peak_a` (a DC machine with a field winding;
    /// a series machine's one `current_peak_a`), `d_current_peak_a` and `q_current_peak_a` (PMSM).
    /// Flattened into the summary's keys.
    #[serde(flatten)]
    pub current_peaks_a: std::collections::BTreeMap<String, f64>,
    /// Energy the supplies delivered, kWh (laboratory supplies or the controller's DC supply).
    pub electrical_input_kwh: f64,
    /// Losses by part and channel, kWh (`<part>.<channel>`).
    pub energy_kwh: std::collections::BTreeMap<String, f64>,
    /// Change of kinetic and magnetic energy, kWh.
    pub stored_delta_kwh: f64,
    /// `|Σ in − Σ losses − Σ out − Δ stored|` over the largest term.
    pub audit_residual_fraction: f64,
}

/// A bench run: the recorded columns and the summary.
#[derive(Debug, Clone)]
pub struct BenchRun {
    /// Column names (units in the names).
    pub names: Vec<String>,
    /// Units, per column.
    pub units: Vec<&'static str>,
    /// What each column's value at a row stands for (the recording rule, `docs/timeseries.md`).
    pub kinds: Vec<SignalKind>,
    /// The columns.
    pub columns: Vec<Vec<f64>>,
    /// The figures.
    pub summary: BenchSummary,
    /// The plant at the end of the run.
    pub plant: Plant,
}

/// How a profile commands the machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Command {
    /// Its terminal voltages (laboratory supplies).
    Voltages,
    /// A torque reference through its controller.
    Torque,
    /// Current references through its controller's current loops.
    Currents,
}

/// What the profile asks of the bench, checked against the machine: how it is commanded, and
/// whether the shaft speed is imposed.
fn plan(bench: &Bench, profile: &Profile) -> Result<(Command, bool), ParamError> {
    let has = |i: BenchInput| profile.column(i).is_some();
    let of_kind = |f: fn(BenchInput) -> bool| -> Vec<BenchInput> {
        profile.columns.iter().map(|(k, _)| *k).filter(|k| f(*k)).collect()
    };
    let voltages = of_kind(BenchInput::is_voltage);
    let currents = of_kind(BenchInput::is_current_ref);
    let torque = has(BenchInput::TorqueRef);
    let speed = has(BenchInput::Speed);
    let source = &profile.source;
    let commands: Vec<(&str, &str)> = [
        (voltages.first().map(|v| v.name()), "the machine's voltages"),
        (torque.then_some("torque_ref_nm"), "a torque reference"),
        (currents.first().map(|c| c.name()), "current references"),
    ]
    .into_iter()
    .filter_map(|(column, what)| column.map(|c| (c, what)))
    .collect();
    if let [(_, first), (column, second), ..] = commands.as_slice() {
        return Err(ParamError::invalid(
            *column,
            format!("{source}: give {first} or {second} through its controller, not both"),
        ));
    }
    let accepted = bench.terminals.voltage_inputs();
    let takes: Vec<&str> = accepted.iter().flatten().copied().collect();
    for v in &voltages {
        if !accepted.contains(&Some(v.name())) {
            return Err(ParamError::invalid(
                v.name(),
                format!("{source}: this machine is fed by {}", takes.join(" and ")),
            ));
        }
    }
    let Some(&(column, _)) = commands.first() else {
        return Err(ParamError::invalid(
            "time_s",
            format!(
                "{source}: no input column for the machine; give {} (its supplies), or torque_ref_nm or current references (through [motor_controller])",
                takes.join(" and ")
            ),
        ));
    };
    let command = if !voltages.is_empty() {
        Command::Voltages
    } else if torque {
        Command::Torque
    } else {
        Command::Currents
    };
    let drive = match (&bench.controlled, command) {
        (_, Command::Voltages) => None,
        (Some((d, _, _)), _) => Some(d),
        (None, _) => {
            return Err(ParamError::invalid(
                column,
                format!(
                    "{source}: a {} needs the bench file's [motor_controller] and bench.supply_voltage_v",
                    if torque { "torque reference" } else { "current reference" }
                ),
            ));
        }
    };
    if let (Command::Currents, Some(d)) = (command, drive) {
        let Some(loops) = d.current_inputs() else {
            return Err(ParamError::invalid(
                column,
                format!(
                    "{source}: 000's Alltrax duty law has no current loop to follow a current reference; command it by torque_ref_nm, or leave [motor_controller.alltrax] out"
                ),
            ));
        };
        let takes: Vec<&str> = loops.iter().flatten().map(|(n, _, _)| *n).collect();
        for c in &currents {
            if !takes.contains(&c.name()) {
                let why = match c {
                    BenchInput::ArmatureCurrentRef => {
                        "a PMSM has no armature winding: command its q-axis current (q_current_ref_a) and d-axis current (d_current_ref_a, default 0)"
                    }
                    BenchInput::FieldCurrentRef => {
                        "only a separately excited machine has a field loop of its own"
                    }
                    _ => "a DC machine has no d and q axes: command its armature_current_ref_a",
                };
                return Err(ParamError::invalid(
                    c.name(),
                    format!("{source}: {why}; this machine takes {}", takes.join(" and ")),
                ));
            }
        }
    }
    if speed && has(BenchInput::LoadTorque) {
        return Err(ParamError::invalid(
            "load_torque_nm",
            format!(
                "{source}: the shaft's speed is imposed (speed_radps); a load torque on it would change nothing"
            ),
        ));
    }
    Ok((command, speed))
}

/// The bench's plant for a profile: the machine (`motor`) on a shaft (`shaft`), or on a speed
/// source when the profile imposes the speed.
pub fn bench_plant(bench: &Bench, profile: &Profile) -> Result<Plant, PlantError> {
    let (command, speed) = plan(bench, profile)?;
    let mut b = PlantBuilder::new();
    let (drive, mode) = match (&bench.controlled, command) {
        (Some((d, v, r)), Command::Torque | Command::Currents) => {
            b = b.bus("supply", Store::Ideal { voltage_v: *v, resistance_ohm: *r }, Auxiliaries::none())?;
            (d.clone(), if command == Command::Torque { DriveMode::Torque } else { DriveMode::Current })
        }
        _ => (Drive::Terminals(Box::new(bench.terminals.clone())), DriveMode::Voltage),
    };
    let node = if speed {
        b.speed_source("shaft")?
    } else {
        b.shaft("shaft", Shaft::new("bench.load_inertia_kgm2", bench.inertia_kgm2, None)?, bench.load)?
    };
    b.drive("motor", drive, node, mode)?;
    b.build(&Initial::default())
}

/// Runs `bench` over `profile`.
pub fn run_bench(bench: &Bench, profile: &Profile, opts: &BenchOptions) -> Result<BenchRun, PlantError> {
    run_bench_observed(bench, profile, opts, &mut |_| {})
}

/// As [`run_bench`], telling `at` the simulated time of every recorded row, s (a CLI's progress,
/// or where a signal stopped it).
pub fn run_bench_observed(
    bench: &Bench,
    profile: &Profile,
    opts: &BenchOptions,
    at: &mut dyn FnMut(f64),
) -> Result<BenchRun, PlantError> {
    let mut plant = bench_plant(bench, profile)?;
    let h = match opts.step_s {
        Some(h) => crate::params::within("--step", h, 1e-8, 1.0)?,
        None => profile.min_interval_s().min(MAX_DEFAULT_STEP_S).min(plant.recommended_step_s()),
    };
    plant.set_solver(opts.solver, h)?;
    let (t0, t_end) = (profile.time_s[0], profile.time_s[profile.time_s.len() - 1]);
    let steps = ((t_end - t0) / h).round().max(1.0) as u64;
    let every = match opts.sample_s {
        Some(s) => ((crate::params::within("--sample", s, 0.0, 3600.0)? / h).round() as u64).max(1),
        None => 1,
    };
    let slots: Vec<(usize, &[f64])> = profile
        .columns
        .iter()
        .map(|(k, v)| plant.input_index(k.name()).map(|i| (i, v.as_slice())))
        .collect::<Result<_, _>>()?;
    plant.set_initial_motion(t0, 0, 0.0);
    let outputs = plant.outputs().to_vec();
    let names: Vec<String> = outputs.iter().map(|o| o.column.clone()).collect();
    let units: Vec<&'static str> = outputs.iter().map(|o| o.unit).collect();
    let kinds: Vec<SignalKind> = outputs.iter().map(|o| o.kind).collect();
    let rows = (steps / every + 2) as usize;
    let mut columns = vec![Vec::with_capacity(rows); names.len()];
    let mut row = vec![0.0; names.len()];
    let mut cursor = 0;
    let apply = |plant: &mut Plant, t: f64, cursor: &mut usize| -> Result<(), PlantError> {
        let r = profile.row_at(t, cursor);
        for (slot, col) in &slots {
            plant.set_input_at(*slot, col[r])?;
        }
        Ok(())
    };
    apply(&mut plant, t0, &mut cursor)?;
    // Rows by the recording rule: states and flows at the row's time, powers as the means since
    // the previous row (`Plant::write_row`).
    let mut mark = plant.row_mark();
    let mut record = |plant: &Plant, row: &mut Vec<f64>, columns: &mut Vec<Vec<f64>>| {
        plant.write_row(&mut mark, row);
        for (c, v) in columns.iter_mut().zip(row.iter()) {
            c.push(*v);
        }
    };
    record(&plant, &mut row, &mut columns);
    let (mut peak_w, mut peak_i) = (0.0f64, [0.0f64; 2]);
    for k in 0..steps {
        let now = t0 + k as f64 * h;
        let next = if k + 1 == steps { t_end } else { t0 + (k + 1) as f64 * h };
        apply(&mut plant, now, &mut cursor)?;
        plant.step(next - now)?;
        let i = plant.drive_currents_a(0);
        peak_i = [peak_i[0].max(i[0].abs()), peak_i[1].max(i[1].abs())];
        peak_w = peak_w.max(plant.node_speed(0).abs());
        if (k + 1) % every == 0 || k + 1 == steps {
            record(&plant, &mut row, &mut columns);
            at(next);
        }
    }
    let audit: PlantAudit = plant.audit();
    let kwh = |j: f64| j / crate::units::J_PER_KWH;
    let ledger = plant.ledger();
    let summary = BenchSummary {
        mode: "bench",
        bench: bench.name.clone(),
        profile: profile.source.clone(),
        duration_s: t_end - t0,
        step_s: h,
        steps,
        speed_final_radps: plant.node_speed(0),
        speed_peak_radps: peak_w,
        current_peaks_a: plant
            .drive(0)
            .winding_names()
            .0
            .iter()
            .zip(peak_i)
            .filter_map(|(name, peak)| name.map(|n| (format!("{}_peak_a", n.trim_end_matches("_a")), peak)))
            .collect(),
        electrical_input_kwh: kwh(audit.input_j),
        energy_kwh: ledger
            .iter()
            .filter(|e| e.channel.role() != crate::plant::Role::Memo)
            .map(|e| (format!("{}.{}", e.part, e.channel.name()), kwh(e.energy_j)))
            .collect(),
        stored_delta_kwh: kwh(audit.stored_delta_j),
        audit_residual_fraction: audit.residual_fraction,
    };
    Ok(BenchRun { names, units, kinds, columns, summary, plant })
}
