//! Running a sweep: the runs of a shard in parts of consecutive runs, each part's runs in
//! parallel on a rayon pool of `threads` threads and collected in run order, then handed to the
//! sink — so the rows, their order and the part files do not depend on the thread count.
//!
//! A run is: the design's values for its index ([`Points::point`]; a Latin hypercube's value of
//! a whole-number key rounded to the nearest whole number), the vehicle rebuilt with them
//! ([`Template::vehicle`]), the quasi-static or dynamic run ([`crate::sim::run_quasi_static`],
//! [`crate::sim::run_dynamic`]) and its [`Summary::check`]. Any error on the way — a value out
//! of range, an impossible result, a solver failure, even a panic — is that row's `error`; the
//! sweep goes on.
//!
//! Sharding: shard `K/N` (`0 ≤ K < N`) takes the runs `i ≡ K (mod N)`, interleaved rather than in
//! blocks so that a grid whose later runs cost more (a heavier vehicle, a longer range) spreads
//! evenly over the shards. The shards' rows together, ordered by `run`, are the whole sweep's.

use std::panic::{AssertUnwindSafe, catch_unwind};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::SweepError;
use super::sink::SweepSink;
use super::spec::{Design, Points, SweepSpec};
use crate::cycle::DriveCycle;
use crate::sim::{RunOptions, Summary};
use crate::vehicle::Vehicle;
use crate::vehicle::keys::{Integers, KeyKind, Template, key_patterns_of};

/// The simulation mode of every run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepMode {
    /// Backward: the cycle prescribes the speed.
    #[default]
    QuasiStatic,
    /// Forward: a driver follows the cycle.
    Dynamic,
}

/// Which share of the runs this process takes: the runs `i ≡ index (mod count)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, `0 ≤ K < N`.
    pub index: u64,
    /// N, ≥ 1.
    pub count: u64,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (k, n) = text.split_once('/').ok_or_else(|| format!("`{text}`: expected K/N, e.g. 0/4"))?;
        let whole = |s: &str, what: &str| {
            s.trim()
                .parse::<u64>()
                .map_err(|_| format!("`{text}`: {what} `{}` is not a whole number", s.trim()))
        };
        let shard = Self { index: whole(k, "K")?, count: whole(n, "N")? };
        shard.check().map_err(|m| format!("`{text}`: {m}"))?;
        Ok(shard)
    }

    fn check(&self) -> Result<(), String> {
        if self.count == 0 {
            return Err("N = 0; allowed: N ≥ 1".into());
        }
        if self.index >= self.count {
            return Err(format!(
                "K = {} is out of range; allowed: 0 to {} (K counts from 0)",
                self.index,
                self.count - 1
            ));
        }
        Ok(())
    }

    /// How many of `runs` runs are this shard's.
    pub fn runs_of(&self, runs: u64) -> u64 {
        if runs > self.index { (runs - self.index).div_ceil(self.count) } else { 0 }
    }

    /// The sweep's index of this shard's `local`-th run.
    pub fn run(&self, local: u64) -> u64 {
        self.index + self.count * local
    }
}

/// How a sweep runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    /// Quasi-static or dynamic.
    pub mode: SweepMode,
    /// Each run's options (initial SOC, range estimate, dynamic step and solver; `record` is
    /// ignored: a sweep keeps no time series).
    pub run: RunOptions,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// This process's share of the runs.
    pub shard: Shard,
    /// Runs per part (the unit of writing and of resuming; 0: [`SweepOptions::default_runs_per_part`]).
    pub runs_per_part: usize,
}

impl Default for SweepOptions {
    /// Quasi-static with the range estimate, all cores, the whole sweep.
    fn default() -> Self {
        Self {
            mode: SweepMode::QuasiStatic,
            run: RunOptions { range: true, ..RunOptions::default() },
            threads: 0,
            shard: Shard::default(),
            runs_per_part: 0,
        }
    }
}

impl SweepOptions {
    /// Runs per part by default: 2048 quasi-static runs (a few seconds' work on two cores),
    /// 16 dynamic ones (seconds each).
    pub fn default_runs_per_part(mode: SweepMode) -> usize {
        match mode {
            SweepMode::QuasiStatic => 2048,
            SweepMode::Dynamic => 16,
        }
    }

    fn part_size(&self) -> usize {
        if self.runs_per_part == 0 { Self::default_runs_per_part(self.mode) } else { self.runs_per_part }
    }
}

