//! A bounded recording for plots and reports: [`DisplayRecorder`] is a [`Recorder`] that keeps
//! only the rows a display can show, so `--report` and `--plot` need memory that does not grow
//! with the run (they held every row before, about 0.55 kB per row: 5.5 GB for 10 million).
//!
//! What it keeps, as the display decimation ([`crate::decimate`]) would choose it from the whole
//! series:
//! - **lines**: the run's planned time span is cut into [`DISPLAY_BUCKETS`] columns exactly as
//!   [`decimate::m4_indices`] cuts the plotted time axis (seconds or hours,
//!   [`run_figures::time_factor`]), and each column keeps, for every signal, its first and last
//!   row and the first row of its lowest and of its highest finite value — the M4 points
//!   (Jugel et al., VLDB 2014). Every kept row is a whole original row with its row number, so a
//!   column's extremes survive in every pixel column and the display decimation of the kept rows
//!   picks the same points as that of the full series. A run of up to `4 · DISPLAY_BUCKETS`
//!   rows, which the display draws whole, is kept whole.
//! - **scatter pairs** (the operating points, motor speed against torque): the first point of
//!   each occupied cell of a grid at least as fine as the display grid ([`SCATTER_GRID`]) and at
//!   most twice as fine, in each direction. The cells are powers of two in size, anchored at zero,
//!   and double as the points' bounding box grows; a coarser cell is a union of finer ones, so
//!   its first point is exact. Only `(row, x, y)` is kept per cell.
//!
//! Memory: per column at most `2 + 2·signals` rows (under 70 of 34 signals), so at most about
//! 26 MB for the lines however long the run; per scatter pair at most
//! `(2·300 + 1)·(2·200 + 1)` points of 24 bytes (under 10 MB). The figures that are numbers — totals, peaks,
//! the energy flow — come from the run's streamed [`tractive::sim::Summary`], not from these rows.
//!
//! When a run stops before the end of its planned span (an empty battery), the display's columns
//! over the shorter span are narrower than the recorder's: each recorder column's extremes are
//! still kept, but a narrower display column may hold none of them.

use std::collections::HashMap;

use tractive::sim::{Recorder, Signal, StepRecord, TimeSeries};

use crate::decimate::bucket_of;
use crate::figure::{DISPLAY_BUCKETS, SCATTER_GRID};
use crate::run_figures;

/// The scatter pair of a run's report: motor speed (x) against motor torque (y).
pub const OPERATING_POINTS: (&str, &str) = ("motor_speed_radps", "motor_torque_nm");

/// What a [`DisplayRecorder`] kept of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Display {
    /// The kept rows, in run order, each a whole original row.
    pub series: TimeSeries,
    /// The row number in the run's full time series of each kept row, ascending.
    pub rows: Vec<usize>,
    /// Rows the run recorded in all.
    pub samples: usize,
    /// The kept points of each scatter pair.
    pub scatter: Vec<ScatterPoints>,
}

/// The kept points of one scatter pair, in row order.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPoints {
    /// The x column.
    pub x_column: &'static str,
    /// The y column.
    pub y_column: &'static str,
    /// The row number of each point in the run's full time series, ascending.
    pub rows: Vec<usize>,
    /// x of each point, in the column's unit.
    pub x: Vec<f64>,
    /// y of each point, in the column's unit.
    pub y: Vec<f64>,
}

impl Display {
    /// The kept points of the scatter pair `(x, y)`, if recorded.
    pub fn scatter(&self, x: &str, y: &str) -> Option<&ScatterPoints> {
        self.scatter.iter().find(|s| s.x_column == x && s.y_column == y)
    }
}

/// Keeps the rows of a run a display can show (module header). Feed it every row, then take
/// [`DisplayRecorder::finish`].
pub struct DisplayRecorder {
    signals: Vec<&'static Signal>,
    dynamic: bool,
    /// Plotted time of the first row and the planned span, in the plot's unit; its factor.
    x0: f64,
    span: f64,
    factor: f64,
    rows: usize,
    /// Every row, while there are no more than `4 · DISPLAY_BUCKETS`.
    all: Option<Vec<StepRecord>>,
    open: Option<Column>,
    kept: Vec<(usize, StepRecord)>,
    scatter: Vec<Grid>,
    values: Vec<f64>,
}

