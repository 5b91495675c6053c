//! Which landmarks ([`landmarks`](super::landmarks)) are *past* and which *future* in each
//! registered state, progressed along the search's transitions as Fast Downward's landmark
//! status manager does; shared by the landmark heuristics ([`lmcount`](super::lmcount),
//! [`lmcp`](super::lmcp)).
//!
//! Each registered state keeps two sets: *past* landmarks (reached on every path to it so far)
//! and *future* ones (still to be achieved). In the initial state a landmark is past if it
//! holds, and future if it does not hold or (with reasonable orderings) something is ordered
//! before it. Along a transition a landmark that was future stays future unless it holds now
//! (and stays not past if it was not past); then a goal that does not hold is future, the
//! parent of a greedy-necessary ordering whose child is not past is future unless it holds,
//! and, with reasonable orderings, the child of a reasonable ordering whose parent is not past
//! is future (it was achieved too early). A state reached along several paths keeps the
//! intersection of the past sets and the union of the future ones.
//!
//! Without reasonable orderings every future landmark must still be achieved by every plan
//! from the state (goals and greedy-necessary orderings are sound), which is what an
//! admissible landmark heuristic needs; reasonable orderings only say what is wise.

use super::landmarks::LandmarkGraph;
use crate::task::StateId;

/// Whether bit `index` of `set` is on.
#[inline]
pub(super) fn bit(set: &[u64], index: usize) -> bool {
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

/// Past and future landmarks per registered state (see the [module](self)).
pub(super) struct LandmarkStatus {
    /// Words of one landmark set.
    words: usize,
    /// Per registered state, its past then its future landmarks (`words` each).
    status: Vec<u64>,
    known: Vec<bool>,
    /// A past and a future set of scratch space.
    scratch: Vec<u64>,
    /// Whether reasonable orderings progress (not admissible).
    reasonable: bool,
}

impl LandmarkStatus {
    /// Status over `graph`'s landmarks; `reasonable` progresses reasonable orderings too.
    pub(super) fn new(graph: &LandmarkGraph, reasonable: bool) -> Self {
        let words = graph.landmarks.len().div_ceil(64).max(1);
        LandmarkStatus {
            words,
            status: Vec::new(),
            known: Vec::new(),
            scratch: vec![0; 2 * words],
            reasonable,
        }
    }

    fn slot(&mut self, id: StateId) -> usize {
        if id.index() >= self.known.len() {
            self.known.resize(id.index() + 1, false);
            self.status.resize((id.index() + 1) * 2 * self.words, 0);
        }
        id.index() * 2 * self.words
    }

    /// The sets of registered state `id` (past, then future), `None` when it was never
    /// notified.
    pub(super) fn of(&self, id: StateId) -> Option<(&[u64], &[u64])> {
        if !self.known.get(id.index()).copied().unwrap_or(false) {
            return None;
        }
        let slot = id.index() * 2 * self.words;
        Some(self.status[slot..slot + 2 * self.words].split_at(self.words))
    }

    /// The sets `state` would have as the initial state, in scratch space.
    pub(super) fn as_initial(&mut self, graph: &LandmarkGraph, state: &[u64]) -> (&[u64], &[u64]) {
        let mut status = std::mem::take(&mut self.scratch);
        self.initial(graph, state, &mut status);
        self.scratch = status;
        self.scratch.split_at(self.words)
    }

    /// The sets that hold in `state` whatever path led there: every landmark past, the goals
    /// that do not hold future.
    pub(super) fn on_any_path(&mut self, graph: &LandmarkGraph, state: &[u64]) -> (&[u64], &[u64]) {
        let (past, future) = self.scratch.split_at_mut(self.words);
        past.fill(u64::MAX);
        future.fill(0);
        for (id, landmark) in graph.landmarks.iter().enumerate() {
            set_bit(future, id, landmark.goal && !graph.holds(id, state));
        }
        self.scratch.split_at(self.words)
    }

    /// The initial state's past and future sets, into `status`.
    fn initial(&self, graph: &LandmarkGraph, state: &[u64], status: &mut [u64]) {
        let (past, future) = status.split_at_mut(self.words);
        past.fill(0);
        future.fill(0);
        for landmark in 0..graph.landmarks.len() {
            let holds = graph.holds(landmark, state);
            let ordered = self.reasonable
                && (!graph.parents[landmark].is_empty() || !graph.reasonable[landmark].is_empty());
            set_bit(past, landmark, holds);
            set_bit(future, landmark, !holds || ordered);
        }
    }

    /// Progresses `status` (the child's sets so far: all past and none future when new) along
    /// a transition from a state with `parent` sets into `state`.
    fn progress(&self, graph: &LandmarkGraph, parent: &[u64], state: &[u64], status: &mut [u64]) {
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
        if !self.reasonable {
            return;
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

    /// The search registered the initial state as `id`.
    pub(super) fn notify_initial(&mut self, graph: &LandmarkGraph, id: StateId, state: &[u64]) {
        let slot = self.slot(id);
        let mut status = std::mem::take(&mut self.scratch);
        self.initial(graph, state, &mut status);
        self.status[slot..slot + 2 * self.words].copy_from_slice(&status);
        self.known[id.index()] = true;
        self.scratch = status;
    }

    /// The search generated `child` (`child_state`) from `parent`.
    pub(super) fn notify_transition(
        &mut self,
        graph: &LandmarkGraph,
        parent: StateId,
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
            graph,
            &self.status[parent_slot..parent_slot + size],
            child_state,
            &mut status,
        );
        self.status[child_slot..child_slot + size].copy_from_slice(&status);
        self.known[child.index()] = true;
        self.scratch = status;
    }
}