/// One run's row: its index, its inputs (one per swept key), its summary or its error.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The run's index in the whole sweep.
    pub run: u64,
    /// The swept keys' values, in the spec's order.
    pub inputs: Vec<f64>,
    /// The summary, or the error text.
    pub result: Result<Summary, String>,
}

/// What identifies a sweep: written first into its folder, compared on resuming (a different
/// sweep is refused rather than mixed in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepHeader {
    /// The tractive version that wrote it.
    pub tractive_version: String,
    /// The spec as given.
    pub spec: serde_json::Value,
    /// The base vehicle file, as parsed.
    pub vehicle_config: serde_json::Value,
    /// The cycle: name, points, duration s, distance m.
    pub cycle: serde_json::Value,
    /// `quasi_static` or `dynamic`.
    pub mode: SweepMode,
    /// The run options, as Rust writes them.
    pub run_options: String,
    /// The swept keys (the input columns).
    pub keys: Vec<String>,
    /// Runs in the whole sweep.
    pub runs: u64,
    /// This shard.
    pub shard: Shard,
    /// Runs in this shard.
    pub shard_runs: u64,
    /// Runs per part.
    pub runs_per_part: usize,
}

impl SweepHeader {
    /// Number of parts of this shard.
    pub fn parts(&self) -> usize {
        self.shard_runs.div_ceil(self.runs_per_part as u64) as usize
    }

    /// The sweep indices of part `p`'s runs.
    pub fn part_runs(&self, p: usize) -> impl Iterator<Item = u64> + '_ {
        let start = p as u64 * self.runs_per_part as u64;
        let end = (start + self.runs_per_part as u64).min(self.shard_runs);
        (start..end).map(|l| self.shard.run(l))
    }
}

/// What a sweep did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SweepReport {
    /// Runs in the whole sweep.
    pub runs: u64,
    /// Runs in this shard.
    pub shard_runs: u64,
    /// Runs an earlier, interrupted sweep had already written (not repeated).
    pub resumed_runs: u64,
    /// Runs this call ran.
    pub ran: u64,
    /// Of those, runs that failed (rows with an error).
    pub failed: u64,
    /// Parts of this shard.
    pub parts: usize,
}

/// Told of a sweep's progress, from the worker threads.
pub trait SweepObserver: Sync {
    /// Before the first run: the shard's runs and how many were done before.
    fn begin(&self, _shard_runs: u64, _done: u64) {}
    /// A run finished.
    fn run_done(&self) {}
}

impl SweepObserver for () {}

/// Everything the runs share.
struct Context {
    points: Points,
    template: Template,
    cycle: DriveCycle,
    options: SweepOptions,
    round: Vec<bool>,
}

impl Context {
    fn row(&self, run: u64) -> SweepRow {
        let mut inputs = vec![0.0; self.points.keys().len()];
        self.points.point(run, &mut inputs);
        for (x, &r) in inputs.iter_mut().zip(&self.round) {
            if r {
                *x = x.round();
            }
        }
        let result = catch_unwind(AssertUnwindSafe(|| self.simulate(&inputs))).unwrap_or_else(|p| {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(format!("internal error (a panic; please report it): {what}"))
        });
        SweepRow { run, inputs, result }
    }

    fn simulate(&self, inputs: &[f64]) -> Result<Summary, String> {
        let vehicle = self.template.vehicle(inputs, Integers::Refuse).map_err(|e| e.to_string())?;
        let opts = RunOptions { record: false, ..self.options.run };
        let summary = match self.options.mode {
            SweepMode::QuasiStatic => {
                crate::sim::run_quasi_static(&vehicle, &self.cycle, &opts).map_err(|e| e.to_string())?.summary
            }
            SweepMode::Dynamic => {
                crate::sim::run_dynamic(&vehicle, &self.cycle, &opts).map_err(|e| e.to_string())?.summary
            }
        };
        summary.check().map_err(|e| e.to_string())?;
        Ok(summary)
    }
}

/// Runs `spec` with `options`, every row into `sink` (see the module header).
pub fn run_sweep<S: SweepSink + ?Sized>(
    spec: &SweepSpec,
    options: &SweepOptions,
    sink: &mut S,
) -> Result<SweepReport, SweepError> {
    run_sweep_observed(spec, options, sink, &())
}

