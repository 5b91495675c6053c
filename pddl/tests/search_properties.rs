//! Laws of optimal search on random small STRIPS tasks, built through the task API:
//! A* with blind, h_max, LM-cut and the landmark cost partitionings returns the same cost (or
//! all prove the task unsolvable), and the admissible heuristics never exceed the optimal cost
//! from the states they evaluate (the path-dependent landmark ones in every reachable state,
//! told of every transition as a search would); incremental LM-cut equals LM-cut recomputed
//! from scratch in every reachable state.

use apf_pddl::heuristics::lmcp::{LmCostPartitioning, Partitioning};
use apf_pddl::heuristics::lmcut::LmCut;
use apf_pddl::heuristics::{Heuristic, HeuristicKind};
use apf_pddl::search::{search, Limits, Outcome, SearchKind};
use apf_pddl::task::{FactId, Operator, OperatorId, State, StateId, Task};
use proptest::prelude::*;
use std::collections::HashMap;

/// The admissible heuristics A* must agree with blind search under.
const ADMISSIBLE: [HeuristicKind; 4] = [
    HeuristicKind::HMax,
    HeuristicKind::LmCut,
    HeuristicKind::LmUniform,
    HeuristicKind::LmOptimal,
];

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

/// Every reachable state (breadth-first, the initial one first), the transitions between
/// them, and each one's optimal cost to the goal (`None`: unsolvable), by Dijkstra backwards.
struct StateSpace {
    states: Vec<State>,
    transitions: Vec<(usize, OperatorId, usize)>,
    h_star: Vec<Option<u64>>,
}

fn explore(task: &Task) -> StateSpace {
    let mut states = vec![task.initial_state()];
    let mut index: HashMap<State, usize> = HashMap::from([(states[0].clone(), 0)]);
    let mut transitions = Vec::new();
    let mut next = 0;
    while next < states.len() {
        let state = states[next].clone();
        for (op, operator) in task.operators.iter().enumerate() {
            if task.is_applicable(operator, &state) {
                let child = task.successor(operator, &state);
                let count = states.len();
                let child = *index.entry(child.clone()).or_insert_with(|| {
                    states.push(child);
                    count
                });
                transitions.push((next, OperatorId(op as u32), child));
            }
        }
        next += 1;
    }
    let mut h_star: Vec<Option<u64>> = states
        .iter()
        .map(|s| task.is_goal(s).then_some(0))
        .collect();
    // Bellman-Ford style relaxation: the spaces are tiny.
    let mut changed = true;
    while changed {
        changed = false;
        for &(from, op, to) in &transitions {
            if let Some(rest) = h_star[to] {
                let through = rest + task.operators[op.index()].cost;
                if h_star[from].is_none_or(|old| through < old) {
                    h_star[from] = Some(through);
                    changed = true;
                }
            }
        }
    }
    StateSpace {
        states,
        transitions,
        h_star,
    }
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
        for kind in ADMISSIBLE {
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
            for kind in ADMISSIBLE {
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

    #[test]
    fn landmark_cost_partitionings_never_overestimate(task in task()) {
        let space = explore(&task);
        let id = |index: usize| StateId(index as u32);
        for partitioning in [Partitioning::Uniform, Partitioning::Optimal] {
            let mut heuristic = LmCostPartitioning::new(&task, partitioning);
            heuristic.notify_initial(id(0), &space.states[0]);
            // Told of every transition in breadth-first order, as a search generating them would.
            for &(from, op, to) in &space.transitions {
                heuristic.notify_transition(id(from), op, id(to), &space.states[to]);
            }
            for (index, state) in space.states.iter().enumerate() {
                let estimate = heuristic.evaluate_state(id(index), state);
                let truth = space.h_star[index];
                match (estimate, truth) {
                    (Some(h), Some(h_star)) => prop_assert!(h <= h_star, "{:?}: h {} > h* {} in {:?}", partitioning, h, h_star, task.describe(state)),
                    (None, Some(h_star)) => prop_assert!(false, "{:?} calls a state with h* {} a dead end", partitioning, h_star),
                    _ => {}
                }
            }
        }
    }

    #[test]
    fn optimal_cost_partitioning_is_at_least_uniform(task in task()) {
        let space = explore(&task);
        let mut uniform = LmCostPartitioning::new(&task, Partitioning::Uniform);
        let mut optimal = LmCostPartitioning::new(&task, Partitioning::Optimal);
        for heuristic in [&mut uniform, &mut optimal] {
            heuristic.notify_initial(StateId(0), &space.states[0]);
            for &(from, op, to) in &space.transitions {
                heuristic.notify_transition(StateId(from as u32), op, StateId(to as u32), &space.states[to]);
            }
        }
        for (index, state) in space.states.iter().enumerate() {
            let id = StateId(index as u32);
            let (low, high) = (uniform.evaluate_state(id, state), optimal.evaluate_state(id, state));
            prop_assert_eq!(low.is_none(), high.is_none());
            prop_assert!(low <= high, "uniform {:?} > optimal {:?} in {:?}", low, high, task.describe(state));
        }
    }
}
