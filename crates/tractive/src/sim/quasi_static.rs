//! The quasi-static (backward) simulation: a plain value holding a vehicle and its state, stepped
//! one interval at a time (as a real-time loop or an FMU's `do_step` would) or run over a whole
//! drive cycle. `Clone + Send`: sweeps clone it and run copies on other threads.
//!
//! The step physics is in [`super::step`]; this file keeps the state, the energy ledger and the
//! statistics a summary needs, without allocating per step.
//!
//! Two kernels step a run ([`QuasiStaticOptions`]): the reference step ([`super::step`]:
//! breakaway check, the chain evaluated, bisection when a limit binds, a full [`StepRecord`]),
//! which every recorded run takes, and, for a run whose recorder takes no rows (`()`: sweeps,
//! batches, range estimates, Python's sweep), [`Kernel::Fast`]: the same chain evaluated once at
//! the trace's speed without a record (`fast_step.rs`), and the reference step for any step where
//! something could bind. Both book the step through one function (`book`: per step `ΔE_x = P_x·Δt`
//! for every ledger channel, the statistics, `SOC` by coulomb counting), so their figures are the
//! same bit for bit (tests/fast_kernel.rs).

use super::fast_step::{Booked, fast_step};
use super::ledger::EnergyLedger;
use super::record::Recorder;
use super::step::{Limits, StepRecord, Trial, solve_step};
use crate::battery::{BatteryLimit, PackState};
use crate::cycle::DriveCycle;
use crate::params::ParamError;
use crate::vehicle::Vehicle;

/// Speed error above which a sample counts as a trace miss, m/s.
pub const TRACE_MISS_TOLERANCE_MPS: f64 = 0.01;

/// Running statistics of a simulation (peaks, trace miss, limits), plain data.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunStats {
    /// Time simulated, s.
    pub duration_s: f64,
    /// Distance achieved, m.
    pub distance_m: f64,
    /// Time with `|v − v_ref| > TRACE_MISS_TOLERANCE_MPS`, s.
    pub trace_miss_s: f64,
    /// Largest `|v − v_ref|`, m/s.
    pub trace_miss_max_mps: f64,
    /// Time with the battery at a limit, s.
    pub battery_limited_s: f64,
    /// Time with the motor at its envelope, s.
    pub motor_limited_s: f64,
    /// Time the friction brakes were at capacity, s.
    pub brakes_limited_s: f64,
    /// Peak discharge current, A.
    pub peak_discharge_current_a: f64,
    /// Peak charge current (magnitude), A.
    pub peak_charge_current_a: f64,
    /// Peak battery discharge power, W.
    pub peak_discharge_power_w: f64,
    /// Peak battery charge power (magnitude), W.
    pub peak_charge_power_w: f64,
    /// Peak motor shaft power, W.
    pub peak_motor_power_w: f64,
    /// Peak motor torque, N·m.
    pub peak_motor_torque_nm: f64,
    /// Lowest terminal voltage, V.
    pub min_voltage_v: f64,
    /// First time SOC reached the floor, s.
    pub soc_min_reached_s: Option<f64>,
    /// Distance at which SOC reached the floor, m.
    pub soc_min_reached_distance_m: Option<f64>,
    /// When the battery was empty and the run stopped, s: the start of the first step the pack
    /// could not finish (its charge would go below zero).
    pub battery_empty_at_s: Option<f64>,
    /// When the pack reached its cut-off and the run stopped, s: the start of the first step in
    /// which the pack, held at its voltage floor (`min_voltage_v`) or at the peak of its P(I)
    /// curve, could not carry the vehicle even at the lowest speed the step could end at — at
    /// rest, what it draws standing still (the machine's holding power, e.g. a wound field, and
    /// the auxiliaries). The step is not taken.
    pub battery_cutoff_at_s: Option<f64>,
    /// The limit that cut the pack off: [`BatteryLimit::MinVoltage`], [`BatteryLimit::MaxPower`]
    /// (or, for an absurd standing load, [`BatteryLimit::DischargeCurrent`]).
    pub battery_cutoff: Option<BatteryLimit>,
}

