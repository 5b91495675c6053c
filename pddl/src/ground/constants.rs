//! Facts no operator changes are constants: folded out of every condition, as Fast Downward's
//! translator removes its variables with a single reachable value.
//!
//! Static predicates are folded already while instantiating, but a fluent predicate can have
//! atoms that never change: depot's `(at pallet0 depot0)` (trucks and crates move, pallets and
//! hoists do not). Such a fact keeps its initial value in every state, so a condition on it is
//! decided: the operator, effect or axiom needing its other value can never apply and goes; a
//! condition it always meets is dropped. The facts themselves then matter to nothing, and the
//! relevance analysis that follows removes them.

use crate::task::{FactId, Task};

/// Folds the constant facts of `task` out of its conditions.
pub(crate) fn fold(task: &mut Task) {
    let facts = task.facts.len();
    let mut changed = vec![false; facts];
    for op in &task.operators {
        let effects = op.add.iter().chain(&op.delete).chain(
            op.conditional
                .iter()
                .flat_map(|effect| effect.add.iter().chain(&effect.delete)),
        );
        for fact in effects {
            changed[fact.index()] = true;
        }
    }
    // Axioms, not operators, change derived facts.
    for axiom in &task.axioms {
        changed[axiom.head.index()] = true;
    }
    let mut initially = vec![false; facts];
    for fact in &task.initial {
        initially[fact.index()] = true;
    }
    // `Some(value)` for a constant.
    let constant = |fact: &FactId| (!changed[fact.index()]).then_some(initially[fact.index()]);
    // Whether a condition (true facts, false facts) can hold; removes what it always meets.
    let decide = |positive: &mut Vec<FactId>, negative: &mut Vec<FactId>| -> bool {
        if positive.iter().any(|f| constant(f) == Some(false))
            || negative.iter().any(|f| constant(f) == Some(true))
        {
            return false;
        }
        positive.retain(|f| constant(f).is_none());
        negative.retain(|f| constant(f).is_none());
        true
    };
    task.operators.retain_mut(|op| {
        if !decide(&mut op.precondition, &mut op.negative_precondition) {
            return false;
        }
        op.conditional
            .retain_mut(|effect| decide(&mut effect.condition, &mut effect.negative_condition));
        true
    });
    task.axioms
        .retain_mut(|axiom| decide(&mut axiom.condition, &mut axiom.negative_condition));
    // A goal a constant denies stays: the search proves the task unsolvable.
    task.goal.retain(|f| constant(f) != Some(true));
    task.negative_goal.retain(|f| constant(f) != Some(false));
}
