//! The translator's analyses beyond grounding, after Fast Downward's: monotonicity invariants
//! from the lifted schemas ([`invariants`](self::invariants)), their instances as mutex groups of
//! the grounded task, and the finite-domain (SAS+) view those groups give ([`FiniteDomain`]).
//!
//! Grounding ([`crate::ground`]) runs the synthesis, stores the groups in
//! [`Task::mutex_groups`](crate::task::Task::mutex_groups) and drops every operator whose
//! precondition needs two facts of one group: it can never apply. It then gives negative
//! conditions a positive encoding the delete relaxation sees ([`negation`](self::negation)):
//! complement facts `(not f)`. The STRIPS facts stay the task's state; the finite-domain view is
//! for reports and for heuristics that want variables.

pub(crate) mod invariants;
pub(crate) mod negation;

use crate::ground::reachability::GroundAtom;
use crate::task::{FactId, Task};
use invariants::Invariant;
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use serde::Serialize;

/// The instances of `invariants` among the reachable `atoms` that hold exactly one atom
/// initially, as Fast Downward keeps them: an instance with none initially never gains one, one
/// with two or more is no invariant instance at all. Each group lists atoms in reached order.
pub(crate) fn mutex_groups(
    invariants: &[Invariant],
    atoms: &[GroundAtom],
    initial: &HashSet<GroundAtom>,
) -> Vec<Vec<GroundAtom>> {
    let mut by_predicate: HashMap<u32, Vec<(usize, usize)>> = HashMap::default();
    for (index, invariant) in invariants.iter().enumerate() {
        for (slot, part) in invariant.parts.iter().enumerate() {
            by_predicate
                .entry(part.predicate)
                .or_default()
                .push((index, slot));
        }
    }
    let mut instances: HashMap<(usize, Vec<u32>), (Vec<GroundAtom>, usize)> = HashMap::default();
    let mut order = Vec::new();
    for atom in atoms {
        let Some(parts) = by_predicate.get(&atom[0]) else {
            continue;
        };
        for &(index, slot) in parts {
            let part = &invariants[index].parts[slot];
            if part
                .order
                .iter()
                .chain(&part.omitted)
                .any(|&p| p + 1 >= atom.len())
            {
                continue;
            }
            let key = (index, Invariant::parameters(part, &atom[1..]));
            let entry = instances.entry(key.clone()).or_insert_with(|| {
                order.push(key);
                (Vec::new(), 0)
            });
            entry.0.push(atom.clone());
            entry.1 += usize::from(initial.contains(atom));
        }
    }
    let mut seen = HashSet::default();
    let mut groups = Vec::new();
    for key in order {
        let (group, true_initially) = instances.remove(&key).unwrap_or_default();
        if true_initially == 1 && group.len() >= 2 {
            let mut sorted = group.clone();
            sorted.sort();
            if seen.insert(sorted) {
                groups.push(group);
            }
        }
    }
    groups
}

/// A finite-domain variable: each value one fact, or none of them.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Variable {
    /// The facts, one per value.
    pub facts: Vec<FactId>,
    /// Whether the variable has the extra value "none of those" (no fact of it holds).
    pub none_of_those: bool,
}

impl Variable {
    /// How many values it has.
    pub fn values(&self) -> usize {
        self.facts.len() + usize::from(self.none_of_those)
    }
}

/// The task's facts as finite-domain variables, as Fast Downward's translator chooses them:
/// greedily, the mutex group covering the most facts not yet covered becomes a variable, until
/// no group covers two; every fact left is a binary variable (true, or none of those). A
/// variable needs no "none of those" value when one of its facts holds initially and every
/// operator that deletes one of its facts adds another (the group is then exhaustive in every
/// reachable state).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct FiniteDomain {
    /// The variables.
    pub variables: Vec<Variable>,
    /// Each fact's variable and value; `(u32::MAX, u32::MAX)` for a complement `(not f)`,
    /// which stands for the values of f's variable other than f.
    pub value_of: Vec<(u32, u32)>,
}

