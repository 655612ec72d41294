//! The models an FMU steps, built from the file's text at the end of initialisation:
//! - a vehicle on the road ([`tractive::sim::Dynamic`]: the plant with the VCU, and the driver or
//!   given pedals), recorded by the library's own [`tractive::sim::SIGNALS`] and
//!   [`tractive::sim::DYNAMIC_SIGNALS`];
//! - a machine on a bench (the library's bench plant, [`tractive::bench::run::bench_plant`]) fed
//!   by its terminal voltages with a load torque, recorded by the plant's outputs.
//!
//! `doStep(t, H)` takes `n = ⌈H / max_step⌉` equal micro-steps `h = H/n` (the FMU is free in its
//! communication step; the physics never steps longer than `max_step`). The micro-steps lie on one
//! grid, [`Grid`]: step `K` runs from `t₀ + K·h` to `t₀ + (K+1)·h`, the times `tractive run`
//! steps at (`t₀ + k·dt`), so a run at `--dt h` and the FMU take the same steps at the same times
//! to the last bit. A communication step that is a whole number of the grid's steps (within 1e-9:
//! an importer's `t_{m+1} − t_m` varies in its last bits) continues the grid; any other starts a
//! new one at the model's time. An input holds its value
//! over the step, or follows `u + u̇·(τ − t)` when the importer gave its derivative (FMI 2's
//! `fmi2SetRealInputDerivatives`, `canInterpolateInputs`). The outputs after a step follow the
//! recording rule (`docs/timeseries.md`) with the communication points as rows: states and flows
//! at the step's end, powers as the means over the communication step.

use std::path::Path;

use tractive::bench::run::bench_plant;
use tractive::bench::{Bench, BenchInput, Profile};
use tractive::control::DriverOutput;
use tractive::plant::{Plant, RowMark, Solver};
use tractive::sim::dynamic::{DynamicParts, default_driver_config};
use tractive::sim::state_bytes::{Reader, Visit, Visitor, Writer};
use tractive::sim::{DYNAMIC_SIGNALS, Dynamic, SIGNALS, Signal};
use tractive::vehicle::Vehicle;

use crate::spec::{DriverKind, Source};

/// A recorded signal: name, unit, description.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalInfo {
    /// Column name (unit in the name).
    pub name: String,
    /// Unit.
    pub unit: &'static str,
    /// What it is.
    pub description: String,
}

/// An input: name, unit, description, range.
#[derive(Debug, Clone, PartialEq)]
pub struct InputInfo {
    /// Name.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// What it is.
    pub description: String,
    /// Allowed range, if bounded.
    pub range: Option<(f64, f64)>,
}

/// A model ready to step.
#[derive(Debug, Clone)]
pub enum Model {
    /// A vehicle on the road.
    Vehicle(Box<VehicleModel>),
    /// A machine on a bench.
    Bench(Box<BenchModel>),
}

/// The vehicle on the road with its VCU, and its driver or given pedals.
#[derive(Debug, Clone)]
pub struct VehicleModel {
    sim: Dynamic,
    grid: Grid,
    driver: DriverKind,
    signals: Vec<&'static Signal>,
    out: Vec<f64>,
}

/// The machine on its bench.
#[derive(Debug, Clone)]
pub struct BenchModel {
    plant: Plant,
    grid: Grid,
    mark: RowMark,
    inputs: Vec<&'static str>,
    slots: Vec<usize>,
    out: Vec<f64>,
}

/// The number of micro-steps of at most `max_step_s` in a communication step `h_s` (a ratio
/// within 1e-9 of a whole number is that number).
pub fn micro_steps(h_s: f64, max_step_s: f64) -> u64 {
    let q = h_s / max_step_s;
    let n = if (q - q.round()).abs() <= 1e-9 * q.max(1.0) { q.round() } else { q.ceil() };
    n.max(1.0) as u64
}

/// The micro-step grid: step `k` runs from `t0_s + k·h_s` to `t0_s + (k+1)·h_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Where the grid starts, s.
    pub t0_s: f64,
    /// Its step, s (0 before the first communication step).
    pub h_s: f64,
    /// Steps taken on it.
    pub k: u64,
}

impl Grid {
    /// A grid at `t0_s` whose step the first communication step will choose.
    pub fn at(t0_s: f64) -> Self {
        Self { t0_s, h_s: 0.0, k: 0 }
    }

    /// The time after `j` more steps, s.
    pub fn time_s(&self, j: u64) -> f64 {
        self.t0_s + (self.k + j) as f64 * self.h_s
    }