/// The header `spec` and `options` give, with what the runs need.
fn prepare(spec: &SweepSpec, options: &SweepOptions) -> Result<(SweepHeader, Context), SweepError> {
    options.shard.check().map_err(|message| SweepError::Shard {
        index: options.shard.index,
        count: options.shard.count,
        message,
    })?;
    let points = Points::new(&spec.axes, spec.design)?;
    let vehicle = Vehicle::load(&spec.vehicle).map_err(|e| SweepError::Load(e.to_string()))?;
    let cycle = DriveCycle::load(&spec.cycle).map_err(|e| SweepError::Load(e.to_string()))?;
    if let Some(s) = options.run.soc0 {
        vehicle.battery.initial_state(Some(s)).map_err(|e| SweepError::Load(e.to_string()))?;
    }
    let template = Template::new(&vehicle, points.keys()).map_err(|e| {
        match points.keys().iter().find(|k| k.as_str() == e.field()) {
            Some(key) => SweepError::UnknownKey {
                key: key.clone(),
                vehicle: vehicle.name.clone(),
                allowed: key_patterns_of(&vehicle.config).join(", "),
            },
            None => SweepError::Design(e.to_string()),
        }
    })?;
    let lhs = matches!(spec.design, Design::LatinHypercube { .. });
    let round = (0..points.keys().len()).map(|k| lhs && template.kind(k) == KeyKind::Integer).collect();
    let json =
        |v: Result<serde_json::Value, serde_json::Error>| v.map_err(|e| SweepError::Write(e.to_string()));
    let stats = cycle.stats();
    let header = SweepHeader {
        tractive_version: env!("CARGO_PKG_VERSION").to_owned(),
        spec: json(serde_json::to_value(spec))?,
        vehicle_config: json(serde_json::to_value(&vehicle.config))?,
        cycle: serde_json::json!({
            "name": cycle.name(),
            "points": cycle.len(),
            "duration_s": cycle.duration_s(),
            "distance_m": stats.distance_m,
        }),
        mode: options.mode,
        run_options: format!("{:?}", RunOptions { record: false, ..options.run }),
        keys: points.keys().to_vec(),
        runs: points.runs(),
        shard: options.shard,
        shard_runs: options.shard.runs_of(points.runs()),
        runs_per_part: options.part_size(),
    };
    Ok((header, Context { points, template, cycle, options: *options, round }))
}

/// As [`run_sweep`], telling `observer` of each run.
pub fn run_sweep_observed<S: SweepSink + ?Sized>(
    spec: &SweepSpec,
    options: &SweepOptions,
    sink: &mut S,
    observer: &dyn SweepObserver,
) -> Result<SweepReport, SweepError> {
    let (header, ctx) = prepare(spec, options)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()
        .map_err(|e| SweepError::Threads(e.to_string()))?;
    let parts = header.parts();
    let done = sink.begin(&header)?.min(parts);
    let resumed_runs: u64 = (0..done).map(|p| header.part_runs(p).count() as u64).sum();
    observer.begin(header.shard_runs, resumed_runs);
    let mut report = SweepReport {
        runs: header.runs,
        shard_runs: header.shard_runs,
        resumed_runs,
        ran: 0,
        failed: 0,
        parts,
    };
    for p in done..parts {
        let runs: Vec<u64> = header.part_runs(p).collect();
        let rows: Vec<SweepRow> = pool.install(|| {
            runs.par_iter()
                .map(|&i| {
                    let row = ctx.row(i);
                    observer.run_done();
                    row
                })
                .collect()
        });
        report.ran += rows.len() as u64;
        report.failed += rows.iter().filter(|r| r.result.is_err()).count() as u64;
        sink.write_part(p, &rows)?;
    }
    sink.finish(&report)?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        for n in 1..5 {
            let mut all: Vec<u64> = (0..n)
                .flat_map(|k| {
                    let s = Shard { index: k, count: n };
                    (0..s.runs_of(10)).map(move |l| s.run(l))
                })
                .collect();
            all.sort();
            assert_eq!(all, (0..10).collect::<Vec<_>>(), "N = {n}");
        }
        assert_eq!(Shard { index: 5, count: 8 }.runs_of(3), 0);
    }

    #[test]
    fn shard_text_is_checked() {
        assert_eq!(Shard::parse("1/4").unwrap(), Shard { index: 1, count: 4 });
        assert!(Shard::parse("4/4").unwrap_err().contains("K = 4 is out of range; allowed: 0 to 3"));
        assert!(Shard::parse("0/0").unwrap_err().contains("N = 0"));
        assert!(Shard::parse("1").unwrap_err().contains("expected K/N"));
        assert!(Shard::parse("a/2").unwrap_err().contains("K `a` is not a whole number"));
    }
}
