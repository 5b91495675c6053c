//! Eager greedy best-first search: expand the state with the lowest h, evaluating successors
//! when they are generated; each state is expanded once.

use super::registry::StateRegistry;
use super::successors::{Expansion, Successors};
use super::{
    trace_plan, with_plan, without_plan, Limits, Outcome, SearchResult, Statistics, Watch,
};
use crate::heuristics::Heuristic;
use crate::task::{OperatorId, Task};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::ops::ControlFlow;

/// Runs eager GBFS on `task`.
pub fn search(task: &Task, heuristic: &mut dyn Heuristic, limits: &mut Limits<'_>) -> SearchResult {
    let mut statistics = Statistics::default();
    let mut watch = Watch::new(limits);
    let successors = Successors::new(task);
    let mut registry = StateRegistry::new(task.state_words());
    let (root, _) = registry.insert(&task.initial_state());
    let mut parents = vec![(root, OperatorId(0))];
    let mut closed = vec![false];
    let mut open = BinaryHeap::new();
    let mut sequence = 0u64;
    statistics.evaluated += 1;
    let Some(h0) = heuristic.evaluate(registry.get(root)) else {
        statistics.dead_ends += 1;
        return without_plan(Outcome::Unsolvable, statistics);
    };
    open.push(Reverse((h0, sequence, root)));
    let mut best = h0;
    let mut buffers = Expansion::default();
    while let Some(Reverse((h, _, id))) = open.pop() {
        if closed[id.index()] {
            continue;
        }
        best = best.min(h);
        if let Some(outcome) = watch.check(best, &statistics) {
            statistics.registered = registry.len() as u64;
            return without_plan(outcome, statistics);
        }
        let state = registry.get(id).to_vec();
        if task.is_goal(&state) {
            statistics.registered = registry.len() as u64;
            return with_plan(task, trace_plan(&parents, id, root), statistics);
        }
        closed[id.index()] = true;
        statistics.expanded += 1;
        let _ = successors.expand(task, &state, &mut buffers, |op, next| -> ControlFlow<()> {
            statistics.generated += 1;
            let (child, new) = registry.insert(next);
            if !new {
                return ControlFlow::Continue(());
            }
            parents.push((id, op));
            closed.push(false);
            statistics.evaluated += 1;
            match heuristic.evaluate(next) {
                Some(child_h) => {
                    sequence += 1;
                    open.push(Reverse((child_h, sequence, child)));
                }
                None => {
                    statistics.dead_ends += 1;
                    closed[child.index()] = true;
                }
            }
            ControlFlow::Continue(())
        });
    }
    statistics.registered = registry.len() as u64;
    without_plan(Outcome::Unsolvable, statistics)
}