    /// The number of micro-steps of a communication step of `h_s`: as many grid steps as fit
    /// when that is a whole number (within 1e-9), else the grid starts anew at its present time
    /// with `n = ⌈h_s / max_step_s⌉` steps of `h_s / n`.
    pub fn plan(&mut self, h_s: f64, max_step_s: f64) -> u64 {
        if self.h_s > 0.0 {
            let q = h_s / self.h_s;
            let n = q.round();
            if n >= 1.0 && (q - n).abs() <= 1e-9 * n {
                return n as u64;
            }
        }
        let n = micro_steps(h_s, max_step_s);
        *self = Self { t0_s: self.time_s(0), h_s: h_s / n as f64, k: 0 };
        n
    }
}

impl Model {
    /// Builds the model from the file's text (`base_dir` resolves relative paths in it); errors
    /// call the file "the vehicle file" or "the bench file".
    pub fn build(source: Source, text: &str, base_dir: Option<&Path>) -> Result<Self, String> {
        Self::build_named(source, text, base_dir, None)
    }

    /// [`Model::build`], its errors naming the file `name` (the path a user gave) if given.
    pub fn build_named(
        source: Source,
        text: &str,
        base_dir: Option<&Path>,
        name: Option<&str>,
    ) -> Result<Self, String> {
        match source {
            Source::Vehicle { driver } => {
                let vehicle = Vehicle::from_toml_str(text, name.unwrap_or("the vehicle file"), base_dir)
                    .map_err(|e| e.to_string())?;
                let parts = match driver {
                    DriverKind::Builtin => {
                        if let Some(tractive::control::DriverConfig::OpenLoop(_)) = &vehicle.config.driver {
                            return Err("the file's [driver] replays pedals from a file (model = \"open_loop\"); build the FMU with --driver open-loop, whose inputs are the pedals".into());
                        }
                        vehicle.dynamic_parts()
                    }
                    // The pedals come from the inputs: the driver is never asked.
                    DriverKind::OpenLoop => DynamicParts::new(
                        &vehicle,
                        Some(&default_driver_config(&vehicle)),
                        vehicle.config.vcu.as_ref(),
                        base_dir,
                    ),
                }
                .map_err(|e| e.to_string())?;
                let sim = Dynamic::new(vehicle, parts, None).map_err(|e| e.to_string())?;
                let signals: Vec<&'static Signal> = SIGNALS.iter().chain(DYNAMIC_SIGNALS).collect();
                let out = vec![0.0; signals.len()];
                Ok(Self::Vehicle(Box::new(VehicleModel { sim, grid: Grid::at(0.0), driver, signals, out })))
            }
            Source::Bench => {
                let bench = Bench::from_toml_str(text, name.unwrap_or("the bench file"), base_dir)
                    .map_err(|e| e.to_string())?;
                let mut inputs: Vec<&'static str> =
                    bench.terminals.voltage_inputs().into_iter().flatten().collect();
                inputs.push("load_torque_nm");
                let columns = inputs
                    .iter()
                    .map(|n| {
                        let k = BenchInput::ALL.iter().find(|(name, _)| name == n).map(|(_, k)| *k);
                        k.map(|k| (k, vec![0.0, 0.0])).ok_or_else(|| format!("no bench input `{n}`"))
                    })
                    .collect::<Result<Vec<_>, String>>()?;
                let profile = Profile { source: "the FMU's inputs".into(), time_s: vec![0.0, 1.0], columns };
                let plant = bench_plant(&bench, &profile).map_err(|e| e.to_string())?;
                let slots = inputs
                    .iter()
                    .map(|n| plant.input_index(n))
                    .collect::<Result<_, _>>()
                    .map_err(|e| e.to_string())?;
                let mark = plant.row_mark();
                let out = vec![0.0; plant.outputs().len()];
                Ok(Self::Bench(Box::new(BenchModel { plant, grid: Grid::at(0.0), mark, inputs, slots, out })))
            }
        }
    }

    /// Every recorded signal, in the model's order.
    pub fn signals(&self) -> Vec<SignalInfo> {
        match self {
            Self::Vehicle(v) => v
                .signals
                .iter()
                .map(|s| SignalInfo { name: s.name.into(), unit: s.unit, description: s.description.into() })
                .collect(),
            Self::Bench(b) => b
                .plant
                .outputs()
                .iter()
                .map(|o| SignalInfo {
                    name: o.column.clone(),
                    unit: o.unit,
                    description: format!("{} ({})", o.column, o.kind.name()),
                })
                .collect(),
        }
    }

    /// Whether a signal is left out of the outputs: the open-loop vehicle follows no reference.
    pub fn hides(&self, name: &str) -> bool {
        matches!(self, Self::Vehicle(v) if v.driver == DriverKind::OpenLoop && name == "speed_ref_mps")
    }

