//! h_max: the relaxed cost of the costliest goal fact (admissible).

use super::relaxed::{Combine, Relaxation};
use super::Heuristic;
use crate::task::Task;

/// See the [module](self).
pub struct HMax {
    relaxation: Relaxation,
}

impl HMax {
    /// The heuristic for `task`.
    pub fn new(task: &Task) -> Self {
        HMax {
            relaxation: Relaxation::new(task),
        }
    }
}

impl Heuristic for HMax {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        self.relaxation.explore(state, Combine::Max)
    }

    fn is_admissible(&self) -> bool {
        true
    }
}
