//! Negative conditions made positive: for each basic fact `f` that a precondition, an effect
//! condition, an axiom or the goal needs false, a complement fact `(not f)` that every operator
//! keeps equal to "f is false" (deleting `f` adds it, adding `f` deletes it). Conditions on
//! `(not f)` replace the conditions on `f` being false, and the delete relaxation, which ignores
//! negative conditions, now sees them: an operator that needs `f` false needs an achiever of
//! `(not f)`. Fast Downward gets the same from its finite-domain variables, where "f is false" is
//! a value like any other.
//!
//! A fact that one operator both adds and deletes (under different conditions) keeps its
//! negative conditions: adds win over deletes, and the complement's effects would then disagree
//! with the fact's. Derived facts keep theirs too: axioms, not operators, decide them.

use crate::task::{FactId, Task, TaskError};

/// Adds the complement facts and rewrites the negative conditions on them; records each pair
/// in [`Task::negations`].
pub(crate) fn compile(task: &mut Task) -> Result<(), TaskError> {
    let facts = task.facts.len();
    let mut needed = vec![false; facts];
    let mut mark = |ids: &[FactId]| {
        for fact in ids {
            needed[fact.index()] = true;
        }
    };
    for op in &task.operators {
        mark(&op.negative_precondition);
        for effect in &op.conditional {
            mark(&effect.negative_condition);
        }
    }
    for axiom in &task.axioms {
        mark(&axiom.negative_condition);
    }
    mark(&task.negative_goal);
    for &fact in task.derived_facts() {
        needed[fact.index()] = false;
    }
    let mut added = vec![u32::MAX; facts];
    let mut deleted = vec![u32::MAX; facts];
    for (index, op) in task.operators.iter().enumerate() {
        let index = index as u32;
        let adds = op
            .add
            .iter()
            .chain(op.conditional.iter().flat_map(|e| &e.add));
        for fact in adds {
            added[fact.index()] = index;
        }
        let deletes = op
            .delete
            .iter()
            .chain(op.conditional.iter().flat_map(|e| &e.delete));
        for fact in deletes {
            if added[fact.index()] == index {
                needed[fact.index()] = false;
            }
            deleted[fact.index()] = index;
        }
        // Adds seen after the deletes of the same operator.
        let adds = op
            .add
            .iter()
            .chain(op.conditional.iter().flat_map(|e| &e.add));
        for fact in adds {
            if deleted[fact.index()] == index {
                needed[fact.index()] = false;
            }
        }
    }
    let mut complement = vec![None; facts];
    for fact in (0..facts).filter(|&f| needed[f]) {
        let id = FactId(task.facts.len() as u32);
        complement[fact] = Some(id);
        task.facts.push(format!("(not {})", task.facts[fact]));
        task.negations.push((FactId(fact as u32), id));
    }
    if task.negations.is_empty() {
        return Ok(());
    }
    let complement_of = |fact: &FactId| complement[fact.index()];
    // Moves the compiled negative conditions to positive ones on the complements.
    let rewrite = |positive: &mut Vec<FactId>, negative: &mut Vec<FactId>| {
        positive.extend(negative.iter().filter_map(complement_of));
        negative.retain(|fact| complement_of(fact).is_none());
    };
    let initially: Vec<bool> = {
        let mut holds = vec![false; facts];
        for fact in &task.initial {
            holds[fact.index()] = true;
        }
        holds
    };
    for &(fact, not_fact) in &task.negations {
        if !initially[fact.index()] {
            task.initial.push(not_fact);
        }
    }
    for op in &mut task.operators {
        rewrite(&mut op.precondition, &mut op.negative_precondition);
        let adds: Vec<FactId> = op.delete.iter().filter_map(complement_of).collect();
        let deletes: Vec<FactId> = op.add.iter().filter_map(complement_of).collect();
        op.add.extend(adds);
        op.delete.extend(deletes);
        for effect in &mut op.conditional {
            rewrite(&mut effect.condition, &mut effect.negative_condition);
            let adds: Vec<FactId> = effect.delete.iter().filter_map(complement_of).collect();
            let deletes: Vec<FactId> = effect.add.iter().filter_map(complement_of).collect();
            effect.add.extend(adds);
            effect.delete.extend(deletes);
        }
    }
    for axiom in &mut task.axioms {
        rewrite(&mut axiom.condition, &mut axiom.negative_condition);
    }
    rewrite(&mut task.goal, &mut task.negative_goal);
    task.normalize()
}
