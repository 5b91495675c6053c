//! Time limits hold in every phase: a task whose grounding alone takes far longer than the
//! limit stops within half a second of it, by wall clock and by CPU time; a search with an
//! expensive heuristic does too.

mod common;

use apf_pddl::deadline::Clock;
use apf_pddl::heuristics::HeuristicKind;
use apf_pddl::planner::{solve, Options};
use apf_pddl::search::Outcome;
use apf_pddl::{parse_domain, parse_problem, Domain, Problem};
use std::time::{Duration, Instant};

/// Five free parameters over 60 objects and a precondition no binding meets: relaxed
/// reachability enumerates 60⁵ ≈ 7.8 × 10⁸ bindings and keeps none, so grounding takes
/// minutes while using no memory.
fn slow_grounding() -> (Domain, Problem) {
    let domain = parse_domain(
        "(define (domain slow) (:requirements :strips :equality :negative-preconditions)
           (:predicates (done))
           (:action never :parameters (?a ?b ?c ?d ?e)
             :precondition (not (= ?a ?a)) :effect (done)))",
    )
    .expect("domain parses");
    let objects: Vec<String> = (0..60).map(|i| format!("o{i}")).collect();
    let problem = parse_problem(&format!(
        "(define (problem slow-1) (:domain slow) (:objects {}) (:init) (:goal (done)))",
        objects.join(" ")
    ))
    .expect("problem parses");
    (domain, problem)
}

fn assert_stops_in_grounding(clock: Clock, limit: Duration) {
    let (domain, problem) = slow_grounding();
    let options = Options {
        time_limit: Some(limit),
        clock,
        ..Options::default()
    };
    let start = Instant::now();
    let solution = solve(&domain, &problem, &options).expect("nothing but time goes wrong");
    // Measured by the limit's own clock: on a busy machine CPU time runs slower than the wall.
    let used = match clock {
        Clock::Wall => start.elapsed(),
        Clock::Cpu => apf_pddl::deadline::process_cpu_time().expect("unix has a CPU clock"),
    };
    assert_eq!(solution.outcome, Outcome::OutOfTime);
    assert_eq!(solution.outcome.exit_code(), 23);
    // Stopped while grounding: no task was built.
    assert_eq!(solution.ground.operators, 0);
    assert!(
        used < limit + Duration::from_millis(500),
        "{clock} limit {limit:?} stopped at {used:?}"
    );
}

#[test]
fn a_wall_clock_limit_stops_grounding_within_half_a_second() {
    assert_stops_in_grounding(Clock::Wall, Duration::from_secs(2));
}

#[test]
fn a_cpu_time_limit_stops_grounding_within_half_a_second() {
    // CPU time counts from the process's start, and the tests of this file run in parallel:
    // the limit is what this process has used so far plus one second.
    let used = apf_pddl::deadline::process_cpu_time().expect("unix has a CPU clock");
    assert_stops_in_grounding(Clock::Cpu, used + Duration::from_secs(1));
}

#[test]
fn a_limit_reached_during_search_with_lmcut_stops_within_half_a_second() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let read = |file: &str| std::fs::read_to_string(dir.join(file)).expect("readable");
    // A* with LM-cut needs far more than a second on this instance.
    let domain = parse_domain(&read("barman-opt11-strips/domain.pddl")).expect("parses");
    let problem = parse_problem(&read("barman-opt11-strips/pfile01-001.pddl")).expect("parses");
    let limit = Duration::from_secs(1);
    let options = Options {
        heuristic: Some(HeuristicKind::LmCut),
        time_limit: Some(limit),
        ..Options::default()
    };
    let start = Instant::now();
    let solution = solve(&domain, &problem, &options).expect("grounds");
    let elapsed = start.elapsed();
    assert_eq!(solution.outcome, Outcome::OutOfTime);
    assert!(elapsed < limit + Duration::from_millis(500), "{elapsed:?}");
}
