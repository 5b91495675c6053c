//! Helpers shared by the integration tests: where the IPC benchmark files are.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// `../shared/benchmarks` from the repository root, or `$APF_BENCHMARKS`.
pub fn benchmarks_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("APF_BENCHMARKS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/benchmarks"));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "\n!!!! SKIPPED: the IPC benchmark folder {} is absent; set APF_BENCHMARKS to run this test !!!!\n",
            dir.display()
        );
        None
    }
}

/// Every `.pddl` file under `dir`, sorted.
pub fn pddl_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder).expect("benchmark folder is readable") {
            let path = entry.expect("benchmark entry is readable").path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|ext| ext == "pddl") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The domain file that goes with a problem file: `domain_<problem>`, `<problem>-domain`, or `domain.pddl`.
pub fn domain_for(problem: &Path) -> PathBuf {
    let folder = problem.parent().expect("problem files live in a folder");
    let stem = problem
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default();
    for candidate in [
        format!("domain_{stem}"),
        stem.replace(".pddl", "-domain.pddl"),
    ] {
        let path = folder.join(candidate);
        if path.is_file() {
            return path;
        }
    }
    folder.join("domain.pddl")
}
