//! Design optimisation: the values of chosen vehicle-file keys that minimise energy use (Wh/km on
//! a cycle) or a linear cost, subject to the file's `[requirements]` — with argmin's solvers
//! (particle swarm for a bounded global search, the default; Nelder–Mead for a local one), no
//! hand-written optimisation loop.
//!
//! **Variables.** Each varied key `k` has bounds `[a_k, b_k]`; the solvers work on the unit box
//! `u ∈ [0, 1]ⁿ`, `x_k = a_k + u_k·(b_k − a_k)`, so keys of different scales are searched alike.
//! A key that is an integer in the file (cells in series, strings in parallel) is **rounded** to
//! the nearest integer before the vehicle is built (`vehicle/keys.rs`, [`Integers::Round`]); the solver sees a piecewise-constant
//! cost along it, which the particle swarm handles and Nelder–Mead may stall on. Nelder–Mead's
//! points outside the box are projected onto it, with the squared distance outside added to the
//! cost so the simplex is drawn back.
//!
//! **Objectives.** `wh_per_km`: the net battery energy of one quasi-static lap of the cycle at the
//! requirements' load case. `cost`: `Σ_k c_k·x_k + c_E·Wh/km`, with a coefficient `c_k` per key
//! (in the user's currency per unit of the key, e.g. per battery string) and an optional `c_E`
//! per Wh/km (the energy's cost over the vehicle's life); keys without a coefficient cost nothing.
//!
//! **Constraints** by a penalty, documented and exact about feasibility: a point whose checks
//! all pass costs its objective; one that fails some costs `P·(1 + Σ_i v_i)`, `v_i ∈ (0, 1]` the
//! shortfall of check `i` as a fraction of its requirement (`perf::Check::violation`), with
//! [`PENALTY`] = 10⁶ — above any feasible objective (a feasible objective of 10⁶ or more is an
//! error) — so every feasible point beats every infeasible one and, among infeasible points, the
//! smaller shortfall wins (the search is drawn towards feasibility). A point the vehicle file
//! refuses (a key pushed out of its plausible range, a pack the solver rejects) costs
//! `P·(2 + n_checks)`, worse than any infeasible one.
//!
//! Every distinct (rounded) point is evaluated once: a cache by the bits of `x`.

use std::cell::RefCell;
use std::collections::HashMap;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;
use serde::Serialize;

use crate::cycle::DriveCycle;
use crate::params::ParamError;
use crate::perf::{self, Check, PerfOptions};
use crate::sim::{RunOptions, run_quasi_static};
use crate::vehicle::Vehicle;
pub use crate::vehicle::keys::KeyKind;
use crate::vehicle::keys::{self, Integers, SetError, Template};

/// The penalty scale `P` of an infeasible point (module doc).
pub const PENALTY: f64 = 1e6;

/// A varied key and its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Dotted key, e.g. `driveline.gear_ratio`.
    pub key: String,
    /// Lower bound, in the key's unit.
    pub min: f64,
    /// Upper bound, in the key's unit.
    pub max: f64,
    /// Real or integer (rounded).
    pub kind: KeyKind,
}

/// What is minimised.
#[derive(Debug, Clone, PartialEq)]
pub enum Objective {
    /// Net battery energy per km of one lap of the cycle.
    WhPerKm,
    /// `Σ c_k·x_k + c_E·Wh/km` (the module doc).
    Cost {
        /// `(key, c_k)`: cost per unit of a varied key.
        per_key: Vec<(String, f64)>,
        /// `c_E`: cost per Wh/km (0: energy not costed).
        per_wh_per_km: f64,
    },
}

impl Objective {
    /// `wh_per_km` or `cost`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::WhPerKm => "wh_per_km",
            Self::Cost { .. } => "cost",
        }
    }
    fn needs_energy(&self) -> bool {
        match self {
            Self::WhPerKm => true,
            Self::Cost { per_wh_per_km, .. } => *per_wh_per_km != 0.0,
        }
    }
}

/// The solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// argmin's particle swarm (SPSO 2011) on the unit box, seeded.
    ParticleSwarm {
        /// Particles.
        particles: usize,
        /// Iterations.
        iterations: u64,
        /// Seed of the swarm's random numbers (a run is reproducible).
        seed: u64,
    },
    /// argmin's Nelder–Mead from the box's centre (a simplex of edge 0.25 of each range).
    NelderMead {
        /// Iterations.
        iterations: u64,
    },
}

impl Default for Method {
    fn default() -> Self {
        Self::ParticleSwarm { particles: 16, iterations: 40, seed: 1 }
    }
}

