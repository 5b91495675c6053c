//! Breadth-first search: no heuristic; states in order of plan length, each generated once;
//! optimal in plan length (and so for unit costs).

use super::space::Space;
use super::successors::Expansion;
use super::{Limits, Outcome, SearchResult, Watch};
use crate::task::Task;
use std::collections::VecDeque;
use std::ops::ControlFlow;

/// Runs breadth-first search on `task`.
pub fn search(task: &Task, limits: &mut Limits<'_>) -> SearchResult {
    let mut watch = Watch::new(limits);
    let mut space = Space::new(task);
    let root = space.root;
    let mut depth = vec![0u64];
    if task.is_goal(&space.registry.state(root)) {
        return space.solved(root);
    }
    let mut queue = VecDeque::from([root]);
    let mut buffers = Expansion::default();
    let mut state = Vec::new();
    let mut values = Vec::new();
    while let Some(id) = queue.pop_front() {
        if let Some(outcome) = watch.check(depth[id.index()], &space.statistics) {
            return space.failed(outcome);
        }
        space.load(id, &mut state, &mut values);
        space.statistics.expanded += 1;
        let found = space
            .successors
            .expand(task, &state, &values, &mut buffers, |successor| {
                space.statistics.generated += 1;
                let (child, new) = space.registry.insert_successor(id, successor);
                if !new {
                    return ControlFlow::Continue(());
                }
                space.parents.push((id, successor.op()));
                depth.push(depth[id.index()] + 1);
                if task.is_goal(successor.facts()) {
                    return ControlFlow::Break(child);
                }
                queue.push_back(child);
                ControlFlow::Continue(())
            });
        if let ControlFlow::Break(goal) = found {
            return space.solved(goal);
        }
    }
    space.failed(Outcome::Unsolvable)
}
