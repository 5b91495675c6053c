//! A long fuzz campaign over apf's readers: `benches/fuzz.sh` runs it (niced, release build).
//!
//! ```text
//! cargo run --release --example fuzz_campaign -- [--pddl N] [--perception N] [--seed S]
//!     [--binary PATH --every K] [--dump DIR]
//! ```
//!
//! Runs N PDDL cases and N perception cases of `fuzz/harness.rs` (defaults 1,000,000 and
//! 100,000), each under `catch_unwind`; counts panics, hangs (a case over 10 s) and the most
//! bytes a case would have written (stderr and stdout), and prints the seed of every failure so that it can be
//! replayed. With `--binary`, every K-th PDDL case is also written out and given to the real
//! `apf check` and `apf validate`, each with 10 s to finish: exit 101 (a panic), a signal, a
//! timeout or more than 1 MB on stderr or stdout count as failures. Exit 0 only when nothing failed.
//! `--dump DIR --seed S` writes PDDL case S's domain, problem and plan to DIR, to replay it.

#[path = "../src/cli/diagnostics.rs"]
mod diagnostics;
#[path = "../fuzz/harness.rs"]
mod harness;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A case slower than this is a hang.
const HANG: Duration = Duration::from_secs(10);
/// Stderr above this is a flood.
const FLOOD: usize = 1 << 20;

#[derive(Default)]
struct Tally {
    cases: u64,
    panics: u64,
    hangs: u64,
    floods: u64,
    max_output: usize,
    slowest: Duration,
    slowest_seed: u64,
    slowest_detail: String,
    reached: std::collections::BTreeMap<&'static str, u64>,
    binary_runs: u64,
    binary_failures: u64,
    binary_max_stderr: usize,
    binary_max_stdout: usize,
}

impl Tally {
    fn record(&mut self, kind: &str, seed: u64, outcome: std::thread::Result<harness::Outcome>) {
        self.cases += 1;
        match outcome {
            Err(_) => {
                self.panics += 1;
                println!("PANIC {kind} seed {seed}");
            }
            Ok(outcome) => {
                *self.reached.entry(outcome.reached).or_default() += 1;
                if outcome.elapsed > HANG {
                    self.hangs += 1;
                    println!(
                        "HANG {kind} seed {seed}: {:.1} s",
                        outcome.elapsed.as_secs_f64()
                    );
                }
                if outcome.output_bytes > FLOOD {
                    self.floods += 1;
                    println!("FLOOD {kind} seed {seed}: {} bytes", outcome.output_bytes);
                }
                self.max_output = self.max_output.max(outcome.output_bytes);
                if outcome.elapsed > self.slowest {
                    self.slowest = outcome.elapsed;
                    self.slowest_seed = seed;
                    self.slowest_detail = outcome.detail;
                }
            }
        }
    }

    fn summary(&self, kind: &str) -> String {
        format!(
            "{kind}: {} cases, {} panics, {} hangs (> {} s), {} floods (> 1 MB); max output {} bytes (stderr and stdout); slowest {:.3} s (seed {}, {}); reached {:?}{}",
            self.cases,
            self.panics,
            self.hangs,
            HANG.as_secs(),
            self.floods,
            self.max_output,
            self.slowest.as_secs_f64(),
            self.slowest_seed,
            self.slowest_detail,
            self.reached,
            if self.binary_runs > 0 {
                format!(
                    "; binary: {} runs, {} failures, max stderr {} bytes, max stdout {} bytes",
                    self.binary_runs,
                    self.binary_failures,
                    self.binary_max_stderr,
                    self.binary_max_stdout
                )
            } else {
                String::new()
            }
        )
    }

    fn failures(&self) -> u64 {
        self.panics + self.hangs + self.floods + self.binary_failures
    }
}

