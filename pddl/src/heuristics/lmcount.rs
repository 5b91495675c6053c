//! The landmark-count heuristic (Richter & Westphal's LAMA; Fast Downward's `lmcount`): how
//! many landmarks ([`landmarks`](super::landmarks)) a state still has to reach, plus those
//! reached that are needed again.
//!
//! It is path-dependent. A landmark is *reached* in the initial state if it holds there, and in
//! a successor if it was reached in the parent or holds now with every landmark ordered before
//! it reached in the parent; a state reached along several paths keeps what all of them
//! reached. A reached landmark is *needed again* when it does not hold and it is a goal or
//! ordered greedy-necessarily before a landmark not yet reached. Each landmark counts 1, as in
//! LAMA's unit-cost setting.
//!
//! Preferred operators: the applicable operators achieving an *interesting* landmark — one not
//! reached whose parents are all reached, or once all are reached, a goal needed again.
//! Without path information ([`Heuristic::evaluate`]) a state counts as an initial state.

use super::landmarks::LandmarkGraph;
use super::Heuristic;
use crate::task::{OperatorId, StateId, Task};

/// See the [module](self).
pub struct LmCount<'t> {
    task: &'t Task,
    graph: LandmarkGraph,
    /// Words of one reached set.
    words: usize,
    /// Per registered state, its reached landmarks (`words` each).
    reached: Vec<u64>,
    known: Vec<bool>,
    scratch: Vec<u64>,
    preferred: Vec<OperatorId>,
    use_preferred: bool,
}

#[inline]
fn bit(set: &[u64], index: usize) -> bool {
    set[index / 64] >> (index % 64) & 1 == 1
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
            reached: Vec::new(),
            known: Vec::new(),
            scratch: vec![0; words],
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
            self.reached.resize((id.index() + 1) * self.words, 0);
        }
        id.index() * self.words
    }

    /// Landmarks that hold in `state`, into `out`.
    fn holding(&self, state: &[u64], out: &mut [u64]) {
        out.fill(0);
        for landmark in 0..self.graph.landmarks.len() {
            if self.graph.holds(landmark, state) {
                out[landmark / 64] |= 1 << (landmark % 64);
            }
        }
    }

    /// h and preferred operators for `state` with reached set `reached`.
    fn count(&mut self, state: &[u64], reached: &[u64]) -> u64 {
        let graph = &self.graph;
        let mut h = 0;
        let mut all_reached = true;
        for landmark in 0..graph.landmarks.len() {
            if !bit(reached, landmark) {
                h += 1;
                all_reached = false;
            } else if self.needed_again(landmark, state, reached) {
                h += 1;
            }
        }
        self.preferred.clear();
        if self.use_preferred {
            for landmark in 0..graph.landmarks.len() {
                let interesting = if all_reached {
                    graph.landmarks[landmark].goal && !graph.holds(landmark, state)
                } else {
                    !bit(reached, landmark)
                        && graph.parents[landmark]
                            .iter()
                            .all(|&p| bit(reached, p as usize))
                };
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

    fn needed_again(&self, landmark: usize, state: &[u64], reached: &[u64]) -> bool {
        let graph = &self.graph;
        !graph.holds(landmark, state)
            && (graph.landmarks[landmark].goal
                || graph.children[landmark]
                    .iter()
                    .any(|&c| !bit(reached, c as usize)))
    }
}

impl Heuristic for LmCount<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        let mut reached = std::mem::take(&mut self.scratch);
        self.holding(state, &mut reached);
        let h = self.count(state, &reached);
        self.scratch = reached;
        Some(h)
    }

    fn evaluate_state(&mut self, id: StateId, state: &[u64]) -> Option<u64> {
        let slot = self.slot(id);
        if !self.known[id.index()] {
            return self.evaluate(state);
        }
        let mut reached = std::mem::take(&mut self.scratch);
        reached.copy_from_slice(&self.reached[slot..slot + self.words]);
        let h = self.count(state, &reached);
        self.scratch = reached;
        Some(h)
    }

    fn notify_initial(&mut self, id: StateId, state: &[u64]) {
        let slot = self.slot(id);
        let mut reached = std::mem::take(&mut self.scratch);
        self.holding(state, &mut reached);
        self.reached[slot..slot + self.words].copy_from_slice(&reached);
        self.known[id.index()] = true;
        self.scratch = reached;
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
        if !self.known[parent.index()] {
            return;
        }
        let mut next = std::mem::take(&mut self.scratch);
        next.copy_from_slice(&self.reached[parent_slot..parent_slot + self.words]);
        let parent_reached = &self.reached[parent_slot..parent_slot + self.words];
        for landmark in 0..self.graph.landmarks.len() {
            if !bit(parent_reached, landmark)
                && self.graph.holds(landmark, child_state)
                && self.graph.parents[landmark]
                    .iter()
                    .all(|&p| bit(parent_reached, p as usize))
            {
                next[landmark / 64] |= 1 << (landmark % 64);
            }
        }
        let child_reached = &mut self.reached[child_slot..child_slot + self.words];
        if self.known[child.index()] {
            child_reached
                .iter_mut()
                .zip(&next)
                .for_each(|(mine, new)| *mine &= new);
        } else {
            child_reached.copy_from_slice(&next);
            self.known[child.index()] = true;
        }
        self.scratch = next;
    }

    fn preferred_operators(&self) -> &[OperatorId] {
        &self.preferred
    }

    fn is_admissible(&self) -> bool {
        false
    }
}
