//! `SceneGraph`: the axiomatic state as a petgraph tree.
//!
//! Nodes are the table, the robots' hands and the objects; an edge runs from a parent to each
//! child and carries the [`Relation`] between them. The table roots every object standing in the
//! scene; each robot roots what it holds. Every object has exactly one parent, so the graph is a
//! tree under a world root that has the table and the robots as its children.

use crate::geometry::GeometryDb;
use crate::scene::Pose2;
use nalgebra::{Isometry3, Translation3};
use petgraph::stable_graph::{NodeIndex, StableDiGraph};
use petgraph::visit::EdgeRef;
use petgraph::Direction;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// How a child relates to its parent: the tabletop domain's relation predicates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Relation {
    /// `(on child parent)`: resting on the parent's top surface (or on the table).
    On,
    /// `(in child parent)`: resting on a container's inner floor.
    In,
    /// `(has parent child)`: held by a robot's hand.
    Has,
}

impl Relation {
    /// The PDDL predicate.
    pub fn predicate(self) -> &'static str {
        match self {
            Relation::On => "on",
            Relation::In => "in",
            Relation::Has => "has",
        }
    }
}

impl fmt::Display for Relation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.predicate())
    }
}

/// A node of the scene graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct NodeId(NodeIndex);

/// What a node stands for.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    /// The support surface at the root; the world frame is the centre of its top.
    Table {
        /// Its entry in the geometry database.
        geometry: String,
    },
    /// One robot hand (a manipulator that holds at most one object).
    Robot {
        /// Where the hand holds objects, in the world frame.
        hand: Isometry3<f64>,
    },
    /// A movable object.
    Object {
        /// Its entry in the geometry database.
        geometry: String,
        /// Its pose in its parent's support frame.
        pose: Pose2,
    },
}

/// A named node.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The PDDL object name.
    pub name: String,
    /// What it is.
    pub kind: NodeKind,
}

/// Why an edit of the graph was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// The name is taken.
    #[error("`{0}` is already in the scene")]
    DuplicateName(String),
    /// A relation the parent cannot have: `on` needs the table or an object, `in` an object,
    /// `has` a robot.
    #[error("`{child}` cannot be `{relation}` `{parent}`")]
    WrongParent {
        /// The child.
        child: String,
        /// The relation asked for.
        relation: Relation,
        /// The parent.
        parent: String,
    },
    /// The move would put an object below itself.
    #[error("moving `{0}` there would put it under itself")]
    Cycle(String),
    /// The node is not an object (the table and robots stay).
    #[error("`{0}` is not a movable object")]
    NotAnObject(String),
}

/// Where a robot hand is parked unless told otherwise: in front of the table's near edge, 35 cm
/// up, out of the way of the objects on it.
pub const DEFAULT_HAND: Translation3<f64> = Translation3::new(0.0, -0.55, 0.35);

/// The scene graph: a table, robot hands and objects, with their relations and poses.
///
/// ```
/// use apf::scene::{Pose2, Relation, SceneGraph};
/// use apf::geometry::GeometryDb;
/// let database = GeometryDb::bundled();
/// let mut scene = SceneGraph::new("table", "table-top");
/// let table = scene.table();
/// let lower = scene.add_object("block2", "block-6cm", table, Relation::On, Pose2::default())?;
/// let upper = scene.add_object("block1", "block-6cm", lower, Relation::On, Pose2::default())?;
/// assert!(!scene.is_clear(lower) && scene.is_clear(upper));
/// let world = scene.world_pose(upper, &database).expect("known geometry");
/// assert!((world.translation.z - 0.06).abs() < 1e-12);
/// # Ok::<(), apf::scene::GraphError>(())
/// ```
#[derive(Clone, Debug)]
pub struct SceneGraph {
    graph: StableDiGraph<Node, Relation>,
    table: NodeId,
    by_name: BTreeMap<String, NodeId>,
}

impl SceneGraph {
    /// A scene with only a table.
    pub fn new(table: &str, geometry: &str) -> SceneGraph {
        let mut graph = StableDiGraph::new();
        let index = graph.add_node(Node {
            name: table.to_string(),
            kind: NodeKind::Table {
                geometry: geometry.to_string(),
            },
        });
        SceneGraph {
            graph,
            table: NodeId(index),
            by_name: BTreeMap::from([(table.to_string(), NodeId(index))]),
        }
    }

    /// The underlying petgraph graph (edges run from parent to child), for its algorithms and
    /// writers.
    pub fn petgraph(&self) -> &StableDiGraph<Node, Relation> {
        &self.graph
    }

    /// The table.
    pub fn table(&self) -> NodeId {
        self.table
    }