impl RunStats {
    /// Whether the battery stopped the run (empty or at its cut-off).
    pub fn battery_stopped(&self) -> bool {
        self.battery_empty_at_s.is_some() || self.battery_cutoff_at_s.is_some()
    }
}

/// The state of a quasi-static simulation between steps. Plain data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimState {
    /// Time, s.
    pub time_s: f64,
    /// Achieved speed, m/s.
    pub speed_mps: f64,
    /// Battery state.
    pub battery: PackState,
    /// Energies so far.
    pub ledger: EnergyLedger,
    /// Statistics so far.
    pub stats: RunStats,
    /// Speed at the start, m/s (for ΔE_kinetic).
    pub initial_speed_mps: f64,
    /// SOC at the start.
    pub initial_soc: f64,
}

/// A quasi-static simulation of one vehicle.
#[derive(Debug, Clone)]
pub struct QuasiStatic {
    vehicle: Vehicle,
    state: SimState,
    trial: Trial,
    probe: Trial,
    options: QuasiStaticOptions,
    counts: KernelCounts,
}

/// Which step a run without a recorder takes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Kernel {
    /// The lean step (`fast_step.rs`) wherever nothing binds, the reference step elsewhere; the
    /// same figures bit for bit (tests/fast_kernel.rs).
    #[default]
    Fast,
    /// The reference step (`step.rs`) at every step, as a recorded run takes.
    Reference,
}

/// Options of a [`QuasiStatic`] simulation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QuasiStaticOptions {
    /// The kernel of runs without a recorder.
    pub kernel: Kernel,
}

/// Steps taken by each kernel since the simulation was built (for tests and benchmarks: which
/// path ran).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct KernelCounts {
    /// Steps the lean step took.
    pub fast: u64,
    /// Steps the reference step took.
    pub full: u64,
}

impl QuasiStatic {
    /// A simulation at rest at `t = 0`, SOC `soc0` (default: the battery's initial SOC).
    pub fn new(vehicle: Vehicle, soc0: Option<f64>) -> Result<Self, ParamError> {
        let battery = vehicle.battery.initial_state(soc0)?;
        let mut stats = RunStats { min_voltage_v: f64::INFINITY, ..RunStats::default() };
        if battery.soc <= vehicle.battery.soc_min() {
            stats.soc_min_reached_s = Some(0.0);
            stats.soc_min_reached_distance_m = Some(0.0);
        }
        Ok(Self {
            vehicle,
            state: SimState {
                time_s: 0.0,
                speed_mps: 0.0,
                battery,
                ledger: EnergyLedger::default(),
                stats,
                initial_speed_mps: 0.0,
                initial_soc: battery.soc,
            },
            trial: Trial::default(),
            probe: Trial::default(),
            options: QuasiStaticOptions::default(),
            counts: KernelCounts::default(),
        })
    }

    /// Back to the state `QuasiStatic::new(vehicle, soc0)` would give, keeping the vehicle (no
    /// allocation: sweeps and range estimates reuse one simulation).
    pub fn reset(&mut self, soc0: Option<f64>) -> Result<(), ParamError> {
        let fresh_battery = self.vehicle.battery.initial_state(soc0)?;
        let mut stats = RunStats { min_voltage_v: f64::INFINITY, ..RunStats::default() };
        if fresh_battery.soc <= self.vehicle.battery.soc_min() {
            stats.soc_min_reached_s = Some(0.0);
            stats.soc_min_reached_distance_m = Some(0.0);
        }
        self.state = SimState {
            time_s: 0.0,
            speed_mps: 0.0,
            battery: fresh_battery,
            ledger: EnergyLedger::default(),
            stats,
            initial_speed_mps: 0.0,
            initial_soc: fresh_battery.soc,
        };
        Ok(())
    }

    /// The options.
    pub fn options(&self) -> QuasiStaticOptions {
        self.options
    }

    /// Sets the options (e.g. [`Kernel::Reference`] to check the lean kernel against).
    pub fn set_options(&mut self, options: QuasiStaticOptions) {
        self.options = options;
    }

