//! The energy channels of a plant: each part declares the powers it integrates (its losses, the
//! energy it takes from or gives to the outside), the plant gives each an integrated state, and
//! the ledger is the sum of what the parts report. The audit closes the balance
//!
//! `Σ inputs − Σ losses − Σ outputs − Δ(stored) = residual`
//!
//! where inputs are what enters from outside the plant (a store's chemical energy, a laboratory
//! supply, a speed source's shaft work), outputs what leaves it without being lost (work on a
//! load, potential energy on a grade), and stored the kinetic, magnetic, spring and capacitive
//! energy the parts hold ([`super::Plant::stored_energy_j`]).

/// What an energy channel counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `∫ a·I dt`: the store's source behind its series resistance (signed: charging is negative).
    StoreInternal,
    /// `∫ max(a·I, 0) dt`.
    StoreInternalDischarge,
    /// The store's resistive (and RC, leakage) losses.
    StoreLoss,
    /// `∫ d/dt(energy in the store's capacitances) dt` (RC branches, a supercapacitor).
    StoreStored,
    /// `∫ max(V·I, 0) dt` at the store's terminals.
    StoreDischarge,
    /// `∫ max(−V·I, 0) dt` at the store's terminals.
    StoreRegen,
    /// Auxiliary loads on the bus.
    Auxiliary,
    /// A drive's converter losses.
    ConverterLoss,
    /// A machine's losses (copper, iron, friction; a PMSM's inverter).
    MotorLoss,
    /// `∫ max(−T·ω, 0) dt` at a machine's shaft.
    MotorRegen,
    /// `∫ Σ v·i dt` from the laboratory supplies of a machine fed at its terminals (signed).
    TerminalInput,
    /// A vehicle's driveline losses.
    DrivelineLoss,
    /// A vehicle's friction brakes.
    FrictionBrake,
    /// Rolling resistance.
    Rolling,
    /// Aerodynamic drag.
    Aero,
    /// Grade: potential energy.
    Grade,
    /// Positive work at a vehicle's wheels.
    WheelPositive,
    /// Braking work at a vehicle's wheels.
    WheelBraking,
    /// A shaft's bearing friction.
    ShaftFriction,
    /// `∫ T_L·ω dt`: work done on a load (signed).
    LoadWork,
    /// `∫ T_s·ω dt`: work a speed source puts into the plant (signed).
    SourceWork,
    /// A compliant coupling's damping loss.
    CouplingLoss,
    /// A gear or chain stage's loss (a geared drive's fourth channel).
    GearLoss,
    /// A wheel-on-roller contact's tyre rolling resistance.
    ContactRolling,
    /// A wheel-on-roller contact's slip loss `F·(v_w − v_r)`.
    SlipLoss,
}

/// How a channel enters the audit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Energy into the plant from outside.
    Input,
    /// Energy turned to heat.
    Loss,
    /// Energy leaving the plant as work or potential energy.
    Output,
    /// Energy held by the parts (counted with the stored energy).
    Stored,
    /// A split of another channel, for reports (not in the balance).
    Memo,
}

impl Channel {
    /// The channel's role in the audit.
    pub fn role(self) -> Role {
        use Channel::*;
        match self {
            StoreInternal | TerminalInput | SourceWork => Role::Input,
            StoreLoss | Auxiliary | ConverterLoss | MotorLoss | DrivelineLoss | FrictionBrake | Rolling
            | Aero | ShaftFriction | CouplingLoss | GearLoss | ContactRolling | SlipLoss => Role::Loss,
            Grade | LoadWork => Role::Output,
            StoreStored => Role::Stored,
            StoreInternalDischarge
            | StoreDischarge
            | StoreRegen
            | MotorRegen
            | WheelPositive
            | WheelBraking => Role::Memo,
        }
    }

    /// Its name in ledgers and reports (`<part>.<name>_j`).
    pub fn name(self) -> &'static str {
        use Channel::*;
        match self {
            StoreInternal => "internal",
            StoreInternalDischarge => "internal_discharge",
            StoreLoss => "loss",
            StoreStored => "stored",
            StoreDischarge => "discharge",
            StoreRegen => "regen",
            Auxiliary => "auxiliary",
            ConverterLoss => "converter_loss",
            MotorLoss => "motor_loss",
            MotorRegen => "motor_regen",
            TerminalInput => "terminal_input",
            DrivelineLoss => "driveline_loss",
            FrictionBrake => "friction_brake",
            Rolling => "rolling",
            Aero => "aero",
            Grade => "grade",
            WheelPositive => "wheel_positive",
            WheelBraking => "wheel_braking",
            ShaftFriction => "friction",
            LoadWork => "load_work",
            SourceWork => "source_work",
            CouplingLoss => "damping_loss",
            GearLoss => "gear_loss",
            ContactRolling => "rolling",
            SlipLoss => "slip_loss",
        }
    }
}

/// One integrated channel of a plant.
#[derive(Debug, Clone, PartialEq)]
pub struct LedgerEntry {
    /// The part that reports it.
    pub part: String,
    /// What it counts.
    pub channel: Channel,
    /// The energy so far, J.
    pub energy_j: f64,
}

/// The energy balance of a plant over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantAudit {
    /// Σ inputs, J.
    pub input_j: f64,
    /// Σ losses, J.
    pub loss_j: f64,
    /// Σ outputs, J.
    pub output_j: f64,
    /// Change of the stored energy, J.
    pub stored_delta_j: f64,
    /// `input − loss − output − stored`, J.
    pub residual_j: f64,
    /// `|residual|` over the largest of the gross terms (0 when nothing moved).
    pub residual_fraction: f64,
}

impl PlantAudit {
    /// The balance of `entries` with the stored energy having changed by `stored_delta_j`
    /// (the parts' states; the store's capacitances are in their [`Channel::StoreStored`]).
    pub fn new(entries: &[LedgerEntry], stored_delta_j: f64) -> Self {
        let mut a = PlantAudit { stored_delta_j, ..Default::default() };
        for e in entries {
            match e.channel.role() {
                Role::Input => a.input_j += e.energy_j,
                Role::Loss => a.loss_j += e.energy_j,
                Role::Output => a.output_j += e.energy_j,
                Role::Stored => a.stored_delta_j += e.energy_j,
                Role::Memo => {}
            }
        }
        a.residual_j = a.input_j - a.loss_j - a.output_j - a.stored_delta_j;
        let scale = a.input_j.abs().max(a.loss_j.abs()).max(a.output_j.abs()).max(a.stored_delta_j.abs());
        a.residual_fraction = if scale > 0.0 { a.residual_j.abs() / scale } else { 0.0 };
        a
    }
}