    /// Adds a robot hand parked at [`DEFAULT_HAND`].
    pub fn add_robot(&mut self, name: &str) -> Result<NodeId, GraphError> {
        self.add_node(Node {
            name: name.to_string(),
            kind: NodeKind::Robot {
                hand: Isometry3::from_parts(DEFAULT_HAND, Default::default()),
            },
        })
    }

    /// Adds an object as a child of `parent`.
    pub fn add_object(
        &mut self,
        name: &str,
        geometry: &str,
        parent: NodeId,
        relation: Relation,
        pose: Pose2,
    ) -> Result<NodeId, GraphError> {
        self.check_parent(name, parent, relation)?;
        let id = self.add_node(Node {
            name: name.to_string(),
            kind: NodeKind::Object {
                geometry: geometry.to_string(),
                pose,
            },
        })?;
        self.graph.add_edge(parent.0, id.0, relation);
        Ok(id)
    }

    fn add_node(&mut self, node: Node) -> Result<NodeId, GraphError> {
        if self.by_name.contains_key(&node.name) {
            return Err(GraphError::DuplicateName(node.name));
        }
        let name = node.name.clone();
        let id = NodeId(self.graph.add_node(node));
        self.by_name.insert(name, id);
        Ok(id)
    }

    fn check_parent(
        &self,
        child: &str,
        parent: NodeId,
        relation: Relation,
    ) -> Result<(), GraphError> {
        let fits = matches!(
            (relation, &self.node(parent).kind),
            (
                Relation::On,
                NodeKind::Table { .. } | NodeKind::Object { .. }
            ) | (Relation::In, NodeKind::Object { .. })
                | (Relation::Has, NodeKind::Robot { .. })
        );
        if fits {
            Ok(())
        } else {
            Err(GraphError::WrongParent {
                child: child.to_string(),
                relation,
                parent: self.name(parent).to_string(),
            })
        }
    }

    /// The node `id`.
    ///
    /// # Panics
    /// If `id` is not a node of this graph (ids come from the graph itself).
    pub fn node(&self, id: NodeId) -> &Node {
        &self.graph[id.0]
    }

    /// The name of node `id`.
    pub fn name(&self, id: NodeId) -> &str {
        &self.node(id).name
    }

    /// The node called `name`.
    pub fn find(&self, name: &str) -> Option<NodeId> {
        self.by_name.get(name).copied()
    }

    /// Every node, sorted by name.
    pub fn nodes(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.by_name.values().copied()
    }

    /// The objects, sorted by name.
    pub fn objects(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.nodes()
            .filter(|id| matches!(self.node(*id).kind, NodeKind::Object { .. }))
    }

    /// The robot hands, sorted by name.
    pub fn robots(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.nodes()
            .filter(|id| matches!(self.node(*id).kind, NodeKind::Robot { .. }))
    }

    /// How many objects there are.
    pub fn object_count(&self) -> usize {
        self.objects().count()
    }

    /// The geometry name of an object or the table (`None` for a robot).
    pub fn geometry_name(&self, id: NodeId) -> Option<&str> {
        match &self.node(id).kind {
            NodeKind::Table { geometry } | NodeKind::Object { geometry, .. } => Some(geometry),
            NodeKind::Robot { .. } => None,
        }
    }

    /// An object's pose in its parent's support frame (`None` for the table and robots).
    pub fn pose(&self, id: NodeId) -> Option<Pose2> {
        match &self.node(id).kind {
            NodeKind::Object { pose, .. } => Some(*pose),
            _ => None,
        }
    }

    /// Sets an object's pose in its parent's support frame.
    pub fn set_pose(&mut self, id: NodeId, new_pose: Pose2) -> Result<(), GraphError> {
        let name = self.name(id).to_string();
        match &mut self.graph[id.0].kind {
            NodeKind::Object { pose, .. } => {
                *pose = new_pose;
                Ok(())
            }
            _ => Err(GraphError::NotAnObject(name)),
        }
    }

    /// The parent of `id` and how `id` relates to it (`None` for the table and robots).
    pub fn parent(&self, id: NodeId) -> Option<(NodeId, Relation)> {
        self.graph
            .edges_directed(id.0, Direction::Incoming)
            .next()
            .map(|edge| (NodeId(edge.source()), *edge.weight()))
    }

    /// The children of `id` with their relation, sorted by name.
    pub fn children(&self, id: NodeId) -> Vec<(NodeId, Relation)> {
        let mut children: Vec<_> = self
            .graph
            .edges_directed(id.0, Direction::Outgoing)
            .map(|edge| (NodeId(edge.target()), *edge.weight()))
            .collect();
        children.sort_by(|a, b| self.name(a.0).cmp(self.name(b.0)));
        children
    }

