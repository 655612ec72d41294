//! The electric drive of the dynamic mode: machine + its converter + its control, as one enum
//! dispatched by `match` (no `dyn` in the hot loop). Each variant turns a [`DriveRequest`] into
//! converter commands (discrete, once per control step) and gives the continuous-time
//! derivatives of its electrical states and its power balance for given commands.
//!
//! - `Map`: the efficiency-map (or constant-efficiency) machine of the quasi-static mode; the
//!   torque follows the request at once within the envelope (no electrical states); the same
//!   losses as the quasi-static mode, so both modes agree at steady state exactly.
//! - `Dc`: a DC machine ([`crate::machines::dc`]) fed by averaged choppers, under torque control
//!   with PI current loops, or under 000's empirical Alltrax duty law ([`dc`]).
//! - `Pmsm`: a PMSM ([`crate::machines::pmsm`]) under field-oriented control with dq PI current
//!   loops and an averaged inverter ([`pmsm`]).
//!
//! Common to the current-controlled drives: the current references are recomputed every
//! [`REFERENCE_PERIOD_S`] from the torque request at a low-passed bus voltage
//! ([`BUS_FILTER_TIME_CONSTANT_S`]), backed off to the largest torque that the machine's limits at
//! that voltage and the battery's power limits allow (never to zero because one torque is out
//! of reach), and ramped linearly from the previous ones over the next period, so the current
//! loops' proportional action sees no step (no duty kick at each update); the current loops run
//! every step.

pub mod dc;
pub mod pmsm;
pub mod terminals;

use crate::control::pi::PiState;
use crate::control::{CurrentController, CurrentControllerState, MotorController};
use crate::machines::dc::DcMachine;
use crate::machines::{LossModel, Machine};
use crate::numeric::bisect::{bisect, bisect_to_width};
use crate::numeric::interp::lerp;
use crate::params::ParamError;
use crate::power::current_limit::CurrentLimitState;
use crate::power::{Chopper, ChopperModel, Converter, Topology};
use crate::sim::step::Limits;

/// What the vehicle's control asks of the drive in one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriveRequest {
    /// The VCU's motor torque request, N·m (motoring positive).
    pub torque_nm: f64,
    /// The driver's throttle, fraction in [0, 1] (pedal-driven controllers, e.g. 000's Alltrax).
    pub throttle: f64,
    /// The driver's brake, fraction in [0, 1].
    pub brake: f64,
    /// Prescribed terminal voltages, V ([`Drive::Terminals`] only).
    pub voltage_v: [f64; 2],
    /// Current references the current loops follow instead of the torque request, A
    /// ([`Drive::current_inputs`]: DC armature and field — the field NaN for its rated current —,
    /// PMSM d and q); `None`: torque control.
    pub current_ref_a: Option<[f64; 2]>,
}

/// A current-reference input a drive takes: its name, default value and whether NaN ("not set")
/// is allowed.
pub type CurrentInput = (&'static str, f64, bool);

/// Commands the drive's controller holds over one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriveCommand {
    /// Torque the drive is asked for (after its envelope and the bus limits), N·m; a
    /// pedal-driven controller reports the shaft torque at the step's start.
    pub torque_nm: f64,
    /// Converter duty cycles, one per winding (0 where unused); a PMSM's inverter reports its
    /// modulation `v_d/V_max`, `v_q/V_max` (`V_max = V_dc/√3`).
    pub duty: [f64; 2],
    /// PMSM: the dq voltages the inverter applies, V (0 otherwise).
    pub voltage_v: [f64; 2],
    /// The bus voltage the command was computed at, V (the inverter's switching loss).
    pub bus_voltage_v: f64,
    /// Limits the controller saturated at to compute the command (e.g. 000's Alltrax lowering
    /// its duties to the battery's or the windings' limit): `Limits::BATTERY`, `Limits::MOTOR_TORQUE`;
    /// a speed governor lowering the torque: `Limits::MOTOR_SPEED`.
    pub limits: Limits,
}

