//! Recording a run: one row per recorded time, one column per signal (struct of arrays).
//!
//! The recording rule, the same in both modes (`docs/timeseries.md`, per column): a row at `t_k`
//! describes the interval `(t_{k−1}, t_k]` since the previous row (row 0: the initial state), and
//! each column is one [`SignalKind`]:
//! - [`SignalKind::State`] — a state (time, speed, distance, SOC, winding currents) at `t_k`;
//! - [`SignalKind::Mean`] — a power, the interval's mean, so `Σ P·Δt` over the rows equals the
//!   energy ledger exactly: in the quasi-static mode each step's power (constant over the step by
//!   the model), in the dynamic mode `ΔE/Δt` of the plant's integrated energy channels between
//!   the recorded rows, whatever the sampling;
//! - [`SignalKind::Flow`] — any other flow (forces, torques, speeds of the operating point,
//!   currents, voltages, acceleration): the quasi-static step's operating point (constant over
//!   the step by the model), the dynamic mode's instant at `t_k`;
//! - [`SignalKind::Held`] — a command or input held over the last step (grade, pedals, duties,
//!   limit flags).

use super::step::StepRecord;

/// What a column's value at row `t_k` stands for (the recording rule, module header).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignalKind {
    /// A state at `t_k`.
    State,
    /// The mean over `(t_{k−1}, t_k]` (powers: `Σ P·Δt` is the ledger).
    Mean,
    /// The operating point of the step (quasi-static), the instant `t_k` (dynamic).
    Flow,
    /// A command or input held over the last step.
    Held,
}

impl SignalKind {
    /// `state`, `mean`, `flow` or `held`, as `docs/timeseries.md` names them.
    pub fn name(self) -> &'static str {
        match self {
            Self::State => "state",
            Self::Mean => "mean",
            Self::Flow => "flow",
            Self::Held => "held",
        }
    }
}

/// A signal: column name (unit in the name), unit, kind and how to read it off a step.
#[derive(Clone, Copy)]
pub struct Signal {
    /// Column name, e.g. `speed_mps`.
    pub name: &'static str,
    /// Unit, e.g. `m/s`.
    pub unit: &'static str,
    /// What its value at a row stands for.
    pub kind: SignalKind,
    /// What it is.
    pub description: &'static str,
    get: fn(&StepRecord) -> f64,
}

impl std::fmt::Debug for Signal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} [{}]", self.name, self.unit)
    }
}

