//! The structural pre-pass every parse starts with.
//!
//! It pairs parentheses, so an unclosed `(` is reported where it opens rather than at the end of
//! the file, and bounds the nesting depth, so a formula nested 100,000 deep is an error and not a
//! stack overflow in the recursive parsers after it.

use super::MAX_NESTING;
use crate::ast::Span;
use crate::diagnostic::{Diagnostic, DiagnosticKind};

type Result<T> = std::result::Result<T, Diagnostic>;

/// Pairs parentheses and bounds their depth, skipping comments.
pub(super) fn scan_structure(text: &str) -> Result<()> {
    let bytes = text.as_bytes();
    let mut open: Vec<usize> = Vec::new();
    let mut saw_content = false;
    let mut index = 0;
    while index < bytes.len() {
        match bytes[index] {
            b';' => {
                while index < bytes.len() && bytes[index] != b'\n' {
                    index += 1;
                }
                continue;
            }
            b'(' => {
                open.push(index);
                if open.len() > MAX_NESTING {
                    return Err(Diagnostic::error(
                        DiagnosticKind::TooDeep { limit: MAX_NESTING },
                        Span::new(index, index + 1),
                        format!("this `(` is at depth {}", open.len()),
                    )
                    .with_help("PDDL this deep is almost certainly generated wrongly"));
                }
            }
            b')' => {
                if open.pop().is_none() {
                    return Err(Diagnostic::error(
                        DiagnosticKind::UnmatchedParenthesis,
                        Span::new(index, index + 1),
                        "this `)` has no matching `(`",
                    ));
                }
            }
            b':' if index == 0
                || bytes[index - 1] == b'('
                || bytes[index - 1].is_ascii_whitespace() =>
            {
                let keyword_end = bytes[index + 1..]
                    .iter()
                    .position(|b| !(b.is_ascii_alphanumeric() || *b == b'-' || *b == b'_'))
                    .map_or(bytes.len(), |length| index + 1 + length);
                check_keyword_depth(text, index, keyword_end, &open)?;
            }
            byte if !byte.is_ascii_whitespace() => {}
            _ => {
                index += 1;
                continue;
            }
        }
        saw_content = true;
        index += 1;
    }
    if let Some(&innermost) = open.last() {
        let mut diagnostic = Diagnostic::error(
            DiagnosticKind::UnclosedParenthesis,
            Span::new(innermost, innermost + 1),
            "this `(` is never closed",
        );
        if open.len() > 1 {
            diagnostic = diagnostic.with_help(format!(
                "{} parentheses are still open at the end of the file; a `)` is missing inside this one or before",
                open.len()
            ));
        }
        return Err(diagnostic);
    }
    if !saw_content {
        return Err(Diagnostic::error(
            DiagnosticKind::Empty,
            Span::new(text.len(), text.len()),
            "expected `(define (domain ...))` or `(define (problem ...))`",
        ));
    }
    Ok(())
}

/// A section keyword sits at a fixed depth: `(:action` opens depth 2 inside `(define`, and
/// `:parameters`/`:precondition`/`:effect` sit at depth 2 inside the action. Found deeper, the
/// parenthesis opened at that depth was never closed; naming it beats "unclosed `(define`".
fn check_keyword_depth(text: &str, start: usize, end: usize, open: &[usize]) -> Result<()> {
    const SECTIONS: &[&str] = &[
        "requirements",
        "types",
        "constants",
        "predicates",
        "functions",
        "derived",
        "action",
        "domain",
        "objects",
        "init",
        "goal",
        "metric",
    ];
    const ACTION_PARTS: &[&str] = &["parameters", "precondition", "effect"];
    let keyword = text[start + 1..end].to_ascii_lowercase();
    let opens_section = start > 0 && text.as_bytes()[start - 1] == b'(';
    // Depth counted without the section's own parenthesis.
    let depth = open.len() - usize::from(opens_section);
    let expected = if opens_section && SECTIONS.contains(&keyword.as_str()) {
        1
    } else if !opens_section && ACTION_PARTS.contains(&keyword.as_str()) {
        2
    } else {
        return Ok(());
    };
    if depth <= expected {
        return Ok(());
    }
    let culprit = open[expected];
    Err(Diagnostic::error(
        DiagnosticKind::UnclosedParenthesis,
        Span::new(culprit, culprit + 1),
        format!("this `(` is not closed before `:{keyword}`"),
    )
    .with_related(
        Span::new(start, end),
        format!("`:{keyword}` cannot appear inside it"),
    ))
}
