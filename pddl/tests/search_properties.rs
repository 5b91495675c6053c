//! Laws of optimal search on random small STRIPS tasks, built through the task API:
//! A* with blind, h_max and LM-cut returns the same cost (or all prove the task unsolvable),
//! and h_max and LM-cut never exceed the optimal cost from the states they evaluate;
//! incremental LM-cut equals LM-cut recomputed from scratch in every reachable state.

use apf_pddl::heuristics::lmcut::LmCut;
use apf_pddl::heuristics::{Heuristic, HeuristicKind};
use apf_pddl::search::{search, Limits, Outcome, SearchKind};
use apf_pddl::task::{FactId, Operator, Task};
use proptest::prelude::*;

fn facts(count: u32, max: usize) -> impl Strategy<Value = Vec<FactId>> {
    prop::collection::vec((0..count).prop_map(FactId), 0..=max)
}

fn task() -> impl Strategy<Value = Task> {
    (3u32..8).prop_flat_map(|count| {
        let operator = (facts(count, 2), facts(count, 2), facts(count, 2), 0u64..4);
        (
            prop::collection::vec(operator, 1..10),
            facts(count, 3),
            prop::collection::vec((0..count).prop_map(FactId), 1..=3),
        )
            .prop_map(move |(operators, initial, goal)| {
                let operators = operators
                    .into_iter()
                    .enumerate()
                    .map(|(i, (pre, add, delete, cost))| {
                        Operator::new(format!("(op{i})"), pre, add, delete, cost)
                    })
                    .collect();
                let names = (0..count).map(|f| format!("(f{f})")).collect();
                Task::new(names, operators, initial, goal).expect("ids are in range")
            })
    })
}

fn optimal(task: &Task, kind: HeuristicKind) -> (Outcome, u64, Vec<apf_pddl::task::OperatorId>) {
    let mut heuristic = kind.build(task).expect("STRIPS tasks take every heuristic");
    let result = search(
        task,
        SearchKind::AStar,
        heuristic.as_mut(),
        1,
        &mut Limits::default(),
    );
    (result.outcome, result.cost, result.plan)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn blind_hmax_and_lmcut_agree(task in task()) {
        let (blind_outcome, blind_cost, _) = optimal(&task, HeuristicKind::Blind);
        for kind in [HeuristicKind::HMax, HeuristicKind::LmCut] {
            let (outcome, cost, _) = optimal(&task, kind);
            prop_assert_eq!(outcome, blind_outcome, "{} disagrees on solvability", kind);
            if outcome == Outcome::Solved {
                prop_assert_eq!(cost, blind_cost, "{} finds another cost", kind);
            }
        }
    }

    #[test]
    fn admissible_heuristics_never_overestimate(task in task()) {
        let (outcome, cost, plan) = optimal(&task, HeuristicKind::Blind);
        prop_assume!(outcome == Outcome::Solved);
        // Along an optimal plan the cost still to go is optimal from each state.
        let mut state = task.initial_state();
        let mut remaining = cost;
        for op in plan.iter().map(Some).chain([None]) {
            for kind in [HeuristicKind::HMax, HeuristicKind::LmCut] {
                let mut heuristic: Box<dyn Heuristic + '_> = kind.build(&task).expect("STRIPS");
                let estimate = heuristic.evaluate(&state);
                prop_assert!(estimate.is_some(), "{} calls a solvable state a dead end", kind);
                prop_assert!(estimate.unwrap_or(0) <= remaining, "{} says {:?} > h* = {}", kind, estimate, remaining);
            }
            if let Some(op) = op {
                let operator = &task.operators[op.index()];
                state = task.successor(operator, &state);
                remaining -= operator.cost;
            }
        }
    }

    #[test]
    fn incremental_lmcut_equals_the_recomputation(task in task()) {
        let mut lmcut = LmCut::new(&task).expect("STRIPS");
        let mut seen = vec![task.initial_state()];
        let mut next = 0;
        while next < seen.len() {
            let state = seen[next].clone();
            next += 1;
            let recomputed = lmcut.evaluate_recomputing(&state);
            prop_assert_eq!(lmcut.evaluate(&state), recomputed, "in {:?}", task.describe(&state));
            for op in task.operators.iter().filter(|op| task.is_applicable(op, &state)) {
                let child = task.successor(op, &state);
                if !seen.contains(&child) {
                    seen.push(child);
                }
            }
        }
    }
}
