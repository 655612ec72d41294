//! The virtual bench: 004's two PMSMs on one compliant shaft, as an open plant, with the bench's
//! friction, its feed-forward compensation and the torque estimate from the phase currents.
//!
//! ```text
//!                   τ_request ─(+ τ̂_f(ω_a), friction.rs)─► mut: PMSM + inverter, FOC, torque mode
//!  supply V0 ═ DC bus ═╡                                              │ shaft a (J_a)
//!                      │                                         coupling k, c (twist θ)
//!                      └─ load: PMSM + inverter, FOC ◄─ speed PI ◄─ ω_ref − ω_b   shaft b (J_b, τ_f)
//!
//!  J_a·dω_a/dt = τ_mut − (k·θ + c·(ω_a − ω_b))                      plant/ (shaft nodes, coupling)
//!  J_b·dω_b/dt = (k·θ + c·(ω_a − ω_b)) + τ_load − τ_f(ω_b)          τ_f: 004 eq. 5
//!  dθ/dt = ω_a − ω_b,   dθ_m/dt = ω_a,   θ_e = p·θ_m                  (the angle for the phase currents)
//!  τ̂ = K_t·√2·i_rms·sign(i_dc,f)                                    004 eq. 6–7 (torque_estimate.rs)
//!  τ_fb = τ̂ − τ̂_f(ω_a)                                               what the vehicle's motor gives
//! ```
//!
//! Both drives share the DC bus of one laboratory supply (004: "both inverters share their
//! DC-bus to enable the recirculation of the generated power"). Both inverters control torque as
//! 004's do, by the q current with `i_d = 0` and no field weakening (004 §5 leaves it out):
//! `i_q* = τ*/K_t`, `K_t = 1.5·p·ψ`, exact for `i_d = 0` whatever the saliency, within the
//! current limit `|i_q*| ≤ I_max` (saturated and counted: [`VirtualBench::saturated_micro_steps`]).
//! The plant's drives take these as current references ([`crate::plant::DriveMode::Current`]),
//! ramped in at 1 kHz, and run their dq current loops every micro-step ([`crate::drive::pmsm`]).
//! Not the torque mode of a vehicle's drive: that one backs a braking request off to the point of
//! most regeneration, so at standstill it cannot brake at all — a load machine holding a shaft
//! must (it draws its copper loss from the bus while it does). The load machine's speed loop is a
//! PI with anti-windup within ± its torque limit, run every micro-step on its measured speed. The bench is stepped by exchange
//! periods `h` (a co-simulation master's step) in `n = ⌈h/h_max⌉` equal micro-steps, `h_max` the
//! windings' explicit-RK4 limit ([`crate::plant::Plant::recommended_step_s`]); its inputs
//! are held over `h` (zero-order hold).
//!
//! The friction sits on the load's shaft: 004 identifies it as the difference between the two
//! machines' torques at constant speed, and names it the loading machine's. The machines' own
//! `[motor.friction]` is whatever the bench file gives (004's bench file gives it all to the shaft).
//!
//! The torque fed back, `τ_fb`, is the estimate less the feed-forward: at steady state it is the
//! request, and the motor under test then behaves as a machine without the bench's friction —
//! the one 004 scales to (Table 2, "PMSM without friction"). The energy the bench measures
//! ([`BenchEnergy`]) is the DC energy into each inverter, `∫ P_dc dt` sampled at each
//! micro-step's start (the powers with the commands held over it), independent of the plant's
//! energy channels; [`super::bench_ledger`] closes it against them.

use crate::control::{Pi, PiState};
use crate::drive::Drive;
use crate::machines::pmsm::Pmsm;
use crate::mechanics::{CompliantCoupling, Shaft};
use crate::params::{self, ParamError};
use crate::plant::{DriveMode, Initial, Plant, PlantBuilder, PlantError, Store};
use crate::vehicle::Auxiliaries;

use super::friction::{BenchFriction, FrictionCompensation};
use super::torque_estimate::{TorqueEstimate, TorqueEstimator, measured_phase_currents_a};