/// Discrete controller state of a drive: current-loop integrators, the held references, the
/// filtered bus voltage and the controller's thermal budget. `Copy`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriveControlState {
    /// Integrators of up to two current loops, V.
    pub integral: [f64; 2],
    /// Current references, A (DC: armature, field; PMSM: d, q): the targets of the last update.
    pub current_ref_a: [f64; 2],
    /// Steady-state voltages (feed-forward of the DC loops), V, with the targets.
    pub voltage_ff_v: [f64; 2],
    /// The targets before the last update, A: the loops see a ramp from these to the new ones
    /// over one reference period.
    pub previous_ref_a: [f64; 2],
    /// The feed-forward voltages before the last update, V.
    pub previous_ff_v: [f64; 2],
    /// Time since the references were last computed, s (0: never).
    pub since_reference_s: f64,
    /// The torque the references were computed for, N·m.
    pub reference_torque_nm: f64,
    /// The low-passed bus voltage the references are computed at, V (0: not yet sampled).
    pub bus_voltage_filtered_v: f64,
    /// The step the filter's gain was computed for, s, and that gain `1 − e^(−Δt/τ)`.
    pub bus_filter_step_gain: (f64, f64),
    /// The time-rated current limit's thermal state.
    pub current_limit: CurrentLimitState,
    /// The speed governor's integrator (fraction of the envelope, [0, 1]).
    pub governor_integral: f64,
    /// The last references were backed off to the bus limits (flagged as battery-limited until
    /// the next references).
    pub reference_bus_limited: bool,
}

/// Steps per carrier period the dynamic mode takes with a switched chopper (the gate is held
/// over a step, so the duty resolves to 1/200).
pub const SWITCHED_STEPS_PER_PERIOD: f64 = 200.0;

/// How often a drive recomputes its current references from the torque request, s (1 kHz,
/// a typical torque-loop rate; the current loops themselves run every step).
pub const REFERENCE_PERIOD_S: f64 = 1e-3;

/// Time constant of the bus-voltage filter the references are computed at, s: about ten times
/// the slowest current loop's (100 Hz: 1.6 ms), so the loop "current → battery sag → reference" is
/// slower than the current loops and does not chatter (000's MUEV on NEDC: `tests/drives.rs`).
pub const BUS_FILTER_TIME_CONSTANT_S: f64 = 0.02;

/// What the drive draws from the DC bus for given states and commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BusDemand {
    /// A power, W (the bus voltage then follows from the battery).
    Power(f64),
    /// A current, A (choppers: I_bus = Σ D·i).
    Current(f64),
}

/// The DC bus as the battery settles it for a drive's demand.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BusState {
    /// Battery current, A (the drive's and the auxiliaries').
    pub battery_current_a: f64,
    /// Bus (battery terminal) voltage, V.
    pub voltage_v: f64,
    /// Auxiliary power served, W.
    pub auxiliary_w: f64,
    /// A battery limit was hit.
    pub limited: bool,
}

/// The drive evaluated at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriveEval {
    /// Time derivatives of the electrical states.
    pub dx: [f64; 2],
    /// Shaft torque (electromagnetic minus friction), N·m.
    pub shaft_torque_nm: f64,
    /// DC-bus power drawn, W.
    pub dc_power_w: f64,
    /// Converter losses, W.
    pub converter_loss_w: f64,
    /// Machine losses (copper, core, friction; a PMSM's inverter), W.
    pub motor_loss_w: f64,
    /// Machine electrical power (DC: terminal power; PMSM: terminal power + inverter loss), W.
    pub electrical_power_w: f64,
    /// Winding currents, A (first, second; 0 where not modelled).
    pub current_a: [f64; 2],
    /// Electromagnetic torque, N·m (a map machine: its shaft torque).
    pub electromagnetic_torque_nm: f64,
    /// Friction (and iron-loss drag) torque inside the machine, opposing positive speed, N·m.
    pub friction_torque_nm: f64,
    /// Winding terminal voltages, V (DC: armature or series winding, field; PMSM: d, q; 0 where
    /// not modelled).
    pub terminal_voltage_v: [f64; 2],
}

