//! Goal checks: in an estimated state, in the ground truth up to interchangeable objects, and
//! the fewest actions that reach it.

use crate::geometry::GeometryDb;
use crate::pddl::ast::{Domain, InitElement, Name, Problem};
use crate::pddl::plan::Plan;
use crate::pddl::planner::{solve, Options};
use crate::pddl::search::Outcome;
use crate::pddl::validate::{validate, Verdict};
use crate::scene::{write_problem, PoseFluents, Scene};
use std::collections::BTreeMap;

/// Whether the problem's goal holds in its initial state.
pub fn goal_holds(domain: &Domain, problem: &Problem) -> bool {
    matches!(
        validate(domain, problem, &Plan { steps: Vec::new() }),
        Verdict::Valid { .. }
    )
}

/// Whether the goal holds in a scene when objects of identical geometry may swap names: a
/// robot cannot tell two 6 cm blocks apart, so "block1 on the toothpaste" is met by either.
pub fn goal_holds_up_to_identical(domain: &Domain, scene: &Scene, database: &GeometryDb) -> bool {
    let problem = write_problem(scene, database, PoseFluents::Omit);
    let mut groups: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for id in scene.graph.objects() {
        if let Some(geometry) = scene.graph.geometry_name(id) {
            groups
                .entry(geometry.to_string())
                .or_default()
                .push(scene.graph.name(id).to_string());
        }
    }
    let groups: Vec<Vec<String>> = groups.into_values().filter(|g| g.len() > 1).collect();
    let mut found = false;
    assignments(&groups, 0, &mut BTreeMap::new(), &mut |renaming| {
        if found {
            return;
        }
        let mut renamed = problem.clone();
        for element in &mut renamed.init {
            if let InitElement::Atom(atom) = element {
                for arg in &mut atom.args {
                    if let Some(new) = renaming.get(arg.as_str()) {
                        *arg = Name::new(new.as_str());
                    }
                }
            }
        }
        found = goal_holds(domain, &renamed);
    });
    found
}

fn assignments(
    groups: &[Vec<String>],
    index: usize,
    renaming: &mut BTreeMap<String, String>,
    visit: &mut impl FnMut(&BTreeMap<String, String>),
) {
    if index == groups.len() {
        visit(renaming);
        return;
    }
    let group = &groups[index];
    let mut order: Vec<usize> = (0..group.len()).collect();
    permute(&mut order, 0, &mut |order| {
        for (from, to) in order.iter().enumerate() {
            renaming.insert(group[from].clone(), group[*to].clone());
        }
        assignments(groups, index + 1, renaming, visit);
    });
}

fn permute(order: &mut Vec<usize>, k: usize, visit: &mut impl FnMut(&[usize])) {
    if k == order.len() {
        visit(order);
        return;
    }
    for i in k..order.len() {
        order.swap(k, i);
        permute(order, k + 1, visit);
        order.swap(k, i);
    }
}

/// The number of actions of an optimal plan, `None` when the planner finds none.
pub fn fewest_actions(domain: &Domain, problem: &Problem) -> Option<usize> {
    let solution = solve(domain, problem, &Options::default()).ok()?;
    (solution.outcome == Outcome::Solved).then_some(solution.plan.steps.len())
}