    /// `(clear id)`: nothing rests on or in it.
    pub fn is_clear(&self, id: NodeId) -> bool {
        self.graph
            .edges_directed(id.0, Direction::Outgoing)
            .next()
            .is_none()
    }

    /// Whether `id` is held by a robot, directly or as part of what is held.
    pub fn is_held(&self, id: NodeId) -> bool {
        let mut current = id;
        while let Some((parent, relation)) = self.parent(current) {
            if relation == Relation::Has {
                return true;
            }
            current = parent;
        }
        false
    }

    /// Whether `ancestor` is `id` or lies on the chain from `id` to its root.
    pub fn is_below(&self, id: NodeId, ancestor: NodeId) -> bool {
        let mut current = Some(id);
        while let Some(node) = current {
            if node == ancestor {
                return true;
            }
            current = self.parent(node).map(|(parent, _)| parent);
        }
        false
    }

    /// Moves an object (and everything on or in it) to a new parent.
    pub fn move_to(
        &mut self,
        id: NodeId,
        parent: NodeId,
        relation: Relation,
        pose: Pose2,
    ) -> Result<(), GraphError> {
        let name = self.name(id).to_string();
        if !matches!(self.node(id).kind, NodeKind::Object { .. }) {
            return Err(GraphError::NotAnObject(name));
        }
        if self.is_below(parent, id) {
            return Err(GraphError::Cycle(name));
        }
        self.check_parent(&name, parent, relation)?;
        let old: Vec<_> = self
            .graph
            .edges_directed(id.0, Direction::Incoming)
            .map(|edge| edge.id())
            .collect();
        for edge in old {
            self.graph.remove_edge(edge);
        }
        self.graph.add_edge(parent.0, id.0, relation);
        self.set_pose(id, pose)
    }

    /// Removes an object; what rested on or in it moves to its parent with the same relation
    /// kind and its pose unchanged (as when an absent object is taken out of a hypothesis).
    pub fn remove(&mut self, id: NodeId) -> Result<(), GraphError> {
        let name = self.name(id).to_string();
        if !matches!(self.node(id).kind, NodeKind::Object { .. }) {
            return Err(GraphError::NotAnObject(name));
        }
        let (parent, relation) = self
            .parent(id)
            .ok_or(GraphError::NotAnObject(name.clone()))?;
        for (child, _) in self.children(id) {
            let pose = self.pose(child).unwrap_or_default();
            self.move_to(child, parent, relation, pose)?;
        }
        self.graph.remove_node(id.0);
        self.by_name.remove(&name);
        Ok(())
    }

    /// The world pose of a node's frame (the centre of its base), following the chain of
    /// parents: `on` rests on the parent's top, `in` on a container's inner floor, `has` at the
    /// robot's hand. `None` when a geometry on the chain is unknown or lacks the surface.
    pub fn world_pose(&self, id: NodeId, database: &GeometryDb) -> Option<Isometry3<f64>> {
        match &self.node(id).kind {
            NodeKind::Table { geometry } => {
                let table = database.get(geometry)?;
                Some(Isometry3::translation(0.0, 0.0, -table.size.z))
            }
            NodeKind::Robot { hand } => Some(*hand),
            NodeKind::Object { pose, .. } => {
                let (parent, relation) = self.parent(id)?;
                let base = self.world_pose(parent, database)?;
                let local = match relation {
                    Relation::Has => pose.on_support(nalgebra::Point2::origin(), 0.0),
                    Relation::On | Relation::In => {
                        let geometry = database.get(self.geometry_name(parent)?)?;
                        let surface = geometry.support(relation == Relation::In)?;
                        return Some(super::placement::rest_on(&base, surface, pose));
                    }
                };
                Some(base * local)
            }
        }
    }

    /// The nodes in an order where every parent comes before its children (roots first, then
    /// breadth first, siblings by name).
    pub fn topological(&self) -> Vec<NodeId> {
        let mut order: Vec<NodeId> = std::iter::once(self.table).chain(self.robots()).collect();
        let mut next = 0;
        while next < order.len() {
            let children = self.children(order[next]);
            order.extend(children.into_iter().map(|(child, _)| child));
            next += 1;
        }
        order
    }
}

impl PartialEq for SceneGraph {
    /// Two graphs are equal when they have the same named nodes with the same kinds, geometries,
    /// poses, parents and relations (node indices do not matter).
    fn eq(&self, other: &SceneGraph) -> bool {
        self.by_name.len() == other.by_name.len()
            && self.by_name.iter().all(|(name, &id)| {
                other.find(name).is_some_and(|their| {
                    self.node(id) == other.node(their)
                        && self.parent(id).map(|(p, r)| (self.name(p), r))
                            == other.parent(their).map(|(p, r)| (other.name(p), r))
                })
            })
    }
}
