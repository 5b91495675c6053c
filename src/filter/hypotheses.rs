//! Discrete hypotheses: which scene graphs the known objects can form.
//!
//! A [`Structure`] gives every known object a [`Parent`]: the table, another object (`on` its
//! top or `in` it), a robot's hand, or none when an optional object is absent — existence is part
//! of the state, as the paper's `(X object)` axiom says. [`enumerate`] lists every structure that
//! geometry allows (a parent needs a top or an inner floor, a container's floor and a small top
//! take only what fits), merging structures that differ only by swapping objects of identical
//! geometry into one class. Past a budget it gives up, and [`propose`] draws structures by MCMC
//! moves instead (move a subtree, swap two objects, add or remove an optional object).

use crate::geometry::{Geometry, GeometryDb};
use crate::scene::{NodeKind, Relation, SceneGraph};
use rand::{Rng, RngExt};
use std::collections::BTreeMap;

/// An object the filter knows of: its name, geometry, and whether it may be absent.
#[derive(Clone, Debug, PartialEq)]
pub struct KnownObject {
    /// The PDDL name.
    pub name: String,
    /// Its entry in the geometry database.
    pub geometry: String,
    /// Whether it may be absent from the scene.
    pub optional: bool,
    /// The robot whose hand holds it, when proprioception says so.
    pub held_by: Option<String>,
}

impl KnownObject {
    /// An object from a command-line spec: `name:geometry`, or a bare `name` whose geometry is
    /// the database entry named by its stem (the name without trailing digits) followed by
    /// `-` and a size (`block1` → `block-6cm`, `colgate` → `colgate-box`, `bowl` → `bowl-16cm`).
    ///
    /// ```
    /// let database = apf::geometry::GeometryDb::bundled();
    /// let block = apf::filter::KnownObject::from_spec("block2", &database).unwrap();
    /// assert_eq!(block.geometry, "block-6cm");
    /// assert!(apf::filter::KnownObject::from_spec("teapot", &database).is_err());
    /// ```
    pub fn from_spec(spec: &str, database: &GeometryDb) -> Result<KnownObject, String> {
        let spec = spec.trim().to_lowercase();
        let (name, geometry) = match spec.split_once(':') {
            Some((name, geometry)) => {
                if database.get(geometry).is_none() {
                    return Err(format!(
                        "`{name}`: geometry `{geometry}` is not in the geometry database (it has: {})",
                        database.names().collect::<Vec<_>>().join(", ")
                    ));
                }
                (name.to_string(), geometry.to_string())
            }
            None => {
                let stem = spec.trim_end_matches(|c: char| c.is_ascii_digit());
                let matches: Vec<&str> = database
                    .names()
                    .filter(|g| g.split('-').next() == Some(stem))
                    .collect();
                match matches.as_slice() {
                    [one] => (spec.clone(), one.to_string()),
                    [] => {
                        return Err(format!(
                            "`{spec}`: no geometry is named after `{stem}`; write `{spec}:GEOMETRY` with one of: {}",
                            database.names().collect::<Vec<_>>().join(", ")
                        ))
                    }
                    several => {
                        return Err(format!(
                            "`{spec}` could be {}: write `{spec}:GEOMETRY`",
                            several.join(" or ")
                        ))
                    }
                }
            }
        };
        let valid = name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !valid {
            return Err(format!("`{name}` is not a PDDL object name"));
        }
        if database.get(&name).is_some() {
            return Err(format!("`{name}` names a geometry; objects need names of their own (PDDL has one namespace)"));
        }
        Ok(KnownObject {
            name,
            geometry,
            optional: false,
            held_by: None,
        })
    }
}

/// A graph class: a structure up to swapping objects of identical geometry — the one key the
/// filter, its estimate and the evaluation compare scenes by. It reads as the tree with
/// geometry names: `table: block-6cm[on colgate-box[]]; table: bowl-16cm[in can-330ml[]] |
/// absent: ` (the colgate box rests on a block; a can is in the bowl), roots and children sorted.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(transparent)]
pub struct ClassKey(String);

impl ClassKey {
    /// The key as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for ClassKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl PartialEq<str> for ClassKey {
    fn eq(&self, other: &str) -> bool {
        self.0 == other
    }
}

