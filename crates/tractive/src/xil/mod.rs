//! Scaled electric-motor-in-the-loop testing (document 004, D'hondt et al., ICINCO 2020).
//!
//! 004 tests a BMW i3's traction motor on a small bench: the motor under test (SuT) is a 170 W
//! PMSM on its inverter in torque mode, fed the downscaled torque request of a real-time vehicle
//! model's VCU; a second, identical PMSM in speed mode follows the downscaled speed of the vehicle
//! model; the SuT's torque, measured and scaled up, drives the vehicle model. Dimensionless groups
//! fix the scale factors, and the bench's measured energy is scaled back up to the vehicle (Wh/km
//! on the NEDC).
//!
//! - [`config`]: the XiL bench file (`docs/xil.md`, "Bench file") and its validation;
//! - [`scale`]: the dimensionless groups, the scale factors between the vehicle's traction motor
//!   and the bench, both normalised envelopes, and a cycle's operating points mapped onto the
//!   bench with the overload listed (004 §5, Table 2, Fig. 10);
//! - [`friction`]: the bench friction (004 eq. 5) and its feed-forward compensation;
//! - [`torque_estimate`]: the torque from the phase currents (004 eq. 6–7);
//! - [`virtual_bench`]: the two PMSMs on one compliant shaft as an open plant, stepped by
//!   exchange periods in micro-steps;
//! - [`bench_ledger`]: the bench's energy balance;
//! - [`bench_slave`]: the virtual bench as a co-simulation slave, with the scaling at its edge;
//! - [`upscale`]: the bench's torque and speed back to the vehicle's battery (004 Figs. 14–17);
//! - [`monitor`]: the loop's data logger (figures integrated as the run goes, decimated rows);
//! - [`closed_loop`]: 004's loop — vehicle, driver/VCU, bench, logger — under the master.
//!
//! # Equations
//!
//! Dimensionless groups (004 §5, after Szirtes and Rózsa; not numbered in 004):
//!
//! ```text
//! π1 = ω/ω_max        π2 = τ/τ_max        π3 = P_max/(ω_max·τ_max)
//! ```
//!
//! Equal π1 and π2 on the vehicle's motor and the bench's (tilde) give the scale factors
//!
//! ```text
//! k_τ = τ̃_max/τ_max     k_ω = ω̃_max/ω_max     (004 Table 2 without friction: 1.03e-3, 0.517)
//! τ̃ = k_τ·τ,   ω̃ = k_ω·ω,   P̃ = k_τ·k_ω·P
//! ```
//!
//! π3 is not matched (0.229 for the EV motor, 0.979 for the bench), so the power of an operating
//! point scales by `k_P = k_τ·k_ω`, not by the ratio of the maximum powers `P̃_max/P_max`.
//!
//! Envelopes, normalised (torque limit to the base speed `π1 = π3`, power limit above):
//!
//! ```text
//! π2_max(π1) = min(1, π3/π1),  0 ≤ π1 ≤ 1
//! ```
//!
//! The bench's friction (004 eq. 5), measured on the shaft line as the difference between the
//! SuT's electromagnetic torque and the load machine's, `τ̃_e = τ̃_l + τ̃_f`:
//!
//! ```text
//! τ̃_f(ω̃) = sign(ω̃)·(τ_f0 + K_f·|ω̃|)                                   004 eq. 5
//! ```
//!
//! takes the shaft torque the SuT can give the vehicle down to `τ̃_max(ω̃) − τ̃_f(ω̃)` when
//! motoring (004 Fig. 10, "PMSM motor (w/ friction)"), and lets it give up to `τ̃_max(ω̃) + τ̃_f(ω̃)`
//! when braking. 004 Table 2's "with friction" column is this curve's maximum torque (263 mN·m)
//! and its power at the maximum speed (151.2 W).
//!
//! The torque estimate of the bench (004 eq. 6–7) and the co-simulation belong to the virtual
//! bench; see `docs/xil.md`.

pub mod bench_ledger;
pub mod bench_slave;
pub mod closed_loop;
pub mod config;
pub mod friction;
pub mod monitor;
pub mod scale;
pub mod torque_estimate;
pub mod upscale;
pub mod virtual_bench;

pub use bench_ledger::BenchLedger;
pub use config::{BenchMachine, Rating, XilBench, XilBenchConfig};
pub use friction::{BenchFriction, FrictionCompensation};
pub use scale::{
    BenchCurve, CycleScaling, Envelopes, MappedPoint, ScaleFactors, Scaling, WithFriction, scale,
};
pub use torque_estimate::{TorqueEstimate, TorqueEstimator};
pub use virtual_bench::{
    BenchEnergy, BenchOutputs, VirtualBench, VirtualBenchParams, speed_loop_for_bandwidth,
};
