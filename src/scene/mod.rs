//! Scene graphs: the axiomatic state of the Axiomatic Particle Filter.
//!
//! A [`SceneGraph`] is a petgraph tree of the table, robot hands and objects, whose edges are
//! the relations `on`, `in` and `has` and whose objects carry a geometry name and a [`Pose2`] in
//! their parent's support frame. [`read_scene`] and [`write_problem`] turn it into PDDL axioms of
//! the tabletop domain and back; [`violations`] says, with a typed reason each, what makes a
//! scene physically impossible; [`random`] draws valid scenes for tests and for the filter.

mod axioms;
mod graph;
pub mod placement;
mod pose;
pub mod random;
mod validity;

pub use axioms::{
    object_ids, read_scene, symbolic_domain, write_problem, PoseFluents, Scene, SceneError, DOMAIN,
};
pub use graph::{GraphError, Node, NodeId, NodeKind, Relation, SceneGraph, DEFAULT_HAND};
pub use pose::Pose2;
pub use validity::{violations, SupportRule, ValidityOptions, Violation};

/// The tabletop domain (`domains/tabletop.pddl`), compiled in so `apf` works from any directory.
pub const BUNDLED_DOMAIN: &str = include_str!("../../domains/tabletop.pddl");
