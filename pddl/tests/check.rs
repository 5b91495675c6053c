//! Each semantic check fires on the mistake it is for, at the right place, with the right severity.

use apf_pddl::{
    check_domain, check_problem, parse_domain, parse_problem, Diagnostic, DiagnosticKind, Severity,
};

const BLOCKS: &str = "(define (domain blocks)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types block - object table)
  (:constants t0 - table)
  (:predicates (on ?x - block ?y - object) (clear ?x - object) (holding ?x - block))
  (:action stack
    :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y) (not (= ?x ?y)))
    :effect (and (on ?x ?y) (not (holding ?x)) (not (clear ?y))))
  (:action put-on-table
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (on ?x t0) (not (holding ?x)))))";

/// The text each diagnostic points at.
fn pointed<'t>(text: &'t str, diagnostics: &[Diagnostic]) -> Vec<&'t str> {
    diagnostics
        .iter()
        .map(|d| &text[d.span.start..d.span.end])
        .collect()
}

fn domain_diagnostics(text: &str) -> Vec<Diagnostic> {
    check_domain(&parse_domain(text).expect("the test domain parses"))
}

fn problem_diagnostics(text: &str) -> Vec<Diagnostic> {
    let domain = parse_domain(BLOCKS).expect("blocks parses");
    check_problem(
        &domain,
        &parse_problem(text).expect("the test problem parses"),
    )
}

#[test]
fn a_correct_domain_and_problem_check_clean() {
    assert_eq!(domain_diagnostics(BLOCKS), vec![]);
    let problem = "(define (problem p) (:domain blocks) (:objects a b - block)
        (:init (clear a) (on a b) (on b t0)) (:goal (and (on b a) (not (clear b)))))";
    assert_eq!(problem_diagnostics(problem), vec![]);
}

#[test]
fn undeclared_predicate_with_suggestion() {
    let text = BLOCKS.replace("(clear ?y) (not", "(claer ?y) (not");
    let diagnostics = domain_diagnostics(&text);
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::UndeclaredPredicate("claer".into())
    );
    assert_eq!(pointed(&text, &diagnostics), ["claer"]);
    assert_eq!(
        diagnostics[0].help.as_deref(),
        Some("did you mean `clear`?")
    );
}

#[test]
fn wrong_arity() {
    let text = BLOCKS.replace("(on ?x t0)", "(on ?x)");
    let diagnostics = domain_diagnostics(&text);
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::WrongArity {
            name: "on".into(),
            expected: 2,
            found: 1
        }
    );
    assert_eq!(pointed(&text, &diagnostics), ["(on ?x)"]);
}

#[test]
fn free_variable_in_an_effect() {
    let text = BLOCKS.replace("(not (holding ?x)))))", "(not (holding ?z)))))");
    let diagnostics = domain_diagnostics(&text);
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::FreeVariable("z".into())
    );
    assert_eq!(pointed(&text, &diagnostics), ["?z"]);
}

#[test]
fn undeclared_type_and_constant() {
    let text = BLOCKS
        .replace("(?x - block)", "(?x - blok)")
        .replace("(on ?x t0)", "(on ?x t1)");
    let diagnostics = domain_diagnostics(&text);
    let kinds: Vec<_> = diagnostics.iter().map(|d| d.kind.clone()).collect();
    assert_eq!(
        kinds,
        [
            DiagnosticKind::UndeclaredType("blok".into()),
            DiagnosticKind::UndeclaredObject {
                what: "constant".into(),
                name: "t1".into()
            },
        ]
    );
    assert_eq!(pointed(&text, &diagnostics), ["blok", "t1"]);
}

#[test]
fn constant_of_the_wrong_type() {
    // `holding` takes a block; t0 is a table.
    let text = BLOCKS.replace("(not (holding ?x)))))", "(not (holding t0)))))");
    let diagnostics = domain_diagnostics(&text);
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::WrongType {
            argument: "t0".into(),
            expected: "block".into(),
            found: "table".into()
        }
    );
}

#[test]
fn variable_of_a_disjoint_type_is_an_error_but_a_supertype_is_not() {
    let disjoint = BLOCKS.replace(
        "(:action put-on-table\n    :parameters (?x - block)",
        "(:action put-on-table\n    :parameters (?x - table)",
    );
    let diagnostics = domain_diagnostics(&disjoint);
    assert!(
        matches!(&diagnostics[0].kind, DiagnosticKind::WrongType { argument, .. } if argument == "?x")
    );
    // A variable of type object may denote a block: fine for `holding ?x - block`.
    let supertype = BLOCKS.replace(
        "(:action put-on-table\n    :parameters (?x - block)",
        "(:action put-on-table\n    :parameters (?x - object)",
    );
    assert_eq!(domain_diagnostics(&supertype), vec![]);
}

#[test]
fn duplicate_definitions() {
    let text = BLOCKS
        .replace("(holding ?x - block))", "(holding ?x - block) (clear ?y))")
        .replace("(:action put-on-table", "(:action stack");
    let diagnostics = domain_diagnostics(&text);
    let kinds: Vec<_> = diagnostics.iter().map(|d| d.kind.to_string()).collect();
    assert_eq!(
        kinds,
        ["duplicate predicate `clear`", "duplicate action `stack`"]
    );
    assert!(diagnostics
        .iter()
        .all(|d| d.related.len() == 1 && d.is_error()));
}

