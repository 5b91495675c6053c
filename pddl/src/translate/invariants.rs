//! Monotonicity invariants from the lifted schemas (Helmert 2009, "Concise finite-domain
//! representations for PDDL planning tasks", section 5), as Fast Downward's translator finds them.
//!
//! A candidate is a set of *parts*, at most one per predicate: a part names which arguments of
//! the predicate are the invariant's parameters (in order) and which one, if any, is counted. An
//! instance fixes the parameters to objects; its weight in a state is the number of its atoms
//! that hold. A candidate is an invariant when no action can raise any instance's weight: every
//! add effect that can make an atom of an instance true is balanced by a delete of another atom
//! of the same instance that the precondition guarantees true, and no action adds two atoms of
//! one instance. Instances holding one atom initially then hold at most one in every reachable
//! state: a mutex group.
//!
//! The check starts from one-part candidates and, where an add effect is unbalanced, tries the
//! candidates extended by a part that a delete of the same action would balance. It only ever
//! accepts true invariants, and is deliberately conservative where Fast Downward's is smarter:
//! an add effect under a condition or a `forall`, or two adds that unification cannot tell apart,
//! reject the candidate instead of being analysed further.

use crate::ground::normalize::{Arg, Condition, LiftedEffect, Literal, Schema};
use rustc_hash::FxHashSet as HashSet;
use std::collections::VecDeque;

/// One predicate's share of an invariant.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Part {
    pub predicate: u32,
    /// `order[i]`: the argument position holding the invariant's parameter `i`.
    pub order: Vec<usize>,
    /// The counted argument position, if any.
    pub omitted: Option<usize>,
}

/// A candidate or proven invariant: its parts, sorted by predicate.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Invariant {
    pub parts: Vec<Part>,
}

impl Invariant {
    fn part(&self, predicate: u32) -> Option<&Part> {
        self.parts.iter().find(|part| part.predicate == predicate)
    }

    /// The parameters of an atom with `args` under `part`.
    pub fn parameters<T: Copy>(part: &Part, args: &[T]) -> Vec<T> {
        part.order.iter().map(|&position| args[position]).collect()
    }
}

/// Candidates examined at most, so that a domain with many predicates cannot make synthesis
/// run long (Fast Downward bounds its search the same way).
const MAX_CANDIDATES: usize = 10_000;

/// The invariants of the action schemas among `schemas` (axioms and the goal schema change no
/// basic fact). `arity[p]` is predicate `p`'s arity; `fluent` the predicates actions change.
pub(crate) fn synthesize(
    schemas: &[Schema],
    arity: &[usize],
    fluent: &HashSet<u32>,
) -> Vec<Invariant> {
    let actions: Vec<&Schema> = schemas
        .iter()
        .filter(|schema| !schema.axiom && !schema.artificial)
        .collect();
    let mut queue = VecDeque::new();
    let mut seen = HashSet::default();
    let mut predicates: Vec<u32> = fluent.iter().copied().collect();
    predicates.sort_unstable();
    for &predicate in &predicates {
        let n = arity[predicate as usize];
        let mut parts = vec![Part {
            predicate,
            order: (0..n).collect(),
            omitted: None,
        }];
        for omitted in 0..n {
            parts.push(Part {
                predicate,
                order: (0..n).filter(|&p| p != omitted).collect(),
                omitted: Some(omitted),
            });
        }
        for part in parts {
            let candidate = Invariant { parts: vec![part] };
            if seen.insert(candidate.clone()) {
                queue.push_back(candidate);
            }
        }
    }
    let mut invariants = Vec::new();
    while let Some(candidate) = queue.pop_front() {
        if seen.len() > MAX_CANDIDATES {
            break;
        }
        let mut refinements = Vec::new();
        if actions
            .iter()
            .all(|action| balanced(&candidate, action, arity, &mut refinements))
        {
            invariants.push(candidate);
            continue;
        }
        for refined in refinements {
            if seen.insert(refined.clone()) {
                queue.push_back(refined);
            }
        }
    }
    invariants
}

/// An effect that can take part in the analysis: unconditional, without `forall` variables.
fn plain(effect: &LiftedEffect) -> bool {
    effect.variables.is_empty()
        && matches!(&effect.condition, Condition::And(parts) if parts.is_empty())
}