impl std::fmt::Debug for DisplayRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "DisplayRecorder({} rows seen, {} kept)", self.rows, self.kept.len())
    }
}

/// The pixel column being filled: its candidate rows and each signal's extremes so far.
struct Column {
    bucket: usize,
    /// Candidate rows; `arena[0]` is the column's first row. Compacted when full.
    arena: Vec<(usize, StepRecord)>,
    /// Per signal: the lowest and highest finite value so far and its arena position.
    lo: Vec<Option<(f64, usize)>>,
    hi: Vec<Option<(f64, usize)>>,
    last: (usize, StepRecord),
}

impl DisplayRecorder {
    /// A recorder of a run's signals (`SIGNALS`, and `DYNAMIC_SIGNALS` if `dynamic`) planned
    /// from `t0_s` to `t_end_s` (the cycle's first and last time, s); `scatter`: the `(x, y)`
    /// column pairs drawn as points.
    pub fn new(dynamic: bool, t0_s: f64, t_end_s: f64, scatter: &[(&str, &str)]) -> Self {
        let signals: Vec<&'static Signal> = if dynamic {
            tractive::sim::SIGNALS.iter().chain(tractive::sim::DYNAMIC_SIGNALS).collect()
        } else {
            tractive::sim::SIGNALS.iter().collect()
        };
        let factor = run_figures::time_factor(t_end_s - t0_s);
        let x0 = t0_s * factor;
        let span = t_end_s * factor - x0;
        let index = |name: &str| signals.iter().position(|s| s.name == name);
        let scatter = scatter.iter().filter_map(|(x, y)| Some(Grid::new(index(x)?, index(y)?))).collect();
        let values = vec![0.0; signals.len()];
        Self {
            signals,
            dynamic,
            x0,
            span,
            factor,
            rows: 0,
            all: Some(Vec::new()),
            open: None,
            kept: Vec::new(),
            scatter,
            values,
        }
    }

    /// The recorder a run's report needs: every signal of the mode and the operating points,
    /// over `cycle`'s span.
    pub fn for_run(cycle: &tractive::cycle::DriveCycle, dynamic: bool) -> Self {
        let t = cycle.time_s();
        Self::new(dynamic, t[0], t[t.len() - 1], &[OPERATING_POINTS])
    }

    /// Rows seen so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    fn bucket(&self, t: f64) -> usize {
        bucket_of(t * self.factor, self.x0, self.span, DISPLAY_BUCKETS)
    }

    /// Closes the open column: its first, last and extreme rows join the kept rows.
    fn close(&mut self) {
        let Some(c) = self.open.take() else { return };
        let mut positions: Vec<usize> =
            std::iter::once(0).chain(c.lo.iter().chain(&c.hi).filter_map(|e| e.map(|(_, p)| p))).collect();
        positions.sort_unstable();
        positions.dedup();
        for p in positions {
            self.kept.push(c.arena[p]);
        }
        if self.kept.last().map(|k| k.0) != Some(c.last.0) {
            self.kept.push(c.last);
        }
    }

    /// What was kept: the whole run if it had no more than `4 · DISPLAY_BUCKETS` rows, else the
    /// M4 rows of every pixel column (module header), and the scatter pairs' points.
    pub fn finish(mut self) -> Display {
        self.close();
        let rows: Vec<(usize, StepRecord)> = match self.all.take() {
            Some(all) => all.into_iter().enumerate().collect(),
            None => std::mem::take(&mut self.kept),
        };
        let mut series = if self.dynamic {
            TimeSeries::dynamic(rows.len())
        } else {
            TimeSeries::with_capacity(rows.len())
        };
        for (_, r) in &rows {
            series.record(r);
        }
        let scatter = self.scatter.into_iter().map(|g| g.points(&self.signals)).collect();
        Display { series, rows: rows.iter().map(|r| r.0).collect(), samples: self.rows, scatter }
    }
}