    /// The inputs, in order.
    pub fn inputs(&self) -> Vec<InputInfo> {
        let grade = InputInfo {
            name: "grade_rad",
            unit: "rad",
            description: "road grade, uphill positive".into(),
            range: Some((-0.8, 0.8)),
        };
        match self {
            Self::Vehicle(v) => match v.driver {
                DriverKind::Builtin => vec![
                    InputInfo {
                        name: "speed_ref_mps",
                        unit: "m/s",
                        description: "the speed the driver follows (the drive cycle's speed now)".into(),
                        range: Some((0.0, 200.0)),
                    },
                    InputInfo {
                        name: "speed_ref_preview_mps",
                        unit: "m/s",
                        description: format!(
                            "the reference {} s ahead, for the driver's anticipation (give speed_ref_mps itself for none)",
                            v.sim.preview_s()
                        ),
                        range: Some((0.0, 200.0)),
                    },
                    grade,
                ],
                DriverKind::OpenLoop => vec![
                    InputInfo {
                        name: "throttle",
                        unit: "1",
                        description: "throttle pedal, 0 to 1".into(),
                        range: Some((0.0, 1.0)),
                    },
                    InputInfo {
                        name: "brake",
                        unit: "1",
                        description: "brake pedal, 0 to 1".into(),
                        range: Some((0.0, 1.0)),
                    },
                    grade,
                ],
            },
            Self::Bench(b) => b
                .inputs
                .iter()
                .map(|n| InputInfo {
                    name: n,
                    unit: if *n == "load_torque_nm" { "N*m" } else { "V" },
                    description: if *n == "load_torque_nm" {
                        "load torque on the shaft, opposing positive speed".into()
                    } else {
                        format!("the machine's {}", n.trim_end_matches("_v").replace('_', " "))
                    },
                    range: None,
                })
                .collect(),
        }
    }

    /// The largest internal step the model's fastest states allow (the default `max_step`), s.
    pub fn recommended_step_s(&self) -> f64 {
        match self {
            Self::Vehicle(v) => v.sim.recommended_dt_s(),
            Self::Bench(b) => b.plant.recommended_step_s().min(tractive::bench::run::MAX_DEFAULT_STEP_S),
        }
    }

    /// Starts at `t0_s` with the inputs `u` (in [`Self::inputs`] order) and the integrator's
    /// step bound `max_step_s`; the outputs are then the initial row.
    pub fn start(&mut self, t0_s: f64, u: &[f64], max_step_s: f64) -> Result<(), String> {
        match self {
            Self::Vehicle(v) => {
                v.sim.set_solver(Solver::Rk4, max_step_s).map_err(|e| e.to_string())?;
                let (v0, grade) = match v.driver {
                    DriverKind::Builtin => (u[0], u[2]),
                    DriverKind::OpenLoop => (0.0, u[2]),
                };
                v.sim.reset_motion(t0_s, v0);
                v.grid = Grid::at(t0_s);
                let r = v.sim.initial_record(v0, grade);
                for (o, s) in v.out.iter_mut().zip(&v.signals) {
                    *o = s.value(&r);
                }
            }
            Self::Bench(b) => {
                b.plant.set_solver(Solver::Rk4, max_step_s).map_err(|e| e.to_string())?;
                b.plant.set_initial_motion(t0_s, 0, 0.0);
                b.grid = Grid::at(t0_s);
                for (slot, x) in b.slots.iter().zip(u) {
                    b.plant.set_input_at(*slot, *x).map_err(|e| e.to_string())?;
                }
                b.mark = b.plant.row_mark();
                b.plant.write_row(&mut b.mark, &mut b.out);
            }
        }
        Ok(())
    }

