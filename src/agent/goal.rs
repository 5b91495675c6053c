//! Goal checks up to identical objects: whether a goal holds in a state, which of its facts fail,
//! and the fewest actions that reach it — each the best over the goal's variants
//! ([`super::identical::variants`]).

use crate::pddl::ast::{Domain, Formula, Problem, Term};
use crate::pddl::plan::{Plan, PlanStep};
use crate::pddl::planner::{solve, Options};
use crate::pddl::search::Outcome;
use crate::pddl::validate::{validate, Verdict};

/// Whether the problem's goal holds in its initial state.
pub fn goal_holds(domain: &Domain, problem: &Problem) -> bool {
    matches!(
        validate(domain, problem, &Plan { steps: Vec::new() }),
        Verdict::Valid { .. }
    )
}

/// Whether one of the goal `variants` holds in the problem's initial state.
pub fn holds_up_to_identical(domain: &Domain, problem: &Problem, variants: &[Formula]) -> bool {
    variants.iter().any(|goal| {
        let mut problem = problem.clone();
        problem.goal = goal.clone();
        goal_holds(domain, &problem)
    })
}

/// The conjuncts of the goal that fail in the problem's initial state, as PDDL text, for the
/// variant that fails fewest (empty when a variant holds).
pub fn failing_facts(domain: &Domain, problem: &Problem, variants: &[Formula]) -> Vec<String> {
    let mut fewest: Option<Vec<String>> = None;
    for goal in variants {
        let conjuncts = match goal {
            Formula::And { formulas, .. } => formulas.clone(),
            other => vec![other.clone()],
        };
        let failing: Vec<String> = conjuncts
            .into_iter()
            .filter(|c| {
                let mut problem = problem.clone();
                problem.goal = c.clone();
                !goal_holds(domain, &problem)
            })
            .map(|c| c.to_string())
            .collect();
        if fewest.as_ref().is_none_or(|f| failing.len() < f.len()) {
            fewest = Some(failing);
        }
    }
    fewest.unwrap_or_default()
}

/// How planning for the goal's variants ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Planned {
    /// The shortest plan over the variants.
    Plan(Vec<PlanStep>),
    /// No variant can be reached: the planner proved it.
    Unreachable,
    /// The planner could not finish (time, memory, an error), for people.
    Failed(String),
}

/// The shortest plan over the goal `variants` from the problem's initial state.
pub fn plan_up_to_identical(domain: &Domain, problem: &Problem, variants: &[Formula]) -> Planned {
    let mut best: Option<Vec<PlanStep>> = None;
    let mut failure = None;
    for goal in variants.iter().filter(|g| declared(g, problem)) {
        let mut problem = problem.clone();
        problem.goal = goal.clone();
        match solve(domain, &problem, &Options::default()) {
            Ok(solution) if solution.outcome == Outcome::Solved => {
                if best
                    .as_ref()
                    .is_none_or(|b| solution.plan.steps.len() < b.len())
                {
                    best = Some(solution.plan.steps);
                }
            }
            Ok(solution) if solution.outcome == Outcome::Unsolvable => {}
            Ok(solution) => {
                failure = Some(format!(
                    "the planner stopped: {}",
                    outcome_text(solution.outcome)
                ))
            }
            Err(error) => failure = Some(format!("cannot plan: {error}")),
        }
        if best.as_ref().is_some_and(|b| b.is_empty()) {
            break;
        }
    }
    match (best, failure) {
        (Some(plan), _) => Planned::Plan(plan),
        (None, Some(failure)) => Planned::Failed(failure),
        (None, None) => Planned::Unreachable,
    }
}

/// Whether every object `goal` names is declared in `problem`: a variant may name an optional
/// object the estimate does not show, and cannot be reached then.
fn declared(goal: &Formula, problem: &Problem) -> bool {
    let all = std::cell::Cell::new(true);
    goal.map_terms(&|t: &Term| {
        if let Term::Constant(name) = t {
            if !problem.objects.iter().any(|o| &o.item == name) {
                all.set(false);
            }
        }
        t.clone()
    });
    all.get()
}

/// The fewest actions that reach one of the goal variants, `None` when none can be reached.
pub fn fewest_actions(domain: &Domain, problem: &Problem, variants: &[Formula]) -> Option<usize> {
    match plan_up_to_identical(domain, problem, variants) {
        Planned::Plan(plan) => Some(plan.len()),
        _ => None,
    }
}

/// A search outcome in words.
pub fn outcome_text(outcome: Outcome) -> &'static str {
    match outcome {
        Outcome::Solved => "a plan was found",
        Outcome::Unsolvable => "no plan exists",
        Outcome::Incomplete => "the search ended without a plan or a proof that none exists",
        Outcome::OutOfTime => "out of time",
        Outcome::OutOfMemory => "out of memory",
    }
}
