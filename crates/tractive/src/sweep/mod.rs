//! Parameter sweeps: one vehicle over one cycle, many times, with vehicle-file keys varied over
//! a grid or a Latin hypercube; one table row per run (`docs/sweep.md`).
//!
//! - [`spec`]: the axes (`key=start:stop:n`, `key=v1,v2,…`, `key=start:stop`) and the design
//!   (full factorial, or [`lhs`]'s Latin hypercube), and each run's input values ([`Points`]);
//! - the keys: a number of the vehicle file replaced by its dotted key, the vehicle validated as
//!   the file would be ([`Template`], `vehicle/keys.rs`, shared with `optimize`);
//! - [`runner`]: [`run_sweep`] — runs in parallel on a rayon pool, in parts of consecutive runs,
//!   each part's rows in run order whatever the thread count; a run that fails is a row with its
//!   error; `--shard K/N` takes the runs `i ≡ K (mod N)`;
//! - [`columns`]: every summary figure as a column;
//! - [`sink`]: where the rows go ([`SweepSink`]): memory ([`MemorySink`]) or a folder of Parquet
//!   parts with a manifest written after each part (`ParquetSink`), from which an interrupted
//!   sweep resumes.
//!
//! ```
//! use tractive::sweep::{Axis, Design, MemorySink, SweepOptions, SweepSpec, run_sweep};
//! let spec = SweepSpec {
//!     vehicle: "bmw-i3".into(),
//!     cycle: "udds".into(),
//!     axes: vec![Axis::parse("body.curb_mass_kg=1100:1300:3").unwrap()],
//!     design: Design::Factorial,
//! };
//! let mut sink = MemorySink::default();
//! let report = run_sweep(&spec, &SweepOptions::default(), &mut sink).unwrap();
//! assert_eq!((report.ran, report.failed), (3, 0));
//! let wh: Vec<f64> = sink.rows.iter().map(|r| r.result.as_ref().unwrap().battery_net_wh_per_km).collect();
//! assert!(wh[0] < wh[1] && wh[1] < wh[2], "heavier uses more: {wh:?}");
//! ```

pub mod columns;
#[cfg(feature = "parquet")]
pub mod folder;
pub mod lhs;
pub mod runner;
pub mod sink;
pub mod spec;

pub use crate::vehicle::keys::Template;
pub use runner::{
    Shard, SweepHeader, SweepMode, SweepObserver, SweepOptions, SweepReport, SweepRow, run_sweep,
    run_sweep_observed,
};
#[cfg(feature = "parquet")]
pub use sink::ParquetSink;
pub use sink::{MemorySink, SweepSink};
pub use spec::{Axis, AxisValues, Design, Points, SweepSpec};

/// Why a sweep cannot run (a failed run is not one of these: it is a row with its error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// An axis that does not parse.
    #[error("`{text}`: {message}")]
    Axis {
        /// The axis as given.
        text: String,
        /// What is wrong.
        message: String,
    },
    /// Axes that do not make a design (none, a key twice, a list in a hypercube, too many runs).
    #[error("{0}")]
    Design(String),
    /// A swept key that is not a number of the vehicle file.
    #[error("`{key}` is not a number in the vehicle file of {vehicle}; its numbers: {allowed}")]
    UnknownKey {
        /// The key as given.
        key: String,
        /// The vehicle's name.
        vehicle: String,
        /// The file's numeric keys, array indices written `[i]`.
        allowed: String,
    },
    /// The vehicle or the cycle cannot be loaded.
    #[error("{0}")]
    Load(String),
    /// A shard that does not exist.
    #[error("shard {index}/{count}: {message}")]
    Shard {
        /// K.
        index: u64,
        /// N.
        count: u64,
        /// What is wrong.
        message: String,
    },
    /// The output folder holds something else: another sweep, or files no sweep writes.
    #[error("{dir}: {message}")]
    Folder {
        /// The folder.
        dir: String,
        /// What it holds and what to do.
        message: String,
    },
    /// A result file could not be written or read.
    #[error("{0}")]
    Write(String),
    /// The thread pool could not be built.
    #[error("the thread pool: {0}")]
    Threads(String),
}

impl SweepError {
    /// Whether the error comes from the input (exit code 2), not from the machine.
    pub fn is_input(&self) -> bool {
        !matches!(self, Self::Write(_) | Self::Threads(_))
    }
}
