//! Scaled motor-in-the-loop testing (004, issue 11): a small PMSM bench standing in for a
//! vehicle's traction motor.
//!
//! - [`friction`]: the bench friction (004 eq. 5) and its feed-forward compensation;
//! - [`torque_estimate`]: the torque from the phase currents (004 eq. 6–7);
//! - [`virtual_bench`]: the two PMSMs on one compliant shaft as an open plant, stepped by
//!   exchange periods in micro-steps;
//! - [`bench_ledger`]: the bench's energy balance.

pub mod bench_ledger;
pub mod friction;
pub mod torque_estimate;
pub mod virtual_bench;

pub use bench_ledger::BenchLedger;
pub use friction::{BenchFriction, FrictionCompensation};
pub use torque_estimate::{TorqueEstimate, TorqueEstimator};
pub use virtual_bench::{
    BenchEnergy, BenchOutputs, VirtualBench, VirtualBenchParams, speed_loop_for_bandwidth,
};
