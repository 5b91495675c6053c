//! Backward relevance analysis: facts and operators that cannot matter for the goal go.
//!
//! A fact is relevant if the goal mentions it, or a relevant operator's precondition does, or
//! the condition of a conditional effect that changes a relevant fact. An operator is relevant
//! if it changes a relevant fact; an axiom is relevant if it derives a relevant fact, and then
//! its conditions are relevant too. Nothing else can influence whether or how cheaply the goal is
//! reached, so dropping it keeps every plan and every optimal cost (Fast Downward's translator
//! does the same).

use crate::task::{FactId, Task, TaskError};

/// Removes irrelevant facts (renumbering the rest) and irrelevant operators, effects and
/// axioms.
pub(crate) fn prune(task: &mut Task) -> Result<(), TaskError> {
    let mut relevant = vec![false; task.facts.len()];
    for fact in task.goal.iter().chain(&task.negative_goal) {
        relevant[fact.index()] = true;
    }
    let touches = |facts: &[FactId], relevant: &[bool]| facts.iter().any(|f| relevant[f.index()]);
    let mut operator_relevant = vec![false; task.operators.len()];
    loop {
        let mut changed = false;
        for (index, op) in task.operators.iter().enumerate() {
            let mut mark = |facts: &[FactId], relevant: &mut Vec<bool>| {
                for fact in facts {
                    if !relevant[fact.index()] {
                        relevant[fact.index()] = true;
                        changed = true;
                    }
                }
            };
            let unconditional = touches(&op.add, &relevant) || touches(&op.delete, &relevant);
            let mut any = unconditional;
            for effect in &op.conditional {
                if touches(&effect.add, &relevant) || touches(&effect.delete, &relevant) {
                    any = true;
                    mark(&effect.condition, &mut relevant);
                    mark(&effect.negative_condition, &mut relevant);
                }
            }
            if any {
                operator_relevant[index] = true;
                mark(&op.precondition, &mut relevant);
                mark(&op.negative_precondition, &mut relevant);
            }
        }
        for axiom in &task.axioms {
            if relevant[axiom.head.index()] {
                for fact in axiom.condition.iter().chain(&axiom.negative_condition) {
                    if !relevant[fact.index()] {
                        relevant[fact.index()] = true;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    // Renumber the relevant facts in their old order.
    let mut renumbered = vec![None; task.facts.len()];
    let mut facts = Vec::new();
    for (index, name) in task.facts.iter().enumerate() {
        if relevant[index] {
            renumbered[index] = Some(FactId(facts.len() as u32));
            facts.push(name.clone());
        }
    }
    let map = |ids: &[FactId]| -> Vec<FactId> {
        ids.iter().filter_map(|f| renumbered[f.index()]).collect()
    };
    let mut operators = Vec::new();
    for (op, keep) in task.operators.iter().zip(&operator_relevant) {
        if !keep {
            continue;
        }
        let mut op = op.clone();
        op.precondition = map(&op.precondition);
        op.negative_precondition = map(&op.negative_precondition);
        op.add = map(&op.add);
        op.delete = map(&op.delete);
        op.conditional
            .retain(|effect| touches(&effect.add, &relevant) || touches(&effect.delete, &relevant));
        for effect in &mut op.conditional {
            effect.condition = map(&effect.condition);
            effect.negative_condition = map(&effect.negative_condition);
            effect.add = map(&effect.add);
            effect.delete = map(&effect.delete);
        }
        operators.push(op);
    }
    let axioms = task
        .axioms
        .iter()
        .filter(|axiom| relevant[axiom.head.index()])
        .map(|axiom| crate::task::Axiom {
            condition: map(&axiom.condition),
            negative_condition: map(&axiom.negative_condition),
            head: renumbered[axiom.head.index()].unwrap_or(axiom.head),
        })
        .collect();
    task.mutex_groups = task
        .mutex_groups
        .iter()
        .map(|group| map(group))
        .filter(|group| group.len() >= 2)
        .collect();
    task.initial = map(&task.initial);
    task.goal = map(&task.goal);
    task.negative_goal = map(&task.negative_goal);
    task.facts = facts;
    task.operators = operators;
    task.set_axioms(axioms)
}
