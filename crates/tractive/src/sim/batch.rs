//! Many quasi-static runs of one drive cycle: a batch of vehicles (a sweep's part, an optimiser's
//! population), each its own [`QuasiStatic`], run on all cores by rayon over chunks of
//! [`LANES`] vehicles, each chunk stepped side by side through the cycle.
//!
//! Why side by side: one vehicle's step is a chain of dependent divisions, square roots and table
//! look-ups, and its next step waits for its speed and SOC; the steps of different vehicles do not
//! wait for each other, so stepping [`LANES`] of them through sample `k` together gives the core
//! independent work to overlap. Each vehicle's arithmetic is exactly that of its own run, so a
//! batch's summaries equal [`super::run_quasi_static`]'s bit for bit (tested in
//! `tests/batch.rs`). Nothing is allocated per step; a chunk's simulations are built once. Each
//! step is [`QuasiStatic::advance_unrecorded`]: the lean kernel where nothing binds (`fast_step.rs`).

use rayon::prelude::*;

use super::quasi_static::QuasiStatic;
use super::range::estimate_range;
use super::{RunOptions, Summary};
use crate::cycle::DriveCycle;
use crate::params::ParamError;
use crate::vehicle::Vehicle;

/// Vehicles stepped side by side in one chunk (one rayon task).
pub const LANES: usize = 4;

/// Runs every simulation in `sims` over `cycle` from its current state, as [`QuasiStatic::run`]
/// would with no recorder, the simulations' steps interleaved sample by sample.
pub fn run_side_by_side(sims: &mut [QuasiStatic], cycle: &DriveCycle) {
    let t = cycle.time_s();
    let v = cycle.speed_mps();
    let g = cycle.grade_rad();
    for sim in sims.iter_mut() {
        if sim.state().stats.duration_s == 0.0 {
            sim.reset_motion(t[0], v[0]);
        }
    }
    let mut running = sims.iter().filter(|s| !s.state().stats.battery_stopped()).count();
    for k in 0..t.len() - 1 {
        if running == 0 {
            break;
        }
        let (v1, grade, dt) = (v[k + 1], 0.5 * (g[k] + g[k + 1]), t[k + 1] - t[k]);
        for sim in sims.iter_mut().filter(|s| !s.state().stats.battery_stopped()) {
            sim.advance_unrecorded(v1, grade, dt);
            if sim.state().stats.battery_stopped() {
                running -= 1;
            }
        }
    }
}

/// A batch of quasi-static simulations of one cycle, built once and run as often as wanted
/// (each run from the initial state).
#[derive(Debug, Clone)]
pub struct QuasiStaticBatch {
    sims: Vec<QuasiStatic>,
    soc0: Option<f64>,
}

impl QuasiStaticBatch {
    /// One simulation per vehicle, each at SOC `soc0` (default: its file's); the first vehicle
    /// that cannot start at it is the error.
    pub fn new(vehicles: Vec<Vehicle>, soc0: Option<f64>) -> Result<Self, ParamError> {
        let sims = vehicles.into_iter().map(|v| QuasiStatic::new(v, soc0)).collect::<Result<_, _>>()?;
        Ok(Self { sims, soc0 })
    }

    /// Runs every vehicle over `cycle` from its initial state, on all cores (the current rayon
    /// pool).
    pub fn run(&mut self, cycle: &DriveCycle) {
        let soc0 = self.soc0;
        self.sims.par_chunks_mut(LANES).for_each(|chunk| {
            for sim in chunk.iter_mut() {
                // Each started at `soc0` in `new`, so it can again.
                sim.reset(soc0).expect("the SOC was valid when the batch was built");
            }
            run_side_by_side(chunk, cycle);
        });
    }

    /// The simulations, in the order of the vehicles.
    pub fn sims(&self) -> &[QuasiStatic] {
        &self.sims
    }

    /// Each vehicle's summary of its last run over `cycle` (no range estimate).
    pub fn summaries(&self, cycle: &DriveCycle) -> Vec<Summary> {
        self.sims.par_iter().map(|s| Summary::new(s, cycle, None)).collect()
    }
}

/// The summaries of `vehicles` on `cycle`, in order, each as [`super::run_quasi_static`] gives
/// it with `opts` (its `record` ignored: a batch keeps no time series), on all cores.
pub fn run_quasi_static_batch(
    vehicles: Vec<Vehicle>,
    cycle: &DriveCycle,
    opts: &RunOptions,
) -> Vec<Result<Summary, ParamError>> {
    let chunks: Vec<Vec<Result<Summary, ParamError>>> = vehicles
        .into_par_iter()
        .chunks(LANES)
        .map(|chunk| {
            let built: Vec<Result<QuasiStatic, ParamError>> =
                chunk.into_iter().map(|v| QuasiStatic::new(v, opts.soc0)).collect();
            let fresh: Vec<&QuasiStatic> = built.iter().filter_map(|s| s.as_ref().ok()).collect();
            let mut sims: Vec<QuasiStatic> = fresh.iter().map(|s| (*s).clone()).collect();
            run_side_by_side(&mut sims, cycle);
            let mut runs = sims.iter().zip(fresh);
            built
                .iter()
                .map(|b| match b {
                    Err(e) => Err(e.clone()),
                    Ok(_) => {
                        let (sim, fresh) = runs.next().expect("one run per simulation built");
                        let range = opts.range.then(|| estimate_range(fresh, cycle));
                        Ok(Summary::new(sim, cycle, range))
                    }
                })
                .collect()
        })
        .collect();
    chunks.into_iter().flatten().collect()
}
