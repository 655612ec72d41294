//! The generic figure every command draws: titled axes with units and named series.
//!
//! A [`Figure`] is rendered by [`crate::plot`] to SVG and PNG (plotters) and, in a report, either
//! drawn by the vendored uPlot from the figure's embedded data ([`FigureData`]: lines over a
//! monotone x) or inlined as the plotters SVG (scatter plots). The embedded data is the
//! display-decimated series ([`crate::decimate`]) with the index of every point in the original
//! samples and, where a series comes straight from a recorded column, the column name and the
//! factor that converts it to the display unit — so a test (or a reader) can check every plotted
//! number against the time-series file.

use std::borrow::Cow;

use serde::Serialize;

use crate::decimate;

/// Columns a line is decimated into for display (about one per pixel of a report plot).
pub const DISPLAY_BUCKETS: usize = 1000;
/// Scatter grid for display decimation, columns × rows (cells of about 3 × 2 pixels; runs of up
/// to 1875 points are drawn whole).
pub const SCATTER_GRID: (usize, usize) = (300, 200);

/// An axis: what is plotted and in which unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// Quantity, e.g. `speed`.
    pub label: String,
    /// Unit, e.g. `km/h`; empty for a pure number.
    pub unit: String,
}

impl Axis {
    /// An axis with a label and a unit.
    pub fn new(label: impl Into<String>, unit: impl Into<String>) -> Self {
        Self { label: label.into(), unit: unit.into() }
    }

    /// `label (unit)`, or the bare label for a pure number.
    pub fn title(&self) -> String {
        if self.unit.is_empty() { self.label.clone() } else { format!("{} ({})", self.label, self.unit) }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeriesKind {
    /// A polyline through the samples in order (x should be monotone).
    Line,
    /// One marker per sample (operating points).
    Points,
}

/// A recorded column and the factor that converts it to the plotted unit (`plotted = column ×
/// factor`, one multiplication, so the plotted value is reproducible bit for bit).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scaled {
    /// Column name in the time-series file, e.g. `speed_mps`.
    pub column: String,
    /// Display value per column value, e.g. 3.6 for m/s → km/h.
    pub factor: f64,
}

impl Scaled {
    /// `column × factor`, elementwise.
    pub fn apply(&self, values: &[f64]) -> Vec<f64> {
        values.iter().map(|v| v * self.factor).collect()
    }
}

/// Where a series' numbers come from, when they are recorded columns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Source {
    /// Which recorded time series, where a report shows several (`quasi_static`, `dynamic`: the
    /// run's `mode`, which is also its folder under `compare --out`); absent for a single run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run: Option<String>,
    /// The x column.
    pub x: Scaled,
    /// The y column.
    pub y: Scaled,
}

/// One named series of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Series<'a> {
    /// Legend entry.
    pub name: String,
    /// x values, in the x axis' unit.
    pub x: Cow<'a, [f64]>,
    /// y values, in the y axis' unit; as many as `x`.
    pub y: Cow<'a, [f64]>,
    /// Line or points.
    pub kind: SeriesKind,
    /// The recorded columns behind `x` and `y`, if any.
    pub source: Option<Source>,
    /// A target or a measurement, drawn as a wide pale line under the others so a series that
    /// follows it exactly stays visible on top.
    pub reference: bool,
    /// Where the points are some of a longer recording's rows
    /// ([`crate::recorder::DisplayRecorder`]): each point's row in it, and its length.
    pub original: Option<Original<'a>>,
}

/// The rows of a longer recording that a series' points are.
#[derive(Debug, Clone, PartialEq)]
pub struct Original<'a> {
    /// The recording's row number of each point, ascending.
    pub rows: Cow<'a, [usize]>,
    /// Rows the recording has in all.
    pub samples: usize,
}

impl<'a> Series<'a> {
    /// A line series.
    pub fn line(name: impl Into<String>, x: impl Into<Cow<'a, [f64]>>, y: impl Into<Cow<'a, [f64]>>) -> Self {
        Self {
            name: name.into(),
            x: x.into(),
            y: y.into(),
            kind: SeriesKind::Line,
            source: None,
            reference: false,
            original: None,
        }
    }

    /// A scatter series.
    pub fn points(
        name: impl Into<String>,
        x: impl Into<Cow<'a, [f64]>>,
        y: impl Into<Cow<'a, [f64]>>,
    ) -> Self {
        Self { kind: SeriesKind::Points, ..Self::line(name, x, y) }
    }

    /// The same series, drawn as a reference (target, measurement).
    pub fn as_reference(mut self) -> Self {
        self.reference = true;
        self
    }

    /// The same series, noting the recorded columns it was computed from.
    pub fn with_source(mut self, source: Source) -> Self {
        self.source = Some(source);
        self
    }

    /// The same series, its points being the rows `original` of a longer recording.
    pub fn with_original(mut self, original: Option<Original<'a>>) -> Self {
        self.original = original;
        self
    }

    /// Number of points (the shorter of x and y).
    pub fn len(&self) -> usize {
        self.x.len().min(self.y.len())
    }

