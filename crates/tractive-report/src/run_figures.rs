//! The figures of one run, built from its recorded columns (`tractive::sim::SIGNALS`, and
//! `DYNAMIC_SIGNALS` for a dynamic run: pedals, winding currents, duties), in display units:
//! km/h, rpm, kW, % and, for runs longer than three hours, time in hours. [`Columns`] is what
//! other reports (`compare`) build their figures from.
//!
//! Every line series borrows or scales one recorded column and says so ([`Source`]), so its
//! numbers can be checked against the time-series file.

use std::borrow::Cow;

use tractive::machines::Envelope;
use tractive::sim::{DYNAMIC_SIGNALS, TimeSeries};
use tractive::units::{KMH_PER_MPS, RADPS_PER_RPM};

use crate::ReportError;
use crate::figure::{Axis, Figure, Original, Scaled, Series, Source};
use crate::recorder::Rows;

/// Runs longer than this (s) are plotted over hours instead of seconds.
pub const HOURS_ABOVE_S: f64 = 3.0 * 3600.0;

/// The plotted time per second for a run spanning `span_s`: 1 (seconds), or 1/3600 (hours)
/// past [`HOURS_ABOVE_S`].
pub fn time_factor(span_s: f64) -> f64 {
    if span_s > HOURS_ABOVE_S { 1.0 / 3600.0 } else { 1.0 }
}

/// Reads columns of a time series as display series over a shared time axis.
pub struct Columns<'a> {
    ts: &'a TimeSeries,
    rows: Rows<'a>,
    time: Cow<'a, [f64]>,
    time_scale: Scaled,
    run: Option<String>,
    /// The time axis (seconds or hours).
    pub time_axis: Axis,
}

impl<'a> Columns<'a> {
    /// The time axis of `rows`: seconds, or hours past [`HOURS_ABOVE_S`].
    pub fn new(rows: impl Into<Rows<'a>>) -> Result<Self, ReportError> {
        let rows = rows.into();
        let t = column(rows.series(), "time_s")?;
        let span = match (t.first(), t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        };
        let factor = time_factor(span);
        Self::with_time(rows, if factor == 1.0 { "s" } else { "h" }, factor)
    }

    /// The columns of `rows` on the time axis of `other`, so both can share a figure.
    pub fn on_time_axis_of(rows: impl Into<Rows<'a>>, other: &Columns<'_>) -> Result<Self, ReportError> {
        Self::with_time(rows.into(), &other.time_axis.unit, other.time_scale.factor)
    }

    fn with_time(rows: Rows<'a>, unit: &str, factor: f64) -> Result<Self, ReportError> {
        let ts = rows.series();
        let t = column(ts, "time_s")?;
        let time_scale = Scaled { column: "time_s".into(), factor };
        let time = if factor == 1.0 { Cow::Borrowed(t) } else { Cow::Owned(time_scale.apply(t)) };
        Ok(Self { ts, rows, time, time_scale, run: None, time_axis: Axis::new("time", unit) })
    }

    /// The kept rows' original row numbers, for a series over them.
    fn original(&self) -> Option<Original<'a>> {
        self.rows.original().map(|r| Original { rows: Cow::Borrowed(r), samples: self.rows.samples() })
    }

    /// The same columns, their series' sources naming the recorded time series `run`
    /// ([`Source::run`]).
    pub fn of_run(mut self, run: &str) -> Self {
        self.run = Some(run.to_owned());
        self
    }

    fn source(&self, x: Scaled, y: Scaled) -> Source {
        Source { run: self.run.clone(), x, y }
    }

    /// A line of column `name` × `factor` over time.
    pub fn line(&self, legend: &str, name: &str, factor: f64) -> Result<Series<'a>, ReportError> {
        let col = column(self.ts, name)?;
        let y_scale = Scaled { column: name.into(), factor };
        let y = if factor == 1.0 { Cow::Borrowed(col) } else { Cow::Owned(y_scale.apply(col)) };
        Ok(Series::line(legend, self.time.clone(), y)
            .with_source(self.source(self.time_scale.clone(), y_scale))
            .with_original(self.original()))
    }

    /// One point per sample: column `x` × `x_factor` against column `y` × `y_factor` (of a
    /// decimated recording, the points it kept for this pair if it kept them apart).
    pub fn points(
        &self,
        legend: &str,
        (x, x_factor): (&str, f64),
        (y, y_factor): (&str, f64),
    ) -> Result<Series<'a>, ReportError> {
        let x_scale = Scaled { column: x.into(), factor: x_factor };
        let y_scale = Scaled { column: y.into(), factor: y_factor };
        let (xs, ys, original) = match self.rows.scatter(x, y) {
            Some(p) => (
                x_scale.apply(&p.x),
                y_scale.apply(&p.y),
                Some(Original { rows: Cow::Borrowed(&p.rows[..]), samples: self.rows.samples() }),
            ),
            None => (x_scale.apply(column(self.ts, x)?), y_scale.apply(column(self.ts, y)?), self.original()),
        };
        Ok(Series::points(legend, xs, ys).with_source(self.source(x_scale, y_scale)).with_original(original))
    }

    /// A time figure with one line per `(legend, column, factor)`.
    pub fn figure(
        &self,
        id: &str,
        title: &str,
        y: Axis,
        lines: &[(&str, &str, f64)],
    ) -> Result<Figure<'a>, ReportError> {
        let mut f = Figure::new(id, title, self.time_axis.clone(), y);
        for (legend, name, factor) in lines {
            f = f.with(self.line(legend, name, *factor)?);
        }
        Ok(f)
    }
}

