//! RHW landmarks with reasonable orderings on a real domain; h^1 landmarks RHW's back-chaining
//! does not find.

use apf_pddl::ground::ground;
use apf_pddl::heuristics::landmarks::LandmarkGraph;
use apf_pddl::task::{FactId, Operator, Task};
use apf_pddl::{parse_domain, parse_problem};

const BLOCKS: &str = include_str!("../../domains/blocks.pddl");

/// Building the tower a-b-c from the table: stacking a on b first would have to be undone to
/// put b on c, so `(on b c)` is ordered reasonably before `(on a b)`, and not the other way.
#[test]
fn the_lower_goal_of_a_tower_is_ordered_reasonably_first() {
    let domain = parse_domain(BLOCKS).expect("parses");
    let problem = parse_problem(
        "(define (problem tower) (:domain blocks) (:objects a b c - block)
           (:init (clear a) (clear b) (clear c) (ontable a) (ontable b) (ontable c) (handempty))
           (:goal (and (on a b) (on b c))))",
    )
    .expect("parses");
    let task = ground(&domain, &problem).expect("grounds").task;
    let graph = LandmarkGraph::rhw(&task);
    let find = |name: &str| {
        graph
            .landmarks
            .iter()
            .position(|l| l.facts.len() == 1 && task.facts[l.facts[0].index()] == name)
            .unwrap_or_else(|| panic!("{name} is a landmark"))
    };
    let (ab, bc) = (find("(on a b)"), find("(on b c)"));
    assert!(
        graph.reasonable[ab].contains(&(bc as u32)),
        "{:?}",
        graph.reasonable
    );
    assert!(
        !graph.reasonable[bc].contains(&(ab as u32)),
        "{:?}",
        graph.reasonable
    );
}

/// From `s`, the goal `g` comes from `a` or from `b` (no fact every achiever of `g` needs, and
/// `(a)` and `(b)` are different predicates, so no disjunctive landmark either), and both `a`
/// and `b` need `q`: only h^1 sees that every plan passes through `q`, whose first achiever
/// is `sq`.
#[test]
fn h1_finds_a_landmark_behind_two_achievers() {
    let op = |name: &str, pre: u32, add: u32| {
        Operator::new(name, vec![FactId(pre)], vec![FactId(add)], vec![], 1)
    };
    let [s, q, a, b, g] = [0, 1, 2, 3, 4];
    let operators = vec![
        op("(sq)", s, q),
        op("(qa)", q, a),
        op("(qb)", q, b),
        op("(ag)", a, g),
        op("(bg)", b, g),
    ];
    let names = ["(s)", "(q)", "(a)", "(b)", "(g)"]
        .map(String::from)
        .to_vec();
    let task = Task::new(names, operators, vec![FactId(s)], vec![FactId(g)]).expect("a task");
    let has = |graph: &LandmarkGraph, fact: u32| {
        graph
            .landmarks
            .iter()
            .position(|l| l.facts == [FactId(fact)])
    };
    let rhw = LandmarkGraph::rhw(&task);
    assert_eq!(has(&rhw, q), None, "{:?}", rhw.landmarks);
    let merged = LandmarkGraph::rhw_h1(&task);
    let q_id = has(&merged, q).expect("q is an h^1 landmark");
    assert!(
        has(&merged, a).is_none() && has(&merged, b).is_none(),
        "{:?}",
        merged.landmarks
    );
    assert_eq!(
        merged.first_achievers[q_id],
        [apf_pddl::task::OperatorId(0)]
    );
    let g_id = has(&merged, g).expect("the goal");
    assert_eq!(merged.first_achievers[g_id].len(), 2);
}