impl Recorder for DisplayRecorder {
    fn record(&mut self, step: &StepRecord) {
        let i = self.rows;
        self.rows += 1;
        for (v, s) in self.values.iter_mut().zip(&self.signals) {
            *v = s.value(step);
        }
        for g in &mut self.scatter {
            g.add(i, self.values[g.x], self.values[g.y]);
        }
        if let Some(all) = &mut self.all {
            if all.len() < 4 * DISPLAY_BUCKETS {
                all.push(*step);
            } else {
                self.all = None;
            }
        }
        let b = self.bucket(step.time_s);
        if self.open.as_ref().is_some_and(|c| c.bucket != b) {
            self.close();
        }
        let n = self.signals.len();
        let c = self.open.get_or_insert_with(|| Column {
            bucket: b,
            arena: Vec::with_capacity(4 * n + 2),
            lo: vec![None; n],
            hi: vec![None; n],
            last: (i, *step),
        });
        if c.arena.is_empty() {
            c.arena.push((i, *step));
        }
        let mut pos = None;
        for (j, &v) in self.values.iter().enumerate() {
            if !v.is_finite() {
                continue;
            }
            let lower = c.lo[j].is_none_or(|(lo, _)| v < lo);
            let higher = c.hi[j].is_none_or(|(hi, _)| v > hi);
            if !(lower || higher) {
                continue;
            }
            let p = *pos.get_or_insert_with(|| c.store(i, step));
            if lower {
                c.lo[j] = Some((v, p));
            }
            if higher {
                c.hi[j] = Some((v, p));
            }
        }
        c.last = (i, *step);
    }
}

impl Column {
    /// The arena position of row `i` (the last one stored, or a new one; compacting first when
    /// the arena is full, so it never holds more than its capacity).
    fn store(&mut self, i: usize, step: &StepRecord) -> usize {
        if let Some(p) = self.arena.iter().rposition(|a| a.0 == i) {
            return p;
        }
        if self.arena.len() == self.arena.capacity() {
            self.compact();
        }
        self.arena.push((i, *step));
        self.arena.len() - 1
    }

    /// Keeps only the arena rows still referenced (the first row and each extreme).
    fn compact(&mut self) {
        let mut used = vec![false; self.arena.len()];
        used[0] = true;
        for (_, p) in self.lo.iter().chain(&self.hi).flatten() {
            used[*p] = true;
        }
        let mut to = vec![0; self.arena.len()];
        let mut k = 0;
        for p in 0..self.arena.len() {
            if used[p] {
                self.arena.swap(k, p);
                to[p] = k;
                k += 1;
            }
        }
        self.arena.truncate(k);
        for (_, p) in self.lo.iter_mut().chain(self.hi.iter_mut()).flatten() {
            *p = to[*p];
        }
    }
}

/// The first point of each occupied cell of a power-of-two grid over one scatter pair.
struct Grid {
    x: usize,
    y: usize,
    /// Bounding box of the finite points: x min, x max, y min, y max.
    bbox: Option<[f64; 4]>,
    /// Cell sizes (a power of two, or `None` while the points span no width in that direction).
    size: [Option<f64>; 2],
    cells: HashMap<(i64, i64), (usize, f64, f64)>,
}

/// Cells across the bounding box: at least the display grid's, in each direction.
const FINE: [f64; 2] = [SCATTER_GRID.0 as f64, SCATTER_GRID.1 as f64];

impl Grid {
    fn new(x: usize, y: usize) -> Self {
        Self { x, y, bbox: None, size: [None, None], cells: HashMap::new() }
    }

