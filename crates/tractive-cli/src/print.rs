//! Everything the commands print goes through here, never through `println!`, which panics
//! ("failed printing to stdout") when stdout is a full disk or a pipe whose reader has gone.
//!
//! - stdout: [`out!`](crate::out) and [`outln!`](crate::outln) return a [`CliError`]: a closed pipe
//!   (`tractive run --json | head -3`) is [`CliError::BrokenPipe`] — no message, exit 141, the
//!   status a shell reports for a writer stopped by SIGPIPE, so `set -o pipefail` still sees the
//!   output was cut short; any other failure (ENOSPC on `> /dev/full`) is an error naming stdout,
//!   exit 1 like every output that cannot be written. `main` flushes at the end, so a failure of
//!   the last buffered bytes is reported too.
//! - stderr: [`note`] writes a line and ignores a failure — when stderr itself cannot be written
//!   there is nowhere left to say so, and the exit code still tells.

use std::fmt;
use std::io::{self, Write};

use crate::CliError;

/// Writes formatted text to stdout; `?` it.
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => { $crate::print::stdout(format_args!($($arg)*)) };
}

/// Writes formatted text and a newline to stdout; `?` it.
#[macro_export]
macro_rules! outln {
    () => { $crate::print::stdout(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::print::stdout(format_args!("{}\n", format_args!($($arg)*))) };
}

/// Writes to stdout, mapping a failure to the error `main` reports.
pub fn stdout(args: fmt::Arguments<'_>) -> Result<(), CliError> {
    io::stdout().lock().write_fmt(args).map_err(stdout_error)
}

/// Flushes stdout (the last line may still sit in its buffer).
pub fn flush() -> Result<(), CliError> {
    io::stdout().lock().flush().map_err(stdout_error)
}

/// A failed write to stdout as the error `main` reports.
pub fn stdout_error(e: io::Error) -> CliError {
    if e.kind() == io::ErrorKind::BrokenPipe {
        CliError::BrokenPipe
    } else {
        CliError::Other(format!("cannot write to stdout: {e}"))
    }
}

/// Writes a line to stderr; a failure is ignored (see the module header).
pub fn note(line: &str) {
    // Nowhere left to report a failure of stderr itself.
    let _ = writeln!(io::stderr().lock(), "{line}");
}
