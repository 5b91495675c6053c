//! What ends a command early: each error knows its exit code and how it is shown. Subcommands
//! return `Result<ExitCode, CliError>` and pass errors up with `?`; [`super::run`] prints them
//! once, at the top.

use super::exit;
use std::fmt::Display;
use std::process::ExitCode;

/// Why a command could not do its work.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad command-line usage (exit 2).
    #[error("{0}")]
    Usage(String),
    /// An unreadable file, bad data, a value the library refuses (exit 31).
    #[error("{0}")]
    Input(String),
    /// Faults located in input files, already drawn by miette (exit 31).
    #[error("{0}")]
    Diagnostics(String),
    /// A construct the planner or the chosen heuristic does not support (exit 34).
    #[error("{0}")]
    Unsupported(String),
    /// Output that could not be written: a report, a plan file (exit 74).
    #[error("{0}")]
    Output(String),
    /// A negative verdict found before the command's work could start (a scene whose axioms
    /// describe no valid graph): the report goes to stdout, as a verdict's does (exit 1).
    #[error("{0}")]
    Verdict(String),
}

impl CliError {
    /// An input error from anything that displays.
    pub fn input(message: impl Display) -> Self {
        CliError::Input(message.to_string())
    }

    /// An output error from anything that displays.
    pub fn output(message: impl Display) -> Self {
        CliError::Output(message.to_string())
    }

    /// The process's exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) => exit::USAGE,
            CliError::Input(_) | CliError::Diagnostics(_) => exit::INPUT_ERROR,
            CliError::Unsupported(_) => exit::UNSUPPORTED,
            CliError::Output(_) => exit::OUTPUT_ERROR,
            CliError::Verdict(_) => exit::INVALID,
        }
    }
}

/// What a subcommand returns: its exit code (a verdict: 0, 1, the planner's codes), or the
/// error that ended it.
pub type CliResult = Result<ExitCode, CliError>;

/// A verdict's exit code as a [`CliResult`].
pub fn code(code: u8) -> CliResult {
    Ok(ExitCode::from(code))
}
