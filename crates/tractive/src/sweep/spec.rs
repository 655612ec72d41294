//! What a sweep varies: axes (`key=start:stop:n`, `key=v1,v2,v3`, `key=start:stop`) and the
//! design that turns them into runs — the full factorial of the axes' values, or a Latin
//! hypercube over their ranges ([`super::lhs`]).
//!
//! Run order (the `run` column) is fixed by the spec alone:
//! - **factorial**: nested loops in the order the axes are given, the first axis varying slowest
//!   (run `i` is the mixed-radix number of its value indices, the last axis the lowest digit);
//! - **Latin hypercube**: sample `i` of the design ([`super::lhs::latin_hypercube`]).

use serde::Serialize;

use super::SweepError;

/// The most runs one sweep may hold (a factorial's product is checked against it before
/// anything runs).
pub const MAX_RUNS: u64 = 1_000_000_000;

/// The most samples a Latin hypercube may hold (its design is kept in memory: 8 bytes per key
/// and sample).
pub const MAX_LHS_SAMPLES: usize = 10_000_000;

/// The values one axis takes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AxisValues {
    /// `start:stop:n`: `n ≥ 2` evenly spaced values, both ends included.
    Grid {
        /// First value.
        start: f64,
        /// Last value.
        stop: f64,
        /// Number of values, ≥ 2.
        n: usize,
    },
    /// `v1,v2,…`: the values as given (one or more).
    List {
        /// The values.
        values: Vec<f64>,
    },
    /// `start:stop`: a range, only for a Latin hypercube.
    Range {
        /// Lower end.
        start: f64,
        /// Upper end.
        stop: f64,
    },
}

impl AxisValues {
    /// The factorial values (`None` for a range, which only a Latin hypercube samples).
    pub fn values(&self) -> Option<Vec<f64>> {
        match self {
            Self::Grid { start, stop, n } => Some(
                (0..*n)
                    .map(|i| {
                        if i + 1 == *n { *stop } else { start + (stop - start) * i as f64 / (*n - 1) as f64 }
                    })
                    .collect(),
            ),
            Self::List { values } => Some(values.clone()),
            Self::Range { .. } => None,
        }
    }

    /// The interval a Latin hypercube samples: a range's or a grid's ends (`None` for a list).
    pub fn interval(&self) -> Option<(f64, f64)> {
        match self {
            Self::Grid { start, stop, .. } | Self::Range { start, stop } => Some((*start, *stop)),
            Self::List { .. } => None,
        }
    }
}

/// One swept key and its values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// The dotted key, as the vehicle file's errors name it (`body.curb_mass_kg`,
    /// `auxiliary[0].power_w`).
    pub key: String,
    /// What it takes.
    pub values: AxisValues,
}

impl Axis {
    /// Parses `key=start:stop:n`, `key=start:stop` or `key=v1,v2,…` (`text` is named in errors).
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = |m: String| SweepError::Axis { text: text.to_owned(), message: m };
        let (key, rest) =
            text.split_once('=').ok_or_else(|| bad("expected key=start:stop:n or key=v1,v2,…".into()))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("the key before `=` is empty".into()));
        }
        let number = |s: &str, what: &str| -> Result<f64, SweepError> {
            let s = s.trim();
            let v: f64 = s.parse().map_err(|_| {
                let hint = if s.contains(',') { " (decimals take a point)" } else { "" };
                bad(format!("{what} `{s}` is not a number{hint}"))
            })?;
            if v.is_finite() { Ok(v) } else { Err(bad(format!("{what} `{s}` is not a finite number"))) }
        };
        let values = if rest.contains(':') {
            let parts: Vec<&str> = rest.split(':').collect();
            match parts[..] {
                [a, b] => AxisValues::Range { start: number(a, "start")?, stop: number(b, "stop")? },
                [a, b, n] => {
                    let n: usize = n.trim().parse().map_err(|_| {
                        bad(format!("n `{}` is not a whole number; allowed: 2 to {MAX_RUNS}", n.trim()))
                    })?;
                    if !(2..=MAX_RUNS as usize).contains(&n) {
                        return Err(bad(format!(
                            "n = {n} is out of range; allowed: 2 to {MAX_RUNS} (one value: key=v)"
                        )));
                    }
                    AxisValues::Grid { start: number(a, "start")?, stop: number(b, "stop")?, n }
                }
                _ => return Err(bad("expected start:stop:n (three fields) or start:stop".into())),
            }
        } else {
            let values =
                rest.split(',').map(|v| number(v, "value")).collect::<Result<Vec<f64>, SweepError>>()?;
            AxisValues::List { values }
        };
        if let AxisValues::Grid { start, stop, .. } | AxisValues::Range { start, stop } = values
            && start == stop
        {
            return Err(bad(format!("start and stop are both {start}; give one value as key={start}")));
        }
        Ok(Self { key: key.to_owned(), values })
    }
}

