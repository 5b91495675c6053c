//! Lazy greedy search behaves as Fast Downward's `lazy_greedy` does where that decides what
//! it explores: preferred lists are boosted only on progress after the initial state, and a
//! path-dependent heuristic hears of a state's path only while the state is new.

use apf_pddl::heuristics::Heuristic;
use apf_pddl::search::{search_alternating, Limits, Outcome};
use apf_pddl::task::{FactId, Operator, OperatorId, StateId, Task};
use std::collections::HashSet;

/// h = 0 in goal states and 1 elsewhere; prefers one operator wherever it applies; records
/// which states it evaluated and which it heard of after they were evaluated.
struct Scripted<'t> {
    task: &'t Task,
    prefer: OperatorId,
    preferred: Vec<OperatorId>,
    evaluated: HashSet<StateId>,
    late_notifications: Vec<StateId>,
}

impl<'t> Scripted<'t> {
    fn new(task: &'t Task, prefer: u32) -> Self {
        Scripted {
            task,
            prefer: OperatorId(prefer),
            preferred: Vec::new(),
            evaluated: HashSet::new(),
            late_notifications: Vec::new(),
        }
    }
}

impl Heuristic for Scripted<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        self.preferred.clear();
        if self
            .task
            .is_applicable(&self.task.operators[self.prefer.index()], state)
        {
            self.preferred.push(self.prefer);
        }
        Some(u64::from(!self.task.is_goal(state)))
    }

    fn evaluate_state(&mut self, id: StateId, state: &[u64]) -> Option<u64> {
        self.evaluated.insert(id);
        self.evaluate(state)
    }

    fn follows_transitions(&self) -> bool {
        true
    }

    fn notify_transition(&mut self, _: StateId, _: OperatorId, child: StateId, _: &[u64]) {
        if self.evaluated.contains(&child) {
            self.late_notifications.push(child);
        }
    }

    fn preferred_operators(&self) -> &[OperatorId] {
        &self.preferred
    }

    fn is_admissible(&self) -> bool {
        false
    }
}

fn op(name: &str, pre: u32, add: u32, delete: Option<u32>) -> Operator {
    let delete = delete.map(FactId).into_iter().collect();
    Operator::new(name, vec![FactId(pre)], vec![FactId(add)], delete, 1)
}

/// From `s`, `(direct)` reaches the goal and the preferred `(detour)` a dead end. Without a
/// boost for the initial state the lists take turns from the list of all successors, whose
/// first entry is `(direct)`: two evaluations. Boosting at the start would take `(detour)`.
#[test]
fn the_initial_state_boosts_no_preferred_list() {
    let names = ["(s)", "(g)", "(d)"].map(String::from).to_vec();
    let ops = vec![op("(direct)", 0, 1, None), op("(detour)", 0, 2, Some(0))];
    let task = Task::new(names, ops, vec![FactId(0)], vec![FactId(1)]).expect("valid");
    let mut h = Scripted::new(&task, 1);
    let result = search_alternating(&task, &mut [&mut h], &mut Limits::default());
    assert_eq!(result.outcome, Outcome::Solved);
    assert_eq!(result.plan, [OperatorId(0)]);
    assert_eq!(result.statistics.evaluated, 2);
}

/// A diamond s → a, s → b, a → c, b → c, c → g: `c` is evaluated when reached from `a`, and
/// reaching it again from `b` tells the heuristic nothing (Fast Downward's lazy search
/// notifies path-dependent heuristics only of new states).
#[test]
fn a_closed_state_hears_of_no_second_path() {
    let names = ["(s)", "(a)", "(b)", "(c)", "(g)"]
        .map(String::from)
        .to_vec();
    let ops = vec![
        op("(sa)", 0, 1, Some(0)),
        op("(sb)", 0, 2, Some(0)),
        op("(ac)", 1, 3, Some(1)),
        op("(bc)", 2, 3, Some(2)),
        op("(cg)", 3, 4, Some(3)),
    ];
    let task = Task::new(names, ops, vec![FactId(0)], vec![FactId(4)]).expect("valid");
    // With h flat, entries leave in the order they came: (bc) before (cg). (sa) is also
    // preferred, so `a` is taken a second time from the preferred list once it is closed.
    let mut h = Scripted::new(&task, 0);
    let result = search_alternating(&task, &mut [&mut h], &mut Limits::default());
    assert_eq!(result.outcome, Outcome::Solved);
    assert!(
        result.statistics.generated >= 6,
        "both paths into c were taken: {:?}",
        result.statistics
    );
    assert!(
        h.late_notifications.is_empty(),
        "{:?}",
        h.late_notifications
    );
}
