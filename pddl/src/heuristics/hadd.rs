//! h_add: the sum of the goal facts' relaxed costs, each the cheapest way to reach it.

use super::relaxed::{Combine, Relaxation};
use super::Heuristic;
use crate::task::Task;

/// See the [module](self).
pub struct HAdd {
    relaxation: Relaxation,
}

impl HAdd {
    /// The heuristic for `task`.
    pub fn new(task: &Task) -> Self {
        HAdd {
            relaxation: Relaxation::new(task),
        }
    }
}

impl Heuristic for HAdd {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        self.relaxation.explore(state, Combine::Add)
    }

    fn is_admissible(&self) -> bool {
        false
    }
}
