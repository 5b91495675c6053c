//! Axioms ⇄ graph: reading a scene from a PDDL problem of the tabletop domain and writing it
//! back (format in ARCHITECTURE.md).
//!
//! Reading checks what the graph cannot represent — every object with exactly one parent, no
//! cycle, `clear` and `handempty` in agreement with the relations — and reports each breach as
//! a [`Violation`]; writing derives `clear` and `handempty` from the graph.

use crate::geometry::GeometryDb;
use crate::pddl::ast::{
    Atom, Formula, FunctionTerm, InitElement, Name, Problem, Span, Type, TypedName,
};
use crate::scene::{NodeId, Pose2, Relation, SceneGraph, Violation};
use std::collections::{BTreeMap, BTreeSet};

/// The domain a scene problem must belong to.
pub const DOMAIN: &str = "tabletop";

/// A scene read from a problem: its name, graph and the user's goal.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The problem's name.
    pub name: String,
    /// The scene graph of its initial state.
    pub graph: SceneGraph,
    /// The problem's goal, kept as written.
    pub goal: Formula,
}

/// Why a problem does not describe a scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The problem is for another domain.
    #[error("the problem is for domain `{0}`; a scene is a problem of domain `tabletop`")]
    WrongDomain(String),
    /// An object's type is not one of the domain's.
    #[error("`{object}` has type `{ty}`; scene objects are `table`, `robot`, `shape`, `solid`, `container` or `item`")]
    UnknownType {
        /// The object.
        object: String,
        /// The type as written.
        ty: String,
        /// Where it was declared.
        span: Span,
    },
    /// The number of tables is not one.
    #[error("a scene has exactly one object of type `table`; this problem has {0}")]
    TableCount(usize),
    /// A fact the tabletop domain does not define, or with the wrong number of arguments.
    #[error("`{fact}` is not a fact of the tabletop domain ({expected})")]
    UnknownFact {
        /// The fact as written.
        fact: String,
        /// What the domain allows.
        expected: String,
        /// Where it was written.
        span: Span,
    },
    /// A fact names an object the problem does not declare, or one of the wrong type.
    #[error("in `{fact}`: {reason}")]
    WrongArgument {
        /// The fact as written.
        fact: String,
        /// What is wrong.
        reason: String,
        /// Where it was written.
        span: Span,
    },
    /// An object or the table has no `(geometry ...)` fact, or several.
    #[error("`{object}` needs exactly one `(geometry {object} ...)` fact; it has {count}")]
    GeometryCount {
        /// The object.
        object: String,
        /// How many it has.
        count: usize,
    },
    /// A geometry name the database does not have.
    #[error("`{object}` has geometry `{geometry}`, which is not in the geometry database (it has: {known})")]
    UnknownGeometry {
        /// The object.
        object: String,
        /// The name.
        geometry: String,
        /// The names the database has.
        known: String,
        /// Where the fact was written.
        span: Span,
    },
    /// An object declared `solid` has a container's geometry or the other way round.
    #[error("`{object}` is declared `{declared}` but its geometry `{geometry}` is {actual}")]
    KindMismatch {
        /// The object.
        object: String,
        /// The declared type.
        declared: String,
        /// Its geometry.
        geometry: String,
        /// What the geometry is.
        actual: &'static str,
    },
    /// A pose fluent is missing.
    #[error("`{object}` has no `(= ({function} {object}) ...)`: every object needs its x and y")]
    MissingPose {
        /// The object.
        object: String,
        /// `x` or `y`.
        function: &'static str,
    },
    /// A pose fluent is given twice or for something that is not an object.
    #[error("`{fact}`: {reason}")]
    BadPose {
        /// The assignment as written.
        fact: String,
        /// What is wrong.
        reason: String,
        /// Where it was written.
        span: Span,
    },
    /// The facts describe no valid scene graph.
    #[error("the axioms describe no valid scene graph:\n{}", list(.0))]
    Invalid(Vec<Violation>),
}

