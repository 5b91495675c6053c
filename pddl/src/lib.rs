//! # apf-pddl: the PDDL toolkit at the hub of apf
//!
//! Reading and writing PDDL as planners expect it: a pest grammar and parser into a typed,
//! serde-serializable [`ast`] with source spans; a semantic [`check`]er whose diagnostics name the
//! file, line and column and say what was expected; a canonical [printer](mod@print) whose output
//! parses back to the same AST; a grounder, heuristics and search engines ([`planner`] puts them
//! together); and a plan validator independent of them. This crate knows nothing of scenes or
//! images.
//!
//! Data flows one way: text → [`parse()`] → [`check`] → [`ground`] → [`search`], with [`validate`]
//! checking plans against the lifted PDDL.
//!
//! ```
//! use apf_pddl::{check_domain, check_problem, parse_domain, parse_problem, print_problem};
//!
//! let domain = parse_domain(
//!     "(define (domain lights) (:requirements :strips)
//!        (:predicates (on ?l))
//!        (:action switch-on :parameters (?l) :precondition (not (on ?l)) :effect (on ?l)))",
//! ).unwrap();
//! let problem = parse_problem(
//!     "(define (problem one) (:domain lights) (:objects lamp) (:init) (:goal (on lamp)))",
//! ).unwrap();
//!
//! // `not` in a precondition needs :negative-preconditions: a warning, as Fast Downward tolerates.
//! let domain_report = check_domain(&domain);
//! assert!(domain_report.iter().all(|d| !d.is_error()));
//! assert_eq!(domain_report.len(), 1);
//! assert!(check_problem(&domain, &problem).is_empty());
//!
//! // What we print parses back to the same tree.
//! assert_eq!(parse_problem(&print_problem(&problem)).unwrap(), problem);
//! ```

// A diagnostic is the error type and is only built on the cold path; boxing it would make every
// caller's `match` noisier for no measurable gain.
#![allow(clippy::result_large_err)]

pub mod ast;
pub mod check;
pub mod deadline;
pub mod diagnostic;
pub mod ground;
pub mod heuristics;
mod hierarchy;
mod kinds;
pub mod parse;
pub mod plan;
pub mod planner;
pub mod print;
pub mod requirement;
pub mod search;
pub mod task;
pub mod translate;
pub mod validate;

pub use ast::{Domain, PddlFile, Problem};
pub use check::{check_domain, check_problem};
pub use diagnostic::{Diagnostic, DiagnosticKind, Location, Severity, SourceFile};
pub use parse::{parse, parse_domain, parse_problem};
pub use print::{print_domain, print_file, print_problem};
pub use requirement::Requirement;
