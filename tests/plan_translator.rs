//! `apf plan` on what issue 13 added: derived predicates planned and validated, a time limit
//! that holds while grounding (wall clock and CPU time), the domain found beside a problem.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

fn benchmarks() -> Option<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "\n!!!! SKIPPED: no benchmark folder at {} !!!!\n",
            dir.display()
        );
        None
    }
}

/// A task whose grounding alone takes minutes (60⁵ bindings, none kept) and no memory.
fn slow_grounding() -> std::path::PathBuf {
    let domain = common::temp("domain.pddl");
    std::fs::write(
        &domain,
        "(define (domain slow) (:requirements :strips :equality :negative-preconditions)
           (:predicates (done))
           (:action never :parameters (?a ?b ?c ?d ?e)
             :precondition (not (= ?a ?a)) :effect (done)))",
    )
    .expect("temp is writable");
    let objects: Vec<String> = (0..60).map(|i| format!("o{i}")).collect();
    let problem = common::temp("slow-1.pddl");
    std::fs::write(
        &problem,
        format!(
            "(define (problem slow-1) (:domain slow) (:objects {}) (:init) (:goal (done)))",
            objects.join(" ")
        ),
    )
    .expect("temp is writable");
    problem
}

/// The tests of this file spawn `apf` one at a time, so that the CPU time of children
/// measured around one call is that call's.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// CPU time (user and system) used by the finished children of this process.
fn children_cpu_time() -> Duration {
    // SAFETY: `getrusage` fills the zeroed struct it is given.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage);
        usage
    };
    let time = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    time(usage.ru_utime) + time(usage.ru_stime)
}

#[test]
fn a_time_limit_of_two_seconds_stops_grounding_with_exit_23_within_two_and_a_half() {
    let _serial = SERIAL
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let problem = slow_grounding();
    let problem = problem.display().to_string();
    // Wall clock: the run ends within 2.5 s of wall time. The problem alone is given: its
    // domain.pddl is found beside it.
    let start = Instant::now();
    let (code, _, stderr) = common::apf(&["plan", &problem, "--time-limit", "2"]);
    let elapsed = start.elapsed();
    assert_eq!(code, 23, "{stderr}");
    assert!(stderr.contains("time limit reached"), "{stderr}");
    assert!(
        elapsed < Duration::from_millis(2500),
        "exited after {elapsed:?}"
    );
    // CPU time, as Fast Downward's driver counts: within 2.5 s of CPU time (on a busy machine
    // that is more wall time).
    let before = children_cpu_time();
    let (code, _, stderr) = common::apf(&["plan", &problem, "--time-limit", "2", "--clock", "cpu"]);
    let used = children_cpu_time() - before;
    assert_eq!(code, 23, "{stderr}");
    assert!(
        used < Duration::from_millis(2500),
        "used {used:?} of CPU time"
    );
    assert!(
        used >= Duration::from_millis(1900),
        "stopped early, at {used:?}"
    );
}

#[test]
fn derived_predicate_benchmarks_plan_and_validate() {
    let _serial = SERIAL
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let Some(dir) = benchmarks() else {
        return;
    };
    for problem in [
        "psr-middle/p05-s34-n3-l2-f50.pddl",
        "philosophers/p02-phil3.pddl",
    ] {
        let problem = dir.join(problem).display().to_string();
        let domain = dir
            .join(Path::new(&problem).parent().expect("in a folder"))
            .join("domain.pddl")
            .display()
            .to_string();
        let plan = common::temp("derived.plan").display().to_string();
        let (code, stdout, stderr) =
            common::apf(&["plan", &problem, "--plan-file", &plan, "--search", "astar"]);
        assert_eq!(code, 0, "{problem}: {stderr}");
        assert!(stdout.contains("; cost = "), "{stdout}");
        let (code, stdout, stderr) = common::apf(&["validate", &domain, &problem, &plan]);
        assert_eq!(code, 0, "{problem}: {stdout}{stderr}");
        // LM-cut refuses axioms with Fast Downward's reason and the alternatives.
        let (code, _, stderr) = common::apf(&["plan", &domain, &problem, "--heuristic", "lmcut"]);
        assert_eq!(code, 34, "{stderr}");
        assert!(stderr.contains("LM-cut does not support"), "{stderr}");
    }
}

#[test]
fn a_problem_without_a_domain_beside_it_is_a_usage_error() {
    let _serial = SERIAL
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let lonely = common::temp("lonely/p01.pddl");
    std::fs::create_dir_all(lonely.parent().expect("in a folder")).expect("writable");
    std::fs::write(
        &lonely,
        "(define (problem p) (:domain d) (:init) (:goal (and)))",
    )
    .expect("writable");
    let (code, _, stderr) = common::apf(&["plan", &lonely.display().to_string()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("no domain"), "{stderr}");
}
