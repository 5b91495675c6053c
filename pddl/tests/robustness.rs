//! Bad input never panics and always locates the fault.
//!
//! Thousands of truncated, byte-mutated and token-shuffled versions of real benchmark files go
//! through parse and check; each must come back as a value (an AST or a diagnostic), and every
//! diagnostic must point inside the text. Named cases cover the classic ways files go wrong.

mod common;

use apf_pddl::{
    check_domain, check_problem, parse, parse_domain, DiagnosticKind, PddlFile, SourceFile,
};

/// Parses and checks `text`; asserts every diagnostic lies within the text. Returns whether an
/// error was reported.
fn assert_located(text: &str, domain: Option<&apf_pddl::Domain>) -> bool {
    let source = SourceFile::new("mutant.pddl", text);
    let diagnostics = match parse(text) {
        Err(diagnostic) => vec![diagnostic],
        Ok(PddlFile::Domain(domain)) => check_domain(&domain),
        Ok(PddlFile::Problem(problem)) => match domain {
            Some(domain) => check_problem(domain, &problem),
            None => Vec::new(),
        },
    };
    for diagnostic in &diagnostics {
        assert!(
            diagnostic.span.start <= diagnostic.span.end && diagnostic.span.end <= text.len(),
            "diagnostic {diagnostic} has span {:?} outside a text of {} bytes",
            diagnostic.span,
            text.len()
        );
        let location = source.location(diagnostic.span.start);
        assert!(location.line >= 1 && location.column >= 1);
        assert!(
            !diagnostic.label.is_empty(),
            "{diagnostic} says nothing at its caret"
        );
    }
    diagnostics.iter().any(|d| d.is_error())
}

#[test]
fn truncated_files_are_errors_with_locations() {
    let Some(corpus) = common::corpus() else {
        return;
    };
    let mut rng = common::rng();
    let mut cases = 0;
    for (text, domain) in &corpus {
        for (cut, prefix) in common::truncations(text, &mut rng, 25) {
            let errored = assert_located(&prefix, domain.as_ref());
            // A cut that drops a `)` (outside comments) must be rejected; one that drops only
            // trailing whitespace or comments leaves a whole file.
            let drops_structure = common::without_comments(text)[cut..].contains(&b')');
            assert!(
                errored || !drops_structure,
                "a file truncated at byte {cut} was accepted"
            );
            cases += 1;
        }
    }
    println!("{cases} truncated files, each an error with a location");
    assert!(cases > 1000);
}

#[test]
fn byte_mutations_never_panic_and_errors_are_located() {
    let Some(corpus) = common::corpus() else {
        return;
    };
    let mut rng = common::rng();
    let (mut cases, mut errors) = (0, 0);
    for (text, domain) in &corpus {
        for mutant in common::byte_mutations(text, &mut rng, 25) {
            errors += usize::from(assert_located(&mutant, domain.as_ref()));
            cases += 1;
        }
    }
    println!("{cases} byte-mutated files, {errors} rejected with a located error, none panicked");
    assert!(cases > 1000 && errors > cases / 3);
}

#[test]
fn token_shuffles_never_panic_and_errors_are_located() {
    let Some(corpus) = common::corpus() else {
        return;
    };
    let mut rng = common::rng();
    let (mut cases, mut errors) = (0, 0);
    for (text, domain) in &corpus {
        for mutant in common::token_shuffles(text, &mut rng, 25) {
            errors += usize::from(assert_located(&mutant, domain.as_ref()));
            cases += 1;
        }
    }
    println!("{cases} token-shuffled files, {errors} rejected with a located error, none panicked");
    assert!(cases > 1000 && errors > cases / 4);
}

fn kind_of(text: &str) -> DiagnosticKind {
    parse(text).expect_err("this input must be rejected").kind
}

#[test]
fn unbalanced_parentheses_point_at_the_culprit() {
    let unclosed =
        "(define (domain d)\n  (:predicates (p ?x)\n  (:action a :parameters (?x) :effect (p ?x)))";
    let error = parse(unclosed).unwrap_err();
    assert_eq!(error.kind, DiagnosticKind::UnclosedParenthesis);
    // The `(:predicates` paren is the one never closed before `(:action`.
    assert_eq!(
        &unclosed[error.span.start..],
        &unclosed[unclosed.find("(:predicates").unwrap()..]
    );
    let extra = "(define (domain d) (:predicates (p ?x))))";
    let error = parse(extra).unwrap_err();
    assert_eq!(error.kind, DiagnosticKind::UnmatchedParenthesis);
    assert_eq!(error.span.start, extra.len() - 1);
}

