//! Which operators apply in a state, without testing every operator.
//!
//! Each operator watches one of its preconditions (the rarest one); a state's candidates are
//! the watchers of its true facts, plus the operators without preconditions. Candidates are
//! then tested in full.

use crate::task::{holds, FactId, OperatorId, Task};
use std::ops::ControlFlow;

/// Buffers reused from one expansion to the next, so expanding allocates nothing.
#[derive(Default)]
pub struct Expansion {
    applicable: Vec<OperatorId>,
    next: Vec<u64>,
}

/// See the [module](self).
pub struct Successors {
    watchers: Vec<Vec<OperatorId>>,
    unconditional: Vec<OperatorId>,
}

impl Successors {
    /// The index for `task`.
    pub fn new(task: &Task) -> Self {
        let mut frequency = vec![0usize; task.facts.len()];
        for op in &task.operators {
            for fact in &op.precondition {
                frequency[fact.index()] += 1;
            }
        }
        let mut watchers = vec![Vec::new(); task.facts.len()];
        let mut unconditional = Vec::new();
        for (index, op) in task.operators.iter().enumerate() {
            let id = OperatorId(index as u32);
            match op
                .precondition
                .iter()
                .min_by_key(|fact| frequency[fact.index()])
            {
                Some(fact) => watchers[fact.index()].push(id),
                None => unconditional.push(id),
            }
        }
        Successors {
            watchers,
            unconditional,
        }
    }

    /// Writes the operators applicable in `state` into `out`, in id order.
    pub fn applicable(&self, task: &Task, state: &[u64], out: &mut Vec<OperatorId>) {
        out.clear();
        out.extend(
            self.unconditional
                .iter()
                .copied()
                .filter(|op| task.is_applicable(&task.operators[op.index()], state)),
        );
        for (word_index, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let fact = word_index * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if fact >= self.watchers.len() {
                    break;
                }
                debug_assert!(holds(state, FactId(fact as u32)));
                for &op in &self.watchers[fact] {
                    if task.is_applicable(&task.operators[op.index()], state) {
                        out.push(op);
                    }
                }
            }
        }
        out.sort_unstable();
    }

    /// Calls `visit(operator, successor)` for every operator applicable in `state`, in id order,
    /// until `visit` breaks.
    pub fn expand<B>(
        &self,
        task: &Task,
        state: &[u64],
        buffers: &mut Expansion,
        mut visit: impl FnMut(OperatorId, &[u64]) -> ControlFlow<B>,
    ) -> ControlFlow<B> {
        let mut applicable = std::mem::take(&mut buffers.applicable);
        self.applicable(task, state, &mut applicable);
        let mut flow = ControlFlow::Continue(());
        for &op in &applicable {
            buffers.next.clear();
            buffers.next.extend_from_slice(state);
            task.apply_into(&task.operators[op.index()], state, &mut buffers.next);
            flow = visit(op, &buffers.next);
            if flow.is_break() {
                break;
            }
        }
        buffers.applicable = applicable;
        flow
    }
}
