//! Validation semantics on hand-made cases with known verdicts: ADL constructs, costs, and the
//! precision of the reasons given.

use apf_pddl::plan::{parse_plan, Cost};
use apf_pddl::validate::{validate, validate_with_trace, Fault, Verdict};
use apf_pddl::{parse_domain, parse_problem, DiagnosticKind};

const LIGHTS: &str = "(define (domain lights)
  (:requirements :adl :derived-predicates :action-costs)
  (:types lamp room)
  (:predicates (on ?l - lamp) (in ?l - lamp ?r - room) (lit ?r - room) (dark ?r - room)
               (broken ?l - lamp) (master-on) (touched ?l - lamp))
  (:functions (total-cost) - number (watts ?l - lamp) - number)
  (:derived (lit ?r - room) (exists (?l - lamp) (and (in ?l ?r) (on ?l))))
  (:derived (dark ?r - room) (not (lit ?r)))
  (:action switch-on
    :parameters (?l - lamp)
    :precondition (and (not (on ?l)) (not (broken ?l)))
    :effect (and (on ?l) (increase (total-cost) (watts ?l))))
  (:action switch-off
    :parameters (?l - lamp)
    :precondition (on ?l)
    :effect (and (not (on ?l)) (increase (total-cost) 1)))
  (:action master
    :parameters ()
    :precondition (forall (?l - lamp) (not (broken ?l)))
    :effect (and (master-on)
                 (forall (?l - lamp) (when (not (on ?l)) (on ?l)))
                 (forall (?l - lamp) (when (on ?l) (touched ?l)))
                 (increase (total-cost) 10)))
  (:action flicker
    :parameters (?l - lamp)
    :precondition (on ?l)
    :effect (and (not (on ?l)) (on ?l) (increase (total-cost) 2))))";

fn problem(init: &str, goal: &str) -> String {
    format!(
        "(define (problem p) (:domain lights) (:objects a b - lamp kitchen hall - room)
           (:init (in a kitchen) (in b hall) (= (watts a) 60) (= (watts b) 40) (= (total-cost) 0) {init})
           (:goal {goal}) (:metric minimize (total-cost)))"
    )
}

fn verdict(init: &str, goal: &str, plan: &str) -> Verdict {
    let domain = parse_domain(LIGHTS).expect("lights parses");
    let problem = parse_problem(&problem(init, goal)).expect("problem parses");
    validate(&domain, &problem, &parse_plan(plan).expect("plan parses"))
}

fn fault(init: &str, goal: &str, plan: &str) -> Fault {
    match verdict(init, goal, plan) {
        Verdict::Invalid(fault) => fault,
        valid => panic!("expected an invalid plan, got {valid}"),
    }
}

#[test]
fn a_plan_with_costs_from_functions_is_valid_with_its_metric() {
    let verdict = verdict(
        "",
        "(and (lit kitchen) (lit hall))",
        "(switch-on a)\n(switch-on b)",
    );
    assert_eq!(
        verdict,
        Verdict::Valid {
            cost: Cost::General(100.0),
            steps: 2
        }
    );
}

#[test]
fn derived_predicates_follow_the_state_through_negation() {
    assert!(verdict(
        "",
        "(and (dark hall) (dark kitchen))",
        "; cost = 0 (general cost)"
    )
    .is_valid());
    assert!(verdict("", "(and (lit kitchen) (dark hall))", "(switch-on a)").is_valid());
    let unmet = fault("", "(dark kitchen)", "(switch-on a)");
    assert_eq!(
        unmet.to_string(),
        "after 1 step the goal is not reached: `(dark kitchen)` is false"
    );
}

#[test]
fn a_conditional_effect_applies_only_when_its_condition_holds_before_the_action() {
    // a is on already: `when (not (on a))` is false for a, true for b. Both end on.
    assert!(verdict("(on a)", "(and (on a) (on b) (master-on))", "(master)").is_valid());
    // Conditions see the state before the action: b was off, so it is not `touched`,
    // though the same action turned it on.
    let unmet = fault("(on a)", "(and (touched a) (touched b))", "(master)");
    assert!(
        matches!(&unmet, Fault::GoalNotReached { unmet, .. } if unmet.len() == 1 && unmet[0].literal == "(touched b)")
    );
}

#[test]
fn a_forall_effect_reaches_every_object_of_its_type() {
    assert!(verdict("", "(forall (?l - lamp) (on ?l))", "(master)").is_valid());
}

#[test]
fn an_exists_precondition_through_a_derived_predicate() {
    assert!(verdict("(on b)", "(not (lit hall))", "(switch-off b)").is_valid());
}

#[test]
fn a_forall_precondition_names_the_binding_that_fails() {
    let failure = fault("(broken b)", "(master-on)", "(master)");
    assert_eq!(
        failure.to_string(),
        "step 1 `(master)`: precondition `(broken b)` is true (for ?l = b)"
    );
}

#[test]
fn a_negative_precondition_failure_names_the_literal_and_its_binding() {
    let failure = fault("", "(on a)", "(switch-on a)\n(switch-on a)");
    assert_eq!(
        failure.to_string(),
        "step 2 `(switch-on a)`: precondition `(on a)` is true"
    );
    assert!(matches!(failure, Fault::PreconditionFalse { step: 2, .. }));
}

#[test]
fn deletes_come_before_adds() {
    // flicker deletes and adds (on ?l): the lamp stays on.
    assert!(verdict("(on a)", "(on a)", "(flicker a)").is_valid());
}