    /// Steps taken by each kernel since the simulation was built.
    pub fn kernel_counts(&self) -> KernelCounts {
        self.counts
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The state.
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// Sets time and speed (e.g. to a cycle's first sample) before the first step.
    pub fn reset_motion(&mut self, time_s: f64, speed_mps: f64) {
        self.state.time_s = time_s;
        self.state.speed_mps = speed_mps;
        self.state.initial_speed_mps = speed_mps;
    }

    /// The record of the current state with no power flowing (row 0 of a time series).
    pub fn initial_record(&self, speed_ref_mps: f64, grade_rad: f64) -> StepRecord {
        let s = &self.state;
        let ocv = self.vehicle.battery.open_circuit_voltage_v(&s.battery);
        StepRecord {
            time_s: s.time_s,
            speed_ref_mps,
            speed_mps: s.speed_mps,
            mean_speed_mps: s.speed_mps,
            grade_rad,
            soc: s.battery.soc,
            battery_voltage_v: ocv,
            battery_ocv_v: ocv,
            distance_m: s.stats.distance_m,
            ..StepRecord::default()
        }
    }

    /// Advances one step of `dt_s` towards `target_speed_mps` on grade `grade_rad` and returns
    /// what happened in it. When the battery cannot finish the step (empty), the step is not
    /// taken: the state stays and `state().stats.battery_empty_at_s` says when; the same when the
    /// pack is at its cut-off (`state().stats.battery_cutoff_at_s`).
    pub fn step(&mut self, target_speed_mps: f64, grade_rad: f64, dt_s: f64) -> StepRecord {
        *self.advance(target_speed_mps, grade_rad, dt_s)
    }

    /// As [`Self::step`], returning the record by reference (no copy in the hot loop). Always
    /// the reference step (`step.rs`), whatever the kernel: the record is complete.
    pub fn advance(&mut self, target_speed_mps: f64, grade_rad: f64, dt_s: f64) -> &StepRecord {
        let veh = &self.vehicle;
        let s = &mut self.state;
        let p_aux = veh.auxiliaries.power_w(s.time_s + 0.5 * dt_s);
        solve_step(
            veh,
            &s.battery,
            s.speed_mps,
            target_speed_mps,
            grade_rad,
            dt_s,
            p_aux,
            &mut self.trial,
            &mut self.probe,
        );
        self.counts.full += 1;
        let sol = self.trial.battery;
        let rec = &mut self.trial.rec;
        let booked = Booked {
            battery: sol,
            forces: rec.forces,
            speed_mps: rec.speed_mps,
            mean_speed_mps: rec.mean_speed_mps,
            motor_torque_nm: rec.motor_torque_nm,
            power_wheel_w: rec.power_wheel_w,
            power_wheel_powertrain_w: rec.power_wheel_powertrain_w,
            power_motor_shaft_w: rec.power_motor_shaft_w,
            power_motor_electrical_w: rec.power_motor_electrical_w,
            power_dc_bus_w: rec.power_dc_bus_w,
            power_auxiliary_w: rec.power_auxiliary_w,
            power_friction_brake_w: rec.power_friction_brake_w,
            limits: rec.limits,
        };
        if !book::<false>(veh, s, &booked, target_speed_mps, dt_s, self.trial.short_traction) {
            return rec;
        }
        rec.time_s = s.time_s;
        rec.speed_ref_mps = target_speed_mps;
        rec.distance_m = s.stats.distance_m;
        rec.power_battery_w = sol.power_w;
        rec.power_battery_internal_w = sol.power_w + sol.loss_w;
        rec.power_battery_loss_w = sol.loss_w;
        rec.battery_current_a = sol.current_a;
        rec.battery_voltage_v = sol.voltage_v;
        rec.battery_ocv_v = sol.open_circuit_voltage_v;
        rec.soc = s.battery.soc;
        rec
    }

    /// As [`Self::advance`] without the record: the lean step (`fast_step.rs`) when nothing
    /// binds, else the reference step; the same state either way (bit for bit). With
    /// [`Kernel::Reference`] always the reference step.
    #[inline]
    pub fn advance_unrecorded(&mut self, target_speed_mps: f64, grade_rad: f64, dt_s: f64) {
        if self.options.kernel == Kernel::Fast {
            let veh = &self.vehicle;
            let s = &mut self.state;
            let p_aux = veh.auxiliaries.power_w(s.time_s + 0.5 * dt_s);
            let pack = veh.battery.at(&s.battery);
            if let Some(b) =
                fast_step(veh, &s.battery, &pack, s.speed_mps, target_speed_mps, grade_rad, dt_s, p_aux)
            {
                self.counts.fast += 1;
                book::<true>(veh, s, &b, target_speed_mps, dt_s, false);
                return;
            }
        }
        self.advance(target_speed_mps, grade_rad, dt_s);
    }

    /// Runs a whole cycle from its first sample, handing every row to `recorder`; it stops early
    /// when the battery is empty or at its cut-off (`stats.battery_empty_at_s`,
    /// `stats.battery_cutoff_at_s`). A recorder that takes no rows (`()`) gets the lean kernel
    /// ([`Self::advance_unrecorded`]; the options' [`Kernel`]).
    pub fn run<R: Recorder>(&mut self, cycle: &DriveCycle, recorder: &mut R) {
        let t = cycle.time_s();
        let v = cycle.speed_mps();
        let g = cycle.grade_rad();
        if self.state.stats.duration_s == 0.0 {
            self.reset_motion(t[0], v[0]);
        }
        if !recorder.wants_rows() {
            // The same step inputs as below, from windows of the samples (no index checks).
            for ((tw, gw), &v1) in t.windows(2).zip(g.windows(2)).zip(&v[1..]) {
                self.advance_unrecorded(v1, 0.5 * (gw[0] + gw[1]), tw[1] - tw[0]);
                if self.state.stats.battery_stopped() {
                    break;
                }
            }
            return;
        }
        recorder.record(&self.initial_record(v[0], g[0]));
        for k in 0..t.len() - 1 {
            self.advance(v[k + 1], 0.5 * (g[k] + g[k + 1]), t[k + 1] - t[k]);
            if self.state.stats.battery_stopped() {
                break;
            }
            recorder.record(&self.trial.rec);
        }
    }

    /// ΔE_kinetic since the start, J.
    pub fn kinetic_delta_j(&self) -> f64 {
        let s = &self.state;
        0.5 * self.vehicle.body.equivalent_mass_kg
            * (s.speed_mps * s.speed_mps - s.initial_speed_mps * s.initial_speed_mps)
    }
}

/// Books a step into the state: the stop checks (empty, cut-off), then the energy ledger, the
/// state and the statistics. `false` when the step is not taken (the run stops). Shared by the
/// reference and the lean step, so both book the same figures the same way. `LEAN`: a step of
/// [`fast_step`], which follows the trace (`v₁` is the target) with no battery limit and no
/// brake shortfall, so the figures those would move are left as they are — exactly what the
/// general code does with them (it adds nothing, and the largest miss stays the largest).
#[inline(always)]
fn book<const LEAN: bool>(
    veh: &Vehicle,
    s: &mut SimState,
    b: &Booked,
    target_speed_mps: f64,
    dt_s: f64,
    short_traction: bool,
) -> bool {
    let sol = b.battery;
    let v = b.mean_speed_mps;
    // An empty battery ends the run before the step it cannot finish: the SOC never goes
    // below zero, and no step is bisected against a pack that has nothing left.
    let next = veh.battery.advance(&s.battery, sol.current_a, dt_s);
    // (A pack held at its voltage floor is not empty: it falls behind the trace, flagged as
    // a battery limit, and may recover when the demand drops.)
    let empty =
        (!LEAN && sol.limit == Some(BatteryLimit::Depleted)) || (sol.current_a > 0.0 && next.soc < 0.0);
    if empty {
        s.stats.battery_empty_at_s.get_or_insert(s.time_s);
        return false;
    }
    // The cut-off: at its voltage floor or power peak the pack cannot carry the vehicle
    // even at the lowest speed the step could end at (at rest: the machine's holding power
    // and the auxiliaries). The step would book power the pack did not deliver and break the
    // energy balance, and no later step can do better; so the run ends before it, as when
    // empty.
    if let Some(limit) = sol.limit.filter(|_| !LEAN && short_traction) {
        s.stats.battery_cutoff_at_s.get_or_insert(s.time_s);
        s.stats.battery_cutoff.get_or_insert(limit);
        return false;
    }

    // Energy ledger.
    let l = &mut s.ledger;
    let p_int = sol.power_w + sol.loss_w;
    l.battery_internal_j += p_int * dt_s;
    l.battery_internal_discharge_j += p_int.max(0.0) * dt_s;
    l.battery_discharge_j += sol.power_w.max(0.0) * dt_s;
    l.battery_regen_j += (-sol.power_w).max(0.0) * dt_s;
    l.battery_loss_j += sol.loss_w * dt_s;
    l.auxiliary_j += b.power_auxiliary_w * dt_s;
    l.converter_loss_j += (b.power_dc_bus_w - b.power_motor_electrical_w) * dt_s;
    l.motor_loss_j += (b.power_motor_electrical_w - b.power_motor_shaft_w) * dt_s;
    l.driveline_loss_j += (b.power_motor_shaft_w - b.power_wheel_powertrain_w) * dt_s;
    l.friction_brake_j += b.power_friction_brake_w * dt_s;
    l.rolling_j += b.forces.rolling_n * v * dt_s;
    l.aero_j += b.forces.aero_n * v * dt_s;
    l.grade_j += b.forces.grade_n * v * dt_s;
    l.wheel_positive_j += b.power_wheel_w.max(0.0) * dt_s;
    l.wheel_braking_j += (-b.power_wheel_w).max(0.0) * dt_s;
    l.motor_regen_j += (-b.power_motor_shaft_w).max(0.0) * dt_s;

    // State.
    let soc_start = s.battery.soc;
    s.battery = next;
    s.time_s += dt_s;
    s.speed_mps = b.speed_mps;

    // Statistics.
    let st = &mut s.stats;
    st.duration_s += dt_s;
    st.distance_m += v * dt_s;
    if !LEAN {
        let miss = (b.speed_mps - target_speed_mps).abs();
        if miss > TRACE_MISS_TOLERANCE_MPS {
            st.trace_miss_s += dt_s;
        }
        st.trace_miss_max_mps = st.trace_miss_max_mps.max(miss);
        if b.limits.contains(Limits::BATTERY) {
            st.battery_limited_s += dt_s;
        }
        if b.limits.contains(Limits::BRAKES) {
            st.brakes_limited_s += dt_s;
        }
    }
    if b.limits.contains(Limits::MOTOR_TORQUE) || b.limits.contains(Limits::MOTOR_SPEED) {
        st.motor_limited_s += dt_s;
    }
    st.peak_discharge_current_a = st.peak_discharge_current_a.max(sol.current_a);
    st.peak_charge_current_a = st.peak_charge_current_a.max(-sol.current_a);
    st.peak_discharge_power_w = st.peak_discharge_power_w.max(sol.power_w);
    st.peak_charge_power_w = st.peak_charge_power_w.max(-sol.power_w);
    st.peak_motor_power_w = st.peak_motor_power_w.max(b.power_motor_shaft_w);
    st.peak_motor_torque_nm = st.peak_motor_torque_nm.max(b.motor_torque_nm.abs());
    st.min_voltage_v = st.min_voltage_v.min(sol.voltage_v);
    if st.soc_min_reached_s.is_none() && s.battery.soc <= veh.battery.soc_min() {
        // Interpolate the crossing within the step (SOC is linear in the step's charge).
        let f = if soc_start > s.battery.soc {
            ((soc_start - veh.battery.soc_min()) / (soc_start - s.battery.soc)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        st.soc_min_reached_s = Some(s.time_s + (f - 1.0) * dt_s);
        st.soc_min_reached_distance_m = Some(st.distance_m + (f - 1.0) * v * dt_s);
    }
    true
}
