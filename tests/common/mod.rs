//! Helpers shared by the CLI tests.

use std::path::Path;
use std::process::Command;

/// Runs the `apf` binary with `args` in `dir` (relative to the repository root), colour off;
/// returns "exit N", then stdout and stderr, for snapshots.
pub fn run_apf(dir: &str, args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_apf"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
        .env("NO_COLOR", "1")
        .output()
        .expect("the apf binary runs");
    format!(
        "exit {}\n--- stdout\n{}--- stderr\n{}",
        output
            .status
            .code()
            .map_or("signal".to_string(), |code| code.to_string()),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}