#[test]
fn steps_that_do_not_fit_the_task_are_reported_as_such() {
    assert!(
        matches!(fault("", "(on a)", "(switch-on kitchen)"), Fault::WrongType { ref parameter, .. } if parameter == "?l")
    );
    assert!(
        matches!(fault("", "(on a)", "(switch-on c)"), Fault::UnknownObject { ref object, .. } if object == "c")
    );
    assert!(matches!(
        fault("", "(on a)", "(switch-on a b)"),
        Fault::WrongArity { expected: 1, .. }
    ));
    assert!(matches!(
        fault("", "(on a)", "(explode a)"),
        Fault::UnknownAction { step: 1, .. }
    ));
    assert!(fault("", "(on a)", "(explode a)").is_foreign());
}

#[test]
fn a_missing_function_value_is_reported() {
    let domain = parse_domain(LIGHTS).unwrap();
    let text = problem("", "(on a)").replace("(= (watts a) 60)", "");
    let problem = parse_problem(&text).unwrap();
    let verdict = validate(&domain, &problem, &parse_plan("(switch-on a)").unwrap());
    assert_eq!(
        verdict.to_string(),
        "step 1 `(switch-on a)`: `(watts a)` has no value in `:init`"
    );
}

#[test]
fn unit_cost_tasks_count_steps() {
    let domain = parse_domain(
        "(define (domain d) (:predicates (p) (q)) (:action a :effect (p)) (:action b :precondition (p) :effect (q)))",
    )
    .unwrap();
    let problem = parse_problem("(define (problem x) (:domain d) (:init) (:goal (q)))").unwrap();
    let verdict = validate(
        &domain,
        &problem,
        &parse_plan("(a)\n(b)\n; cost = 2 (unit cost)").unwrap(),
    );
    assert_eq!(
        verdict,
        Verdict::Valid {
            cost: Cost::Unit(2),
            steps: 2
        }
    );
}

#[test]
fn unstratified_axioms_are_refused() {
    let domain = parse_domain(
        "(define (domain d) (:requirements :derived-predicates :negative-preconditions)
           (:predicates (p) (q)) (:derived (p) (not (q))) (:derived (q) (not (p))))",
    )
    .unwrap();
    let problem = parse_problem("(define (problem x) (:domain d) (:init) (:goal (p)))").unwrap();
    assert_eq!(
        validate(&domain, &problem, &parse_plan("; cost = 0").unwrap()),
        Verdict::Invalid(Fault::UnstratifiedAxioms)
    );
}

#[test]
fn the_trace_lists_what_each_step_changed() {
    let domain = parse_domain(LIGHTS).unwrap();
    let problem = parse_problem(&problem("", "(on a)")).unwrap();
    let (verdict, trace) =
        validate_with_trace(&domain, &problem, &parse_plan("(switch-on a)").unwrap());
    assert!(verdict.is_valid());
    assert_eq!(trace[0].added, ["(on a)"]);
    assert!(trace[0].deleted.is_empty());
    assert_eq!(trace[0].cost, 60.0);
}

#[test]
fn plans_with_timestamps_durations_and_comments_parse() {
    let plan = parse_plan("; a temporal planner's output\n0.000: (switch-on a) [1.000]\n1.001: (SWITCH-ON B)  ; shouting\n").unwrap();
    assert_eq!(plan.steps.len(), 2);
    assert_eq!(plan.steps[0].time, Some(0.0));
    assert_eq!(plan.steps[0].duration, Some(1.0));
    assert_eq!(plan.steps[1].to_string(), "(switch-on b)");
}

#[test]
fn bad_plans_are_located_errors() {
    // Nothing but whitespace and comments is the empty plan, as IPC and VAL read it.
    assert!(parse_plan("").unwrap().steps.is_empty());
    assert!(parse_plan(" \n\t").unwrap().steps.is_empty());
    assert!(parse_plan("; cost = 0 (unit cost)\n")
        .unwrap()
        .steps
        .is_empty());
    for garbage in [
        "(switch-on a",
        "switch-on a",
        "(switch-on a))",
        "((a))",
        "\u{0}\u{1}binary",
        "(a) 17 (b)",
    ] {
        let error = parse_plan(garbage).unwrap_err();
        assert!(
            matches!(error.kind, DiagnosticKind::Syntax { .. }),
            "{garbage:?}: {error}"
        );
        assert!(error.span.start <= garbage.len());
    }
}

#[test]
fn numeric_fluents_accumulate_and_the_metric_sees_them() {
    let domain = parse_domain(
        "(define (domain meter) (:requirements :numeric-fluents :action-costs)
           (:predicates (done)) (:functions (total-cost) (energy) - number)
           (:action work :effect (and (done) (increase (energy) 3) (increase (total-cost) 1))))",
    )
    .unwrap();
    let problem = |init: &str| {
        parse_problem(&format!(
            "(define (problem p) (:domain meter) (:init {init}) (:goal (done))
               (:metric minimize (+ (total-cost) (* 2 (energy)))))"
        ))
        .unwrap()
    };
    let plan = parse_plan("(work)\n(work)").unwrap();
    assert_eq!(
        validate(&domain, &problem("(= (energy) 0)"), &plan),
        Verdict::Valid {
            cost: Cost::General(14.0),
            steps: 2
        }
    );
    assert_eq!(
        validate(&domain, &problem(""), &plan).to_string(),
        "step 1 `(work)`: `(energy)` has no value in `:init`"
    );
}