/// How the axes become runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Design {
    /// Every combination of the axes' values.
    Factorial,
    /// A Latin hypercube of `samples` points over the axes' intervals, from `seed`.
    LatinHypercube {
        /// Number of runs.
        samples: usize,
        /// The random seed (the same seed gives the same design).
        seed: u64,
    },
}

/// A sweep: a vehicle, a cycle, the keys it varies and how. Plain values, so a binding can fill
/// it in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSpec {
    /// A vehicle preset name or a vehicle file path.
    pub vehicle: String,
    /// A built-in cycle name or a cycle CSV path.
    pub cycle: String,
    /// The swept keys, in order (the inputs' column order; the first varies slowest).
    pub axes: Vec<Axis>,
    /// Factorial or Latin hypercube.
    pub design: Design,
}

/// The runs of a spec: their count and each run's input values.
#[derive(Debug, Clone)]
pub struct Points {
    keys: Vec<String>,
    kind: PointsKind,
    runs: u64,
}

#[derive(Debug, Clone)]
enum PointsKind {
    /// Each axis' values; run `i` in mixed radix.
    Factorial(Vec<Vec<f64>>),
    /// Row-major `runs × keys`.
    Table(Vec<f64>),
}

impl Points {
    /// The runs of `axes` under `design`. A factorial wants values on every axis, a hypercube an
    /// interval on every axis; a key given twice is an error.
    pub fn new(axes: &[Axis], design: Design) -> Result<Self, SweepError> {
        if axes.is_empty() {
            return Err(SweepError::Design("no key to sweep; give at least one key=…".into()));
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.key == a.key) {
                return Err(SweepError::Design(format!("`{}` is swept twice", a.key)));
            }
        }
        let keys: Vec<String> = axes.iter().map(|a| a.key.clone()).collect();
        match design {
            Design::Factorial => {
                let mut values = Vec::with_capacity(axes.len());
                let mut runs: u64 = 1;
                for a in axes {
                    let v = a.values.values().ok_or_else(|| {
                        SweepError::Design(format!(
                            "`{}` is a range start:stop, which only a Latin hypercube samples; give \
                             start:stop:n for a grid",
                            a.key
                        ))
                    })?;
                    runs = runs.saturating_mul(v.len() as u64);
                    values.push(v);
                }
                if runs > MAX_RUNS {
                    return Err(SweepError::Design(format!(
                        "the grid has {runs} runs; allowed: at most {MAX_RUNS} (split it, or take a \
                         Latin hypercube)"
                    )));
                }
                Ok(Self { keys, kind: PointsKind::Factorial(values), runs })
            }
            Design::LatinHypercube { samples, seed } => {
                if !(1..=MAX_LHS_SAMPLES).contains(&samples) {
                    return Err(SweepError::Design(format!(
                        "a Latin hypercube of {samples} samples; allowed: 1 to {MAX_LHS_SAMPLES}"
                    )));
                }
                let mut intervals = Vec::with_capacity(axes.len());
                for a in axes {
                    intervals.push(a.values.interval().ok_or_else(|| {
                        SweepError::Design(format!(
                            "`{}` is a list, which a Latin hypercube cannot stratify; give a range \
                             start:stop",
                            a.key
                        ))
                    })?);
                }
                let unit = super::lhs::latin_hypercube(samples, axes.len(), seed);
                let table = unit
                    .chunks_exact(axes.len())
                    .flat_map(|row| row.iter().zip(&intervals).map(|(u, (a, b))| a + u * (b - a)))
                    .collect();
                Ok(Self { keys, kind: PointsKind::Table(table), runs: samples as u64 })
            }
        }
    }

    /// The swept keys, in column order.
    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    /// Number of runs.
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// Writes run `i`'s input values into `out` (one per key). `i < runs()`.
    pub fn point(&self, i: u64, out: &mut [f64]) {
        match &self.kind {
            PointsKind::Factorial(values) => {
                let mut rest = i;
                for (slot, v) in out.iter_mut().zip(values).rev() {
                    let n = v.len() as u64;
                    *slot = v[(rest % n) as usize];
                    rest /= n;
                }
            }
            PointsKind::Table(t) => {
                let k = self.keys.len();
                let start = i as usize * k;
                out.copy_from_slice(&t[start..start + k]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_forms_parse() {
        let a = Axis::parse("body.curb_mass_kg=1000:1400:5").unwrap();
        assert_eq!(a.key, "body.curb_mass_kg");
        assert_eq!(a.values.values().unwrap(), [1000.0, 1100.0, 1200.0, 1300.0, 1400.0]);
        let a = Axis::parse("driveline.gear_ratio=7, 9.665,12").unwrap();
        assert_eq!(a.values.values().unwrap(), [7.0, 9.665, 12.0]);
        let a = Axis::parse("x=0.1:0.3").unwrap();
        assert_eq!(a.values, AxisValues::Range { start: 0.1, stop: 0.3 });
        assert!(a.values.values().is_none());
    }

    #[test]
    fn bad_axes_say_what_is_wrong() {
        let msg = |t: &str| Axis::parse(t).unwrap_err().to_string();
        assert!(msg("body.curb_mass_kg").contains("expected key=start:stop:n"), "{}", msg("x"));
        assert!(msg("x=1:2:1").contains("n = 1 is out of range; allowed: 2 to"));
        assert!(msg("x=1:2:two").contains("n `two` is not a whole number"));
        assert!(msg("x=1:a:3").contains("stop `a` is not a number"));
        assert!(msg("x=1:2:3:4").contains("three fields"));
        assert!(msg("x=nan").contains("not a finite number"));
        assert!(msg("=1").contains("key before `=` is empty"));
        assert!(msg("x=3:3:4").contains("start and stop are both 3"));
    }

    #[test]
    fn the_factorial_runs_the_first_axis_slowest() {
        let axes = [Axis::parse("a=1,2").unwrap(), Axis::parse("b=10:30:3").unwrap()];
        let p = Points::new(&axes, Design::Factorial).unwrap();
        assert_eq!(p.runs(), 6);
        let mut x = [0.0; 2];
        let all: Vec<[f64; 2]> = (0..6)
            .map(|i| {
                p.point(i, &mut x);
                x
            })
            .collect();
        assert_eq!(all, [[1.0, 10.0], [1.0, 20.0], [1.0, 30.0], [2.0, 10.0], [2.0, 20.0], [2.0, 30.0]]);
        let twice = [Axis::parse("a=1,2").unwrap(), Axis::parse("a=3").unwrap()];
        assert!(Points::new(&twice, Design::Factorial).unwrap_err().to_string().contains("swept twice"));
        let range = [Axis::parse("a=1:2").unwrap()];
        assert!(Points::new(&range, Design::Factorial).is_err());
        let list = [Axis::parse("a=1,2").unwrap()];
        assert!(Points::new(&list, Design::LatinHypercube { samples: 4, seed: 1 }).is_err());
    }
}
