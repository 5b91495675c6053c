//! The planner against Fast Downward's optimal costs, every plan checked by the lifted validator.
//!
//! `pddl/tests/data/fd/optimal_costs.jsonl` holds Fast Downward's `astar(lmcut())` costs, made by
//! `make_optimal_costs.py` beside it. This test plans with A* and LM-cut (h_max where the task
//! has conditional effects, which LM-cut refuses) under a per-instance budget, on the instances
//! Fast Downward solved within a second, and asserts the same cost on every one it solves.

mod common;

use apf_pddl::heuristics::HeuristicKind;
use apf_pddl::planner::{solve, Options, Solution};
use apf_pddl::search::{Outcome, SearchKind};
use apf_pddl::validate::validate;
use apf_pddl::{parse_domain, parse_problem, Domain, Problem};
use std::path::Path;
use std::time::Duration;

#[derive(serde::Deserialize)]
struct Record {
    domain: String,
    problem: String,
    solved: bool,
    cost: Option<u64>,
    search_time: Option<f64>,
}

fn load(dir: &Path, record: &Record) -> (Domain, Problem) {
    let read = |file: &str| std::fs::read_to_string(dir.join(file)).expect("benchmark is readable");
    (
        parse_domain(&read(&record.domain)).expect("domain parses"),
        parse_problem(&read(&record.problem)).expect("problem parses"),
    )
}

/// The domain and problem of benchmark `folder/problem.pddl`.
fn benchmark(dir: &Path, folder: &str, problem: &str) -> (Domain, Problem, String) {
    let record = Record {
        domain: format!("{folder}/domain.pddl"),
        problem: format!("{folder}/{problem}.pddl"),
        solved: true,
        cost: None,
        search_time: None,
    };
    let (domain, problem) = load(dir, &record);
    (domain, problem, record.problem)
}

fn cost_of(solution: &Solution) -> u64 {
    match solution.cost {
        apf_pddl::plan::Cost::Unit(steps) => steps as u64,
        apf_pddl::plan::Cost::General(cost) => cost as u64,
    }
}

/// Asserts the plan is valid for the lifted task and costs what the planner says.
fn assert_validates(domain: &Domain, problem: &Problem, solution: &Solution, name: &str) {
    let verdict = validate(domain, problem, &solution.plan);
    assert!(
        verdict.is_valid(),
        "{name}: the plan does not validate: {verdict}"
    );
    if let apf_pddl::validate::Verdict::Valid { cost, .. } = verdict {
        assert_eq!(cost, solution.cost, "{name}: the validator's cost differs");
    }
}

#[test]
fn astar_finds_fast_downwards_optimal_costs() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fd/optimal_costs.jsonl");
    let text = std::fs::read_to_string(data).expect("the FD costs file is readable");
    let (mut checked, mut solved, mut over_budget) = (0, 0, Vec::new());
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let record: Record = serde_json::from_str(line).expect("a cost line is JSON");
        let (true, Some(expected)) = (record.solved, record.cost) else {
            continue;
        };
        if record.search_time.unwrap_or(f64::MAX) > 1.0 {
            continue;
        }
        checked += 1;
        let (domain, problem) = load(&dir, &record);
        let grounded = apf_pddl::ground::ground(&domain, &problem).expect("grounds");
        let heuristic = if grounded.task.has_conditional_effects() {
            HeuristicKind::HMax
        } else {
            HeuristicKind::LmCut
        };
        let options = Options {
            heuristic: Some(heuristic),
            time_limit: Some(Duration::from_secs(20)),
            ..Options::default()
        };
        let solution = solve(&domain, &problem, &options).expect("plans");
        match solution.outcome {
            Outcome::Solved => {
                assert_eq!(
                    cost_of(&solution),
                    expected,
                    "{}: A*+{heuristic} cost",
                    record.problem
                );
                assert_validates(&domain, &problem, &solution, &record.problem);
                solved += 1;
            }
            Outcome::OutOfTime => over_budget.push(record.problem.clone()),
            other => panic!("{}: {other:?}, but Fast Downward solved it", record.problem),
        }
    }
    println!("{solved} of {checked} instances solved within the budget, all at FD's optimal cost; over budget: {over_budget:?}");
    assert!(
        checked >= 40,
        "expected the FD costs file, found {checked} usable instances"
    );
    assert!(
        solved * 10 >= checked * 9,
        "too many over budget: {over_budget:?}"
    );
}

#[test]
fn blind_hmax_and_lmcut_agree_on_small_instances() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    for (folder, problem) in [
        ("blocks", "probBLOCKS-4-1"),
        ("gripper", "prob01"),
        ("logistics00", "probLOGISTICS-4-2"),
        ("miconic", "s2-0"),
        ("depot", "p01"),
        ("sokoban-opt08-strips", "p02"),
        ("elevators-opt08-strips", "p02"),
    ] {
        let (domain, problem, name) = benchmark(&dir, folder, problem);
        let costs: Vec<u64> = [
            HeuristicKind::Blind,
            HeuristicKind::HMax,
            HeuristicKind::LmCut,
        ]
        .into_iter()
        .map(|heuristic| {
            let options = Options {
                heuristic: Some(heuristic),
                ..Options::default()
            };
            let solution = solve(&domain, &problem, &options).expect("plans");
            assert_eq!(solution.outcome, Outcome::Solved);
            assert_validates(&domain, &problem, &solution, &name);
            cost_of(&solution)
        })
        .collect();
        assert!(costs.windows(2).all(|w| w[0] == w[1]), "{name}: {costs:?}");
    }
}

#[test]
fn every_engine_and_heuristic_finds_a_valid_plan() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    for (folder, problem) in [
        ("blocks", "probBLOCKS-5-2"),
        ("logistics00", "probLOGISTICS-5-0"),
        ("miconic-simpleadl", "s3-0"),
        ("schedule", "probschedule-3-0"),
        ("assembly", "prob01"),
        ("openstacks-opt08-adl", "p01"),
        ("transport-opt08-strips", "p01"),
    ] {
        let (domain, problem, name) = benchmark(&dir, folder, problem);
        for search in [
            SearchKind::Gbfs,
            SearchKind::LazyGbfs,
            SearchKind::WeightedAStar,
        ] {
            // Goal counting is too weak for assembly's deep subgoals: only where it is useful.
            let weak = folder == "blocks" || folder == "logistics00";
            let heuristics: &[HeuristicKind] = if weak {
                &[
                    HeuristicKind::Ff,
                    HeuristicKind::HAdd,
                    HeuristicKind::GoalCount,
                ]
            } else {
                &[HeuristicKind::Ff, HeuristicKind::HAdd]
            };
            for &heuristic in heuristics {
                let options = Options {
                    search,
                    heuristic: Some(heuristic),
                    weight: 3,
                    time_limit: Some(Duration::from_secs(20)),
                    ..Options::default()
                };
                let solution = solve(&domain, &problem, &options).expect("plans");
                let name = format!("{name} {search}+{heuristic}");
                assert_eq!(solution.outcome, Outcome::Solved, "{name}");
                assert_validates(&domain, &problem, &solution, &name);
            }
        }
    }
}