/// Plant part names (the plant's outputs are `<part>.<signal>`).
pub mod parts {
    /// The motor under test.
    pub const MOTOR: &str = "mut";
    /// The load machine.
    pub const LOAD: &str = "load";
    /// The motor under test's shaft.
    pub const MOTOR_SHAFT: &str = "mut_shaft";
    /// The load machine's shaft.
    pub const LOAD_SHAFT: &str = "load_shaft";
    /// The coupling.
    pub const COUPLING: &str = "coupling";
    /// The laboratory supply.
    pub const SUPPLY: &str = "supply";
}

/// Everything the virtual bench is made of (validated parts; the bench file's `[xil]` sections
/// become this).
#[derive(Debug, Clone)]
pub struct VirtualBenchParams {
    /// The motor under test: a PMSM with its inverter and FOC.
    pub motor: Drive,
    /// The load machine: a PMSM with its inverter and FOC (speed mode).
    pub load: Drive,
    /// Inertia on the motor under test's side of the coupling (rotor, hub), kg·m².
    pub motor_inertia_kgm2: f64,
    /// Inertia on the load's side, kg·m².
    pub load_inertia_kgm2: f64,
    /// The coupling between the two shafts.
    pub coupling: CompliantCoupling,
    /// The bench friction, 004 eq. 5 (on the load's shaft).
    pub friction: BenchFriction,
    /// Whether the motor under test's reference carries the friction feed-forward.
    pub compensation: FrictionCompensation,
    /// The DC supply, V.
    pub supply_voltage_v: f64,
    /// Its internal resistance, Ω.
    pub supply_resistance_ohm: f64,
    /// The load machine's speed loop: rad/s error → N·m (output limits: its torque range).
    pub speed_loop: Pi,
    /// Cut-off of the filter on the DC current eq. 7 takes the sign of, Hz (004: 5.12).
    pub dc_filter_hz: f64,
}

/// A speed PI for the load machine tuned to a bandwidth: `k_p = J·ω_c`, `k_i = k_p·ω_c/4`
/// (a double pole-pair at `ω_c/2`-ish, no overshoot worth noting), limits `±τ_max`.
pub fn speed_loop_for_bandwidth(
    total_inertia_kgm2: f64,
    bandwidth_hz: f64,
    torque_limit_nm: f64,
) -> Result<Pi, ParamError> {
    let j = params::positive("speed_loop.inertia_kgm2", total_inertia_kgm2)?;
    let f = params::positive("speed_loop.bandwidth_hz", bandwidth_hz)?;
    let t = params::positive("speed_loop.torque_limit_nm", torque_limit_nm)?;
    let wc = 2.0 * std::f64::consts::PI * f;
    let kp = j * wc;
    Pi::new("speed_loop", kp, kp * wc / 4.0, -t, t)
}

/// The PMSM inside a drive, or an error naming the role.
fn pmsm_of(drive: &Drive, role: &str) -> Result<Pmsm, ParamError> {
    match drive {
        Drive::Pmsm { q, .. } => Ok(q.machine),
        _ => Err(ParamError::invalid(
            role,
            "the virtual bench takes PMSM drives (model = \"pmsm\" with [motor_controller])",
        )),
    }
}

/// The DC energies the bench measures, J (sampled at each micro-step's start).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BenchEnergy {
    /// `∫ P_dc dt` into the motor under test's inverter (signed: regeneration is negative).
    pub motor_dc_j: f64,
    /// `∫ |P_dc| dt` of the motor under test.
    pub motor_dc_gross_j: f64,
    /// `∫ max(P_dc, 0) dt` of the motor under test.
    pub motor_dc_positive_j: f64,
    /// `∫ P_dc dt` into the load's inverter (signed).
    pub load_dc_j: f64,
    /// `∫ |P_dc| dt` of the load.
    pub load_dc_gross_j: f64,
    /// `∫ τ_em·ω dt` of the motor under test: its air-gap work (004 Fig. 14 "PMSM shaft").
    pub motor_air_gap_j: f64,
}