/// An electric drive of the dynamic mode.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// Efficiency-map machine with a constant-efficiency converter.
    Map {
        /// The machine (envelope + losses), as in the quasi-static mode.
        machine: Box<Machine>,
        /// The converter.
        converter: Converter,
    },
    /// DC machine + averaged choppers + current control (or 000's Alltrax duty law).
    Dc {
        /// Machine, controller limits and envelope.
        q: Box<crate::machines::DcQuasiStatic>,
        /// The controller's current loops, time ratings and duty law.
        controller: dc::DcController,
        /// The armature (or series-winding) chopper.
        armature_chopper: Chopper,
        /// The field chopper (separately excited machines).
        field_chopper: Chopper,
        /// The controller's efficiency beyond the choppers' conduction losses (`[converter]`,
        /// applied to the bus current as in the quasi-static mode).
        converter: Converter,
        /// Both choppers are lossless (checked once here, not at every evaluation).
        ideal_choppers: bool,
    },
    /// A machine fed at its terminals by prescribed voltages (a test bench's laboratory supplies):
    /// no converter, no controller; the commands' `voltage_v` are the winding voltages.
    Terminals(Box<terminals::TerminalMachine>),
    /// PMSM + averaged inverter + field-oriented current control.
    Pmsm {
        /// Machine, controller limits, inverter and envelope.
        q: Box<crate::machines::PmsmQuasiStatic>,
        /// The dq PI current loops.
        current_controller: CurrentController,
        /// `[converter]`, applied to the inverter's DC power as in the quasi-static mode.
        converter: Converter,
    },
}

/// What the bus can give and take, as a drive's controller sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BusLimits {
    /// DC power `(max discharge, max charge)`, W, both ≥ 0.
    pub power_w: (f64, f64),
    /// Store current `(max discharge, max charge)`, A, both ≥ 0.
    pub current_a: (f64, f64),
}

/// The bus current of a converter of efficiency η delivering `i` (A) downstream.
#[inline]
pub(crate) fn through(converter: &Converter, i: f64) -> f64 {
    if i >= 0.0 { i / converter.efficiency } else { i * converter.efficiency }
}

/// The largest fraction `f ∈ [0, 1]` with `ok(f)`, by bisection (`ok` monotone, `ok(0)` assumed).
pub(crate) fn largest_fraction(ok: impl Fn(f64) -> bool, steps: usize) -> f64 {
    if ok(1.0) {
        return 1.0;
    }
    bisect(ok, 0.0, 1.0, steps).0
}

/// Whether a DC-side power is within the bus limits `(max discharge, max charge)`, W.
#[inline]
pub(crate) fn within_bus_limits(p_dc_w: f64, dc_power_limits_w: (f64, f64)) -> bool {
    p_dc_w <= dc_power_limits_w.0 && -p_dc_w <= dc_power_limits_w.1
}

/// The largest fraction `f ∈ [0, 1]` of a torque request whose DC power `p_dc(f)` exists (the
/// machine can give it) and lies within the bus limits, to within 2⁻ˢᵗᵉᵖˢ; for a generating
/// request also on the efficient side of the most-regeneration point (more braking torque beyond
/// it only burns copper loss and returns less power, so that side would make the feasible set two
/// intervals and the back-off jump between them). `None` when not even `f = 0` is possible.
///
/// `full_infeasible`: the caller has already found `f = 1` infeasible. `guess` (a controller's
/// previous answer, usually within a fraction of a percent of the new one) starts the search
/// from a narrow bracket around it, widened ×4 until it holds the answer: about eight evaluations
/// where a bisection over `[0, 1]` takes eighteen.
pub(crate) fn feasible_fraction(
    p_dc: impl Fn(f64) -> Option<f64>,
    generating: bool,
    dc_power_limits_w: (f64, f64),
    steps: usize,
    guess: Option<f64>,
    full_infeasible: bool,
) -> Option<f64> {
    let ok = |f: f64| {
        p_dc(f).is_some_and(|p| {
            within_bus_limits(p, dc_power_limits_w)
                && (!generating || f == 0.0 || p_dc(f * (1.0 - 1e-6)).is_none_or(|q| p <= q))
        })
    };
    // The whole request first: the common case, one evaluation (two when generating).
    if !full_infeasible && ok(1.0) {
        return Some(1.0);
    }
    let resolution = 0.5f64.powi(steps as i32);
    // A bracket: ok(lo) (or lo = 0, checked), not ok(hi).
    let (mut lo, mut hi) = (0.0, 1.0);
    match guess.filter(|g| *g > 0.0 && *g < 1.0) {
        Some(g) => {
            let mut width = (1.0 / 1024.0f64).max(resolution);
            if ok(g) {
                lo = g;
                while lo + width < 1.0 {
                    if !ok(lo + width) {
                        hi = lo + width;
                        break;
                    }
                    lo += width;
                    width *= 4.0;
                }
            } else {
                hi = g;
                loop {
                    if hi - width <= 0.0 {
                        if !ok(0.0) {
                            return None;
                        }
                        break;
                    }
                    if ok(hi - width) {
                        lo = hi - width;
                        break;
                    }
                    hi -= width;
                    width *= 4.0;
                }
            }
        }
        None => {
            if !ok(0.0) {
                return None;
            }
        }
    }
    Some(bisect_to_width(ok, lo, hi, resolution).0)
}

