//! The continuous-time plant of the dynamic mode: vehicle longitudinal dynamics, the drive's
//! electrical states, the battery, and the integrated powers of the energy audit, as one
//! right-hand side `dx/dt = f(x, held inputs)` over the flat state of [`super::layout`].
//!
//! Vehicle (004 §2.3, 002 eq. 1–4): `m_e·dv/dt = F_pt − F_b − F_R − F_D − F_G`, with the
//! powertrain force through the driveline, `F_pt = T·N·η/r_w` motoring and `T·N/(η·r_w)`
//! generating, and the friction-brake force `F_b = τ_b/r_w` while moving. At standstill the
//! vehicle stays put until the powertrain force less the brake exceeds the breakaway force
//! (static friction + grade, 000); it never rolls backwards.
//!
//! Battery: at a fixed state a Thevenin source `V = a − b·I`; a pack's `a`, `b` are sampled at the
//! step's start and held over it ([`Held::sample_pack`]), a dynamic store's come from its states. A power demand gives
//! `I = 2P/(a + √(a² − 4bP))` (limited at the pack's limits, as the quasi-static mode); a chopper's
//! current demand `I_dc` with auxiliaries `P_aux` gives `V = ((a − b·I_dc) + √((a − b·I_dc)² − 4b·P_aux))/2`.

use super::drive::{BusDemand, BusState, Drive, DriveCommand, DriveEval};
use super::layout::{self, BATTERY, DRIVE, ENERGY, Energy, N, SPEED, energy};
use crate::battery::dynamic::StoreState;
use crate::battery::{BatteryLimit, PackState};
use crate::vehicle::{RoadForces, Vehicle};

/// Inputs held constant over one integration step (zero-order hold of the controllers).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Held {
    /// Drive commands.
    pub cmd: DriveCommand,
    /// Friction-brake torque at the wheels, N·m (≥ 0).
    pub friction_brake_torque_nm: f64,
    /// Auxiliary power, W.
    pub auxiliary_w: f64,
    /// Road grade, rad.
    pub grade_rad: f64,
    /// The pack's state at the step's start (a [`crate::battery::Pack`] without dynamic store).
    pub pack: PackState,
    /// The pack's Thevenin source `(a, b)` at `pack`, V and Ω.
    pub pack_thevenin_v_ohm: (f64, f64),
}

impl Held {
    /// Samples the pack at SOC `soc` (its open-circuit voltage and resistance are held over the
    /// step, as the controllers' commands are: in a 0.1 ms step the SOC moves by ~10⁻⁸).
    #[inline]
    pub fn sample_pack(&mut self, veh: &Vehicle, soc: f64) {
        if veh.store.is_none() {
            self.pack = veh.battery.state_at_soc(soc);
            self.pack_thevenin_v_ohm = veh.battery.thevenin_v_ohm(&self.pack);
        }
    }
}

/// Everything the right-hand side computes on the way, for recording.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Instant {
    /// Vehicle speed, m/s.
    pub speed_mps: f64,
    /// Motor speed, rad/s.
    pub motor_speed_radps: f64,
    /// Road-load forces, N.
    pub forces: RoadForces,
    /// Powertrain force at the wheels, N.
    pub powertrain_force_n: f64,
    /// Friction-brake force (≤ 0), N.
    pub brake_force_n: f64,
    /// Acceleration, m/s².
    pub acceleration_mps2: f64,
    /// The drive.
    pub drive: DriveEval,
    /// Battery current, A.
    pub battery_current_a: f64,
    /// Battery terminal voltage, V.
    pub battery_voltage_v: f64,
    /// Battery source voltage `a`, V.
    pub battery_source_v: f64,
    /// Auxiliary power served, W.
    pub auxiliary_w: f64,
    /// A battery limit was hit.
    pub battery_limited: bool,
    /// Held at standstill.
    pub held: bool,
}

