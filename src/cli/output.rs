//! Writing to stdout and stderr without panicking: `print!` panics when the write fails (a full
//! disk, `> /dev/full`). Here a failed write ends the process at once with one line on stderr
//! (if stderr still takes it) and exit code [`OUTPUT_ERROR`](super::exit::OUTPUT_ERROR). A closed
//! pipe never gets here: SIGPIPE keeps its default and ends the process quietly (`main.rs`).

use super::exit;
use std::fmt;
use std::io::{self, Write};

/// Writes to stdout; a failed write ends the process (exit 74).
pub fn stdout(args: fmt::Arguments<'_>) {
    if let Err(error) = io::stdout().lock().write_fmt(args) {
        fail("stdout", &error);
    }
}

/// Writes to stderr; a failed write ends the process (exit 74).
pub fn stderr(args: fmt::Arguments<'_>) {
    if let Err(error) = io::stderr().lock().write_fmt(args) {
        fail("stderr", &error);
    }
}

/// Flushes stdout, which keeps what `print!` wrote after the last line break: a write that fails
/// there would otherwise be dropped silently at exit.
pub fn flush() {
    if let Err(error) = io::stdout().lock().flush() {
        fail("stdout", &error);
    }
}

#[cold]
fn fail(stream: &str, error: &io::Error) -> ! {
    let _ = writeln!(io::stderr(), "error: cannot write to {stream}: {error}");
    std::process::exit(i32::from(exit::OUTPUT_ERROR));
}

/// `print!` that ends the process with exit 74 instead of panicking when stdout fails.
macro_rules! out {
    ($($arg:tt)*) => { $crate::cli::output::stdout(format_args!($($arg)*)) };
}

/// `println!` that ends the process with exit 74 instead of panicking when stdout fails.
macro_rules! outln {
    () => { $crate::cli::output::stdout(format_args!("\n")) };
    ($($arg:tt)*) => {
        $crate::cli::output::stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprint!` that ends the process with exit 74 instead of panicking when stderr fails.
macro_rules! err {
    ($($arg:tt)*) => { $crate::cli::output::stderr(format_args!($($arg)*)) };
}

/// `eprintln!` that ends the process with exit 74 instead of panicking when stderr fails.
macro_rules! errln {
    () => { $crate::cli::output::stderr(format_args!("\n")) };
    ($($arg:tt)*) => {
        $crate::cli::output::stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {err, errln, out, outln};