impl PartialEq<&str> for ClassKey {
    fn eq(&self, other: &&str) -> bool {
        self.0 == *other
    }
}

/// Where an object is in a structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Parent {
    /// Not in the scene (an optional object).
    Absent,
    /// On the table.
    Table,
    /// On the top of object `i`.
    On(usize),
    /// Inside container `i`.
    In(usize),
    /// In the hand of robot `i` (known from proprioception, never guessed).
    Held(usize),
}

/// The prior log-odds, per object, of resting on or in another object rather than on the
/// table: ln ¼. Where the image shows where an object rests, its likelihood decides by
/// hundreds of log-units and this changes nothing; where it cannot — an object wholly hidden
/// behind a box could as well be hidden in a bowl or on a low stack behind it — the graph
/// with fewer objects on others is the likelier scene: a camera looking down sees into
/// containers and onto stacks, so what it cannot see stands on the table far more often
/// (in the evaluation's generator, 398 of 458 wholly hidden objects, 7 in containers).
pub const STACKED_LOG_PRIOR: f64 = -2.0 * std::f64::consts::LN_2;

/// One discrete scene graph over the known objects.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Structure {
    /// Each object's parent, by object index.
    pub parents: Vec<Parent>,
}

impl Structure {
    /// The present objects, parents before children (objects on the table first).
    pub fn order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.parents.len())
            .filter(|i| matches!(self.parents[*i], Parent::Table | Parent::Held(_)))
            .collect();
        let mut next = 0;
        while next < order.len() {
            let parent = order[next];
            order.extend((0..self.parents.len()).filter(
                |i| matches!(self.parents[*i], Parent::On(p) | Parent::In(p) if p == parent),
            ));
            next += 1;
        }
        order
    }

    /// The structure's log prior, up to a constant: [`STACKED_LOG_PRIOR`] per object on or in
    /// another.
    ///
    /// ```
    /// use apf::filter::{Parent, Structure};
    /// let flat = Structure { parents: vec![Parent::Table, Parent::Table] };
    /// let stacked = Structure { parents: vec![Parent::Table, Parent::On(0)] };
    /// assert!(stacked.log_prior() < flat.log_prior());
    /// ```
    pub fn log_prior(&self) -> f64 {
        let stacked = self
            .parents
            .iter()
            .filter(|p| matches!(p, Parent::On(_) | Parent::In(_)))
            .count();
        stacked as f64 * STACKED_LOG_PRIOR
    }

    /// Whether every present object reaches the table or a hand (no cycle).
    pub fn is_tree(&self) -> bool {
        let present = self
            .parents
            .iter()
            .filter(|p| **p != Parent::Absent)
            .count();
        self.order().len() == present
    }

    /// Object `i` and everything resting on or in it, at any depth: what moves when it does.
    pub fn carried(&self, i: usize) -> Vec<usize> {
        let mut carried = vec![i];
        let mut next = 0;
        while next < carried.len() {
            let parent = carried[next];
            carried.extend(self.children(parent));
            next += 1;
        }
        carried
    }

    /// The objects resting on or in object `i`.
    pub fn children(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.parents.len())
            .filter(move |c| matches!(self.parents[*c], Parent::On(p) | Parent::In(p) if p == i))
    }

    /// The class key: the structure with objects of identical geometry made interchangeable.
    /// Two structures with the same key describe the same scene up to relabelling.
    pub fn class_key(&self, objects: &[KnownObject]) -> ClassKey {
        fn node(structure: &Structure, objects: &[KnownObject], i: usize) -> String {
            let mut children: Vec<String> = structure
                .children(i)
                .map(|c| {
                    let relation = if matches!(structure.parents[c], Parent::In(_)) {
                        "in"
                    } else {
                        "on"
                    };
                    format!("{relation} {}", node(structure, objects, c))
                })
                .collect();
            children.sort();
            format!("{}[{}]", objects[i].geometry, children.join(", "))
        }
        let mut roots: Vec<String> = Vec::new();
        let mut absent: Vec<&str> = Vec::new();
        for (i, parent) in self.parents.iter().enumerate() {
            match parent {
                Parent::Table => roots.push(format!("table: {}", node(self, objects, i))),
                Parent::Held(r) => roots.push(format!("hand {r}: {}", node(self, objects, i))),
                Parent::Absent => absent.push(&objects[i].geometry),
                _ => {}
            }
        }
        roots.sort();
        absent.sort();
        ClassKey(format!(
            "{} | absent: {}",
            roots.join("; "),
            absent.join(", ")
        ))
    }

    /// Whether geometry allows it: parents have the surface the relation needs, what is in a
    /// container fits its floor, and several children of one parent fit its surface by area.
    pub fn is_plausible(&self, objects: &[KnownObject], database: &GeometryDb) -> bool {
        let geometry = |i: usize| database.get(&objects[i].geometry);
        for (i, parent) in self.parents.iter().enumerate() {
            let Some(child) = geometry(i) else {
                return false;
            };
            // Containers stand on the table: a bowl or tray on (or in) another object is not a
            // tabletop arrangement, and allowing it lets a container's walls "explain" a stack.
            if child.is_container() && matches!(parent, Parent::On(_) | Parent::In(_)) {
                return false;
            }
            match *parent {
                Parent::On(p) if p == i || geometry(p).is_none_or(|g| g.top.is_none()) => {
                    return false;
                }
                Parent::In(p) => {
                    let Some(container) = geometry(p).filter(|g| g.is_container()) else {
                        return false;
                    };
                    if p == i || !fits_inside(child, container) {
                        return false;
                    }
                }
                _ => {}
            }
        }
        for p in 0..self.parents.len() {
            let Some(parent) = geometry(p) else {
                return false;
            };
            let children: Vec<usize> = self.children(p).collect();
            if children.len() > 1 {
                let Some(surface) = parent.top.or(parent.cavity) else {
                    return false;
                };
                let used: f64 = children
                    .iter()
                    .filter_map(|c| geometry(*c))
                    .map(|g| g.footprint.area())
                    .sum();
                if used > surface.area.area() {
                    return false;
                }
            }
        }
        self.is_tree()
    }
}

