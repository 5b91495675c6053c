//! Parsing PDDL text into the [`ast`](crate::ast).
//!
//! First a fast path (`fast.rs`): a tokenizer and a recursive-descent parser that accept the
//! whitespace-separated PDDL real files are written in, and decline everything else. What they
//! decline goes through a structural pre-pass (`structure.rs`) that pairs parentheses and bounds
//! their depth, then the pest grammar in `grammar.pest` (`pest_tree.rs`): it is the reference for
//! the language and the source of every syntax diagnostic. Both produce the same AST, spans
//! included; `pddl/tests/fast_path.rs` holds them to it on every benchmark file and thousands of
//! mutants. The fast path exists for speed alone: pest's per-token overhead keeps it near
//! 45 MB/s on problem files, where the fast path reaches several times that.

mod fast;
mod pest_tree;
mod structure;

pub(crate) use pest_tree::plan;

use crate::ast::*;
use crate::diagnostic::{Diagnostic, DiagnosticKind};

type Result<T> = std::result::Result<T, Diagnostic>;

/// The deepest parenthesis nesting the parser accepts; real domains stay below 30. The limit keeps
/// the recursive descent (and the checker and printer after it) within a thread's stack.
pub const MAX_NESTING: usize = 256;

/// Parses a domain or a problem, whichever the text holds.
///
/// ```
/// use apf_pddl::{parse, PddlFile};
/// let file = parse("(define (problem p) (:domain d) (:init (at a)) (:goal (at b)))").unwrap();
/// assert!(matches!(file, PddlFile::Problem(_)));
/// ```
pub fn parse(text: &str) -> Result<PddlFile> {
    if let Some(file) = fast::parse(text) {
        return Ok(file);
    }
    structure::scan_structure(text)?;
    // pest's recursive descent needs about 8 KiB of stack per nesting level in debug builds;
    // on a small thread stack, run it on a fresh segment rather than overflow.
    stacker::maybe_grow(PARSER_STACK_RED_ZONE, PARSER_STACK, || {
        pest_tree::parse(text)
    })
}

/// Stack the parser wants left before it starts; less, and it runs on a new segment.
const PARSER_STACK_RED_ZONE: usize = 4 << 20;
/// Size of that segment.
const PARSER_STACK: usize = 16 << 20;

/// Parses a domain; a problem is an error.
///
/// ```
/// let domain = apf_pddl::parse_domain("(define (domain d) (:predicates (p ?x)))").unwrap();
/// assert_eq!(domain.predicates[0].name.as_str(), "p");
/// ```
pub fn parse_domain(text: &str) -> Result<Domain> {
    match parse(text)? {
        PddlFile::Domain(domain) => Ok(domain),
        PddlFile::Problem(problem) => Err(wrong_kind("domain", "problem", problem.span)),
    }
}

/// Parses a problem; a domain is an error.
pub fn parse_problem(text: &str) -> Result<Problem> {
    match parse(text)? {
        PddlFile::Problem(problem) => Ok(problem),
        PddlFile::Domain(domain) => Err(wrong_kind("problem", "domain", domain.span)),
    }
}

fn wrong_kind(expected: &str, found: &str, span: Span) -> Diagnostic {
    let head = Span::new(span.start, span.start + 1);
    Diagnostic::error(
        DiagnosticKind::WrongFileKind {
            expected: expected.into(),
            found: found.into(),
        },
        head,
        format!("this defines a {found}"),
    )
}

/// The value of a number token; one that overflows to infinity is an error.
fn number_value(text: &str, span: Span) -> Result<f64> {
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(Diagnostic::error(
            DiagnosticKind::NumberOutOfRange(text.to_string()),
            span,
            "expected a finite number",
        )),
    }
}

/// Parses with the pest grammar only, skipping the fast path: for tests that hold the two to the
/// same result, and for benchmarks.
#[doc(hidden)]
pub fn parse_with_grammar(text: &str) -> Result<PddlFile> {
    structure::scan_structure(text)?;
    stacker::maybe_grow(PARSER_STACK_RED_ZONE, PARSER_STACK, || {
        pest_tree::parse(text)
    })
}