/// An optimisation problem: a vehicle, the keys varied, the objective and its cycle.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The vehicle as given (its file's `[requirements]` are the constraints).
    pub vehicle: Vehicle,
    /// The varied keys.
    pub variables: Vec<Variable>,
    /// What is minimised.
    pub objective: Objective,
    /// The cycle of the Wh/km (needed when the objective uses energy).
    pub cycle: Option<DriveCycle>,
    /// `vehicle` ready to take the variables' values (built once by [`Problem::new`]).
    template: Template,
}

impl Problem {
    /// A checked problem: each key present and numeric, bounds finite, `min < max`, the
    /// vehicle's value of each cost key varied, a cycle where the objective needs energy.
    pub fn new(
        vehicle: Vehicle,
        vary: &[(String, f64, f64)],
        objective: Objective,
        cycle: Option<DriveCycle>,
    ) -> Result<Self, ParamError> {
        if vary.is_empty() {
            return Err(ParamError::invalid("--vary", "give at least one key to vary, as key=min:max"));
        }
        let mut variables = Vec::new();
        for (key, min, max) in vary {
            let (kind, _) = keys::read_key(&vehicle.config, key)?;
            if !(min.is_finite() && max.is_finite()) || min >= max {
                return Err(ParamError::invalid(
                    key.clone(),
                    format!("bounds {min}:{max}: need finite min < max"),
                ));
            }
            if variables.iter().any(|v: &Variable| &v.key == key) {
                return Err(ParamError::invalid(key.clone(), "varied twice"));
            }
            variables.push(Variable { key: key.clone(), min: *min, max: *max, kind });
        }
        if let Objective::Cost { per_key, per_wh_per_km } = &objective {
            for (k, c) in per_key {
                if !variables.iter().any(|v| &v.key == k) {
                    return Err(ParamError::invalid(k.clone(), "has a cost coefficient but is not varied"));
                }
                if !c.is_finite() {
                    return Err(ParamError::NotFinite { field: k.clone() });
                }
            }
            if !per_wh_per_km.is_finite() {
                return Err(ParamError::NotFinite { field: "wh_per_km".into() });
            }
        }
        if objective.needs_energy() && cycle.is_none() {
            return Err(ParamError::invalid(
                "--cycle",
                "the objective needs Wh/km on a cycle: give --cycle or a range_cycle in [requirements]",
            ));
        }
        let keys: Vec<String> = variables.iter().map(|v| v.key.clone()).collect();
        let template = Template::new(&vehicle, &keys)?;
        Ok(Self { vehicle, variables, objective, cycle, template })
    }

    /// The key values of a point of the unit box (integers rounded).
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.variables
            .iter()
            .zip(u)
            .map(|(v, &u)| {
                let x = v.min + u.clamp(0.0, 1.0) * (v.max - v.min);
                match v.kind {
                    KeyKind::Real => x,
                    KeyKind::Integer => x.round().clamp(v.min.ceil(), v.max.floor()),
                }
            })
            .collect()
    }

    /// Builds and evaluates the vehicle at key values `x`.
    pub fn evaluate(&self, x: &[f64]) -> Result<Evaluation, ParamError> {
        if let Some((v, _)) = self.variables.iter().zip(x).find(|(_, x)| !x.is_finite()) {
            return Err(ParamError::NotFinite { field: v.key.clone() });
        }
        let veh = self.template.vehicle(x, Integers::Round).map_err(|e| match e {
            SetError::Invalid(e) => e,
            SetError::File(m) => ParamError::invalid("name", m),
            SetError::WholeNumber { key, .. } => ParamError::invalid(key, "takes a whole number"),
        })?;
        let perf = perf::evaluate(&veh, &PerfOptions::default())?;
        let wh_per_km = if self.objective.needs_energy() {
            let cycle = self.cycle.as_ref().expect("checked in Problem::new");
            match &perf.range {
                Some(r) if r.cycle == cycle.name() => Some(r.wh_per_km),
                _ => Some(
                    run_quasi_static(&perf::load_case(&veh)?, cycle, &RunOptions::default())?
                        .summary
                        .battery_net_wh_per_km,
                ),
            }
        } else {
            None
        };
        let objective = match &self.objective {
            Objective::WhPerKm => wh_per_km.unwrap_or(f64::NAN),
            Objective::Cost { per_key, per_wh_per_km } => {
                let keyed: f64 = per_key
                    .iter()
                    .map(|(k, c)| c * x[self.variables.iter().position(|v| &v.key == k).expect("checked")])
                    .sum();
                keyed + per_wh_per_km * wh_per_km.unwrap_or(0.0)
            }
        };
        let checks = perf.checks.clone();
        Ok(Evaluation {
            values: x.to_vec(),
            objective,
            wh_per_km,
            feasible: checks.iter().all(|c| c.pass),
            checks,
        })
    }
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The key values (integers rounded).
    pub values: Vec<f64>,
    /// The objective.
    pub objective: f64,
    /// Wh/km on the cycle, when computed.
    pub wh_per_km: Option<f64>,
    /// Whether every requirement holds.
    pub feasible: bool,
    /// Each requirement checked.
    pub checks: Vec<Check>,
}