/// The known objects of a scene, in name order (held ones marked held): what the filter is
/// told about a scene whose arrangement it must find.
pub fn known_objects(scene: &SceneGraph) -> Vec<KnownObject> {
    scene
        .objects()
        .filter_map(|id| {
            let NodeKind::Object { geometry, .. } = &scene.node(id).kind else {
                return None;
            };
            let held_by = match scene.parent(id) {
                Some((parent, Relation::Has)) => Some(scene.name(parent).to_string()),
                _ => None,
            };
            Some(KnownObject {
                name: scene.name(id).to_string(),
                geometry: geometry.clone(),
                optional: false,
                held_by,
            })
        })
        .collect()
}

/// The structure of a scene over `objects` (absent where the scene lacks an object).
pub fn structure_of(scene: &SceneGraph, objects: &[KnownObject], robots: &[String]) -> Structure {
    let index = |name: &str| objects.iter().position(|o| o.name == name);
    Structure {
        parents: objects
            .iter()
            .map(|object| {
                let Some(id) = scene.find(&object.name) else {
                    return Parent::Absent;
                };
                match scene.parent(id) {
                    Some((parent, relation))
                        if parent == scene.table() && relation == Relation::On =>
                    {
                        Parent::Table
                    }
                    Some((parent, Relation::On)) => {
                        index(scene.name(parent)).map_or(Parent::Absent, Parent::On)
                    }
                    Some((parent, Relation::In)) => {
                        index(scene.name(parent)).map_or(Parent::Absent, Parent::In)
                    }
                    Some((parent, Relation::Has)) => robots
                        .iter()
                        .position(|r| r == scene.name(parent))
                        .map_or(Parent::Absent, Parent::Held),
                    None => Parent::Absent,
                }
            })
            .collect(),
    }
}

/// Whether a child's footprint fits a container's floor, axis-aligned or turned a quarter.
fn fits_inside(child: &Geometry, container: &Geometry) -> bool {
    let Some(floor) = container.cavity else {
        return false;
    };
    let (c, f) = (child.footprint.half, floor.area.half);
    (c.x <= f.x && c.y <= f.y) || (c.y <= f.x && c.x <= f.y)
}

