//! Identical objects: a camera cannot tell two 6 cm blocks apart, so a goal naming `block1` is
//! met by whichever block stands there. The goal's *variants* rename the objects of each class of
//! identical geometry in every way; a goal holds, and a plan is shortest, up to identical objects
//! when one of its variants does.
//!
//! ```
//! use apf::agent::identical::variants;
//! use apf::pddl::parse_problem;
//! let problem = parse_problem(
//!     "(define (problem p) (:domain tabletop) (:objects a b c - solid)
//!        (:init) (:goal (on a c)))",
//! )
//! .unwrap();
//! // a and b are identical blocks, c is something else: (on a c) or (on b c).
//! let classes = vec![vec!["a".to_string(), "b".to_string()]];
//! assert_eq!(variants(&problem.goal, &classes).len(), 2);
//! ```

use crate::filter::KnownObject;
use crate::pddl::ast::{Formula, Name, Term};
use std::collections::BTreeMap;

/// At most this many goal variants are tried (8 identical objects would give 40,320).
pub const MAX_VARIANTS: usize = 720;

/// The classes of two or more objects of the same geometry, each a list of names.
pub fn classes(objects: &[KnownObject]) -> Vec<Vec<String>> {
    let mut by_geometry: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for object in objects {
        by_geometry
            .entry(&object.geometry)
            .or_default()
            .push(object.name.clone());
    }
    by_geometry.into_values().filter(|c| c.len() > 1).collect()
}

/// The distinct goals obtained by renaming the objects of each class among themselves, the goal
/// itself first; at most [`MAX_VARIANTS`].
pub fn variants(goal: &Formula, classes: &[Vec<String>]) -> Vec<Formula> {
    let mut found = vec![goal.clone()];
    for renaming in renamings(classes) {
        if found.len() >= MAX_VARIANTS {
            break;
        }
        let renamed = rename(goal, &renaming);
        if !found.contains(&renamed) {
            found.push(renamed);
        }
    }
    found
}

/// Every renaming that permutes the names within each class.
fn renamings(classes: &[Vec<String>]) -> Vec<BTreeMap<String, String>> {
    let mut all = vec![BTreeMap::new()];
    for class in classes {
        let mut next = Vec::new();
        for order in permutations(class.len()) {
            for base in &all {
                if next.len() >= MAX_VARIANTS {
                    break;
                }
                let mut renaming: BTreeMap<String, String> = base.clone();
                for (from, to) in order.iter().enumerate() {
                    renaming.insert(class[from].clone(), class[*to].clone());
                }
                next.push(renaming);
            }
        }
        all = next;
    }
    all
}

fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut all = Vec::new();
    for shorter in permutations(n - 1) {
        for position in 0..=shorter.len() {
            let mut order = shorter.clone();
            order.insert(position, n - 1);
            all.push(order);
        }
    }
    all
}

/// `formula` with its constants renamed by `renaming`.
pub fn rename(formula: &Formula, renaming: &BTreeMap<String, String>) -> Formula {
    formula.map_terms(&|t: &Term| match t {
        Term::Constant(name) => match renaming.get(name.as_str()) {
            Some(new) => Term::Constant(Name::new(new.as_str())),
            None => t.clone(),
        },
        Term::Variable(_) => t.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_identical_objects_give_six_renamings() {
        let class = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        assert_eq!(renamings(&[class]).len(), 6);
        assert_eq!(permutations(4).len(), 24);
    }
}