/// Whether no application of `action` can raise the weight of an instance of `invariant`.
/// Where an add is unbalanced, the candidates a delete of the action would balance go to
/// `refinements`.
fn balanced(
    invariant: &Invariant,
    action: &Schema,
    arity: &[usize],
    refinements: &mut Vec<Invariant>,
) -> bool {
    let literals = action.precondition.conjunctive_literals();
    let required = |predicate: u32, args: &[Arg]| {
        literals.iter().any(|literal| {
            matches!(literal, Literal::Atom { atom, positive: true }
                if atom.predicate == predicate && atom.args == args)
        })
    };
    // The adds that may raise a weight: on a predicate of the invariant, not already required.
    let mut increasing = Vec::new();
    for effect in action.effects.iter().filter(|e| e.add) {
        let Some(part) = invariant.part(effect.atom.predicate) else {
            continue;
        };
        if !plain(effect) {
            return false;
        }
        if required(effect.atom.predicate, &effect.atom.args) {
            continue;
        }
        increasing.push((effect, Invariant::parameters(part, &effect.atom.args)));
    }
    // Two adds that may hit one instance make it too heavy, whatever is deleted: unless, in
    // every binding where they do, one of them adds an atom the precondition requires (so it
    // raises nothing) or the two are the same atom. Unification decides, as Fast Downward's
    // constraint systems do.
    for (i, (first, first_params)) in increasing.iter().enumerate() {
        for (second, second_params) in &increasing[i + 1..] {
            let Some(unifier) = Unifier::of(first_params, second_params, &literals) else {
                continue;
            };
            let first_atom = unifier.apply(&first.atom.args);
            let second_atom = unifier.apply(&second.atom.args);
            let same = first.atom.predicate == second.atom.predicate && first_atom == second_atom;
            let required_under = |predicate: u32, args: &[Arg]| {
                literals.iter().any(|literal| {
                    matches!(literal, Literal::Atom { atom, positive: true }
                        if atom.predicate == predicate && unifier.apply(&atom.args) == args)
                })
            };
            if !same
                && !required_under(first.atom.predicate, &first_atom)
                && !required_under(second.atom.predicate, &second_atom)
            {
                return false;
            }
        }
    }
    let deletes: Vec<_> = action
        .effects
        .iter()
        .filter(|e| !e.add && plain(e) && required(e.atom.predicate, &e.atom.args))
        .collect();
    for (_, params) in &increasing {
        let balancing = deletes.iter().any(|delete| {
            invariant
                .part(delete.atom.predicate)
                .is_some_and(|part| Invariant::parameters(part, &delete.atom.args) == *params)
        });
        if balancing {
            continue;
        }
        // Unbalanced: each delete of a new predicate that would balance it suggests a part.
        for delete in &deletes {
            let predicate = delete.atom.predicate;
            if invariant.part(predicate).is_some() {
                continue;
            }
            let n = arity[predicate as usize];
            if n < params.len() || n > params.len() + 1 {
                continue;
            }
            let mut used = vec![false; n];
            let mut order = Vec::with_capacity(params.len());
            for param in params {
                let Some(position) = (0..n).find(|&p| !used[p] && delete.atom.args[p] == *param)
                else {
                    break;
                };
                used[position] = true;
                order.push(position);
            }
            if order.len() != params.len() {
                continue;
            }
            let omitted = (0..n).find(|&p| !used[p]);
            let mut parts = invariant.parts.clone();
            parts.push(Part {
                predicate,
                order,
                omitted,
            });
            parts.sort();
            refinements.push(Invariant { parts });
        }
        return false;
    }
    true
}

/// The most general unifier of two argument lists: classes of arguments made equal, each with
/// a representative (an object where the class has one).
struct Unifier {
    parent: Vec<(Arg, Arg)>,
}

impl Unifier {
    fn find(&self, arg: Arg) -> Arg {
        let mut current = arg;
        while let Some(&(_, next)) = self.parent.iter().find(|(from, _)| *from == current) {
            current = next;
        }
        current
    }

    /// The unifier making `left[i]` and `right[i]` equal for every `i`; `None` when that would
    /// equate two objects, or two arguments the precondition says differ.
    fn of(left: &[Arg], right: &[Arg], literals: &[&Literal]) -> Option<Unifier> {
        let mut unifier = Unifier { parent: Vec::new() };
        for (&a, &b) in left.iter().zip(right) {
            let (a, b) = (unifier.find(a), unifier.find(b));
            if a == b {
                continue;
            }
            match (a, b) {
                (Arg::Object(_), Arg::Object(_)) => return None,
                // An object stays the representative.
                (Arg::Object(_), Arg::Var(_)) => unifier.parent.push((b, a)),
                _ => unifier.parent.push((a, b)),
            }
        }
        let violated = literals.iter().any(|literal| {
            matches!(literal, Literal::Equal { left, right, positive: false }
                if unifier.find(*left) == unifier.find(*right))
        });
        (!violated).then_some(unifier)
    }

    fn apply(&self, args: &[Arg]) -> Vec<Arg> {
        args.iter().map(|&arg| self.find(arg)).collect()
    }
}
