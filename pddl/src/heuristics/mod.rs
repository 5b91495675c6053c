//! Heuristics: estimates of the cost from a state to the goal, one file each.
//!
//! | name | what | admissible |
//! |---|---|---|
//! | [`blind`] | 0 at the goal, else the cheapest operator's cost | yes |
//! | [`goal_count`] | goals not yet true | no |
//! | [`hmax`] | relaxed cost of the costliest goal (Bonet & Geffner) | yes |
//! | [`hadd`] | sum of the goals' relaxed costs | no |
//! | [`ff`] | cost of a relaxed plan from `hadd`'s best supporters, with preferred operators (Hoffmann & Nebel) | no |
//! | [`lmcut`] | landmark cut (Helmert & Domshlak 2009) | yes |
//! | [`lmcount`] | landmarks ([`landmarks`], RHW) not yet reached or needed again, with preferred operators (LAMA) | no |
//! | [`lmcp`] | landmarks (RHW and h^1), operator costs partitioned among their achievers, uniformly or optimally by LP (Karpas & Domshlak) | yes |
//!
//! The relaxation ignores deletes and negative conditions. Conditional effects enter the
//! relaxation as one unary operator per effect with the effect's condition added to the
//! precondition; axioms (derived predicates) enter it as zero-cost unary operators from their
//! positive conditions to their head, as in Fast Downward's relaxation heuristics. LM-cut
//! refuses tasks with conditional effects or axioms (as Fast Downward's does).
//! A heuristic returns `None` for a state from which the goal is unreachable even relaxed: such a
//! dead end is safe to prune.

pub mod blind;
pub mod ff;
pub mod goal_count;
pub mod hadd;
pub mod hmax;
pub mod landmarks;
mod lists;
pub mod lmcount;
pub mod lmcp;
pub mod lmcut;
mod lmstatus;
mod queue;
mod relaxed;

use crate::kinds::named_kinds;
use crate::task::{OperatorId, StateId, Task};

/// An estimate of the cost to the goal.
pub trait Heuristic {
    /// The estimate for `state`, `None` when the goal is unreachable from it.
    fn evaluate(&mut self, state: &[u64]) -> Option<u64>;

    /// The estimate for registered state `id`. Path-dependent heuristics (landmark count) use
    /// what [`Heuristic::notify_initial`] and [`Heuristic::notify_transition`] told them about
    /// `id`; the rest ignore it.
    fn evaluate_state(&mut self, id: StateId, state: &[u64]) -> Option<u64> {
        let _ = id;
        self.evaluate(state)
    }

    /// The search registered the initial state as `id`.
    fn notify_initial(&mut self, id: StateId, state: &[u64]) {
        let _ = (id, state);
    }

    /// The search generated `child` (`child_state`) from `parent` by `op`. A heuristic that
    /// overrides this must also answer true to [`Heuristic::follows_transitions`]: searches
    /// that need a successor's facts for nothing else skip the call otherwise.
    fn notify_transition(
        &mut self,
        parent: StateId,
        op: OperatorId,
        child: StateId,
        child_state: &[u64],
    ) {
        let _ = (parent, op, child, child_state);
    }

    /// Whether [`Heuristic::notify_transition`] does anything (path-dependent heuristics):
    /// where not, a search need not work out the facts of a successor it has seen before.
    fn follows_transitions(&self) -> bool {
        false
    }

    /// Operators the last evaluation recommends (applicable in that state); empty for most.
    fn preferred_operators(&self) -> &[OperatorId] {
        &[]
    }

    /// Whether the estimate never exceeds the true cost.
    fn is_admissible(&self) -> bool;
}

named_kinds! {
    /// Which heuristic to use, by the names the CLI takes.
    pub enum HeuristicKind ("heuristic") {
        /// [`blind`]
        Blind => "blind", "0 at the goal, else the cheapest operator's cost (admissible)";
        /// [`goal_count`]
        GoalCount => "goal-count", "goals not yet true";
        /// [`hmax`]
        HMax => "hmax", "relaxed cost of the costliest goal (admissible)";
        /// [`hadd`]
        HAdd => "hadd", "sum of the goals' relaxed costs";
        /// [`ff`]
        Ff => "ff", "cost of a relaxed plan, with preferred operators";
        /// [`lmcut`]
        LmCut => "lmcut", "landmark cut (admissible)";
        /// [`lmcount`]
        LmCount => "lmcount", "landmarks (RHW) still to reach, with preferred operators";
        /// [`lmcp`], [`lmcp::Partitioning::Uniform`]
        LmUniform => "lmcp-uniform", "landmarks (RHW and h^1) with operator costs split evenly (admissible)";
        /// [`lmcp`], [`lmcp::Partitioning::Optimal`]
        LmOptimal => "lmcp-optimal", "landmarks (RHW and h^1) with operator costs split optimally by LP (admissible)";
    }
}

impl HeuristicKind {
    /// The heuristic for `task`.
    pub fn build<'t>(self, task: &'t Task) -> Result<Box<dyn Heuristic + 't>, HeuristicError> {
        Ok(match self {
            HeuristicKind::Blind => Box::new(blind::Blind::new(task)),
            HeuristicKind::GoalCount => Box::new(goal_count::GoalCount::new(task)),
            HeuristicKind::HMax => Box::new(hmax::HMax::new(task)),
            HeuristicKind::HAdd => Box::new(hadd::HAdd::new(task)),
            HeuristicKind::Ff => Box::new(ff::Ff::new(task)),
            HeuristicKind::LmCut => Box::new(lmcut::LmCut::new(task)?),
            HeuristicKind::LmCount => Box::new(lmcount::LmCount::new(task, true)),
            HeuristicKind::LmUniform => Box::new(lmcp::LmCostPartitioning::new(
                task,
                lmcp::Partitioning::Uniform,
            )),
            HeuristicKind::LmOptimal => Box::new(lmcp::LmCostPartitioning::new(
                task,
                lmcp::Partitioning::Optimal,
            )),
        })
    }
}

/// Why a heuristic cannot be built for a task.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum HeuristicError {
    /// LM-cut on a task with conditional effects.
    #[error("LM-cut does not support conditional effects (as in Fast Downward); use hmax (admissible) or ff")]
    ConditionalEffects,
    /// LM-cut on a task with derived predicates.
    #[error("LM-cut does not support derived predicates (axioms), as in Fast Downward; use hmax (admissible), hadd or ff")]
    Axioms,
}
