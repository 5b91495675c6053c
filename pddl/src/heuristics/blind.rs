//! The blind heuristic: 0 at the goal, else the cost of the cheapest operator.

use super::Heuristic;
use crate::task::Task;

/// See the [module](self).
pub struct Blind<'t> {
    task: &'t Task,
    cheapest: u64,
}

impl<'t> Blind<'t> {
    /// The heuristic for `task`.
    pub fn new(task: &'t Task) -> Self {
        let cheapest = task.operators.iter().map(|op| op.cost).min().unwrap_or(0);
        Blind { task, cheapest }
    }
}

impl Heuristic for Blind<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        Some(if self.task.is_goal(state) {
            0
        } else {
            self.cheapest
        })
    }

    fn is_admissible(&self) -> bool {
        true
    }
}
