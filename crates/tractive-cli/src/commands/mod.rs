//! One module per subcommand.
pub mod bench;
pub mod compare;
pub mod cycles;
pub mod fit;
pub mod fit_map;
pub mod fmu;
pub mod report_args;
pub mod rig;
pub mod rig_report;
pub mod rigs;
pub mod run;
pub mod validate;
pub mod vehicles;
pub mod xil;
pub mod xil_benches;
pub mod xil_run;
pub mod xil_scale;
