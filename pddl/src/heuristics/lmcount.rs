//! The landmark-count heuristic (Richter & Westphal's LAMA; Fast Downward's `lmcount`): how
//! many landmarks ([`landmarks`](super::landmarks)) are still *future* in a state.
//!
//! It is path-dependent: landmarks are past or future per registered state as
//! [`lmstatus`](super::lmstatus) progresses them, reasonable orderings included. h is the
//! number of future landmarks: each counts 1, as in LAMA's unit-cost setting.
//!
//! Preferred operators: the applicable operators achieving a future landmark that does not
//! hold and whose greedy-necessary parents are all past.
//! Without path information ([`Heuristic::evaluate`]) a state counts as an initial state.

use super::landmarks::LandmarkGraph;
use super::lmstatus::{bit, LandmarkStatus};
use super::Heuristic;
use crate::task::{OperatorId, StateId, Task};

/// See the [module](self).
pub struct LmCount<'t> {
    task: &'t Task,
    graph: LandmarkGraph,
    status: LandmarkStatus,
    preferred: Vec<OperatorId>,
    use_preferred: bool,
}

impl<'t> LmCount<'t> {
    /// The heuristic over `task`'s RHW landmarks; `preferred` turns preferred operators on.
    pub fn new(task: &'t Task, preferred: bool) -> Self {
        let graph = LandmarkGraph::rhw(task);
        LmCount {
            task,
            status: LandmarkStatus::new(&graph, true),
            graph,
            preferred: Vec::new(),
            use_preferred: preferred,
        }
    }

    /// The landmarks it counts.
    pub fn graph(&self) -> &LandmarkGraph {
        &self.graph
    }

    /// h and preferred operators for `state` with sets `status`.
    fn count(
        task: &Task,
        graph: &LandmarkGraph,
        (past, future): (&[u64], &[u64]),
        state: &[u64],
        preferred: Option<&mut Vec<OperatorId>>,
    ) -> u64 {
        let h = future.iter().map(|word| word.count_ones() as u64).sum();
        if let Some(preferred) = preferred {
            preferred.clear();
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
                    if task.is_applicable(&task.operators[op.index()], state) {
                        preferred.push(op);
                    }
                }
            }
            preferred.sort_unstable();
            preferred.dedup();
        }
        h
    }
}

impl Heuristic for LmCount<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        let sets = self.status.as_initial(&self.graph, state);
        let preferred = self.use_preferred.then_some(&mut self.preferred);
        Some(Self::count(self.task, &self.graph, sets, state, preferred))
    }

    fn evaluate_state(&mut self, id: StateId, state: &[u64]) -> Option<u64> {
        let Some(sets) = self.status.of(id) else {
            return self.evaluate(state);
        };
        let preferred = self.use_preferred.then_some(&mut self.preferred);
        Some(Self::count(self.task, &self.graph, sets, state, preferred))
    }

    fn notify_initial(&mut self, id: StateId, state: &[u64]) {
        self.status.notify_initial(&self.graph, id, state);
    }

    fn follows_transitions(&self) -> bool {
        true
    }

    fn notify_transition(
        &mut self,
        parent: StateId,
        _op: OperatorId,
        child: StateId,
        child_state: &[u64],
    ) {
        self.status
            .notify_transition(&self.graph, parent, child, child_state);
    }

    fn preferred_operators(&self) -> &[OperatorId] {
        &self.preferred
    }

    fn is_admissible(&self) -> bool {
        false
    }
}