/// Runs `apf ARGS` with a deadline; returns the exit code (None for a signal or a timeout), the
/// stderr and stdout sizes, and whether it timed out.
fn run_binary(binary: &Path, args: &[&Path], folder: &Path) -> (Option<i32>, usize, usize, bool) {
    let stderr_path = folder.join("stderr");
    let stdout_path = folder.join("stdout");
    let (Ok(stderr), Ok(stdout)) = (
        std::fs::File::create(&stderr_path),
        std::fs::File::create(&stdout_path),
    ) else {
        return (None, 0, 0, false);
    };
    let child = Command::new(binary)
        .args(args)
        .stdout(stdout)
        .stderr(stderr)
        .env("NO_COLOR", "1")
        .spawn();
    let Ok(mut child) = child else {
        return (None, 0, 0, false);
    };
    let start = Instant::now();
    let status = loop {
        if let Ok(Some(status)) = child.try_wait() {
            break Some(status);
        }
        if start.elapsed() > HANG {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let size = |path: &Path| std::fs::metadata(path).map_or(0, |m| m.len() as usize);
    (
        status.and_then(|s| s.code()),
        size(&stderr_path),
        size(&stdout_path),
        status.is_none(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let number =
        |flag: &str, default: u64| value(flag).and_then(|v| v.parse().ok()).unwrap_or(default);
    let pddl_cases = number("--pddl", 1_000_000);
    let perception_cases = number("--perception", 100_000);
    let first_seed = number("--seed", 0);
    let every = number("--every", 1_000).max(1);
    let binary = value("--binary").map(PathBuf::from);

    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let benchmarks = std::env::var_os("APF_BENCHMARKS")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo.join("../shared/benchmarks"));
    let scratch = std::env::temp_dir().join(format!("apf-fuzz-{}", std::process::id()));
    let corpus = harness::load_corpus(
        repo,
        benchmarks.is_dir().then_some(benchmarks.as_path()),
        &scratch,
    );
    println!(
        "corpus: {} PDDL tasks, {} cameras, {} geometry databases, {} depth PNGs; benchmarks {}",
        corpus.tasks.len(),
        corpus.cameras.len(),
        corpus.geometries.len(),
        corpus.depth_pngs.len(),
        if benchmarks.is_dir() {
            benchmarks.display().to_string()
        } else {
            "ABSENT".into()
        }
    );
    if let Some(folder) = value("--dump").map(PathBuf::from) {
        // Replaying one case for a person: its three files, to hand to `apf`.
        let (domain, problem, plan) = harness::pddl_inputs(&corpus, first_seed);
        std::fs::create_dir_all(&folder).expect("the dump folder can be made");
        for (name, bytes) in [
            ("domain.pddl", domain),
            ("problem.pddl", problem),
            ("plan", plan),
        ] {
            std::fs::write(folder.join(name), bytes).expect("the dump folder is writable");
        }
        println!("case {first_seed} written to {}", folder.display());
        return;
    }
    // Panics are counted and their seeds printed; the default hook's message per panic is noise.
    std::panic::set_hook(Box::new(|_| {}));

    let started = Instant::now();
    let mut report = Instant::now();
    let mut pddl = Tally::default();
    for seed in first_seed..first_seed + pddl_cases {
        let outcome = catch_unwind(AssertUnwindSafe(|| harness::pddl_case(&corpus, seed)));
        pddl.record("pddl", seed, outcome);
        if let Some(binary) = &binary {
            if seed % every == 0 {
                let (domain, problem, plan) = harness::pddl_inputs(&corpus, seed);
                let files = [
                    ("domain.pddl", domain),
                    ("problem.pddl", problem),
                    ("plan", plan),
                ];
                let paths: Vec<PathBuf> = files
                    .iter()
                    .map(|(name, bytes)| {
                        let path = scratch.join(name);
                        let _ = std::fs::write(&path, bytes);
                        path
                    })
                    .collect();
                for command in [
                    &["check", "domain", "problem"][..],
                    &["validate", "domain", "problem", "plan"][..],
                ] {
                    let mut call: Vec<&Path> = vec![Path::new(command[0])];
                    call.extend(paths.iter().take(command.len() - 1).map(PathBuf::as_path));
                    let (code, bytes, stdout, timed_out) = run_binary(binary, &call, &scratch);
                    pddl.binary_runs += 1;
                    pddl.binary_max_stderr = pddl.binary_max_stderr.max(bytes);
                    pddl.binary_max_stdout = pddl.binary_max_stdout.max(stdout);
                    let allowed = matches!(code, Some(0 | 1 | 31));
                    if !allowed || bytes > FLOOD || stdout > FLOOD || timed_out {
                        pddl.binary_failures += 1;
                        println!(
                            "BINARY {} seed {seed}: exit {code:?}, {bytes} bytes on stderr, {stdout} on stdout{}",
                            command[0],
                            if timed_out { ", timed out" } else { "" }
                        );
                    }
                }
            }
        }
        if report.elapsed() > Duration::from_secs(30) {
            report = Instant::now();
            println!(
                "[{:.0} s] {} ({:.0} cases/s)",
                started.elapsed().as_secs_f64(),
                pddl.summary("pddl"),
                pddl.cases as f64 / started.elapsed().as_secs_f64()
            );
        }
    }
    let mut perception = Tally::default();
    let perception_start = Instant::now();
    for seed in first_seed..first_seed + perception_cases {
        let outcome = catch_unwind(AssertUnwindSafe(|| harness::perception_case(&corpus, seed)));
        perception.record("perception", seed, outcome);
        if report.elapsed() > Duration::from_secs(30) {
            report = Instant::now();
            println!(
                "[{:.0} s] {} ({:.0} cases/s)",
                started.elapsed().as_secs_f64(),
                perception.summary("perception"),
                perception.cases as f64 / perception_start.elapsed().as_secs_f64()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    println!("{}", pddl.summary("pddl"));
    println!("{}", perception.summary("perception"));
    println!("total {:.0} s", started.elapsed().as_secs_f64());
    std::process::exit(i32::from(pddl.failures() + perception.failures() > 0));
}
