//! The `apf` command-line tool: a thin layer over the library.
//!
//! Exit codes (ARCHITECTURE.md): 0 success; 1 a negative verdict; 2 usage error; 31 input error
//! (unreadable file, PDDL syntax or semantic error).

mod cli;

#[global_allocator]
static ALLOCATOR: cli::memory::CappedAllocator = cli::memory::CappedAllocator;

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    cli::run()
}

/// A closed pipe (`apf plan ... | head`) ends the process quietly, as for any Unix tool, rather
/// than making the next write to stdout fail and panic (Rust ignores SIGPIPE by default).
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default before any thread starts has no
    // preconditions; SIG_DFL is always a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