    /// Whether the series has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A plot: title, two axes, any number of series.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure<'a> {
    /// Stable identifier: file stem of the plot files and HTML anchor (`[a-z0-9_-]`).
    pub id: String,
    /// Title shown above the plot.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The series, drawn in order.
    pub series: Vec<Series<'a>>,
}

impl<'a> Figure<'a> {
    /// A figure without series.
    pub fn new(id: impl Into<String>, title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Self { id: id.into(), title: title.into(), x, y, series: Vec::new() }
    }

    /// Adds a series.
    pub fn with(mut self, series: Series<'a>) -> Self {
        self.series.push(series);
        self
    }

    /// Whether every series is a line (such figures are interactive in a report).
    pub fn is_line_plot(&self) -> bool {
        self.series.iter().all(|s| s.kind == SeriesKind::Line)
    }

    /// The display data of the figure: series that share their x values are grouped, and each
    /// group is decimated once ([`decimate::union_indices`] for lines, [`decimate::grid_indices`]
    /// for points), so all its series are sampled at the same original indices.
    pub fn data(&self) -> FigureData {
        let mut groups: Vec<GroupData> = Vec::new();
        let mut members: Vec<Vec<&Series<'_>>> = Vec::new();
        for s in &self.series {
            match members
                .iter()
                .position(|m| same_x(&m[0].x, &s.x) && m[0].kind == s.kind && m[0].original == s.original)
            {
                Some(g) => members[g].push(s),
                None => members.push(vec![s]),
            }
        }
        for m in members {
            let n = m.iter().map(|s| s.len()).min().unwrap_or(0);
            let x = &m[0].x[..n];
            let index = match m[0].kind {
                SeriesKind::Line => {
                    let ys: Vec<&[f64]> = m.iter().map(|s| &s.y[..n]).collect();
                    decimate::union_indices(x, &ys, DISPLAY_BUCKETS)
                }
                SeriesKind::Points => {
                    let mut all: Vec<usize> = m
                        .iter()
                        .flat_map(|s| decimate::grid_indices(x, &s.y[..n], SCATTER_GRID.0, SCATTER_GRID.1))
                        .collect();
                    all.sort_unstable();
                    all.dedup();
                    all
                }
            };
            let (samples, original) = match &m[0].original {
                Some(o) => (o.samples, index.iter().map(|&i| o.rows[i]).collect()),
                None => (n, index.clone()),
            };
            groups.push(GroupData {
                samples,
                x: index.iter().map(|&i| x[i]).collect(),
                series: m
                    .iter()
                    .map(|s| SeriesData {
                        name: s.name.clone(),
                        kind: s.kind,
                        y: index.iter().map(|&i| s.y[i]).collect(),
                        source: s.source.clone(),
                        reference: s.reference,
                    })
                    .collect(),
                index: original,
            });
        }
        FigureData {
            id: self.id.clone(),
            title: self.title.clone(),
            x: self.x.clone(),
            y: self.y.clone(),
            interactive: self.is_line_plot(),
            groups,
        }
    }
}

/// Whether two x arrays are the same (the same slice, or equal values).
fn same_x(a: &[f64], b: &[f64]) -> bool {
    std::ptr::eq(a, b) || a == b
}

/// A figure's display data, embedded in a report as JSON (`<script type="application/json"
/// class="figure-data">`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureData {
    /// [`Figure::id`].
    pub id: String,
    /// [`Figure::title`].
    pub title: String,
    /// x axis.
    pub x: Axis,
    /// y axis.
    pub y: Axis,
    /// Drawn by uPlot in the report (all lines), else shown as the plotters SVG.
    pub interactive: bool,
    /// Groups of series sharing one x.
    pub groups: Vec<GroupData>,
}

/// Series that share one x, decimated together.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupData {
    /// Samples before decimation (the whole recording's rows, where the series' points were
    /// some of them).
    pub samples: usize,
    /// Index of each kept point in the original samples (the recording's rows), ascending.
    pub index: Vec<usize>,
    /// x of each kept point.
    pub x: Vec<f64>,
    /// The series.
    pub series: Vec<SeriesData>,
}

/// One series' kept points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeriesData {
    /// Legend entry.
    pub name: String,
    /// Line or points.
    pub kind: SeriesKind,
    /// y of each kept point.
    pub y: Vec<f64>,
    /// Recorded columns behind the series.
    pub source: Option<Source>,
    /// Drawn as a reference (wide, pale).
    pub reference: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_on_one_x_share_a_group() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let other: Vec<f64> = (0..5).map(f64::from).collect();
        let f = Figure::new("f", "F", Axis::new("time", "s"), Axis::new("v", "m/s"))
            .with(Series::line("a", &t[..], &t[..]))
            .with(Series::line("b", t.clone(), vec![1.0; 10]))
            .with(Series::line("c", &other[..], &other[..]));
        let d = f.data();
        assert_eq!(d.groups.len(), 2);
        assert_eq!(d.groups[0].series.len(), 2);
        assert_eq!(d.groups[0].index, (0..10).collect::<Vec<_>>());
        assert_eq!(d.groups[1].x, other);
        assert!(d.interactive);
        assert_eq!(Axis::new("SOC", "").title(), "SOC");
        assert_eq!(Axis::new("speed", "km/h").title(), "speed (km/h)");
    }
}
