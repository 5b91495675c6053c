//! The goal-count heuristic: how many goal facts do not hold yet.

use super::Heuristic;
use crate::task::{holds, Task};

/// See the [module](self).
pub struct GoalCount<'t> {
    task: &'t Task,
}

impl<'t> GoalCount<'t> {
    /// The heuristic for `task`.
    pub fn new(task: &'t Task) -> Self {
        GoalCount { task }
    }
}

impl Heuristic for GoalCount<'_> {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        let unmet = self.task.goal.iter().filter(|&&f| !holds(state, f)).count()
            + self
                .task
                .negative_goal
                .iter()
                .filter(|&&f| holds(state, f))
                .count();
        Some(unmet as u64)
    }

    fn is_admissible(&self) -> bool {
        false
    }
}
