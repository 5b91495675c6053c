//! Compatibility with what Fast Downward accepts: a type declared twice with different
//! parents, as IPC 2006 storage declares `area` (`area - object`, then `area crate - surface`).

use apf_pddl::planner::{solve, Options};
use apf_pddl::search::Outcome;
use apf_pddl::{check_domain, check_problem, parse_domain, parse_problem, Severity};

/// Storage's type hierarchy with one action over surfaces.
const STORAGE_TYPES: &str = "(define (domain storage-types)
  (:requirements :typing)
  (:types hoist surface place area - object
          container depot - place
          storearea transitarea - area
          area crate - surface)
  (:predicates (free ?s - surface) (in ?c - crate ?s - surface) (holding ?h - hoist ?c - crate))
  (:action drop :parameters (?h - hoist ?c - crate ?s - surface)
    :precondition (and (holding ?h ?c) (free ?s))
    :effect (and (in ?c ?s) (not (free ?s)) (not (holding ?h ?c)))))";

const STORE_ONE: &str = "(define (problem store-one) (:domain storage-types)
  (:objects h - hoist c - crate a1 - storearea)
  (:init (holding h c) (free a1))
  (:goal (in c a1)))";

#[test]
fn a_type_declared_twice_is_a_warning_and_a_subtype_of_both_parents() {
    let domain = parse_domain(STORAGE_TYPES).expect("parses");
    let report = check_domain(&domain);
    assert_eq!(report.len(), 1, "{report:?}");
    assert_eq!(report[0].severity, Severity::Warning);
    let message = report[0].to_string();
    assert!(message.contains("duplicate type `area`"), "{message}");
    let parents = &domain.type_parents()["area"];
    assert!(parents.contains(&"object") && parents.contains(&"surface"));
    let problem = parse_problem(STORE_ONE).expect("parses");
    assert!(check_problem(&domain, &problem)
        .iter()
        .all(|d| !d.is_error()));
    // A store area is an area and so a surface: `drop` applies to it.
    let solution = solve(&domain, &problem, &Options::default()).expect("grounds");
    assert_eq!(solution.outcome, Outcome::Solved);
    assert_eq!(solution.plan.steps.len(), 1);
}
