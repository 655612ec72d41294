//! Recording a run: one row per time sample, one column per signal (struct of arrays).
//!
//! Interval quantities (forces, torques, powers, currents) are the mean over the step that ends at
//! the row's time; speeds, distance and SOC are the values at that time. Row 0 is the initial state.

use super::step::StepRecord;

/// A signal: column name (unit in the name), unit and how to read it off a step.
#[derive(Clone, Copy)]
pub struct Signal {
    /// Column name, e.g. `speed_mps`.
    pub name: &'static str,
    /// Unit, e.g. `m/s`.
    pub unit: &'static str,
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

/// A table row of [`SIGNALS`]: builds a [`Signal`] (no logic, just the row's four cells).
macro_rules! signals {
    ($list:ident, $doc:literal, $($name:literal, $unit:literal, $desc:literal, |$r:ident| $e:expr;)*) => {
        #[doc = $doc]
        pub const $list: &[Signal] = &[$(Signal { name: $name, unit: $unit, description: $desc, get: |$r| $e }),*];
    };
}

signals! {
    SIGNALS, "Every signal a run records, in column order.",
    "time_s", "s", "time", |r| r.time_s;
    "speed_ref_mps", "m/s", "reference (cycle) speed", |r| r.speed_ref_mps;
    "speed_mps", "m/s", "achieved speed", |r| r.speed_mps;
    "acceleration_mps2", "m/s^2", "mean acceleration over the step", |r| r.acceleration_mps2;
    "distance_m", "m", "distance travelled", |r| r.distance_m;
    "grade_rad", "rad", "road grade, uphill positive", |r| r.grade_rad;
    "force_rolling_n", "N", "rolling resistance", |r| r.forces.rolling_n;
    "force_aero_n", "N", "aerodynamic drag", |r| r.forces.aero_n;
    "force_grade_n", "N", "grade force", |r| r.forces.grade_n;
    "force_inertia_n", "N", "inertial force m_e*a", |r| r.force_inertia_n;
    "force_wheel_n", "N", "total wheel force demanded (powertrain + friction brakes)", |r| r.force_wheel_n;
    "force_friction_brake_n", "N", "friction-brake force (negative)", |r| r.force_friction_brake_n;
    "wheel_torque_nm", "N*m", "powertrain torque at the wheels", |r| r.wheel_torque_nm;
    "wheel_speed_radps", "rad/s", "wheel speed", |r| r.wheel_speed_radps;
    "motor_torque_nm", "N*m", "motor shaft torque", |r| r.motor_torque_nm;
    "motor_speed_radps", "rad/s", "motor speed", |r| r.motor_speed_radps;
    "power_wheel_w", "W", "total wheel power demanded", |r| r.power_wheel_w;
    "power_motor_shaft_w", "W", "motor shaft power", |r| r.power_motor_shaft_w;
    "power_motor_electrical_w", "W", "motor electrical power", |r| r.power_motor_electrical_w;
    "power_dc_bus_w", "W", "converter DC-side power", |r| r.power_dc_bus_w;
    "power_auxiliary_w", "W", "auxiliary loads", |r| r.power_auxiliary_w;
    "power_battery_w", "W", "battery terminal power (discharge positive)", |r| r.power_battery_w;
    "power_friction_brake_w", "W", "friction-brake dissipation", |r| r.power_friction_brake_w;
    "battery_current_a", "A", "battery terminal current (discharge positive)", |r| r.battery_current_a;
    "battery_voltage_v", "V", "battery terminal voltage", |r| r.battery_voltage_v;
    "battery_ocv_v", "V", "battery open-circuit voltage", |r| r.battery_ocv_v;
    "soc", "1", "state of charge at the end of the step", |r| r.soc;
    "limits", "bits", "active limits: 1 motor torque/power, 2 motor speed, 4 battery, 8 friction brakes, 16 regen inhibited, 32 breakaway", |r| f64::from(r.limits.bits());
}

signals! {
    DYNAMIC_SIGNALS, "The signals only the dynamic mode has, recorded after [`SIGNALS`].",
    "throttle", "1", "throttle pedal", |r| r.throttle;
    "brake", "1", "brake pedal", |r| r.brake;
    "winding_current_1_a", "A", "armature / series / d-axis current", |r| r.winding_current_1_a;
    "winding_current_2_a", "A", "field / q-axis current", |r| r.winding_current_2_a;
    "duty_1", "1", "converter duty, armature / d", |r| r.duty_1;
    "duty_2", "1", "converter duty, field / q", |r| r.duty_2;
}

/// Receives each step of a run. `()` records nothing (and costs nothing).
pub trait Recorder {
    /// Called with the initial state and after every step.
    fn record(&mut self, step: &StepRecord);
}

impl Recorder for () {
    #[inline(always)]
    fn record(&mut self, _step: &StepRecord) {}
}

/// Two recorders fed the same steps (a time series and a progress bar).
impl<A: Recorder, B: Recorder> Recorder for (&mut A, &mut B) {
    #[inline(always)]
    fn record(&mut self, step: &StepRecord) {
        self.0.record(step);
        self.1.record(step);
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
