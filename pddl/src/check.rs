//! Semantic checks.
use crate::ast::*;
use crate::diagnostic::Diagnostic;
/// Checks a domain.
pub fn check_domain(_domain: &Domain) -> Vec<Diagnostic> {
    Vec::new()
}
/// Checks a problem.
pub fn check_problem(_domain: &Domain, _problem: &Problem) -> Vec<Diagnostic> {
    Vec::new()
}
