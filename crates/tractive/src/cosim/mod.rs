//! Co-simulation: a master that steps slaves at a fixed exchange step and connects their signals
//! by name (004 §3: the vehicle model, the VCU with its driver and the bench as slaves of a
//! real-time master). Generic: it knows nothing of machines or vehicles — the library's models
//! adapt to [`Slave`] (`sim/dynamic/vehicle_slave.rs`, `sim/dynamic/driver_slave.rs`).
//!
//! - [`slave`]: the [`Slave`] trait and [`SignalSpec`];
//! - [`master`]: [`MasterBuilder`] (connections checked by name and unit), [`Master`] (Jacobi
//!   exchange, micro-steps, input reconstruction), offline and wall-clock [`Clock`]s, the
//!   [`OverrunPolicy`];
//! - `schedule` (internal): absolute deadlines, sleep then spin, the overrun policies;
//! - [`jitter`]: timing histograms (mean, p50, p99, max);
//! - [`log`]: every exchanged signal at every exchange, in memory or streamed to Parquet;
//! - [`realtime`]: `SCHED_FIFO` and CPU pinning when permitted, refusals as warnings;
//! - [`frame`]: the versioned frame layout (`docs/xil-frames.md`);
//! - [`transport`]: the [`Transport`](transport::Transport) trait, the in-memory transport, the
//!   [`RemoteSlave`](transport::RemoteSlave) proxy and the [`serve`](transport::serve) loop;
//! - [`udp`]: UDP on loopback (or any network), a slave in another process.
//!
//! `docs/xil.md` (## Co-simulation master) describes the scheme and its choices.

pub mod frame;
pub mod jitter;
pub mod log;
pub mod master;
pub mod realtime;
mod schedule;
pub mod slave;
pub mod transport;
pub mod udp;

pub use log::{ExchangeLog, LogColumn, MemoryLog};
pub use master::{
    Clock, Master, MasterBuilder, MasterError, MasterOptions, OverrunPolicy, OverrunStats, Reconstruction,
    RunReport, SlaveOptions, WallClockOptions,
};
pub use realtime::{RealTimeRequest, RealTimeStatus};
pub use slave::{SignalSpec, Slave, SlaveError};