fn list(violations: &[Violation]) -> String {
    violations
        .iter()
        .map(|v| format!("  - {v}"))
        .collect::<Vec<_>>()
        .join("\n")
}

impl SceneError {
    /// Where in the problem text the error lies, when one place is to blame.
    pub fn span(&self) -> Option<Span> {
        match self {
            SceneError::UnknownType { span, .. }
            | SceneError::UnknownFact { span, .. }
            | SceneError::WrongArgument { span, .. }
            | SceneError::UnknownGeometry { span, .. }
            | SceneError::BadPose { span, .. } => Some(*span),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Declared {
    Table,
    Robot,
    Shape,
    Solid,
    Container,
    Item,
}

impl Declared {
    fn is_item(self) -> bool {
        matches!(self, Declared::Solid | Declared::Container | Declared::Item)
    }
}

/// Reads the scene a tabletop problem describes.
///
/// ```
/// use apf::{geometry::GeometryDb, pddl, scene};
/// let text = "(define (problem one) (:domain tabletop)
///   (:objects table - table pr2 - robot table-top block-6cm - shape b1 - solid)
///   (:init (geometry table table-top) (geometry b1 block-6cm) (on b1 table) (clear b1)
///          (handempty pr2) (= (x b1) 0.1) (= (y b1) 0))
///   (:goal (has pr2 b1)))";
/// let problem = pddl::parse::parse_problem(text)?;
/// let scene = scene::read_scene(&problem, &GeometryDb::bundled())?;
/// assert_eq!(scene.graph.object_count(), 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_scene(problem: &Problem, database: &GeometryDb) -> Result<Scene, SceneError> {
    if problem.domain.as_str() != DOMAIN {
        return Err(SceneError::WrongDomain(problem.domain.text.clone()));
    }
    let declared = declarations(&problem.objects)?;
    let tables: Vec<&str> = names_of(&declared, |d| d == Declared::Table);
    let [table] = tables[..] else {
        return Err(SceneError::TableCount(tables.len()));
    };
    let facts = Facts::collect(problem, &declared)?;

    let geometry_of = |object: &str| -> Result<String, SceneError> {
        let given = facts.geometry.get(object).map(Vec::as_slice).unwrap_or(&[]);
        let [(geometry, span)] = given else {
            return Err(SceneError::GeometryCount {
                object: object.to_string(),
                count: given.len(),
            });
        };
        let Some(known) = database.get(geometry) else {
            return Err(SceneError::UnknownGeometry {
                object: object.to_string(),
                geometry: geometry.clone(),
                known: database.names().collect::<Vec<_>>().join(", "),
                span: *span,
            });
        };
        let actual = if known.is_container() {
            Declared::Container
        } else {
            Declared::Solid
        };
        match declared.get(object) {
            Some(&d) if d != Declared::Item && d != Declared::Table && d != actual => {
                Err(SceneError::KindMismatch {
                    object: object.to_string(),
                    declared: format!("{d:?}").to_lowercase(),
                    geometry: geometry.clone(),
                    actual: if known.is_container() {
                        "a container"
                    } else {
                        "a solid"
                    },
                })
            }
            _ => Ok(geometry.clone()),
        }
    };

    let mut graph = SceneGraph::new(table, &geometry_of(table)?);
    for robot in names_of(&declared, |d| d == Declared::Robot) {
        graph
            .add_robot(robot)
            .map_err(|_| SceneError::TableCount(1))?;
    }
    let items = names_of(&declared, Declared::is_item);
    let mut geometries = BTreeMap::new();
    for item in &items {
        geometries.insert(*item, geometry_of(item)?);
    }

    // Structure: one parent each, no cycle.
    let mut violations = Vec::new();
    let mut parent_of: BTreeMap<&str, (&str, Relation)> = BTreeMap::new();
    for item in &items {
        match facts.parents.get(*item).map(Vec::as_slice).unwrap_or(&[]) {
            [] => violations.push(Violation::NoParent {
                object: item.to_string(),
            }),
            [(parent, relation)] => {
                parent_of.insert(item, (parent.as_str(), *relation));
            }
            several => violations.push(Violation::TwoParents {
                object: item.to_string(),
                parents: several
                    .iter()
                    .map(|(parent, relation)| format!("{relation} {parent}"))
                    .collect(),
            }),
        }
    }
    violations.extend(cycles(&parent_of));
    if !violations.is_empty() {
        return Err(SceneError::Invalid(violations));
    }

    // Parents before children.
    let mut placed: BTreeSet<&str> = std::iter::once(table)
        .chain(names_of(&declared, |d| d == Declared::Robot))
        .collect();
    let mut remaining: Vec<&str> = items.clone();
    while !remaining.is_empty() {
        let before = remaining.len();
        let mut next = Vec::new();
        for item in remaining {
            let (parent, relation) = parent_of[item];
            if !placed.contains(parent) {
                next.push(item);
                continue;
            }
            let pose = facts.pose(item)?;
            let parent_id = graph
                .find(parent)
                .ok_or_else(|| SceneError::WrongArgument {
                    fact: format!("({relation} {item} {parent})"),
                    reason: format!("`{parent}` is not in the scene"),
                    span: Span::default(),
                })?;
            graph
                .add_object(item, &geometries[item], parent_id, relation, pose)
                .map_err(|error| SceneError::WrongArgument {
                    fact: format!("({relation} {item} {parent})"),
                    reason: error.to_string(),
                    span: Span::default(),
                })?;
            placed.insert(item);
        }
        remaining = next;
        if remaining.len() == before {
            // Unreachable after the cycle check; kept so a logic slip cannot loop forever.
            return Err(SceneError::Invalid(
                remaining
                    .iter()
                    .map(|o| Violation::NoParent {
                        object: o.to_string(),
                    })
                    .collect(),
            ));
        }
    }

    let consistency = consistency(&graph, &facts.clear, &facts.handempty);
    if !consistency.is_empty() {
        return Err(SceneError::Invalid(consistency));
    }
    Ok(Scene {
        name: problem.name.text.clone(),
        graph,
        goal: problem.goal.clone(),
    })
}

/// `clear` and `handempty` as stated against what the graph implies.
fn consistency(
    graph: &SceneGraph,
    clear: &BTreeSet<String>,
    handempty: &BTreeSet<String>,
) -> Vec<Violation> {
    let mut found = Vec::new();
    for id in graph.objects() {
        let name = graph.name(id).to_string();
        let stated = clear.contains(&name);
        match (stated, graph.children(id).first()) {
            (true, Some((child, relation))) => found.push(Violation::ClearButSupporting {
                object: name,
                child: graph.name(*child).to_string(),
                relation: *relation,
            }),
            (false, None) => found.push(Violation::NotClearButFree { object: name }),
            _ => {}
        }
    }
    for robot in graph.robots() {
        let name = graph.name(robot).to_string();
        match (handempty.contains(&name), graph.children(robot).first()) {
            (true, Some((held, _))) => found.push(Violation::HandemptyButHolding {
                robot: name,
                object: graph.name(*held).to_string(),
            }),
            (false, None) => found.push(Violation::NotHandemptyButFree { robot: name }),
            _ => {}
        }
    }
    found
}

fn cycles(parent_of: &BTreeMap<&str, (&str, Relation)>) -> Vec<Violation> {
    let mut found = Vec::new();
    let mut settled: BTreeSet<&str> = BTreeSet::new();
    for &start in parent_of.keys() {
        let mut path: Vec<&str> = Vec::new();
        let mut current = start;
        while !settled.contains(current) {
            if let Some(position) = path.iter().position(|&o| o == current) {
                found.push(Violation::Cycle {
                    objects: path[position..].iter().map(|o| o.to_string()).collect(),
                });
                break;
            }
            path.push(current);
            match parent_of.get(current) {
                Some((parent, _)) => current = parent,
                None => break,
            }
        }
        settled.extend(path);
    }
    found
}

fn names_of(declared: &BTreeMap<String, Declared>, keep: impl Fn(Declared) -> bool) -> Vec<&str> {
    declared
        .iter()
        .filter(|(_, d)| keep(**d))
        .map(|(name, _)| name.as_str())
        .collect()
}

fn declarations(objects: &[TypedName]) -> Result<BTreeMap<String, Declared>, SceneError> {
    let mut declared = BTreeMap::new();
    for object in objects {
        let ty = match &object.ty {
            Type::Named(name) => name.text.clone(),
            Type::Either { types, .. } => format!(
                "(either {})",
                types
                    .iter()
                    .map(|t| t.text.as_str())
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
        };
        let kind = match ty.as_str() {
            "table" => Declared::Table,
            "robot" => Declared::Robot,
            "shape" => Declared::Shape,
            "solid" => Declared::Solid,
            "container" => Declared::Container,
            "item" => Declared::Item,
            _ => {
                return Err(SceneError::UnknownType {
                    object: object.item.text.clone(),
                    ty,
                    span: object.item.span,
                })
            }
        };
        declared.insert(object.item.text.clone(), kind);
    }
    Ok(declared)
}

/// The initial state's facts, sorted by what they say.
#[derive(Default)]
struct Facts {
    geometry: BTreeMap<String, Vec<(String, Span)>>,
    parents: BTreeMap<String, Vec<(String, Relation)>>,
    clear: BTreeSet<String>,
    handempty: BTreeSet<String>,
    poses: BTreeMap<(String, &'static str), f64>,
}

impl Facts {
    fn collect(
        problem: &Problem,
        declared: &BTreeMap<String, Declared>,
    ) -> Result<Facts, SceneError> {
        let mut facts = Facts::default();
        for element in &problem.init {
            match element {
                // Closed world: a stated negation adds nothing.
                InitElement::NegatedAtom { .. } => {}
                InitElement::Atom(atom) => facts.add_atom(atom, declared)?,
                InitElement::Assign {
                    function,
                    value,
                    span,
                } => facts.add_pose(function, *value, *span, declared)?,
            }
        }
        Ok(facts)
    }

    fn add_atom(
        &mut self,
        atom: &Atom<Name>,
        declared: &BTreeMap<String, Declared>,
    ) -> Result<(), SceneError> {
        let fact = atom_text(atom);
        let args: Vec<&str> = atom.args.iter().map(Name::as_str).collect();
        let (wanted, expected): (&[&[Declared]], &str) = match atom.predicate.as_str() {
            "on" => (
                &[ITEM, &[Declared::Table, Declared::Solid, Declared::Item]],
                "(on ?item ?table-or-solid)",
            ),
            "in" => (
                &[ITEM, &[Declared::Container, Declared::Item]],
                "(in ?item ?container)",
            ),
            "has" => (&[&[Declared::Robot], ITEM], "(has ?robot ?item)"),
            "clear" => (&[ITEM], "(clear ?item)"),
            "handempty" => (&[&[Declared::Robot]], "(handempty ?robot)"),
            "geometry" => (
                &[
                    &[
                        Declared::Table,
                        Declared::Solid,
                        Declared::Container,
                        Declared::Item,
                    ],
                    &[Declared::Shape],
                ],
                "(geometry ?table-or-item ?shape)",
            ),
            _ => {
                return Err(SceneError::UnknownFact {
                    fact,
                    expected: "facts are on, in, has, clear, handempty and geometry".into(),
                    span: atom.span,
                })
            }
        };
        if args.len() != wanted.len() {
            return Err(SceneError::UnknownFact {
                fact,
                expected: format!("it is written {expected}"),
                span: atom.span,
            });
        }
        for (arg, allowed) in args.iter().zip(wanted) {
            match declared.get(*arg) {
                None => {
                    return Err(SceneError::WrongArgument {
                        fact,
                        reason: format!("`{arg}` is not declared in `:objects`"),
                        span: atom.span,
                    })
                }
                Some(d) if !allowed.contains(d) => {
                    return Err(SceneError::WrongArgument {
                        fact,
                        reason: format!("`{arg}` is a {d:?}, but the fact is {expected}")
                            .to_lowercase(),
                        span: atom.span,
                    })
                }
                Some(_) => {}
            }
        }
        let owned = |i: usize| args[i].to_string();
        match atom.predicate.as_str() {
            "on" => self
                .parents
                .entry(owned(0))
                .or_default()
                .push((owned(1), Relation::On)),
            "in" => self
                .parents
                .entry(owned(0))
                .or_default()
                .push((owned(1), Relation::In)),
            "has" => self
                .parents
                .entry(owned(1))
                .or_default()
                .push((owned(0), Relation::Has)),
            "clear" => {
                self.clear.insert(owned(0));
            }
            "handempty" => {
                self.handempty.insert(owned(0));
            }
            _ => self
                .geometry
                .entry(owned(0))
                .or_default()
                .push((owned(1), atom.span)),
        }
        Ok(())
    }

    fn add_pose(
        &mut self,
        function: &FunctionTerm<Name>,
        value: f64,
        span: Span,
        declared: &BTreeMap<String, Declared>,
    ) -> Result<(), SceneError> {
        let fact = format!("(= {} {value})", function_text(function));
        let component = match function.function.as_str() {
            "x" => "x",
            "y" => "y",
            "yaw" => "yaw",
            other => {
                return Err(SceneError::BadPose {
                    fact,
                    reason: format!("`{other}` is not a pose function (x, y, yaw)"),
                    span,
                })
            }
        };
        let [object] = function.args.as_slice() else {
            return Err(SceneError::BadPose {
                fact,
                reason: format!("`{component}` takes one object"),
                span,
            });
        };
        if !declared.get(object.as_str()).is_some_and(|d| d.is_item()) {
            return Err(SceneError::BadPose {
                fact,
                reason: format!("`{}` is not a declared item", object.as_str()),
                span,
            });
        }
        if !value.is_finite() {
            return Err(SceneError::BadPose {
                fact,
                reason: "the value must be a finite number".into(),
                span,
            });
        }
        if self
            .poses
            .insert((object.text.clone(), component), value)
            .is_some()
        {
            return Err(SceneError::BadPose {
                fact,
                reason: format!("`{component}` of `{}` is given twice", object.as_str()),
                span,
            });
        }
        Ok(())
    }

    fn pose(&self, object: &str) -> Result<Pose2, SceneError> {
        let get = |function: &'static str| self.poses.get(&(object.to_string(), function)).copied();
        let require = |function: &'static str| {
            get(function).ok_or(SceneError::MissingPose {
                object: object.to_string(),
                function,
            })
        };
        Ok(Pose2::new(
            require("x")?,
            require("y")?,
            get("yaw").unwrap_or(0.0),
        ))
    }
}

const ITEM: &[Declared] = &[Declared::Solid, Declared::Container, Declared::Item];

fn atom_text(atom: &Atom<Name>) -> String {
    let mut text = format!("({}", atom.predicate.as_str());
    for arg in &atom.args {
        text.push(' ');
        text.push_str(arg.as_str());
    }
    text.push(')');
    text
}

fn function_text(function: &FunctionTerm<Name>) -> String {
    let mut text = format!("({}", function.function.as_str());
    for arg in &function.args {
        text.push(' ');
        text.push_str(arg.as_str());
    }
    text.push(')');
    text
}

/// What [`write_problem`] includes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseFluents {
    /// The pose fluents `x`, `y` and `yaw` of every object.
    Include,
    /// `x` and `y` only: for a state whose yaw was not measured (an estimate made without
    /// estimating yaw), so no `(= (yaw o) 0)` claims what nobody saw.
    PositionsOnly,
    /// No numbers: the purely symbolic task, for planners without numeric fluents (Fast
    /// Downward).
    Omit,
}

/// Writes a scene as a tabletop problem: objects typed by their geometry, `geometry` facts, the
/// relations, `clear` and `handempty` derived from the graph, pose fluents unless omitted, and
/// the goal.
pub fn write_problem(scene: &Scene, database: &GeometryDb, poses: PoseFluents) -> Problem {
    let graph = &scene.graph;
    let typed = |name: &str, ty: &str| TypedName::new(Name::new(name), Type::Named(Name::new(ty)));
    let atom = |predicate: &str, args: &[&str]| {
        InitElement::Atom(Atom::new(
            Name::new(predicate),
            args.iter().map(|a| Name::new(*a)).collect(),
        ))
    };
    let table = graph.table();
    let mut objects = vec![typed(graph.name(table), "table")];
    objects.extend(graph.robots().map(|r| typed(graph.name(r), "robot")));
    let shapes: BTreeSet<&str> = graph
        .nodes()
        .filter_map(|id| graph.geometry_name(id))
        .collect();
    objects.extend(shapes.iter().map(|shape| typed(shape, "shape")));
    for id in graph.objects() {
        let container = graph
            .geometry_name(id)
            .and_then(|g| database.get(g))
            .is_some_and(|g| g.is_container());
        objects.push(typed(
            graph.name(id),
            if container { "container" } else { "solid" },
        ));
    }

    let order = graph.topological();
    let mut init = Vec::new();
    for &id in &order {
        if let Some(geometry) = graph.geometry_name(id) {
            init.push(atom("geometry", &[graph.name(id), geometry]));
        }
    }
    for &id in &order {
        if let Some((parent, relation)) = graph.parent(id) {
            let (child, parent) = (graph.name(id), graph.name(parent));
            init.push(match relation {
                Relation::Has => atom("has", &[parent, child]),
                _ => atom(relation.predicate(), &[child, parent]),
            });
        }
    }
    for id in graph.objects() {
        if graph.is_clear(id) {
            init.push(atom("clear", &[graph.name(id)]));
        }
    }
    for robot in graph.robots() {
        if graph.is_clear(robot) {
            init.push(atom("handempty", &[graph.name(robot)]));
        }
    }
    if poses != PoseFluents::Omit {
        let with_yaw = poses == PoseFluents::Include;
        for id in graph.objects() {
            let pose = graph.pose(id).unwrap_or_default();
            let fluents = [("x", pose.x), ("y", pose.y), ("yaw", pose.yaw)];
            for (function, value) in fluents.into_iter().take(if with_yaw { 3 } else { 2 }) {
                init.push(InitElement::Assign {
                    function: FunctionTerm::new(
                        Name::new(function),
                        vec![Name::new(graph.name(id))],
                    ),
                    value,
                    span: Span::default(),
                });
            }
        }
    }
    Problem {
        name: Name::new(&scene.name),
        domain: Name::new(DOMAIN),
        requirements: Vec::new(),
        objects,
        init,
        goal: scene.goal.clone(),
        metric: None,
        span: Span::default(),
    }
}

/// The node ids of a scene's objects by name, for callers that edit by name.
pub fn object_ids(graph: &SceneGraph) -> BTreeMap<String, NodeId> {
    graph
        .objects()
        .map(|id| (graph.name(id).to_string(), id))
        .collect()
}

/// The domain without its pose functions (and without `:numeric-fluents` once no function is
/// left): with [`PoseFluents::Omit`] problems, a task any classical planner takes, Fast
/// Downward included.
pub fn symbolic_domain(domain: &crate::pddl::ast::Domain) -> crate::pddl::ast::Domain {
    use crate::pddl::Requirement;
    let mut symbolic = domain.clone();
    symbolic
        .functions
        .retain(|f| !matches!(f.name.as_str(), "x" | "y" | "yaw"));
    if symbolic.functions.is_empty() {
        symbolic
            .requirements
            .retain(|r| r.requirement != Requirement::NumericFluents);
    }
    symbolic
}