/// The plausible structures, one per class (the first found represents it), with the number
/// of labelled structures in each; `None` when there are more than `budget` labelled ones.
pub fn enumerate(
    objects: &[KnownObject],
    robots: &[String],
    database: &GeometryDb,
    budget: usize,
) -> Option<Vec<(Structure, usize)>> {
    let n = objects.len();
    let mut options: Vec<Vec<Parent>> = Vec::with_capacity(n);
    for (i, object) in objects.iter().enumerate() {
        if let Some(robot) = &object.held_by {
            let index = robots.iter().position(|r| r == robot)?;
            options.push(vec![Parent::Held(index)]);
            continue;
        }
        let mut here = vec![Parent::Table];
        for (j, other) in objects.iter().enumerate() {
            if i == j || other.held_by.is_some() {
                continue;
            }
            let Some(geometry) = database.get(&other.geometry) else {
                continue;
            };
            if geometry.top.is_some() {
                here.push(Parent::On(j));
            }
            if geometry.is_container() {
                here.push(Parent::In(j));
            }
        }
        if object.optional {
            here.push(Parent::Absent);
        }
        options.push(here);
    }
    let mut classes: BTreeMap<ClassKey, (Structure, usize)> = BTreeMap::new();
    let mut labelled = 0usize;
    let mut choice = vec![0usize; n];
    loop {
        let structure = Structure {
            parents: (0..n).map(|i| options[i][choice[i]]).collect(),
        };
        if structure.is_plausible(objects, database) {
            labelled += 1;
            if labelled > budget {
                return None;
            }
            let key = structure.class_key(objects);
            classes.entry(key).or_insert((structure, 0)).1 += 1;
        }
        // Next assignment, as an odometer.
        let mut digit = 0;
        loop {
            if digit == n {
                return Some(classes.into_values().collect());
            }
            choice[digit] += 1;
            if choice[digit] < options[digit].len() {
                break;
            }
            choice[digit] = 0;
            digit += 1;
        }
    }
}

/// A structure on the table alone: every free object on the table, optional ones included.
pub fn flat(objects: &[KnownObject], robots: &[String]) -> Structure {
    Structure {
        parents: objects
            .iter()
            .map(|o| match &o.held_by {
                Some(robot) => Parent::Held(robots.iter().position(|r| r == robot).unwrap_or(0)),
                None => Parent::Table,
            })
            .collect(),
    }
}

/// Every structure one move from `structure`: an object (with what rests on it) moved to the
/// table or onto or into another object, two objects of different geometry swapped (a stack's
/// order turned over), two objects on different supports trading them with what rests on each
/// ([`exchanged`]), an optional object added or removed. Only plausible ones, each once.
pub fn neighbours(
    structure: &Structure,
    objects: &[KnownObject],
    database: &GeometryDb,
) -> Vec<Structure> {
    let n = objects.len();
    // What a hand holds is known from proprioception: it neither moves nor trades places.
    let free: Vec<usize> = (0..n)
        .filter(|i| objects[*i].held_by.is_none())
        .filter(|i| !matches!(structure.parents[*i], Parent::Held(_)))
        .collect();
    let mut found: Vec<Structure> = Vec::new();
    let mut offer = |next: Structure| {
        if next != *structure && !found.contains(&next) && next.is_plausible(objects, database) {
            found.push(next);
        }
    };
    for &i in &free {
        if structure.parents[i] == Parent::Absent {
            continue;
        }
        let mut targets = vec![Parent::Table];
        for &j in free.iter().filter(|j| **j != i) {
            let container = database
                .get(&objects[j].geometry)
                .is_some_and(|g| g.is_container());
            targets.push(if container {
                Parent::In(j)
            } else {
                Parent::On(j)
            });
        }
        for target in targets {
            let mut next = structure.clone();
            next.parents[i] = target;
            offer(next);
        }
    }
    for (k, &a) in free.iter().enumerate() {
        for &b in &free[k + 1..] {
            if objects[a].geometry != objects[b].geometry {
                offer(swapped(structure, a, b));
            }
            if let Some(next) = exchanged(structure, a, b) {
                offer(next);
            }
        }
    }
    for &i in free.iter().filter(|i| objects[**i].optional) {
        let mut next = structure.clone();
        if next.parents[i] == Parent::Absent {
            next.parents[i] = Parent::Table;
        } else {
            // What rested on it falls to the table.
            for c in next.children(i).collect::<Vec<_>>() {
                next.parents[c] = Parent::Table;
            }
            next.parents[i] = Parent::Absent;
        }
        offer(next);
    }
    found
}