/// What the bench reports after an exchange period.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BenchOutputs {
    /// 004 eq. 7: the motor under test's torque from its phase currents, N·m.
    pub estimated_torque_nm: f64,
    /// The estimate less the friction feed-forward: the torque the vehicle's motor gives, N·m.
    pub feedback_torque_nm: f64,
    /// The motor under test's reference (request + feed-forward), N·m.
    pub motor_torque_reference_nm: f64,
    /// Its electromagnetic torque in the model (what eq. 7 estimates), N·m.
    pub motor_electromagnetic_torque_nm: f64,
    /// The load machine's shaft torque, N·m (motoring positive).
    pub load_torque_nm: f64,
    /// Its speed loop's torque reference, N·m.
    pub load_torque_reference_nm: f64,
    /// The torque the coupling carries from the motor under test to the load, N·m.
    pub coupling_torque_nm: f64,
    /// The bench friction, N·m.
    pub friction_torque_nm: f64,
    /// The motor under test's shaft speed, rad/s.
    pub motor_speed_radps: f64,
    /// The load's shaft speed, rad/s.
    pub load_speed_radps: f64,
    /// DC power into the motor under test's inverter, W.
    pub motor_dc_power_w: f64,
    /// DC power into the load's inverter, W.
    pub load_dc_power_w: f64,
    /// The bus voltage, V.
    pub bus_voltage_v: f64,
    /// The eq. 6 RMS current and the filtered DC current.
    pub estimate: TorqueEstimate,
    /// The motor under test's d and q currents, A (peak phase).
    pub motor_dq_current_a: [f64; 2],
    /// Its electrical angle, rad, in [0, 2π).
    pub electrical_angle_rad: f64,
}

/// The bench's stored energy by form, J.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StoredEnergy {
    /// `½·J_a·ω_a² + ½·J_b·ω_b²`.
    pub kinetic_j: f64,
    /// `½·k·θ²`.
    pub spring_j: f64,
    /// The windings', `½·1.5·(L_d·i_d² + L_q·i_q²)` of each machine.
    pub magnetic_j: f64,
}

/// The virtual bench: the plant, its input slots, the estimator and the measured energies.
#[derive(Debug, Clone)]
pub struct VirtualBench {
    plant: Plant,
    /// The q-current reference inputs of the motor under test and the load.
    q_current_slot: [usize; 2],
    /// Their torque constants `K_t`, N·m/A, and current limits, A (peak).
    torque_constant_nm_per_a: [f64; 2],
    max_current_a: [f64; 2],
    speed_loop: Pi,
    speed_loop_state: PiState,
    load_torque_reference_nm: f64,
    saturated_micro_steps: u64,
    friction: BenchFriction,
    compensation: FrictionCompensation,
    pole_pairs: u32,
    inertia_kgm2: [f64; 2],
    coupling: CompliantCoupling,
    max_micro_step_s: f64,
    request_nm: f64,
    speed_reference_radps: f64,
    mechanical_angle_rad: f64,
    estimator: TorqueEstimator,
    energy: BenchEnergy,
    initial_stored: StoredEnergy,
    micro_steps: u64,
    outputs: BenchOutputs,
}

/// Node indices in the plant (build order).
const MOTOR_NODE: usize = 0;
const LOAD_NODE: usize = 1;