/// A time figure overlaying runs: for each `(legend, column, factor)` one line per
/// `(run legend, columns)`, legended `legend, run` (or just `run` where there is one line).
/// The runs' columns should share their time axis ([`Columns::on_time_axis_of`]).
pub fn overlay_figure<'a>(
    id: &str,
    title: &str,
    y: Axis,
    runs: &[(&str, &Columns<'a>)],
    lines: &[(&str, &str, f64)],
) -> Result<Figure<'a>, ReportError> {
    let time = runs.first().map_or_else(|| Axis::new("time", "s"), |(_, c)| c.time_axis.clone());
    let mut f = Figure::new(id, title, time, y);
    for (legend, name, factor) in lines {
        for (run, c) in runs {
            let name_in_legend =
                if lines.len() == 1 { (*run).to_owned() } else { format!("{legend}, {run}") };
            f = f.with(c.line(&name_in_legend, name, *factor)?);
        }
    }
    Ok(f)
}

fn column<'a>(ts: &'a TimeSeries, name: &str) -> Result<&'a [f64], ReportError> {
    ts.column(name).ok_or_else(|| ReportError::MissingColumn(name.to_owned()))
}

/// rpm per rad/s.
const RPM_PER_RADPS: f64 = 1.0 / RADPS_PER_RPM;

/// The figures of a run, in report order; a dynamic run's series adds [`dynamic_figures`].
/// `envelope` adds the motor's torque limits to the operating-point plot.
pub fn run_figures<'a>(
    rows: impl Into<Rows<'a>>,
    envelope: Option<&Envelope>,
) -> Result<Vec<Figure<'a>>, ReportError> {
    let c = Columns::new(rows)?;
    let ts = c.ts;
    let speed = Figure::new(
        "speed",
        "Vehicle speed against the cycle",
        c.time_axis.clone(),
        Axis::new("speed", "km/h"),
    )
    .with(c.line("reference (cycle)", "speed_ref_mps", KMH_PER_MPS)?.as_reference())
    .with(c.line("achieved", "speed_mps", KMH_PER_MPS)?);
    let mut figures = vec![
        speed,
        c.figure(
            "acceleration",
            "Acceleration (mean over each step)",
            Axis::new("acceleration", "m/s²"),
            &[("acceleration", "acceleration_mps2", 1.0)],
        )?,
        c.figure(
            "forces",
            "Road-load forces and friction brake at the wheels",
            Axis::new("force", "N"),
            &[
                ("rolling", "force_rolling_n", 1.0),
                ("aerodynamic", "force_aero_n", 1.0),
                ("grade", "force_grade_n", 1.0),
                ("inertia m_e·a", "force_inertia_n", 1.0),
                ("friction brake", "force_friction_brake_n", 1.0),
                ("total demand", "force_wheel_n", 1.0),
            ],
        )?,
        c.figure(
            "motor_torque",
            "Motor shaft torque",
            Axis::new("torque", "N·m"),
            &[("motor torque", "motor_torque_nm", 1.0)],
        )?,
        c.figure(
            "motor_speed",
            "Motor speed",
            Axis::new("speed", "rpm"),
            &[("motor speed", "motor_speed_radps", RPM_PER_RADPS)],
        )?,
        operating_points(&[("operating points", &c)], envelope)?,
        c.figure(
            "battery_current",
            "Battery current (discharge positive)",
            Axis::new("current", "A"),
            &[("terminal current", "battery_current_a", 1.0)],
        )?,
        c.figure(
            "battery_voltage",
            "Battery voltage",
            Axis::new("voltage", "V"),
            &[("terminal voltage", "battery_voltage_v", 1.0), ("open-circuit voltage", "battery_ocv_v", 1.0)],
        )?,
        c.figure("soc", "State of charge", Axis::new("SOC", "%"), &[("SOC", "soc", 100.0)])?,
        c.figure(
            "power",
            "Power at each interface (traction positive)",
            Axis::new("power", "kW"),
            &[
                ("wheels (total demand)", "power_wheel_w", 1e-3),
                ("motor shaft", "power_motor_shaft_w", 1e-3),
                ("motor electrical", "power_motor_electrical_w", 1e-3),
                ("DC bus", "power_dc_bus_w", 1e-3),
                ("battery terminals", "power_battery_w", 1e-3),
            ],
        )?,
    ];
    if has_dynamic_signals(ts) {
        figures.extend(dynamic_figures(&c)?);
    }
    Ok(figures)
}