impl PartialEq for Signal {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Signal {
    /// Reads the signal off a step.
    #[inline]
    pub fn value(&self, r: &StepRecord) -> f64 {
        (self.get)(r)
    }
}

/// A table row of [`SIGNALS`]: builds a [`Signal`] (no logic, just the row's five cells).
macro_rules! signals {
    ($list:ident, $doc:literal, $($name:literal, $unit:literal, $kind:ident, $desc:literal, |$r:ident| $e:expr;)*) => {
        #[doc = $doc]
        pub const $list: &[Signal] = &[$(Signal {
            name: $name, unit: $unit, kind: SignalKind::$kind, description: $desc, get: |$r| $e
        }),*];
    };
}

signals! {
    SIGNALS, "Every signal a run records, in column order.",
    "time_s", "s", State, "time at the end of the interval the row describes", |r| r.time_s;
    "speed_ref_mps", "m/s", State, "reference (cycle) speed", |r| r.speed_ref_mps;
    "speed_mps", "m/s", State, "achieved speed", |r| r.speed_mps;
    "acceleration_mps2", "m/s^2", Flow, "acceleration (quasi-static: the step's mean)", |r| r.acceleration_mps2;
    "distance_m", "m", State, "distance travelled", |r| r.distance_m;
    "grade_rad", "rad", Held, "road grade over the step, uphill positive", |r| r.grade_rad;
    "force_rolling_n", "N", Flow, "rolling resistance", |r| r.forces.rolling_n;
    "force_aero_n", "N", Flow, "aerodynamic drag", |r| r.forces.aero_n;
    "force_grade_n", "N", Flow, "grade force", |r| r.forces.grade_n;
    "force_inertia_n", "N", Flow, "inertial force m_e*a", |r| r.force_inertia_n;
    "force_wheel_n", "N", Flow, "total wheel force demanded (powertrain + friction brakes)", |r| r.force_wheel_n;
    "force_friction_brake_n", "N", Flow, "friction-brake force (negative)", |r| r.force_friction_brake_n;
    "wheel_torque_nm", "N*m", Flow, "powertrain torque at the wheels", |r| r.wheel_torque_nm;
    "wheel_speed_radps", "rad/s", Flow, "wheel speed (quasi-static: at the step's mean speed)", |r| r.wheel_speed_radps;
    "motor_torque_nm", "N*m", Flow, "motor shaft torque", |r| r.motor_torque_nm;
    "motor_speed_radps", "rad/s", Flow, "motor speed (quasi-static: at the step's mean speed)", |r| r.motor_speed_radps;
    "power_wheel_w", "W", Mean, "total wheel power demanded", |r| r.power_wheel_w;
    "power_motor_shaft_w", "W", Mean, "motor shaft power", |r| r.power_motor_shaft_w;
    "power_motor_electrical_w", "W", Mean, "motor electrical power", |r| r.power_motor_electrical_w;
    "power_dc_bus_w", "W", Mean, "converter DC-side power", |r| r.power_dc_bus_w;
    "power_auxiliary_w", "W", Mean, "auxiliary loads", |r| r.power_auxiliary_w;
    "power_battery_w", "W", Mean, "battery terminal power (discharge positive)", |r| r.power_battery_w;
    "power_friction_brake_w", "W", Mean, "friction-brake dissipation", |r| r.power_friction_brake_w;
    "battery_current_a", "A", Flow, "battery terminal current (discharge positive)", |r| r.battery_current_a;
    "battery_voltage_v", "V", Flow, "battery terminal voltage", |r| r.battery_voltage_v;
    "battery_ocv_v", "V", Flow, "battery open-circuit voltage", |r| r.battery_ocv_v;
    "soc", "1", State, "state of charge", |r| r.soc;
    "limits", "bits", Held, "active limits: 1 motor torque/power, 2 motor speed, 4 battery, 8 friction brakes, 16 regen inhibited, 32 breakaway, 64 adhesion", |r| f64::from(r.limits.bits());
}

signals! {
    DYNAMIC_SIGNALS, "The signals only the dynamic mode has, recorded after [`SIGNALS`].",
    "throttle", "1", Held, "throttle pedal", |r| r.throttle;
    "brake", "1", Held, "brake pedal", |r| r.brake;
    "winding_current_1_a", "A", State, "armature / series / d-axis current", |r| r.winding_current_1_a;
    "winding_current_2_a", "A", State, "field / q-axis current", |r| r.winding_current_2_a;
    "duty_1", "1", Held, "converter duty, armature / d", |r| r.duty_1;
    "duty_2", "1", Held, "converter duty, field / q", |r| r.duty_2;
}

/// Receives each step of a run. `()` records nothing (and costs nothing).
pub trait Recorder {
    /// Called with the initial state and after every step.
    fn record(&mut self, step: &StepRecord);

    /// Whether it takes rows at all: `false` lets a quasi-static run take its lean kernel, which
    /// builds no rows (`sim/fast_step.rs`).
    fn wants_rows(&self) -> bool {
        true
    }
}

impl Recorder for () {
    #[inline(always)]
    fn record(&mut self, _step: &StepRecord) {}

    #[inline(always)]
    fn wants_rows(&self) -> bool {
        false
    }
}

/// Two recorders fed the same steps (a time series and a progress bar).
impl<A: Recorder, B: Recorder> Recorder for (&mut A, &mut B) {
    #[inline(always)]
    fn record(&mut self, step: &StepRecord) {
        self.0.record(step);
        self.1.record(step);
    }

    fn wants_rows(&self) -> bool {
        self.0.wants_rows() || self.1.wants_rows()
    }
}

/// A full time series, one column per signal.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimeSeries {
    signals: Vec<&'static Signal>,
    columns: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// An empty quasi-static series (every signal of [`SIGNALS`]) with room for `rows` samples.
    pub fn with_capacity(rows: usize) -> Self {
        Self::with_signals(SIGNALS.iter().collect(), rows)
    }

    /// An empty dynamic series ([`SIGNALS`] then [`DYNAMIC_SIGNALS`]).
    pub fn dynamic(rows: usize) -> Self {
        Self::with_signals(SIGNALS.iter().chain(DYNAMIC_SIGNALS).collect(), rows)
    }

    fn with_signals(signals: Vec<&'static Signal>, rows: usize) -> Self {
        let columns = signals.iter().map(|_| Vec::with_capacity(rows)).collect();
        Self { signals, columns }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A column by signal name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.signals.iter().position(|s| s.name == name).map(|i| self.columns[i].as_slice())
    }

    /// All columns with their signals, in order.
    pub fn columns(&self) -> impl Iterator<Item = (&'static Signal, &[f64])> {
        self.signals.iter().copied().zip(self.columns.iter().map(Vec::as_slice))
    }
}

impl Recorder for TimeSeries {
    fn record(&mut self, step: &StepRecord) {
        if self.signals.is_empty() {
            *self = Self::with_capacity(0);
        }
        for (col, sig) in self.columns.iter_mut().zip(&self.signals) {
            col.push(sig.value(step));
        }
    }
}
