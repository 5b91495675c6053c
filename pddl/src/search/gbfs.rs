//! Eager greedy best-first search: expand the state with the lowest h, evaluating successors
//! when they are generated; each state is expanded once.

use super::space::Space;
use super::successors::Expansion;
use super::{Limits, Outcome, SearchResult, Watch};
use crate::heuristics::Heuristic;
use crate::task::Task;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::ops::ControlFlow;

/// Runs eager GBFS on `task`.
pub fn search(task: &Task, heuristic: &mut dyn Heuristic, limits: &mut Limits<'_>) -> SearchResult {
    let mut watch = Watch::new(limits);
    let mut space = Space::new(task);
    let root = space.root;
    let mut closed = vec![false];
    let mut open = BinaryHeap::new();
    let mut sequence = 0u64;
    space.statistics.evaluated += 1;
    let Some(h0) = heuristic.evaluate(space.registry.get(root)) else {
        space.statistics.dead_ends += 1;
        return space.failed(Outcome::Unsolvable);
    };
    open.push(Reverse((h0, sequence, root)));
    let mut best = h0;
    let mut buffers = Expansion::default();
    let mut state = Vec::new();
    while let Some(Reverse((h, _, id))) = open.pop() {
        if closed[id.index()] {
            continue;
        }
        best = best.min(h);
        if let Some(outcome) = watch.check(best, &space.statistics) {
            return space.failed(outcome);
        }
        if space.load(id, &mut state) {
            return space.solved(id);
        }
        closed[id.index()] = true;
        space.statistics.expanded += 1;
        let _ =
            space
                .successors
                .expand(task, &state, &mut buffers, |op, next| -> ControlFlow<()> {
                    space.statistics.generated += 1;
                    let (child, new) = space.registry.insert(next);
                    if !new {
                        return ControlFlow::Continue(());
                    }
                    space.parents.push((id, op));
                    closed.push(false);
                    space.statistics.evaluated += 1;
                    match heuristic.evaluate(next) {
                        Some(child_h) => {
                            sequence += 1;
                            open.push(Reverse((child_h, sequence, child)));
                        }
                        None => {
                            space.statistics.dead_ends += 1;
                            closed[child.index()] = true;
                        }
                    }
                    if watch.evaluated() {
                        return ControlFlow::Break(());
                    }
                    ControlFlow::Continue(())
                });
        if watch.out_of_time() {
            return space.failed(Outcome::OutOfTime);
        }
    }
    space.failed(Outcome::Unsolvable)
}
