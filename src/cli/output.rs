//! Writing to stdout and stderr without panicking: `print!` panics when the write fails (a full
//! disk, `> /dev/full`). Here a failed write ends the process at once with one line on stderr
//! (if stderr still takes it) and exit code [`OUTPUT_ERROR`](super::exit::OUTPUT_ERROR). A closed
//! pipe never gets here: SIGPIPE keeps its default and ends the process quietly (`main.rs`).

use super::exit;
use apf_pddl::diagnostic::shorten;
use std::fmt;
use std::io::{self, Write};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Writes to stdout; a failed write ends the process (exit 74).
pub fn stdout(args: fmt::Arguments<'_>) {
    if let Err(error) = io::stdout().lock().write_fmt(args) {
        fail("stdout", &error);
    }
}

/// The longest line written to stderr; longer ones are cut with `…`. Messages of other
/// libraries (TOML, YAML, image decoders) quote the offending line, which may be megabytes long.
const MAX_STDERR_LINE: usize = 1_000;
/// What stderr takes from one run; after it, one line says the rest was left out. Diagnostics are
/// capped per file already; this bounds everything else, whatever the input.
const MAX_STDERR_BYTES: usize = 512 * 1024;

static STDERR_WRITTEN: AtomicUsize = AtomicUsize::new(0);

/// Writes to stderr, each line cut to [`MAX_STDERR_LINE`] characters and the run's total to
/// about [`MAX_STDERR_BYTES`]; a failed write ends the process (exit 74).
pub fn stderr(args: fmt::Arguments<'_>) {
    let text = fmt::format(args);
    let mut bounded = String::with_capacity(text.len().min(MAX_STDERR_BYTES));
    for line in text.split_inclusive('\n') {
        let body = line.strip_suffix('\n').unwrap_or(line);
        bounded.push_str(&shorten(body, MAX_STDERR_LINE));
        if line.ends_with('\n') {
            bounded.push('\n');
        }
    }
    let before = STDERR_WRITTEN.fetch_add(bounded.len(), Ordering::Relaxed);
    let message = if before >= MAX_STDERR_BYTES {
        return;
    } else if before + bounded.len() > MAX_STDERR_BYTES {
        "… (further messages left out: more than 512 KiB on stderr)\n".to_string()
    } else {
        bounded
    };
    if let Err(error) = io::stderr().lock().write_all(message.as_bytes()) {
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
