//! The virtual bench's energy ledger: what the two inverters took from the DC bus, against where
//! it went.
//!
//! ```text
//! E_dc,mut + E_dc,load = Σ losses + ΔE_kinetic + ΔE_spring + ΔE_magnetic + W_load
//! Σ losses = (converter + machine)_mut + (converter + machine)_load + bench friction + coupling damping
//! ```
//!
//! The left side is measured by the bench (`∫ P_dc dt` of each inverter, sampled at the
//! micro-steps: [`super::virtual_bench::BenchEnergy`]); the right side comes from the plant's
//! energy channels (integrated with the states by RK4) and from the states themselves, so the
//! residual tests the one against the other. `W_load` is the work on a shaft load law (none on
//! 004's bench: the load machine's work returns to the bus and is inside `E_dc,load`, negative).
//! The residual is stated over the gross DC energy `∫|P_dc,mut| + ∫|P_dc,load|`: with the load
//! regenerating, the net bus energy is only the losses, and a residual over it would hide the
//! size of the flows.

use crate::plant::Channel;

use super::virtual_bench::{VirtualBench, parts};

/// The closed balance, J.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BenchLedger {
    /// DC energy into the motor under test's inverter (measured).
    pub motor_dc_j: f64,
    /// DC energy into the load's inverter (measured; negative when it regenerates).
    pub load_dc_j: f64,
    /// The motor under test's converter and machine losses (copper, iron, its own friction, inverter).
    pub motor_loss_j: f64,
    /// The load's.
    pub load_loss_j: f64,
    /// The bench friction on the shaft, 004 eq. 5.
    pub friction_loss_j: f64,
    /// The coupling's damping.
    pub coupling_loss_j: f64,
    /// Change of the shafts' kinetic energy.
    pub kinetic_delta_j: f64,
    /// Change of the coupling's spring energy.
    pub spring_delta_j: f64,
    /// Change of the windings' magnetic energy.
    pub magnetic_delta_j: f64,
    /// Work on a shaft load law.
    pub load_work_j: f64,
    /// What the supply delivered (its source `∫V0·I dt`), from the plant.
    pub supply_j: f64,
    /// The supply's resistive loss.
    pub supply_loss_j: f64,
    /// `E_dc,mut + E_dc,load − (Σ losses + Δstored + W_load)`.
    pub residual_j: f64,
    /// `|residual|` over the gross DC energy (0 when nothing moved).
    pub residual_fraction: f64,
}

impl BenchLedger {
    /// The bench's balance since it was built.
    pub fn of(bench: &VirtualBench) -> Self {
        let plant = bench.plant();
        let ledger = plant.ledger();
        let sum = |part: &str, channels: &[Channel]| -> f64 {
            ledger
                .iter()
                .filter(|e| e.part == part && channels.contains(&e.channel))
                .map(|e| e.energy_j)
                .sum()
        };
        let drive = [Channel::ConverterLoss, Channel::MotorLoss, Channel::GearLoss];
        let e = bench.energy();
        let (now, then) = (bench.stored_energy(), bench.initial_stored_energy());
        let mut l = Self {
            motor_dc_j: e.motor_dc_j,
            load_dc_j: e.load_dc_j,
            motor_loss_j: sum(parts::MOTOR, &drive),
            load_loss_j: sum(parts::LOAD, &drive),
            friction_loss_j: sum(parts::MOTOR_SHAFT, &[Channel::ShaftFriction])
                + sum(parts::LOAD_SHAFT, &[Channel::ShaftFriction]),
            coupling_loss_j: sum(parts::COUPLING, &[Channel::CouplingLoss]),
            kinetic_delta_j: now.kinetic_j - then.kinetic_j,
            spring_delta_j: now.spring_j - then.spring_j,
            magnetic_delta_j: now.magnetic_j - then.magnetic_j,
            load_work_j: sum(parts::MOTOR_SHAFT, &[Channel::LoadWork])
                + sum(parts::LOAD_SHAFT, &[Channel::LoadWork]),
            supply_j: sum(parts::SUPPLY, &[Channel::StoreInternal]),
            supply_loss_j: sum(parts::SUPPLY, &[Channel::StoreLoss]),
            ..Self::default()
        };
        l.residual_j = l.motor_dc_j + l.load_dc_j - l.sinks_j();
        let gross = e.motor_dc_gross_j + e.load_dc_gross_j;
        l.residual_fraction = if gross > 0.0 { l.residual_j.abs() / gross } else { 0.0 };
        l
    }

    /// Σ losses + Δstored + load work, J.
    pub fn sinks_j(&self) -> f64 {
        self.motor_loss_j
            + self.load_loss_j
            + self.friction_loss_j
            + self.coupling_loss_j
            + self.kinetic_delta_j
            + self.spring_delta_j
            + self.magnetic_delta_j
            + self.load_work_j
    }
}
