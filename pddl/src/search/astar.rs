//! A* and weighted A*: expand by f = g + w·h, ties toward lower h, then first in, first out.
//! A closed state reached again more cheaply is reopened, so an inconsistent admissible
//! heuristic still yields optimal plans (w = 1).

use super::space::Space;
use super::successors::Expansion;
use super::{Limits, Outcome, SearchResult, Watch};
use crate::heuristics::Heuristic;
use crate::task::Task;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::ops::ControlFlow;

const UNSEEN: u64 = u64::MAX;

/// Runs A* (`weight` 1) or weighted A* on `task`.
pub fn search(
    task: &Task,
    heuristic: &mut dyn Heuristic,
    weight: u64,
    limits: &mut Limits<'_>,
) -> SearchResult {
    let mut watch = Watch::new(limits);
    let mut space = Space::new(task);
    let root = space.root;
    // h is UNSEEN until evaluated, UNSEEN - 1 for a dead end.
    let mut g = vec![0u64];
    // Per state: best g so far, cached h, parent link, whether expanded with that g.
    let mut h_cache = vec![UNSEEN];
    let mut closed = vec![false];
    let mut open = BinaryHeap::new();
    let mut sequence = 0u64;
    space.statistics.evaluated += 1;
    let Some(h0) = heuristic.evaluate(space.registry.get(root)) else {
        space.statistics.dead_ends += 1;
        return space.failed(Outcome::Unsolvable);
    };
    h_cache[0] = h0;
    open.push(Reverse((h0 * weight, h0, sequence, root)));
    let mut buffers = Expansion::default();
    let mut state = Vec::new();
    while let Some(Reverse((f, h, _, id))) = open.pop() {
        // Skip duplicates of expanded states and entries a cheaper path has made stale.
        if closed[id.index()] || f != g[id.index()] + h * weight {
            continue;
        }
        if let Some(outcome) = watch.check(f, &space.statistics) {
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
                    let operator = &task.operators[op.index()];
                    space.statistics.generated += 1;
                    let (child, new) = space.registry.insert(next);
                    let child_g = g[id.index()] + operator.cost;
                    if new {
                        g.push(UNSEEN);
                        h_cache.push(UNSEEN);
                        space.parents.push((id, op));
                        closed.push(false);
                    }
                    if child_g >= g[child.index()] {
                        return ControlFlow::Continue(());
                    }
                    if h_cache[child.index()] == UNSEEN {
                        space.statistics.evaluated += 1;
                        match heuristic.evaluate(next) {
                            Some(value) => h_cache[child.index()] = value,
                            None => {
                                space.statistics.dead_ends += 1;
                                h_cache[child.index()] = UNSEEN - 1;
                            }
                        }
                        if watch.evaluated() {
                            return ControlFlow::Break(());
                        }
                    }
                    let child_h = h_cache[child.index()];
                    if child_h == UNSEEN - 1 {
                        return ControlFlow::Continue(());
                    }
                    if closed[child.index()] {
                        closed[child.index()] = false;
                        space.statistics.reopened += 1;
                    }
                    g[child.index()] = child_g;
                    space.parents[child.index()] = (id, op);
                    sequence += 1;
                    open.push(Reverse((
                        child_g + child_h * weight,
                        child_h,
                        sequence,
                        child,
                    )));
                    ControlFlow::Continue(())
                });
        if watch.out_of_time() {
            return space.failed(Outcome::OutOfTime);
        }
    }
    space.failed(Outcome::Unsolvable)
}