/// Advances the bus-voltage filter of `s` by `dt` (first sample: the voltage itself); the gain is
/// recomputed only when the step changes by more than 1 ppb.
#[inline]
pub(crate) fn filter_bus_voltage(s: &mut DriveControlState, bus_voltage_v: f64, dt_s: f64) {
    if s.bus_voltage_filtered_v <= 0.0 {
        s.bus_voltage_filtered_v = bus_voltage_v;
        return;
    }
    // (A step from a time grid varies in its last bits: those do not count as a change.)
    if (s.bus_filter_step_gain.0 - dt_s).abs() > 1e-9 * dt_s {
        s.bus_filter_step_gain = (dt_s, -(-dt_s / BUS_FILTER_TIME_CONSTANT_S).exp_m1());
    }
    s.bus_voltage_filtered_v += s.bus_filter_step_gain.1 * (bus_voltage_v - s.bus_voltage_filtered_v);
}

/// Whether the references are due this step (and the state's clock, advanced).
#[inline]
pub(crate) fn reference_due(s: &DriveControlState, dt_s: f64) -> (bool, f64) {
    let since = s.since_reference_s + dt_s;
    (s.since_reference_s == 0.0 || since >= REFERENCE_PERIOD_S * (1.0 - 1e-9), since)
}

/// The references the current loops follow now: the previous targets ramped to the new ones
/// over one reference period, `(current A, feed-forward V)`.
#[inline]
pub(crate) fn ramped(s: &DriveControlState) -> ([f64; 2], [f64; 2]) {
    let f = (s.since_reference_s / REFERENCE_PERIOD_S).min(1.0);
    let ramp = |a: [f64; 2], b: [f64; 2]| [lerp(a[0], b[0], f), lerp(a[1], b[1], f)];
    (ramp(s.previous_ref_a, s.current_ref_a), ramp(s.previous_ff_v, s.voltage_ff_v))
}

/// Stores new reference targets (the old ones become the ramp's start).
#[inline]
pub(crate) fn set_references(s: &mut DriveControlState, current_a: [f64; 2], ff_v: [f64; 2], torque_nm: f64) {
    s.previous_ref_a = s.current_ref_a;
    s.previous_ff_v = s.voltage_ff_v;
    s.current_ref_a = current_a;
    s.voltage_ff_v = ff_v;
    s.reference_torque_nm = torque_nm;
    s.since_reference_s = f64::MIN_POSITIVE;
}

/// The dq integrators of a PMSM drive, from the drive's state.
#[inline]
pub(crate) fn dq_state(s: &DriveControlState) -> CurrentControllerState {
    CurrentControllerState { d: PiState { integral: s.integral[0] }, q: PiState { integral: s.integral[1] } }
}

