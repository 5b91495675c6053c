//! h_FF: the cost of a relaxed plan built backwards from the goal through h_add's best
//! supporters; its operators applicable in the state are the preferred operators.

use super::relaxed::{Combine, Relaxation};
use super::Heuristic;
use crate::task::{OperatorId, Task};

/// See the [module](self).
pub struct Ff<'t> {
    task: &'t Task,
    relaxation: Relaxation,
    preferred: Vec<OperatorId>,
    marked: Vec<bool>,
    in_plan: Vec<bool>,
    unit: bool,
    // Scratch space of one evaluation.
    plan: Vec<OperatorId>,
    pending: Vec<usize>,
}

impl<'t> Ff<'t> {
    /// The heuristic for `task`.
    pub fn new(task: &'t Task) -> Self {
        Self::with_costs(task, false)
    }

    /// h_FF with every operator costing 1 when `unit` (as LAMA and Fast Downward's
    /// `ff(transform=adapt_costs(one))` count it).
    pub fn with_costs(task: &'t Task, unit: bool) -> Self {
        let relaxation = Relaxation::with_costs(task, unit);
        Ff {
            unit,
            task,
            marked: vec![false; relaxation.fact_count()],
            in_plan: vec![false; task.operators.len()],
            relaxation,
            preferred: Vec::new(),
            plan: Vec::new(),
            pending: Vec::new(),
        }
    }
}

impl Heuristic for Ff<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        self.preferred.clear();
        self.relaxation.explore(state, Combine::Add)?;
        self.marked.iter_mut().for_each(|m| *m = false);
        let mut plan = std::mem::take(&mut self.plan);
        let mut pending = std::mem::take(&mut self.pending);
        plan.clear();
        pending.clear();
        pending.extend_from_slice(self.relaxation.goal_facts());
        while let Some(fact) = pending.pop() {
            if std::mem::replace(&mut self.marked[fact], true) {
                continue;
            }
            let Some(unary) = self.relaxation.supporter(fact) else {
                continue;
            };
            let unary = self.relaxation.unary(unary);
            pending.extend(unary.precondition.iter().copied());
            // An axiom costs nothing and is no step of a plan; its conditions still count.
            let Some(operator) = unary.operator else {
                continue;
            };
            if !self.in_plan[operator.index()] {
                self.in_plan[operator.index()] = true;
                plan.push(operator);
                if unary
                    .precondition
                    .iter()
                    .all(|&f| self.relaxation.cost(f) == Some(0))
                {
                    self.preferred.push(operator);
                }
            }
        }
        let cost = if self.unit {
            plan.len() as u64
        } else {
            plan.iter()
                .map(|op| self.task.operators[op.index()].cost)
                .sum()
        };
        for op in &plan {
            self.in_plan[op.index()] = false;
        }
        self.plan = plan;
        self.pending = pending;
        // A relaxed plan's operators count only if applicable (conditions may add facts).
        let task = self.task;
        self.preferred
            .retain(|op| task.is_applicable(&task.operators[op.index()], state));
        Some(cost)
    }

    fn preferred_operators(&self) -> &[OperatorId] {
        &self.preferred
    }

    fn is_admissible(&self) -> bool {
        false
    }
}
