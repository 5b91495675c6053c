//! Breadth-first search: no heuristic; states in order of plan length, each generated once;
//! optimal in plan length (and so for unit costs).

use super::registry::StateRegistry;
use super::successors::{Expansion, Successors};
use super::{
    trace_plan, with_plan, without_plan, Limits, Outcome, SearchResult, Statistics, Watch,
};
use crate::task::{OperatorId, Task};
use std::collections::VecDeque;
use std::ops::ControlFlow;

/// Runs breadth-first search on `task`.
pub fn search(task: &Task, limits: &mut Limits<'_>) -> SearchResult {
    let mut statistics = Statistics::default();
    let mut watch = Watch::new(limits);
    let successors = Successors::new(task);
    let mut registry = StateRegistry::new(task.state_words());
    let (root, _) = registry.insert(&task.initial_state());
    let mut parents = vec![(root, OperatorId(0))];
    let mut depth = vec![0u64];
    if task.is_goal(registry.get(root)) {
        return with_plan(task, Vec::new(), statistics);
    }
    let mut queue = VecDeque::from([root]);
    let mut buffers = Expansion::default();
    while let Some(id) = queue.pop_front() {
        if let Some(outcome) = watch.check(depth[id.index()], &statistics) {
            statistics.registered = registry.len() as u64;
            return without_plan(outcome, statistics);
        }
        let state = registry.get(id).to_vec();
        statistics.expanded += 1;
        let found = successors.expand(task, &state, &mut buffers, |op, next| {
            statistics.generated += 1;
            let (child, new) = registry.insert(next);
            if !new {
                return ControlFlow::Continue(());
            }
            parents.push((id, op));
            depth.push(depth[id.index()] + 1);
            if task.is_goal(next) {
                return ControlFlow::Break(child);
            }
            queue.push_back(child);
            ControlFlow::Continue(())
        });
        if let ControlFlow::Break(goal) = found {
            statistics.registered = registry.len() as u64;
            return with_plan(task, trace_plan(&parents, goal, root), statistics);
        }
    }
    statistics.registered = registry.len() as u64;
    without_plan(Outcome::Unsolvable, statistics)
}