/// Evaluates `dx = f(x)` and returns the instant's algebraic values.
#[inline(always)]
pub fn rhs(veh: &Vehicle, drive: &Drive, h: &Held, x: &[f64; N], dx: &mut [f64; N]) -> Instant {
    let v = x[SPEED].max(0.0);
    let r = veh.body.wheel_radius_m;
    let n = veh.driveline.gear_ratio;
    let w = v * n / r;
    let xd = [x[DRIVE], x[DRIVE + 1]];

    // Battery and bus.
    let store_state = StoreState::read(&x[BATTERY..BATTERY + 3]);
    let pack_state = h.pack;
    let (a, b) = match &veh.store {
        Some(st) => {
            let a = st.terminal_voltage_v(&store_state, 0.0);
            (a, a - st.terminal_voltage_v(&store_state, 1.0))
        }
        None => h.pack_thevenin_v_ohm,
    };
    let battery = |demand: BusDemand| match demand {
        BusDemand::Power(p_dc) => {
            let sol = match &veh.store {
                Some(st) => st.solve_power(&store_state, p_dc + h.auxiliary_w),
                None => veh.battery.solve_power(&pack_state, p_dc + h.auxiliary_w),
            };
            BusState {
                battery_current_a: sol.current_a,
                voltage_v: sol.voltage_v,
                auxiliary_w: h.auxiliary_w.min((sol.power_w - p_dc).max(0.0)),
                limited: sol.limit.is_some() && !matches!(sol.limit, Some(BatteryLimit::InvalidDemand)),
            }
        }
        BusDemand::Current(i_dc) => {
            let e = a - b * i_dc;
            let disc = e * e - 4.0 * b * h.auxiliary_w;
            if disc < 0.0 || e <= 0.0 {
                let v = 0.5 * e.max(0.0);
                let aux = if v > 0.0 { h.auxiliary_w.min(v * v / b.max(1e-300)) } else { 0.0 };
                // The bus has collapsed to half the source: the auxiliaries get what is left.
                BusState {
                    battery_current_a: i_dc + if v > 0.0 { aux / v } else { 0.0 },
                    voltage_v: v,
                    auxiliary_w: aux,
                    limited: true,
                }
            } else {
                let v = 0.5 * (e + disc.sqrt());
                BusState {
                    battery_current_a: i_dc + h.auxiliary_w / v,
                    voltage_v: v,
                    auxiliary_w: h.auxiliary_w,
                    limited: false,
                }
            }
        }
    };
    let (de, bus) = drive.evaluate_on_bus(&xd, &h.cmd, w, battery);
    let BusState { battery_current_a: current, voltage_v: voltage, auxiliary_w: aux, limited } = bus;

    // Driveline and vehicle.
    let t = de.shaft_torque_nm;
    let f_pt = if t >= 0.0 {
        t * n * veh.driveline.efficiency_motoring / r
    } else {
        t * n / (veh.driveline.efficiency_regen * r)
    };
    let forces = veh.road_load.forces(v, h.grade_rad);
    let f_b_cap = h.friction_brake_torque_nm / r;
    let m_e = veh.body.equivalent_mass_kg;
    let (acc, f_b, held) = if v <= 0.0 {
        let push = f_pt - f_b_cap;
        if push > veh.road_load.breakaway_force_n(h.grade_rad) && push > forces.total_n() {
            ((push - forces.total_n()) / m_e, -f_b_cap, false)
        } else {
            (0.0, 0.0, true)
        }
    } else {
        ((f_pt - f_b_cap - forces.total_n()) / m_e, -f_b_cap, false)
    };

    dx[SPEED] = acc;
    dx[DRIVE] = de.dx[0];
    dx[DRIVE + 1] = de.dx[1];
    let p_term = voltage * current;
    // Energy terms of the store: chemical input, losses, and what its capacitances hold.
    let (p_int, p_loss, p_stored) = match &veh.store {
        Some(st) => {
            let d = st.derivatives(&store_state, current);
            d.write(&mut dx[BATTERY..BATTERY + 3]);
            let pb = st.outputs(&store_state, current).power_balance;
            (
                pb.chemical_input_w,
                pb.series_loss_w + pb.polarization_loss_w + pb.leakage_loss_w,
                pb.electric_stored_rate_w,
            )
        }
        None => {
            dx[BATTERY] = veh.battery.soc_rate_per_s(current);
            dx[BATTERY + 1] = 0.0;
            dx[BATTERY + 2] = 0.0;
            (a * current, a * current - p_term, 0.0)
        }
    };
    let p_wheel = (f_pt + f_b) * v;
    let e = |k: Energy| energy(k);
    dx[e(Energy::BatteryInternal)] = p_int;
    dx[e(Energy::BatteryInternalDischarge)] = p_int.max(0.0);
    dx[e(Energy::BatteryLoss)] = p_loss;
    dx[e(Energy::BatteryStored)] = p_stored;
    dx[e(Energy::BatteryDischarge)] = p_term.max(0.0);
    dx[e(Energy::BatteryRegen)] = (-p_term).max(0.0);
    dx[e(Energy::Auxiliary)] = aux;
    dx[e(Energy::ConverterLoss)] = de.converter_loss_w;
    dx[e(Energy::MotorLoss)] = de.motor_loss_w;
    dx[e(Energy::DrivelineLoss)] = t * w - f_pt * v;
    dx[e(Energy::FrictionBrake)] = -f_b * v;
    dx[e(Energy::Rolling)] = forces.rolling_n * v;
    dx[e(Energy::Aero)] = forces.aero_n * v;
    dx[e(Energy::Grade)] = forces.grade_n * v;
    dx[e(Energy::WheelPositive)] = p_wheel.max(0.0);
    dx[e(Energy::WheelBraking)] = (-p_wheel).max(0.0);
    dx[e(Energy::MotorRegen)] = (-t * w).max(0.0);
    debug_assert_eq!(layout::N, N);

    Instant {
        speed_mps: v,
        motor_speed_radps: w,
        forces,
        powertrain_force_n: f_pt,
        brake_force_n: f_b,
        acceleration_mps2: acc,
        drive: de,
        battery_current_a: current,
        battery_voltage_v: voltage,
        battery_source_v: a,
        auxiliary_w: aux,
        battery_limited: limited,
        held,
    }
}

/// One classical RK4 step of `dt` with the inputs held; allocation-free (ADR 0005). Returns the
/// algebraic values at the start of the step (the first stage), for statistics.
#[inline]
pub fn rk4_step(veh: &Vehicle, drive: &Drive, h: &Held, x: &mut [f64; N], dt: f64) -> Instant {
    let mut k1 = [0.0; N];
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    // The stages read only the physical states; the integrated energies (from ENERGY on) feed
    // nothing back, so their intermediate values are never formed.
    let mut y = *x;
    let start = rhs(veh, drive, h, x, &mut k1);
    for i in 0..ENERGY {
        y[i] = x[i] + 0.5 * dt * k1[i];
    }
    rhs(veh, drive, h, &y, &mut k2);
    for i in 0..ENERGY {
        y[i] = x[i] + 0.5 * dt * k2[i];
    }
    rhs(veh, drive, h, &y, &mut k3);
    for i in 0..ENERGY {
        y[i] = x[i] + dt * k3[i];
    }
    rhs(veh, drive, h, &y, &mut k4);
    for i in 0..N {
        x[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    if x[SPEED] < 0.0 {
        x[SPEED] = 0.0;
    }
    start
}
