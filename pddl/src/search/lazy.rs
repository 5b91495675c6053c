//! Lazy greedy best-first search with preferred operators, as Fast Downward's `lazy_greedy`.
//!
//! Successors enter the open lists with their parent's h and are evaluated only when taken
//! out. Two open lists: all successors, and those reached by a preferred operator of the
//! parent. They alternate, and each time h improves the preferred list gets a boost of 1,000
//! extra turns, which is Fast Downward's default.

use super::registry::StateId;
use super::space::Space;
use super::{Limits, Outcome, SearchResult, Watch};
use crate::heuristics::Heuristic;
use crate::task::{OperatorId, Task};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

const BOOST: u64 = 1000;

type Entry = Reverse<(u64, u64, StateId, OperatorId)>;

/// Runs lazy GBFS on `task`.
pub fn search(task: &Task, heuristic: &mut dyn Heuristic, limits: &mut Limits<'_>) -> SearchResult {
    let mut watch = Watch::new(limits);
    let mut space = Space::new(task);
    let root = space.root;
    let mut closed = vec![false];
    let mut all: BinaryHeap<Entry> = BinaryHeap::new();
    let mut preferred: BinaryHeap<Entry> = BinaryHeap::new();
    let mut sequence = 0u64;
    let mut best = u64::MAX;
    let mut boost = 0u64;
    let mut turn = 0u64;
    let mut applicable = Vec::new();
    let mut preferred_ops = Vec::new();
    let mut state = space.registry.get(root).to_vec();
    let mut current = root;
    let mut next = Vec::new();
    loop {
        // Evaluate the current state and expand it.
        if !closed[current.index()] {
            closed[current.index()] = true;
            space.statistics.evaluated += 1;
            if let Some(h) = heuristic.evaluate(&state) {
                if task.is_goal(&state) {
                    return space.solved(current);
                }
                if h < best {
                    best = h;
                    boost += BOOST;
                }
                preferred_ops.clear();
                preferred_ops.extend_from_slice(heuristic.preferred_operators());
                preferred_ops.sort_unstable();
                space.statistics.expanded += 1;
                space.successors.applicable(task, &state, &mut applicable);
                for &op in &applicable {
                    sequence += 1;
                    let entry = Reverse((h, sequence, current, op));
                    if preferred_ops.binary_search(&op).is_ok() {
                        preferred.push(entry);
                    }
                    all.push(entry);
                }
            } else {
                space.statistics.dead_ends += 1;
            }
        }
        if let Some(outcome) = watch.check(best, &space.statistics) {
            return space.failed(outcome);
        }
        // Take the next successor: preferred while boosted or on alternate turns.
        turn += 1;
        let use_preferred = !preferred.is_empty() && (boost > 0 || turn % 2 == 0);
        let entry = if use_preferred {
            boost = boost.saturating_sub(1);
            preferred.pop()
        } else {
            all.pop().or_else(|| preferred.pop())
        };
        let Some(Reverse((_, _, parent, op))) = entry else {
            return space.failed(Outcome::Unsolvable);
        };
        let parent_state = space.registry.get(parent).to_vec();
        next.clear();
        next.extend_from_slice(&parent_state);
        task.apply_into(&task.operators[op.index()], &parent_state, &mut next);
        space.statistics.generated += 1;
        let (child, new) = space.registry.insert(&next);
        if new {
            space.parents.push((parent, op));
            closed.push(false);
        }
        if closed[child.index()] {
            continue;
        }
        current = child;
        std::mem::swap(&mut state, &mut next);
    }
}