/// `structure` with objects `a` and `b` trading places in the tree.
pub(super) fn swapped(structure: &Structure, a: usize, b: usize) -> Structure {
    let swap = |p: Parent| match p {
        Parent::On(x) if x == a => Parent::On(b),
        Parent::On(x) if x == b => Parent::On(a),
        Parent::In(x) if x == a => Parent::In(b),
        Parent::In(x) if x == b => Parent::In(a),
        other => other,
    };
    let mut next = structure.clone();
    next.parents.swap(a, b);
    for parent in &mut next.parents {
        *parent = swap(*parent);
    }
    next
}

/// `structure` with objects `a` and `b` trading parents, each with what rests on it: two
/// stacks of the same height, each standing where the other does (a can in a tray, two blocks
/// on the table beside it, read the other way round). `None` when they share a parent, one
/// rests on the other, or either stands on no support.
pub(super) fn exchanged(structure: &Structure, a: usize, b: usize) -> Option<Structure> {
    let standing = |p: Parent| matches!(p, Parent::Table | Parent::On(_) | Parent::In(_));
    let (pa, pb) = (structure.parents[a], structure.parents[b]);
    if pa == pb || !standing(pa) || !standing(pb) {
        return None;
    }
    let rests_on = |mut x: usize, under: usize| {
        while let Parent::On(p) | Parent::In(p) = structure.parents[x] {
            if p == under {
                return true;
            }
            x = p;
        }
        false
    };
    if rests_on(a, b) || rests_on(b, a) {
        return None;
    }
    let mut next = structure.clone();
    next.parents[a] = pb;
    next.parents[b] = pa;
    Some(next)
}

/// The relabelling of identical objects (same geometry, same hand) that makes `from` into
/// `to`: `map[i]` is the object of `to` that object `i` of `from` is. `None` when the two are
/// not one scene up to labels.
pub fn relabelling(
    from: &Structure,
    to: &Structure,
    objects: &[KnownObject],
) -> Option<Vec<usize>> {
    // Parents before children, so a parent's image is known when its children are matched.
    let mut order = from.order();
    let unplaced: Vec<usize> = (0..objects.len()).filter(|i| !order.contains(i)).collect();
    order.extend(unplaced);
    let mut map = vec![usize::MAX; objects.len()];
    let mut used = vec![false; objects.len()];
    fn assign(
        k: usize,
        order: &[usize],
        (from, to, objects): (&Structure, &Structure, &[KnownObject]),
        map: &mut [usize],
        used: &mut [bool],
    ) -> bool {
        let Some(&i) = order.get(k) else {
            return true;
        };
        let image = match from.parents[i] {
            Parent::On(p) => Parent::On(map[p]),
            Parent::In(p) => Parent::In(map[p]),
            other => other,
        };
        for j in 0..objects.len() {
            let alike = objects[j].geometry == objects[i].geometry
                && objects[j].held_by == objects[i].held_by;
            if used[j] || !alike || to.parents[j] != image {
                continue;
            }
            (map[i], used[j]) = (j, true);
            if assign(k + 1, order, (from, to, objects), map, used) {
                return true;
            }
            used[j] = false;
        }
        false
    }
    assign(0, &order, (from, to, objects), &mut map, &mut used).then_some(map)
}