/// The outcome of an optimisation.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// The keys, in the order varied.
    pub keys: Vec<String>,
    /// The best point found (its values, objective and checks).
    pub best: Evaluation,
    /// `wh_per_km` or `cost`.
    pub objective: &'static str,
    /// The solver's name.
    pub method: String,
    /// Iterations the solver ran.
    pub iterations: u64,
    /// Distinct points evaluated (vehicles built and run).
    pub evaluations: usize,
}

/// The cost function argmin minimises: the penalised objective on the unit box, cached.
struct Penalised<'a> {
    problem: &'a Problem,
    cache: RefCell<HashMap<Vec<u64>, f64>>,
    error: RefCell<Option<ParamError>>,
}

impl Penalised<'_> {
    fn penalised(&self, x: &[f64]) -> f64 {
        let key: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        if let Some(c) = self.cache.borrow().get(&key) {
            return *c;
        }
        let n_checks = self.problem.vehicle.requirements.count();
        let cost = match self.problem.evaluate(x) {
            Ok(e) if e.feasible => {
                if !(e.objective.is_finite() && e.objective.abs() < PENALTY) {
                    self.error.borrow_mut().get_or_insert(ParamError::invalid(
                        "--minimize",
                        format!(
                            "a feasible objective of {} at {x:?}: it must be finite and below 1e6 in magnitude (the penalty scale); scale the cost coefficients down",
                            e.objective
                        ),
                    ));
                }
                e.objective
            }
            Ok(e) => PENALTY * (1.0 + e.checks.iter().map(Check::violation).sum::<f64>()),
            Err(_) => PENALTY * (2.0 + n_checks as f64),
        };
        self.cache.borrow_mut().insert(key, cost);
        cost
    }
}

impl CostFunction for Penalised<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Self::Param) -> Result<f64, argmin::core::Error> {
        // Outside the box (Nelder–Mead): the projected point's cost plus the squared distance.
        let outside: f64 = u.iter().map(|&v| (v - v.clamp(0.0, 1.0)).powi(2)).sum();
        Ok(self.penalised(&self.problem.values(u)) + PENALTY * outside)
    }
}

/// Minimises `problem` with `method`.
pub fn optimize(problem: &Problem, method: Method) -> Result<Outcome, ParamError> {
    let n = problem.variables.len();
    let cost = Penalised { problem, cache: RefCell::new(HashMap::new()), error: RefCell::new(None) };
    let fail = |e: argmin::core::Error| ParamError::invalid("--method", format!("the solver failed: {e}"));
    let (best_u, iterations, name) = match method {
        Method::ParticleSwarm { particles, iterations, seed } => {
            let solver = ParticleSwarm::new((vec![0.0; n], vec![1.0; n]), particles.max(2))
                .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
            let res = Executor::new(cost_ref(&cost), solver)
                .configure(|s| s.max_iters(iterations))
                .run()
                .map_err(fail)?;
            let st = res.state();
            let best = st.get_best_param().map(|p| p.position.clone()).unwrap_or_else(|| vec![0.5; n]);
            (best, st.get_iter(), "particle swarm")
        }
        Method::NelderMead { iterations } => {
            let centre = vec![0.5; n];
            let mut simplex = vec![centre.clone()];
            for k in 0..n {
                let mut p = centre.clone();
                p[k] += 0.25;
                simplex.push(p);
            }
            let solver = NelderMead::new(simplex).with_sd_tolerance(1e-9).map_err(fail)?;
            let res = Executor::new(cost_ref(&cost), solver)
                .configure(|s| s.max_iters(iterations))
                .run()
                .map_err(fail)?;
            let st = res.state();
            (st.get_best_param().cloned().unwrap_or(centre), st.get_iter(), "Nelder-Mead")
        }
    };
    if let Some(e) = cost.error.borrow_mut().take() {
        return Err(e);
    }
    let x = problem.values(&best_u);
    let best = problem.evaluate(&x)?;
    let evaluations = cost.cache.borrow().len();
    Ok(Outcome {
        keys: problem.variables.iter().map(|v| v.key.clone()).collect(),
        best,
        objective: problem.objective.name(),
        method: name.to_owned(),
        iterations,
        evaluations,
    })
}

/// argmin's executor takes the problem by value: a borrowed cost function.
struct CostRef<'a, 'b>(&'a Penalised<'b>);

fn cost_ref<'a, 'b>(c: &'a Penalised<'b>) -> CostRef<'a, 'b> {
    CostRef(c)
}

impl CostFunction for CostRef<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Self::Param) -> Result<f64, argmin::core::Error> {
        self.0.cost(u)
    }
}
