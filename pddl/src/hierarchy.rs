//! The type hierarchy of a domain, for subtype questions in time independent of its depth.
//!
//! A set of ancestors per type costs the square of the depth: a chain of 100,000 types took the
//! checker minutes and gigabytes. Instead, types that reach `object` through single parents (all
//! of them, in real domains) get an interval of a depth-first walk of the tree, and `a` is below
//! `b` when `a`'s interval lies inside `b`'s: one comparison. Types with several parents (a type
//! declared twice), and types on or below a cycle, are answered by a walk up their parents.
//! Cycles themselves are found once, by Tarjan's algorithm, in linear time.

use std::collections::HashMap;

/// The domain's types and their parent links, indexed.
pub(crate) struct TypeHierarchy<'a> {
    index: HashMap<&'a str, usize>,
    parents: Vec<Vec<usize>>,
    on_cycle: Vec<bool>,
    /// Entry and exit times of the depth-first walk from the roots, when every type has at
    /// most one parent; `None` for types the walk does not reach (on or below a cycle).
    interval: Option<Vec<Option<(u32, u32)>>>,
}

impl<'a> TypeHierarchy<'a> {
    /// The hierarchy of `parents` (each type's parents, as [`Domain::type_parents`] gives them).
    ///
    /// [`Domain::type_parents`]: crate::ast::Domain::type_parents
    pub(crate) fn new(parents: &HashMap<&'a str, Vec<&'a str>>) -> Self {
        let mut names: Vec<&'a str> = parents.keys().copied().collect();
        names.sort_unstable();
        let index: HashMap<&'a str, usize> = names
            .iter()
            .enumerate()
            .map(|(i, &name)| (name, i))
            .collect();
        let links: Vec<Vec<usize>> = names
            .iter()
            .map(|name| {
                let mut links: Vec<usize> = parents[name]
                    .iter()
                    .filter_map(|parent| index.get(parent).copied())
                    .collect();
                links.sort_unstable();
                links.dedup();
                links
            })
            .collect();
        let on_cycle = on_cycle(&links);
        let interval = links
            .iter()
            .all(|links| links.len() <= 1)
            .then(|| forest_intervals(&links));
        TypeHierarchy {
            index,
            parents: links,
            on_cycle,
            interval,
        }
    }

