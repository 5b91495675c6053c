//! The landmark-count heuristic (Richter & Westphal's LAMA; Fast Downward's `lmcount`): how
//! many landmarks ([`landmarks`](super::landmarks)) are still *future* in a state.
//!
//! It is path-dependent and progresses as Fast Downward's landmark status manager does. Each
//! registered state keeps two sets: *past* landmarks (reached on every path to it so far) and
//! *future* ones (still to be achieved). In the initial state a landmark is past if it holds,
//! and future if it does not hold or something is ordered before it. Along a transition a
//! landmark that was future stays future unless it holds now (and stays not past if it was
//! not past); then a goal that does not hold is future, the parent of a greedy-necessary
//! ordering whose child is not past is future unless it holds, and the child of a reasonable
//! ordering whose parent is not past is future (it was achieved too early). A state reached
//! along several paths keeps the intersection of the past sets and the union of the future
//! ones. h is the number of future landmarks: each counts 1, as in LAMA's unit-cost setting.
//!
//! Preferred operators: the applicable operators achieving a future landmark that does not
//! hold and whose greedy-necessary parents are all past.
//! Without path information ([`Heuristic::evaluate`]) a state counts as an initial state.

use super::landmarks::LandmarkGraph;
use super::Heuristic;
use crate::task::{OperatorId, StateId, Task};

/// See the [module](self).
pub struct LmCount<'t> {
    task: &'t Task,
    graph: LandmarkGraph,
    /// Words of one landmark set.
    words: usize,
    /// Per registered state, its past then its future landmarks (`words` each).
    status: Vec<u64>,
    known: Vec<bool>,
    /// A past and a future set of scratch space.
    scratch: Vec<u64>,
    preferred: Vec<OperatorId>,
    use_preferred: bool,
}

#[inline]
fn bit(set: &[u64], index: usize) -> bool {
    set[index / 64] >> (index % 64) & 1 == 1
}

#[inline]
fn set_bit(set: &mut [u64], index: usize, value: bool) {
    let mask = 1 << (index % 64);
    if value {
        set[index / 64] |= mask;
    } else {
        set[index / 64] &= !mask;
    }
}

impl<'t> LmCount<'t> {
    /// The heuristic over `task`'s RHW landmarks; `preferred` turns preferred operators on.
    pub fn new(task: &'t Task, preferred: bool) -> Self {
        let graph = LandmarkGraph::rhw(task);
        let words = graph.landmarks.len().div_ceil(64).max(1);
        LmCount {
            task,
            graph,
            words,
            status: Vec::new(),
            known: Vec::new(),
            scratch: vec![0; 2 * words],
            preferred: Vec::new(),
            use_preferred: preferred,
        }
    }

    /// The landmarks it counts.
    pub fn graph(&self) -> &LandmarkGraph {
        &self.graph
    }

    fn slot(&mut self, id: StateId) -> usize {
        if id.index() >= self.known.len() {
            self.known.resize(id.index() + 1, false);
            self.status.resize((id.index() + 1) * 2 * self.words, 0);
        }
        id.index() * 2 * self.words
    }

    /// The initial state's past and future sets, into `status`.
    fn initial(&self, state: &[u64], status: &mut [u64]) {
        let (past, future) = status.split_at_mut(self.words);
        past.fill(0);
        future.fill(0);
        for landmark in 0..self.graph.landmarks.len() {
            let holds = self.graph.holds(landmark, state);
            let ordered = !self.graph.parents[landmark].is_empty()
                || !self.graph.reasonable[landmark].is_empty();
            set_bit(past, landmark, holds);
            set_bit(future, landmark, !holds || ordered);
        }
    }