/// Builds the drive of a machine with its controller (`[motor_controller]`: a physical machine
/// needs it, an efficiency machine takes none) and its converter.
pub fn drive_for(
    machine: &Machine,
    controller: Option<&MotorController>,
    converter: Converter,
) -> Result<Drive, ParamError> {
    let needs = |c: Option<&MotorController>| {
        c.cloned().ok_or_else(|| {
            ParamError::invalid("motor_controller", "a physical machine's drive needs its [motor_controller]")
        })
    };
    Ok(match &machine.losses {
        LossModel::Dc(q) => {
            let c = needs(controller)?;
            // A series motor cannot reverse its current; 000's Alltrax motors only (regeneration
            // is not modelled: the friction brakes take the braking). `[motor_controller]`'s
            // choppers where given (validated against the machine), else ideal averaged ones at
            // 18 kHz (000's Alltrax DC-X).
            let one_quadrant = matches!(q.machine, DcMachine::Series(_)) || c.alltrax.is_some();
            let armature = c.armature_chopper.unwrap_or(Chopper::ideal(
                if one_quadrant { Topology::OneQuadrant } else { Topology::TwoQuadrant },
                18_000.0,
            ));
            let field = c.field_chopper.unwrap_or(Chopper::ideal(Topology::OneQuadrant, 18_000.0));
            Drive::Dc {
                q: q.clone(),
                controller: dc::DcController {
                    current_loop_bandwidth_hz: c.current_loop_bandwidth_hz,
                    current_limit: c.current_limit,
                    alltrax: c.alltrax,
                    speed_governor: c.speed_governor,
                },
                ideal_choppers: armature.is_ideal() && field.is_ideal(),
                armature_chopper: armature,
                field_chopper: field,
                converter,
            }
        }
        LossModel::Pmsm(q) => {
            let c = needs(controller)?;
            Drive::Pmsm {
                current_controller: CurrentController::new(&q.machine, c.current_loop_bandwidth_hz)?,
                q: q.clone(),
                converter,
            }
        }
        _ => {
            if controller.is_some() {
                return Err(ParamError::invalid(
                    "motor_controller",
                    "only physical machine models (DC machines, PMSM) take a [motor_controller]",
                ));
            }
            Drive::Map { machine: Box::new(machine.clone()), converter }
        }
    })
}

impl Drive {
    /// The names of the winding currents and voltages, `([first, second], [first, second])`
    /// (`None`: not modelled): DC `armature`/`field` (a series machine's one `current_a`, a shunt
    /// machine's one supply `voltage_v`), PMSM `d`/`q`.
    pub fn winding_names(&self) -> ([Option<&'static str>; 2], [Option<&'static str>; 2]) {
        let dc = |m: &DcMachine| match m {
            DcMachine::SeparatelyExcited(_) => (
                [Some("armature_current_a"), Some("field_current_a")],
                [Some("armature_voltage_v"), Some("field_voltage_v")],
            ),
            DcMachine::Shunt(_) => {
                ([Some("armature_current_a"), Some("field_current_a")], [Some("voltage_v"), None])
            }
            DcMachine::Series(_) => ([Some("current_a"), None], [Some("voltage_v"), None]),
            DcMachine::PermanentMagnet(_) => {
                ([Some("armature_current_a"), None], [Some("armature_voltage_v"), None])
            }
        };
        let dq = ([Some("d_current_a"), Some("q_current_a")], [Some("d_voltage_v"), Some("q_voltage_v")]);
        match self {
            Drive::Map { .. } => ([None, None], [None, None]),
            Drive::Dc { q, .. } => dc(&q.machine),
            Drive::Terminals(t) => match t.as_ref() {
                terminals::TerminalMachine::Dc(m) => dc(m.as_ref()),
                terminals::TerminalMachine::Pmsm(_) => dq,
            },
            Drive::Pmsm { .. } => dq,
        }
    }

    /// The names of the converter's duty outputs (`None`: unused): a DC drive's choppers
    /// (`armature_duty`, `field_duty`; a series or shunt machine's one `duty`), a PMSM
    /// inverter's modulation `d_modulation`, `q_modulation` (`v/V_max`, `V_max = V_dc/√3`).
    pub fn duty_names(&self) -> [Option<&'static str>; 2] {
        match self {
            Drive::Dc { q, .. } => match q.machine {
                DcMachine::SeparatelyExcited(_) => [Some("armature_duty"), Some("field_duty")],
                DcMachine::PermanentMagnet(_) => [Some("armature_duty"), None],
                DcMachine::Series(_) | DcMachine::Shunt(_) => [Some("duty"), None],
            },
            Drive::Pmsm { .. } => [Some("d_modulation"), Some("q_modulation")],
            Drive::Map { .. } | Drive::Terminals(_) => [None, None],
        }
    }

