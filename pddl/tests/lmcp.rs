//! The admissible landmark heuristics (uniform and optimal cost partitioning) on real tasks:
//! on the smallest problem of every benchmark domain, A* with each finds a plan of the optimal
//! cost (A* with LM-cut's, or h_max's where LM-cut refuses the task) that the lifted validator
//! accepts, and along that optimal plan each estimate is at most the cost still to go.

mod common;

use apf_pddl::heuristics::lmcp::{LmCostPartitioning, Partitioning};
use apf_pddl::heuristics::{Heuristic, HeuristicKind};
use apf_pddl::plan::Cost;
use apf_pddl::planner::{solve, Options};
use apf_pddl::search::{search, Limits, Outcome, SearchKind};
use apf_pddl::task::{StateId, Task};
use apf_pddl::validate::{validate, Verdict};
use apf_pddl::{parse_domain, parse_problem};
use std::time::Duration;

/// The reference search's limit, and each landmark heuristic's.
const REFERENCE_LIMIT: Duration = Duration::from_secs(5);
const LIMIT: Duration = Duration::from_secs(20);

#[test]
fn astar_with_landmark_cost_partitioning_is_optimal_on_every_domains_smallest_problem() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let mut checked = 0;
    for (domain_path, problem_path) in smallest_problems(&dir) {
        let read = |path: &std::path::Path| std::fs::read_to_string(path).expect("readable");
        let domain = parse_domain(&read(&domain_path)).expect("parses");
        let problem = parse_problem(&read(&problem_path)).expect("parses");
        let name = problem_path.display().to_string();
        let task = apf_pddl::ground::ground(&domain, &problem)
            .expect("grounds")
            .task;
        let reference = if task.has_conditional_effects() || task.has_axioms() {
            HeuristicKind::HMax
        } else {
            HeuristicKind::LmCut
        };
        let mut heuristic = reference.build(&task).expect("applies");
        let limits = &mut Limits {
            time: Some(REFERENCE_LIMIT),
            ..Limits::default()
        };
        let optimal = search(&task, SearchKind::AStar, heuristic.as_mut(), 1, limits);
        if optimal.outcome != Outcome::Solved {
            eprintln!("{name}: {reference} does not solve it in {REFERENCE_LIMIT:?}");
            continue;
        }
        checked += 1;
        for partitioning in [Partitioning::Uniform, Partitioning::Optimal] {
            let mut heuristic = LmCostPartitioning::new(&task, partitioning);
            along_the_plan(&task, &mut heuristic, &optimal.plan, optimal.cost, &name);
        }
        for kind in [HeuristicKind::LmUniform, HeuristicKind::LmOptimal] {
            let options = Options {
                heuristic: Some(kind),
                time_limit: Some(LIMIT),
                ..Options::default()
            };
            let solution = solve(&domain, &problem, &options).expect("plans");
            assert_eq!(solution.outcome, Outcome::Solved, "{name}: {kind}");
            let cost = match solution.cost {
                Cost::Unit(steps) => steps as f64,
                Cost::General(cost) => cost,
            };
            assert_eq!(
                cost, optimal.cost as f64,
                "{name}: {kind} against {reference}"
            );
            let verdict = validate(&domain, &problem, &solution.plan);
            assert!(
                matches!(verdict, Verdict::Valid { .. }),
                "{name}: {kind}'s plan does not validate: {verdict}"
            );
        }
    }
    assert!(checked >= 12, "only {checked} domains checked");
}

/// Per domain folder of `dir`, its smallest problem file (and its domain file).
fn smallest_problems(dir: &std::path::Path) -> Vec<(std::path::PathBuf, std::path::PathBuf)> {
    let mut problems = common::first_problems(dir, usize::MAX);
    let size = |path: &std::path::Path| std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
    problems.sort_by_key(|(_, problem)| (problem.parent().map(|p| p.to_path_buf()), size(problem)));
    problems.dedup_by_key(|(_, problem)| problem.parent().map(|p| p.to_path_buf()));
    problems
}

/// Tells `heuristic` of the states along `plan` (ids 0, 1, ...) and checks each estimate
/// against the plan's cost still to go, which is optimal from there.
fn along_the_plan(
    task: &Task,
    heuristic: &mut LmCostPartitioning<'_>,
    plan: &[apf_pddl::task::OperatorId],
    cost: u64,
    name: &str,
) {
    let mut state = task.initial_state();
    let mut remaining = cost;
    heuristic.notify_initial(StateId(0), &state);
    for (step, op) in plan.iter().map(Some).chain([None]).enumerate() {
        let id = StateId(step as u32);
        let estimate = heuristic.evaluate_state(id, &state);
        assert!(
            estimate.is_some_and(|h| h <= remaining),
            "{name}: h = {estimate:?} > h* = {remaining} after {step} steps"
        );
        if let Some(op) = op {
            let operator = &task.operators[op.index()];
            state = task.successor(operator, &state);
            remaining -= operator.cost;
            heuristic.notify_transition(id, *op, StateId(step as u32 + 1), &state);
        }
    }
}
