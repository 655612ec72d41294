//! Rotating mechanics outside the machines: a shaft's inertia and friction, the loads on it, the
//! couplings between shafts, a gear or chain stage, a wheel standing on a roller. These are the
//! mechanical parts of the open plant ([`crate::plant`]); each is parameters plus pure functions
//! of speed (and, for a compliant coupling, twist), with no knowledge of a simulator.
//!
//! Sign conventions (`docs/conventions.md`): speeds positive forward; a torque acting on a shaft
//! is positive when it accelerates it forward; friction and load torques are given as the torque
//! they *oppose* positive motion with, so they enter a shaft's balance with a minus sign:
//! `J·dω/dt = Σ T_drive − T_friction − T_load ± T_coupling`.

pub mod contact;
pub mod coupling;
pub mod gear;
pub mod load;
pub mod shaft;

pub use contact::{SlipLaw, WheelOnRoller};
pub use coupling::{CompliantCoupling, CompliantCouplingConfig};
pub use gear::Gear;
pub use load::{LoadTorque, LoadTorqueConfig};
pub use shaft::Shaft;
