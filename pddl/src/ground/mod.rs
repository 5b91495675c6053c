//! Grounding: from a lifted PDDL domain and problem to the [`Task`] search works on.
//!
//! Three steps, as in Fast Downward's translator. `normalize.rs` brings every action into
//! schemas with conjunctive preconditions and literal effects. `reachability.rs` computes, as a
//! Datalog-style fixpoint over the relaxed task (deletes and negative conditions ignored), which
//! facts can ever become true and which schema bindings can ever apply; no parameter tuple is
//! enumerated blindly. `instantiate.rs` builds the ground operators of those bindings only, with
//! static facts (predicates no action changes) folded away, and numbers the facts. Between the
//! two, invariant synthesis ([`crate::translate`]) finds mutex groups, and operators whose
//! preconditions are mutex are dropped. Then `constants.rs` folds the facts no operator changes
//! out of every condition, and last `relevance.rs` drops what cannot matter for the goal.
//!
//! ```
//! use apf_pddl::{ground::ground, parse_domain, parse_problem};
//! let domain = parse_domain("(define (domain d) (:requirements :typing) (:types room)
//!     (:predicates (at ?r - room) (door ?a ?b - room))
//!     (:action go :parameters (?a ?b - room) :precondition (and (at ?a) (door ?a ?b))
//!        :effect (and (at ?b) (not (at ?a)))))").unwrap();
//! let problem = parse_problem("(define (problem p) (:domain d) (:objects r1 r2 r3 - room)
//!     (:init (at r1) (door r1 r2) (door r2 r1)) (:goal (at r2)))").unwrap();
//! let grounded = ground(&domain, &problem).unwrap();
//! // r3 is unreachable: no fact (at r3), no operator into it.
//! assert_eq!(grounded.task.facts, ["(at r1)", "(at r2)"]);
//! assert_eq!(grounded.task.operators.len(), 2);
//! ```

mod constants;
mod instantiate;
pub(crate) mod normalize;
mod objects;
pub(crate) mod reachability;
mod relevance;

use crate::ast::{Domain, Problem};
use crate::deadline::{Deadline, OutOfTime, Poll};
use crate::task::{Task, TaskError};
use rustc_hash::FxHashMap as HashMap;
use serde::Serialize;

/// Why a task cannot be grounded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GroundError {
    /// A name the checker would have reported (run [`check_problem`](crate::check_problem)).
    #[error("`{0}` is not declared")]
    Unbound(String),
    /// A construct the planner does not handle.
    #[error("not supported by the planner: {0}")]
    Unsupported(String),
    /// A formula whose disjunctive normal form is too large.
    #[error("a precondition or goal has more than {0} disjuncts in disjunctive normal form")]
    TooDisjunctive(usize),
    /// The time limit ran out while grounding.
    #[error(transparent)]
    OutOfTime(#[from] OutOfTime),
    /// Derived predicates that depend on their own negation.
    #[error("the derived predicates are not stratified: `{0}` depends on its own negation")]
    NotStratified(String),
    /// An action cost that is not a non-negative integer, or has no value.
    #[error("action `{action}` costs {cost}: costs must be non-negative integers, as Fast Downward requires")]
    BadCost {
        /// The ground action.
        action: String,
        /// What its cost came to.
        cost: String,
    },
}

/// Sizes of the grounded task, for reports and comparisons with Fast Downward's translator.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct GroundStats {
    /// Schemas after normalization: one per action, and the goal's.
    pub schemas: usize,
    /// Relaxed-reachable atoms, static ones included.
    pub reachable_atoms: usize,
    /// Facts of the task: reachable, changed by some action, relevant to the goal.
    pub facts: usize,
    /// Ground operators.
    pub operators: usize,
    /// Ground axioms (rules of derived predicates).
    pub axioms: usize,
    /// Mutex groups from invariant synthesis.
    pub mutex_groups: usize,
    /// Finite-domain variables the mutex groups give ([`FiniteDomain`](crate::translate::FiniteDomain)).
    pub variables: usize,
    /// Their values together, "none of those" included: Fast Downward's "facts".
    pub values: usize,
}

/// A grounded task and its sizes.
#[derive(Clone, Debug)]
pub struct Grounded {
    /// The task.
    pub task: Task,
    /// Its sizes.
    pub stats: GroundStats,
    /// Whether the goal was found unreachable already while grounding (the task is unsolvable).
    pub goal_unreachable: bool,
}

