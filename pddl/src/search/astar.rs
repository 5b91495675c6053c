//! A* and weighted A*: expand by f = g + w·h, ties toward lower h, then first in, first out.
//! A closed state reached again more cheaply is reopened, so an inconsistent admissible
//! heuristic still yields optimal plans (w = 1).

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

const UNSEEN: u64 = u64::MAX;

/// Runs A* (`weight` 1) or weighted A* on `task`.
pub fn search(
    task: &Task,
    heuristic: &mut dyn Heuristic,
    weight: u64,
    limits: &mut Limits<'_>,
) -> SearchResult {
    let mut statistics = Statistics::default();
    let mut watch = Watch::new(limits);
    let successors = Successors::new(task);
    let mut registry = StateRegistry::new(task.state_words());
    let (root, _) = registry.insert(&task.initial_state());
    // h is UNSEEN until evaluated, UNSEEN - 1 for a dead end.
    let mut g = vec![0u64];
    // Per state: best g so far, cached h, parent link, whether expanded with that g.
    let mut h_cache = vec![UNSEEN];
    let mut parents = vec![(root, OperatorId(0))];
    let mut closed = vec![false];
    let mut open = BinaryHeap::new();
    let mut sequence = 0u64;
    statistics.evaluated += 1;
    let Some(h0) = heuristic.evaluate(registry.get(root)) else {
        statistics.dead_ends += 1;
        return without_plan(Outcome::Unsolvable, statistics);
    };
    h_cache[0] = h0;
    open.push(Reverse((h0 * weight, h0, sequence, root)));
    let mut buffers = Expansion::default();
    while let Some(Reverse((f, h, _, id))) = open.pop() {
        // Skip duplicates of expanded states and entries a cheaper path has made stale.
        if closed[id.index()] || f != g[id.index()] + h * weight {
            continue;
        }
        if let Some(outcome) = watch.check(f, &statistics) {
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
            let operator = &task.operators[op.index()];
            statistics.generated += 1;
            let (child, new) = registry.insert(next);
            let child_g = g[id.index()] + operator.cost;
            if new {
                g.push(UNSEEN);
                h_cache.push(UNSEEN);
                parents.push((id, op));
                closed.push(false);
            }
            if child_g >= g[child.index()] {
                return ControlFlow::Continue(());
            }
            if h_cache[child.index()] == UNSEEN {
                statistics.evaluated += 1;
                match heuristic.evaluate(next) {
                    Some(value) => h_cache[child.index()] = value,
                    None => {
                        statistics.dead_ends += 1;
                        h_cache[child.index()] = UNSEEN - 1;
                    }
                }
            }
            let child_h = h_cache[child.index()];
            if child_h == UNSEEN - 1 {
                return ControlFlow::Continue(());
            }
            if closed[child.index()] {
                closed[child.index()] = false;
                statistics.reopened += 1;
            }
            g[child.index()] = child_g;
            parents[child.index()] = (id, op);
            sequence += 1;
            open.push(Reverse((
                child_g + child_h * weight,
                child_h,
                sequence,
                child,
            )));
            ControlFlow::Continue(())
        });
    }
    statistics.registered = registry.len() as u64;
    without_plan(Outcome::Unsolvable, statistics)
}