    /// One communication step from `t_s` over `h_s` with inputs `u` and their derivatives `du`,
    /// in micro-steps of at most `max_step_s`.
    pub fn do_step(
        &mut self,
        t_s: f64,
        h_s: f64,
        u: &[f64],
        du: &[f64],
        max_step_s: f64,
    ) -> Result<(), String> {
        let at = |k: usize, tau: f64| u[k] + du[k] * (tau - t_s);
        match self {
            Self::Vehicle(v) => {
                let n = v.grid.plan(h_s, max_step_s);
                for j in 0..n {
                    let (tj, tk) = (v.grid.time_s(j), v.grid.time_s(j + 1));
                    let step = match v.driver {
                        DriverKind::Builtin => {
                            v.sim.advance_unrecorded(at(0, tj), at(1, tj), at(0, tk), at(2, tj), tk - tj)
                        }
                        DriverKind::OpenLoop => {
                            v.sim.set_pedals(Some(DriverOutput {
                                throttle: at(0, tj).clamp(0.0, 1.0),
                                brake: at(1, tj).clamp(0.0, 1.0),
                            }));
                            v.sim.advance_unrecorded(0.0, 0.0, 0.0, at(2, tj), tk - tj)
                        }
                    };
                    step.map_err(|e| format!("at t = {tj} s: {e}"))?;
                }
                v.grid.k += n;
                let r = v.sim.record();
                for (o, s) in v.out.iter_mut().zip(&v.signals) {
                    *o = s.value(r);
                }
            }
            Self::Bench(b) => {
                let n = b.grid.plan(h_s, max_step_s);
                for j in 0..n {
                    let (tj, tk) = (b.grid.time_s(j), b.grid.time_s(j + 1));
                    for (k, slot) in b.slots.iter().enumerate() {
                        b.plant.set_input_at(*slot, at(k, tj)).map_err(|e| e.to_string())?;
                    }
                    b.plant.step(tk - tj).map_err(|e| format!("at t = {tj} s: {e}"))?;
                }
                b.grid.k += n;
                b.plant.write_row(&mut b.mark, &mut b.out);
            }
        }
        Ok(())
    }

    /// The model's state as words (the grid, the outputs, a bench's row mark) followed by the
    /// library's state bytes (`tractive::sim::state_bytes`).
    pub fn save_state(&self) -> Result<(Vec<f64>, Vec<u8>), String> {
        let bytes = match self {
            Self::Vehicle(v) => v.sim.save_state(),
            Self::Bench(b) => b.plant.save_state(),
        }
        .map_err(|e| e.to_string())?;
        let mut w = Writer::default();
        self.clone().visit_own(&mut w);
        Ok((w.0, bytes))
    }

    /// Restores what [`Self::save_state`] gave into a model built from the same file and
    /// parameters; on an error the model is as it was.
    pub fn restore_state(&mut self, words: &[f64], bytes: &[u8]) -> Result<(), String> {
        let mut copy = self.clone();
        let mut r = Reader::new(words);
        copy.visit_own(&mut r);
        r.check_consumed().map_err(|e| e.to_string())?;
        match &mut copy {
            Self::Vehicle(v) => v.sim.restore_state(bytes),
            Self::Bench(b) => b.plant.restore_state(bytes),
        }
        .map_err(|e| e.to_string())?;
        *self = copy;
        Ok(())
    }

    fn visit_own(&mut self, v: &mut dyn Visitor) {
        let (grid, out) = match self {
            Self::Vehicle(m) => (&mut m.grid, &mut m.out),
            Self::Bench(b) => {
                b.mark.visit(v);
                (&mut b.grid, &mut b.out)
            }
        };
        grid.t0_s.visit(v);
        grid.h_s.visit(v);
        grid.k.visit(v);
        for x in out.iter_mut() {
            x.visit(v);
        }
    }

    /// The recorded signals' values at the last communication point, in [`Self::signals`] order.
    pub fn outputs(&self) -> &[f64] {
        match self {
            Self::Vehicle(v) => &v.out,
            Self::Bench(b) => &b.out,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Grid, micro_steps};

    #[test]
    fn the_grid_continues_over_an_importers_steps_and_restarts_on_another() {
        // FMPy's steps are `(m+1)·0.1 − m·0.1`, which vary in their last bits.
        let mut g = Grid::at(0.0);
        let mut t = Vec::new();
        for m in 0..30u32 {
            let h = f64::from(m + 1) * 0.1 - f64::from(m) * 0.1;
            let n = g.plan(h, 3e-4);
            assert_eq!(n, 334, "step {m}: {h:e}");
            t.push(g.time_s(0));
            g.k += n;
        }
        // The times `tractive run` steps at: k·dt, dt = 0.1/334.
        let dt = 0.1 / 334.0;
        for (m, x) in t.iter().enumerate() {
            assert_eq!(x.to_bits(), ((m * 334) as f64 * dt).to_bits());
        }
        // A step that is not a whole number of the grid's steps starts a new grid where it is.
        let here = g.time_s(0);
        assert_eq!(g.plan(0.025, 3e-4), 84);
        assert_eq!((g.t0_s, g.k, g.h_s), (here, 0, 0.025 / 84.0));
        // Two grid steps continue it.
        assert_eq!(g.plan(2.0 * 0.025 / 84.0, 3e-4), 2);
    }

    #[test]
    fn micro_steps_never_exceed_the_bound() {
        assert_eq!(micro_steps(0.1, 1e-4), 1000);
        assert_eq!(micro_steps(0.1, 3e-4), 334);
        assert_eq!(micro_steps(1e-5, 1e-4), 1);
        assert!(0.1 / micro_steps(0.1, 3e-4) as f64 <= 3e-4);
    }
}
