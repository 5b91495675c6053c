//! `apf plan`: plans on stdout, Fast Downward's exit codes, limits the process enforces itself.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn benchmark(path: &str) -> Option<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks");
    if dir.is_dir() {
        Some(dir.join(path).display().to_string())
    } else {
        eprintln!(
            "\n!!!! SKIPPED: no benchmark folder at {} !!!!\n",
            dir.display()
        );
        None
    }
}

#[test]
fn a_plan_is_printed_with_its_cost_line_and_validates() {
    let output = common::run_apf(
        ".",
        &[
            "plan",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
        ],
    );
    insta::assert_snapshot!(
        "blocks_reverse_stack_plan",
        output.split("--- stderr").next().unwrap_or_default()
    );
    let plan = std::env::temp_dir().join("apf-plan-test.plan");
    let plan = plan.display().to_string();
    let output = common::run_apf(
        ".",
        &[
            "plan",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
            "--plan-file",
            &plan,
        ],
    );
    assert!(output.starts_with("exit 0\n"), "{output}");
    let verdict = common::run_apf(
        ".",
        &[
            "validate",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
            &plan,
        ],
    );
    assert!(verdict.starts_with("exit 0\n"), "{verdict}");
}

#[test]
fn an_impossible_goal_exits_11_after_exhausting_the_space() {
    let output = common::run_apf(
        ".",
        &[
            "plan",
            "domains/blocks.pddl",
            "tests/fixtures/planning/impossible.pddl",
            "--heuristic",
            "blind",
        ],
    );
    assert!(output.starts_with("exit 11\n"), "{output}");
    assert!(
        output.contains("reachable state space was exhausted"),
        "{output}"
    );
    // `(on a a)` needs `(stack a a)`, whose preconditions `(holding a)` and `(clear a)` are
    // mutex (invariant synthesis): no operator is left, the one state is the whole space.
    assert!(output.contains("0 operators"), "{output}");
    assert!(output.contains("expanded 1,"), "{output}");
}

#[test]
fn a_time_limit_of_one_second_exits_23_within_one_and_a_half() {
    let (Some(domain), Some(problem)) = (
        benchmark("gripper/domain.pddl"),
        benchmark("gripper/prob20.pddl"),
    ) else {
        return;
    };
    let start = Instant::now();
    let output = Command::new(env!("CARGO_BIN_EXE_apf"))
        .args([
            "plan",
            &domain,
            &problem,
            "--heuristic",
            "blind",
            "--time-limit",
            "1",
        ])
        .output()
        .expect("apf runs");
    let elapsed = start.elapsed();
    assert_eq!(
        output.status.code(),
        Some(23),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(elapsed < Duration::from_millis(1500), "took {elapsed:?}");
}

#[test]
fn a_memory_limit_of_100_mb_exits_22_without_exceeding_it_by_10_percent() {
    let (Some(domain), Some(problem)) = (
        benchmark("gripper/domain.pddl"),
        benchmark("gripper/prob20.pddl"),
    ) else {
        return;
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_apf"))
        .args([
            "plan",
            &domain,
            &problem,
            "--search",
            "bfs",
            "--memory-limit",
            "100",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("apf runs");
    // Watch the child's high-water mark of resident memory until it exits.
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak_kib = 0u64;
    let status = loop {
        if let Ok(status) = std::fs::read_to_string(&status_file) {
            if let Some(kib) = status
                .lines()
                .find(|line| line.starts_with("VmHWM:"))
                .and_then(|line| line.split_whitespace().nth(1))
                .and_then(|kib| kib.parse().ok())
            {
                peak_kib = peak_kib.max(kib);
            }
        }
        if let Some(status) = child.try_wait().expect("the child can be waited for") {
            break status;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    assert_eq!(status.code(), Some(22));
    assert!(
        peak_kib > 50 * 1024,
        "the search never got near the limit ({peak_kib} KiB)"
    );
    assert!(
        peak_kib <= 110 * 1024,
        "peak resident memory {peak_kib} KiB exceeds 110 MiB"
    );
}

#[test]
fn unsupported_and_bad_input_have_their_codes() {
    let output = common::run_apf(
        ".",
        &[
            "plan",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
            "--heuristic",
            "magic",
        ],
    );
    assert!(output.starts_with("exit 2\n"), "{output}");
    let output = common::run_apf(
        ".",
        &[
            "plan",
            "domains/blocks.pddl",
            "tests/fixtures/mistakes/13-problem-other-domain.pddl",
        ],
    );
    assert!(output.starts_with("exit 31\n"), "{output}");
}

#[test]
fn the_lama_first_alias_plans_and_names_itself_and_an_unknown_alias_lists_the_known() {
    let plan = std::env::temp_dir().join("apf-plan-lama-first.plan");
    let plan = plan.display().to_string();
    let args = [
        "plan",
        "domains/blocks.pddl",
        "problems/blocks/reverse-stack.pddl",
        "--alias",
        "lama-first",
        "--plan-file",
        &plan,
    ];
    let output = common::run_apf(".", &args);
    assert!(output.starts_with("exit 0\n"), "{output}");
    assert!(output.contains("search: lama-first"), "{output}");
    let verdict = common::run_apf(
        ".",
        &[
            "validate",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
            &plan,
        ],
    );
    assert!(verdict.starts_with("exit 0\n"), "{verdict}");
    let output = common::run_apf(
        ".",
        &[
            "plan",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
            "--alias",
            "lama",
        ],
    );
    assert!(output.contains("expected one of lama-first"), "{output}");
}