/// Motor torque against speed, one point per step of each `(legend, run)`, over the envelope's
/// limits if known.
pub fn operating_points<'a>(
    runs: &[(&str, &Columns<'a>)],
    envelope: Option<&Envelope>,
) -> Result<Figure<'a>, ReportError> {
    let mut f = Figure::new(
        "operating_points",
        "Motor operating points",
        Axis::new("motor speed", "rpm"),
        Axis::new("torque", "N·m"),
    );
    for (legend, c) in runs {
        f = f.with(c.points(legend, ("motor_speed_radps", RPM_PER_RADPS), ("motor_torque_nm", 1.0))?);
    }
    if let Some(e) = envelope {
        const N: usize = 200;
        let w: Vec<f64> = (0..=N).map(|i| e.max_speed_radps * i as f64 / N as f64).collect();
        let rpm: Vec<f64> = w.iter().map(|w| w * RPM_PER_RADPS).collect();
        let motoring: Vec<f64> = w.iter().map(|&w| e.max_motoring_torque_nm(w)).collect();
        let regen: Vec<f64> = w.iter().map(|&w| -e.max_regen_torque_nm(w)).collect();
        f = f.with(Series::line("motoring limit", rpm.clone(), motoring)).with(Series::line(
            "regeneration limit",
            rpm,
            regen,
        ));
    }
    Ok(f)
}

/// Whether `ts` holds the dynamic mode's own signals (`tractive::sim::DYNAMIC_SIGNALS`).
pub fn has_dynamic_signals(ts: &TimeSeries) -> bool {
    DYNAMIC_SIGNALS.iter().all(|s| ts.column(s.name).is_some())
}

/// The winding-current and duty columns of a dynamic series that are zero throughout: signals
/// the vehicle's machine model does not resolve (an efficiency-map machine has no windings).
pub fn unresolved_dynamic_signals(ts: &TimeSeries) -> Vec<&'static str> {
    ["winding_current_1_a", "winding_current_2_a", "duty_1", "duty_2"]
        .into_iter()
        .filter(|c| ts.column(c).is_some_and(|x| x.iter().all(|v| *v == 0.0)))
        .collect()
}

/// A note on [`unresolved_dynamic_signals`] for a report, if there are any.
pub fn unresolved_note(ts: &TimeSeries) -> Option<String> {
    let idle = unresolved_dynamic_signals(ts);
    (!idle.is_empty()).then(|| {
        format!(
            "{} stay zero throughout: this vehicle's machine model does not resolve them \
             (an efficiency-map machine has no windings or converter duties).",
            idle.join(", ")
        )
    })
}

/// The figures of the dynamic mode's own signals: the driver's pedals, the machine's winding
/// currents and the converter's duty cycles (pedals and duties in %).
pub fn dynamic_figures<'a>(c: &Columns<'a>) -> Result<Vec<Figure<'a>>, ReportError> {
    Ok(vec![
        c.figure(
            "pedals",
            "Driver pedals",
            Axis::new("pedal", "%"),
            &[("throttle", "throttle", 100.0), ("brake", "brake", 100.0)],
        )?,
        c.figure(
            "winding_currents",
            "Machine winding currents",
            Axis::new("current", "A"),
            &[
                ("winding 1 (armature / series / d-axis)", "winding_current_1_a", 1.0),
                ("winding 2 (field / q-axis)", "winding_current_2_a", 1.0),
            ],
        )?,
        c.figure(
            "duties",
            "Converter duty cycles",
            Axis::new("duty", "%"),
            &[("duty 1 (armature / d)", "duty_1", 100.0), ("duty 2 (field / q)", "duty_2", 100.0)],
        )?,
    ])
}