impl VirtualBench {
    /// Assembles the plant from `p`, at rest. `max_micro_step_s` caps the micro-step (default:
    /// the windings' explicit-RK4 limit).
    pub fn new(p: &VirtualBenchParams, max_micro_step_s: Option<f64>) -> Result<Self, PlantError> {
        let m = pmsm_of(&p.motor, "xil.motor")?;
        let lm = pmsm_of(&p.load, "xil.load")?;
        let mut b = PlantBuilder::new().bus(
            parts::SUPPLY,
            Store::Ideal { voltage_v: p.supply_voltage_v, resistance_ohm: p.supply_resistance_ohm },
            Auxiliaries::none(),
        )?;
        let a = b.shaft(
            parts::MOTOR_SHAFT,
            Shaft::new("xil.motor_inertia_kgm2", p.motor_inertia_kgm2, None)?,
            None,
        )?;
        let l = b.shaft(
            parts::LOAD_SHAFT,
            Shaft::new("xil.load_inertia_kgm2", p.load_inertia_kgm2, Some(p.friction.law()))?,
            None,
        )?;
        b.coupling(parts::COUPLING, p.coupling, a, l)?;
        b.drive(parts::MOTOR, p.motor.clone(), a, DriveMode::Current)?;
        b.drive(parts::LOAD, p.load.clone(), l, DriveMode::Current)?;
        let plant = b.build(&Initial::default())?;
        let limit = plant.recommended_step_s();
        let max_micro_step_s = match max_micro_step_s {
            Some(h) => params::within("xil.max_micro_step_s", h, 1e-8, limit)?,
            None => limit,
        };
        let q_current_slot = [
            plant.input_index(&format!("{}.q_current_ref_a", parts::MOTOR))?,
            plant.input_index(&format!("{}.q_current_ref_a", parts::LOAD))?,
        ];
        let estimator = TorqueEstimator::new(m.torque_constant_nm_per_a(), p.dc_filter_hz, max_micro_step_s)?;
        let mut bench = Self {
            plant,
            q_current_slot,
            torque_constant_nm_per_a: [m.torque_constant_nm_per_a(), lm.torque_constant_nm_per_a()],
            max_current_a: [m.max_current_a, lm.max_current_a],
            speed_loop: p.speed_loop,
            speed_loop_state: PiState::default(),
            load_torque_reference_nm: 0.0,
            saturated_micro_steps: 0,
            friction: p.friction,
            compensation: p.compensation,
            pole_pairs: m.pole_pairs,
            inertia_kgm2: [p.motor_inertia_kgm2, p.load_inertia_kgm2],
            coupling: p.coupling,
            max_micro_step_s,
            request_nm: 0.0,
            speed_reference_radps: 0.0,
            mechanical_angle_rad: 0.0,
            estimator,
            energy: BenchEnergy::default(),
            initial_stored: StoredEnergy::default(),
            micro_steps: 0,
            outputs: BenchOutputs::default(),
        };
        bench.initial_stored = bench.stored_energy();
        bench.outputs = bench.read_outputs();
        Ok(bench)
    }

    /// The plant (its ledger, outputs by name).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The bench friction.
    pub fn friction(&self) -> &BenchFriction {
        &self.friction
    }

    /// The largest micro-step, s.
    pub fn max_micro_step_s(&self) -> f64 {
        self.max_micro_step_s
    }

    /// Micro-steps taken so far.
    pub fn micro_steps(&self) -> u64 {
        self.micro_steps
    }

    /// Time, s.
    pub fn time_s(&self) -> f64 {
        self.plant.time_s()
    }

    /// The motor under test's torque request, N·m (held until set again).
    pub fn set_torque_request_nm(&mut self, torque_nm: f64) -> Result<(), PlantError> {
        if !torque_nm.is_finite() {
            return Err(PlantError::NonFiniteInput { name: "torque_request_nm".into(), value: torque_nm });
        }
        self.request_nm = torque_nm;
        Ok(())
    }

    /// The load machine's speed reference, rad/s (held until set again).
    pub fn set_speed_reference_radps(&mut self, speed_radps: f64) -> Result<(), PlantError> {
        if !speed_radps.is_finite() {
            return Err(PlantError::NonFiniteInput {
                name: "speed_reference_radps".into(),
                value: speed_radps,
            });
        }
        self.speed_reference_radps = speed_radps;
        Ok(())
    }

    /// Micro-steps in which a machine's torque reference exceeded its current limit (saturated to
    /// it).
    pub fn saturated_micro_steps(&self) -> u64 {
        self.saturated_micro_steps
    }