#[test]
fn duplicate_action_parameter_is_an_error() {
    let text = BLOCKS.replace("(?x - block ?y - block)", "(?x - block ?x - block)");
    let diagnostics = domain_diagnostics(&text);
    assert_eq!(diagnostics[0].kind.to_string(), "duplicate variable `?x`");
    assert_eq!(diagnostics[0].severity, Severity::Error);
}

#[test]
fn missing_requirements_are_warnings_once_per_requirement() {
    let text = BLOCKS.replace(":negative-preconditions :equality", "");
    let diagnostics = domain_diagnostics(&text);
    let kinds: Vec<_> = diagnostics
        .iter()
        .map(|d| (d.severity, d.kind.to_string()))
        .collect();
    assert_eq!(
        kinds,
        [
            (
                Severity::Warning,
                "a negative condition `not` used without requirement `:negative-preconditions`"
                    .into()
            ),
            (
                Severity::Warning,
                "an equality `=` used without requirement `:equality`".into()
            ),
        ]
    );
}

#[test]
fn adl_implies_its_parts() {
    let text = BLOCKS.replace(":strips :typing :negative-preconditions :equality", ":adl");
    assert_eq!(domain_diagnostics(&text), vec![]);
}

#[test]
fn conditional_effects_and_quantifiers_need_requirements() {
    let text = "(define (domain d) (:requirements :strips)
        (:predicates (p ?x) (q ?x))
        (:action a :parameters ()
          :precondition (exists (?x) (or (p ?x) (q ?x)))
          :effect (forall (?x) (when (p ?x) (q ?x)))))";
    let kinds: Vec<String> = domain_diagnostics(text)
        .iter()
        .map(|d| d.kind.to_string())
        .collect();
    assert_eq!(
        kinds,
        [
            "an existential `exists` used without requirement `:existential-preconditions`",
            "a disjunction `or` used without requirement `:disjunctive-preconditions`",
            // Once per missing requirement: the `when` inside needs the same one.
            "a universal `forall` effect used without requirement `:conditional-effects`",
        ]
    );
}

#[test]
fn unsupported_and_unknown_requirements() {
    let diagnostics =
        domain_diagnostics("(define (domain d) (:requirements :durative-actions :magic))");
    assert_eq!(diagnostics[0].severity, Severity::Warning);
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::UnsupportedRequirement("durative-actions".into())
    );
    assert_eq!(diagnostics[1].severity, Severity::Error);
    assert_eq!(
        diagnostics[1].kind,
        DiagnosticKind::UnknownRequirement("magic".into())
    );
}

#[test]
fn type_cycles_are_errors() {
    let diagnostics =
        domain_diagnostics("(define (domain d) (:requirements :typing) (:types a - b b - a))");
    assert!(diagnostics
        .iter()
        .any(|d| d.kind == DiagnosticKind::TypeCycle("a".into())));
}

#[test]
fn derived_predicates_are_checked() {
    let base = "(define (domain d) (:requirements :derived-predicates :typing)
        (:types t) (:predicates (p ?x - t) (reach ?x - t))
        (:derived (reach ?x - t) (p ?x))
        (:action a :parameters (?x - t) :effect (p ?x)))";
    assert_eq!(domain_diagnostics(base), vec![]);
    let undeclared = base.replace("(:derived (reach", "(:derived (rech");
    assert_eq!(
        domain_diagnostics(&undeclared)[0].kind,
        DiagnosticKind::UndeclaredPredicate("rech".into())
    );
    let set_by_action = base.replace(":effect (p ?x)", ":effect (reach ?x)");
    assert_eq!(
        domain_diagnostics(&set_by_action)[0].kind,
        DiagnosticKind::DerivedInEffect("reach".into())
    );
}

#[test]
fn action_costs_need_a_declared_function() {
    let text = BLOCKS.replace(
        ":effect (and (on ?x t0)",
        ":effect (and (increase (total-cost) 1) (on ?x t0)",
    );
    let kinds: Vec<String> = domain_diagnostics(&text)
        .iter()
        .map(|d| d.kind.to_string())
        .collect();
    assert_eq!(
        kinds,
        [
            "an action cost used without requirement `:action-costs`",
            "undeclared function `total-cost`"
        ]
    );
}

#[test]
fn problem_faults() {
    let problem = "(define (problem p) (:domain blocks) (:objects a b - block a - table)
        (:init (clear c) (on t0 a) (holding a b) (=(total-cost) 0)) (:goal (on ?x a)))";
    let diagnostics = problem_diagnostics(problem);
    let kinds: Vec<String> = diagnostics.iter().map(|d| d.kind.to_string()).collect();
    assert_eq!(
        kinds,
        [
            "duplicate object `a`",
            "undeclared object or constant `c`",
            "`t0` of type `table` is not a `block`",
            "`holding` takes 1 argument, found 2",
            "undeclared function `total-cost`",
            "free variable `?x`",
        ]
    );
    assert_eq!(pointed(problem, &diagnostics)[2], "t0");
}

#[test]
fn problem_for_another_domain() {
    let diagnostics =
        problem_diagnostics("(define (problem p) (:domain bloks) (:init) (:goal (and)))");
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::DomainMismatch {
            expected: "blocks".into(),
            found: "bloks".into()
        }
    );
}

#[test]
fn names_are_case_insensitive() {
    let shouted = BLOCKS.to_uppercase();
    assert_eq!(domain_diagnostics(&shouted), vec![]);
    assert_eq!(
        parse_domain(&shouted).unwrap(),
        parse_domain(BLOCKS).unwrap()
    );
}