    /// Whether `name` is a declared type (or `object`).
    pub(crate) fn contains(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    /// The declared type names.
    pub(crate) fn names(&self) -> impl ExactSizeIterator<Item = &'a str> + '_ {
        self.index.keys().copied()
    }

    /// Whether `name` is its own ancestor.
    pub(crate) fn on_cycle(&self, name: &str) -> bool {
        self.index.get(name).is_some_and(|&i| self.on_cycle[i])
    }

    /// Whether `target` is a proper ancestor of `start` (reached through one or more parent
    /// links; `start` itself only when it is on a cycle).
    pub(crate) fn reaches(&self, start: &str, target: &str) -> bool {
        let (Some(&start), Some(&target)) = (self.index.get(start), self.index.get(target)) else {
            return false;
        };
        if start == target {
            return self.on_cycle[start];
        }
        if let Some(intervals) = &self.interval {
            if let (Some(inner), Some(outer)) = (intervals[start], intervals[target]) {
                return outer.0 < inner.0 && inner.1 <= outer.1;
            }
        }
        // A walk up the parents, each type visited once.
        let mut seen = vec![false; self.parents.len()];
        let mut pending = self.parents[start].clone();
        while let Some(ty) = pending.pop() {
            if ty == target {
                return true;
            }
            if !std::mem::replace(&mut seen[ty], true) {
                pending.extend(&self.parents[ty]);
            }
        }
        false
    }
}

/// Which types lie on a cycle of parent links: Tarjan's strongly connected components, with an
/// explicit stack so that a chain of any depth cannot overflow the thread's.
fn on_cycle(links: &[Vec<usize>]) -> Vec<bool> {
    const UNVISITED: usize = usize::MAX;
    let n = links.len();
    let mut order = vec![UNVISITED; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut cycle = vec![false; n];
    let mut counter = 0;
    for root in 0..n {
        if order[root] != UNVISITED {
            continue;
        }
        // Frames of (node, next link to follow).
        let mut frames = vec![(root, 0)];
        order[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (node, ref mut next)) = frames.last_mut() {
            if let Some(&child) = links[node].get(*next) {
                *next += 1;
                if order[child] == UNVISITED {
                    order[child] = counter;
                    low[child] = counter;
                    counter += 1;
                    stack.push(child);
                    on_stack[child] = true;
                    frames.push((child, 0));
                } else if on_stack[child] {
                    low[node] = low[node].min(order[child]);
                }
                continue;
            }
            frames.pop();
            if let Some(&(parent, _)) = frames.last() {
                low[parent] = low[parent].min(low[node]);
            }
            if low[node] == order[node] {
                let mut component = Vec::new();
                while let Some(member) = stack.pop() {
                    on_stack[member] = false;
                    component.push(member);
                    if member == node {
                        break;
                    }
                }
                let looped = component.len() > 1 || links[node].contains(&node);
                for member in component {
                    cycle[member] = looped;
                }
            }
        }
    }
    cycle
}

/// Entry and exit times of a depth-first walk down from the types without a parent, when every
/// type has at most one; types that never reach a root (on or below a cycle) get none.
fn forest_intervals(links: &[Vec<usize>]) -> Vec<Option<(u32, u32)>> {
    let n = links.len();
    let mut children = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for (node, parents) in links.iter().enumerate() {
        match parents.first() {
            Some(&parent) => children[parent].push(node),
            None => roots.push(node),
        }
    }
    let mut interval = vec![None; n];
    let mut clock = 0u32;
    for root in roots {
        let mut frames = vec![(root, 0usize, clock)];
        clock += 1;
        while let Some(&mut (node, ref mut next, entry)) = frames.last_mut() {
            if let Some(&child) = children[node].get(*next) {
                *next += 1;
                frames.push((child, 0, clock));
                clock += 1;
                continue;
            }
            interval[node] = Some((entry, clock));
            frames.pop();
        }
    }
    interval
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hierarchy<'a>(pairs: &[(&'a str, &[&'a str])]) -> TypeHierarchy<'a> {
        let parents = pairs
            .iter()
            .map(|(name, parents)| (*name, parents.to_vec()))
            .collect();
        TypeHierarchy::new(&parents)
    }

    #[test]
    fn ancestors_in_a_tree() {
        let types = hierarchy(&[
            ("object", &[]),
            ("vehicle", &["object"]),
            ("truck", &["vehicle"]),
            ("place", &["object"]),
        ]);
        assert!(types.reaches("truck", "vehicle"));
        assert!(types.reaches("truck", "object"));
        assert!(!types.reaches("vehicle", "truck"));
        assert!(!types.reaches("truck", "place"));
        assert!(!types.reaches("truck", "truck"));
        assert!(!types.on_cycle("truck"));
    }

    #[test]
    fn several_parents_and_cycles() {
        let types = hierarchy(&[
            ("object", &[]),
            ("a", &["object", "b"]),
            ("b", &["c"]),
            ("c", &["b"]),
            ("d", &["c"]),
        ]);
        assert!(types.reaches("a", "c"));
        assert!(types.reaches("a", "object"));
        assert!(types.on_cycle("b") && types.on_cycle("c"));
        assert!(!types.on_cycle("a") && !types.on_cycle("d"));
        assert!(types.reaches("d", "b"));
        assert!(!types.reaches("d", "object"));
    }

    #[test]
    fn a_chain_of_a_hundred_thousand_types_is_answered_at_once() {
        let names: Vec<String> = (0..100_000).map(|i| format!("t{i}")).collect();
        let mut parents: HashMap<&str, Vec<&str>> = HashMap::new();
        parents.insert("object", Vec::new());
        parents.insert(&names[0], vec!["object"]);
        for pair in names.windows(2) {
            parents.insert(&pair[1], vec![&pair[0]]);
        }
        let start = std::time::Instant::now();
        let types = TypeHierarchy::new(&parents);
        assert!(types.reaches("t99999", "t0"));
        assert!(!types.reaches("t0", "t99999"));
        assert!(!types.on_cycle("t50000"));
        assert!(start.elapsed().as_secs_f64() < 5.0);
    }
}