    /// Sets machine `k`'s q-current reference for torque `t` (N·m), saturated to its limit;
    /// returns whether it saturated.
    #[inline]
    fn command_torque(&mut self, k: usize, torque_nm: f64) -> Result<bool, PlantError> {
        let i = torque_nm / self.torque_constant_nm_per_a[k];
        let limit = self.max_current_a[k];
        self.plant.set_input_at(self.q_current_slot[k], i.clamp(-limit, limit))?;
        Ok(i.abs() > limit)
    }

    /// The torque request held now, N·m.
    pub fn torque_request_nm(&self) -> f64 {
        self.request_nm
    }

    /// The speed reference held now, rad/s.
    pub fn speed_reference_radps(&self) -> f64 {
        self.speed_reference_radps
    }

    /// Advances the bench by one exchange period `h_s` in equal micro-steps no longer than
    /// [`Self::max_micro_step_s`], with the inputs held.
    pub fn advance(&mut self, h_s: f64) -> Result<(), PlantError> {
        if !(h_s.is_finite() && h_s > 0.0) {
            return Err(PlantError::BadStep { h_s });
        }
        let n = (h_s / self.max_micro_step_s * (1.0 - 1e-12)).ceil().max(1.0);
        let dt = h_s / n;
        for _ in 0..n as u64 {
            self.micro_step(dt)?;
        }
        self.outputs = self.read_outputs();
        Ok(())
    }

    #[inline]
    fn micro_step(&mut self, dt: f64) -> Result<(), PlantError> {
        let w0 = self.plant.node_speed(MOTOR_NODE);
        let reference = self.compensation.reference_nm(&self.friction, self.request_nm, w0);
        let (t_load, s) = self.speed_loop.step(
            &self.speed_loop_state,
            self.speed_reference_radps - self.plant.node_speed(LOAD_NODE),
            0.0,
            dt,
        );
        self.speed_loop_state = s;
        self.load_torque_reference_nm = t_load;
        let saturated = self.command_torque(0, reference)? | self.command_torque(1, t_load)?;
        self.saturated_micro_steps += u64::from(saturated);
        self.plant.step(dt)?;
        self.micro_steps += 1;
        // The powers over the step: its first stage, with the commands held over it.
        let s = self.plant.step_start();
        let (p_m, p_l) = (s.drive[0].dc_power_w, s.drive[1].dc_power_w);
        let e = &mut self.energy;
        e.motor_dc_j += p_m * dt;
        e.motor_dc_gross_j += p_m.abs() * dt;
        e.motor_dc_positive_j += p_m.max(0.0) * dt;
        e.load_dc_j += p_l * dt;
        e.load_dc_gross_j += p_l.abs() * dt;
        e.motor_air_gap_j += s.drive[0].electromagnetic_torque_nm * s.shaft_speed_radps[0] * dt;
        let v_bus = s.bus.voltage_v.max(1e-9);
        let i_dc = p_m / v_bus;
        // The angle by the trapezoidal rule on the shaft speed.
        let w1 = self.plant.node_speed(MOTOR_NODE);
        self.mechanical_angle_rad =
            (self.mechanical_angle_rad + 0.5 * (w0 + w1) * dt).rem_euclid(std::f64::consts::TAU);
        let [i_d, i_q] = self.plant.drive_currents_a(0);
        let abc = measured_phase_currents_a(i_d, i_q, self.electrical_angle_rad());
        self.estimator.update(abc, i_dc, dt);
        Ok(())
    }

    /// The motor under test's electrical angle `p·θ_m`, rad, in [0, 2π).
    pub fn electrical_angle_rad(&self) -> f64 {
        (f64::from(self.pole_pairs) * self.mechanical_angle_rad).rem_euclid(std::f64::consts::TAU)
    }