/// The artificial fact the goal schemas add when the goal is not a plain conjunction.
const GOAL_PREDICATE: &str = "apf-goal-reached";

/// Grounds `problem` of `domain`; derived predicates become the task's axioms.
pub fn ground(domain: &Domain, problem: &Problem) -> Result<Grounded, GroundError> {
    ground_with(domain, problem, &Deadline::none())
}

/// [`ground`] under a time limit, polled in every step; `GroundError::OutOfTime` when it runs
/// out.
pub fn ground_with(
    domain: &Domain,
    problem: &Problem,
    deadline: &Deadline,
) -> Result<Grounded, GroundError> {
    // A few hundred of the innermost steps take microseconds: the limit is seen within
    // milliseconds, and clock reads cost nothing measurable.
    let poll = Poll::new(*deadline, 256);
    poll.tick()?;
    let universe = objects::Universe::new(domain, problem);
    let mut predicates: HashMap<String, u32> = HashMap::default();
    let mut predicate_names = Vec::new();
    for predicate in domain
        .predicates
        .iter()
        .map(|p| p.name.text.as_str())
        .chain([GOAL_PREDICATE])
    {
        predicates.entry(predicate.to_string()).or_insert_with(|| {
            predicate_names.push(predicate.to_string());
            (predicate_names.len() - 1) as u32
        });
    }
    let mut normalizer = normalize::Normalizer::new(&universe, &predicates, &poll);
    let mut schemas = Vec::new();
    for action in &domain.actions {
        schemas.push(normalizer.action(action)?);
    }
    for rule in &domain.derived {
        schemas.push(normalizer.axiom(rule)?);
    }
    schemas.push(normalizer.goal(&problem.goal, predicates[GOAL_PREDICATE])?);
    let mut reachable = reachability::explore(&schemas, &universe, problem, &predicates, &poll)?;
    // Invariant synthesis over the lifted schemas; its instances among the reachable atoms
    // become the task's mutex groups.
    let mut arity = vec![0usize; predicate_names.len()];
    for predicate in &domain.predicates {
        if let Some(&id) = predicates.get(predicate.name.as_str()) {
            arity[id as usize] = predicate.parameters.len();
        }
    }
    let fluent = schemas
        .iter()
        .filter(|schema| !schema.axiom && !schema.artificial)
        .flat_map(|schema| schema.effects.iter().map(|effect| effect.atom.predicate))
        .collect();
    let invariants = crate::translate::invariants::synthesize(&schemas, &arity, &fluent);
    poll.tick()?;
    reachable.groups =
        crate::translate::mutex_groups(&invariants, &reachable.atoms, &reachable.initial);
    let mut grounded = instantiate::build(
        &schemas,
        &universe,
        problem,
        &predicate_names,
        predicates[GOAL_PREDICATE],
        reachable,
        &poll,
    )?;
    deadline.check()?;
    constants::fold(&mut grounded.task);
    if let Err(error) = relevance::prune(&mut grounded.task) {
        return Err(task_error(&grounded.task, error));
    }
    if let Err(error) = crate::translate::negation::compile(&mut grounded.task) {
        return Err(task_error(&grounded.task, error));
    }
    grounded.stats.facts = grounded.task.facts.len();
    grounded.stats.operators = grounded.task.operators.len();
    grounded.stats.axioms = grounded.task.axioms.len();
    grounded.stats.mutex_groups = grounded.task.mutex_groups.len();
    let finite_domain = crate::translate::FiniteDomain::new(&grounded.task);
    grounded.stats.variables = finite_domain.variables.len();
    grounded.stats.values = finite_domain.values();
    Ok(grounded)
}

/// A task-building error in terms of the PDDL the task came from.
fn task_error(task: &Task, error: TaskError) -> GroundError {
    let name = |fact: u32| task.facts.get(fact as usize).cloned().unwrap_or_default();
    match error {
        TaskError::NotStratified { fact } => GroundError::NotStratified(name(fact)),
        TaskError::DerivedEffect { operator, fact } => GroundError::Unsupported(format!(
            "action {operator} changes `{}`, a derived predicate",
            name(fact)
        )),
        other => GroundError::Unsupported(other.to_string()),
    }
}
