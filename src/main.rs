//! The `apf` command-line tool: a thin layer over the library.
//!
//! Exit codes (ARCHITECTURE.md): 0 success; 1 a negative verdict; 2 usage error; 31 input error
//! (unreadable file, PDDL syntax or semantic error).

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
