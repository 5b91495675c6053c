//! Lazy greedy best-first search with preferred operators, as Fast Downward's `lazy_greedy`.
//!
//! Successors enter the open lists with their parent's h and are evaluated only when taken
//! out. Each evaluator has two open lists — all successors, and those reached by a preferred
//! operator of the parent (the union of every evaluator's preferred operators) — in Fast
//! Downward's order (the first evaluator's two lists, then the next one's), and the lists take
//! turns as Fast Downward's alternation open list does: the list used least so far goes next,
//! the first among equals, and each time some evaluator's best h improves on a value seen
//! before, every preferred list gets 1,000 extra turns (boosting, Fast Downward's default; the
//! initial state's values set the bests and boost nothing). A path-dependent evaluator hears
//! of a transition only when it reaches a state not evaluated before, as in Fast Downward's
//! lazy search, so a closed state keeps the landmarks of the path that first reached it. With
//! h_FF and landmark count this is LAMA's first iteration (`lama-first`).

use super::space::Space;
use super::successors::{Expansion, Successor};
use super::{Limits, Outcome, SearchResult, Watch};
use crate::heuristics::Heuristic;
use crate::task::{OperatorId, StateId, Task};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

const BOOST: i64 = 1000;

/// One open list: (parent's h, insertion order, parent, operator), smallest first.
#[derive(Default)]
struct OpenList {
    heap: BinaryHeap<Reverse<(u64, u64, StateId, OperatorId)>>,
    preferred_only: bool,
    /// Turns taken, less boosts: the smallest goes next.
    priority: i64,
}

/// Runs lazy GBFS on `task` with `evaluators` (at least one) in alternation.
pub fn search(
    task: &Task,
    evaluators: &mut [&mut dyn Heuristic],
    limits: &mut Limits<'_>,
) -> SearchResult {
    let mut watch = Watch::new(limits);
    let mut space = Space::new(task);
    let root = space.root;
    let count = evaluators.len();
    // Fast Downward's order: each evaluator's list of all successors, then its preferred list.
    let mut lists: Vec<OpenList> = (0..2 * count)
        .map(|index| OpenList {
            preferred_only: index % 2 == 1,
            ..OpenList::default()
        })
        .collect();
    let mut closed = vec![false];
    let mut best = vec![u64::MAX; count];
    let mut values = vec![0u64; count];
    let mut sequence = 0u64;
    let mut buffers = Expansion::default();
    let mut preferred_ops = Vec::new();
    let mut state = space.registry.state(root);
    let mut parent_state = Vec::new();
    // Which state `parent_state` holds: successors of one parent often leave the lists in a row.
    let mut unpacked = None;
    let mut current = root;
    let mut next = Vec::new();
    for evaluator in evaluators.iter_mut() {
        evaluator.notify_initial(root, &state);
    }
    loop {
        if !closed[current.index()] {
            closed[current.index()] = true;
            space.statistics.evaluated += 1;
            let mut dead = false;
            for (evaluator, value) in evaluators.iter_mut().zip(&mut values) {
                match evaluator.evaluate_state(current, &state) {
                    Some(h) => *value = h,
                    None => dead = true,
                }
            }
            if dead {
                space.statistics.dead_ends += 1;
            } else {
                if task.is_goal(&state) {
                    return space.solved(current);
                }
                // The initial state sets the best values without a boost, as in Fast Downward.
                let mut progress = false;
                for (best, &value) in best.iter_mut().zip(&values) {
                    if value < *best {
                        progress |= *best != u64::MAX;
                        *best = value;
                    }
                }
                if progress {
                    for list in lists.iter_mut().filter(|list| list.preferred_only) {
                        list.priority -= BOOST;
                    }
                }
                preferred_ops.clear();
                for evaluator in evaluators.iter() {
                    preferred_ops.extend_from_slice(evaluator.preferred_operators());
                }
                preferred_ops.sort_unstable();
                preferred_ops.dedup();
                space.statistics.expanded += 1;
                let applicable = space.successors.applicable(task, &state, &mut buffers);
                for &op in applicable {
                    sequence += 1;
                    let is_preferred = preferred_ops.binary_search(&op).is_ok();
                    for (index, list) in lists.iter_mut().enumerate() {
                        if !list.preferred_only || is_preferred {
                            let entry = (values[index / 2], sequence, current, op);
                            list.heap.push(Reverse(entry));
                        }
                    }
                }
            }
        }
        if let Some(outcome) = watch.check(best[0], &space.statistics) {
            return space.failed(outcome);
        }
        // The least used non-empty list goes next (the first among equals).
        let Some(list) = lists
            .iter_mut()
            .filter(|list| !list.heap.is_empty())
            .min_by_key(|list| list.priority)
        else {
            return space.failed(Outcome::Unsolvable);
        };
        list.priority += 1;
        let Some(Reverse((_, _, parent, op))) = list.heap.pop() else {
            return space.failed(Outcome::Unsolvable);
        };
        if unpacked != Some(parent) {
            space.registry.unpack(parent, &mut parent_state);
            unpacked = Some(parent);
        }
        space.statistics.generated += 1;
        let mut successor = Successor::new(task, &parent_state, op, &mut next);
        let (child, new) = space.registry.insert_successor(parent, &mut successor);
        if new {
            space.parents.push((parent, op));
            closed.push(false);
        }
        // Only a state reached for the first time hears of its path, as in Fast Downward's
        // lazy search: a closed state's landmarks stay those of the path that reached it.
        if closed[child.index()] {
            continue;
        }
        // The successor's facts, for the evaluators and as the state expanded next.
        successor.facts();
        for evaluator in evaluators.iter_mut() {
            evaluator.notify_transition(parent, op, child, &next);
        }
        current = child;
        std::mem::swap(&mut state, &mut next);
    }
}
