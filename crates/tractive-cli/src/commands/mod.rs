//! One module per subcommand.
pub mod bench;
pub mod compare;
pub mod cycles;
pub mod report_args;
pub mod run;
pub mod vehicles;
