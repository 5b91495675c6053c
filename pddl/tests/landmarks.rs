//! RHW landmarks with reasonable orderings on a real domain.

use apf_pddl::ground::ground;
use apf_pddl::heuristics::landmarks::LandmarkGraph;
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