    /// The cell size for a span: the largest power of two at most `span / FINE` (so there are
    /// `FINE` to `2·FINE` cells across it).
    fn size_for(span: f64, fine: f64) -> Option<f64> {
        (span > 0.0 && span.is_finite()).then(|| (span / fine).log2().floor().exp2())
    }

    fn key(&self, x: f64, y: f64) -> (i64, i64) {
        let k = |v: f64, s: Option<f64>| s.map_or(0, |s| (v / s).floor() as i64);
        (k(x, self.size[0]), k(y, self.size[1]))
    }

    fn add(&mut self, row: usize, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        let b = self.bbox.get_or_insert([x, x, y, y]);
        let grown = x < b[0] || x > b[1] || y < b[2] || y > b[3];
        if grown {
            *b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
            let size = [Self::size_for(b[1] - b[0], FINE[0]), Self::size_for(b[3] - b[2], FINE[1])];
            // Sizes only grow (the box only grows); a change merges cells, keeping each first row.
            let coarser = |new: Option<f64>, old: Option<f64>| match (new, old) {
                (Some(n), Some(o)) => n > o,
                (Some(_), None) => true,
                _ => false,
            };
            let size = [
                if coarser(size[0], self.size[0]) { size[0] } else { self.size[0] },
                if coarser(size[1], self.size[1]) { size[1] } else { self.size[1] },
            ];
            if size != self.size {
                self.size = size;
                let old = std::mem::take(&mut self.cells);
                for (_, p) in old {
                    let k = self.key(p.1, p.2);
                    let e = self.cells.entry(k).or_insert(p);
                    if p.0 < e.0 {
                        *e = p;
                    }
                }
            }
        }
        let k = self.key(x, y);
        self.cells.entry(k).or_insert((row, x, y));
    }

    fn points(self, signals: &[&'static Signal]) -> ScatterPoints {
        let mut p: Vec<(usize, f64, f64)> = self.cells.into_values().collect();
        p.sort_unstable_by_key(|p| p.0);
        ScatterPoints {
            x_column: signals[self.x].name,
            y_column: signals[self.y].name,
            rows: p.iter().map(|p| p.0).collect(),
            x: p.iter().map(|p| p.1).collect(),
            y: p.iter().map(|p| p.2).collect(),
        }
    }
}

/// A run's recorded rows as the figures read them: every row, or what a [`DisplayRecorder`]
/// kept (with the original row numbers, so the plotted points still name their rows in the
/// time-series file).
#[derive(Debug, Clone, Copy)]
pub enum Rows<'a> {
    /// Every row of the run.
    Full(&'a TimeSeries),
    /// The rows a [`DisplayRecorder`] kept.
    Kept(&'a Display),
}

impl<'a> Rows<'a> {
    /// The rows held.
    pub fn series(self) -> &'a TimeSeries {
        match self {
            Rows::Full(ts) => ts,
            Rows::Kept(d) => &d.series,
        }
    }

    /// The original row number of each row held, when not every row is.
    pub fn original(self) -> Option<&'a [usize]> {
        match self {
            Rows::Full(_) => None,
            Rows::Kept(d) => Some(&d.rows),
        }
    }

    /// Rows the run recorded in all.
    pub fn samples(self) -> usize {
        match self {
            Rows::Full(ts) => ts.len(),
            Rows::Kept(d) => d.samples,
        }
    }

    /// The kept points of the scatter pair `(x, y)`, where they were recorded apart.
    pub fn scatter(self, x: &str, y: &str) -> Option<&'a ScatterPoints> {
        match self {
            Rows::Full(_) => None,
            Rows::Kept(d) => d.scatter(x, y),
        }
    }

    /// Whether the run recorded nothing.
    pub fn is_empty(self) -> bool {
        self.samples() == 0
    }
}

impl<'a> From<&'a TimeSeries> for Rows<'a> {
    fn from(ts: &'a TimeSeries) -> Self {
        Rows::Full(ts)
    }
}

impl<'a> From<&'a Display> for Rows<'a> {
    fn from(d: &'a Display) -> Self {
        Rows::Kept(d)
    }
}