#[test]
fn unknown_requirement_is_an_error_with_a_suggestion() {
    let domain = parse_domain("(define (domain d) (:requirements :strips :typeing))").unwrap();
    let diagnostics = check_domain(&domain);
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::UnknownRequirement("typeing".into())
    );
    assert_eq!(
        diagnostics[0].help.as_deref(),
        Some("did you mean `:typing`?")
    );
}

#[test]
fn empty_and_comment_only_files_are_errors() {
    assert_eq!(kind_of(""), DiagnosticKind::Empty);
    assert_eq!(kind_of("  \n; only a comment\n\t"), DiagnosticKind::Empty);
}

#[test]
fn non_utf8_bytes_are_located() {
    let mut bytes = b"(define (domain d)\n  (:predicates (p".to_vec();
    let bad = bytes.len();
    bytes.extend([0xff, 0xfe]);
    bytes.extend(b" ?x)))");
    let (source, diagnostic) = SourceFile::from_bytes("latin1.pddl", bytes).unwrap_err();
    assert_eq!(diagnostic.kind, DiagnosticKind::InvalidUtf8);
    assert_eq!(diagnostic.span.start, bad);
    let location = source.location(diagnostic.span.start);
    assert_eq!((location.line, location.column), (2, 18));
}

#[test]
fn a_fifty_megabyte_problem_parses() {
    let mut text = String::from("(define (problem big) (:domain d) (:objects");
    let objects = 200_000;
    for i in 0..objects {
        text.push_str(&format!(" o{i}"));
    }
    text.push_str(")\n(:init\n");
    let mut facts = 0;
    while text.len() < 50 * 1024 * 1024 {
        text.push_str(&format!(
            "  (link o{} o{})  ; a comment to pad\n",
            facts % objects,
            (facts * 7) % objects
        ));
        facts += 1;
    }
    text.push_str(")\n(:goal (link o1 o2)))");
    let domain = parse_domain("(define (domain d) (:predicates (link ?a ?b)))").unwrap();
    let Ok(PddlFile::Problem(problem)) = parse(&text) else {
        panic!("the 50 MB problem must parse");
    };
    assert_eq!(problem.init.len(), facts);
    assert!(check_problem(&domain, &problem).is_empty());
    // Garbage of the same size is an error, not a hang or a crash.
    let garbage = "x".repeat(50 * 1024 * 1024);
    assert!(matches!(kind_of(&garbage), DiagnosticKind::Syntax { .. }));
}

#[test]
fn formulas_nested_100000_deep_are_a_clear_error() {
    let depth = 100_000;
    let goal = format!("{}(p){}", "(not ".repeat(depth), ")".repeat(depth));
    let text = format!("(define (problem deep) (:domain d) (:init) (:goal {goal}))");
    let error = parse(&text).unwrap_err();
    assert_eq!(
        error.kind,
        DiagnosticKind::TooDeep {
            limit: apf_pddl::parse::MAX_NESTING
        }
    );
    // The deepest accepted nesting parses, checks, prints and drops on a test thread's stack.
    let depth = apf_pddl::parse::MAX_NESTING - 3;
    let goal = format!("{}(p){}", "(not ".repeat(depth), ")".repeat(depth));
    let text = format!("(define (problem deep) (:domain d) (:init) (:goal {goal}))");
    let Ok(PddlFile::Problem(problem)) = parse(&text) else {
        panic!("nesting within the limit must parse")
    };
    let domain =
        parse_domain("(define (domain d) (:requirements :adl) (:predicates (p)))").unwrap();
    assert!(check_problem(&domain, &problem).is_empty());
    let printed = apf_pddl::print_problem(&problem);
    assert_eq!(apf_pddl::parse_problem(&printed).unwrap(), problem);
}

#[test]
fn a_problem_for_another_domain_is_reported() {
    let domain = parse_domain("(define (domain blocks) (:predicates (p)))").unwrap();
    let text = "(define (problem x) (:domain logistics) (:init) (:goal (p)))";
    let Ok(PddlFile::Problem(problem)) = parse(text) else {
        panic!()
    };
    let diagnostics = check_problem(&domain, &problem);
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(
        diagnostics[0].kind,
        DiagnosticKind::DomainMismatch {
            expected: "blocks".into(),
            found: "logistics".into()
        }
    );
    assert_eq!(
        &text[diagnostics[0].span.start..diagnostics[0].span.end],
        "logistics"
    );
}