    /// Progresses `status` (the child's sets so far: all past and none future when new) along
    /// a transition from a state with `parent` sets into `state`.
    fn progress(&self, parent: &[u64], state: &[u64], status: &mut [u64]) {
        let graph = &self.graph;
        let (parent_past, parent_future) = parent.split_at(self.words);
        let (past, future) = status.split_at_mut(self.words);
        for landmark in 0..graph.landmarks.len() {
            if bit(parent_future, landmark)
                && (bit(past, landmark) || !bit(future, landmark))
                && !graph.holds(landmark, state)
            {
                set_bit(future, landmark, true);
                if !bit(parent_past, landmark) {
                    set_bit(past, landmark, false);
                }
            }
        }
        for landmark in 0..graph.landmarks.len() {
            if graph.landmarks[landmark].goal
                && !bit(future, landmark)
                && !graph.holds(landmark, state)
            {
                set_bit(future, landmark, true);
            }
        }
        for head in 0..graph.landmarks.len() {
            if bit(past, head) {
                continue;
            }
            for &tail in &graph.parents[head] {
                let tail = tail as usize;
                if !bit(future, tail) && !graph.holds(tail, state) {
                    set_bit(future, tail, true);
                }
            }
        }
        for head in 0..graph.landmarks.len() {
            if graph.reasonable[head]
                .iter()
                .any(|&tail| !bit(past, tail as usize))
            {
                set_bit(future, head, true);
            }
        }
    }

    /// h and preferred operators for `state` with sets `status`.
    fn count(&mut self, state: &[u64], status: &[u64]) -> u64 {
        let (past, future) = status.split_at(self.words);
        let h = future.iter().map(|word| word.count_ones() as u64).sum();
        self.preferred.clear();
        if self.use_preferred {
            let graph = &self.graph;
            for landmark in 0..graph.landmarks.len() {
                let interesting = bit(future, landmark)
                    && !graph.holds(landmark, state)
                    && graph.parents[landmark]
                        .iter()
                        .all(|&p| bit(past, p as usize));
                if !interesting {
                    continue;
                }
                for &op in &graph.achievers[landmark] {
                    let operator = &self.task.operators[op.index()];
                    if self.task.is_applicable(operator, state) {
                        self.preferred.push(op);
                    }
                }
            }
            self.preferred.sort_unstable();
            self.preferred.dedup();
        }
        h
    }
}

impl Heuristic for LmCount<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        let mut status = std::mem::take(&mut self.scratch);
        self.initial(state, &mut status);
        let h = self.count(state, &status);
        self.scratch = status;
        Some(h)
    }

    fn evaluate_state(&mut self, id: StateId, state: &[u64]) -> Option<u64> {
        let slot = self.slot(id);
        if !self.known[id.index()] {
            return self.evaluate(state);
        }
        let mut status = std::mem::take(&mut self.scratch);
        status.copy_from_slice(&self.status[slot..slot + 2 * self.words]);
        let h = self.count(state, &status);
        self.scratch = status;
        Some(h)
    }

    fn notify_initial(&mut self, id: StateId, state: &[u64]) {
        let slot = self.slot(id);
        let mut status = std::mem::take(&mut self.scratch);
        self.initial(state, &mut status);
        self.status[slot..slot + 2 * self.words].copy_from_slice(&status);
        self.known[id.index()] = true;
        self.scratch = status;
    }

    fn notify_transition(
        &mut self,
        parent: StateId,
        _op: OperatorId,
        child: StateId,
        child_state: &[u64],
    ) {
        let parent_slot = self.slot(parent);
        let child_slot = self.slot(child);
        if !self.known[parent.index()] || parent == child {
            return;
        }
        let size = 2 * self.words;
        let mut status = std::mem::take(&mut self.scratch);
        if self.known[child.index()] {
            status.copy_from_slice(&self.status[child_slot..child_slot + size]);
        } else {
            let (past, future) = status.split_at_mut(self.words);
            past.fill(u64::MAX);
            future.fill(0);
        }
        self.progress(
            &self.status[parent_slot..parent_slot + size],
            child_state,
            &mut status,
        );
        self.status[child_slot..child_slot + size].copy_from_slice(&status);
        self.known[child.index()] = true;
        self.scratch = status;
    }

    fn preferred_operators(&self) -> &[OperatorId] {
        &self.preferred
    }

    fn is_admissible(&self) -> bool {
        false
    }
}