impl FiniteDomain {
    /// The view of `task` through its mutex groups.
    ///
    /// ```
    /// use apf_pddl::{ground::ground, parse_domain, parse_problem, translate::FiniteDomain};
    /// let domain = parse_domain("(define (domain d) (:predicates (at ?r) (door ?a ?b))
    ///     (:action go :parameters (?a ?b) :precondition (and (at ?a) (door ?a ?b))
    ///        :effect (and (at ?b) (not (at ?a)))))").unwrap();
    /// let problem = parse_problem("(define (problem p) (:domain d) (:objects r1 r2 r3)
    ///     (:init (at r1) (door r1 r2) (door r2 r3)) (:goal (at r3)))").unwrap();
    /// let task = ground(&domain, &problem).unwrap().task;
    /// // One variable: where the robot is, always exactly one room.
    /// let sas = FiniteDomain::new(&task);
    /// assert_eq!(sas.variables.len(), 1);
    /// assert_eq!(sas.variables[0].values(), 3);
    /// ```
    pub fn new(task: &Task) -> Self {
        let facts = task.facts.len();
        let mut covered = vec![false; facts];
        // A complement `(not f)` is a value of f's variable ("f is false"), no variable itself.
        let mut complement = vec![false; facts];
        for &(_, not_fact) in &task.negations {
            complement[not_fact.index()] = true;
            covered[not_fact.index()] = true;
        }
        let mut groups: Vec<&Vec<FactId>> = task.mutex_groups.iter().collect();
        let mut variables = Vec::new();
        loop {
            let best = groups
                .iter()
                .enumerate()
                .map(|(i, g)| (g.iter().filter(|f| !covered[f.index()]).count(), i))
                .max_by_key(|&(count, i)| (count, std::cmp::Reverse(i)));
            let Some((count, index)) = best else { break };
            if count < 2 {
                break;
            }
            let group = groups.swap_remove(index);
            let members: Vec<FactId> = group
                .iter()
                .copied()
                .filter(|f| !covered[f.index()])
                .collect();
            for fact in &members {
                covered[fact.index()] = true;
            }
            // Exhaustive at best if the whole group is this variable's; decided below.
            let partial = members.len() != group.len();
            variables.push(Variable {
                facts: members,
                none_of_those: partial,
            });
        }
        for fact in (0..facts as u32).map(FactId) {
            if !covered[fact.index()] {
                variables.push(Variable {
                    facts: vec![fact],
                    none_of_those: true,
                });
            }
        }
        let mut value_of = vec![(u32::MAX, u32::MAX); facts];
        for (variable, v) in variables.iter().enumerate() {
            for (value, fact) in v.facts.iter().enumerate() {
                value_of[fact.index()] = (variable as u32, value as u32);
            }
        }
        // A variable can lose all its values where an operator deletes one of its facts and
        // adds none, or an effect under a condition touches it, or none holds initially.
        let variable_of = |fact: &FactId| {
            let variable = value_of[fact.index()].0;
            (!complement[fact.index()]).then_some(variable as usize)
        };
        let mut initially = vec![0usize; variables.len()];
        for variable in task.initial.iter().filter_map(variable_of) {
            initially[variable] += 1;
        }
        let mut open = vec![false; variables.len()];
        for (variable, &count) in initially.iter().enumerate() {
            open[variable] = count != 1;
        }
        let mut added = Vec::new();
        for op in &task.operators {
            added.clear();
            added.extend(op.add.iter().filter_map(variable_of));
            for variable in op.delete.iter().filter_map(variable_of) {
                if !added.contains(&variable) {
                    open[variable] = true;
                }
            }
            for effect in &op.conditional {
                for variable in effect
                    .add
                    .iter()
                    .chain(&effect.delete)
                    .filter_map(variable_of)
                {
                    open[variable] = true;
                }
            }
        }
        for (variable, v) in variables.iter_mut().enumerate() {
            v.none_of_those |= open[variable];
        }
        FiniteDomain {
            variables,
            value_of,
        }
    }

    /// How many values all variables have together: Fast Downward's "facts".
    pub fn values(&self) -> usize {
        self.variables.iter().map(Variable::values).sum()
    }
}
