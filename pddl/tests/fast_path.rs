//! The fast path and the pest grammar agree: on every input, `parse` (fast path first) and
//! `parse_with_grammar` (the grammar alone) return the same AST with the same spans, or both fail.
//!
//! Spans do not take part in AST equality, so the trees are compared as JSON, spans included.

mod common;

use apf_pddl::parse::parse_with_grammar;
use apf_pddl::{parse, print_file};

/// Asserts both parsers give the same outcome; returns whether the text parsed.
fn assert_agree(text: &str) -> bool {
    let fast = parse(text).map(|file| serde_json::to_string(&file).expect("AST serializes"));
    let grammar =
        parse_with_grammar(text).map(|file| serde_json::to_string(&file).expect("AST serializes"));
    match (&fast, &grammar) {
        (Ok(a), Ok(b)) => assert_eq!(a, b, "the two parsers build different trees for:\n{text}"),
        (Err(_), Err(_)) => {}
        _ => panic!(
            "one parser accepts what the other rejects (fast: {}, grammar: {}):\n{text}",
            fast.is_ok(),
            grammar.is_ok()
        ),
    }
    fast.is_ok()
}

#[test]
fn both_parsers_build_the_same_tree_for_every_benchmark_file() {
    let Some(dir) = common::benchmarks_dir() else {
        return;
    };
    let files = common::pddl_files(&dir);
    for path in &files {
        let text = std::fs::read_to_string(path).expect("benchmark is readable");
        assert!(assert_agree(&text), "{} must parse", path.display());
        // The canonical print too: other spacing, the same language.
        let printed = print_file(&parse(&text).expect("parses"));
        assert!(assert_agree(&printed));
    }
    println!(
        "{} benchmark files: both parsers agree, spans included",
        files.len()
    );
}

#[test]
fn both_parsers_agree_on_mutants() {
    let Some(corpus) = common::corpus() else {
        return;
    };
    let mut rng = common::rng();
    let (mut cases, mut accepted) = (0, 0);
    for (text, _) in &corpus {
        let mutants = common::byte_mutations(text, &mut rng, 20)
            .into_iter()
            .chain(common::token_shuffles(text, &mut rng, 20))
            .chain(
                common::truncations(text, &mut rng, 5)
                    .into_iter()
                    .map(|(_, prefix)| prefix),
            );
        for mutant in mutants {
            accepted += usize::from(assert_agree(&mutant));
            cases += 1;
        }
    }
    println!("{cases} mutants ({accepted} still valid PDDL): both parsers agree on every one");
    assert!(cases > 2000);
}

#[test]
fn both_parsers_agree_on_unusual_but_legal_spacing() {
    for text in [
        "(define(domain d)(:predicates(p ?x)(q))(:action a:parameters(?x):precondition(and(p ?x)(not(q))):effect(q)))",
        "(DEFINE (DOMAIN D) (:REQUIREMENTS :STRIPS) (:PREDICATES (ANDY ?X)) (:ACTION A :PARAMETERS (?X) :EFFECT (ANDY ?X)))",
        "(define (problem p) (:domain d) (:init (p a);comment\n(= (f) -1.5e3)) (:goal (and)) (:metric minimize (+ (f) 2)))",
        "(define (problem p) (:domain d) (:init (not (p a))) (:goal (exists (?x - (either t u)) (= ?x a))))",
        "(define (domain d) (:functions (f ?x) (g) - number) (:action a :precondition () :effect ()))",
        "(define (problem p) (:domain d) (:init) (:goal (p ?x-y)))",
        "(define (problem p) (:domain d) (:objects a - t b) (:init (= (f a) 1)) (:goal (p a)))",
    ] {
        assert!(assert_agree(text), "must parse: {text}");
    }
}