    /// The current references the drive's loops can follow instead of a torque request
    /// ([`DriveRequest::current_ref_a`]), `None` where it has no current loops (an efficiency
    /// machine, a machine at its terminals, 000's Alltrax duty law): a DC machine's armature
    /// current (the series winding's for a series machine) and a separately excited machine's
    /// field current (default NaN: the controller's rated field current,
    /// `motor_controller.max_field_current_a`); a PMSM's d- and q-axis currents (d default 0).
    pub fn current_inputs(&self) -> Option<[Option<CurrentInput>; 2]> {
        match self {
            Drive::Dc { q, controller, .. } if controller.alltrax.is_none() => Some([
                Some(("armature_current_ref_a", 0.0, false)),
                matches!(q.machine, DcMachine::SeparatelyExcited(_)).then_some((
                    "field_current_ref_a",
                    f64::NAN,
                    true,
                )),
            ]),
            Drive::Pmsm { .. } => {
                Some([Some(("d_current_ref_a", 0.0, false)), Some(("q_current_ref_a", 0.0, false))])
            }
            _ => None,
        }
    }

    /// The motoring and generating torque limits at shaft speed ω (rad/s ≥ 0), N·m:
    /// `(max ≥ 0, min ≤ 0)` — the quasi-static envelope (the references then meet the actual bus
    /// voltage); a pedal-driven DC controller offers no generating torque.
    #[inline]
    pub fn torque_limits_nm(&self, speed_radps: f64, _bus_voltage_v: f64) -> (f64, f64) {
        match self {
            Drive::Map { machine, .. } => {
                (machine.max_motoring_torque_nm(speed_radps), -machine.max_regen_torque_nm(speed_radps))
            }
            Drive::Dc { q, controller, .. } => (
                // A governed drive: the governor holds the speed, so the envelope is read at
                // most at the governed speed (no cliff for the governor to fight).
                match &controller.speed_governor {
                    Some(g) => q.max_motoring_torque_nm(speed_radps.min(g.max_speed_radps)),
                    None => q.max_motoring_torque_nm(speed_radps),
                },
                if controller.alltrax.is_some() { 0.0 } else { -q.max_regen_torque_nm(speed_radps) },
            ),
            Drive::Pmsm { q, .. } => {
                (q.max_motoring_torque_nm(speed_radps), -q.max_regen_torque_nm(speed_radps))
            }
            // The supplies set the torque; there is no envelope to hold.
            Drive::Terminals(_) => (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    #[allow(clippy::too_many_arguments)]
    /// One control step of `dt_s`: the commands for `req` at speed ω and bus voltage, within the
    /// torque envelope `(max, min)` ([`Self::torque_limits_nm`], as the VCU last saw it) and the
    /// DC power the bus can deliver and take (`(max discharge, max charge)`, W, both ≥ 0) and
    /// the bus current the store can carry (`(max discharge, max charge)`, A, both ≥ 0; a DC
    /// chopper holds its bus current within it, the other drives within the power limits).
    #[inline]
    pub fn control(
        &self,
        s: &DriveControlState,
        x: &[f64; 2],
        req: &DriveRequest,
        speed_radps: f64,
        bus_voltage_v: f64,
        torque_limits_nm: (f64, f64),
        dc_power_limits_w: (f64, f64),
        bus_current_limits_a: (f64, f64),
        dt_s: f64,
    ) -> (DriveControlState, DriveCommand) {
        let (max, min) = torque_limits_nm;
        let t = req.torque_nm.clamp(min.min(0.0), max.max(0.0));
        match self {
            Drive::Map { machine, converter } => {
                // A drive draws no more than the bus can give (or take): back the torque off.
                let p_dc = |t: f64| converter.dc_power_w(machine.electrical_power_w(speed_radps, t));
                let f = largest_fraction(|f| within_bus_limits(p_dc(f * t), dc_power_limits_w), 50);
                // Backed off: the battery's limit bound (the request is within the envelope).
                let limits = if f < 1.0 { Limits::BATTERY } else { Limits::default() };
                (*s, DriveCommand { torque_nm: f * t, bus_voltage_v, limits, ..DriveCommand::default() })
            }
            Drive::Dc { q, controller, armature_chopper, field_chopper, converter, .. } => dc::control(
                &dc::DcDrive { q, controller, armature_chopper, field_chopper, converter },
                s,
                x,
                req,
                t,
                speed_radps,
                bus_voltage_v,
                BusLimits { power_w: dc_power_limits_w, current_a: bus_current_limits_a },
                dt_s,
            ),
            Drive::Pmsm { q, current_controller, converter } => pmsm::control(
                &pmsm::PmsmDrive { q, current_controller, converter },
                s,
                x,
                t,
                req.current_ref_a,
                speed_radps,
                bus_voltage_v,
                dc_power_limits_w,
                dt_s,
            ),
            Drive::Terminals(_) => {
                (*s, DriveCommand { voltage_v: req.voltage_v, bus_voltage_v, ..DriveCommand::default() })
            }
        }
    }

    /// What the drive draws from the bus for states `x` and commands `cmd` at speed ω.
    #[inline(always)]
    pub fn bus_demand(&self, x: &[f64; 2], cmd: &DriveCommand, speed_radps: f64) -> BusDemand {
        match self {
            Drive::Map { machine, converter } => {
                BusDemand::Power(converter.dc_power_w(machine.electrical_power_w(speed_radps, cmd.torque_nm)))
            }
            Drive::Dc { armature_chopper, field_chopper, converter, .. } => {
                BusDemand::Current(dc::bus_current_a(armature_chopper, field_chopper, converter, x, cmd))
            }
            Drive::Pmsm { q, converter, .. } => BusDemand::Power(pmsm::dc_power_w(q, converter, x, cmd)),
            Drive::Terminals(m) => BusDemand::Power(m.evaluate(x, cmd.voltage_v, speed_radps).dc_power_w),
        }
    }

    /// The drive and the bus together: the drive's demand at states `x` settles the bus through
    /// `bus` (the battery), and the drive is evaluated at the voltage it settles at.
    #[inline(always)]
    pub fn evaluate_on_bus(
        &self,
        x: &[f64; 2],
        cmd: &DriveCommand,
        speed_radps: f64,
        bus: impl FnOnce(BusDemand) -> BusState,
    ) -> (DriveEval, BusState) {
        match self {
            Drive::Dc { q, armature_chopper, field_chopper, converter, ideal_choppers, .. } => {
                dc::evaluate_on_bus(
                    &q.machine,
                    armature_chopper,
                    field_chopper,
                    converter,
                    *ideal_choppers,
                    x,
                    cmd,
                    speed_radps,
                    bus,
                )
            }
            _ => {
                let b = bus(self.bus_demand(x, cmd, speed_radps));
                (self.evaluate(x, cmd, speed_radps, b.voltage_v), b)
            }
        }
    }

    /// Derivatives and power balance at bus voltage `v_bus`.
    #[inline(always)]
    pub fn evaluate(
        &self,
        x: &[f64; 2],
        cmd: &DriveCommand,
        speed_radps: f64,
        bus_voltage_v: f64,
    ) -> DriveEval {
        match self {
            Drive::Dc { .. } => {
                let fixed = |_| BusState { voltage_v: bus_voltage_v, ..BusState::default() };
                self.evaluate_on_bus(x, cmd, speed_radps, fixed).0
            }
            Drive::Pmsm { q, converter, .. } => pmsm::evaluate(q, converter, x, cmd, speed_radps),
            Drive::Terminals(m) => m.evaluate(x, cmd.voltage_v, speed_radps),
            Drive::Map { machine, converter } => {
                let t = cmd.torque_nm;
                let p_e = machine.electrical_power_w(speed_radps, t);
                let p_dc = converter.dc_power_w(p_e);
                DriveEval {
                    dx: [0.0; 2],
                    shaft_torque_nm: t,
                    dc_power_w: p_dc,
                    converter_loss_w: p_dc - p_e,
                    motor_loss_w: p_e - t * speed_radps,
                    electrical_power_w: p_e,
                    current_a: [0.0; 2],
                    electromagnetic_torque_nm: t,
                    friction_torque_nm: 0.0,
                    terminal_voltage_v: [0.0; 2],
                }
            }
        }
    }

    /// Energy stored in the windings, J.
    #[inline]
    pub fn stored_energy_j(&self, x: &[f64; 2]) -> f64 {
        match self {
            Drive::Map { .. } => 0.0,
            Drive::Dc { q, armature_chopper, .. } => dc::stored_energy_j(&q.machine, armature_chopper, x),
            Drive::Pmsm { q, .. } => pmsm::stored_energy_j(&q.machine, x),
            Drive::Terminals(m) => m.stored_energy_j(x),
        }
    }

    /// The largest integration step the drive's electrical states allow with explicit RK4, s
    /// (the map drive has none: 10 ms).
    pub fn recommended_dt_s(&self) -> f64 {
        match self {
            Drive::Map { .. } => 0.01,
            Drive::Dc { q, controller, armature_chopper, field_chopper, .. } => {
                let mut dt = dc::recommended_dt_s(q, controller);
                for c in [armature_chopper, field_chopper] {
                    if c.model == ChopperModel::Switched {
                        dt = dt.min(c.period_s() / SWITCHED_STEPS_PER_PERIOD);
                    }
                }
                dt
            }
            Drive::Pmsm { q, current_controller, .. } => pmsm::recommended_dt_s(q, current_controller),
            Drive::Terminals(m) => m.recommended_dt_s(),
        }
    }

    /// The decay rates `λ = −R/L` of the two electrical states, 1/s (0 where a slot is not a
    /// winding), at states `x` and commands `cmd`, with the bus's Thevenin resistance
    /// `bus_resistance_ohm` behind a chopper: the linear part of the windings' equations that
    /// the exponential integrator steps exactly (`plant/exponential.rs`). DC drives: the circuits'
    /// resistances plus the bus seen through the choppers ([`dc::winding_rates_per_s`]); a PMSM:
    /// `R_s/L_d`, `R_s/L_q` (the inverter's DC side is a power demand: no bus term); an efficiency
    /// map has no windings.
    pub fn winding_rates_per_s(&self, x: &[f64; 2], cmd: &DriveCommand, bus_resistance_ohm: f64) -> [f64; 2] {
        let pmsm = |m: &crate::machines::pmsm::Pmsm| {
            [-m.stator_resistance_ohm / m.d_inductance_h, -m.stator_resistance_ohm / m.q_inductance_h]
        };
        match self {
            Drive::Dc { q, armature_chopper, field_chopper, converter, .. } => dc::winding_rates_per_s(
                &q.machine,
                x,
                Some((armature_chopper, field_chopper, converter, bus_resistance_ohm)),
                cmd,
            ),
            Drive::Pmsm { q, .. } => pmsm(&q.machine),
            Drive::Terminals(t) => match t.as_ref() {
                terminals::TerminalMachine::Dc(m) => dc::winding_rates_per_s(m, x, None, cmd),
                terminals::TerminalMachine::Pmsm(m) => pmsm(m),
            },
            Drive::Map { .. } => [0.0; 2],
        }
    }

    /// Whether a chopper of the drive is switched ([`ChopperModel::Switched`]).
    pub fn has_switched_chopper(&self) -> bool {
        matches!(self, Drive::Dc { armature_chopper: a, field_chopper: f, .. }
            if a.model == ChopperModel::Switched || f.model == ChopperModel::Switched)
    }

    /// The commands the windings see over the step `[t0, t1]`: a switched chopper's gate-on share
    /// of the step (1 or 0 between edges, the exact part at an edge) for the duty latched at its
    /// period's start (`latch`: `(period, duty)` per winding, updated here: regular sampling); an
    /// averaged chopper's duty unchanged.
    pub fn modulate(
        &self,
        cmd: &DriveCommand,
        t0_s: f64,
        t1_s: f64,
        latch: &mut [(f64, f64); 2],
    ) -> DriveCommand {
        let mut out = *cmd;
        if let Drive::Dc { armature_chopper, field_chopper, .. } = self {
            for (k, c) in [armature_chopper, field_chopper].into_iter().enumerate() {
                if c.model == ChopperModel::Switched {
                    let period = c.period_index(0.5 * (t0_s + t1_s));
                    if period != latch[k].0 {
                        latch[k] = (period, cmd.duty[k]);
                    }
                    out.duty[k] = c.gate_share(latch[k].1, t0_s, t1_s);
                }
            }
        }
        out
    }

    /// Initial electrical states.
    pub fn initial_state(&self) -> [f64; 2] {
        [0.0; 2]
    }
}
