//! The `apf` command-line tool: a thin layer over the library.
//!
//! Exit codes (ARCHITECTURE.md): 0 success; 1 a negative verdict; 2 usage error; 31 input error
//! (unreadable file, PDDL syntax or semantic error).

mod cli;

#[global_allocator]
static ALLOCATOR: cli::memory::CappedAllocator = cli::memory::CappedAllocator;

fn main() -> std::process::ExitCode {
    cli::run()
}
