//! Eager best-first search, the one loop behind A*, weighted A* and greedy best-first search
//! (Fast Downward's `eager`): successors are evaluated when generated and enter one open list
//! ordered by [`Order`]; first in, first out among equal keys.
//!
//! - A* (`weight` 1) and weighted A*: key f = g + w·h, ties toward lower h. A closed state
//!   reached again more cheaply is reopened, so an inconsistent admissible heuristic still
//!   yields optimal plans (w = 1).
//! - Greedy: key h; each state is generated and expanded once.

use super::space::Space;
use super::successors::Expansion;
use super::{Limits, Outcome, SearchResult, Watch};
use crate::heuristics::Heuristic;
use crate::task::Task;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::ops::ControlFlow;

/// How the open list orders states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// By g + weight·h, then h; reopening closed states reached more cheaply.
    AStar {
        /// 1 for A*.
        weight: u64,
    },
    /// By h alone; no state is reached twice.
    Greedy,
}

impl Order {
    /// The open-list key and the bound progress reports show.
    fn key(self, g: u64, h: u64) -> (u64, u64) {
        match self {
            Order::AStar { weight } => (g + h * weight, h),
            Order::Greedy => (h, 0),
        }
    }

    fn reopens(self) -> bool {
        matches!(self, Order::AStar { .. })
    }
}

/// Per state: h is UNSEEN until evaluated, DEAD_END for a dead end; g is UNSEEN until reached.
const UNSEEN: u64 = u64::MAX;
const DEAD_END: u64 = u64::MAX - 1;

/// Runs eager best-first search on `task` in `order`.
pub fn search(
    task: &Task,
    heuristic: &mut dyn Heuristic,
    order: Order,
    limits: &mut Limits<'_>,
) -> SearchResult {
    let mut watch = Watch::new(limits);
    let mut space = Space::new(task);
    let root = space.root;
    space.statistics.evaluated += 1;
    let initial = space.registry.state(root);
    heuristic.notify_initial(root, &initial);
    let Some(h0) = heuristic.evaluate_state(root, &initial) else {
        space.statistics.dead_ends += 1;
        return space.failed(Outcome::Unsolvable);
    };
    space.statistics.initial_h = Some(h0);
    let (mut g, mut h_cache, mut closed) = (vec![0u64], vec![h0], vec![false]);
    let mut open = BinaryHeap::new();
    let mut sequence = 0u64;
    let (key, tie) = order.key(0, h0);
    open.push(Reverse((key, tie, sequence, root)));
    let mut best = key;
    let mut buffers = Expansion::default();
    let follows = heuristic.follows_transitions();
    let mut state = Vec::new();
    let mut values = Vec::new();
    while let Some(Reverse((key, tie, _, id))) = open.pop() {
        // Skip duplicates of expanded states and entries a cheaper path has made stale.
        if closed[id.index()] || (key, tie) != order.key(g[id.index()], h_cache[id.index()]) {
            continue;
        }
        best = if order.reopens() { key } else { best.min(key) };
        if let Some(outcome) = watch.check(best, &space.statistics) {
            return space.failed(outcome);
        }
        if space.load(id, &mut state, &mut values) {
            return space.solved(id);
        }
        closed[id.index()] = true;
        space.statistics.expanded += 1;
        let parent_g = g[id.index()];
        let _ = space
            .successors
            .expand(task, &state, &values, &mut buffers, |successor| {
                let op = successor.op();
                space.statistics.generated += 1;
                let (child, new) = space.registry.insert_successor(id, successor);
                if new {
                    g.push(UNSEEN);
                    h_cache.push(UNSEEN);
                    closed.push(false);
                    space.parents.push((id, op));
                }
                if follows {
                    heuristic.notify_transition(id, op, child, successor.facts());
                }
                if !new && !order.reopens() {
                    return ControlFlow::Continue(());
                }
                let child_g = parent_g + task.operators[op.index()].cost;
                if child_g >= g[child.index()] {
                    return ControlFlow::Continue(());
                }
                if h_cache[child.index()] == UNSEEN {
                    space.statistics.evaluated += 1;
                    h_cache[child.index()] = heuristic
                        .evaluate_state(child, successor.facts())
                        .unwrap_or_else(|| {
                            space.statistics.dead_ends += 1;
                            DEAD_END
                        });
                    if watch.evaluated() {
                        return ControlFlow::Break(());
                    }
                }
                let child_h = h_cache[child.index()];
                if child_h == DEAD_END {
                    return ControlFlow::Continue(());
                }
                if closed[child.index()] {
                    closed[child.index()] = false;
                    space.statistics.reopened += 1;
                }
                g[child.index()] = child_g;
                space.parents[child.index()] = (id, op);
                sequence += 1;
                let (key, tie) = order.key(child_g, child_h);
                open.push(Reverse((key, tie, sequence, child)));
                ControlFlow::Continue(())
            });
        if watch.out_of_time() {
            return space.failed(Outcome::OutOfTime);
        }
    }
    space.failed(Outcome::Unsolvable)
}