    fn read_outputs(&self) -> BenchOutputs {
        let ev = self.plant.evaluate();
        let (w_a, w_b) = (ev.node_speed[MOTOR_NODE], ev.node_speed[LOAD_NODE]);
        let est = self.estimator.last();
        let reference = self.compensation.reference_nm(&self.friction, self.request_nm, w_a);
        BenchOutputs {
            estimated_torque_nm: est.torque_nm,
            feedback_torque_nm: est.torque_nm - (reference - self.request_nm),
            motor_torque_reference_nm: reference,
            motor_electromagnetic_torque_nm: ev.drive[0].electromagnetic_torque_nm,
            load_torque_nm: ev.drive[1].shaft_torque_nm,
            load_torque_reference_nm: self.load_torque_reference_nm,
            coupling_torque_nm: ev.coupling_torque_nm[0],
            friction_torque_nm: ev.shaft[LOAD_NODE].friction_torque_nm,
            motor_speed_radps: w_a,
            load_speed_radps: w_b,
            motor_dc_power_w: ev.drive[0].dc_power_w,
            load_dc_power_w: ev.drive[1].dc_power_w,
            bus_voltage_v: ev.bus.voltage_v,
            estimate: est,
            motor_dq_current_a: self.plant.drive_currents_a(0),
            electrical_angle_rad: self.electrical_angle_rad(),
        }
    }

    /// The outputs after the last exchange period.
    pub fn outputs(&self) -> &BenchOutputs {
        &self.outputs
    }

    /// The DC energies measured so far.
    pub fn energy(&self) -> &BenchEnergy {
        &self.energy
    }

    /// The energy the bench holds now, by form.
    pub fn stored_energy(&self) -> StoredEnergy {
        let (w_a, w_b) = (self.plant.node_speed(MOTOR_NODE), self.plant.node_speed(LOAD_NODE));
        let [ja, jb] = self.inertia_kgm2;
        let twist = self.plant.state()[self.plant.parts().couplings[0].offset];
        StoredEnergy {
            kinetic_j: 0.5 * ja * w_a * w_a + 0.5 * jb * w_b * w_b,
            spring_j: self.coupling.stored_energy_j(twist),
            magnetic_j: self.plant.drives_stored_energy_j(),
        }
    }

    /// The energy held at the start.
    pub fn initial_stored_energy(&self) -> StoredEnergy {
        self.initial_stored
    }
}

impl VirtualBenchParams {
    /// The virtual bench of a validated XiL bench file: its two drives, rotor inertias, coupling,
    /// friction (`[friction]` on the shaft line, the machines' own inside them), supply, and the
    /// load's speed loop tuned to `[load_speed_loop].bandwidth_hz` on both rotors
    /// ([`speed_loop_for_bandwidth`], limits ± the load's torque at its current limit), with
    /// 004's friction feed-forward and 5.12 Hz DC-current filter.
    pub fn from_bench(b: &crate::xil::XilBench) -> Result<Self, ParamError> {
        let load = pmsm_of(&b.load.drive, "load_motor")?;
        let j = [b.motor.pmsm.rotor_inertia_kgm2, b.load.pmsm.rotor_inertia_kgm2];
        let friction = BenchFriction::from_laws(
            &b.config.friction,
            "friction",
            [b.motor.pmsm.friction, b.load.pmsm.friction],
        )?;
        Ok(Self {
            motor: b.motor.drive.clone(),
            load: b.load.drive.clone(),
            motor_inertia_kgm2: j[0],
            load_inertia_kgm2: j[1],
            coupling: b.coupling,
            friction,
            compensation: FrictionCompensation::FeedForward,
            supply_voltage_v: b.dc_bus_voltage_v,
            supply_resistance_ohm: b.dc_bus_source_resistance_ohm,
            speed_loop: speed_loop_for_bandwidth(
                j[0] + j[1],
                b.load_speed_loop_bandwidth_hz,
                load.torque_constant_nm_per_a() * load.max_current_a,
            )?,
            dc_filter_hz: super::torque_estimate::DC_CURRENT_FILTER_HZ,
        })
    }
}
