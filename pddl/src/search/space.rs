//! What every engine keeps: the registered states, how each was reached, and the counters.

use super::packing::Packer;
use super::registry::{StateId, StateRegistry};
use super::successors::Successors;
use super::{Outcome, SearchResult, Statistics};
use crate::task::{OperatorId, Task};
use crate::translate::FiniteDomain;

/// The search space explored so far.
pub(crate) struct Space<'t> {
    pub task: &'t Task,
    pub registry: StateRegistry,
    pub successors: Successors,
    /// Per state: the state it was reached from and by which operator.
    pub parents: Vec<(StateId, OperatorId)>,
    pub root: StateId,
    pub statistics: Statistics,
}

impl<'t> Space<'t> {
    /// A space holding the initial state only.
    pub fn new(task: &'t Task) -> Self {
        let domain = FiniteDomain::new(task);
        let mut registry = StateRegistry::for_task(task, Packer::new(task, &domain));
        let (root, _) = registry.insert(&task.initial_state());
        Space {
            task,
            registry,
            successors: Successors::new(task, &domain),
            parents: vec![(root, OperatorId(0))],
            root,
            statistics: Statistics::default(),
        }
    }

    /// Unpacks state `id` into `state` and its variables' values into `values` (both reused
    /// across expansions, so expanding allocates nothing); returns whether it satisfies the
    /// goal.
    pub fn load(&self, id: StateId, state: &mut Vec<u64>, values: &mut Vec<u32>) -> bool {
        self.registry.unpack_values(id, state, values);
        self.task.is_goal(state)
    }

    /// The result with the plan that leads to `goal`.
    pub fn solved(mut self, goal: StateId) -> SearchResult {
        self.statistics.registered = self.registry.len() as u64;
        self.statistics.bytes_per_state = self.registry.bytes_per_state() as u64;
        let mut plan = Vec::new();
        let mut state = goal;
        while state != self.root {
            let (parent, op) = self.parents[state.index()];
            plan.push(op);
            state = parent;
        }
        plan.reverse();
        let cost = plan
            .iter()
            .map(|op| self.task.operators[op.index()].cost)
            .sum();
        SearchResult {
            outcome: Outcome::Solved,
            plan,
            cost,
            statistics: self.statistics,
        }
    }

    /// The result of a search that ended on `outcome` without a plan.
    pub fn failed(mut self, outcome: Outcome) -> SearchResult {
        self.statistics.registered = self.registry.len() as u64;
        self.statistics.bytes_per_state = self.registry.bytes_per_state() as u64;
        SearchResult {
            outcome,
            plan: Vec::new(),
            cost: 0,
            statistics: self.statistics,
        }
    }
}
