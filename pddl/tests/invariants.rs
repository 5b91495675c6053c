//! Invariant synthesis against Fast Downward's translator: on blocks, gripper, logistics and
//! depot, every mutex group FD finds (its finite-domain variables and its mutex section, made by
//! `data/fd/mutex/make_mutex_groups.py`; the command is in each file) lies within one of apf's,
//! compared on the facts both tasks keep. Operators whose preconditions are mutex are gone, and the
//! finite-domain view has FD's variable and value counts.

mod common;

use apf_pddl::ground::ground;
use apf_pddl::translate::FiniteDomain;
use apf_pddl::{parse_domain, parse_problem};
use std::collections::BTreeSet;

#[derive(serde::Deserialize)]
struct Record {
    problem: String,
    groups: Vec<Vec<String>>,
}

/// (FD's variables, FD's facts, FD's operators) from `fast-downward.py --translate`.
fn check(domain_folder: &str, data: &str, fd_sizes: (usize, usize, usize)) {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let record: Record = serde_json::from_str(data).expect("valid record");
    let read = |file: &str| std::fs::read_to_string(dir.join(file)).expect("readable");
    let domain = parse_domain(&read(&format!("{domain_folder}/domain.pddl"))).expect("parses");
    let problem = parse_problem(&read(&record.problem)).expect("parses");
    let task = ground(&domain, &problem).expect("grounds").task;
    let ours: BTreeSet<&str> = task.facts.iter().map(String::as_str).collect();
    let restrict = |group: &[&str]| -> BTreeSet<String> {
        group
            .iter()
            .filter(|atom| ours.contains(**atom))
            .map(|atom| atom.to_string())
            .collect()
    };
    let found: Vec<BTreeSet<String>> = task
        .mutex_groups
        .iter()
        .map(|group| {
            let names: Vec<&str> = group
                .iter()
                .map(|f| task.facts[f.index()].as_str())
                .collect();
            restrict(&names)
        })
        .collect();
    for group in &record.groups {
        let names: Vec<&str> = group.iter().map(String::as_str).collect();
        let expected = restrict(&names);
        if expected.len() < 2 {
            continue;
        }
        // FD's variables may hold part of a group (greedy choice covers each fact once).
        assert!(
            found.iter().any(|group| expected.is_subset(group)),
            "{}: FD's group {expected:?} is in none of {found:?}",
            record.problem
        );
    }
    // No two facts of one group are both needed by an operator.
    for op in &task.operators {
        for group in &task.mutex_groups {
            let needed = op
                .precondition
                .iter()
                .filter(|f| group.binary_search(f).is_ok())
                .count();
            assert!(needed <= 1, "{}: {} survived", record.problem, op.name);
        }
    }
    let sas = FiniteDomain::new(&task);
    let (variables, values, operators) = fd_sizes;
    assert_eq!(
        task.operators.len(),
        operators,
        "{}: operators",
        record.problem
    );
    assert_eq!(
        (sas.variables.len(), sas.values()),
        (variables, values),
        "{}: (variables, values) against FD's",
        record.problem
    );
}

#[test]
fn blocks_groups_are_fast_downwards() {
    check(
        "blocks",
        include_str!("data/fd/mutex/blocks.json"),
        (9, 30, 32),
    );
}

#[test]
fn gripper_groups_are_fast_downwards() {
    check(
        "gripper",
        include_str!("data/fd/mutex/gripper.json"),
        (7, 24, 34),
    );
}

#[test]
fn logistics_groups_are_fast_downwards() {
    check(
        "logistics00",
        include_str!("data/fd/mutex/logistics00.json"),
        (7, 34, 54),
    );
}

#[test]
fn depot_groups_are_fast_downwards() {
    check(
        "depot",
        include_str!("data/fd/mutex/depot.json"),
        (14, 48, 72),
    );
}

/// Soundness on every benchmark domain: in the first 20,000 states breadth-first search
/// reaches from each domain's first problem, no mutex group has two facts true and every
/// complement fact `(not f)` holds exactly when `f` does not.
#[test]
fn no_reached_state_has_two_facts_of_a_group() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).expect("readable") {
        let folder = entry.expect("readable").path();
        if !folder.is_dir() {
            continue;
        }
        let mut problems: Vec<_> = common::pddl_files(&folder)
            .into_iter()
            .filter(|p| {
                !p.file_name()
                    .is_some_and(|n| n.to_string_lossy().contains("domain"))
            })
            .collect();
        problems.sort_by_key(|p| (p.as_os_str().len(), p.clone()));
        let Some(problem_path) = problems.first() else {
            continue;
        };
        let read = |path: &std::path::Path| std::fs::read_to_string(path).expect("readable");
        let domain = parse_domain(&read(&common::domain_for(problem_path))).expect("parses");
        let problem = parse_problem(&read(problem_path)).expect("parses");
        let task = ground(&domain, &problem).expect("grounds").task;
        let mut seen = std::collections::HashSet::new();
        let mut queue = std::collections::VecDeque::from([task.initial_state()]);
        seen.insert(task.initial_state());
        while let Some(state) = queue.pop_front() {
            for group in &task.mutex_groups {
                let true_facts = group
                    .iter()
                    .filter(|&&f| apf_pddl::task::holds(&state, f))
                    .count();
                assert!(
                    true_facts <= 1,
                    "{}: a reached state has {true_facts} facts of one group",
                    problem_path.display()
                );
            }
            for &(fact, complement) in &task.negations {
                assert_ne!(
                    apf_pddl::task::holds(&state, fact),
                    apf_pddl::task::holds(&state, complement),
                    "{}: {} and its complement disagree",
                    problem_path.display(),
                    task.facts[fact.index()]
                );
            }
            for op in &task.operators {
                if seen.len() >= 20_000 {
                    break;
                }
                if task.is_applicable(op, &state) {
                    let next = task.successor(op, &state);
                    if seen.insert(next.clone()) {
                        queue.push_back(next);
                    }
                }
            }
        }
        checked += 1;
    }
    assert!(checked >= 16, "only {checked} domains checked");
}

/// Negative preconditions the relaxation sees: schedule's `(not (busy ?m))` and friends become
/// complement facts, and lazy GBFS with h_FF solves probschedule-10-0 in a few dozen
/// expansions (without them it expanded over a million states in 20 s without a plan; FD: 70).
#[test]
fn schedule_with_complement_facts_is_solved_in_few_expansions() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let read = |file: &str| std::fs::read_to_string(dir.join(file)).expect("readable");
    let domain = parse_domain(&read("schedule/domain.pddl")).expect("parses");
    let problem = parse_problem(&read("schedule/probschedule-10-0.pddl")).expect("parses");
    let options = apf_pddl::planner::Options {
        search: apf_pddl::search::SearchKind::LazyGbfs,
        heuristic: Some(apf_pddl::heuristics::HeuristicKind::Ff),
        time_limit: Some(std::time::Duration::from_secs(20)),
        ..Default::default()
    };
    let solution = apf_pddl::planner::solve(&domain, &problem, &options).expect("grounds");
    assert_eq!(solution.outcome, apf_pddl::search::Outcome::Solved);
    assert!(!solution.task.negations.is_empty());
    assert!(
        solution.statistics.expanded < 1000,
        "{} expansions",
        solution.statistics.expanded
    );
    let verdict = apf_pddl::validate::validate(&domain, &problem, &solution.plan);
    assert!(verdict.is_valid(), "{verdict}");
}