/// One MCMC move from `structure`: one of its [`neighbours`], drawn uniformly; `None` when it
/// has none.
pub fn propose(
    structure: &Structure,
    objects: &[KnownObject],
    database: &GeometryDb,
    rng: &mut impl Rng,
) -> Option<Structure> {
    let mut options = neighbours(structure, objects, database);
    (!options.is_empty()).then(|| options.swap_remove(rng.random_range(0..options.len())))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn known(name: &str, geometry: &str, optional: bool) -> KnownObject {
        KnownObject {
            name: name.into(),
            geometry: geometry.into(),
            optional,
            held_by: None,
        }
    }

    #[test]
    fn three_objects_make_the_labelled_forests_merged_by_identical_blocks() {
        let database = GeometryDb::bundled();
        let objects = [
            known("block1", "block-6cm", false),
            known("block2", "block-6cm", false),
            known("colgate", "colgate-box", false),
        ];
        let classes =
            enumerate(&objects, &["pr2".into()], &database, 10_000).expect("within budget");
        // Rooted forests on 3 labelled nodes: 16. A block's 36 cm² top cannot take the other
        // block and the colgate at once (2 forests); the colgate's 85.5 cm² takes both blocks.
        let labelled: usize = classes.iter().map(|(_, count)| count).sum();
        assert_eq!(labelled, 14);
        // Swapping the blocks merges pairs: all on the table; one on another (block on block,
        // colgate on block, block on colgate); three-high with the colgate at the bottom, middle
        // or top; both blocks on the colgate: 8 classes.
        assert_eq!(classes.len(), 8);
        assert!(enumerate(&objects, &["pr2".into()], &database, 5).is_none());
    }

    #[test]
    fn a_relabelling_of_identical_blocks_maps_one_structure_onto_the_other() {
        let objects = [
            known("block1", "block-6cm", false),
            known("block2", "block-6cm", false),
            known("colgate", "colgate-box", false),
        ];
        // The box on block1, and the same scene with the box on block2.
        let on_first = Structure {
            parents: vec![Parent::Table, Parent::Table, Parent::On(0)],
        };
        let on_second = Structure {
            parents: vec![Parent::Table, Parent::Table, Parent::On(1)],
        };
        let map = relabelling(&on_first, &on_second, &objects).expect("one scene");
        assert_eq!(map, [1, 0, 2]);
        assert_eq!(
            relabelling(&on_first, &on_first, &objects),
            Some(vec![0, 1, 2])
        );
        // A block on the box is another scene.
        let block_on_box = Structure {
            parents: vec![Parent::On(2), Parent::Table, Parent::Table],
        };
        assert_eq!(relabelling(&on_first, &block_on_box, &objects), None);
    }

    #[test]
    fn stacks_trade_supports_with_what_rests_on_them() {
        // A can in a tray; a block on another beside it.
        let (tray, can, lower, upper) = (0, 1, 2, 3);
        let structure = Structure {
            parents: vec![
                Parent::Table,
                Parent::In(tray),
                Parent::Table,
                Parent::On(lower),
            ],
        };
        let next = exchanged(&structure, can, lower).expect("different supports");
        assert_eq!(
            next.parents,
            [
                Parent::Table,
                Parent::Table,
                Parent::In(tray),
                Parent::On(lower)
            ]
        );
        assert_eq!(exchanged(&next, can, lower), Some(structure.clone()));
        // One rests on the other, or both on the table: no exchange.
        assert_eq!(exchanged(&structure, lower, upper), None);
        assert_eq!(exchanged(&structure, tray, can), None);
        assert_eq!(exchanged(&structure, tray, lower), None);
    }

    #[test]
    fn optional_objects_may_be_absent_and_containers_take_what_fits() {
        let database = GeometryDb::bundled();
        let objects = [
            known("block1", "block-6cm", false),
            known("bowl", "bowl-16cm", true),
        ];
        let classes = enumerate(&objects, &["pr2".into()], &database, 100).expect("within budget");
        let keys: Vec<String> = classes
            .iter()
            .map(|(s, _)| s.class_key(&objects).to_string())
            .collect();
        assert!(
            keys.iter().any(|k| k.contains("bowl-16cm[in block-6cm[]]")),
            "{keys:?}"
        );
        assert!(
            keys.iter().any(|k| k.ends_with("absent: bowl-16cm")),
            "{keys:?}"
        );
        // Nothing rests on a bowl's rim, and a bowl does not fit in a block.
        assert!(!keys.iter().any(|k| k.contains("bowl-16cm[on")), "{keys:?}");
    }
}
